"""The soak's properties, bounded for CI: over actions (finite or not, any size), seeds and reset
options, the envs never panic, their outputs stay finite and inside the observation space, and a
refused input leaves the env as it was. ``make soak`` runs the long version (docs/reliability.md).
"""

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aosoar_env.errors import AOSoarError

_ENVS = {}

_any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
_SETTINGS = dict(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _env(task="default", mode="delta"):
    key = (task, mode)
    if key not in _ENVS:
        e = gym.make("AOSoar-v0", task=task, action_mode=mode, decision_period_s=0.2)
        e.reset(seed=0)
        _ENVS[key] = e
    return _ENVS[key]


def _check_outputs(env, obs, reward, info):
    assert env.observation_space.contains(obs), obs
    assert math.isfinite(reward)
    for name, v in info.items():
        if isinstance(v, float):
            assert math.isfinite(v), name
        elif isinstance(v, np.ndarray):
            assert np.isfinite(v).all(), name


@settings(**_SETTINGS)
@given(
    action=st.lists(_any_float, min_size=2, max_size=2),
    mode=st.sampled_from(["delta", "absolute"]),
    task=st.sampled_from(["default", "no_ramp", "wind_sweep"]),
)
def test_any_action_flies_finitely_or_is_refused_leaving_the_env_unchanged(action, mode, task):
    env = _env(task, mode)
    before = env.unwrapped.get_state()
    if all(math.isfinite(v) for v in action):
        obs, reward, term, trunc, info = env.step(np.array(action, np.float64))
        _check_outputs(env, obs, reward, info)
        if term or trunc:
            env.reset(seed=1)
    else:
        with pytest.raises(AOSoarError):
            env.step(np.array(action, np.float64))
        after = env.unwrapped.get_state()
        assert after.keys() == before.keys()
        assert after["core"] == before["core"]


@settings(**_SETTINGS)
@given(seed=st.integers(0, 2**63 - 1), task=st.sampled_from(["default", "slope_sweep"]))
def test_any_seed_starts_a_finite_episode(seed, task):
    env = _env(task)
    obs, info = env.reset(seed=seed)
    _check_outputs(env, obs, 0.0, info)


@settings(**_SETTINGS)
@given(jet=_any_float, slope=st.one_of(st.none(), _any_float))
def test_any_reset_option_starts_a_finite_episode_or_is_refused_leaving_the_env_unchanged(
    jet, slope
):
    env = _env("default")
    env.reset(seed=3)
    before = env.unwrapped.get_state()
    options = {"jet_speed_mps": jet} | ({} if slope is None else {"slope_deg": slope})
    try:
        obs, info = env.reset(seed=4, options=options)
    except AOSoarError:
        assert env.unwrapped.get_state()["core"] == before["core"]
        return
    _check_outputs(env, obs, 0.0, info)
    assert info["jet_speed"] == pytest.approx(jet)


@settings(**_SETTINGS)
@given(
    rows=st.lists(st.lists(_any_float, min_size=2, max_size=2), min_size=3, max_size=3),
)
def test_a_vector_step_with_any_actions_is_finite_or_refused_whole(rows):
    if "vec" not in _ENVS:
        v = gym.make_vec("AOSoar-v0", num_envs=3, decision_period_s=0.2, threads=2)
        v.reset(seed=5)
        _ENVS["vec"] = v
    venv = _ENVS["vec"]
    actions = np.array(rows, np.float64)
    obs_before = venv.unwrapped._batch.obs.copy()
    if np.isfinite(actions).all():
        obs, reward, *_ = venv.step(actions)
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
        assert all(venv.single_observation_space.contains(o) for o in obs)
    else:
        with pytest.raises(AOSoarError):
            venv.step(actions)
        np.testing.assert_array_equal(venv.unwrapped._batch.obs, obs_before)
