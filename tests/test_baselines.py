"""AOSearch exactly as the paper's Algorithm 1, the policy factory, and the benchmark's
metrics and files."""

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aosoar_baselines import benchmark
from aosoar_baselines.aosearch import DIRECTIONS, DIRECTIONS_8, AOSearch, AOSearchConfig
from aosoar_baselines.policies import make_policy
from aosoar_env import physics
from aosoar_env.env import OBSERVATION_NAMES, task_cost_gains

REPO_CONFIGS = Path(__file__).resolve().parents[1] / "configs"
CFG = AOSearchConfig.load()
REF = AOSearchConfig.load(variant="reference")
GAINS = task_cost_gains()
THROTTLE = OBSERVATION_NAMES.index("mean_throttle_pct")


def obs_with_cost(cost: float) -> np.ndarray:
    """An observation whose last decision cost `cost` (all of it from the throttle term)."""
    o = np.zeros(len(OBSERVATION_NAMES), np.float32)
    o[THROTTLE] = cost / GAINS[0]
    return o


def moves(search: AOSearch, costs) -> list[np.ndarray]:
    """The setpoint moves (m) AOSearch makes after decisions of these costs (after the first,
    measuring, step of an episode)."""
    out = [search.predict(obs_with_cost(0.0), episode_start=np.array([True]))[0]]
    assert np.all(out[0] == 0.0)
    out = [search.predict(obs_with_cost(c))[0] * search.max_step_m for c in costs]
    return [np.round(m.astype(np.float64), 6) for m in out]


def test_config_is_the_papers():
    assert CFG.threshold == 43.0 and GAINS == (9.6, 1.6, 1.0, 10.0)
    assert AOSearch().gains == GAINS
    assert [CFG.step_size(c) for c in (200, 129, 128.9, 86, 64.5, 64.4, 43)] == [
        0.3, 0.3, 0.2, 0.2, 0.1, 0.05, 0.05,
    ]  # fmt: skip


def test_keeps_direction_while_the_cost_falls_then_steps_back_and_picks_a_random_one():
    s = AOSearch(seed=3)
    m = moves(s, [200.0, 150.0, 100.0, 120.0, 90.0])
    d0 = m[0] / 0.3
    assert any(np.array_equal(d0, d) for d in DIRECTIONS)
    # Falling cost: same direction, step by the cost (0.3 m >= 3 thr, 0.2 m >= 2 thr).
    np.testing.assert_allclose(m[1], 0.3 * d0)
    np.testing.assert_allclose(m[2], 0.2 * d0)
    # Rising cost (120 > 100): step back, the opposite direction, 0.2 m (>= 2 thr) ...
    np.testing.assert_allclose(m[3], -0.2 * d0)
    # ... and, the cost falling after the return, a random direction, 0.2 m ...
    assert any(np.allclose(m[4], 0.2 * d) for d in DIRECTIONS)
    # ... random indeed: over seeds, not always the same one.
    after = {
        tuple(moves(AOSearch(seed), [200.0, 150.0, 100.0, 120.0, 90.0])[4]) for seed in range(30)
    }
    assert len(after) > 1


def test_stays_below_the_threshold_and_searches_again_above_it():
    s = AOSearch(seed=0)
    m = moves(s, [150.0, 42.9, 40.0, 30.0, 60.0, 50.0])
    assert all(np.all(x == 0.0) for x in m[1:4])
    # Above the threshold again: a fresh search, a random direction, 0.05 m (< 1.5 thr) ...
    assert any(np.allclose(m[4], 0.05 * d) for d in DIRECTIONS)
    # ... kept while the cost falls.
    np.testing.assert_allclose(m[5], m[4])
    # Over seeds, the direction after a stay is not always the same.
    firsts = {tuple(moves(AOSearch(seed), [150.0, 40.0, 60.0])[2]) for seed in range(30)}
    assert len(firsts) > 1


def test_random_choices_come_from_the_seed_and_each_env_of_a_batch_has_its_own_search():
    costs = [200.0, 250.0, 150.0, 120.0, 130.0, 100.0]
    assert all(
        np.array_equal(a, b)
        for a, b in zip(moves(AOSearch(7), costs), moves(AOSearch(7), costs), strict=True)
    )
    runs = {tuple(np.concatenate(moves(AOSearch(seed), costs))) for seed in range(20)}
    assert len(runs) > 1
    s = AOSearch(5)
    batch = np.stack([obs_with_cost(0.0), obs_with_cost(0.0)])
    a, _ = s.predict(batch, episode_start=np.array([True, True]))
    assert a.shape == (2, 2) and np.all(a == 0.0)
    a, _ = s.predict(np.stack([obs_with_cost(200.0), obs_with_cost(10.0)]))
    # A 0.3 m step (cost >= 3 thr) in units of the env's largest move.
    assert np.abs(a[0]).max() == pytest.approx(0.3 / s.max_step_m) and np.all(a[1] == 0.0)


