"""Where a policy's aircraft settles at each level of a task's schedule: the paper's observation
(Sec. IV-B) that "the soaring position moved frontward when the slope inclination increased, and
it moved backward again when the slope angle decreased", measured on the simulated flights.

    python -m aosoar_baselines.positions --policy aosearch --task slope_sweep --seeds 1000-1009

A level is a stretch of the flight with the jet speed and the slope constant (the steps of
``slope_sweep``; ``wind_sweep`` ramps its jet speed, so its levels are only its flat parts). Per
level, the aircraft's mean position over its last ``--window-s`` seconds (where it settled), in
the tunnel frame (x upstream, z up, m) and relative to the ramp's top edge, and the mean throttle;
then the mean and spread over the seeds, level by level.
"""

from __future__ import annotations

import argparse

import numpy as np

from .benchmark import fly_episode, parse_seeds


def levels(log: dict) -> list[tuple[int, int]]:
    """Index ranges [start, end) of the log's rows with constant jet speed and slope."""
    key = np.stack([log["jet_speed"], log["slope_deg"]], axis=1)
    change = np.flatnonzero(np.any(np.diff(key, axis=0) != 0.0, axis=1)) + 1
    bounds = np.concatenate([[0], change, [len(key)]])
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]


def settled(log: dict, window_s: float, config: str | None = None) -> list[dict]:
    """One row per level that lasts at least ``window_s`` (a ramp's every decision is a level of
    its own: left out): its conditions and the means over its last ``window_s`` seconds (the
    top edge of ``config``'s tunnel)."""
    from aosoar_env.physics import ramp_top_edge

    rows = []
    t = np.asarray(log["time"])
    for a, b in levels(log):
        if t[b - 1] - (t[a - 1] if a > 0 else 0.0) < window_s:
            continue
        last = a + np.flatnonzero(t[a:b] > t[b - 1] - window_s)  # the level's last window_s

        def mean(key, last=last):
            return float(np.mean(np.asarray(log[key])[last]))

        slope = float(log["slope_deg"][a])
        x_edge, z_edge = ramp_top_edge(slope, config)
        x, z = mean("x"), mean("z")
        rows.append(
            {
                "t_end_s": float(t[b - 1]),
                "jet_speed": float(log["jet_speed"][a]),
                "slope_deg": slope,
                "x": x,
                "z": z,
                "dx_edge": x - x_edge,
                "dz_edge": z - z_edge,
                "throttle_pct": mean("throttle_pct"),
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m aosoar_baselines.positions", description=__doc__)
    p.add_argument("--policy", default="aosearch", help="hold, random, aosearch, ppo, sac")
    p.add_argument("--task", default="slope_sweep", help="task name or .toml")
    p.add_argument("--seeds", default="1000-1009", help="e.g. 1000-1009 or 1,2,3")
    p.add_argument("--window-s", type=float, default=60.0, help="settled: the level's last s")
    p.add_argument("--config", help="configuration folder (a copy of configs/; default: it)")
    args = p.parse_args(argv)

    per_seed = []
    for seed in parse_seeds(args.seeds):
        run = fly_episode(args.policy, args.task, seed, config=args.config)
        if run["crashed"]:
            print(f"seed {seed}: {run['termination']} (left out)")
            continue
        per_seed.append(settled(run["log"], args.window_s, args.config))
    if not per_seed:
        print("no flight without a crash")
        return 1
    n_levels = min(len(s) for s in per_seed)
    print(
        f"{args.policy} on {args.task}, {len(per_seed)} seeds: where the aircraft settled (mean"
        f" over the last {args.window_s:.0f} s of each level; mean +- std over seeds)"
    )
    print(
        "  ends at  jet m/s  slope deg  x m             z m             dx edge  dz edge"
        "  throttle %  moved since the last level, per seed (min..max)"
    )
    for i in range(n_levels):
        col = {k: np.array([s[i][k] for s in per_seed]) for k in per_seed[0][i]}
        moved = ""
        if i > 0:
            dx = col["x"] - np.array([s[i - 1]["x"] for s in per_seed])
            dz = col["z"] - np.array([s[i - 1]["z"] for s in per_seed])
            moved = f"x {dx.min():+.3f}..{dx.max():+.3f} m, z {dz.min():+.3f}..{dz.max():+.3f} m"
        print(
            f"  {col['t_end_s'].mean():6.0f} s  {col['jet_speed'].mean():6.2f}  "
            f"{col['slope_deg'].mean():8.1f}  {col['x'].mean():+.3f} +- {col['x'].std():.3f}"
            f"  {col['z'].mean():.3f} +- {col['z'].std():.3f}  {col['dx_edge'].mean():+.3f}"
            f"   {col['dz_edge'].mean():+.3f}   {col['throttle_pct'].mean():8.2f}    {moved}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
