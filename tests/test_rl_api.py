"""What an RL user's tools expect of AOSoar-v0: the bare id in any process, the spec's episode
length, reset options, bounded observations, state and pickling, typed errors."""

import copy
import pathlib
import pickle
import subprocess
import sys
import warnings

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aosoar_env
from aosoar_env.env import OBSERVATION_FIELDS, OBSERVATION_NAMES
from aosoar_env.errors import AOSoarError, ConfigError, SetpointError, StateError

SHORT = dict(decision_period_s=1.0, horizon_s=12.0)


def short_env(**kw):
    return gym.make("AOSoar-v0", **{**SHORT, **kw})


def test_the_bare_id_works_in_a_process_that_never_imported_the_package():
    code = (
        "import sys, gymnasium as gym\n"
        "e = gym.make('AOSoar-v0', task='no_ramp', decision_period_s=1.0, horizon_s=3.0)\n"
        "print(type(e.unwrapped).__name__, e.spec.max_episode_steps)\n"
        "v = gym.make_vec('AOSoar-v0', num_envs=2, vectorization_mode='vector_entry_point')\n"
        "print(type(v).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["AOSoarEnv", "3", "AOSoarVectorEnv"]


def test_the_start_up_hook_does_not_import_gymnasium_or_the_extension():
    code = "import sys; print('gymnasium' in sys.modules, 'aosoar_env._core' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_spec_max_episode_steps_is_the_tasks_decisions_and_time_aware_wrappers_work():
    assert gym.make("AOSoar-v0").spec.max_episode_steps == 120  # 600 s of 5 s decisions
    e = short_env()
    assert e.spec.max_episode_steps == 12
    w = gym.wrappers.TimeAwareObservation(e)
    obs, _ = w.reset(seed=1)
    assert obs.shape == (len(OBSERVATION_NAMES) + 1,)
    steps, done = 0, False
    while not done:
        *_, term, trunc, _ = w.step(np.zeros(2, np.float32))
        steps, done = steps + 1, term or trunc
    assert steps == 12 and trunc


def test_the_observation_space_is_finite_named_and_checked_without_warnings():
    e = short_env()
    space = e.observation_space
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    assert np.all(space.low < space.high)
    assert len(OBSERVATION_FIELDS) == space.shape[0] and OBSERVATION_NAMES[-1] == "time_left_s"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(e.unwrapped, skip_render_check=True)
    obs, _ = e.reset(seed=3)
    assert obs[-1] == 12.0
    for k in range(4):
        obs, *_, info = e.step(np.array([0.2, 0.1], np.float32))
        assert space.contains(obs) and info["termination"] is None
        assert obs[-1] == pytest.approx(12.0 - (k + 1), abs=1e-4)


def test_options_change_the_conditions_and_nothing_else_drawn_from_the_seed():
    e = short_env()
    _, plain = e.reset(seed=7)
    _, slope = e.reset(seed=7, options={"slope_deg": 24.0})
    assert slope["slope_deg"] == 24.0 and slope["jet_speed"] == plain["jet_speed"]
    _, both = e.reset(seed=7, options={"jet_speed_mps": [[0.0, 9.0], [5.0, 9.5]], "slope_deg": 22})
    assert (both["jet_speed"], both["slope_deg"]) == (9.0, 22.0)
    for _ in range(6):
        *_, info = e.step(np.zeros(2, np.float32))
    assert info["jet_speed"] == 9.5
    start = [-2.2, 0.0, 1.3]
    _, at = e.reset(seed=7, options={"start": start, "jet_speed_mps": 9.0})
    assert np.allclose(at["position"], start, atol=1e-9)
    standby = {"standby_throttle_pct": 25.0, "standby_ahead_of_edge_m": 1.2}
    _, sb = e.reset(seed=7, options={"start": standby})
    assert not np.allclose(sb["position"], plain["position"])


def test_the_turbulence_seed_option_picks_the_turbulence_alone():
    e = short_env()

    def fly(seed, turbulence_seed):
        e.reset(seed=seed, options={"turbulence_seed": turbulence_seed})
        return [e.step(np.zeros(2, np.float32))[0] for _ in range(2)]

    a, b, c = fly(1, 5), fly(2, 5), fly(1, 6)
    # Same conditions (seed), same turbulence: the same flight; another turbulence seed: another.
    assert all(np.array_equal(x, y) for x, y in zip(a, fly(1, 5), strict=True))
    assert not np.array_equal(a[-1], c[-1])
    assert not np.array_equal(a[-1], b[-1])


def test_bad_options_raise_config_errors_naming_the_option():
    e = short_env()
    with pytest.raises(ConfigError, match="unknown option") as info:
        e.reset(seed=0, options={"jet_speed": 9.0})
    assert info.value.key == "options.jet_speed" and "slope_deg" in info.value.allowed
    with pytest.raises(ConfigError) as info:
        e.reset(seed=0, options={"slope_deg": 60.0})
    assert info.value.key == "options.slope_deg" and info.value.allowed == (0.0, 45.0)
    with pytest.raises(ConfigError, match="options.start"):
        e.reset(seed=0, options={"start": [1.0, 2.0]})
    with pytest.raises(ConfigError, match="standby_ahead_of_edge_m"):
        e.reset(seed=0, options={"start": {"standby_throttle_pct": 20.0}})
    with pytest.raises(ValueError):  # every AOSoar error is a ValueError
        e.reset(seed=0, options={"jet_speed_mps": "fast"})
    with pytest.raises(SetpointError, match="no trimmed start|outside|jet"):
        e.reset(seed=0, options={"start": [5.0, 0.0, 9.0]})


def test_vector_env_seed_lists_options_and_partial_resets():
    v = gym.make_vec("AOSoar-v0", num_envs=3, vectorization_mode="vector_entry_point", **SHORT)
    single = short_env()
    obs, _ = v.reset(seed=[10, 20, 30], options={"slope_deg": 23.0})
    for i, s in enumerate((10, 20, 30)):
        o, info = single.reset(seed=s, options={"slope_deg": 23.0})
        assert np.array_equal(obs[i], o) and info["slope_deg"] == 23.0
    for _ in range(2):
        obs, *_ = v.step(np.zeros((3, 2), np.float32))
    kept = obs.copy()
    mask = np.array([False, True, False])
    obs, infos = v.reset(seed=[None, 40, None], options={"reset_mask": mask})
    assert np.array_equal(obs[0], kept[0]) and np.array_equal(obs[2], kept[2])
    assert np.array_equal(obs[1], single.reset(seed=40)[0])
    assert list(infos["_time"]) == [False, True, False]
    # The envs not reset fly on: env 0 is three decisions into its episode of seed 10.
    obs, *_, infos = v.step(np.zeros((3, 2), np.float32))
    assert infos["time"][0] == pytest.approx(3.0) and infos["time"][1] == pytest.approx(1.0)
    with pytest.raises(AOSoarError, match="reset_mask"):
        v.reset(options={"reset_mask": [1, 0, 1]})
    with pytest.raises(ConfigError, match="unknown option"):
        v.reset(options={"mask": mask})
    with pytest.raises(AOSoarError, match="3 envs"):
        v.reset(seed=[1, 2])
    v.close()


def _continues_alike(a, b, steps=3):
    rng = np.random.default_rng(0)
    for _ in range(steps):
        act = rng.uniform(-1, 1, 2).astype(np.float32)
        oa, ra, ta, tra, ia = a.step(act)
        ob, rb, tb, trb, ib = b.step(act)
        assert np.array_equal(oa, ob) and ra == rb and (ta, tra) == (tb, trb)
        assert ia["position"].tolist() == ib["position"].tolist()


@pytest.mark.parametrize("copier", ["pickle", "cloudpickle", "deepcopy", "state"])
def test_a_copy_continues_bit_for_bit(copier):
    e = short_env()
    e.reset(seed=5)
    for _ in range(3):
        e.step(np.array([0.5, -0.5], np.float32))
    if copier == "pickle":
        c = pickle.loads(pickle.dumps(e))
    elif copier == "cloudpickle":
        c = cloudpickle.loads(cloudpickle.dumps(e))
    elif copier == "deepcopy":
        c = copy.deepcopy(e)
    else:
        # Gymnasium's OrderEnforcing wrapper wants a reset first: state goes to the env itself.
        e = e.unwrapped
        c = short_env(task="default").unwrapped
        c.set_state(e.get_state())
    assert c.spec.max_episode_steps == e.spec.max_episode_steps
    _continues_alike(e, c)
    # Later episodes too: the unseeded resets draw from the same stream.
    assert np.array_equal(e.reset()[0], c.reset()[0])
    _continues_alike(e, c, steps=2)


def test_a_state_before_any_reset_and_a_state_of_another_task_are_handled():
    fresh = short_env().unwrapped
    e = short_env().unwrapped
    e.set_state(fresh.get_state())
    with pytest.raises(StateError, match="reset"):
        e.step(np.zeros(2))
    other = short_env(task="no_ramp").unwrapped
    other.reset(seed=1)
    with pytest.raises(StateError, match="no_ramp"):
        e.set_state(other.get_state())
    with pytest.raises(StateError, match="not an AOSoar env state"):
        e.set_state({**other.get_state(), "core": b"junk"})


def test_errors_are_typed_with_file_key_and_allowed(tmp_path):
    assert issubclass(ConfigError, AOSoarError) and issubclass(AOSoarError, ValueError)
    assert aosoar_env.errors.ConfigError is ConfigError
    text = (pathlib.Path(__file__).parents[1] / "configs" / "aircraft.toml").read_text()
    (tmp_path / "aircraft.toml").write_text(text.replace("mass_kg = 0.716", "mass_kg = -1.0", 1))
    with pytest.raises(ConfigError) as info:
        gym.make("AOSoar-v0", config=tmp_path)
    e = info.value
    assert e.file.endswith("aircraft.toml") and e.key == "mass.mass_kg"
    assert e.allowed == (0.0, 100.0)
    assert str(e).startswith(e.file)  # the message as before
    with pytest.raises(StateError):
        short_env().unwrapped.step(np.zeros(2))
    with pytest.raises(AOSoarError, match="not finite"):
        e2 = short_env()
        e2.reset(seed=0)
        e2.step(np.array([np.nan, 0.0]))
