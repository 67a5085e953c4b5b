"""The sim-to-sim report (``aosoar_baselines.sim_to_sim``): its tables from benchmark rows, and the
twin tasks it compares (same conditions, start, region and cost; different wind)."""

import math

import pytest

from aosoar_baselines import sim_to_sim
from aosoar_env import _core


def _row(policy, task, seed, throttle, cost, x=1.2, z=0.3):
    return {
        "policy": policy,
        "task": task,
        "seed": seed,
        "mean_throttle_pct": throttle,
        "soaring_fraction": 0.5,
        "time_to_soaring_s": 20.0 if throttle < 1 else math.nan,
        "final_x_from_edge_m": x,
        "final_z_above_edge_m": z,
        "final_equilibrium_distance_m": 0.1,
        "mean_cost": cost,
        "crashed": 0,
    }


def test_the_gap_is_the_field_minus_the_model():
    rows = [_row("sac", "model_21", s, 0.4, 4.0, z=0.1) for s in (1, 2)]
    rows += [_row("sac", "cfd_21", s, 1.4, 12.0, z=0.4) for s in (1, 2)]
    table = sim_to_sim.gap_table(rows)
    gap = next(line for line in table.splitlines() if "CFD - model" in line)
    assert "| +1.00 |" in gap and "+0.30 (0.30 apart)" in gap and "+8.0" in gap
    assert "20 (2/2)" in table and "- (0/2)" in table


def test_the_transfer_matrix_needs_models_from_both_winds():
    rows = [_row("sac", t, 1, 0.4, 4.0) for t in sim_to_sim.PAIR]
    assert "no algorithm" in sim_to_sim.transfer_table(rows)
    rows += [_row("sac_cfd_21", t, 1, 0.3, 3.0) for t in sim_to_sim.PAIR]
    table = sim_to_sim.transfer_table(rows)
    assert "| model | `sac` |" in table and "| CFD field | `sac_cfd_21` |" in table


def test_the_twins_share_region_and_cost_and_unknown_models_are_listed():
    # The whole tasks are compared in Rust (task::tests::model_21_is_cfd_21_in_the_model).
    model, cfd = (_core.task_settings(t, None) for t in sim_to_sim.PAIR)
    assert model == cfd
    from aosoar_baselines.policies import make_policy

    with pytest.raises(ValueError, match="kept model"):
        make_policy("sac_nowhere")
