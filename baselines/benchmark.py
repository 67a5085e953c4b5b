"""The benchmark: policies against tasks over seeds, the same metrics for every policy.

    python -m aosoar_baselines.benchmark                 # everything, seeds 1000-1009
    python -m aosoar_baselines.benchmark --policy aosearch --task wind_sweep --seeds 0-2 \
        --out out/bench
    python -m aosoar_baselines.benchmark --policy aosearch aosearch_ref --task default --seeds 1000
    aosoar bench --policies aosearch --task default --seeds 1000   # through the aosoar command

The policies (``--policy``; default all of them): ``aosearch`` (the paper's Algorithm 1, or the
variant ``configs/aosearch.toml`` selects), ``aosearch_ref`` (the reference implementation's later
AOSearch variant, docs/aosearch.md), ``ppo``, ``sac`` (the trained models; they need
stable-baselines3), ``random``, ``hold``, another kept model by its name (``sac_cfd_21``: SAC
trained in the CFD field) or a stable-baselines3 ``.zip``.

Each episode is one single ``AOSoar-v0`` env (``--jobs`` processes run episodes in parallel) flown
by a policy from :func:`aosoar_baselines.policies.make_policy`, seeded with the episode's seed. Per
episode (one row of ``results.csv``):

* ``mean_throttle_pct``: the commanded throttle over the flight; ``soaring_throttle_pct``: over
  the soaring part, from the first zero-throttle soaring to the end; ``mean_motor_throttle_pct``
  and ``soaring_motor_throttle_pct``: the same of the throttle reaching the motor (after the ESC's
  start threshold; with the built-in ``curve`` propulsion the command's lag only);
* ``time_to_zero_throttle_s``: from the search start to the end of the first decision whose mean
  motor throttle is below 1 % (the paper's "time to zero throttle");
* ``time_to_soaring_s``: from the search start (the episode's start, at the standby position) to
  the first zero-throttle soaring: mean throttle below 1 % for at least 10 s;
* ``time_to_threshold_s`` and ``threshold_throttle_pct``: from the search start to the end of the
  first decision whose cost is under AOSearch's threshold (``configs/aosearch.toml``: 43; for
  ``aosearch_ref`` its variant's, 50), where AOSearch stops searching, and that decision's mean
  throttle (the env's cost, with the pitch rate, for every policy: the reference variant weighs
  the pitch increment instead, so its own cost can fall on the other side of its threshold);
* ``soaring_fraction``: the share of time in decisions with mean throttle below 1 %;
* ``soaring_onsets``: how many stretches of zero-throttle soaring (at least 10 s each) it flew,
  i.e. how often it started soaring again after not soaring (throttle flickering around 1 % at
  one spot counts each time);
* ``new_spots``: how many of those stretches began at a new spot after the conditions changed:
  the setpoint at least one smallest search step (``configs/aosearch.toml``: 0.05 m) from where
  the previous stretch ended, and the jet speed or the slope changed since that stretch began
  (more than 0.05 m/s or 0.05 deg). This is "searches again and finds a new spot";
* ``mean_cost``: the AOSearch cost averaged over the decisions; ``crashed`` and ``termination``;
* ``mean_equilibrium_distance_m`` / ``final_equilibrium_distance_m``: the distance from the aircraft
  to the nearest stable zero-throttle equilibrium of the current conditions in the task's wind
  (``aosoar_env.physics.soaring_equilibria``) inside the task's search region (the box where
  setpoints can be put, relative to the ramp's top edge; ``soaring_equilibria`` also returns
  points above the nozzle's upper lip that no setpoint reaches), mean over the flight and at
  its end;
* ``final_x_from_edge_m`` / ``final_z_above_edge_m``: where the aircraft was at the end, ahead
  of (upstream) and above the ramp's top edge.

A crashed episode's metrics cover the time it flew, and its stretches of soaring count as they
were; the crash itself is in ``crashed`` (and its penalty in the env's reward, not in
``mean_cost``). Summary cells that exist only for some seeds (throttle while soaring, time to
soaring, time to the threshold) give the number of seeds they average.

Writes ``results.csv``, ``summary.md`` (mean and spread over seeds) and, for one seed per policy
and task (``--figure-seed``), the paper-style figures.
"""

from __future__ import annotations

import argparse
import csv
import functools
import multiprocessing as mp
import os
import time

