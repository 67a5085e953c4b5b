"""A copied and edited ``configs/`` folder, as a researcher changes the aircraft, the tunnel or a
task: every tool flies, scores and draws that folder's setup, and its bad values are refused."""

import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401
from aosoar_baselines import benchmark, positions
from aosoar_baselines.aosearch import AOSearchConfig
from aosoar_baselines.policies import make_policy
from aosoar_baselines.train import load_config
from aosoar_env import physics
from aosoar_env.env import task_cost_gains

REPO = Path(__file__).resolve().parents[1]
CONFIGS = REPO / "configs"


def edit(path, old, new):
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new))


@pytest.fixture
def folder(tmp_path):
    """A copy of configs/ with a short default task and a lower AOSearch threshold."""
    d = tmp_path / "configs"
    shutil.copytree(CONFIGS, d)
    edit(d / "tasks" / "default.toml", "horizon_s = 600.0", "horizon_s = 20.0")
    edit(d / "aosearch.toml", "threshold = 43.0", "threshold = 21.5")
    return d


def test_a_folders_tasks_and_aosearch_settings_are_the_ones_flown(folder):
    env = gym.make("AOSoar-v0", task="default", config=folder)
    assert env.unwrapped._core.horizon_s == 20.0
    assert env.unwrapped.config == str(folder)
    # The built-in task is unchanged, and so is a task the folder has not edited.
    assert gym.make("AOSoar-v0", task="default").unwrapped._core.horizon_s == 600.0
    assert task_cost_gains("wind_sweep", folder) == task_cost_gains("wind_sweep")
    assert make_policy("aosearch", env).config.threshold == 21.5
    assert make_policy("aosearch", gym.make("AOSoar-v0")).config.threshold == 43.0
    # The reference variant's numbers come from the folder's file too.
    edit(folder / "aosearch.toml", "threshold = 50.0", "threshold = 25.0")
    assert make_policy("aosearch_ref", env).config.threshold == 25.0
    # And its variant key chooses what "aosearch" flies.
    edit(folder / "aosearch.toml", 'variant = "paper"', 'variant = "reference"')
    assert make_policy("aosearch", env).config.variant == "reference"
    edit(folder / "aosearch.toml", 'variant = "reference"', 'variant = "paper"')
    venv = gym.make_vec("AOSoar-v0", num_envs=2, task="default", config=folder)
    assert make_policy("aosearch", venv).config.threshold == 21.5
    pytest.importorskip("stable_baselines3")
    from aosoar_env.sb3 import AOSoarSB3VecEnv

    sb3 = AOSoarSB3VecEnv(2, "default", config=folder)
    assert make_policy("aosearch", sb3).config.threshold == 21.5


def test_the_benchmark_and_positions_fly_and_score_the_folders_tunnel(folder, tmp_path):
    # A shorter ramp moves the top edge, the equilibria and the standby.
    edit(folder / "tunnel.toml", "ramp_length_m = 2.44", "ramp_length_m = 2.2")
    rows = benchmark.run(
        ["hold"], ["default"], [3], out=tmp_path / "b", jobs=1, progress=False, config=folder
    )
    (row,) = rows
    assert row["duration_s"] == pytest.approx(
        20.0, abs=1e-3
    )  # the folder's task (2 ms ticks summed)
    ep = benchmark.fly_episode("hold", "default", 3, config=folder)
    log = ep["log"]
    # Distances are to the folder's own equilibria, not the built-in ramp's.
    ours = benchmark.episode_metrics(log, None, "default", str(folder))
    builtin = benchmark.episode_metrics(log, None, "default")
    assert ours["mean_equilibrium_distance_m"] == pytest.approx(row["mean_equilibrium_distance_m"])
    assert ours["mean_equilibrium_distance_m"] != builtin["mean_equilibrium_distance_m"]
    (level,) = positions.settled(log, 10.0, str(folder))
    x_edge, _ = physics.ramp_top_edge(float(log["slope_deg"][0]), folder)
    assert level["dx_edge"] == pytest.approx(level["x"] - x_edge)
    with pytest.raises(SystemExit):  # a bad folder is a usage error before anything flies
        benchmark.main(["--policy", "hold", "--config", str(tmp_path / "nowhere")])


def test_aosoar_fly_and_map_take_the_folder(folder, tmp_path):
    from aosoar_env import cli

    edit(folder / "tunnel.toml", "ramp_length_m = 2.44", "ramp_length_m = 2.2")
    out = tmp_path / "fly"
    assert cli.main(["fly", "--config", str(folder), "--quiet", "--out", str(out)]) == 0
    assert (out / "track_map.png").is_file() and (out / "flight.csv").is_file()
    assert cli.main(["map", "--config", str(folder), "--out", str(tmp_path / "m.png")]) == 0
    assert (tmp_path / "m.png").is_file()


def test_bad_aosearch_settings_name_the_file_and_the_key(tmp_path):
    good = (CONFIGS / "aosearch.toml").read_text()
    cases = [
        ("threshold = 43.0", 'threshold = "43"', "threshold"),
        ("threshold = 43.0", "threshold = 43.0\nthreshhold = 10.0", "unknown: threshhold"),
        ("step_m = [0.3, 0.2, 0.1, 0.05]", "step_m = [0.3, -0.2, 0.1, 0.05]", "step_m"),
        ("step_m = [0.3, 0.2, 0.1, 0.05]", "step_m = [0.3, 0.2, 0.1]", "as long as each other"),
        ("cost_over_threshold = [3.0, 2.0, 1.5, 0.0]", "", "missing: cost_over_threshold"),
        ("cost_over_threshold = [3.0, 2.0, 1.5, 0.0]", "cost_over_threshold = [1, 2, 3, 0]",
         "decreasing"),
    ]  # fmt: skip
    path = tmp_path / "aosearch.toml"
    for old, new, message in cases:
        assert old in good
        path.write_text(good.replace(old, new))
        with pytest.raises(ValueError, match=message) as e:
            AOSearchConfig.load(path)
        assert str(path) in str(e.value)
    path.write_text(good)
    assert AOSearchConfig.load(path) == AOSearchConfig.load()


