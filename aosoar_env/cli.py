"""The ``aosoar`` command line: fly an episode and log it, draw a map, run the benchmarks.

::

    aosoar fly --task wind_sweep --policy hold --out out/fly     # log + time series + track map
    aosoar fly --policy aosearch --per tick --every 10 --format parquet --out out/aosearch
    aosoar map --jet-speed 8.5 --slope-deg 23.2 --out out        # the excess-updraft map
    aosoar fit-wind FIELD.csv --slope-deg 21.3 --jet-speed 8.5 --out my_configs/wind.toml
    aosoar bench                                                 # env throughput
    aosoar bench --policies aosearch aosearch_ref --task default # the policies' benchmark

(``python -m aosoar_env.cli ...`` does the same before the ``aosoar`` script is installed.)

``hold`` and ``random`` are built in; the other policies and the policies' benchmark come from
installed distributions through entry points (:mod:`aosoar_env.policy`; the group
``aosoar_env.benchmarks`` for the benchmark): the ``aosoar-baselines`` distribution provides
``aosearch``, ``aosearch_ref``, ``ppo``, ``sac``, stable-baselines3 ``.zip`` files and the
benchmark.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

FORMATS = ("csv", "parquet")
# The entry-point group whose ``policies`` entry is the policies' benchmark:
# ``main(argv, prog=...) -> exit status`` (``aosoar bench --policies``).
BENCHMARKS = "aosoar_env.benchmarks"


def _policy_benchmark():
    """The installed policies' benchmark's ``main``, or None."""
    import importlib.metadata

    for ep in importlib.metadata.entry_points(group=BENCHMARKS, name="policies"):
        return ep.load()
    return None


def fly(
    task: str = "default",
    policy: str = "hold",
    seed: int = 0,
    out: str | os.PathLike = "out/fly",
    per: str = "decision",
    every: int = 1,
    fmt: str = "csv",
    progress: bool = True,
    frame: bool = False,
    **env_kwargs,
) -> dict:
    """Fly one episode of ``task`` with ``policy`` (a spec of
    :func:`aosoar_env.policy.make_policy`) from ``seed``; write into ``out`` the flight log
    (``flight.csv`` or ``flight.parquet``, ``per`` decision or tick, every ``every``-th), its
    time series (``time_series.png``) and track map (``track_map.png``) and, with ``frame``, the
    rendered side view at the end (``frame.png``). ``env_kwargs`` go to ``gym.make`` (e.g.
    ``horizon_s``, ``decision_period_s``, ``turbulence``, ``config``: a configuration folder,
    which the plots draw too).

    Returns the summary: ``mean_throttle_pct`` and ``mean_cost`` (over the decisions),
    ``first_soared_s`` (end time of the first decision that soared, s, or None), ``termination``
    (why it ended, or "horizon"), ``time_s`` (flown), ``decisions``, and the written ``paths``.
    """
    import gymnasium as gym

    import aosoar_env  # noqa: F401  (registers AOSoar-v0)

    from .flightlog import FlightLog
    from .plots import time_series, track_map
    from .policy import factory

    if fmt not in FORMATS:
        raise ValueError(f"fmt: {fmt!r} is not one of {', '.join(FORMATS)}")
    make_policy = factory(policy)  # an unknown policy raises before anything is written
    os.makedirs(out, exist_ok=True)
    render_mode = "rgb_array" if frame else None
    env = FlightLog(
        gym.make("AOSoar-v0", task=task, render_mode=render_mode, **env_kwargs), per, every
    )
    try:
        agent = make_policy(os.fspath(policy), env, seed=seed)
        obs, info = env.reset(seed=seed)
        horizon = env.unwrapped._core.horizon_s
        throttle, cost, first_soared = [], [], None
        done, first_step = False, True
        with _progress(horizon, f"{task}, {policy}", progress) as bar:
            while not done:
                action, _ = agent.predict(
                    obs, episode_start=np.array([first_step]), deterministic=True
                )
                obs, _reward, terminated, truncated, info = env.step(action)
                first_step, done = False, terminated or truncated
                throttle.append(info["throttle_pct"])
                cost.append(info["cost"])
                if info["soared"] and first_soared is None:
                    first_soared = float(info["time"])
                bar.update((horizon if truncated else min(info["time"], horizon)) - bar.n)

        paths = {}
        name = os.path.join(out, f"flight.{fmt}")
        paths["log"] = env.to_csv(name) if fmt == "csv" else env.to_parquet(name)
        config = env_kwargs.get("config")
        paths["time_series"] = time_series(
            env.columns, os.path.join(out, "time_series.png"), config=config
        )
        paths["track_map"] = track_map(
            env.columns, os.path.join(out, "track_map.png"), config=config
        )
        if frame:
            import matplotlib.image

            paths["frame"] = os.path.join(out, "frame.png")
            matplotlib.image.imsave(paths["frame"], env.render())
    finally:
        env.close()
    return dict(
        task=task,
        policy=policy,
        seed=seed,
        mean_throttle_pct=float(np.mean(throttle)),
        mean_cost=float(np.mean(cost)),
        first_soared_s=first_soared,
        termination=info["termination"] or "horizon",
        time_s=float(info["time"]),
        decisions=len(cost),
        paths=paths,
    )


def _progress(total_s: float, label: str, enabled: bool):
    """A tqdm bar over simulated time (s), drawn unless disabled."""
    from tqdm import tqdm

    return tqdm(
        total=total_s,
        desc=label,
        unit="s",
        unit_scale=False,
        disable=not enabled,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s simulated [{elapsed}]",
    )


def summary_line(s: dict) -> str:
    """One line of a :func:`fly` summary."""
    soared = "never" if s["first_soared_s"] is None else f"at {s['first_soared_s']:.0f} s"
    return (
        f"{s['task']} / {s['policy']} / seed {s['seed']}: {s['time_s']:.0f} s,"
        f" mean throttle {s['mean_throttle_pct']:.1f} %, mean cost {s['mean_cost']:.1f},"
        f" first soared {soared}, ended: {s['termination']}"
    )


def _positive(kind):
    def parse(text):
        value = kind(text)
        if not (value > 0 and math.isfinite(value)):
            raise argparse.ArgumentTypeError(f"{text} is not > 0")
        return value

    return parse


def _fit_wind(args) -> int:
    from .errors import AOSoarError
    from .wind_fit import fit_wind

    try:
        result = fit_wind(
            args.field,
            slope_deg=args.slope_deg,
            jet_speed_mps=args.jet_speed,
            parameters=args.params,
            check=[(p, float(s), float(u)) for p, s, u in args.check],
            max_evaluations=args.max_evaluations,
            config=args.config,
            progress=not args.quiet,
            guard=not args.no_guard,
            prior_weight=args.prior_weight,
        )
    except (ValueError, AOSoarError) as e:
        print(f"aosoar fit-wind: {e}", file=sys.stderr)
        return 2
    print(result.table())
    print(f"\n{result.evaluations} model solves; wrote {result.write_toml(args.out)}")
    plot = args.plot or os.path.join(os.path.dirname(args.out), "wind_fit.png")
    print(f"figure: {result.plot(plot)}")
    return 0


def parser() -> argparse.ArgumentParser:
    from .policy import describe

    p = argparse.ArgumentParser(
        prog="aosoar",
        description="AOSoar: fly, log and plot the simulated soaring MAV; benchmarks.",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    f = sub.add_parser("fly", help="fly one episode; write its log and plots")
    f.add_argument("--task", default="default", help="task name or .toml (default: default)")
    f.add_argument(
        "--policy",
        default="hold",
        help=f"{describe().replace('%', '%%')} (default: hold)",
    )
    f.add_argument("--seed", type=int, default=0, help="episode and policy seed (default: 0)")
    f.add_argument("--per", choices=("decision", "tick"), default="decision", help="log rows")
    f.add_argument(
        "--every",
        type=_positive(int),
        default=1,
        help="log every n-th decision (--per decision) or 500 Hz tick (--per tick)",
    )
    f.add_argument("--out", default="out/fly", help="output folder (default: out/fly)")
    f.add_argument("--format", choices=FORMATS, default="csv", help="log file format")
    f.add_argument("--horizon-s", type=_positive(float), help="episode length, s (task's)")
    f.add_argument("--decision-period-s", type=_positive(float), help="decision length, s")
    f.add_argument("--no-turbulence", action="store_true", help="fly in the mean wind")
    f.add_argument("--frame", action="store_true", help="also save the last frame (frame.png)")
    f.add_argument("--quiet", action="store_true", help="no progress bar")
    f.add_argument("--config", help="configuration folder (a copy of configs/; default: it)")

    m = sub.add_parser("map", help="write the excess-updraft map of a tunnel condition")
    m.add_argument(
        "--jet-speed",
        "--wind-speed",
        dest="jet_speed",
        type=_positive(float),
        default=8.5,
        help="jet speed, m/s (--wind-speed: its former name)",
    )
    m.add_argument("--slope-deg", type=float, default=23.2, help="ramp slope, deg")
    m.add_argument("--out", default="out", help="output folder or .png path (default: out)")
    m.add_argument("--config", help="configuration folder (a copy of configs/; default: it)")

    w = sub.add_parser(
        "fit-wind",
        help="fit the wind model's physical parameters to a gridded field; write a wind.toml",
        description="Fit the built-in wind model's physical parameters (hall pressure, nozzle"
        " boundary layer, mixing layers, separated region; docs/wind.md) to a CSV field, print"
        " the flow-angle and speed errors in the soaring box before and after (for the --check"
        " fields too), write the configuration's wind.toml with the fitted values to --out and"
        " a figure of the fields and their differences beside it.",
    )
    w.add_argument("field", help="CSV in the format of ../shared/data/ojf-cfd/")
    w.add_argument("--slope-deg", type=float, required=True, help="slope the field was made at")
    w.add_argument(
        "--jet-speed", type=_positive(float), required=True, help="jet speed it was made at, m/s"
    )
    w.add_argument(
        "--out", required=True, help="the wind.toml to write (e.g. my_configs/wind.toml)"
    )
    w.add_argument(
        "--check",
        nargs=3,
        action="append",
        default=[],
        metavar=("CSV", "SLOPE_DEG", "JET_SPEED"),
        help="another field to report before and after, not fitted (repeatable)",
    )
    w.add_argument("--params", nargs="+", help="parameters to fit (default: all of them)")
    w.add_argument(
        "--no-guard",
        action="store_true",
        help="let the fit worsen a --check field more than it improves the fitted one",
    )
    w.add_argument(
        "--max-evaluations", type=_positive(int), default=150, help="model solves at most"
    )
    w.add_argument(
        "--prior-weight",
        type=float,
        default=2.0,
        help="weight of the pull to the configured values (deg + %% per range squared; 0: none)",
    )
    w.add_argument("--plot", help="figure path (default: wind_fit.png beside --out)")
    w.add_argument("--config", help="configuration folder to start from (default: configs/)")
    w.add_argument("--quiet", action="store_true", help="no progress bar")

    b = sub.add_parser(
        "bench",
        help="env throughput (aosoar_env.throughput); with --policies, the policy benchmark",
        description="Without --policies: python -m aosoar_env.throughput with the other"
        " arguments (--decisions, --num-envs). With --policies [POLICY ...]: the policies'"
        " benchmark (python -m aosoar_baselines.benchmark, from the aosoar-baselines"
        " distribution) of those policies (all without names), with the other arguments passed"
        " on (e.g. --task, --seeds, --out, --jobs).",
    )
    b.add_argument("--policies", nargs="*", metavar="POLICY", help="run the policy benchmark")
    return p


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status."""
    p = parser()
    args, rest = p.parse_known_args(argv)
    if args.command == "bench":
        if args.policies is not None:
            benchmark = _policy_benchmark()
            if benchmark is None:
                print(
                    "aosoar bench --policies: no installed package provides the policies'"
                    f" benchmark (entry point {BENCHMARKS}:policies); it comes with the"
                    " aosoar-baselines distribution (pip install aosoar_baselines-*.whl, or"
                    " pip install -e ./baselines in the repository's checkout)",
                    file=sys.stderr,
                )
                return 2
            names = ["--policy", *args.policies] if args.policies else []
            return int(benchmark([*names, *rest], prog="aosoar bench --policies") or 0)
        from . import throughput

        return int(throughput.main(rest, prog="aosoar bench") or 0)
    if rest:
        p.error(f"unrecognized arguments: {' '.join(rest)}")

    if args.command == "fit-wind":
        return _fit_wind(args)

    if args.command == "map":
        from .plots import excess_updraft_map

        path = args.out
        if not path.lower().endswith(".png"):
            path = os.path.join(path, "excess_updraft_map.png")
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        try:
            print(
                excess_updraft_map(
                    path, jet_speed_mps=args.jet_speed, slope_deg=args.slope_deg, config=args.config
                )
            )
        except ValueError as e:
            print(f"aosoar map: {e}", file=sys.stderr)
            return 2
        return 0

    env_kwargs = {"turbulence": not args.no_turbulence}
    if args.config is not None:
        env_kwargs["config"] = args.config
    if args.horizon_s is not None:
        env_kwargs["horizon_s"] = args.horizon_s
    if args.decision_period_s is not None:
        env_kwargs["decision_period_s"] = args.decision_period_s
    try:
        s = fly(
            args.task,
            args.policy,
            args.seed,
            args.out,
            per=args.per,
            every=args.every,
            fmt=args.format,
            progress=not args.quiet,
            frame=args.frame,
            **env_kwargs,
        )
    except ValueError as e:
        print(f"aosoar fly: {e}", file=sys.stderr)
        return 2
    print(summary_line(s))
    for path in s["paths"].values():
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
