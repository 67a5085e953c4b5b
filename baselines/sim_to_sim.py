"""The sim-to-sim gap: policies flown in the shared CFD field (task ``cfd_21``) and in the wind
model under the same conditions (its twin ``model_21``), and how a policy trained in one flies in
the other.

    python -m aosoar_baselines.sim_to_sim --seeds 1000-1009 --out out/sim_to_sim \\
        --doc docs/sim-to-sim.md

Runs the benchmark (:func:`aosoar_baselines.benchmark.run`, the same episodes and metrics) for
each policy on both tasks, then writes ``gap.md`` (and ``--doc``): per policy the metrics in the
model and in the field side by side and their difference; and, for each algorithm with a model
kept for both (``sac`` trained on ``default`` in the model, ``sac_cfd_21`` in the field), the
transfer matrix: trained in x flown in. The field is not in the repository: it is looked up in
``$AOSOAR_CFD_DIR``, else ``../shared/data/ojf-cfd`` beside the checkout.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys

import numpy as np

from . import benchmark

PAIR = ("model_21", "cfd_21")
POLICIES = ("aosearch", "ppo", "sac", "sac_cfd_21")
# Where each kept model was trained (its file name's task): the transfer matrix's rows.
TRAINED_IN = {"ppo": "model", "sac": "model", "sac_cfd_21": "CFD field"}


def _values(rows, policy, task, key):
    return np.array([float(r[key]) for r in rows if r["policy"] == policy and r["task"] == task])


def _ms(a, fmt="{:.2f}"):
    a = a[np.isfinite(a)]
    if len(a) == 0:
        return "-"
    return f"{fmt.format(np.mean(a))} ± {fmt.format(np.std(a))}"


def _median_of(a, n):
    done = a[np.isfinite(a)]
    return f"{np.median(done):.0f} ({len(done)}/{n})" if len(done) else f"- (0/{n})"


def gap_table(rows, pair=PAIR) -> str:
    """Per policy, the metrics in the model (``pair[0]``) and in the field (``pair[1]``), and the
    field minus the model."""
    model, cfd = pair
    lines = [
        "| policy | wind | mean throttle % | soaring fraction | time to soaring s, median"
        " (soared/seeds) | final position ahead / above the edge m | distance to equilibrium"
        " at the end m | mean cost | crashes |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    for p in policies:
        for task, label in ((model, "model"), (cfd, "CFD")):
            v = lambda k: _values(rows, p, task, k)  # noqa: E731,B023
            n = len(v("seed"))
            if n == 0:
                continue
            lines.append(
                f"| {p} | {label} (`{task}`) | {_ms(v('mean_throttle_pct'))}"
                f" | {_ms(v('soaring_fraction'))} | {_median_of(v('time_to_soaring_s'), n)}"
                f" | {_ms(v('final_x_from_edge_m'))} / {_ms(v('final_z_above_edge_m'))}"
                f" | {_ms(v('final_equilibrium_distance_m'))} | {_ms(v('mean_cost'), '{:.1f}')}"
                f" | {int(np.sum(v('crashed')))} |"
            )
        d = lambda k: np.nanmean(_values(rows, p, cfd, k)) - np.nanmean(_values(rows, p, model, k))  # noqa: E731,B023
        if len(_values(rows, p, model, "seed")) and len(_values(rows, p, cfd, "seed")):
            moved = np.hypot(d("final_x_from_edge_m"), d("final_z_above_edge_m"))
            lines.append(
                f"| {p} | **CFD - model** | {d('mean_throttle_pct'):+.2f}"
                f" | {d('soaring_fraction'):+.2f} | - | {d('final_x_from_edge_m'):+.2f} /"
                f" {d('final_z_above_edge_m'):+.2f} ({moved:.2f} apart)"
                f" | {d('final_equilibrium_distance_m'):+.2f} | {d('mean_cost'):+.1f} | - |"
            )
    return "\n".join(lines)


def transfer_table(rows, pair=PAIR) -> str:
    """For each algorithm with kept models trained in both winds: trained in (rows) x flown in
    (columns), mean cost and mean throttle."""
    model, cfd = pair
    lines = []
    for algo in ("ppo", "sac"):
        trained = [p for p in TRAINED_IN if p.split("_")[0] == algo]
        present = [p for p in trained if len(_values(rows, p, cfd, "seed"))]
        if len({TRAINED_IN[p] for p in present}) < 2:
            continue
        lines += [
            f"| {algo}: trained in | policy | flown in the model (`{model}`): cost, throttle %"
            f" | flown in the CFD field (`{cfd}`): cost, throttle % |",
            "| --- | --- | --- | --- |",
        ]
        for p in present:
            cells = [
                f"{_ms(_values(rows, p, t, 'mean_cost'), '{:.1f}')},"
                f" {_ms(_values(rows, p, t, 'mean_throttle_pct'))}"
                for t in (model, cfd)
            ]
            lines.append(f"| {TRAINED_IN[p]} | `{p}` | {cells[0]} | {cells[1]} |")
        lines.append("")
    return "\n".join(lines) if lines else "(no algorithm has kept models from both winds)"


def write_report(rows, path: str, command: str) -> str:
    """The gap and transfer tables as a markdown page."""
    text = "\n".join(
        [
            "# Sim to sim: the wind model against the CFD field",
            "",
            "Generated by `baselines/sim_to_sim.py` (`--doc`): do not edit.",
            f"Command: `{command}` ({datetime.date.today().isoformat()}).",
            "",
            f"`{PAIR[1]}` flies the shared CFD field at 21.3 deg (ANSYS Fluent, 2-D, computed at"
            " 8.5 m/s, scaled by U / 8.5 m/s); `{0}` is the same task (conditions, start, search"
            " region, cost) in the wind model. Each row is the mean ± standard deviation over the"
            " seeds; the metrics are the benchmark's (`baselines/benchmark.py`), the distance to"
            " the equilibria in each task's own wind. Where the model and the field differ:"
            " [wind.md](wind.md).".format(PAIR[0]),
            "",
            "## The gap",
            "",
            gap_table(rows),
            "",
            "## Transfer: trained in one wind, flown in the other",
            "",
            transfer_table(rows),
            "",
        ]
    )
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w") as fh:
        fh.write(text)
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m aosoar_baselines.sim_to_sim",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--policy", nargs="+", default=list(POLICIES), help="policies to run")
    p.add_argument("--seeds", default="1000-1009", help="e.g. 1000-1009")
    p.add_argument("--out", default="out/sim_to_sim", help="folder for results.csv etc.")
    p.add_argument("--jobs", type=int, default=2, help="episodes in parallel (processes)")
    p.add_argument("--doc", help="also write this markdown report")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    try:
        rows = benchmark.run(
            policies=args.policy,
            tasks=PAIR,
            seeds=benchmark.parse_seeds(args.seeds),
            out=args.out,
            jobs=args.jobs,
            progress=not args.no_progress,
        )
    except ValueError as e:
        print(f"sim_to_sim: {e}", file=sys.stderr)
        return 2
    command = "python -m aosoar_baselines.sim_to_sim " + " ".join(
        argv if argv is not None else sys.argv[1:]
    )
    print(write_report(rows, os.path.join(args.out, "gap.md"), command))
    if args.doc:
        print(write_report(rows, args.doc, command))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
