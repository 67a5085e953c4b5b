"""`make demo`: the main job end to end. AOSearch (the paper's Algorithm 1) flies ``wind_sweep``
(paper case 1: slope 23.2 deg, jet 8.5 -> 9.8 -> 8.5 m/s, 30 min) from the ~20 % standby
position; the demo prints the benchmark's summary row of that flight and its time to zero
throttle, and writes its log and the
paper-style figures (time series as Fig. 6, track over the excess-updraft map as Fig. 9), the
last rendered frame and, for reference, the glide polar and the excess-updraft map.

    python -m aosoar_baselines.demo --out out      # what `make demo` runs
"""

from __future__ import annotations

import argparse
import os


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aosoar_baselines.demo", description=__doc__)
    parser.add_argument("--out", default="out", help="folder for the log and the figures")
    parser.add_argument("--task", default="wind_sweep")
    parser.add_argument("--policy", default="aosearch")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    from aosoar_env import cli, physics, plots
    from aosoar_env.flightlog import read_log

    from . import benchmark

    flight = cli.fly(args.task, args.policy, args.seed, args.out, frame=True, progress=True)
    log = read_log(flight["paths"]["log"])
    termination = flight["termination"]
    row = {"policy": args.policy, "task": args.task, "seed": args.seed}
    ended = None if termination == "horizon" else termination
    row.update(benchmark.episode_metrics(log, ended, args.task))
    print()
    print(benchmark.summarize([row]))
    zero = row["time_to_zero_throttle_s"]
    print(
        "time to zero throttle (the first decision the motor receives < 1 %): "
        + (f"{zero:.0f} s" if zero == zero else "not reached")
        + " after the search start (paper, case 1: 185 s)"
    )
    x_top, z_top = physics.ramp_top_edge(23.2)
    print(f"top edge of the ramp at 23.2 deg: x = {x_top:.2f} m, z = {z_top:.2f} m (tunnel frame)")
    paths = dict(flight["paths"])
    paths["glide_polar"] = plots.glide_polar(os.path.join(args.out, "glide_polar.png"))
    paths["excess_updraft_map"] = plots.excess_updraft_map(
        os.path.join(args.out, "excess_updraft_map.png"), jet_speed_mps=8.5, slope_deg=23.2
    )
    for name, path in paths.items():
        print(f"wrote {path}  ({name})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