def ref(seed: int = 0, **changes) -> AOSearch:
    """The reference variant, its configuration changed by ``changes``."""
    import dataclasses

    return AOSearch(seed, config=dataclasses.replace(REF, **changes))


def is_one_of(move, size, directions) -> bool:
    return any(np.allclose(move, size * d) for d in directions)


def test_the_reference_variant_has_the_reference_codes_numbers_and_paper_is_the_default():
    assert CFG.variant == "paper" and REF.variant == "reference"
    assert REF.threshold == 50.0 and REF.cost_since_last_move and not CFG.cost_since_last_move
    assert [REF.step_size(c) for c in (250, 249.9, 150, 149.9, 75, 74.9, 50)] == [
        0.5, 0.3, 0.3, 0.1, 0.1, 0.05, 0.05,
    ]  # fmt: skip
    # Eight directions: the paper's four and the diagonals, S along x and along z.
    assert len(REF.directions) == 8 and np.array_equal(REF.directions[:4], DIRECTIONS)
    assert {tuple(d) for d in DIRECTIONS_8[4:]} == {(1, 1), (1, -1), (-1, 1), (-1, -1)}
    assert np.array_equal(CFG.directions, DIRECTIONS)
    # The policies: "aosearch" flies the file's variant (the paper's), "aosearch_ref" the other.
    assert make_policy("aosearch").config == CFG
    assert make_policy("aosearch_ref").config == REF


def test_the_reference_variant_weighs_the_pitch_increment_not_the_pitch_rate():
    o = np.zeros(len(OBSERVATION_NAMES), np.float32)
    o[OBSERVATION_NAMES.index("mean_abs_pitch_rate")] = 2.0
    o[OBSERVATION_NAMES.index("mean_abs_pitch_increment")] = 0.5
    o[THROTTLE] = 1.0
    assert ref().cost(o) == pytest.approx(GAINS[0] * 1.0 + GAINS[3] * 0.5)
    assert AOSearch().cost(o) == pytest.approx(GAINS[0] * 1.0 + GAINS[3] * 2.0)


def test_the_reference_variant_keeps_steps_back_and_picks_any_of_eight_after_a_return():
    s = ref(seed=3)
    m = moves(s, [300.0, 200.0, 100.0, 120.0, 90.0])
    d0 = m[0] / 0.5
    assert any(np.array_equal(d0, d) for d in DIRECTIONS_8)
    # Falling cost: the same direction, by the cost: 0.5 m >= 5 thr, 0.3 m >= 3 thr, 0.1 m.
    np.testing.assert_allclose(m[1], 0.3 * d0)
    np.testing.assert_allclose(m[2], 0.1 * d0)
    # Rising: back the opposite way (a diagonal's opposite is the other diagonal) ...
    np.testing.assert_allclose(m[3], -0.1 * d0)
    # ... then, falling after the return, a random one of the eight.
    assert is_one_of(m[4], 0.1, DIRECTIONS_8)
    after = {tuple(moves(ref(seed), [300.0, 200.0, 100.0, 120.0, 90.0])[4]) for seed in range(40)}
    assert len(after) > 1
    # Every one of the eight comes first for some seed; a diagonal moves S along both axes.
    firsts = {tuple(moves(ref(seed), [300.0])[0] / 0.5) for seed in range(60)}
    assert firsts == {tuple(d) for d in DIRECTIONS_8}
    diagonal = next(seed for seed in range(60) if np.all(moves(ref(seed), [300.0])[0] != 0))
    np.testing.assert_allclose(np.abs(moves(ref(diagonal), [300.0])[0]), [0.5, 0.5])


def test_the_reference_variant_compares_the_mean_since_its_last_move():
    # Stays while the mean since the move is under 50 (40, then 47.5, then 46.7) ...
    costs = [300.0, 40.0, 55.0, 45.0, 70.0, 45.0]
    m = moves(ref(0), costs)
    assert not np.all(m[0] == 0.0)
    assert all(np.all(x == 0.0) for x in m[1:4])
    # ... searches again when it reaches 50 (40, 55, 45, 70: 52.5), a 0.05 m step in a random
    # direction (52.5 < 1.5 thr), and restarts the mean: the next 45 alone is under 50, a stay.
    assert is_one_of(m[4], 0.05, DIRECTIONS_8) and np.all(m[5] == 0.0)
    # With each decision's own mean instead (the code's reset at every decision), the 55 moves.
    m = moves(ref(0, cost_since_last_move=False), costs)
    assert np.all(m[1] == 0.0) and is_one_of(m[2], 0.05, DIRECTIONS_8) and np.all(m[3] == 0.0)
    # While it moves, the mean restarts at each move: the step is that of each decision's cost.
    m = moves(ref(1), [300.0, 260.0, 160.0])
    np.testing.assert_allclose([np.abs(x).max() for x in m], [0.5, 0.5, 0.3])
    # After a move the comparison is with the cost that made it: 100 (0.1 m), then 60, lower,
    # the same direction (0.05 m) ...
    m = moves(ref(2), [100.0, 60.0])
    np.testing.assert_allclose(m[1], 0.5 * m[0])
    # ... and a stay right after reset's measuring step starts the mean there.
    m = moves(ref(2), [45.0, 54.0, 60.0])
    assert np.all(m[0] == 0.0) and np.all(m[1] == 0.0)  # 45, then 49.5
    assert is_one_of(m[2], 0.05, DIRECTIONS_8)  # (45 + 54 + 60) / 3 = 53


