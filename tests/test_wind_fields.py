"""Flying gridded wind fields: the built-in task ``cfd_21``, the ``wind`` argument of the envs,
the vector envs, the SB3 VecEnv and ``physics.fly``, and the errors of bad fields, all at load."""

import pathlib
import pickle

import gymnasium as gym
import numpy as np
import pytest

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_env import physics
from aosoar_env.errors import AOSoarError, ConfigError, FieldError
from aosoar_env.sb3 import AOSoarSB3VecEnv
from aosoar_env.vector import AOSoarVectorEnv

FIELD_21 = "2d_ojf_213_8.5.csv"
CFD_21_TASK = pathlib.Path(__file__).resolve().parents[1] / "configs" / "tasks" / "cfd_21.toml"


def cfd_arrays(path):
    """The CSV as the arrays form of a field: axes, and u, w of shape (len(z), len(x))."""
    d = np.loadtxt(path, delimiter=",", skiprows=1)
    x, z = np.unique(d[:, 0]), np.unique(d[:, 1])
    u = -d[:, 2].reshape(len(z), len(x))
    w = d[:, 3].reshape(len(z), len(x))
    return x, z, u, w


def fields(cfd_dir, **extra):
    return {
        "fields": [{"path": cfd_dir / FIELD_21, "slope_deg": 21.3, "jet_speed_mps": 8.5}],
        **extra,
    }


def fly(env, steps=3, seed=0):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(np.zeros(2, np.float32))
        out.append(obs)
    return np.array(out)


def test_cfd_21_flies_the_field_not_the_model(cfd_dir):
    cfd = gym.make("AOSoar-v0", task="cfd_21")
    same = gym.make("AOSoar-v0", task="cfd_21", wind=fields(cfd_dir))
    model = gym.make("AOSoar-v0", task="cfd_21", wind="model")
    a, b, m = fly(cfd), fly(same), fly(model)
    np.testing.assert_array_equal(a, b)
    # The CFD jet is faster over the ramp (1.2-1.4 U): its standby lies elsewhere.
    assert not np.allclose(a[0], m[0])
    assert np.all(np.isfinite(a))


def test_arrays_fly_as_the_file_does(cfd_dir):
    x, z, u, w = cfd_arrays(cfd_dir / FIELD_21)
    arrays = {"fields": [{"x": x, "z": z, "u": u, "w": w, "slope_deg": 21.3, "jet_speed_mps": 8.5}]}
    a = fly(gym.make("AOSoar-v0", task="cfd_21", wind=arrays))
    b = fly(gym.make("AOSoar-v0", task="cfd_21"))
    np.testing.assert_array_equal(a, b)


def test_explicit_placement_moves_the_field(cfd_dir):
    # The tunnel origin where the top-edge alignment puts it (docs/wind.md): the same flight.
    placed = fields(cfd_dir, placement={"x_origin_m": 5.498, "z_origin_m": 0.536})
    a = fly(gym.make("AOSoar-v0", task="cfd_21", wind=placed))
    b = fly(gym.make("AOSoar-v0", task="cfd_21"))
    np.testing.assert_allclose(a, b, atol=0.05)


