"""The benchmark's files: ``results.csv``, ``summary.md`` (mean and spread over the seeds), the
paper-style figures and the markdown report (``--doc``, docs/benchmark.md).
"""

from __future__ import annotations

import csv
import os

import numpy as np

from .checks import POLICIES, TASKS, checks

FIELDS = (
    "policy", "task", "seed", "duration_s", "mean_throttle_pct", "soaring_throttle_pct",
    "mean_motor_throttle_pct", "soaring_motor_throttle_pct", "time_to_zero_throttle_s",
    "time_to_soaring_s", "time_to_threshold_s", "threshold_throttle_pct", "soaring_fraction",
    "soaring_onsets", "new_spots", "mean_cost", "crashed",
    "termination", "mean_equilibrium_distance_m", "final_equilibrium_distance_m",
    "final_x_from_edge_m", "final_z_above_edge_m", "jet_speed_start", "slope_deg_start",
    "fault", "fault_time_s", "crashed_after_fault", "recovery_s", "throttle_after_fault_pct",
)  # fmt: skip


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
        robustness = summarize_robustness(rows)
        if robustness:
            f.write("\n" + robustness)


def _mean_sd(values, fmt="{:.2f}") -> str:
    """Mean ± sample standard deviation of the finite values ("-" if none, the value if one)."""
    v = np.array([x for x in values if np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return "-"
    if len(v) == 1:
        return fmt.format(v[0])
    return f"{fmt.format(v.mean())} ± {fmt.format(v.std(ddof=1))}"


def summarize(rows: list[dict]) -> str:
    """A markdown table: per policy and task, mean and standard deviation over the seeds."""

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
            return _mean_sd([r[key] for r in rs], fmt)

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


def summarize_robustness(rows: list[dict]) -> str:
    """A markdown table of the episodes a fault came in (tasks with faults, docs/faults.md): per
    policy and task, crashes after the fault, the time to recover to within 0.1 m of the
    setpoint, the throttle after it; per fault kind too. Empty if no episode had a fault."""
    faulted = [r for r in rows if r.get("fault")]
    if not faulted:
        return ""
    lines = [
        "| policy | task | fault | episodes with it | crashes after it | time to recover s"
        " (recovered/episodes) | throttle after it % |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]

    groups = sorted({(r["policy"], r["task"]) for r in faulted})
    for policy, task in groups:
        rs = [r for r in faulted if r["policy"] == policy and r["task"] == task]
        kinds = sorted({r["fault"] for r in rs})
        for kind in ["all", *kinds] if len(kinds) > 1 else kinds:
            ks = rs if kind == "all" else [r for r in rs if r["fault"] == kind]
            recovered = sum(np.isfinite(r["recovery_s"]) for r in ks)
            lines.append(
                "| "
                + " | ".join(
                    [
                        policy,
                        task,
                        kind,
                        str(len(ks)),
                        str(sum(r["crashed_after_fault"] for r in ks)),
                        f"{_mean_sd([r['recovery_s'] for r in ks], '{:.0f}')}"
                        f" ({recovered}/{len(ks)})",
                        _mean_sd([r["throttle_after_fault_pct"] for r in ks], "{:.1f}"),
                    ]
                )
                + " |"
            )
    return "\n".join(lines) + "\n"


def write_figures(log: dict, out: str, stem: str, config: str | None = None) -> list[str]:
    """The paper-style figures of one episode (time series; track over the excess-updraft map)
    in the tunnel of ``config``."""
    from aosoar_env import plots

    return [
        plots.time_series(log, os.path.join(out, f"{stem}_time_series.png"), config=config),
        plots.track_map(log, os.path.join(out, f"{stem}_track.png"), config=config),
    ]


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
        *(
            ["## Robustness: the episodes a fault came in", "", summarize_robustness(rows)]
            if summarize_robustness(rows)
            else []
        ),
        "## The targets, evaluated on these rows",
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
