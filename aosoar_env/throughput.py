"""Throughput of the environment: ``python -m aosoar_env.throughput``.

Measures, in one run (compare the ratios, not absolute times, on a shared machine):
the Python overhead of ``AOSoarEnv.step`` over the Rust call it wraps, at the default decision
period; the vector env's speed-up from 1 to 2 threads; the same speed-up for two separate
processes stepping one env each (the machine's own ceiling for this work: no shared memory, no
joins), in the same rounds; and the time of a reset.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import aosoar_env  # registers AOSoar-v0
import aosoar_env.vector

from . import _core


def _timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def _best(f, repeats: int) -> float:
    return min(_timed(f) for _ in range(repeats))


_WORKER_CORE = None


def _worker_init() -> None:
    global _WORKER_CORE
    _WORKER_CORE = _core.EnvCore("no_ramp", horizon_s=8e4)
    _WORKER_CORE.reset(0)
    _WORKER_CORE.step(0.0, 0.0)


def _process_steps(decisions: int) -> float:
    """Seconds this worker process takes to fly ``decisions`` decisions of its one env (Rust, one
    crossing per decision)."""
    t0 = time.perf_counter()
    for _ in range(decisions):
        _WORKER_CORE.step(0.0, 0.0)
    return time.perf_counter() - t0


def scaling(num_envs: int, steps: int, rounds: int) -> tuple[np.ndarray, np.ndarray]:
    """Per round, the vector env's speed-up from 1 to 2 threads and the machine's own (two worker
    processes flying one env each against one alone), all four runs of a round back to back.

    On this shared 2-core VM the capacity of the second vCPU comes and goes within seconds, so a
    long measurement of 1 thread followed by a long one of 2 compares different machines. Short
    runs (~0.1 s), measured in pairs in alternating order, sample the same conditions; the median
    over many pairs is the figure, with the ceiling measured in the same rounds beside it.
    """
    import multiprocessing as mp

    venvs = {
        threads: aosoar_env.vector.AOSoarVectorEnv(
            num_envs, "no_ramp", horizon_s=8e4, threads=threads
        )
        for threads in (1, 2)
    }
    actions = np.zeros((num_envs, 2), np.float32)
    for v in venvs.values():
        v.reset(seed=0)
        v.step(actions)

    def run(threads: int) -> float:
        v = venvs[threads]
        return _timed(lambda: [v.step(actions) for _ in range(steps)])

    ratios, ceilings = [], []
    with mp.get_context("spawn").Pool(2, initializer=_worker_init) as pool:
        pool.map(_process_steps, [1, 1])  # both workers up
        per_process = num_envs * steps // 2
        for r in range(rounds):
            order = (1, 2) if r % 2 == 0 else (2, 1)
            t = {threads: run(threads) for threads in order}
            ratios.append(t[1] / t[2])
            one = pool.apply(_process_steps, (per_process,))
            two = max(pool.map(_process_steps, [per_process, per_process]))
            ceilings.append(2 * one / two)
    return np.array(ratios), np.array(ceilings)


def main(argv: list[str] | None = None, prog: str = "python -m aosoar_env.throughput") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__)
    p.add_argument(
        "--decisions", type=int, default=300, help="pairs of the Python overhead measurement"
    )
    p.add_argument(
        "--num-envs", type=int, default=8, help="vector env size (8: the PPO training batch)"
    )
    p.add_argument("--steps", type=int, default=5, help="vector env steps per scaling run")
    p.add_argument("--rounds", type=int, default=40, help="rounds of the scaling measurement")
    args = p.parse_args(argv)

    env = gym.make("AOSoar-v0", task="no_ramp", horizon_s=8e4).unwrapped
    env.reset(seed=0)
    zero = np.zeros(2, np.float32)
    core = env._core

    # One Rust decision and one env.step in turn, each timed alone (~4 ms apiece), so that the
    # host's load drifts little within a pair; the overhead is the median of the pairs' ratios.
    t_rust, t_env = [], []
    for _ in range(args.decisions):
        t0 = time.perf_counter()
        core.step(0.0, 0.0)
        t1 = time.perf_counter()
        env.step(zero)
        t2 = time.perf_counter()
        t_rust.append(t1 - t0)
        t_env.append(t2 - t1)
    t_rust, t_env = np.array(t_rust), np.array(t_env)
    overhead = np.median(t_env / t_rust - 1.0)
    print(
        f"decision (5 s at 500 Hz): Rust {np.median(t_rust) * 1e3:.3f} ms, env.step"
        f" {np.median(t_env) * 1e3:.3f} ms (medians of {len(t_rust)} pairs in turn),"
        f" Python overhead {100 * overhead:.2f} %"
    )

    ratios, ceilings = scaling(args.num_envs, args.steps, args.rounds)
    q = [25, 50, 75]
    r_q, c_q = np.percentile(ratios, q), np.percentile(ceilings, q)
    print(
        f"vector env, {args.num_envs} envs, {args.rounds} rounds of {args.steps} step(s) per run:"
        f" 2 threads / 1 thread median {r_q[1]:.2f}x (quartiles {r_q[0]:.2f}-{r_q[2]:.2f});"
        f" 2 processes / 1 (one env each, the machine's ceiling) median {c_q[1]:.2f}x"
        f" (quartiles {c_q[0]:.2f}-{c_q[2]:.2f}); rounds at >= 1.8x: batch"
        f" {np.mean(ratios >= 1.8):.0%}, ceiling {np.mean(ceilings >= 1.8):.0%}"
    )
    free = ceilings >= 1.9
    on_free = f"{np.median(ratios[free]):.2f}x" if free.any() else "-"
    print(
        f"  batch / ceiling, round by round: median {np.median(ratios / ceilings):.2f};"
        f" the batch in the {free.sum()} rounds where the machine gave two processes >= 1.9x:"
        f" median {on_free}"
    )

    fresh = _core.EnvCore("default")
    fresh.reset(0)  # solves the wind for its slope bin once
    t_reset = _best(lambda: fresh.reset(0), 5)
    t_reset_task = _best(lambda: env.reset(seed=1), 5)
    print(f"reset: default task {t_reset * 1e3:.2f} ms, no_ramp {t_reset_task * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
