"""Figures, as PNG files: of the plant (the excess-updraft map of a tunnel condition, the glide
polar) and of a flight log (the paper's time series, Fig. 6 and 8, and track maps, Fig. 9 and 10).

Every function writes ``path`` and returns it. They draw on matplotlib figures of their own
(no pyplot, no change of matplotlib's backend), so they work headless and beside a window.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from . import physics


def _figure(figsize, dpi=110, **subplots):
    """A figure on an Agg canvas and its axes (``Figure.subplots(**subplots)``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(**subplots)


def excess_updraft_map(
    path: str | os.PathLike,
    *,
    jet_speed_mps: float = 8.5,
    slope_deg: float = 23.2,
    extent: tuple[float, float, float, float] | None = None,
    resolution_m: float = 0.02,
    config=None,
    wind_speed: float | None = None,
) -> str:
    """Write the side view of the excess updraft (m/s) over the ramp, with the ramp, the
    zero-throttle equilibria and the wind's direction, as a PNG.

    Args:
        path: The PNG to write.
        jet_speed_mps: The jet's speed, m/s (formerly ``wind_speed``).
        slope_deg: The ramp's slope, deg.
        extent: (x0, x1, z0, z1), tunnel frame, m (None: about the top edge).
        resolution_m: The grid's spacing, m.
        config: A configuration folder (None: the built-in configuration).

    Returns:
        The path written.
    """
    if wind_speed is not None:
        warnings.warn(
            "excess_updraft_map(): wind_speed is now jet_speed_mps", DeprecationWarning, 2
        )
        jet_speed_mps = wind_speed
    x_top, z_top = physics.ramp_top_edge(slope_deg, config)
    if extent is None:
        extent = (x_top - 1.5, min(0.0, x_top + 2.0), max(-0.2, z_top - 0.6), z_top + 1.8)
    x0, x1, z0, z1 = extent
    xs = np.arange(x0, x1 + 1e-9, resolution_m)
    zs = np.arange(z0, z1 + 1e-9, resolution_m)
    xg, zg = np.meshgrid(xs, zs)
    excess = physics.excess_updraft(
        xg, zg, jet_speed_mps=jet_speed_mps, slope_deg=slope_deg, config=config
    )
    u, w = physics.wind(xg, zg, jet_speed_mps=jet_speed_mps, slope_deg=slope_deg, config=config)
    eq = physics.soaring_equilibria(jet_speed_mps=jet_speed_mps, slope_deg=slope_deg, config=config)

    fig, ax = _figure((9, 6))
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
    from . import render

    hinge_x = render.tunnel(config).ramp_hinge_x_m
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
    ax.set_title(f"Excess updraft, jet {jet_speed_mps:.1f} m/s, slope {slope_deg:.1f} deg")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


TREND_CONDITIONS = ((8.5, 22.1), (8.5, 23.2), (8.5, 25.2), (9.8, 23.2))


def equilibria_trends(path: str | os.PathLike, *, conditions=TREND_CONDITIONS, config=None) -> str:
    """Write the stable zero-throttle equilibria of several (jet speed m/s, slope deg)
    conditions in one side view, each with its ramp (the paper's trends: the band against the jet
    speed and the slope), as a PNG. Returns the path."""
    fig, ax = _figure((9, 5))
    colors = ("tab:blue", "k", "tab:red", "tab:green", "tab:purple", "tab:orange")
    for i, (jet_speed_mps, slope_deg) in enumerate(conditions):
        color = colors[i % len(colors)]
        eq = physics.soaring_equilibria(
            jet_speed_mps=jet_speed_mps, slope_deg=slope_deg, config=config
        )
        stable = eq.stable.astype(bool)
        label = f"jet {jet_speed_mps:.1f} m/s, slope {slope_deg:.1f} deg"
        ax.plot(eq.x[stable], eq.z[stable], ".", color=color, ms=2.5, label=label)
        x_top, z_top = physics.ramp_top_edge(slope_deg, config)
        ax.plot([0.0, x_top], [0.0, z_top], "-", color=color, lw=1.5)
    ax.set_xlim(0.0, -3.5)  # the wind blows from left (nozzle side, +x) to right on the page
    ax.set_ylim(0.5, 2.5)
    ax.set_xlabel("x (m, upstream; nozzle exit at 0)")
    ax.set_ylabel("z (m, above the nozzle's lower lip)")
    ax.set_title("Stable zero-throttle equilibria (dots) and the ramp (lines)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


def glide_polar(path: str | os.PathLike, *, config=None) -> str:
    """Write the power-off glide polar (sink rate against airspeed) as a PNG."""
    v = np.linspace(7.0, 13.0, 241)
    sink = physics.sink_rate(v, config)
    fig, ax = _figure((6, 4))
    ax.plot(v, sink, "b-")
    ax.invert_yaxis()
    ax.set_xlabel("airspeed (m/s)")
    ax.set_ylabel("sink rate (m/s)")
    ax.set_title("Glide polar, power off (full-model trim)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


def propulsion_curves(path: str | os.PathLike, curves_csv: str | os.PathLike) -> str:
    """Write the propulsion's curves as a PNG: the propeller's coefficients against the advance
    ratio, and the steady thrust against the throttle command at each airspeed for both ESC drive
    modes and the ``curve`` model, from the CSV of ``cargo run --release -p aosoar-plant
    --example propulsion_curves [CONFIG_DIR]``. Returns the path."""
    import csv

    with open(curves_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    fig, (ax_c, ax_t) = _figure((11, 4.2), ncols=2)
    coeff = [r for r in rows if r["kind"] == "coefficients"]
    j = np.array([float(r["x"]) for r in coeff])
    ax_c.plot(j, [float(r["thrust_n"]) for r in coeff], "b-", label="$C_T$")
    ax_c.plot(j, [10 * float(r["torque_nm"]) for r in coeff], "r-", label="$10\\,C_Q$")
    ax_c.axhline(0.0, color="k", lw=0.5)
    ax_c.set(
        xlabel="advance ratio J = V / (n D)",
        title="propeller: blade elements, drag x windmilling factor",
    )
    ax_c.legend()
    styles = {"freewheeling": "-", "braking": "--", "": ":"}
    steady = [r for r in rows if r["kind"] == "steady"]
    speeds = sorted({float(r["airspeed_mps"]) for r in steady})
    colours = dict(zip(speeds, ["k", "tab:blue", "tab:orange", "tab:red"], strict=False))
    for model, drive in sorted({(r["model"], r["drive"]) for r in steady}):
        for v in speeds:
            sel = [r for r in steady if (r["model"], r["drive"]) == (model, drive)
                   and float(r["airspeed_mps"]) == v]  # fmt: skip
            ax_t.plot(
                [float(r["x"]) for r in sel],
                [float(r["thrust_n"]) for r in sel],
                styles.get(drive, ":"),
                color=colours.get(v, "gray"),
                lw=1.2,
                label=f"{model} {drive} {v:g} m/s".replace("  ", " "),
            )
    ax_t.axhline(0.0, color="k", lw=0.5)
    ax_t.set(xlabel="throttle command %", ylabel="steady thrust N", xlim=(0, 60), ylim=(-3, 5))
    ax_t.set_title(
        "steady thrust: chain freewheeling (solid), braking (dashed), curve (dotted)", fontsize=9
    )
    ax_t.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


def _log_columns(log, episode: int | None) -> dict[str, np.ndarray]:
    """The columns of ``log`` (a dict of columns, a ``FlightLog`` or a CSV/Parquet path), of one
    episode (default: the first in the log)."""
    from .flightlog import read_log

    if isinstance(log, (str, os.PathLike)):
        cols = read_log(log)
    elif hasattr(log, "columns") and not isinstance(log, dict):
        cols = log.columns
    else:
        cols = {k: np.asarray(v) for k, v in dict(log).items()}
    missing = [k for k in ("time", "x", "z", "jet_speed", "slope_deg") if k not in cols]
    if missing:
        raise ValueError(f"log: no column {', '.join(missing)}")
    if len(cols["time"]) == 0:
        raise ValueError("log: no rows")
    if "episode" in cols:
        episodes = np.unique(cols["episode"])
        chosen = episodes[0] if episode is None else episode
        keep = cols["episode"] == chosen
        if not keep.any():
            raise ValueError(f"episode: {episode} is not in the log (it has {episodes.tolist()})")
        cols = {k: np.asarray(v)[keep] for k, v in cols.items()}
    elif episode is not None:
        raise ValueError("episode: the log has no episode column")
    return cols


def _top_edges(slope_deg, config=None) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) of the ramp's top edge (m) for each slope (deg, to 0.001 deg) of a column."""
    values, inverse = np.unique(np.round(np.asarray(slope_deg, float), 3), return_inverse=True)
    edges = np.array([physics.ramp_top_edge(s, config) for s in values]).reshape(-1, 2)
    return edges[inverse, 0], edges[inverse, 1]


_CONDITIONS = {"jet_speed": "jet speed (m/s)", "slope_deg": "ramp slope (deg)"}


def time_series(
    log,
    path: str | os.PathLike,
    *,
    condition: str | None = None,
    episode: int | None = None,
    config=None,
) -> str:
    """Write the paper's time series (Fig. 6, 8) of a flight log as a PNG: stacked over time (s)
    the condition (``"jet_speed"``, m/s, or ``"slope_deg"``; None: whichever varies, both if
    both do), the position x and z relative to the ramp's top edge (m; x > 0 upstream of the
    edge) with the setpoint, and the throttle (%; a per-decision log gives each decision's mean):
    the command, and what the motor receives where that differs (the ``chain`` propulsion).

    ``log``: a dict of columns, a :class:`~aosoar_env.flightlog.FlightLog` or a CSV/Parquet path;
    ``episode``: which of its episodes (default: the first). Returns the path."""
    c = _log_columns(log, episode)
    if condition is None:
        conditions = [k for k in _CONDITIONS if np.ptp(c[k]) > 1e-9] or ["jet_speed"]
    elif condition in _CONDITIONS:
        conditions = [condition]
    else:
        raise ValueError(f"condition: {condition!r} is not 'jet_speed', 'slope_deg' or None")
    t = c["time"]
    x_edge, z_edge = _top_edges(c["slope_deg"], config)
    per_decision = "cost" in c
    draw = "steps-pre" if per_decision else "default"  # a decision's mean ends at its time

    n = len(conditions) + 3
    fig, axes = _figure((8, 1.6 * n + 0.7), nrows=n, sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, k in zip(axes, conditions, strict=False):
        ax.plot(t, c[k], "k-", lw=1.2)
        ax.set_ylabel(_CONDITIONS[k])
    ax_x, ax_z, ax_t = axes[len(conditions) :]
    for ax, name, edge in ((ax_x, "x", x_edge), (ax_z, "z", z_edge)):
        ax.plot(t, c[name] - edge, "b-", lw=1, label="aircraft")
        if f"setpoint_{name}" in c:
            ax.plot(t, c[f"setpoint_{name}"] - edge, "r--", lw=0.8, label="setpoint")
        ax.set_ylabel(f"{name} - {name}$_{{edge}}$ (m)")
    ax_x.legend(loc="upper right", fontsize=8)
    ax_t.plot(t, c["throttle_pct"], "k-", lw=1, drawstyle=draw, label="commanded")
    if "motor_throttle_pct" in c and not np.array_equal(c["motor_throttle_pct"], c["throttle_pct"]):
        ax_t.plot(t, c["motor_throttle_pct"], "m-", lw=0.8, drawstyle=draw, label="motor")
        ax_t.legend(loc="upper right", fontsize=8)
    if per_decision and "soared" in c and c["soared"].any():
        ax_t.fill_between(
            t,
            0,
            1,
            where=c["soared"].astype(bool),
            step="pre",
            transform=ax_t.get_xaxis_transform(),
            color="tab:green",
            alpha=0.2,
            lw=0,
            label="soared",
        )
        ax_t.legend(loc="upper right", fontsize=8)
    ax_t.set_ylabel("mean throttle (%)" if per_decision else "throttle (%)")
    ax_t.set_ylim(bottom=min(0.0, float(np.nanmin(c["throttle_pct"]))))
    ax_t.set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    episode_name = f", episode {int(c['episode'][0])}" if "episode" in c else ""
    fig.suptitle(f"Flight{episode_name}: position relative to the ramp's top edge")
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


def track_map(
    log,
    path: str | os.PathLike,
    *,
    time_range: tuple[float, float] | None = None,
    episode: int | None = None,
    resolution_m: float = 0.02,
    config=None,
) -> str:
    """Write the track of a flight log over the excess-updraft contours (m/s) of the conditions
    at the start of ``time_range`` (s, inclusive; default: the whole episode) as a PNG, side
    view as in :func:`excess_updraft_map`, with the start and the end marked (paper Fig. 9, 10).

    ``log`` and ``episode`` as for :func:`time_series`. Returns the path."""
    from . import render

    c = _log_columns(log, episode)
    if time_range is not None:
        t0, t1 = time_range
        # Half a tick of slack: the flight's clock sums 2 ms steps (600 s reads 599.9999999996).
        slack = 1e-3
        keep = (c["time"] >= t0 - slack) & (c["time"] <= t1 + slack)
        if not keep.any():
            raise ValueError(f"time_range: no rows between {t0} and {t1} s")
        c = {k: v[keep] for k, v in c.items()}
    t, x, z = c["time"], c["x"], c["z"]
    jet_speed_mps, slope_deg = float(c["jet_speed"][0]), float(c["slope_deg"][0])
    x_top, z_top = physics.ramp_top_edge(slope_deg, config)
    tunnel = render.tunnel(config)
    extent = (
        min(x.min(), x_top) - 0.4,
        min(max(x.max(), x_top) + 0.4, 0.3),
        max(min(z.min(), z_top) - 0.4, tunnel.floor_z),
        min(max(z.max(), z_top) + 0.4, tunnel.nozzle_height_m + 0.2),
    )
    xg, zg, excess = render.excess_grid(jet_speed_mps, slope_deg, extent, resolution_m, config)

    fig, ax = _figure((8, 6))
    levels = render.EXCESS_LEVELS
    cs = ax.contourf(
        xg, zg, np.clip(excess, levels[0], levels[-1]), levels=levels, cmap="RdBu_r", extend="both"
    )
    ax.contour(xg, zg, excess, levels=[0.0], colors="k", linewidths=0.6, linestyles=":")
    fig.colorbar(cs, ax=ax, label="excess updraft = updraft - sink rate (m/s)", shrink=0.8)
    ax.fill(
        *render.ramp_outline((x_top, z_top), tunnel.floor_z, tunnel.ramp_hinge_x_m).T,
        color="saddlebrown",
    )
    ax.axvspan(0.0, extent[1] + 1, color="0.55")  # the nozzle block
    if "setpoint_x" in c:
        ax.plot(c["setpoint_x"], c["setpoint_z"], "x", color="0.35", ms=4, label="setpoints")
    ax.plot(x, z, "k-", lw=0.8, label="track")
    ax.plot(x[0], z[0], "o", color="lime", mec="k", ms=9, label=f"start, t = {t[0]:.0f} s")
    ax.plot(x[-1], z[-1], "s", color="tab:red", mec="k", ms=7, label=f"end, t = {t[-1]:.0f} s")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.invert_xaxis()  # the wind blows from left (nozzle side, +x) to right on the page
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, upstream; nozzle exit at 0)")
    ax.set_ylabel("z (m, above the nozzle's lower lip)")
    ax.set_title(
        f"Track, t = {t[0]:.0f}-{t[-1]:.0f} s, over the excess updraft at"
        f" {jet_speed_mps:.2f} m/s, {slope_deg:.1f} deg",
        fontsize=10,
    )
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    return os.fspath(path)


def _on_grid(x, z, *values):
    """Scattered nodes of a regular grid as 2-D arrays (NaN where no node), with the axes."""
    xs, ix = np.unique(np.round(x, 6), return_inverse=True)
    zs, iz = np.unique(np.round(z, 6), return_inverse=True)
    out = []
    for v in values:
        a = np.full((len(zs), len(xs)), np.nan)
        a[iz, ix] = v
        out.append(a)
    return xs, zs, out


def wind_fit_figure(result, path: str) -> str:
    """A :class:`aosoar_env.wind_fit.FitResult` as a PNG: per field (rows), its speed (/ jet
    speed), the model's speed minus the field's (% of the field's) and flow angle minus the
    field's (deg), each before and after the fit, in the comparison box relative to the top
    edge."""
    rows = len(result.fields)
    fig, axes = _figure((17, 3.2 * rows), squeeze=False, nrows=rows, ncols=5)
    angle = lambda u, w: np.degrees(np.arctan2(w, -u))  # noqa: E731
    for r, (report, comp) in enumerate(zip(result.fields, result._comparisons, strict=True)):
        x, z, uf, wf = comp.points()
        ub, wb = comp.model({})
        ua, wa = comp.model(result.values)
        x_top, z_top = physics.ramp_top_edge(report.slope_deg, result.config)
        jet = report.jet_speed_mps
        sf = np.hypot(uf, wf)
        wrap = lambda d: (d + 180.0) % 360.0 - 180.0  # noqa: E731
        panels = [
            (sf / jet, "field speed / U", "viridis", (0.8, 1.8)),
            (100 * (np.hypot(ub, wb) - sf) / sf, "speed model - field, before (%)", "RdBu_r", 15),
            (100 * (np.hypot(ua, wa) - sf) / sf, "speed model - field, after (%)", "RdBu_r", 15),
            (wrap(angle(ub, wb) - angle(uf, wf)), "angle model - field, before (deg)", "RdBu_r", 8),
            (wrap(angle(ua, wa) - angle(uf, wf)), "angle model - field, after (deg)", "RdBu_r", 8),
        ]
        xs, zs, grids = _on_grid(x - x_top, z - z_top, *[p[0] for p in panels])
        for c, ((_, title, cmap, lim), g) in enumerate(zip(panels, grids, strict=True)):
            ax = axes[r][c]
            vmin, vmax = lim if isinstance(lim, tuple) else (-lim, lim)
            mesh = ax.pcolormesh(xs, zs, g, cmap=cmap, vmin=vmin, vmax=vmax, shading="nearest")
            fig.colorbar(mesh, ax=ax)
            ax.invert_xaxis()
            ax.set_aspect("equal")
            ax.set_title(title, fontsize=9)
            if c == 0:
                role = "fitted" if report.fitted else "check"
                ax.set_ylabel(
                    f"{os.path.basename(report.name)} ({role})\nabove the top edge (m)", fontsize=8
                )
            if r == rows - 1:
                ax.set_xlabel("ahead of the top edge (m, upstream)")
        b, a = report.before, report.after
        axes[r][4].text(
            0.02,
            0.02,
            f"before {b[0]:.2f} deg, {b[1]:.1f} %\nafter {a[0]:.2f} deg, {a[1]:.1f} %",
            transform=axes[r][4].transAxes,
            fontsize=8,
            va="bottom",
        )
    fig.tight_layout()
    fig.savefig(path)
    return path
