"""The Gymnasium environment AOSoar-v0: the single env."""

import pathlib

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

import aosoar_env  # noqa: F401  (registers AOSoar-v0)


@pytest.fixture
def env():
    e = gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=20.0)
    yield e
    e.close()


def test_registered_and_make_by_module_path():
    e = gym.make("aosoar_env:AOSoar-v0", task="no_ramp", decision_period_s=1.0)
    obs, info = e.reset(seed=0)
    assert e.observation_space.contains(obs)
    assert info["jet_speed"] == 8.5
    e.close()


def test_make_by_module_path_in_a_process_that_never_imported_the_package():
    import subprocess
    import sys

    code = (
        "import sys, gymnasium as gym\n"
        "assert 'aosoar_env.env' not in sys.modules\n"
        "e = gym.make('aosoar_env:AOSoar-v0', task='no_ramp')\n"
        "print(type(e.unwrapped).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "AOSoarEnv"


def test_the_decision_s_cost_terms_are_means_over_its_ticks():
    from aosoar_env.flightlog import FlightLog

    e = FlightLog(gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=3.0), per="tick", every=1)
    e.reset(seed=5)
    for _ in range(2):
        _, _, _, _, info = e.step(np.array([-1.0, -1.0], np.float32))
        ticks = e.columns
        last = ticks["decision"] == ticks["decision"].max()
        # The throttle command of each of the decision's 500 ticks, averaged.
        assert last.sum() == 500
        assert info["throttle_pct"] == pytest.approx(ticks["throttle_pct"][last].mean(), rel=1e-9)
    e.close()


def test_the_mean_pitch_increment_is_observed_and_not_in_the_reward():
    from aosoar_env.env import OBSERVATION_NAMES

    assert len(OBSERVATION_NAMES) == 23 and OBSERVATION_NAMES[21] == "mean_abs_pitch_increment"
    # The entries before it keep the indices of the 21-entry observation.
    assert OBSERVATION_NAMES.index("setpoint_z") == 20
    e = gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=4.0)
    obs, _ = e.reset(seed=1000)
    assert obs.shape == (23,) and obs[21] == 0.0
    gains = e.unwrapped.cost_gains
    for action in ([0.0, 0.0], [1.0, -1.0], [-1.0, 1.0]):
        obs, reward, *_, info = e.step(np.array(action, np.float32))
        assert np.isfinite(obs[21]) and obs[21] >= 0.0
        # The reward is the paper's cost: the pitch rate's term, not the increment's.
        terms = (info["throttle_pct"], info["abs_xdot"], info["abs_zdot"], info["abs_pitch_rate"])
        assert reward == pytest.approx(-np.dot(gains, terms), rel=1e-12)
        assert obs[17] == np.float32(info["abs_pitch_rate"])
    assert obs[21] > 0.0  # the loop commanded some pitch while it moved
    # After a reset, no decision yet: 0 again.
    obs, _ = e.reset(seed=1001)
    assert obs[21] == 0.0
    e.close()


def test_gymnasium_check_env(env):
    check_env(env.unwrapped, skip_render_check=True)


def test_same_seed_same_episode(env):
    def run(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in ([0.5, 0.0], [0.0, -0.5], [0.0, 0.0]):
            obs, r, term, trunc, info = env.step(np.array(a, np.float32))
            out += [obs, np.array([r, term, trunc])]
        return out

    a, b = run(7), run(7)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[-2], run(8)[-2])


def test_reward_is_minus_the_cost_and_info(env):
    env.reset(seed=1)
    _, reward, term, trunc, info = env.step(np.zeros(2, np.float32))
    assert not term and not trunc
    assert reward == pytest.approx(-info["cost"])
    expected = (
        9.6 * info["throttle_pct"]
        + 1.6 * info["abs_xdot"]
        + 1.0 * info["abs_zdot"]
        + 10.0 * info["abs_pitch_rate"]
    )
    assert info["cost"] == pytest.approx(expected)
    for key in ("position", "setpoint", "airspeed", "slope_deg", "time", "soared", "termination"):
        assert key in info


def test_truncated_at_the_horizon():
    e = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=5.0, horizon_s=10.0)
    e.reset(seed=0)
    assert e.step(np.zeros(2, np.float32))[3] is False
    assert e.step(np.zeros(2, np.float32))[3] is True
    e.close()


