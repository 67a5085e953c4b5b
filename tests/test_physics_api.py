"""The public Python API of the plant: aosoar_env.physics."""

import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aosoar_env import physics

REPO_CONFIGS = __import__("pathlib").Path(__file__).resolve().parents[1] / "configs"


def test_sink_rate_is_vectorised_and_matches_the_polar():
    v = np.linspace(8.0, 11.0, 31).reshape(31, 1)
    s = physics.sink_rate(v)
    assert s.shape == v.shape
    i = int(np.nanargmin(s))
    # Minimum sink near 9.1 m/s (paper); the windmilling step past 9.8 m/s.
    assert abs(v[i, 0] - 9.1) <= 0.2
    assert physics.sink_rate(10.3) >= 1.3 * s[i, 0]
    assert np.isnan(physics.sink_rate(3.0))  # below stall: no glide


def test_sink_rate_comes_from_the_full_model_trim():
    t = physics.trim(9.5)
    assert t["sink_rate"] == pytest.approx(float(physics.sink_rate(9.5)), rel=1e-3)
    assert t["throttle_pct"] == 0.0


def test_bare_jet_trim_throttle():
    assert physics.trim(8.5, gamma_deg=0.0)["throttle_pct"] == pytest.approx(38.0, abs=4.0)


def test_wind_frame_and_shapes():
    x = np.array([-1.0, -2.0, -3.0])
    z = np.array([2.0, 2.0, 2.0])
    u, w = physics.wind(x, z, jet_speed_mps=8.5, slope_deg=23.2)
    assert u.shape == x.shape and w.shape == x.shape
    assert np.all(u < 0), "the jet blows towards -x in the tunnel frame"
    # Linear in the jet speed.
    u2, w2 = physics.wind(x, z, jet_speed_mps=17.0, slope_deg=23.2)
    np.testing.assert_allclose(u2, 2 * u, rtol=1e-9)
    np.testing.assert_allclose(w2, 2 * w, rtol=1e-9)


def test_wind_is_zero_inside_the_ramp():
    x_top, z_top = physics.ramp_top_edge(23.2)
    u, w = physics.wind(0.5 * x_top, 0.5 * z_top - 0.2, jet_speed_mps=8.5, slope_deg=23.2)
    assert float(u) == 0.0 and float(w) == 0.0


def test_a_point_that_is_not_finite_has_no_wind():
    # Outside the jet the air is at rest (0); a NaN position is no position: NaN, not 0.
    u, w = physics.wind(
        np.array([np.nan, -2.0]), np.array([1.5, np.inf]), jet_speed_mps=8.5, slope_deg=23.2
    )
    assert np.isnan(u).all() and np.isnan(w).all()
    assert np.isnan(physics.excess_updraft(np.nan, 1.5, jet_speed_mps=8.5, slope_deg=23.2))


def test_ramp_top_edge():
    x, z = physics.ramp_top_edge(23.2)
    assert np.hypot(x, z) == pytest.approx(2.44)
    assert np.degrees(np.arctan2(z, -x)) == pytest.approx(23.2)


def test_excess_updraft_is_updraft_minus_sink():
    x_top, z_top = physics.ramp_top_edge(23.2)
    x, z = x_top + 0.3, z_top + 0.6
    u, w = physics.wind(x, z, jet_speed_mps=8.5, slope_deg=23.2)
    e = physics.excess_updraft(x, z, jet_speed_mps=8.5, slope_deg=23.2)
    assert float(e) == pytest.approx(float(w - physics.sink_rate(np.hypot(u, w))), abs=1e-9)


