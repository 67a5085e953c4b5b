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


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_trained_policy_loads_acts_and_has_its_record(algo):
    record_path = os.path.join(TRAINED, f"{algo}_default.json")
    with open(record_path) as f:
        record = json.load(f)
    assert record["algo"] == algo and record["task"] == "default"
    assert record["command"].startswith("python -m aosoar_baselines.train")
    assert record["decisions"] > 0 and "seed" in record
    env = gym.make("AOSoar-v0", task="default", decision_period_s=1.0, horizon_s=3.0)
    policy = make_policy(algo, env, seed=0)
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