def test_the_reference_variant_is_seeded_and_needs_the_envs_larger_step():
    costs = [300.0, 250.0, 150.0, 320.0, 130.0, 40.0, 80.0]
    assert all(
        np.array_equal(a, b)
        for a, b in zip(moves(ref(7), costs), moves(ref(7), costs), strict=True)
    )
    assert len({tuple(np.concatenate(moves(ref(seed), costs))) for seed in range(20)}) > 1
    # Its 0.5 m step does not fit an env moving at most 0.3 m a decision.
    with pytest.raises(ValueError, match="largest step 0.5 m exceeds"):
        AOSearch(0, max_step_m=0.3, config=REF)


def test_the_variants_settings_are_checked_naming_the_file_and_the_key(tmp_path):
    good = (REPO_CONFIGS / "aosearch.toml").read_text()
    ref_steps = "step_m = [0.5, 0.3, 0.1, 0.05]"
    ref_factors = "cost_over_threshold = [5.0, 3.0, 1.5, 0.0]"
    cases = [
        ('variant = "paper"', 'variant = "papers"', "variant: 'papers' must be one of"),
        ('variant = "paper"', "variant = 1", "variant: 1 must be one of"),
        ('variant = "paper"', "", "missing: variant"),
        (ref_steps, "step_m = [0.5, 0.3, 0.1]",
         r"reference.cost_over_threshold and reference.step_m must be as long as each other"
         r" \(4 and 3\)"),
        (ref_factors, "cost_over_threshold = [5.0, 3.0]", "reference.cost_over_threshold and"),
        (ref_steps, "step_m = [0.5, -0.3, 0.1, 0.05]", "reference.step_m: -0.3 must be"),
        ("threshold = 50.0", "threshold = 0.0", "reference.threshold: 0.0 must be"),
        ("cost_since_last_move = true", "cost_since_last_move = 1",
         "reference.cost_since_last_move: 1 must be true or false"),
        ("cost_since_last_move = true", "", r"\[reference\] .*missing: cost_since_last_move"),
        ("threshold = 43.0", "threshold = 43.0\ncost_since_last_move = true",
         r"\[paper\] .*unknown: cost_since_last_move"),
        ("[reference]", "[refrence]", "unknown: refrence; missing: reference"),
    ]  # fmt: skip
    path = tmp_path / "aosearch.toml"
    for old, new, message in cases:
        assert good.count(old) == 1, old
        path.write_text(good.replace(old, new))
        with pytest.raises(ValueError, match=message) as e:
            AOSearchConfig.load(path)
        assert str(path) in str(e.value), e.value
    # Both tables are checked whichever the file selects, and whichever is asked for.
    path.write_text(good.replace(ref_steps, "step_m = [0.5]"))
    with pytest.raises(ValueError, match="reference.step_m must be"):
        AOSearchConfig.load(path, variant="paper")
    path.write_text(good)
    with pytest.raises(ValueError, match="variant: 'ref' must be one of"):
        AOSearchConfig.load(path, variant="ref")
    assert AOSearchConfig.load(path, variant="reference") == REF
    # A file of the settings before there were variants says what to change.
    path.write_text("threshold = 43.0\ncost_over_threshold = [3.0]\nstep_m = [0.3]\n")
    with pytest.raises(ValueError, match=r"per variant now: .* under \[paper\]") as e:
        AOSearchConfig.load(path)
    assert str(path) in str(e.value)


@settings(max_examples=200, deadline=None)
@given(
    costs=st.lists(st.floats(0.0, 1000.0, allow_nan=False), min_size=1, max_size=40),
    seed=st.integers(0, 2**32 - 1),
)
def test_reference_moves_are_a_stay_or_one_of_eight_by_the_running_mean(costs, seed):
    s = ref(seed)
    total, n = 0.0, 0
    for given_cost, move in zip(costs, moves(s, costs), strict=True):
        total, n = total + s.cost(obs_with_cost(given_cost)), n + 1
        mean = total / n
        if mean < REF.threshold:
            assert np.all(move == 0.0)
        else:
            assert is_one_of(move, REF.step_size(mean), DIRECTIONS_8), (mean, move)
            total, n = 0.0, 0


