"""`make demo`: the plant's main figures — the glide polar, the bare-jet trim and the
excess-updraft map of the default tunnel (8.5 m/s, 23.2 deg)."""

from __future__ import annotations

import argparse
import os

import numpy as np

from . import physics, plots


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m aosoar_env.demo", description=__doc__)
    parser.add_argument("--out", default="out", help="folder for the figures")
    parser.add_argument("--wind-speed", type=float, default=8.5, help="jet speed, m/s")
    parser.add_argument("--slope-deg", type=float, default=23.2, help="ramp slope, deg")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    print("Glide polar (power off, still air, full-model trim)")
    print(f"{'airspeed m/s':>13} {'sink m/s':>9} {'L/D':>6}")
    for v in np.arange(7.5, 12.01, 0.25):
        s = float(physics.sink_rate(v))
        print(f"{v:13.2f} {s:9.3f} {v / s if s > 0 else float('nan'):6.2f}")
    level = physics.trim(8.5, gamma_deg=0.0)
    print(
        f"\nHolding position in the bare jet at 8.5 m/s: throttle {level['throttle_pct']:.1f} %,"
        f" pitch {level['pitch_deg']:.1f} deg, elevator {level['elevator_deg']:.1f} deg"
    )
    eq = physics.soaring_equilibria(wind_speed=args.wind_speed, slope_deg=args.slope_deg)
    x_top, z_top = physics.ramp_top_edge(args.slope_deg)
    stable = eq.stable.astype(bool)
    print(
        f"\nZero-throttle equilibria at {args.wind_speed} m/s, {args.slope_deg} deg:"
        f" {stable.sum()} stable points; top edge at x={x_top:.2f}, z={z_top:.2f} m"
    )
    # The soaring window of issue #2: 1 m behind to 1.5 m ahead of the edge, up to 1.5 m above it.
    dx, dz = eq.x - x_top, eq.z - z_top
    window = stable & (dx >= -1.0) & (dx <= 1.5) & (dz >= 0.0) & (dz <= 1.5)
    if window.any():
        print(
            f"  {window.sum()} of them within 1 m behind to 1.5 m ahead of the edge and 1.5 m"
            f" above it: x from {dx[window].min():+.2f} to {dx[window].max():+.2f} m,"
            f" z from {dz[window].min():+.2f} to {dz[window].max():+.2f} m relative to the edge"
        )
    polar_png = plots.glide_polar(os.path.join(args.out, "glide_polar.png"))
    map_png = plots.excess_updraft_map(
        os.path.join(args.out, "excess_updraft_map.png"),
        wind_speed=args.wind_speed,
        slope_deg=args.slope_deg,
    )
    print(f"\nwrote {polar_png}\nwrote {map_png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
