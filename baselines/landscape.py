"""The cost landscape a search sees: the closed loop's mean throttle (and AOSearch cost) holding
each setpoint of a grid around the ramp's top edge, with turbulence, after it settles.

    python -m aosoar_baselines.landscape --wind-speed 8.5 --slope-deg 23.2 --out out/landscape

Each grid point is one flight of ``--seconds`` (default 40 s; the first half is discarded) with
the paper's autopilot holding that setpoint (``aosoar_env.physics.fly``). Writes
``landscape.csv`` (dx, dz from the edge, m; mean throttle %, cost, end) and ``landscape.png``
(the throttle map with AOSearch's threshold, C = 43, drawn as a contour, and the zero-throttle
equilibria of the static model on top).
"""

from __future__ import annotations

import argparse
import csv
import os

import numpy as np


def landscape(
    wind_speed, slope_deg, dx, dz, seconds=40.0, seed=0, progress=True, config=None, task="default"
):
    """Mean throttle (%) and cost (``task``'s gains) over the second half of a hold at each
    (dx, dz) from the edge, in the configuration folder ``config``; NaN where the flight ended
    (crash, left the jet) or the setpoint was refused."""
    from tqdm import tqdm

    from aosoar_env import physics
    from aosoar_env.env import task_cost_gains

    gains = task_cost_gains(task, config)
    x_top, z_top = physics.ramp_top_edge(slope_deg, config)
    throttle = np.full((len(dz), len(dx)), np.nan)
    cost = np.full_like(throttle, np.nan)
    ends = np.full(throttle.shape, "", dtype=object)
    bar = tqdm(total=throttle.size, desc="setpoints", disable=not progress)
    for i, h in enumerate(dz):
        for j, d in enumerate(dx):
            bar.update()
            try:
                r = physics.fly(
                    [x_top + d, 0.0, z_top + h],
                    seconds,
                    jet_speed_mps=wind_speed,
                    slope_deg=slope_deg,
                    seed=seed,
                    every=10,
                    config=config,
                )
            except ValueError as e:
                ends[i, j] = f"refused: {e}"
                continue
            if r["end"] is not None:
                ends[i, j] = r["end"]
                continue
            late = r["time"] > seconds / 2
            thr = r["throttle_pct"][late]
            throttle[i, j] = thr.mean()
            terms = (
                thr.mean(),
                np.abs(r["vx"][late]).mean(),
                np.abs(r["vz"][late]).mean(),
                np.abs(r["q"][late]).mean(),
            )
            cost[i, j] = float(np.dot(gains, terms))
    bar.close()
    return throttle, cost, ends


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m aosoar_baselines.landscape",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--wind-speed", type=float, default=8.5)
    p.add_argument("--slope-deg", type=float, default=23.2)
    p.add_argument(
        "--dx",
        type=float,
        nargs=3,
        default=[-0.4, 1.6, 0.1],
        metavar=("FROM", "TO", "STEP"),
        help="m ahead of the top edge",
    )
    p.add_argument(
        "--dz",
        type=float,
        nargs=3,
        default=[0.2, 1.4, 0.1],
        metavar=("FROM", "TO", "STEP"),
        help="m above the top edge",
    )
    p.add_argument("--seconds", type=float, default=40.0)
    p.add_argument("--out", default="out/landscape")
    p.add_argument("--config", help="configuration folder (a copy of configs/; default: it)")
    p.add_argument("--task", default="default", help="whose cost gains weigh the cost")
    args = p.parse_args(argv)
    dx = np.arange(args.dx[0], args.dx[1] + 1e-9, args.dx[2])
    dz = np.arange(args.dz[0], args.dz[1] + 1e-9, args.dz[2])
    throttle, cost, ends = landscape(
        args.wind_speed,
        args.slope_deg,
        dx,
        dz,
        args.seconds,
        config=args.config,
        task=args.task,
    )
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "landscape.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["dx_m", "dz_m", "mean_throttle_pct", "cost", "end"])
        for i, h in enumerate(dz):
            for j, d in enumerate(dx):
                w.writerow(
                    [
                        f"{d:.3f}",
                        f"{h:.3f}",
                        f"{throttle[i, j]:.3f}",
                        f"{cost[i, j]:.2f}",
                        ends[i, j],
                    ]
                )
    png = plot(
        dx,
        dz,
        throttle,
        cost,
        ends,
        args.wind_speed,
        args.slope_deg,
        os.path.join(args.out, "landscape.png"),
        args.config,
    )
    print(f"wrote {png}")
    return 0


def plot(dx, dz, throttle, cost, ends, wind_speed, slope_deg, path, config=None):
    from matplotlib.figure import Figure

    from aosoar_env import physics

    from .aosearch import AOSearchConfig

    fig = Figure(figsize=(8, 5.5), dpi=110)
    ax = fig.subplots()
    mesh = ax.pcolormesh(dx, dz, throttle, cmap="viridis", vmin=0, vmax=25, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="mean throttle holding the setpoint (%)")
    threshold = AOSearchConfig.for_folder(config).threshold
    ax.contour(dx, dz, cost, levels=[threshold], colors="w", linewidths=1.5)
    ended = np.array([[bool(e) and not e.startswith("refused") for e in row] for row in ends])
    jj, ii = np.meshgrid(range(len(dx)), range(len(dz)))
    ax.plot(
        np.asarray(dx)[jj[ended]],
        np.asarray(dz)[ii[ended]],
        "rx",
        ms=5,
        label="flight ended (crash / left the jet)",
    )
    eq = physics.soaring_equilibria(jet_speed_mps=wind_speed, slope_deg=slope_deg, config=config)
    x_top, z_top = physics.ramp_top_edge(slope_deg, config)
    s = eq.stable.astype(bool)
    ax.plot(eq.x[s] - x_top, eq.z[s] - z_top, "k.", ms=2, label="zero-throttle equilibria")
    ax.set_xlim(dx[0] - 0.05, dx[-1] + 0.05)
    ax.set_ylim(dz[0] - 0.05, dz[-1] + 0.05)
    ax.invert_xaxis()
    ax.set_xlabel("setpoint ahead of the top edge (m, upstream)")
    ax.set_ylabel("setpoint above the top edge (m)")
    ax.set_title(
        f"Held throttle, jet {wind_speed} m/s, slope {slope_deg} deg;"
        f" white: AOSearch's threshold (C = {threshold:g})",
        fontsize=10,
    )
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    return path


if __name__ == "__main__":
    raise SystemExit(main())