def test_aosearch_weighs_the_cost_with_the_envs_gains(tmp_path):
    import gymnasium as gym

    import aosoar_env  # noqa: F401

    text = (REPO_CONFIGS / "tasks" / "no_ramp.toml").read_text()
    task = tmp_path / "heavy_throttle.toml"
    task.write_text(text.replace("k1_per_pct = 9.6", "k1_per_pct = 19.2"))
    env = gym.make("AOSoar-v0", task=str(task))
    assert env.unwrapped.cost_gains[0] == 19.2
    search = make_policy("aosearch", env)
    obs = obs_with_cost(43.0)  # 43 / 9.6 % throttle: 86 with the task's k1
    assert search.gains == env.unwrapped.cost_gains and search.cost(obs) == pytest.approx(86.0)
    # Read without an env, the task's settings are the env's.
    assert task_cost_gains(task) == env.unwrapped.cost_gains
    assert benchmark.task_region(str(task)) == env.unwrapped._core.region_from_edge


def test_aosearch_rejects_a_step_larger_than_the_envs():
    with pytest.raises(ValueError, match="max_step_m"):
        AOSearch(0, max_step_m=0.2)


def test_make_policy_names_and_errors():
    import gymnasium as gym

    import aosoar_env  # noqa: F401

    env = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0)
    obs, _ = env.reset(seed=0)
    for name in ("hold", "random", "aosearch", "aosearch_ref"):
        a, _ = make_policy(name, env, seed=1).predict(obs)
        assert env.action_space.contains(a)
    with pytest.raises(ValueError, match="aosearch"):
        make_policy("annealing", env)
    # Hold's and AOSearch's actions are moves: an absolute-action env would read them as places.
    absolute = gym.make("AOSoar-v0", task="no_ramp", action_mode="absolute")
    for name in ("hold", "aosearch", "aosearch_ref"):
        with pytest.raises(ValueError, match="action_mode='delta'"):
            make_policy(name, absolute)
    make_policy("random", absolute)
    # Gymnasium's vector envs over single envs (their settings through get_attr).
    sync = gym.make_vec("AOSoar-v0", 2, vectorization_mode="sync", task="no_ramp")
    for name in ("hold", "aosearch", "aosearch_ref"):
        make_policy(name, sync)
    sync.close()
    with pytest.raises(ValueError, match="no such file"):
        make_policy("/nonexistent/ppo.zip", env)
    # The rest loads stable-baselines3 (and torch).
    pytest.importorskip("stable_baselines3")
    # A trained model runs only in the spaces it was trained in.
    with pytest.raises(ValueError, match="was trained with observations"):
        make_policy("ppo", absolute)
    # SB3's own vector envs work too (their settings through get_attr).
    from stable_baselines3.common.vec_env import DummyVecEnv

    dummy = DummyVecEnv([lambda: gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0)])
    assert make_policy("aosearch", dummy).max_step_m == 0.5


def test_the_entry_points_are_the_registrys_names_and_patterns():
    """``baselines/pyproject.toml`` cannot be generated from the registry: it must list every
    registered name and pattern (but the env's own) as an entry point of make_policy."""
    import tomllib

    from aosoar_baselines import registry
    from aosoar_env.policy import BUILT_IN, GROUP

    with open(Path(__file__).resolve().parents[1] / "baselines" / "pyproject.toml", "rb") as f:
        entry_points = tomllib.load(f)["project"]["entry-points"][GROUP]
    registered = [n for n in (*registry.names(), *registry.patterns()) if n not in BUILT_IN]
    assert sorted(entry_points) == sorted(registered)
    assert set(entry_points.values()) == {"aosoar_baselines.policies:make_policy"}


def test_a_model_trained_on_the_shorter_observation_and_smaller_step_acts_as_it_learned():
    """A model trained on the 21-entry observation with 0.3 m delta steps (the kept models)
    reads the first 21 entries of today's and moves as far as it learned to; a record's
    max_step_m says what it was trained with; other spaces are refused."""
    import gymnasium as gym
    from gymnasium import spaces

    import aosoar_env  # noqa: F401
    from aosoar_baselines.policies import Trained, _check_model_fits

    class Model:  # the part of an SB3 model the policy uses
        def __init__(self, n_obs, action_space):
            self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
            self.action_space = action_space
            self.seen = None

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            self.seen = obs
            return np.array([1.0, -0.5], np.float32), state

    env = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0)
    assert env.unwrapped.max_step_m == 0.5
    obs, _ = env.reset(seed=0)
    old = _check_model_fits(Trained(Model(21, env.action_space)), env, "old")
    action, _ = old.predict(obs)
    np.testing.assert_array_equal(old.model.seen, obs[:21])
    np.testing.assert_allclose(action * 0.5, [0.3, -0.15], rtol=1e-6)  # 0.3 m moves as trained
    assert env.action_space.contains(action)
    recorded = Trained(Model(22, env.action_space), record={"max_step_m": 0.5})
    recorded = _check_model_fits(recorded, env, "new")
    action, _ = recorded.predict(obs)
    np.testing.assert_array_equal(recorded.model.seen, obs[:22])
    np.testing.assert_array_equal(action, [1.0, -0.5])
    # Absolute actions are places: never rescaled.
    absolute = gym.make("AOSoar-v0", task="no_ramp", action_mode="absolute")
    places = _check_model_fits(Trained(Model(21, absolute.action_space)), absolute, "abs")
    assert places.action_scale == 1.0 and places.obs_len == 21
    # An observation that is not a prefix of the env's, or other actions, are refused.
    for model in (Model(24, env.action_space), Model(21, absolute.action_space)):
        with pytest.raises(ValueError, match="was trained with observations"):
            _check_model_fits(Trained(model), env, "bad")


