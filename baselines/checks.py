"""What the benchmark runs and checks: the policies and tasks it takes, checked before any
episode is flown (:func:`check_jobs`), and the reproduction's targets evaluated on its rows
(:func:`checks`).
"""

from __future__ import annotations

import os

import numpy as np

from aosoar_env.policy import BUILT_IN

from .policies import NAMES

# The policies in the order of the summary's rows: this package's, then the env's two
# references from the other end (random, then hold).
POLICIES = (*(n for n in NAMES if n not in BUILT_IN), *reversed(BUILT_IN))
TASKS = ("default", "wind_sweep", "slope_sweep")


def check_jobs(policies, tasks, config: str | None = None) -> None:
    """Check a run's jobs before any episode is flown.

    Args:
        policies: policy specs: :data:`POLICIES`' names, models kept in
            ``baselines/trained`` (by name) or ``.zip`` paths.
        tasks: task names or ``.toml`` paths.
        config: the configuration folder (None: the built-in one).

    Raises:
        ValueError: an unknown policy or task, or a bad configuration folder (or its
            ``aosearch.toml``).
    """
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


def checks(rows: list[dict]) -> list[tuple[str, str, bool | None]]:
    """The reproduction's targets, evaluated on the rows.

    Args:
        rows: rows of ``results.csv``, as :func:`aosoar_baselines.benchmark.run` returns them.

    Returns:
        ``(what, measured, met)`` per target; ``met`` None: not run, or reported without a
        target.
    """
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