def test_soaring_equilibria_are_zeros_of_the_excess_updraft():
    eq = physics.soaring_equilibria(jet_speed_mps=8.5, slope_deg=23.2)
    assert len(eq) > 10
    # Refined by bisection to 0.1 mm: the excess updraft changes sign within 0.2 mm of each point.
    below = physics.excess_updraft(eq.x, eq.z - 2e-4, jet_speed_mps=8.5, slope_deg=23.2)
    above = physics.excess_updraft(eq.x, eq.z + 2e-4, jet_speed_mps=8.5, slope_deg=23.2)
    assert np.all(np.sign(below) != np.sign(above))
    # Stable points: positive below (lifted), negative above (sinks back).
    s = eq.stable.astype(bool)
    assert np.all(below[s] > 0) and np.all(above[s] < 0)
    # A band of them crosses the paper's window ahead of the top edge: a stable one on every
    # vertical line from the edge to 1.5 m ahead, at most 1.5 m above it.
    x_top, z_top = physics.ramp_top_edge(23.2)
    for dx in np.arange(0.0, 1.51, 0.1):
        line = s & (np.abs(eq.x - (x_top + dx)) < 0.011) & (eq.z <= z_top + 1.5)
        assert line.any(), f"no stable equilibrium {dx:.1f} m ahead of the edge"


def test_gridded_csv_wind(cfd_dir):
    path = cfd_dir / "2d_ojf_213_8.5.csv"
    x_top, z_top = physics.ramp_top_edge(21.3)
    u, w = physics.wind(x_top + 0.5, z_top + 0.8, jet_speed_mps=8.5, slope_deg=21.3, model=path)
    assert float(u) < -5.0 and float(w) > 0.0
    u2, _ = physics.wind(x_top + 0.5, z_top + 0.8, jet_speed_mps=17.0, slope_deg=21.3, model=path)
    assert float(u2) == pytest.approx(2 * float(u))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"jet_speed_mps": 8.5, "slope_deg": 50.0}, "slope_deg"),
        ({"jet_speed_mps": -1.0, "slope_deg": 23.2}, "jet_speed"),
        ({"jet_speed_mps": 8.5, "slope_deg": 23.2, "model": "no/such.csv"}, "model"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        physics.wind(0.0, 1.0, **kwargs)


def test_invalid_config_names_file_key_and_range(tmp_path):
    shutil.copy(REPO_CONFIGS / "aircraft.toml", tmp_path / "aircraft.toml")
    text = (tmp_path / "aircraft.toml").read_text().replace("mass_kg = 0.716", "mass_kg = -1.0")
    (tmp_path / "aircraft.toml").write_text(text)
    with pytest.raises(ValueError) as err:
        physics.check_config(tmp_path)
    msg = str(err.value)
    assert "aircraft.toml" in msg and "mass.mass_kg" in msg and "(0, 100]" in msg


def test_a_controller_rate_other_than_the_tick_rate_is_refused(tmp_path):
    # The autopilot runs once per plant tick: a 250 Hz plant under a 500 Hz controller would fly
    # a mistimed controller (it left the jet within 15 s when this was not checked).
    text = (
        (REPO_CONFIGS / "simulation.toml").read_text().replace("tick_hz = 500.0", "tick_hz = 250.0")
    )
    (tmp_path / "simulation.toml").write_text(text)
    with pytest.raises(
        ValueError, match=r"loop.rate_hz: 500 Hz must equal .*tick_hz \(250 Hz, simulation.toml\)"
    ):
        physics.check_config(tmp_path)


def test_ragged_csv_names_the_file(tmp_path):
    bad = tmp_path / "ragged_8.5.csv"
    bad.write_text("x,z,v_x,v_z\n0,0,1,0\n0.05,0,1,0\n0,0.05,1\n")
    with pytest.raises(ValueError, match="ragged_8.5.csv"):
        physics.wind(0.0, 1.0, jet_speed_mps=8.5, slope_deg=23.2, model=bad)


def test_csv_missing_column(tmp_path):
    bad = tmp_path / "missing_8.5.csv"
    bad.write_text("x,z,v_x\n0,0,1\n")
    with pytest.raises(ValueError, match="v_z"):
        physics.wind(0.0, 1.0, jet_speed_mps=8.5, slope_deg=23.2, model=bad)


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-10.0, 2.0),
    z=st.floats(-1.0, 6.0),
    slope=st.floats(0.0, 45.0),
    speed=st.floats(0.0, 20.0),
)
def test_wind_is_finite_everywhere(x, z, slope, speed):
    u, w = physics.wind(x, z, jet_speed_mps=speed, slope_deg=slope)
    assert np.isfinite(u) and np.isfinite(w)