def test_a_trained_model_or_checkpoint_loads_with_its_observation_statistics(tmp_path):
    import shutil

    pytest.importorskip("stable_baselines3")

    from aosoar_baselines.policies import TRAINED, load_sb3

    def put(src, dst):
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(os.path.join(TRAINED, src), dst)

    # The final model: its record names the statistics.
    assert load_sb3(os.path.join(TRAINED, "ppo_default.zip")).normalizer is not None
    # An SB3 checkpoint, checkpoints/<prefix>_<N>_steps.zip beside
    # <prefix>_vecnormalize_<N>_steps.pkl, its run's record one folder up.
    ckpt = tmp_path / "checkpoints" / "ppo_default_50_steps.zip"
    put("ppo_default.zip", ckpt)
    assert load_sb3(ckpt).normalizer is None  # no record, no statistics: trained on raw ones
    put("ppo_default.json", tmp_path / "ppo_default.json")
    with pytest.raises(ValueError, match="statistics .*_vecnormalize_50_steps.pkl.* are missing"):
        load_sb3(ckpt)
    put(
        "ppo_default_vecnormalize.pkl",
        tmp_path / "checkpoints/ppo_default_vecnormalize_50_steps.pkl",
    )
    loaded = load_sb3(ckpt)
    assert loaded.normalizer is not None and not loaded.normalizer.training
    # A recorded final model whose statistics went missing is refused, not run on raw ones.
    put("ppo_default.zip", tmp_path / "ppo_default.zip")
    with pytest.raises(ValueError, match="are missing"):
        load_sb3(tmp_path / "ppo_default.zip")
    # A final model whose name happens to end like a checkpoint's loads its own statistics.
    put("ppo_default.zip", tmp_path / "ppo_gust_10_steps.zip")
    put("ppo_default.json", tmp_path / "ppo_gust_10_steps.json")
    put("ppo_default_vecnormalize.pkl", tmp_path / "ppo_gust_10_steps_vecnormalize.pkl")
    assert load_sb3(tmp_path / "ppo_gust_10_steps.zip").normalizer is not None
    # A model with no record and no statistics was trained on raw observations.
    put("sac_default.zip", tmp_path / "sac_plain.zip")
    assert load_sb3(tmp_path / "sac_plain.zip").normalizer is None


def test_metrics_of_a_synthetic_log():
    # 5 s decisions: 20 % for 30 s, then 0.5 % (soaring) from 30 s on, one 2 % decision at 60 s.
    t = np.arange(5.0, 101.0, 5.0)
    thr = np.where(t <= 30, 20.0, 0.5)
    thr[t == 60] = 2.0
    log = {
        "time": t, "throttle_pct": thr, "cost": 9.6 * thr,
        "x": np.full_like(t, -1.8), "z": np.full_like(t, 1.45),
        "setpoint_x": np.full_like(t, -1.8), "setpoint_z": np.full_like(t, 1.45),
        "jet_speed": np.full_like(t, 8.5), "slope_deg": np.full_like(t, 23.2),
    }  # fmt: skip
    m = benchmark.episode_metrics(log, None, "wind_sweep")
    assert m["time_to_soaring_s"] == 30.0
    # The first decision under AOSearch's threshold (43) is the 0.5 % one, ending at 35 s.
    assert m["time_to_threshold_s"] == 35.0 and m["threshold_throttle_pct"] == 0.5
    assert m["soaring_fraction"] == pytest.approx(13 / 20)
    assert m["soaring_onsets"] == 2
    # Soaring again at the same spot and in the same conditions is no new spot.
    assert m["new_spots"] == 0
    assert m["soaring_throttle_pct"] == pytest.approx((13 * 0.5 + 2.0) / 14)
    assert m["mean_throttle_pct"] == pytest.approx(thr.mean())
    assert m["crashed"] == 0 and np.isfinite(m["mean_equilibrium_distance_m"])
    # One 5 s soaring decision is not 10 s of soaring, nor a start of soaring.
    log["throttle_pct"] = np.where(t == 50, 0.0, 20.0)
    m = benchmark.episode_metrics(log, "crash: ramp")
    assert np.isnan(m["time_to_soaring_s"]) and m["soaring_onsets"] == 0
    # The env's own flag, when the log has it, decides what soared.
    log["soared"] = (t >= 20) & (t <= 30)
    m = benchmark.episode_metrics(log, None)
    assert m["time_to_soaring_s"] == 15.0 and m["soaring_onsets"] == 1
    # Zero throttle: the end of the first decision the motor receives < 1 %, not one a crash
    # ended; both throttles over the soaring part.
    del log["soared"]
    log["throttle_pct"] = np.where(t <= 30, 20.0, 3.0)
    log["motor_throttle_pct"] = np.where(t <= 30, 17.6, 0.0)
    m = benchmark.episode_metrics(log, None)
    assert m["time_to_zero_throttle_s"] == 35.0 and m["time_to_soaring_s"] == 30.0
    assert m["soaring_throttle_pct"] == pytest.approx(3.0)
    assert m["soaring_motor_throttle_pct"] == 0.0
    assert m["mean_motor_throttle_pct"] == pytest.approx(np.mean(log["motor_throttle_pct"]))
    log["motor_throttle_pct"] = np.where(t < 100, 17.6, 0.0)
    assert np.isnan(benchmark.episode_metrics(log, "crash: ramp")["time_to_zero_throttle_s"])
    assert benchmark.episode_metrics(log, None)["time_to_zero_throttle_s"] == 100.0


