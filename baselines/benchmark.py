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
  of (upstream) and above the ramp's top edge;
* robustness, on tasks with faults (``faults``, ``gusts``; docs/faults.md): ``fault`` and
  ``fault_time_s`` (the episode's first fault; empty and NaN when none came before its end),
  ``crashed_after_fault``, ``recovery_s`` (from the fault to the end of the first decision after
  it ending within 0.1 m of its setpoint in x and z: a decision's resolution) and
  ``throttle_after_fault_pct`` (the mean commanded throttle from the fault on). ``summary.md``
  then has a robustness table too:
  ``python -m aosoar_baselines.benchmark --policy aosearch ppo sac --task faults gusts``.

A crashed episode's metrics cover the time it flew, and its stretches of soaring count as they
were; the crash itself is in ``crashed`` (and its penalty in the env's reward, not in
``mean_cost``). Summary cells that exist only for some seeds (throttle while soaring, time to
soaring, time to the threshold) give the number of seeds they average.

Writes ``results.csv``, ``summary.md`` (mean and spread over seeds) and, for one seed per policy
and task (``--figure-seed``), the paper-style figures.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

import numpy as np

# The benchmark's parts, importable from here as before.
from .checks import POLICIES, TASKS, check_jobs, checks  # noqa: F401
from .metrics import (  # noqa: F401
    CHANGED_JET_MPS,
    CHANGED_SLOPE_DEG,
    SOARED_FOR_S,
    SOARED_PCT,
    episode_metrics,
    equilibrium_distance,
    fault_metrics,
    new_spots,
    soaring_stretches,
    task_region,
)
from .report import (  # noqa: F401
    FIELDS,
    summarize,
    summarize_robustness,
    write_doc,
    write_figures,
    write_results,
)


def file_label(name: str) -> str:
    """A task's or a policy's name as a file-name part: a path (``--task tasks/gusty.toml``,
    ``--policy out/sac/sac_default.zip``) by its stem."""
    if name.endswith((".toml", ".zip")) or os.sep in name:
        return os.path.splitext(os.path.basename(name))[0]
    return name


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


def fly_episode(
    policy,
    task: str,
    seed: int,
    policy_cache: dict | None = None,
    config: str | None = None,
) -> dict:
    """Fly one episode, logged per decision.

    Args:
        policy: a spec for :func:`aosoar_baselines.policies.make_policy`, or a policy itself
            (``predict`` as SB3's).
        task: a task name or ``.toml`` path.
        seed: the episode's seed, and the policy's.
        policy_cache: where ``ppo`` and ``sac`` are kept once made for a task and
            configuration, to be reused (None: made for this episode).
        config: the configuration folder (None: the built-in one).

    Returns:
        ``log`` (the per-decision log, numpy columns), ``termination`` (why it ended before
        its horizon, or None), ``crashed``, and ``fault`` and ``fault_time_s`` (the first fault
        begun, by name, and when; ``""`` and NaN if none).
    """
    import gymnasium as gym

    import aosoar_env  # noqa: F401
    from aosoar_env._core import FAULT_KINDS
    from aosoar_env.flightlog import FlightLog

    from .policies import make_policy

    env = FlightLog(gym.make("AOSoar-v0", task=task, config=config).unwrapped, per="decision")
    obs, info = env.reset(seed=seed)
    if not isinstance(policy, str):
        agent = policy
    elif policy in ("ppo", "sac") and policy_cache is not None:
        # A trained model is fitted to the env it is made for (the time left it sees is clipped
        # to its training horizon): one per task and configuration, whichever episode a worker
        # flies first.
        key = (policy, os.fspath(task), config)
        if key not in policy_cache:
            policy_cache[key] = make_policy(policy, env, seed=seed)
        agent = policy_cache[key]
    else:
        agent = make_policy(policy, env, seed=seed)
    first, done = True, False
    fault, fault_time_s = "", float("nan")
    while not done:
        action, _ = agent.predict(obs, episode_start=np.array([first]), deterministic=True)
        first = False
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        if not fault and info["fault_kind"] >= 0:
            fault, fault_time_s = FAULT_KINDS[int(info["fault_kind"])], float(info["fault_time_s"])
    env.close()
    termination = info["termination"]
    return {
        "log": env.columns,
        "termination": termination,
        "crashed": termination is not None,
        "fault": fault,
        "fault_time_s": fault_time_s,
    }


_WORKER_CACHE: dict = {}


def _run(job: tuple[str, str, int, str | None]) -> dict:
    policy, task, seed, config = job
    ep = fly_episode(policy, task, seed, _WORKER_CACHE, config)
    row = {"policy": policy, "task": task, "seed": seed}
    row.update(episode_metrics(ep["log"], ep["termination"], task, config, policy))
    row.update(fault_metrics(ep["log"], ep["fault"], ep["fault_time_s"], ep["termination"]))
    return {"row": row, "log": ep["log"]}


def _init_worker() -> None:
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass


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
    """Run every (policy, task, seed); write results.csv, summary.md and the figures.

    Args:
        policies: policy specs (:func:`check_jobs`).
        tasks: task names or ``.toml`` paths.
        seeds: the episodes' seeds.
        out: the folder to write into (made if missing).
        jobs: episodes flown in parallel, in processes (1: in this one).
        figure_seed: the seed whose episodes get figures (None: the first).
        progress: show a progress bar, and the time taken.
        config: the configuration folder (None: the built-in ``configs/``).

    Returns:
        The rows of results.csv, one per episode, sorted by task, policy and seed: ``policy``,
        ``task``, ``seed`` and :func:`episode_metrics`.

    Raises:
        ValueError: as :func:`check_jobs`, before any episode is flown.
    """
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
        write_figures(
            log, out, f"{file_label(policy)}_{file_label(task)}_seed{figure_seed}", config
        )
    if progress:
        print(f"{len(rows)} episodes in {time.perf_counter() - t0:.0f} s -> {out}")
    return rows


def main(argv: list[str] | None = None, prog: str = "python -m aosoar_baselines.benchmark") -> int:
    """The command line: run the benchmark, print its summary and the targets and, with
    ``--doc``, write the report.

    Args:
        argv: the arguments (None: ``sys.argv[1:]``).
        prog: the program's name in the usage (``aosoar bench --policies`` passes its own).

    Returns:
        The exit status, 0; bad arguments exit with argparse's 2.
    """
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
