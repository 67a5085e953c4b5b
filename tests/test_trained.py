"""The trained policies kept in baselines/trained/: each loads, acts inside the action space on
the env it was trained for, on today's whole observation, and carries the record of how it was
made."""

import json
import os

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401
from aosoar_baselines.policies import TRAINED, make_policy


@pytest.mark.parametrize(
    ("algo", "task"), [("ppo", "default"), ("sac", "default"), ("sac", "cfd_21")]
)
def test_trained_policy_loads_acts_and_has_its_record(algo, task, request):
    if task == "cfd_21":
        request.getfixturevalue("cfd_dir")  # skips without the shared CFD fields
    name = algo if task == "default" else f"{algo}_{task}"
    record_path = os.path.join(TRAINED, f"{algo}_{task}.json")
    with open(record_path) as f:
        record = json.load(f)
    assert record["algo"] == algo and record["task"] == task
    assert record["command"].startswith("python -m aosoar_baselines.train")
    assert record["decisions"] > 0 and "seed" in record
    env = gym.make("AOSoar-v0", task=task, decision_period_s=1.0, horizon_s=3.0)
    policy = make_policy(name, env, seed=0)
    # Trained on the whole observation of today's env: nothing is left out or rescaled.
    assert policy.obs_len is None and policy.action_scale == 1.0
    # Trained on normalised observations, it acts on them: the statistics came with it.
    assert record["config"]["normalize_obs"] and record["vecnormalize"]
    assert policy.normalizer is not None and not policy.normalizer.training
    obs, _ = env.reset(seed=1000)
    for _ in range(3):
        action, _ = policy.predict(obs, deterministic=True)
        assert env.action_space.contains(np.asarray(action, np.float32))
        obs, *_ = env.step(action)
    # Deterministic: the same observation, the same action.
    a1, _ = policy.predict(obs, deterministic=True)
    a2, _ = policy.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a1, a2)
    env.close()


def test_a_longer_task_shows_the_model_at_most_its_own_horizon():
    # Trained on `default` (600 s), flown on `wind_sweep` (1800 s): the time left it reads is
    # clipped to what it trained with, the rest of the observation as the env gives it.
    env = gym.make("AOSoar-v0", task="wind_sweep")
    policy = make_policy("sac", env, seed=0)
    assert policy.time_left_max_s == 600.0
    obs, _ = env.reset(seed=1000)
    assert obs[-1] == 1800.0
    clipped = obs.copy()
    clipped[-1] = 600.0
    np.testing.assert_array_equal(
        policy.predict(obs, deterministic=True)[0], policy.predict(clipped, deterministic=True)[0]
    )
    assert make_policy("sac", gym.make("AOSoar-v0"), seed=0).time_left_max_s is None