def test_the_reference_variants_metrics_use_its_threshold_and_its_targets_are_evaluated():
    # 5 s decisions of cost 100, then 46 (under the reference's 50, not the paper's 43), then 40.
    t = np.arange(5.0, 31.0, 5.0)
    cost = np.array([100.0, 100.0, 46.0, 46.0, 40.0, 40.0])
    log = {
        "time": t, "throttle_pct": cost / 9.6, "cost": cost,
        "x": np.full_like(t, -1.8), "z": np.full_like(t, 1.45),
        "setpoint_x": np.full_like(t, -1.8), "setpoint_z": np.full_like(t, 1.45),
        "jet_speed": np.full_like(t, 8.5), "slope_deg": np.full_like(t, 23.2),
    }  # fmt: skip
    assert benchmark.episode_metrics(log, None, policy="aosearch")["time_to_threshold_s"] == 25.0
    assert (
        benchmark.episode_metrics(log, None, policy="aosearch_ref")["time_to_threshold_s"] == 15.0
    )
    assert benchmark.episode_metrics(log, None, policy="ppo")["time_to_threshold_s"] == 25.0
    assert "aosearch_ref" in benchmark.POLICIES
    benchmark.check_jobs(["aosearch_ref"], [])
    # Its rows get the sweep targets too, labelled as its own; not run, it adds none.
    rows = [
        {"policy": p, "task": task, "seed": 1, "time_to_soaring_s": 150.0,
         "time_to_zero_throttle_s": 150.0, "soaring_throttle_pct": 0.3,
         "soaring_motor_throttle_pct": 0.2, "crashed": 0, "new_spots": 1, "mean_cost": 10.0}
        for p in ("aosearch", "aosearch_ref") for task in ("wind_sweep", "slope_sweep")
    ]  # fmt: skip
    both = benchmark.checks(rows)
    assert len(both) == 2 * len(benchmark.checks(rows[:2]))
    assert any(w.startswith("AOSearch's reference variant reaches") for w, _, _ in both)
    assert any(w.startswith("aosearch_ref, wind_sweep: no crashes") for w, _, _ in both)


def test_a_new_spot_needs_a_move_and_a_change_of_conditions():
    # Soaring from 30 to 55 s and again from 65 s on, the second time after the setpoint moved
    # 0.05 m (AOSearch's smallest step) and the jet sped up 0.2 m/s.
    t = np.arange(5.0, 101.0, 5.0)
    soared = ((t > 25) & (t <= 55)) | (t > 60)
    sx = np.where(t > 55, -1.75, -1.8)
    jet = np.where(t > 55, 8.7, 8.5)
    log = {"time": t, "setpoint_x": sx, "setpoint_z": np.full_like(t, 1.45), "jet_speed": jet,
           "slope_deg": np.full_like(t, 23.2)}  # fmt: skip
    stretches = benchmark.soaring_stretches(t, soared)
    assert stretches == [(5, 10), (12, 19)]
    assert benchmark.new_spots(log, stretches, 0.05) == 1
    # The same move in steady conditions (the throttle flickering) is none; so is a change of
    # conditions without a move.
    assert benchmark.new_spots({**log, "jet_speed": np.full_like(t, 8.5)}, stretches, 0.05) == 0
    assert benchmark.new_spots({**log, "setpoint_x": np.full_like(t, -1.8)}, stretches, 0.05) == 0
    # A stretch must last 10 s: a lone 5 s soaring decision does not end in one.
    assert benchmark.soaring_stretches(t, t == 50) == []


