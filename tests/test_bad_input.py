"""Bad input is refused, naming what is wrong, instead of being taken silently: argument types,
configuration entries that are no files, CSV fields edited in the same process or written with a
byte-order mark, a field's reference jet speed, and the keys errors name."""

import os

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_env import physics
from aosoar_env.errors import AOSoarError, ConfigError, FieldError
from aosoar_env.vector import AOSoarVectorEnv

REPO_CONFIGS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"decision_period_s": "5"}, "decision_period_s"),
        ({"horizon_s": True}, "horizon_s"),
        ({"turbulence": "no"}, "turbulence"),
        ({"turbulence": 0}, "turbulence"),
    ],
)
def test_arguments_of_the_wrong_type_are_refused_not_converted(kwargs, key):
    with pytest.raises(AOSoarError, match=key):
        gym.make("AOSoar-v0", task="no_ramp", **kwargs)
    with pytest.raises(AOSoarError, match=key):
        AOSoarVectorEnv(2, "no_ramp", **kwargs)
    if "turbulence" in kwargs:
        with pytest.raises(AOSoarError, match=key):
            physics.fly([-1.5, 0.0, 1.4], 1.0, jet_speed_mps=8.5, slope_deg=0.0, **kwargs)


def test_a_config_entry_that_is_no_file_is_refused(tmp_path):
    folder = tmp_path / "configs"
    folder.mkdir()
    (folder / "aircraft.toml").symlink_to(tmp_path / "nowhere.toml")
    with pytest.raises(ConfigError, match="symbolic link") as e:
        physics.check_config(folder)
    assert e.value.file.endswith("aircraft.toml")
    (folder / "aircraft.toml").unlink()
    (folder / "controller.toml").mkdir()
    with pytest.raises(ConfigError, match="folder"):
        physics.check_config(folder)
    (folder / "controller.toml").rmdir()
    (folder / "tasks").mkdir()
    (folder / "tasks" / "default.toml").symlink_to(folder / "tasks" / "loop.toml")
    (folder / "tasks" / "loop.toml").symlink_to(folder / "tasks" / "default.toml")
    with pytest.raises(ConfigError, match="symbolic link"):
        gym.make("AOSoar-v0", task="default", config=folder)


def _uniform_field(path, v_x: float) -> None:
    """A CSV field of uniform wind over a wide grid (field coordinates, m)."""
    rows = ["x,z,v_x,v_z"]
    for z in np.arange(-5.0, 5.01, 1.0):
        for x in np.arange(-20.0, 20.01, 1.0):
            rows.append(f"{x:g},{z:g},{v_x},0")
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def test_a_csv_field_edited_in_the_same_process_is_read_again(tmp_path):
    path = tmp_path / "uniform_8.0.csv"
    _uniform_field(path, 8.0)
    before, _ = physics.wind(-2.0, 1.5, jet_speed_mps=8.0, slope_deg=23.2, model=path)
    _uniform_field(path, 16.0)
    after, _ = physics.wind(-2.0, 1.5, jet_speed_mps=8.0, slope_deg=23.2, model=path)
    assert after == pytest.approx(2.0 * before)


def test_a_csv_with_a_byte_order_mark_reads_as_without(tmp_path):
    plain, marked = tmp_path / "plain_8.0.csv", tmp_path / "marked_8.0.csv"
    _uniform_field(plain, 8.0)
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    a = physics.wind(-2.0, 1.5, jet_speed_mps=8.0, slope_deg=23.2, model=plain)
    b = physics.wind(-2.0, 1.5, jet_speed_mps=8.0, slope_deg=23.2, model=marked)
    assert a == b


@pytest.mark.parametrize("reference", [1e-300, 1e300])
def test_a_fields_reference_jet_speed_out_of_range_is_refused(tmp_path, reference):
    path = tmp_path / "uniform.csv"
    _uniform_field(path, 8.0)
    with pytest.raises(FieldError, match="must be > 0, in"):
        physics.wind(
            -2.0, 1.5, jet_speed_mps=8.0, slope_deg=23.2, model=path, csv_jet_speed_mps=reference
        )


def test_a_task_without_its_name_names_the_key(tmp_path):
    text = open(os.path.join(REPO_CONFIGS, "tasks", "default.toml")).read()
    lines = [line for line in text.splitlines() if not line.startswith("name")]
    task = tmp_path / "nameless.toml"
    task.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as e:
        gym.make("AOSoar-v0", task=task)
    assert e.value.key == "name", e.value


@pytest.mark.parametrize("moment", ["ixx_kgm2", "izz_kgm2"])
def test_a_moment_that_breaks_the_triangle_inequality_is_named(tmp_path, moment):
    folder = tmp_path / "configs"
    folder.mkdir()
    text = open(os.path.join(REPO_CONFIGS, "aircraft.toml")).read()
    lines = [
        f"{moment} = 10.0" if line.split("=")[0].strip() == moment else line
        for line in text.splitlines()
    ]
    (folder / "aircraft.toml").write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as e:
        physics.check_config(folder)
    assert e.value.key == f"mass.{moment}", e.value


@pytest.mark.parametrize(
    "file, old, new, key",
    [
        (
            "controller.toml",
            "att_gain = [6.0, 6.0, 3.0]",
            "att_gain = [6, 6, 3, 99]",
            "inner.att_gain",
        ),
        (
            "tasks/default.toml",
            "x_from_edge_m = [-1.0, 1.5]",
            "x_from_edge_m = [-1.0, 1.5, 2.0]",
            "search_region.x_from_edge_m",
        ),
    ],
)
def test_extra_elements_of_a_fixed_length_array_are_refused(tmp_path, file, old, new, key):
    folder = tmp_path / "configs"
    (folder / "tasks").mkdir(parents=True)
    text = open(os.path.join(REPO_CONFIGS, file)).read()
    assert old in text
    (folder / file).write_text(text.replace(old, new))
    with pytest.raises(ConfigError) as e:
        gym.make("AOSoar-v0", task="default", config=folder)
    assert e.value.key == key, e.value
    assert "expected" in str(e.value)


@pytest.mark.parametrize(
    "file, old, new",
    [
        ("simulation.toml", "setpoint_margin_m = 0.3", "setpoint_margin_m = 1.0"),
        (
            "tasks/no_ramp.toml",
            "position_m = [-1.5, 0.0, 1.4]",
            "position_m = [0.5, 0.0, -0.3]",  # inside the nozzle block
        ),
    ],
)
def test_a_task_no_episode_of_which_can_start_is_refused_at_make(tmp_path, file, old, new):
    folder = tmp_path / "configs"
    (folder / "tasks").mkdir(parents=True)
    text = open(os.path.join(REPO_CONFIGS, file)).read()
    assert old in text
    (folder / file).write_text(text.replace(old, new, 1))
    task = "no_ramp" if "no_ramp" in file else "default"
    with pytest.raises(AOSoarError, match="can start|standby"):
        gym.make("AOSoar-v0", task=task, config=folder)
