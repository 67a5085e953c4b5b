"""The stable-baselines3 side of the env: SB3's check_env on the single env, and the SB3 VecEnv
over the Rust batch (seeding, same-step autoreset, terminal observations)."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import aosoar_env  # noqa: F401
from aosoar_env.sb3 import AOSoarSB3VecEnv


def test_sb3_check_env_passes_on_the_single_env():
    env = gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=10.0)
    sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_sb3_vecenv_env_i_is_the_single_env_seeded_s_plus_i_and_resets_in_the_same_step():
    n, s = 2, 11
    venv = AOSoarSB3VecEnv(n, "no_ramp", decision_period_s=1.0, horizon_s=2.0)
    venv.seed(s)
    obs = venv.reset()
    actions = np.array([[0.4, 0.0], [0.0, -0.4]], np.float32)
    o1, r1, d1, _ = venv.step(actions)
    o2, r2, d2, infos = venv.step(actions)
    assert not d1.any() and d2.all()
    for i in range(n):
        single = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0, horizon_s=2.0)
        o, _ = single.reset(seed=s + i)
        np.testing.assert_array_equal(o, obs[i])
        o, r, *_ = single.step(actions[i])
        np.testing.assert_array_equal(o, o1[i])
        assert np.float32(r) == r1[i]
        o, r, term, trunc, _ = single.step(actions[i])
        assert trunc and not term
        # The ended episode's last observation is kept apart; obs already starts the next one.
        np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
        assert infos[i]["TimeLimit.truncated"] is True
        assert not np.array_equal(o2[i], o)
        single.close()
    # The new episode's first observation sits near the start point with no decision yet.
    assert np.all(o2[:, 14:18] == 0.0)
    # That next episode is the single env's reset() without a seed (DummyVecEnv's envs continue
    # their RNGs the same way), and so is every later reset().
    third = venv.reset()
    for i in range(n):
        single = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0, horizon_s=2.0)
        single.reset(seed=s + i)
        np.testing.assert_array_equal(single.reset()[0], o2[i])
        np.testing.assert_array_equal(single.reset()[0], third[i])
        single.close()


def test_sb3_vecenv_seeded_resets_are_reproducible():
    def two_resets():
        venv = AOSoarSB3VecEnv(2, "no_ramp", decision_period_s=1.0)
        venv.seed(3)
        return venv.reset(), venv.reset()

    (a1, a2), (b1, b2) = two_resets(), two_resets()
    np.testing.assert_array_equal(a1, b1)
    np.testing.assert_array_equal(a2, b2)


def test_sb3_vecenv_rejects_bad_input():
    venv = AOSoarSB3VecEnv(2, "no_ramp", decision_period_s=1.0)
    with pytest.raises(ValueError, match="reset"):
        venv.step(np.zeros((2, 2)))
    venv.reset()
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.array([[np.nan, 0.0], [0.0, 0.0]]))
    venv.step(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros(4))  # (n, 2), not flattened
    for bad in (-1, 2**64 - 1, 1.5):  # env 1 of 2**64 - 1 would need 2**64
        with pytest.raises(ValueError, match="seed"):
            venv.seed(bad)
    with pytest.raises(ValueError, match="action_mode"):
        AOSoarSB3VecEnv(1, action_mode="sideways")
    with pytest.raises(ValueError, match="num_envs"):
        AOSoarSB3VecEnv(2.7)


def test_sb3_vecenv_get_attr_metadata_is_the_envs_as_in_dummyvecenv():
    from stable_baselines3.common.vec_env import DummyVecEnv

    dummy = DummyVecEnv([lambda: gym.make("AOSoar-v0", task="no_ramp")] * 2)
    ours = AOSoarSB3VecEnv(2, "no_ramp")
    assert ours.get_attr("metadata") == dummy.get_attr("metadata")
    assert ours.get_attr("metadata")[0]["render_fps"] > 0


def test_ppo_learns_on_the_sb3_vecenv_without_errors():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    venv = VecMonitor(AOSoarSB3VecEnv(2, "default", decision_period_s=1.0, horizon_s=5.0))
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=8, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=32)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (2, 2) and np.all(np.abs(action) <= 1.0)


def test_sb3_vecenv_infos_are_dummyvecenvs_over_single_envs():
    """Each step's infos (every field of a single env's info, the terminal observation, the
    time-limit flag) and the reset infos are those of SB3's own DummyVecEnv over single envs."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    kw = dict(task="no_ramp", decision_period_s=1.0, horizon_s=2.0)
    ours = AOSoarSB3VecEnv(2, **kw)
    dummy = DummyVecEnv([lambda: gym.make("AOSoar-v0", **kw) for _ in range(2)])
    ours.seed(21)
    dummy.seed(21)
    ours.reset()
    dummy.reset()
    actions = np.array([[0.3, -0.1], [-0.2, 0.2]], np.float32)

    def same(a: dict, b: dict) -> None:
        assert sorted(a) == sorted(b)
        for key, value in b.items():
            if isinstance(value, np.ndarray):
                np.testing.assert_array_equal(a[key], value, err_msg=key)
            else:
                assert a[key] == value, key

    ended = 0
    for _ in range(3):
        *_, done, infos = ours.step(actions)
        ended += int(done.sum())
        *_, done_d, infos_d = dummy.step(actions)
        assert (done == done_d).all()
        for a, b in zip(infos, infos_d, strict=True):
            same(a, b)
        for a, b in zip(ours.reset_infos, dummy.reset_infos, strict=True):
            same(a, b)
    assert ended == 2  # both episodes reached the horizon on the way, and were reset