import numpy as np

from aosoar_env.policy import BUILT_IN

from .policies import NAMES

# The policies in the order of the summary's rows: this package's, then the env's two
# references from the other end (random, then hold).
POLICIES = (*(n for n in NAMES if n not in BUILT_IN), *reversed(BUILT_IN))
TASKS = ("default", "wind_sweep", "slope_sweep")
SOARED_PCT = 1.0  # zero-throttle soaring is mean throttle < 1 % (logs without the
# env's own ``soared`` column; the env flags it with its task's ``soared_throttle_pct``, 1 %) ...
SOARED_FOR_S = 10.0  # ... for at least 10 s
FIELDS = (
    "policy", "task", "seed", "duration_s", "mean_throttle_pct", "soaring_throttle_pct",
    "mean_motor_throttle_pct", "soaring_motor_throttle_pct", "time_to_zero_throttle_s",
    "time_to_soaring_s", "time_to_threshold_s", "threshold_throttle_pct", "soaring_fraction",
    "soaring_onsets", "new_spots", "mean_cost", "crashed",
    "termination", "mean_equilibrium_distance_m", "final_equilibrium_distance_m",
    "final_x_from_edge_m", "final_z_above_edge_m", "jet_speed_start", "slope_deg_start",
)  # fmt: skip


def task_label(task: str) -> str:
    """A task's name as a file-name part: a TOML path (``--task tasks/gusty.toml``) by its stem."""
    if task.endswith(".toml") or os.sep in task:
        return os.path.splitext(os.path.basename(task))[0]
    return task


def parse_seeds(text: str) -> list[int]:
    """``"0-9"``, ``"3"``, ``"100,101,105-107"`` -> a list of seeds."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part[1:]:
            a, b = part.split("-", 1)
            if int(b) < int(a):
                raise ValueError(f"seeds: empty range {part!r}")
            seeds += range(int(a), int(b) + 1)
        elif part:
            seeds.append(int(part))
    if not seeds:
        raise ValueError(f"seeds: {text!r} names no seed")
    return seeds


@functools.lru_cache(maxsize=256)
def _equilibria(
    jet_speed: float,
    slope_deg: float,
    region_from_edge,
    config: str | None = None,
    task: str | None = None,
) -> np.ndarray:
    from aosoar_env import physics

    eq = physics.soaring_equilibria(
        wind_speed=jet_speed, slope_deg=slope_deg, config=config, task=task
    )
    keep = eq.stable.astype(bool)
    if region_from_edge is not None:
        (x0, x1), (z0, z1) = region_from_edge
        x_top, z_top = physics.ramp_top_edge(slope_deg, config=config)
        dx, dz = eq.x - x_top, eq.z - z_top
        keep &= (dx >= x0) & (dx <= x1) & (dz >= z0) & (dz <= z1)
    return np.column_stack([eq.x[keep], eq.z[keep]])


@functools.lru_cache(maxsize=16)
def task_region(task: str, config: str | None = None):
    """A task's search region relative to the ramp's top edge, ((x0, x1), (z0, z1)) in m."""
    from aosoar_env import _core

    return _core.task_settings(task, config)[0]


def equilibrium_distance(
    x: float,
    z: float,
    jet_speed: float,
    slope_deg: float,
    region_from_edge=None,
    config: str | None = None,
    task: str | None = None,
) -> float:
    """Distance (m) from (x, z) to the nearest stable zero-throttle equilibrium (inside
    ``region_from_edge``, if given) in ``task``'s wind (None: the wind model), the conditions
    rounded to 0.05 m/s and 0.05 deg (the band moves by about a centimetre in between)."""
    points = _equilibria(
        round(jet_speed * 20) / 20, round(slope_deg * 20) / 20, region_from_edge, config, task
    )
    if len(points) == 0:
        return float("nan")
    return float(np.min(np.hypot(points[:, 0] - x, points[:, 1] - z)))


def write_results(rows: list[dict], out: str) -> None:
    """``results.csv`` (one row per episode, sorted by task, policy, seed) and ``summary.md``
    into the folder ``out``."""
    rows = sorted(rows, key=lambda r: (r["task"], r["policy"], r["seed"]))
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(summarize(rows))


def fly_episode(
    policy,
    task: str,
    seed: int,
    policy_cache: dict | None = None,
    config: str | None = None,
) -> dict:
    """Fly one episode (in the configuration folder ``config``, default the built-in one) with
    ``policy``: a name for :func:`make_policy`, or a policy itself (``predict`` as SB3's);
    returns the per-decision log (numpy columns) and its termination."""
    import gymnasium as gym

    import aosoar_env  # noqa: F401
    from aosoar_env.flightlog import FlightLog

    from .policies import make_policy

    env = FlightLog(gym.make("AOSoar-v0", task=task, config=config).unwrapped, per="decision")
    obs, info = env.reset(seed=seed)
    if not isinstance(policy, str):
        agent = policy
    elif policy in ("ppo", "sac") and policy_cache is not None:
        agent = policy_cache.setdefault(policy, make_policy(policy, env, seed=seed))
    else:
        agent = make_policy(policy, env, seed=seed)
    first, done = True, False
    while not done:
        action, _ = agent.predict(obs, episode_start=np.array([first]), deterministic=True)
        first = False
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    env.close()
    termination = info["termination"]
    return {"log": env.columns, "termination": termination, "crashed": termination is not None}


@functools.cache
def _aosearch(config: str | None = None, variant: str | None = None) -> tuple[float, float]:
    """AOSearch's threshold and its smallest step (m), from ``config``'s ``aosearch.toml`` if
    it has one: those of ``variant``, by default the one the file selects."""
    from .aosearch import AOSearchConfig

    c = AOSearchConfig.for_folder(config, variant)
    return c.threshold, min(c.step_m)


def _variant_of(policy: str | None) -> str | None:
    """The AOSearch variant whose threshold a policy's metrics use (None: the file's)."""
    from .aosearch import AOSEARCH_VARIANTS

    return AOSEARCH_VARIANTS.get(policy)


# A change of conditions, for ``new_spots``: the rounding of the equilibria's cache.
CHANGED_JET_MPS, CHANGED_SLOPE_DEG = 0.05, 0.05


def soaring_stretches(t: np.ndarray, soaring: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) decision of each run of soaring decisions lasting at least 10 s (a lone
    5 s soaring decision is not one)."""
    dt = np.diff(np.concatenate([[0.0], t]))
    out, start, length = [], None, 0.0
    for k in range(len(t) + 1):
        if k < len(t) and soaring[k]:
            if start is None:
                start, length = k, 0.0
            length += dt[k]
            continue
        if start is not None and length >= SOARED_FOR_S - 1e-9:
            out.append((start, k - 1))
        start = None
    return out


