"""A Ray Tune sweep of RLlib PPO on AOSoar-v0 over seeds and the learning rate, evaluated with the
benchmark's own episodes and metrics: its ``results.csv`` rows sit beside stable-baselines3's.

    python -m aosoar_baselines.tune_sweep --seeds 0-1 --lr 1e-4 3e-4 --iterations 50 --out out/tune
    python -m aosoar_baselines.tune_sweep --seeds 0 --lr 3e-4 --iterations 2 --eval-seeds 1000 \\
        --merge out/benchmark/results.csv --out out/tune           # beside the benchmark's rows
    python -m aosoar_baselines.tune_sweep --address auto ...               # on a running cluster

Every (seed, lr) is one Tune trial (``tune.grid_search`` over ``config.debugging(seed=...)`` and
``config.training(lr=...)``), trained as :mod:`aosoar_baselines.rllib` trains (the native Rust batch
in each env runner, the observation filter) for ``--iterations`` iterations, checkpointed at its end
(Tune's results under ``--out``/tune). A trial needs 1 + ``--env-runners`` CPUs: on a 2-core
machine the trials run one after another, on a cluster side by side.

Each trial's checkpoint is then flown by the benchmark (:mod:`aosoar_baselines.benchmark`): one
single ``AOSoar-v0`` per episode of ``--eval-task`` and ``--eval-seeds`` (default the benchmark's
held-out 1000-1009), the policy deterministic (:class:`aosoar_baselines.rllib.RLlibPolicy`), the
per-decision log and metrics the benchmark's (``episode_metrics``), so the rows have its ``FIELDS``.
The policy is named ``rllib_ppo_lr<lr>_s<seed>`` (one row per trial and episode seed). Writes
into ``--out``: ``results.csv`` and ``summary.md`` (the benchmark's table); with ``--merge``
they also hold the rows of that ``results.csv`` (an RLlib policy's old rows replaced).
"""

from __future__ import annotations

import argparse
import csv
import os

from . import rllib
from .benchmark import episode_metrics, fly_episode, parse_seeds, summarize, write_results


def policy_name(lr: float, seed: int) -> str:
    return f"rllib_ppo_lr{lr:g}_s{seed}"


def evaluate(checkpoint: str, name: str, task: str, seeds, config: str | None = None) -> list:
    """The benchmark's rows of a checkpoint's policy over ``seeds`` of ``task``."""
    import gymnasium as gym

    import aosoar_env  # noqa: F401

    probe = gym.make("AOSoar-v0", task=task, config=config)
    agent = rllib.RLlibPolicy.from_checkpoint(checkpoint, probe)
    probe.close()
    rows = []
    for seed in seeds:
        ep = fly_episode(agent, task, seed, config=config)
        row = {"policy": name, "task": task, "seed": seed}
        row.update(episode_metrics(ep["log"], ep["termination"], task, config, name))
        rows.append(row)
    return rows


def read_results(path: str) -> list[dict]:
    """A benchmark ``results.csv`` back as rows of numbers (as ``benchmark.run`` returns them)."""
    text = ("policy", "task", "termination")
    ints = ("seed", "soaring_onsets", "new_spots", "crashed")
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.append(
                {
                    k: v if k in text else (int(v) if k in ints else float(v or "nan"))
                    for k, v in r.items()
                }
            )
    return rows


def sweep(
    seeds,
    lrs,
    *,
    iterations: int,
    out: str,
    env_config: dict,
    num_env_runners: int = 1,
    num_envs_per_env_runner: int = 4,
):
    """Run the Tune grid; returns Tune's ``ResultGrid`` (Ray must be initialised)."""
    from ray import tune

    config = rllib.build_config(
        "ppo", env_config=env_config, num_env_runners=num_env_runners,
        num_envs_per_env_runner=num_envs_per_env_runner,
    )  # fmt: skip
    config.training(lr=tune.grid_search(list(lrs)))
    config.debugging(seed=tune.grid_search(list(seeds)))
    tuner = tune.Tuner(
        config.algo_class,
        param_space=config,
        run_config=tune.RunConfig(
            name="rllib_ppo",
            storage_path=os.path.abspath(os.path.join(out, "tune")),
            stop={"training_iteration": int(iterations)},
            checkpoint_config=tune.CheckpointConfig(checkpoint_at_end=True),
            verbose=1,
        ),
    )
    return tuner.fit()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m aosoar_baselines.tune_sweep",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--seeds", default="0-1", help="training seeds, e.g. 0-3 or 0,5")
    parser.add_argument("--lr", type=float, nargs="+", default=[1e-4, 3e-4], help="PPO's lr")
    parser.add_argument("--iterations", type=int, default=50, help="per trial")
    parser.add_argument("--eval-task", default="default")
    parser.add_argument("--eval-seeds", default="1000-1009", help="the benchmark's episodes")
    parser.add_argument("--merge", default=None, help="a benchmark results.csv to add rows to")
    parser.add_argument("--out", default="out/tune")
    rllib.add_env_arguments(parser)
    args = parser.parse_args(argv)
    try:
        seeds, eval_seeds = parse_seeds(args.seeds), parse_seeds(args.eval_seeds)
    except ValueError as e:
        parser.error(str(e))
    os.makedirs(args.out, exist_ok=True)
    rllib.init_ray(args)
    grid = sweep(
        seeds, args.lr, iterations=args.iterations, out=args.out,
        env_config=rllib.env_config_from(args), num_env_runners=args.env_runners,
        num_envs_per_env_runner=args.envs_per_runner,
    )  # fmt: skip
    rows = []
    for result in grid:
        if result.error is not None or result.checkpoint is None:
            raise SystemExit(f"trial {result.path} failed: {result.error}")
        name = policy_name(result.config["lr"], result.config["seed"])
        print(f"{name}: {result.checkpoint.path}", flush=True)
        rows += evaluate(result.checkpoint.path, name, args.eval_task, eval_seeds, args.config)
    if args.merge:
        names = {r["policy"] for r in rows}
        rows += [r for r in read_results(args.merge) if r["policy"] not in names]
    write_results(rows, args.out)
    print(summarize(rows))
    print("wrote", os.path.join(args.out, "results.csv"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