def test_vector_envs_and_sb3_fly_the_same_field(cfd_dir):
    single = gym.make("AOSoar-v0", task="cfd_21", wind=fields(cfd_dir))
    obs0, _ = single.reset(seed=5)
    vec = AOSoarVectorEnv(2, "cfd_21", wind=fields(cfd_dir))
    obs, _ = vec.reset(seed=5)
    np.testing.assert_array_equal(obs[0], obs0)
    sb3 = AOSoarSB3VecEnv(2, "cfd_21", wind=fields(cfd_dir))
    sb3.seed(5)
    np.testing.assert_array_equal(sb3.reset()[0], obs0)
    made = gym.make_vec("AOSoar-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        task="cfd_21", wind="model")  # fmt: skip
    obs_model, _ = made.reset(seed=5)
    assert not np.array_equal(obs_model[0], obs0)


def test_a_task_file_names_its_wind_and_pickles(cfd_dir, tmp_path):
    from aosoar_env.env import AOSoarEnv

    task = tmp_path / "mine.toml"
    body = CFD_21_TASK.read_text().replace('name = "cfd_21"', 'name = "mine"')
    # A relative path is looked up beside the task file first.
    (tmp_path / "field.csv").write_bytes((cfd_dir / FIELD_21).read_bytes())
    body = body.replace(f'path = "{FIELD_21}"', 'path = "field.csv"')
    task.write_text(body)
    env = AOSoarEnv(task)
    a = fly(env)
    np.testing.assert_array_equal(a, fly(gym.make("AOSoar-v0", task="cfd_21")))
    # wind= a TOML file holding a wind, and a pickled env of an arrays field continues bitwise.
    x, z, u, w = cfd_arrays(cfd_dir / FIELD_21)
    arrays = {"fields": [{"x": x, "z": z, "u": u, "w": w, "slope_deg": 21.3, "jet_speed_mps": 8.5}]}
    env = AOSoarEnv("cfd_21", wind=arrays)
    env.reset(seed=2)
    env.step(np.zeros(2, np.float32))
    copy = pickle.loads(pickle.dumps(env))
    step = np.array([0.3, -0.2], np.float32)
    np.testing.assert_array_equal(env.step(step)[0], copy.step(step)[0])
    alone = tmp_path / "wind.toml"
    alone.write_text(
        f'[wind]\nfields = [{{ path = "{cfd_dir / FIELD_21}", slope_deg = 21.3, '
        "jet_speed_mps = 8.5 }]\n"
    )
    np.testing.assert_array_equal(fly(AOSoarEnv("cfd_21", wind=alone)), a)


def test_physics_fly_takes_a_wind(cfd_dir):
    from aosoar_env.env import AOSoarEnv

    env = AOSoarEnv("cfd_21")
    _, info = env.reset(seed=0)
    sp = info["setpoint"]
    f = physics.fly(sp, 5.0, jet_speed_mps=float(info["jet_speed"]), slope_deg=21.3,
                    wind=fields(cfd_dir), every=500)  # fmt: skip
    m = physics.fly(sp, 5.0, jet_speed_mps=float(info["jet_speed"]), slope_deg=21.3, every=500)
    assert f["end"] is None
    # At the CFD standby the model's slower jet needs more throttle.
    assert f["throttle_pct"][-1] < m["throttle_pct"][-1]
    with pytest.raises(ConfigError) as e:
        physics.fly(sp, 1.0, jet_speed_mps=8.5, slope_deg=23.0, wind=fields(cfd_dir))
    assert e.value.key == "slope_deg"  # the argument of fly


def test_bad_fields_are_refused_at_load(cfd_dir, tmp_path):
    def make(wind, task="cfd_21"):
        return gym.make("AOSoar-v0", task=task, wind=wind)

    with pytest.raises(FieldError) as e:
        make({"fields": [{"path": tmp_path / "none.csv", "slope_deg": 21.3, "jet_speed_mps": 8.5}]})
    assert "none.csv" in str(e.value)
    bad = tmp_path / "bad.csv"
    bad.write_text("x,z,v_x,v_z\n0,0,1,nan\n")
    with pytest.raises(FieldError) as e:
        make({"fields": [{"path": bad, "slope_deg": 21.3, "jet_speed_mps": 8.5}]})
    assert e.value.file == str(bad) and e.value.key == "line 2" and "non-finite" in str(e.value)
    with pytest.raises(FieldError, match="must be > 0"):
        make({"fields": [{"path": cfd_dir / FIELD_21, "slope_deg": 21.3, "jet_speed_mps": 0.0}]})
    x, z, u, w = cfd_arrays(cfd_dir / FIELD_21)
    u_nan = u.copy()
    u_nan[3, 4] = np.nan
    with pytest.raises(FieldError, match="non-finite"):
        make(
            {
                "fields": [
                    {"x": x, "z": z, "u": u_nan, "w": w, "slope_deg": 21.3, "jet_speed_mps": 8.5}
                ]
            }
        )
    with pytest.raises(FieldError, match="shape"):
        make(
            {
                "fields": [
                    {"x": x, "z": z, "u": u[:-1], "w": w, "slope_deg": 21.3, "jet_speed_mps": 8.5}
                ]
            }
        )
    # A field cropped short of the search region (x from -1 m behind the edge).
    keep = x >= 2.8
    cropped = {"x": x[keep], "z": z, "u": u[:, keep], "w": w[:, keep], "slope_deg": 21.3,
               "jet_speed_mps": 8.5}  # fmt: skip
    with pytest.raises(ConfigError) as e:
        make({"fields": [cropped], "placement": {"x_origin_m": 5.498, "z_origin_m": 0.536}})
    assert e.value.key == "search_region"
    # Slopes the field does not hold: the default task draws 21-26 deg.
    with pytest.raises(ConfigError) as e:
        make(fields(cfd_dir), task="default")
    assert e.value.key == "conditions.slope_deg" and "21.3" in str(e.value)
    env = make(fields(cfd_dir))
    with pytest.raises(ConfigError) as e:
        env.reset(seed=0, options={"slope_deg": 23.0})
    assert e.value.key == "options.slope_deg"
    with pytest.raises(ConfigError) as e:
        make({"fields": [], "where": 1})
    assert e.value.key == "wind.where"
    with pytest.raises(ConfigError) as e:
        make({"fields": [{"path": cfd_dir / FIELD_21, "slope_deg": 21.3, "jet_speed_mps": 8.5,
                          "speed": 1}]})  # fmt: skip
    assert e.value.key == "wind.fields[0].speed"
    with pytest.raises(FieldError, match='expected "model"'):
        bad_toml = tmp_path / "w.toml"
        bad_toml.write_text('wind = "cfd"\n')
        make(bad_toml)


def test_fields_at_one_slope_and_two_jet_speeds_are_linear_in_the_jet_speed(cfd_dir):
    x, z, u, w = cfd_arrays(cfd_dir / FIELD_21)
    slow = {"x": x, "z": z, "u": u, "w": w, "slope_deg": 21.3, "jet_speed_mps": 8.5}
    fast = {**slow, "w": 2 * w, "jet_speed_mps": 10.0}
    both = {"fields": [slow, fast]}
    pt = (-2.0, 2.0)  # above the top edge, inside the field
    args = {"slope_deg": 21.3}
    w_slow = physics.wind(*pt, jet_speed_mps=8.5, wind={"fields": [slow]}, **args)[1]
    w_fast = physics.wind(*pt, jet_speed_mps=10.0, wind={"fields": [fast]}, **args)[1]
    mid = physics.wind(*pt, jet_speed_mps=9.25, wind=both, **args)[1]
    assert mid == pytest.approx(9.25 * 0.5 * (w_slow / 8.5 + w_fast / 10.0), rel=1e-5)
    assert physics.wind(*pt, jet_speed_mps=12.0, wind=both, **args)[1] == pytest.approx(
        12.0 * w_fast / 10.0, rel=1e-5
    )
    # Its updraft doubled at 10 m/s, no standby needs 20 % at 8.9 m/s: refused at make.
    with pytest.raises(AOSoarError, match="no standby position needing 20 % at jet 8.90"):
        gym.make("AOSoar-v0", task="cfd_21", wind=both)
