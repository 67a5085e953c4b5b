"""Ray RLlib on AOSoar-v0 (baselines/rllib.py): the env runners' native batch, one PPO iteration
with a remote env runner on a local 2-CPU Ray, reproducible from its seed, and its checkpoint.

The Ray tests are marked ``ray`` (``pytest -m ray``) and skip without the ``ray`` extra."""

import math

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_baselines import rllib
from aosoar_env.vector import AOSoarVectorEnv

# Short flights: 1 s decisions, 20 s horizon, no turbulence.
SHORT = {"turbulence": False, "horizon_s": 20.0, "decision_period_s": 1.0}


def test_env_creator_is_the_native_batch_with_spread_seeds():
    env = rllib.make_env({**SHORT, "num_envs": 2, "reward_scale": 0.5})
    assert isinstance(env.unwrapped, AOSoarVectorEnv)
    ref = gym.make_vec("AOSoar-v0", num_envs=2, vectorization_mode="vector_entry_point", **SHORT)
    # RLlib resets env runner 3 of a run with seed 10 with 13: its envs fly 13 * 2 + (0, 1).
    obs, _ = env.reset(seed=13)
    ref_obs, _ = ref.reset(seed=26)
    np.testing.assert_array_equal(obs, ref_obs)
    action = np.full((2, 2), 0.3)
    _, reward, *_ = env.step(action)
    _, ref_reward, *_ = ref.step(action)
    np.testing.assert_allclose(reward, 0.5 * ref_reward)
    env.close()
    ref.close()


@pytest.fixture(scope="module")
def local_ray():
    pytest.importorskip("ray.rllib", reason="the ray extra is not installed (pip install .[ray])")
    pytest.importorskip("torch", reason="RLlib needs torch (pip install .[ray])")
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _ppo(seed):
    return rllib.build_config(
        "ppo", seed=seed, env_config=SHORT, num_env_runners=1, num_envs_per_env_runner=2,
        training={"train_batch_size_per_learner": 64, "minibatch_size": 32, "num_epochs": 2},
    ).build_algo()  # fmt: skip


def _weights(agent):
    return [v.detach().numpy().copy() for v in agent.get_module().state_dict().values()]


@pytest.mark.ray
def test_ppo_iteration_remote_runner_reproducible_and_checkpoint(local_ray, tmp_path):
    from ray.rllib.algorithms.algorithm import Algorithm

    agent = _ppo(seed=3)
    # One remote env runner, stepping the native batch; the driver's runner has no env.
    kinds = agent.env_runner_group.foreach_env_runner(
        lambda runner: type(runner.env.unwrapped).__name__, local_env_runner=False
    )
    assert kinds == ["AOSoarVectorEnv"]
    assert agent.env_runner.env is None
    row = rllib.summary(agent.train())
    assert row["decisions_this_iter"] >= 64
    assert math.isfinite(row["total_loss"])
    assert math.isfinite(row["episode_return_mean"])
    assert all(np.all(np.isfinite(w)) for w in _weights(agent))

    # The same seed repeats the iteration: the same loss and weights.
    again = _ppo(seed=3)
    assert rllib.summary(again.train())["total_loss"] == row["total_loss"]
    for a, b in zip(_weights(agent), _weights(again), strict=True):
        np.testing.assert_array_equal(a, b)
    again.stop()

    # The checkpoint restores the weights and the observation filter: the same actions.
    path = agent.save_to_path(str(tmp_path / "checkpoint"))
    policy = rllib.RLlibPolicy.from_algorithm(agent)
    restored = Algorithm.from_checkpoint(path)
    for a, b in zip(_weights(agent), _weights(restored), strict=True):
        np.testing.assert_array_equal(a, b)
    policy2 = rllib.RLlibPolicy.from_algorithm(restored)
    env = gym.make("AOSoar-v0", **SHORT)
    policy3 = rllib.RLlibPolicy.from_checkpoint(path, env)
    obs = np.random.default_rng(0).normal(size=(4, *policy.observation_space.shape))
    action, _ = policy.predict(obs.astype(np.float32))
    assert action.shape == (4, *policy.action_space.shape)
    assert policy.action_space.contains(action[0])
    np.testing.assert_array_equal(action, policy2.predict(obs.astype(np.float32))[0])
    np.testing.assert_array_equal(action, policy3.predict(obs.astype(np.float32))[0])
    single, _ = policy.predict(obs[0].astype(np.float32))
    np.testing.assert_allclose(single, action[0], atol=1e-6)  # a batch of one: same to rounding
    restored.stop()
    agent.stop()