def test_equilibrium_distance_is_zero_on_an_equilibrium_and_the_offset_beside_it():
    eq = physics.soaring_equilibria(jet_speed_mps=8.5, slope_deg=23.2)
    region = benchmark.task_region("wind_sweep")
    x_top, z_top = physics.ramp_top_edge(23.2)
    s = eq.stable.astype(bool) & (np.abs(eq.x - (x_top + 0.5)) < 0.011)
    x, z = float(eq.x[s][0]), float(eq.z[s][0])
    assert benchmark.equilibrium_distance(x, z, 8.5, 23.2, region) < 1e-9
    # 5 cm above it the nearest equilibrium is at most 5 cm away (the band's own points).
    d = benchmark.equilibrium_distance(x, z + 0.05, 8.5, 23.2, region)
    assert 0.0 < d <= 0.05 + 1e-9
    # The standby, 1.4 m above the edge: nearer than 1.5 m within the region, farther than the
    # nearest point outside it (the jet's upper layer, above the nozzle's lip).
    far = benchmark.equilibrium_distance(x_top + 1.2, z_top + 1.47, 8.5, 23.2, region)
    anywhere = benchmark.equilibrium_distance(x_top + 1.2, z_top + 1.47, 8.5, 23.2)
    assert anywhere < far < 1.5


def test_seed_lists():
    assert benchmark.parse_seeds("0-3,7") == [0, 1, 2, 3, 7]
    with pytest.raises(ValueError):
        benchmark.parse_seeds("5-2")


def test_targets_are_evaluated_on_the_rows():
    def row(policy, task, seed, tts, soar_thr=0.3, crashed=0, spots=1, cost=10.0, motor=0.2):
        return {
            "policy": policy, "task": task, "seed": seed, "time_to_soaring_s": tts,
            "time_to_zero_throttle_s": tts, "soaring_throttle_pct": soar_thr,
            "soaring_motor_throttle_pct": motor, "crashed": crashed, "new_spots": spots,
            "mean_cost": cost,
        }  # fmt: skip

    good = [row("aosearch", t, s, 150.0) for t in ("wind_sweep", "slope_sweep") for s in (1, 2)]
    assert all(met is not False for _, _, met in benchmark.checks(good))
    # The median counts: one late seed of two is 300 s, both 450 s.
    late = good[:1] + [row("aosearch", "wind_sweep", 2, 450.0)] + good[2:]
    assert [m for w, _, m in benchmark.checks(late) if "wind_sweep: median time" in w] == [True]
    late = [row("aosearch", "wind_sweep", s, 450.0) for s in (1, 2)] + good[2:]
    assert [m for w, _, m in benchmark.checks(late) if "wind_sweep: median time" in w] == [False]
    # A new spot on half the wind_sweep seeds meets its target; on slope_sweep it is reported.
    stuck = [row("aosearch", "wind_sweep", 1, 150.0, spots=0)] + good[1:]
    assert [m for w, _, m in benchmark.checks(stuck) if "wind_sweep: searches" in w] == [True]
    stuck = [row("aosearch", "wind_sweep", s, 150.0, spots=0) for s in (1, 2)] + good[2:]
    assert [m for w, _, m in benchmark.checks(stuck) if "wind_sweep: searches" in w] == [False]
    assert [m for w, _, m in benchmark.checks(good) if "slope_sweep: searches" in w] == [None]
    # The motor's throttle while soaring counts as much as the command's.
    hot = [row("aosearch", "wind_sweep", s, 150.0, motor=1.5) for s in (1, 2)] + good[2:]
    assert [m for w, _, m in benchmark.checks(hot) if "wind_sweep: mean throttle" in w] == [False]
    # A learned agent soaring on one seed of three does not soar earlier than "never" (median).
    base = [row("aosearch", "default", s, np.nan, cost=60.0) for s in range(3)]
    agent = [row("sac", "default", 0, 100.0)] + [row("sac", "default", s, np.nan) for s in (1, 2)]
    verdict = [m for w, _, m in benchmark.checks(base + agent) if w.startswith("sac")]
    assert verdict == [False]


@settings(max_examples=200, deadline=None)
@given(
    costs=st.lists(st.floats(0.0, 1000.0, allow_nan=False), min_size=1, max_size=40),
    seed=st.integers(0, 2**32 - 1),
)
def test_aosearch_moves_are_one_of_its_steps_or_a_stay(costs, seed):
    """Whatever the costs, each move is zero exactly when the cost is under the threshold, and
    otherwise one of the four directions times the step size the cost calls for."""
    s = AOSearch(seed)
    for given_cost, move in zip(costs, moves(s, costs), strict=True):
        # The cost as AOSearch reads it back from the float32 observation.
        cost = s.cost(obs_with_cost(given_cost))
        if cost < CFG.threshold:
            assert np.all(move == 0.0)
        else:
            size = CFG.step_size(cost)
            assert any(np.allclose(move, size * d) for d in DIRECTIONS), (cost, move)


def test_file_label_names_figures_of_a_task_or_a_model_file():
    from aosoar_baselines.benchmark import file_label

    assert file_label("wind_sweep") == "wind_sweep"
    assert file_label("/tmp/my tasks/gusty.toml") == "gusty"
    assert file_label("gusty.toml") == "gusty"
    # A policy given as a model's path (the benchmark's figures are named by both).
    assert file_label("out/sac_new/sac_default.zip") == "sac_default"
    assert file_label("sac") == "sac"


