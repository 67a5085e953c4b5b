"""A batch under an error in one env, and under Ctrl-C during a long step: the error ends that env
alone (termination "error", the message in its info), the interrupt rolls the step back whole."""

import os
import signal
import threading
import time

import gymnasium as gym
import numpy as np
import pytest

from aosoar_env.sb3 import AOSoarSB3VecEnv


def _vec(num_envs, **kw):
    return gym.make_vec(
        "AOSoar-v0", num_envs=num_envs, vectorization_mode="vector_entry_point", **kw
    )


def test_an_error_in_one_env_ends_that_env_alone():
    env = _vec(3, decision_period_s=0.5, threads=2)
    twin = _vec(3, decision_period_s=0.5, threads=2)
    obs0, _ = env.reset(seed=4)
    twin.reset(seed=4)
    env.unwrapped._batch.core._fail_next_step(1, "injected plant error")
    actions = np.array([[0.2, 0.1], [0.3, -0.2], [-0.1, 0.0]])
    obs, reward, terminated, truncated, infos = env.step(actions)
    tobs, treward, *_ = twin.step(actions)
    assert infos["termination"][1] == "error"
    assert "injected plant error" in infos["error"][1]
    assert list(infos["_error"]) == [False, True, False]
    assert (reward[1], terminated[1], truncated[1]) == (0.0, False, True)
    np.testing.assert_array_equal(obs[1], obs0[1])  # where the failed decision began
    np.testing.assert_array_equal(obs[[0, 2]], tobs[[0, 2]])
    np.testing.assert_array_equal(reward[[0, 2]], treward[[0, 2]])
    # The next step resets env 1 alone; no error is left over.
    obs, reward, terminated, truncated, infos = env.step(actions)
    tobs, *_ = twin.step(actions)
    assert reward[1] == 0.0 and not (terminated[1] or truncated[1])
    assert "error" not in infos and list(infos["termination"]) == [None, None, None]
    np.testing.assert_array_equal(obs[[0, 2]], tobs[[0, 2]])
    env.close()
    twin.close()


def test_an_error_in_the_sb3_vec_env_is_in_that_env_s_info():
    venv = AOSoarSB3VecEnv(2, decision_period_s=0.5)
    venv.seed(1)
    venv.reset()
    venv._batch.core._fail_next_step(0, "injected controller error")
    venv.step_async(np.zeros((2, 2)))
    _, _, dones, infos = venv.step_wait()
    assert list(dones) == [True, False]
    assert infos[0]["termination"] == "error" and "injected controller error" in infos[0]["error"]
    assert infos[0]["TimeLimit.truncated"] and "terminal_observation" in infos[0]
    assert "error" not in infos[1]


def test_ctrl_c_during_a_long_step_rolls_it_back_and_is_raised_promptly():
    # 8 envs of 300 s decisions: 1.2 million ticks, ~1 s or more of wall time on two threads.
    kw = dict(decision_period_s=300.0, threads=2)
    env, twin = _vec(8, **kw), _vec(8, **kw)
    obs0, _ = env.reset(seed=11)
    twin.reset(seed=11)
    actions = np.tile([0.4, -0.3], (8, 1))
    # Python leaves SIGINT ignored when it started so (a background job of a script, as CI runs
    # it): install the handler Ctrl-C meets in a terminal for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        started = time.perf_counter()
        threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT)).start()
        with pytest.raises(KeyboardInterrupt):
            env.step(actions)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - started < 0.6, "honoured within about 50 ms of wall time"
    np.testing.assert_array_equal(env.unwrapped._batch.obs, obs0)  # the arrays hold the start
    # Rolled back whole: the same step again is the uninterrupted twin's, bit for bit.
    obs, reward, terminated, truncated, infos = env.step(actions)
    tobs, treward, tterm, ttrunc, tinfos = twin.step(actions)
    np.testing.assert_array_equal(obs, tobs)
    np.testing.assert_array_equal(reward, treward)
    np.testing.assert_array_equal(infos["time"], tinfos["time"])
    assert np.all(infos["time"] > 299.0)
    env.close()
    twin.close()
