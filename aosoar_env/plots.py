"""Figures of the plant: the excess-updraft map of a tunnel condition and the glide polar."""

from __future__ import annotations

import os

import numpy as np

from . import physics


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def excess_updraft_map(
    path: str | os.PathLike,
    *,
    wind_speed: float = 8.5,
    slope_deg: float = 23.2,
    extent: tuple[float, float, float, float] | None = None,
    resolution_m: float = 0.02,
    config=None,
) -> str:
    """Write the side view of the excess updraft (m/s) over the ramp, with the ramp, the
    zero-throttle equilibria and the wind's direction, as a PNG. Returns the path."""
    plt = _pyplot()
    x_top, z_top = physics.ramp_top_edge(slope_deg, config)
    if extent is None:
        extent = (x_top - 1.5, min(0.0, x_top + 2.0), max(-0.2, z_top - 0.6), z_top + 1.8)
    x0, x1, z0, z1 = extent
    xs = np.arange(x0, x1 + 1e-9, resolution_m)
    zs = np.arange(z0, z1 + 1e-9, resolution_m)
    xg, zg = np.meshgrid(xs, zs)
    excess = physics.excess_updraft(
        xg, zg, wind_speed=wind_speed, slope_deg=slope_deg, config=config
    )
    u, w = physics.wind(xg, zg, wind_speed=wind_speed, slope_deg=slope_deg, config=config)
    eq = physics.soaring_equilibria(wind_speed=wind_speed, slope_deg=slope_deg, config=config)

    fig, ax = plt.subplots(figsize=(9, 6), dpi=110)
    levels = np.linspace(-2.0, 2.0, 41)
    cs = ax.contourf(xg, zg, np.clip(excess, -2, 2), levels=levels, cmap="RdBu_r", extend="both")
    ax.contour(xg, zg, excess, levels=[-0.1, 0.1], colors="k", linewidths=0.6, linestyles=":")
    fig.colorbar(cs, ax=ax, label="excess updraft = updraft - sink rate (m/s)")
    step = max(1, int(0.2 / resolution_m))
    ax.quiver(
        xg[::step, ::step],
        zg[::step, ::step],
        u[::step, ::step],
        w[::step, ::step],
        color="0.3",
        scale=250,
        width=0.0015,
    )
    hinge_x = 0.0
    ax.fill(
        [hinge_x, x_top, x_top, hinge_x],
        [0.0, z_top, z0, z0],
        color="saddlebrown",
        alpha=0.8,
        label="ramp",
    )
    stable = eq.stable.astype(bool)
    ax.plot(eq.x[stable], eq.z[stable], "k.", ms=2, label="zero-throttle equilibria (stable)")
    ax.plot(eq.x[~stable], eq.z[~stable], ".", color="0.6", ms=1.5, label="(unstable)")
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.invert_xaxis()  # the wind blows from left (nozzle side, +x) to right on the page
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, upstream; nozzle exit at 0)")
    ax.set_ylabel("z (m, above the nozzle's lower lip)")
    ax.set_title(f"Excess updraft, jet {wind_speed:.1f} m/s, slope {slope_deg:.1f} deg")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return os.fspath(path)


def glide_polar(path: str | os.PathLike, *, config=None) -> str:
    """Write the power-off glide polar (sink rate against airspeed) as a PNG."""
    plt = _pyplot()
    v = np.linspace(7.0, 13.0, 241)
    sink = physics.sink_rate(v, config)
    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    ax.plot(v, sink, "b-")
    ax.invert_yaxis()
    ax.set_xlabel("airspeed (m/s)")
    ax.set_ylabel("sink rate (m/s)")
    ax.set_title("Glide polar, power off (full-model trim)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return os.fspath(path)