def test_training_configs_refuse_unknown_keys_and_take_an_env_folder(tmp_path):
    text = (CONFIGS / "train_ppo.toml").read_text()
    path = tmp_path / "train.toml"
    path.write_text('config = "heavy"\n' + text)
    with pytest.raises(ValueError, match="unknown key.*config"):
        load_config("ppo", str(path))
    path.write_text('env_config = "my_configs"\n' + text)
    cfg = load_config("ppo", str(path))
    assert cfg["env_config"] == str(tmp_path / "my_configs")


def test_a_ramp_that_would_block_the_jet_is_refused_when_loaded(tmp_path):
    d = tmp_path / "configs"
    shutil.copytree(CONFIGS, d)
    edit(d / "tunnel.toml", "ramp_length_m = 2.44", "ramp_length_m = 10.0")
    with pytest.raises(ValueError, match=r"tunnel.toml.*ramp_length_m.*at most 4.03 m"):
        physics.check_config(d)
    with pytest.raises(ValueError, match="ramp_length_m"):
        gym.make("AOSoar-v0", config=d)
    edit(d / "tunnel.toml", "ramp_length_m = 10.0", "ramp_length_m = 4.0")
    physics.check_config(d)
    assert np.isfinite(physics.sink_rate(9.1, d))
    # The record of a trained model names its env folder, if any (none for the kept ones).
    with open(REPO / "baselines" / "trained" / "ppo_default.json") as f:
        assert "env_config" not in json.load(f)["config"]


def test_a_task_whose_episodes_could_start_beyond_the_standby_is_refused_when_made(tmp_path):
    task = tmp_path / "steep.toml"
    text = (CONFIGS / "tasks" / "default.toml").read_text()
    old = "slope_deg = { uniform = [21.0, 26.0] }"
    assert old in text
    task.write_text(text.replace(old, "slope_deg = { uniform = [21.0, 30.0] }"))
    # Before, the resets that drew a slope near 30 deg failed (a training run died at random).
    with pytest.raises(ValueError, match=r"no standby position .*slope 30.00 deg.*slope_deg"):
        gym.make("AOSoar-v0", task=str(task))
    with pytest.raises(ValueError, match="no standby position"):
        gym.make_vec("AOSoar-v0", num_envs=2, task=str(task))


def test_a_misnamed_file_in_a_folder_is_warned_about_not_silently_ignored(tmp_path):
    d = tmp_path / "configs"
    d.mkdir()
    (d / "aicraft.toml").write_text((CONFIGS / "aircraft.toml").read_text())
    with pytest.warns(UserWarning, match="aicraft.toml not read"):
        physics.sink_rate(9.1, d)
    with pytest.warns(UserWarning, match="aicraft.toml not read"):
        gym.make("AOSoar-v0", task="no_ramp", config=d)
    (d / "task").mkdir()
    with pytest.warns(UserWarning, match="aicraft.toml, task not read"):
        physics.sink_rate(9.1, d)


def test_the_benchmark_refuses_a_bad_folder_before_it_flies(folder, tmp_path):
    edit(folder / "aosearch.toml", "threshold = 21.5", "threshold = -1.0")
    with pytest.raises(ValueError, match="aosearch.toml: paper.threshold"):
        benchmark.check_jobs(["hold"], ["default"], str(folder))
    edit(folder / "aosearch.toml", "threshold = -1.0", "threshold = 43.0")
    edit(
        folder / "tasks" / "default.toml",
        "slope_deg = { uniform = [21.0, 26.0] }",
        "slope_deg = { uniform = [21.0, 30.0] }",
    )
    with pytest.raises(ValueError, match="no standby position"):
        benchmark.check_jobs(["hold"], ["default"], str(folder))


def test_aosoar_fly_draws_the_folders_tunnel(folder, tmp_path, monkeypatch):
    from aosoar_env import cli, plots

    seen = []
    for name in ("time_series", "track_map"):
        real = getattr(plots, name)

        def spy(*args, _real=real, **kwargs):
            seen.append(kwargs.get("config"))
            return _real(*args, **kwargs)

        monkeypatch.setattr(plots, name, spy)
    cli.fly("default", "hold", 0, tmp_path / "f", progress=False, config=str(folder))
    assert seen == [str(folder), str(folder)]


def test_a_moved_hinge_is_drawn_and_a_ramp_past_the_winds_domain_is_refused(tmp_path):
    from aosoar_env import render

    d = tmp_path / "configs"
    shutil.copytree(CONFIGS, d)
    edit(d / "tunnel.toml", "ramp_hinge_x_m = 0.0", "ramp_hinge_x_m = -0.5")
    assert render.tunnel(d).ramp_hinge_x_m == -0.5
    outline = render.ramp_outline(physics.ramp_top_edge(23.2, d), -1.0, -0.5)
    assert outline[0].tolist() == [-0.5, 0.0]
    # The solve ends 4 m downstream: beyond it the wind would be still air over a crest lying
    # flat 4.44 m downstream.
    edit(d / "tunnel.toml", "ramp_hinge_x_m = -0.5", "ramp_hinge_x_m = -2.0")
    physics.check_config(d)
    edit(d / "wind.toml", "downstream_length_m = 12.0", "downstream_length_m = 4.0")
    with pytest.raises(ValueError, match=r"wind.toml.*solver.downstream_length_m"):
        physics.check_config(d)