def test_positions_split_a_log_at_each_change_of_conditions_and_average_its_end():
    from aosoar_baselines.positions import levels, settled
    from aosoar_env.physics import ramp_top_edge

    t = np.arange(1.0, 13.0) * 5.0  # 12 decisions of 5 s
    slope = np.array([22.1] * 4 + [25.2] * 5 + [22.1] * 3)
    log = {
        "time": t,
        "jet_speed": np.full(12, 8.5),
        "slope_deg": slope,
        "x": np.where(slope > 23.0, -1.5, -1.7) + 0.001 * np.arange(12),
        "z": np.full(12, 1.4),
        "throttle_pct": np.where(slope > 23.0, 0.0, 3.0),
    }
    assert levels(log) == [(0, 4), (4, 9), (9, 12)]
    rows = settled(log, window_s=10.0)  # the last two decisions of each level
    assert [r["slope_deg"] for r in rows] == [22.1, 25.2, 22.1]
    assert rows[1]["x"] == pytest.approx(-1.5 + 0.001 * 7.5)
    assert rows[1]["throttle_pct"] == 0.0 and rows[2]["throttle_pct"] == 3.0
    x_edge, z_edge = ramp_top_edge(25.2)
    assert rows[1]["dx_edge"] == pytest.approx(rows[1]["x"] - x_edge)
    assert rows[1]["dz_edge"] == pytest.approx(1.4 - z_edge)


@pytest.mark.parametrize("task", ["wind_sweep", "slope_sweep"])
def test_aosearch_flown_in_the_env_searches_stays_and_soars(task):
    """AOSearch itself in the env, one held-out seed per paper case, the whole flight: no crash;
    each setpoint move follows Algorithm 1 (a stay after a decision under the threshold, else
    one axis, no longer than the step the cost calls for: the task's search region may clip
    it); and it reaches zero-throttle soaring (>= 10 s under 1 %), as the benchmark asks on both
    tasks; on `wind_sweep` also at <= 1 % mean throttle while soaring (paper 0.25 %)."""
    ep = benchmark.fly_episode("aosearch", task, 1000)
    log = ep["log"]
    assert not ep["crashed"], ep["termination"]
    sp = np.column_stack([log["setpoint_x"], log["setpoint_z"]])
    move = np.diff(sp, axis=0)
    cost = np.asarray(log["cost"])[:-1]
    # The log's cost is the env's float64 figure, AOSearch's its float32 observation: decide
    # only where the two cannot fall on opposite sides of a boundary.
    clear = lambda c, b: abs(c - b) > 1e-4 * b  # noqa: E731
    bounds = [CFG.threshold * f for f in CFG.cost_over_threshold] + [CFG.threshold]
    checked = 0
    for c, m in zip(cost, move, strict=True):
        if not all(clear(c, b) for b in bounds):
            continue
        checked += 1
        if c < CFG.threshold:
            assert np.all(m == 0.0), (c, m)
        else:
            assert np.count_nonzero(m) <= 1, (c, m)
            # The action is float32: a step carries its rounding, ~1e-7 of the 0.3 m scale.
            assert np.abs(m).max() <= CFG.step_size(c) + 1e-6, (c, m)
    assert checked > 0.9 * len(cost)
    assert np.any(cost < CFG.threshold)
    m = benchmark.episode_metrics(log, ep["termination"], task)
    assert np.isfinite(m["time_to_soaring_s"]), m
    if task == "wind_sweep":
        assert m["soaring_throttle_pct"] <= 1.0, m


def test_the_reference_variant_flown_in_the_env_follows_its_rules():
    """aosearch_ref in the env on `default` (seed 1000, 60 decisions): no crash; each setpoint
    move a stay exactly when the running mean of its cost since the last move is under 50, else
    at most that mean's step along each axis (the search region may clip it); it stops."""
    import gymnasium as gym

    import aosoar_env  # noqa: F401

    env = gym.make("AOSoar-v0", task="default", horizon_s=300.0)
    policy = make_policy("aosearch_ref", env, seed=1000)
    sp = [OBSERVATION_NAMES.index(n) for n in ("setpoint_x", "setpoint_z")]
    obs, _ = env.reset(seed=1000)
    first, done, total, n, checked, stays = True, False, 0.0, 0, 0, 0
    while not done:
        action, _ = policy.predict(obs, episode_start=np.array([first]))
        before = obs[sp].astype(np.float64)
        cost = None if first else policy.cost(obs)
        first = False
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        assert not terminated, info["termination"]
        if cost is None:
            continue
        total, n = total + cost, n + 1
        mean = total / n
        move = obs[sp].astype(np.float64) - before
        bounds = [REF.threshold * f for f in REF.cost_over_threshold] + [REF.threshold]
        if all(abs(mean - b) > 1e-4 * b for b in bounds):
            checked += 1
            if mean < REF.threshold:
                stays += 1
                assert np.all(np.abs(move) < 1e-6), (mean, move)
            else:
                assert np.abs(move).max() <= REF.step_size(mean) + 1e-6, (mean, move)
        if mean >= REF.threshold:
            total, n = 0.0, 0
    env.close()
    assert checked > 50 and stays > 0