def new_spots(log: dict, stretches: list[tuple[int, int]], min_move_m: float) -> int:
    """How many stretches began at a new spot after the conditions changed (module doc)."""
    count = 0
    for (a0, a1), (b0, _) in zip(stretches[:-1], stretches[1:], strict=True):
        moved = np.hypot(
            log["setpoint_x"][b0] - log["setpoint_x"][a1],
            log["setpoint_z"][b0] - log["setpoint_z"][a1],
        )
        changed = (
            abs(log["jet_speed"][b0] - log["jet_speed"][a0]) > CHANGED_JET_MPS
            or abs(log["slope_deg"][b0] - log["slope_deg"][a0]) > CHANGED_SLOPE_DEG
        )
        count += bool(moved >= min_move_m - 1e-9 and changed)
    return count


def episode_metrics(
    log: dict,
    termination: str | None,
    task: str | None = None,
    config: str | None = None,
    policy: str | None = None,
) -> dict:
    """The benchmark's per-episode metrics from a per-decision log (see the module's doc);
    ``task`` bounds the equilibria to its search region; ``config`` is the configuration folder
    the episode was flown in (its equilibria, its AOSearch threshold); ``policy`` the policy
    that flew it (``aosearch_ref``: its variant's threshold)."""
    t = log["time"]
    dt = np.diff(np.concatenate([[0.0], t]))
    throttle = log["throttle_pct"]
    motor = log["motor_throttle_pct"] if "motor_throttle_pct" in log else throttle
    soaring = np.asarray(log["soared"], bool) if "soared" in log else motor < SOARED_PCT
    threshold, min_step_m = _aosearch(config, _variant_of(policy))
    stretches = soaring_stretches(t, soaring)
    start_soar = stretches[0][0] if stretches else None
    region = task_region(task, config) if task is not None else None
    dist = np.array(
        [
            equilibrium_distance(x, z, v, s, region, config, task)
            for x, z, v, s in zip(
                log["x"], log["z"], log["jet_speed"], log["slope_deg"], strict=True
            )
        ]
    )
    duration = float(t[-1]) if len(t) else 0.0
    weights = dt / dt.sum() if dt.sum() > 0 else dt
    m = {
        "duration_s": duration,
        "mean_throttle_pct": float(np.sum(weights * throttle)),
        "soaring_throttle_pct": float("nan"),
        "mean_motor_throttle_pct": float(np.sum(weights * motor)),
        "soaring_motor_throttle_pct": float("nan"),
        "time_to_zero_throttle_s": float("nan"),
        "time_to_soaring_s": float("nan"),
        "time_to_threshold_s": float("nan"),
        "threshold_throttle_pct": float("nan"),
        "soaring_fraction": float(np.sum(weights * soaring)),
        "soaring_onsets": len(stretches),
        "new_spots": new_spots(log, stretches, min_step_m),
        "mean_cost": float(np.sum(weights * log["cost"])),
        "crashed": int(termination is not None),
        "termination": termination or "",
        "mean_equilibrium_distance_m": float(np.nanmean(dist)) if len(dist) else float("nan"),
        "final_equilibrium_distance_m": float(dist[-1]) if len(dist) else float("nan"),
        "final_x_from_edge_m": float("nan"),
        "final_z_above_edge_m": float("nan"),
        "jet_speed_start": float(log["jet_speed"][0]) if len(t) else float("nan"),
        "slope_deg_start": float(log["slope_deg"][0]) if len(t) else float("nan"),
    }
    # A decision the flight ended in does not count: its mean is of a wreck's last seconds.
    flown = np.ones(len(t), bool)
    if termination is not None and len(t):
        flown[-1] = False
    if len(t):
        from aosoar_env import physics

        x_top, z_top = physics.ramp_top_edge(float(log["slope_deg"][-1]), config)
        m["final_x_from_edge_m"] = float(log["x"][-1] - x_top)
        m["final_z_above_edge_m"] = float(log["z"][-1] - z_top)
    zero = np.flatnonzero(soaring & flown)
    if len(zero):
        m["time_to_zero_throttle_s"] = float(t[zero[0]])
    under = np.flatnonzero(np.asarray(log["cost"]) < threshold)
    if len(under):
        m["time_to_threshold_s"] = float(t[under[0]])
        m["threshold_throttle_pct"] = float(throttle[under[0]])
    if start_soar is not None:
        # The stretch begins where the decision before it ended.
        m["time_to_soaring_s"] = float(t[start_soar] - dt[start_soar])
        part = slice(start_soar, None)
        m["soaring_throttle_pct"] = float(np.sum(dt[part] * throttle[part]) / np.sum(dt[part]))
        m["soaring_motor_throttle_pct"] = float(np.sum(dt[part] * motor[part]) / np.sum(dt[part]))
    return m


