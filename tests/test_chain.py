"""The drive-train propulsion (configs/chain) through the public API: the throttle the motor
receives beside the command, in the env's info, the flight logs and physics.fly."""

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_env import physics
from aosoar_env.flightlog import FlightLog

CHAIN = __import__("pathlib").Path(__file__).resolve().parents[1] / "configs" / "chain"


def test_the_motor_receives_nothing_of_the_first_4_8_percent():
    # Held at the setpoint in the bare jet: a real command; the ESC passes (cmd - 4.8) / 86.6.
    log = physics.fly(
        [-1.5, 0.0, 1.4], 4.0, jet_speed_mps=8.5, slope_deg=0.0, every=50, config=CHAIN
    )
    cmd, motor = log["throttle_pct"], log["motor_throttle_pct"]
    assert log["end"] is None
    expected = np.clip((1110 + 7.9 * cmd - 1148) / 684 * 100, 0, 100)
    np.testing.assert_allclose(motor, expected, atol=1e-9)
    assert np.all(log["rotor_rpm"][cmd > 30] > 3000)
    # The ESC's range is narrower than the command's: at 38 % the motor receives a little more.
    terms = log["mean_cost_terms"]
    assert terms["motor_throttle_pct"] == pytest.approx(motor.mean(), abs=0.3)
    assert terms["motor_throttle_pct"] > terms["throttle_pct"]


def test_the_curve_model_s_motor_follows_the_command_with_its_lag():
    log = physics.fly([-1.5, 0.0, 1.4], 2.0, jet_speed_mps=8.5, slope_deg=0.0, every=1)
    cmd, motor = log["throttle_pct"], log["motor_throttle_pct"]
    # actuators.motor_time_constant_s = 0.043 s: a first-order lag of the command, no threshold.
    lagged = np.empty_like(cmd)
    lagged[0] = motor[0]
    gain = 1 - np.exp(-0.002 / 0.043)
    for i in range(1, len(cmd)):
        lagged[i] = lagged[i - 1] + gain * (cmd[i] - lagged[i - 1])
    np.testing.assert_allclose(motor[1:], lagged[1:], atol=1e-6)
    assert np.all(log["rotor_rpm"] == 0.0)


def test_info_and_flight_log_carry_both_throttles():
    env = FlightLog(gym.make("AOSoar-v0", task="wind_sweep", config=CHAIN, horizon_s=10.0))
    obs, info = env.reset(seed=3)
    assert info["motor_throttle_pct"] == 0.0
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert 20.0 < info["throttle_pct"] < 40.0  # the chain's standby, 29 %
    assert info["motor_throttle_pct"] == pytest.approx(
        (1110 + 7.9 * info["throttle_pct"] - 1148) / 684 * 100, abs=0.5
    )
    assert info["soared"] == (info["motor_throttle_pct"] < 1.0)
    assert "motor_throttle_pct" in env.columns
    assert env.columns["motor_throttle_pct"][-1] == info["motor_throttle_pct"]


def test_the_default_task_has_no_single_standby_throttle_with_the_chain():
    with pytest.raises(ValueError, match="standby"):
        gym.make("AOSoar-v0", config=CHAIN)