def test_bad_inputs_raise_and_leave_the_env_usable(env):
    with pytest.raises(ValueError, match="reset"):
        gym.make("AOSoar-v0").unwrapped.step(np.zeros(2))
    env.reset(seed=2)
    before = env.unwrapped._core.setpoint()
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))
    assert env.unwrapped._core.setpoint() == before
    env.step(np.zeros(2, np.float32))
    with pytest.raises(ValueError, match="no_such_task") as unknown:
        gym.make("AOSoar-v0", task="no_such_task")
    for known in ("default", "wind_sweep", "slope_sweep", "no_ramp"):
        assert known in str(unknown.value)
    with pytest.raises(ValueError, match="decision_period_s"):
        gym.make("AOSoar-v0", decision_period_s=-1.0)
    with pytest.raises(ValueError, match="action_mode"):
        gym.make("AOSoar-v0", action_mode="sideways")


def test_a_step_after_the_episode_ended_asks_for_a_reset():
    e = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0, horizon_s=2.0).unwrapped
    e.reset(seed=0)
    e.step(np.zeros(2, np.float32))
    *_, truncated, _ = e.step(np.zeros(2, np.float32))
    assert truncated
    with pytest.raises(ValueError, match="ended.*reset"):
        e.step(np.zeros(2, np.float32))
    e.reset()
    e.step(np.zeros(2, np.float32))
    e.close()


def test_a_refused_action_changes_nothing_a_twin_env_would_see():
    """NaN and inf actions raise, and the episode goes on bit for bit as if they never came."""
    a = gym.make("AOSoar-v0", task="default", decision_period_s=1.0)
    b = gym.make("AOSoar-v0", task="default", decision_period_s=1.0)
    a.reset(seed=7)
    b.reset(seed=7)
    for bad in ([np.nan, 0.0], [0.0, np.inf], [-np.inf, 0.5]):
        with pytest.raises(ValueError, match="finite"):
            a.step(np.array(bad, np.float32))
    for action in ([0.5, -0.2], [0.0, 0.0]):
        oa, ra, *_ = a.step(np.array(action, np.float32))
        ob, rb, *_ = b.step(np.array(action, np.float32))
        assert oa.tobytes() == ob.tobytes() and ra == rb
    a.close()
    b.close()


def test_absolute_actions_are_setpoints_relative_to_the_edge():
    e = gym.make("AOSoar-v0", task="no_ramp", action_mode="absolute", decision_period_s=1.0)
    e.reset(seed=0)
    x_edge, z_edge = e.unwrapped._core.top_edge()
    _, _, _, _, info = e.step(np.array([1.0, 1.3], np.float32))
    np.testing.assert_allclose(info["setpoint"], [x_edge + 1.0, 0.0, z_edge + 1.3], atol=1e-6)
    e.close()


def test_default_task_starts_at_a_standby_across_its_conditions():
    # Jet 8-10 m/s, slope 21-26 deg drawn per episode: every reset finds its ~20 % standby, and
    # holding it for a decision takes about that: 18-22 %, the closed loop holding within ~1.5 %
    # of its trim there (docs/control.md: 18.5 % against the trim's 19.5 %).
    e = gym.make("AOSoar-v0", decision_period_s=1.0)
    for seed in range(30):
        _, info = e.reset(seed=seed)
        assert 8.0 <= info["jet_speed"] <= 10.0 and 21.0 <= info["slope_deg"] <= 26.0
        if seed < 8:
            _, _, _, _, info = e.step(np.zeros(2, np.float32))
            assert 18.0 <= info["throttle_pct"] <= 22.0, (seed, info["throttle_pct"])
    e.close()


def test_make_vec_env_i_equals_a_single_env_seeded_s_plus_i():
    n, s = 3, 40
    venv = gym.make_vec("AOSoar-v0", num_envs=n, decision_period_s=1.0, horizon_s=3.0)
    assert type(venv).__name__ == "AOSoarVectorEnv"
    obs, _ = venv.reset(seed=s)
    actions = np.array([[0.5, 0.0], [0.0, -0.5], [-0.3, 0.3]], np.float32)
    steps = [venv.step(actions) for _ in range(3)]
    for i in range(n):
        single = gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=3.0)
        o, _ = single.reset(seed=s + i)
        np.testing.assert_array_equal(o, obs[i])
        for k in range(3):
            o, r, term, trunc, _ = single.step(actions[i])
            np.testing.assert_array_equal(o, steps[k][0][i])
            assert r == steps[k][1][i] and term == steps[k][2][i] and trunc == steps[k][3][i]
        single.close()
    # Next-step autoreset: after the truncation, the next step resets (reward 0, not done), and
    # its infos are the new episodes' first (time 0, no cost yet), as a single env's reset gives.
    assert steps[2][3].all()
    obs4, rew4, term4, trunc4, info4 = venv.step(actions)
    assert np.all(rew4 == 0.0) and not term4.any() and not trunc4.any()
    assert np.all(info4["time"] == 0.0) and np.all(info4["cost"] == 0.0)
    assert np.all(steps[1][4]["time"] > 1.9)
    # The episodes after the first are a single env's too: its reset() without a seed.
    later = [venv.step(actions) for _ in range(2)]
    again, _ = venv.reset()
    for i in range(n):
        single = gym.make("AOSoar-v0", decision_period_s=1.0, horizon_s=3.0)
        single.reset(seed=s + i)
        o, _ = single.reset()
        np.testing.assert_array_equal(o, obs4[i])
        for k in range(2):
            o, r, *_ = single.step(actions[i])
            np.testing.assert_array_equal(o, later[k][0][i])
            assert r == later[k][1][i]
        o, _ = single.reset()
        np.testing.assert_array_equal(o, again[i])
        single.close()
    venv.close()


