"""Faults as tasks (docs/faults.md): the built-in `faults` and `gusts` tasks fly, a fault's end is
named, and a faulted episode's state round-trips bit for bit. Short decisions and horizons: the
physics of each fault is tested in Rust (crates/aosoar-flight/src/faults.rs)."""

import math
import pathlib

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_env._core import FAULT_KINDS

DEFAULT = (
    pathlib.Path(__file__).resolve().parents[1] / "configs" / "tasks" / "default.toml"
).read_text()


def _task(tmp_path, faults: str) -> str:
    """The default task with `faults` (a [faults] table) as a task file."""
    path = tmp_path / "faulted.toml"
    path.write_text(DEFAULT.replace('name = "default"', 'name = "faulted"') + "\n" + faults)
    return str(path)


@pytest.mark.parametrize("task", ["faults", "gusts"])
def test_the_fault_tasks_fly_with_finite_observations(task):
    env = gym.make("AOSoar-v0", task=task, decision_period_s=1.0, horizon_s=5.0)
    obs, info = env.reset(seed=3)
    assert info["fault_kind"] == -1.0 and info["fault_time_s"] == -1.0
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        assert math.isfinite(reward) and not terminated
    env.close()


def test_a_motor_failure_ends_with_its_reason_or_flies_on_finitely(tmp_path):
    task = _task(
        tmp_path,
        '[faults]\npick = "all"\n[[faults.list]]\nkind = "motor_failure"\ntime_s = 1.0\n',
    )
    env = gym.make("AOSoar-v0", task=task, decision_period_s=5.0, horizon_s=60.0)
    env.reset(seed=1)
    obs, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    assert FAULT_KINDS[int(info["fault_kind"])] == "motor_failure"
    assert info["fault_time_s"] == 1.0
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert np.all(np.isfinite(obs))
    if terminated:
        assert info["termination"].endswith(" (after motor_failure at 1.0 s)"), info["termination"]
        assert info["termination"].startswith(("crash", "left"))
    env.close()


def test_a_faulted_episode_restores_bit_for_bit(tmp_path):
    task = _task(
        tmp_path,
        '[faults]\npick = "all"\n'
        '[[faults.list]]\nkind = "mocap_dropout"\ntime_s = 0.5\nduration_s = 1.0\n'
        '[[faults.list]]\nkind = "gust"\ntime_s = 1.0\naxis = "vertical"\n'
        "amplitude_mps = 1.0\nduration_s = 1.0\n",
    )
    env = gym.make("AOSoar-v0", task=task, decision_period_s=0.5, horizon_s=5.0)
    env.reset(seed=2)
    env.step(np.zeros(2, np.float32))
    env.step(np.zeros(2, np.float32))
    state = env.unwrapped.get_state()
    a = [env.step(np.array([0.2, 0.1], np.float32)) for _ in range(2)]
    env.unwrapped.set_state(state)
    b = [env.step(np.array([0.2, 0.1], np.float32)) for _ in range(2)]
    for (oa, ra, *_, ia), (ob, rb, *_, ib) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb and sorted(ia) == sorted(ib)
        for key in ia:
            np.testing.assert_array_equal(ia[key], ib[key], err_msg=key)
        assert FAULT_KINDS[int(ia["fault_kind"])] == "gust"
    env.close()


def test_a_bad_fault_is_refused_naming_its_key(tmp_path):
    task = _task(
        tmp_path,
        '[faults]\npick = "one"\n[[faults.list]]\nkind = "mocap_dropout"\ntime_s = 1.0\n'
        "duration_s = -1.0\n",
    )
    with pytest.raises(Exception, match=r"faults\.list\[0\]\.duration_s"):
        gym.make("AOSoar-v0", task=task)


def test_the_benchmark_measures_a_fault_s_crash_recovery_and_throttle(tmp_path):
    from aosoar_baselines import benchmark
    from aosoar_baselines.metrics import fault_metrics
    from aosoar_baselines.report import summarize_robustness

    # A log by hand: the fault at 7 s; 0.3 m off at 10 s, back within 0.1 m at 15 s.
    log = {
        "time": np.array([5.0, 10.0, 15.0, 20.0]),
        "x": np.array([-1.0, -1.3, -1.05, -1.0]),
        "z": np.array([1.0, 1.0, 1.0, 1.0]),
        "setpoint_x": np.full(4, -1.0),
        "setpoint_z": np.full(4, 1.0),
        "throttle_pct": np.array([20.0, 40.0, 30.0, 20.0]),
    }
    m = fault_metrics(log, "gust", 7.0, None)
    assert m["recovery_s"] == 8.0 and m["crashed_after_fault"] == 0
    # 3 s of the decision at 40 %, then 5 s at 30 % and 5 s at 20 %.
    assert m["throttle_after_fault_pct"] == pytest.approx((3 * 40 + 5 * 30 + 5 * 20) / 13)
    assert math.isnan(fault_metrics(log, "", float("nan"), None)["recovery_s"])
    # A whole (short) episode of the hold policy with a motor failure at 2 s.
    task = _task(
        tmp_path,
        '[faults]\npick = "all"\n[[faults.list]]\nkind = "motor_failure"\ntime_s = 2.0\n',
    )
    text = pathlib.Path(task).read_text().replace("horizon_s = 600.0", "horizon_s = 30.0")
    pathlib.Path(task).write_text(text)
    row = benchmark._run(("hold", task, 1, None))["row"]
    assert row["fault"] == "motor_failure" and row["fault_time_s"] == 2.0
    assert row["crashed_after_fault"] == row["crashed"]
    assert row["throttle_after_fault_pct"] > 0.0
    table = summarize_robustness([row])
    assert "| hold |" in table and "motor_failure" in table
    benchmark.write_results([row], str(tmp_path))
    assert "crashes after it" in (tmp_path / "summary.md").read_text()