_WORKER_CACHE: dict = {}


def _run(job: tuple[str, str, int, str | None]) -> dict:
    policy, task, seed, config = job
    ep = fly_episode(policy, task, seed, _WORKER_CACHE, config)
    row = {"policy": policy, "task": task, "seed": seed}
    row.update(episode_metrics(ep["log"], ep["termination"], task, config, policy))
    return {"row": row, "log": ep["log"]}


def _init_worker() -> None:
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass


def summarize(rows: list[dict]) -> str:
    """A markdown table: per policy and task, mean and standard deviation over the seeds."""

    def ms(values, fmt="{:.2f}"):
        v = np.array([x for x in values if np.isfinite(x)], dtype=float)
        if len(v) == 0:
            return "-"
        if len(v) == 1:
            return fmt.format(v[0])
        return f"{fmt.format(v.mean())} ± {fmt.format(v.std(ddof=1))}"

    lines = [
        "| policy | task | seeds | mean throttle % | throttle % while soaring, commanded / motor"
        " (seeds) | time to zero throttle s, median (seeds) | time to"
        " soaring s (soared/seeds) | time to cost < threshold s (throttle there %; seeds)"
        " | soaring fraction"
        " | mean cost | crashes | distance to equilibrium in the region m |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    keys = sorted(
        {(r["policy"], r["task"]) for r in rows},
        key=lambda k: (
            TASKS.index(k[1]) if k[1] in TASKS else 99,
            POLICIES.index(k[0]) if k[0] in POLICIES else 99,
        ),
    )
    for policy, task in keys:
        rs = [r for r in rows if r["policy"] == policy and r["task"] == task]
        soared = [r for r in rs if np.isfinite(r["time_to_soaring_s"])]

        def col(key, fmt="{:.2f}", rs=rs):
            return ms([r[key] for r in rs], fmt)

        def median(key, rs=rs):
            v = [r[key] for r in rs if np.isfinite(r[key])]
            return f"{np.median(v):.0f}" if v else "-"

        def of_seeds(key, rs=rs):
            # How many seeds a cell that exists only for some averages.
            return f"{sum(np.isfinite(r[key]) for r in rs)}/{len(rs)}"

        reached = of_seeds("time_to_threshold_s")
        cells = [
            policy,
            task,
            str(len(rs)),
            col("mean_throttle_pct"),
            f"{col('soaring_throttle_pct')} / {col('soaring_motor_throttle_pct')}"
            f" ({of_seeds('soaring_throttle_pct')})",
            f"{median('time_to_zero_throttle_s')} ({of_seeds('time_to_zero_throttle_s')})",
            f"{col('time_to_soaring_s', '{:.0f}')} ({len(soared)}/{len(rs)})",
            f"{col('time_to_threshold_s', '{:.0f}')} ({col('threshold_throttle_pct', '{:.1f}')};"
            f" {reached})",
            col("soaring_fraction"),
            col("mean_cost", "{:.1f}"),
            str(sum(r["crashed"] for r in rs)),
            col("mean_equilibrium_distance_m"),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_figures(log: dict, out: str, stem: str, config: str | None = None) -> list[str]:
    """The paper-style figures of one episode (time series; track over the excess-updraft map)
    in the tunnel of ``config``."""
    from aosoar_env import plots

    return [
        plots.time_series(log, os.path.join(out, f"{stem}_time_series.png"), config=config),
        plots.track_map(log, os.path.join(out, f"{stem}_track.png"), config=config),
    ]


def checks(rows: list[dict]) -> list[tuple[str, str, bool | None]]:
    """The reproduction's targets, evaluated on the rows: (what, measured, met). None: not run,
    or reported without a target."""
    out = []

    def of(policy, task):
        return [r for r in rows if r["policy"] == policy and r["task"] == task]

    # The reference variant's rows are evaluated too, when it was run.
    searches = (("aosearch", "AOSearch", ""), ("aosearch_ref", "AOSearch's reference variant",
                                               "aosearch_ref, "))  # fmt: skip
    for policy, name, prefix in searches:
        for task in ("wind_sweep", "slope_sweep"):
            rs = of(policy, task)
            if not rs:
                if policy == "aosearch":
                    out.append((f"{name} on {task}", "not run", None))
                continue
            at = prefix + task
            soared = [r for r in rs if np.isfinite(r["time_to_soaring_s"])]
            out.append(
                (f"{name} reaches zero-throttle soaring on {task}",
                 f"{len(soared)}/{len(rs)} seeds", len(soared) == len(rs))
            )  # fmt: skip
            thr = [r["soaring_throttle_pct"] for r in soared]
            motor = [r["soaring_motor_throttle_pct"] for r in soared]
            out.append(
                (f"{at}: mean throttle while soaring <= 1 %, commanded and motor (paper 0.25 %)",
                 f"commanded mean {np.mean(thr):.2f} % (worst seed {np.max(thr):.2f} %), motor "
                 f"mean {np.mean(motor):.2f} % (worst {np.max(motor):.2f} %; seeds that soared)"
                 if thr else "-",
                 bool(thr) and max(np.max(thr), np.max(motor)) <= 1.0)
            )  # fmt: skip
            # Median over all seeds, a seed that never got there counting as never (inf).
            tz = [r["time_to_zero_throttle_s"] for r in rs]
            med = float(np.median([x if np.isfinite(x) else np.inf for x in tz]))
            out.append(
                (f"{at}: median time to zero throttle (first decision with motor throttle < 1 %) "
                 f"<= 370 s (paper {185 if task == 'wind_sweep' else 132} s)",
                 f"median {med:.0f} s ({sum(np.isfinite(x) for x in tz)}/{len(rs)} seeds)",
                 med <= 370.0)
            )  # fmt: skip
            again = sum(r["new_spots"] >= 1 for r in rs)
            out.append(
                (f"{at}: searches again and soars at a new spot after the conditions change "
                 f"(>= 0.05 m from the last spot; target >= half the seeds on wind_sweep)",
                 f"{again}/{len(rs)} seeds",
                 2 * again >= len(rs) if task == "wind_sweep" else None)
            )  # fmt: skip
            crashes = sum(r["crashed"] for r in rs)
            out.append((f"{at}: no crashes", f"{crashes} crashes in {len(rs)} seeds", crashes == 0))
    base = of("aosearch", "default")
    for agent in ("ppo", "sac"):
        rs = of(agent, "default")
        if not (rs and base):
            continue
        a_cost, b_cost = (
            np.mean([r["mean_cost"] for r in rs]),
            np.mean([r["mean_cost"] for r in base]),
        )

        def tts(rows_):
            # Median over all seeds, a seed that never soared counting as never (inf).
            v = [r["time_to_soaring_s"] for r in rows_]
            return float(np.median([x if np.isfinite(x) else np.inf for x in v]))

        out.append(
            (f"{agent} beats AOSearch on default (lower mean cost, earlier soaring)",
             f"cost {a_cost:.1f} vs {b_cost:.1f}; median time to soaring {tts(rs):.0f} vs "
             f"{tts(base):.0f} s", bool(a_cost < b_cost and tts(rs) < tts(base)))
        )  # fmt: skip
    return out


def _versions() -> str:
    """The versions of the libraries a benchmark's numbers depend on."""
    import importlib.metadata as md
    import platform

    names = ("numpy", "gymnasium", "stable-baselines3", "torch")
    return ", ".join(
        [f"Python {platform.python_version()}"] + [f"{n} {md.version(n)}" for n in names]
    )


def write_doc(rows, path: str, out: str, command: str, figure_seed: int) -> str:
    """docs/benchmark.md: the command, the table, the targets, the figures (copied beside it)."""
    import datetime
    import shutil

    img = os.path.join(os.path.dirname(path), "img", "benchmark")
    os.makedirs(img, exist_ok=True)
    figures = sorted(f for f in os.listdir(out) if f.endswith(".png"))
    for f in figures:
        shutil.copy(os.path.join(out, f), os.path.join(img, f))
    lines = [
        "# Benchmark: AOSearch against learned agents",
        "",
        "Generated by the benchmark itself (`baselines/benchmark.py`, `--doc`): do not edit.",
        f"Command: `{command}` ({datetime.date.today().isoformat()}). Metrics are defined in the",
        "module's docstring; each row is the mean ± standard deviation over the seeds. Seeds",
        "1000 and up are held out: training (`baselines/train.py`) starts its envs on seeds 0-7",
        "and draws the later episodes' seeds from those. How AOSearch behaves in this tunnel, and",
        "why: [aosearch.md](aosearch.md). The same policies in the CFD field and in the model",
        "under the same conditions, and trained in one and flown in the other:",
        "[sim-to-sim.md](sim-to-sim.md).",
        "",
        f"Libraries: {_versions()}. The learned policies' flights depend on these libraries'",
        "arithmetic in its last bits, which a flight in turbulence amplifies: between two installs",
        "of them, the env unchanged, their rows moved by up to a few hundredths (0.03 % throttle,",
        "0.3 in cost); AOSearch's, hold's and random's rows stayed the same to the last digit.",
        "",
        summarize(rows),
        "## The issue's targets, evaluated on these rows",
        "",
        "| target | measured | met |",
        "| --- | --- | --- |",
    ]
    for what, measured, met in checks(rows):
        lines.append(
            f"| {what} | {measured} | {'-' if met is None else ('yes' if met else 'no')} |"
        )
    lines += ["", f"## Figures (seed {figure_seed})", ""]
    for f in figures:
        lines += [f"![{f}](img/benchmark/{f})", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
    return path


def check_jobs(policies, tasks, config: str | None = None) -> None:
    """An unknown policy or task, or a bad configuration folder, raises ``ValueError`` before
    any episode is flown."""
    from .policies import TRAINED

    for p in policies:
        kept = os.path.isfile(os.path.join(TRAINED, f"{p}.zip"))
        if p not in POLICIES and not p.endswith(".zip") and not kept:
            raise ValueError(
                f"policy: {p!r} is not one of {', '.join(POLICIES)}, a model kept in"
                f" {TRAINED} (by its name, e.g. sac_cfd_21) or a .zip"
            )
    if config is not None:
        from aosoar_env import physics

        physics.check_config(config)
    from .aosearch import AOSearchConfig

    AOSearchConfig.for_folder(config)  # the folder's aosearch.toml, checked
    from aosoar_env import _core

    for t in tasks:
        # Makes the task's env core: an unknown name lists the known ones, and the task's own
        # checks (ticks, standby starts) run here rather than in a worker.
        _core.EnvCore(t, True, None, None, config)


def run(
    policies=POLICIES,
    tasks=TASKS,
    seeds=range(1000, 1010),
    out: str = "out/benchmark",
    jobs: int = 2,
    figure_seed: int | None = None,
    progress: bool = True,
    config: str | os.PathLike | None = None,
) -> list[dict]:
    """Run every (policy, task, seed) in the configuration folder ``config`` (default the
    built-in ``configs/``); write results.csv, summary.md and figures into ``out``."""
    from tqdm import tqdm

    config = None if config is None else os.fspath(config)
    check_jobs(policies, tasks, config)
    seeds = list(seeds)
    figure_seed = seeds[0] if figure_seed is None else figure_seed
    os.makedirs(out, exist_ok=True)
    jobs_list = [(p, t, s, config) for t in tasks for p in policies for s in seeds]
    rows, logs = [], {}
    t0 = time.perf_counter()
    bar = tqdm(total=len(jobs_list), desc="episodes", unit="ep", disable=not progress)
    if jobs > 1:
        ctx = mp.get_context("spawn")
        with ctx.Pool(jobs, initializer=_init_worker) as pool:
            for res in pool.imap_unordered(_run, jobs_list):
                rows.append(res["row"])
                r = res["row"]
                if r["seed"] == figure_seed:
                    logs[(r["policy"], r["task"])] = res["log"]
                bar.update()
    else:
        _init_worker()
        for job in jobs_list:
            res = _run(job)
            rows.append(res["row"])
            if job[2] == figure_seed:
                logs[(job[0], job[1])] = res["log"]
            bar.update()
    bar.close()
    rows.sort(key=lambda r: (r["task"], r["policy"], r["seed"]))
    write_results(rows, out)
    for (policy, task), log in sorted(logs.items()):
        write_figures(log, out, f"{policy}_{task_label(task)}_seed{figure_seed}", config)
    if progress:
        print(f"{len(rows)} episodes in {time.perf_counter() - t0:.0f} s -> {out}")
    return rows


def main(argv: list[str] | None = None, prog: str = "python -m aosoar_baselines.benchmark") -> int:
    parser = argparse.ArgumentParser(
        prog=prog,
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--policy", nargs="+", default=list(POLICIES), help="policies to run")
    parser.add_argument("--task", nargs="+", default=list(TASKS), help="tasks to run")
    parser.add_argument(
        "--seeds", default="1000-1009", help="e.g. 1000-1009 (held out from training) or 1,2,5-7"
    )
    parser.add_argument("--out", default="out/benchmark", help="folder for results.csv etc.")
    parser.add_argument("--jobs", type=int, default=2, help="episodes in parallel (processes)")
    parser.add_argument("--figure-seed", type=int, default=None, help="default: the first seed")
    parser.add_argument("--doc", default=None, help="also write this markdown report")
    parser.add_argument(
        "--config", default=None, help="configuration folder (a copy of configs/; default: it)"
    )
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
        check_jobs(args.policy, args.task, args.config)
    except ValueError as e:
        parser.error(str(e))
    rows = run(
        args.policy,
        args.task,
        seeds,
        args.out,
        args.jobs,
        args.figure_seed,
        not args.no_progress,
        config=args.config,
    )
    print(summarize(rows))
    for what, measured, met in checks(rows):
        print(f"{'-' if met is None else ('met' if met else 'NOT met'):8} {what}: {measured}")
    if args.doc:
        import shlex
        import sys

        given = sys.argv[1:] if argv is None else argv
        command = "python -m aosoar_baselines.benchmark " + shlex.join(given)
        fig_seed = seeds[0] if args.figure_seed is None else args.figure_seed
        print("wrote", write_doc(rows, args.doc, args.out, command, fig_seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