def test_vector_env_infos_are_those_of_gymnasiums_sync_vector_env():
    """Every field of a single env's info, with the same values and masks as Gymnasium's own
    SyncVectorEnv over single envs, at reset, over steps and through an autoreset."""
    kw = dict(num_envs=2, decision_period_s=1.0, horizon_s=2.0)
    native = gym.make_vec("AOSoar-v0", **kw)
    sync = gym.make_vec("AOSoar-v0", vectorization_mode="sync", **kw)
    outs = [(native.reset(seed=5)[1], sync.reset(seed=5)[1])]
    actions = np.array([[0.4, -0.2], [-0.3, 0.1]], np.float32)
    for _ in range(4):
        outs.append((native.step(actions)[4], sync.step(actions)[4]))
    for a, b in outs:
        assert sorted(a) == sorted(b)
        for key in b:
            if b[key].dtype == object:
                assert list(a[key]) == list(b[key]), key
            else:
                np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert np.all(outs[3][0]["time"] == 0.0)  # the autoreset step
    native.close()
    sync.close()


def test_vector_env_infos_name_why_a_flight_ended(tmp_path):
    # The bare jet with one fault an episode at 1 s, drawn from its seed: a motor failure (the
    # flight needs 38 % throttle and glides onto the plate) or an elevator at full effect (no
    # change). Seed 5 gives env 0 the motor failure and env 1 the other.
    task = tmp_path / "no_ramp_faulted.toml"
    no_ramp = (
        pathlib.Path(__file__).resolve().parents[1] / "configs/tasks/no_ramp.toml"
    ).read_text()
    task.write_text(
        no_ramp.replace('name = "no_ramp"', 'name = "no_ramp_faulted"')
        + '\n[faults]\npick = "one"\n'
        + '[[faults.list]]\nkind = "motor_failure"\ntime_s = 1.0\n'
        + '[[faults.list]]\nkind = "elevator_effectiveness"\nfactor = 1.0\ntime_s = 1.0\n'
    )
    venv = gym.make_vec("AOSoar-v0", num_envs=2, task=str(task), decision_period_s=2.0)
    venv.reset(seed=5)
    for _ in range(20):
        _, _, term, _, info = venv.step(np.zeros((2, 2), np.float32))
        if term.any():
            break
    assert term[0] and not term[1]
    assert info["_termination"].tolist() == [True, True]  # every env has an info (SyncVectorEnv)
    assert info["termination"][0] == "crash: ramp (after motor_failure at 1.0 s)"
    assert info["termination"][1] is None
    venv.close()


def test_vector_env_refuses_seeds_that_are_not_whole_numbers():
    venv = gym.make_vec("AOSoar-v0", num_envs=2, task="no_ramp", decision_period_s=1.0)
    with pytest.raises(ValueError, match="one integer"):
        venv.reset(seed=1.5)
    with pytest.raises(ValueError, match=r"seed\[1\]"):
        venv.reset(seed=[1, 2.5])
    venv.close()


