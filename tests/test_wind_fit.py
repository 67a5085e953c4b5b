"""``aosoar fit-wind`` and :func:`aosoar_env.wind_fit.fit_wind`: the model against a field, the
fit's report, the wind.toml it writes (a configuration folder with it loads and flies) and its
errors. Short fits (a few solves); the full fits are in docs/wind.md."""

import numpy as np
import pytest

from aosoar_env import _core, cli, physics
from aosoar_env.wind_fit import PARAMETERS, fit_wind

FIELD_21 = "2d_ojf_213_8.5.csv"
FIELD_25 = "2d_ojf_252_8.0.csv"


def test_the_configured_model_against_the_shared_fields_is_the_validation(cfd_dir):
    # The validation box of docs/wind.md: 1200 nodes, 1.21 deg / 2.3 % and 1.12 deg / 5.0 %.
    a = _core.WindComparison(str(cfd_dir / FIELD_21), 21.3, 8.5)
    b = _core.WindComparison(str(cfd_dir / FIELD_25), 25.2, 8.0)
    ea, eb = a.errors({}), b.errors({})
    assert ea[2] == eb[2] == 1200
    assert ea[0] == pytest.approx(1.21, abs=0.01) and ea[1] == pytest.approx(0.023, abs=0.001)
    assert eb[0] == pytest.approx(1.12, abs=0.01) and eb[1] == pytest.approx(0.050, abs=0.001)
    # The field's own values at its nodes, in the tunnel frame: the jet flows to -x.
    x, z, u, w = a.points()
    assert len(x) == 1200 and np.all(u < 0)
    x_top, z_top = physics.ramp_top_edge(21.3)
    assert np.all((x - x_top >= -1.0 - 1e-9) & (x - x_top <= 1.5 + 1e-9))
    assert np.all((z - z_top >= 0.3 - 1e-9) & (z - z_top <= 1.5 + 1e-9))


def test_a_short_fit_reports_both_fields_and_writes_a_config_that_flies(cfd_dir, tmp_path):
    r = fit_wind(
        cfd_dir / FIELD_21,
        slope_deg=21.3,
        jet_speed_mps=8.5,
        parameters=["hall_pressure_coefficient", "solver.hall_pressure_decay_m"],
        check=[(cfd_dir / FIELD_25, 25.2, 8.0)],
        max_evaluations=6,
        progress=False,
    )
    assert r.evaluations <= 7 and set(r.values) == set(PARAMETERS[:2])
    fitted, check = r.fields
    assert fitted.fitted and not check.fitted
    # Nelder-Mead keeps the best point it saw, the start among them.
    assert fitted.after[0] + fitted.after[1] <= fitted.before[0] + fitted.before[1] + 1e-9
    assert "| check |" in r.table() and "fitted" in r.table()
    folder = tmp_path / "my_configs"
    r.write_toml(folder / "wind.toml")
    text = (folder / "wind.toml").read_text()
    assert text.count("fitted by aosoar fit-wind to 2d_ojf_213_8.5.csv") == 2
    physics.check_config(folder)
    fitted_angle = _core.WindComparison(str(cfd_dir / FIELD_21), 21.3, 8.5, config=str(folder))
    assert fitted_angle.errors({})[0] == pytest.approx(fitted.after[0], abs=1e-3)
    assert (
        r.plot(tmp_path / "fit.png").endswith("fit.png") and (tmp_path / "fit.png").stat().st_size
    )


def test_the_command_line_writes_the_toml_and_the_figure(cfd_dir, tmp_path, capsys):
    out = tmp_path / "cfg" / "wind.toml"
    argv = ["fit-wind", str(cfd_dir / FIELD_25), "--slope-deg", "25.2", "--jet-speed", "8.0"]
    argv += ["--out", str(out), "--params", "recirculation_ratio", "--max-evaluations", "3"]
    assert cli.main([*argv, "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "recirculation_ratio" in printed and "model solves" in printed
    assert out.is_file() and (out.parent / "wind_fit.png").is_file()


def test_bad_input_names_the_problem(cfd_dir, tmp_path):
    with pytest.raises(ValueError, match="not one of"):
        fit_wind(cfd_dir / FIELD_21, slope_deg=21.3, jet_speed_mps=8.5, parameters=["ti_core"])
    with pytest.raises(ValueError, match="none.csv"):
        fit_wind(tmp_path / "none.csv", slope_deg=21.3, jet_speed_mps=8.5)
    with pytest.raises(ValueError, match="comparison box"):
        fit_wind(cfd_dir / FIELD_21, slope_deg=21.3, jet_speed_mps=8.5, z_above_edge_m=(9, 10))
    with pytest.raises(ValueError, match="> 0"):
        _core.WindComparison(str(cfd_dir / FIELD_21), 21.3, 0.0)
    c = _core.WindComparison(str(cfd_dir / FIELD_21), 21.3, 8.5)
    with pytest.raises(ValueError, match="outside the fit's range"):
        c.errors({"mixing_sigma": 99.0})
