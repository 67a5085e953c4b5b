"""Throughput of the environment: ``python -m aosoar_env.benchmarks``.

Measures, in one run (compare the ratios, not absolute times, on a shared machine):
the Python overhead of ``AOSoarEnv.step`` over the Rust call it wraps, at the default decision
period; the vector env's speed-up from 1 to 2 threads; the same speed-up for two separate
processes stepping one env each (the machine's own ceiling for this work: no shared memory, no
joins); and the time of a reset.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import aosoar_env  # noqa: F401  (registers AOSoar-v0)

from . import _core


def _best(f, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def _process_steps(decisions: int) -> float:
    """Seconds one process takes to fly ``decisions`` decisions of one env (Rust, no Python loop
    overhead to speak of)."""
    core = _core.EnvCore("no_ramp", horizon_s=8e4)
    core.reset(0)
    core.step(0.0, 0.0)
    t0 = time.perf_counter()
    for _ in range(decisions):
        core.step(0.0, 0.0)
    return time.perf_counter() - t0


def process_scaling(decisions: int) -> float:
    """Decisions/s of two processes at once over one process alone."""
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_process_steps, [1, 1])  # start-up
        one = pool.apply(_process_steps, (decisions,))
        two = max(pool.map(_process_steps, [decisions, decisions]))
    return (2 * decisions / two) / (decisions / one)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m aosoar_env.benchmarks", description=__doc__)
    p.add_argument("--decisions", type=int, default=20, help="decisions per measurement")
    p.add_argument("--num-envs", type=int, default=4, help="vector env size")
    args = p.parse_args(argv)

    env = gym.make("AOSoar-v0", task="no_ramp", horizon_s=8e4).unwrapped
    env.reset(seed=0)
    zero = np.zeros(2, np.float32)
    core = env._core

    def rust_steps():
        for _ in range(args.decisions):
            core.step(0.0, 0.0)

    def env_steps():
        for _ in range(args.decisions):
            env.step(zero)

    t_rust = _best(rust_steps, 3) / args.decisions
    t_env = _best(env_steps, 3) / args.decisions
    print(f"decision (5 s at 500 Hz): Rust {t_rust * 1e3:.3f} ms, env.step {t_env * 1e3:.3f} ms,"
          f" Python overhead {100 * (t_env - t_rust) / t_rust:.2f} %")  # fmt: skip

    rates = {}
    for threads in (1, 2):
        venv = aosoar_env.vector.AOSoarVectorEnv(
            args.num_envs, "no_ramp", horizon_s=8e4, threads=threads
        )
        venv.reset(seed=0)
        actions = np.zeros((args.num_envs, 2), np.float32)
        t = _best(lambda v=venv, a=actions: [v.step(a) for _ in range(args.decisions // 2)], 3)
        rates[threads] = args.num_envs * (args.decisions // 2) / t
        print(
            f"vector env, {args.num_envs} envs, {threads} thread(s):"
            f" {rates[threads]:.1f} decisions/s"
        )
    print(f"2 threads / 1 thread: {rates[2] / rates[1]:.2f}x")
    ceiling = process_scaling(args.num_envs * (args.decisions // 2))
    print(f"2 processes / 1 process (one env each, the machine's ceiling): {ceiling:.2f}x")

    fresh = _core.EnvCore("default")
    fresh.reset(0)  # solves the wind for its slope bin once
    t_reset = _best(lambda: fresh.reset(0), 5)
    t_reset_task = _best(lambda: env.reset(seed=1), 5)
    print(f"reset: default task {t_reset * 1e3:.2f} ms, no_ramp {t_reset_task * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