def test_seeds_are_integers_within_the_cores_64_bits_and_never_wrap_round():
    env = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0)
    venv = gym.make_vec("AOSoar-v0", num_envs=2, task="no_ramp", decision_period_s=1.0)
    for reset in (env.reset, venv.reset):
        for bad in (-1, 2**64, 2.5, True):
            with pytest.raises(ValueError, match="seed"):
                reset(seed=bad)
    with pytest.raises(ValueError, match=r"env i gets seed \+ i"):
        venv.reset(seed=2**64 - 1)  # env 1 would need 2**64
    # The top seed is a seed of its own, and numpy integers seed as Python ones do.
    top, _ = env.reset(seed=2**64 - 1)
    zero, _ = env.reset(seed=0)
    assert not np.array_equal(top, zero)
    np.testing.assert_array_equal(venv.reset(seed=np.int64(3))[0], venv.reset(seed=3)[0])
    np.testing.assert_array_equal(env.reset(seed=np.uint64(4))[0], env.reset(seed=4)[0])
    for bad in (2.7, -1, 0):
        with pytest.raises(ValueError, match="num_envs"):
            gym.make_vec("AOSoar-v0", num_envs=bad, task="no_ramp")
    with pytest.raises(ValueError, match="threads"):
        gym.make_vec("AOSoar-v0", num_envs=2, task="no_ramp", threads=-1)
    env.close()
    venv.close()


def test_decision_periods_are_whole_ticks_and_fit_the_horizon():
    with pytest.raises(ValueError, match="not a whole number of the plant's 0.002 s ticks"):
        gym.make("AOSoar-v0", task="no_ramp", decision_period_s=0.003)
    with pytest.raises(ValueError, match="horizon_s: 1 s is shorter than one decision"):
        gym.make("AOSoar-v0", task="no_ramp", horizon_s=1.0)


def test_vector_env_rejects_bad_actions():
    venv = gym.make_vec("AOSoar-v0", num_envs=2, task="no_ramp", decision_period_s=1.0)
    with pytest.raises(ValueError, match="reset"):
        venv.step(np.zeros((2, 2)))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.array([[np.nan, 0.0], [0.0, 0.0]]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 2)))
    venv.step(np.zeros((2, 2)))
    venv.close()


_PROPERTY_ENV = {}


@settings(max_examples=60, deadline=None)
@given(
    action=st.lists(
        st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=2, max_size=2
    ),
    mode=st.sampled_from(["delta", "absolute"]),
)
def test_any_finite_action_is_clipped_and_keeps_the_setpoint_in_the_search_region(action, mode):
    if mode not in _PROPERTY_ENV:
        e = gym.make("AOSoar-v0", task="no_ramp", action_mode=mode, decision_period_s=0.1)
        e.reset(seed=0)
        _PROPERTY_ENV[mode] = e
    env = _PROPERTY_ENV[mode]
    obs, _, term, trunc, info = env.step(np.array(action, np.float64))
    assert env.observation_space.contains(obs)
    (x0, x1), (z0, z1) = env.unwrapped._core.region()
    x, _, z = info["setpoint"]
    assert x0 - 1e-9 <= x <= x1 + 1e-9 and z0 - 1e-9 <= z <= z1 + 1e-9
    if term or trunc:
        env.reset(seed=0)


def test_config_folder_controller_is_flown(tmp_path):
    """A config folder's controller.toml replaces the built-in one (env and vector env alike);
    an invalid value in it names the file and the key."""
    import pathlib
    import shutil

    repo_configs = pathlib.Path(__file__).resolve().parents[1] / "configs"
    shutil.copy(repo_configs / "controller.toml", tmp_path / "controller.toml")

    def first_position(config):
        env = gym.make("AOSoar-v0", task="default", config=config)
        env.reset(seed=3)
        obs, _, _, _, _ = env.step(np.array([1.0, 0.0], dtype=np.float32))
        env.close()
        return obs

    same = first_position(tmp_path)
    assert np.array_equal(same, first_position(None)), "an unchanged copy flies the same"
    text = (tmp_path / "controller.toml").read_text()
    slow = text.replace("pos_gain_horizontal = 1.0", "pos_gain_horizontal = 0.2")
    assert slow != text
    (tmp_path / "controller.toml").write_text(slow)
    moved = first_position(tmp_path)
    assert not np.array_equal(moved, same), "the folder's gains are the ones flown"
    vec = gym.make_vec("AOSoar-v0", num_envs=1, task="default", config=tmp_path)
    vec.reset(seed=3)
    vobs, _, _, _, _ = vec.step(np.array([[1.0, 0.0]], dtype=np.float32))
    vec.close()
    assert np.array_equal(vobs[0], moved)
    (tmp_path / "controller.toml").write_text(text.replace("rate_hz = 500.0", "rate_hz = -5.0"))
    with pytest.raises(ValueError) as err:
        gym.make("AOSoar-v0", task="default", config=tmp_path)
    assert "controller.toml" in str(err.value) and "loop.rate_hz" in str(err.value)
