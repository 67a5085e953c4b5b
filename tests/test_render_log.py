"""Seeing it: rendering, flight logs, their plots and the command line."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aosoar_env  # noqa: F401  (registers AOSoar-v0)
from aosoar_env import cli, plots, render
from aosoar_env.flightlog import DECISION_COLUMNS, TICK_COLUMNS, UNITS, FlightLog, read_log

PNG = b"\x89PNG\r\n\x1a\n"
SHORT = dict(decision_period_s=1.0, horizon_s=4.0)


def _fly(env, seed=0, action=(0.0, 0.0)):
    env.reset(seed=seed)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.array(action, np.float32))
        done = terminated or truncated


def _is_png(path):
    with open(path, "rb") as f:
        head = f.read(8)
    return head == PNG


@pytest.fixture
def rgb_env():
    env = gym.make("AOSoar-v0", render_mode="rgb_array", decision_period_s=1.0, horizon_s=10.0)
    yield env
    env.close()


def test_render_rgb_array_shape_and_it_changes(rgb_env):
    rgb_env.reset(seed=0)
    first = rgb_env.render()
    assert first.shape == (render.HEIGHT, render.WIDTH, 3) == (480, 720, 3)
    assert first.dtype == np.uint8
    rgb_env.step(np.array([0.5, 0.0], np.float32))
    rgb_env.step(np.array([0.5, 0.0], np.float32))
    second = rgb_env.render()
    assert second.shape == first.shape
    assert not np.array_equal(first, second)
    assert len(rgb_env.unwrapped._track.decisions()[0]) == 3  # the start and two decisions


def test_render_draws_the_ticks_when_traced(rgb_env):
    log = FlightLog(rgb_env, per="tick", every=25)
    log.reset(seed=1)
    log.step(np.zeros(2, np.float32))
    x, z = rgb_env.unwrapped._track.ticks()
    assert len(x) == len(z) == 20
    assert rgb_env.render().shape == (480, 720, 3)


def test_check_env_with_render():
    env = gym.make("AOSoar-v0", render_mode="rgb_array", **SHORT)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # also makes and renders one env per declared render mode
    env.close()
    render_warnings = [
        str(w.message)
        for w in caught
        if "render" in str(w.message).lower() and "draws nothing" not in str(w.message)
    ]
    assert not render_warnings


def test_render_modes_and_bad_ones():
    assert gym.make("AOSoar-v0").unwrapped.metadata["render_modes"] == ["human", "rgb_array"]
    with pytest.raises(ValueError, match="render_mode"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Gymnasium's own warning of an undeclared mode
        gym.make("AOSoar-v0", render_mode="ansi")
    with pytest.raises(ValueError, match="reset"):
        gym.make("AOSoar-v0", render_mode="rgb_array").unwrapped.render()


def test_human_without_a_display_warns_and_draws_nothing():
    if render.interactive_backend():
        pytest.skip("matplotlib has an interactive backend here")
    with pytest.warns(UserWarning, match="draws nothing"):
        env = gym.make("AOSoar-v0", render_mode="human", **SHORT)
    env.reset(seed=0)
    assert env.render() is None
    env.close()


def test_human_draws_in_a_pyplot_figure(monkeypatch):
    monkeypatch.setattr(render, "interactive_backend", lambda: True)  # pretend there is a display
    env = gym.make("AOSoar-v0", render_mode="human", **SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Agg "cannot show" the figure
        env.reset(seed=0)
        env.step(np.zeros(2, np.float32))
        assert env.render() is None
    view = env.unwrapped._view
    assert view.interactive and "1.0 s" in view._text.get_text()
    env.close()


@pytest.mark.parametrize("suffix", ["csv", "parquet"])
def test_log_per_decision_round_trip(tmp_path, suffix):
    env = FlightLog(gym.make("AOSoar-v0", task="no_ramp", **SHORT), per="decision")
    _fly(env, seed=0)
    _fly(env, seed=1)
    cols = env.columns
    assert tuple(cols) == DECISION_COLUMNS
    assert len(env) == 8 and all(len(v) == 8 for v in cols.values())
    assert cols["episode"].tolist() == [0] * 4 + [1] * 4
    assert cols["decision"].tolist() == [1, 2, 3, 4] * 2
    assert cols["truncated"].tolist() == [False, False, False, True] * 2
    np.testing.assert_allclose(cols["reward"], -cols["cost"])
    path = tmp_path / f"flight.{suffix}"
    written = env.to_csv(path) if suffix == "csv" else env.to_parquet(path)
    back = read_log(written)
    assert list(back) == list(cols)
    for name, column in cols.items():
        assert back[name].dtype.kind == column.dtype.kind, name
        np.testing.assert_array_equal(back[name], column, err_msg=name)


@pytest.mark.parametrize("suffix", ["csv", "parquet"])
def test_log_per_tick_round_trip(tmp_path, suffix):
    env = FlightLog(gym.make("AOSoar-v0", task="no_ramp", **SHORT), per="tick", every=10)
    assert env.unwrapped._core.trace_every == 10
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(2, np.float32))
    cols = env.columns
    assert tuple(cols) == TICK_COLUMNS
    assert len(cols["time"]) == 150  # 1 s at 500 Hz, every 10th tick: 50 rows per decision
    assert np.all(np.diff(cols["time"]) > 0)
    assert cols["decision"].tolist() == [1] * 50 + [2] * 50 + [3] * 50
    path = tmp_path / f"ticks.{suffix}"
    back = read_log(env.to_csv(path) if suffix == "csv" else env.to_parquet(path))
    assert list(back) == list(cols)
    for name, column in cols.items():
        np.testing.assert_array_equal(back[name], column, err_msg=name)
    assert set(cols) <= set(UNITS)


def test_log_per_tick_counts_across_decisions_and_keeps_the_horizon_s_last_tick():
    # 4 s of 1 s decisions at 500 Hz, every 7th tick: ticks 7, 14, ... 1995 and the last, 2000.
    env = FlightLog(gym.make("AOSoar-v0", task="no_ramp", **SHORT), per="tick", every=7)
    _fly(env)
    ticks = np.round(env.columns["time"] / 0.002).astype(int)
    assert ticks.tolist() == [*range(7, 2000, 7), 2000]


def test_log_every_nth_decision_and_bad_arguments():
    env = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0, horizon_s=5.0)
    log = FlightLog(env, per="decision", every=2)
    _fly(log)
    assert log.columns["decision"].tolist() == [2, 4, 5]  # and the episode's last
    with pytest.raises(ValueError, match="per"):
        FlightLog(env, per="second")
    with pytest.raises(ValueError, match="every"):
        FlightLog(env, per="tick", every=0)


def _synthetic_log(n=60):
    t = np.arange(1, n + 1) * 5.0
    slope = np.where(t < 150, 22.1, 23.0)
    x_edge = np.array([aosoar_env.physics.ramp_top_edge(s)[0] for s in slope])
    z_edge = np.array([aosoar_env.physics.ramp_top_edge(s)[1] for s in slope])
    x, z = x_edge + 0.6 + 0.05 * np.sin(t / 40), z_edge + 0.5 + 0.05 * np.cos(t / 40)
    return dict(
        time=t, x=x, z=z, setpoint_x=x, setpoint_z=z, jet_speed=np.full(n, 8.5),
        slope_deg=slope, throttle_pct=np.linspace(20, 0, n), cost=np.linspace(200, 0, n),
        soared=np.linspace(20, 0, n) < 1,
    )  # fmt: skip


def test_plots_from_columns_and_files(tmp_path):
    log = _synthetic_log()
    for path in (
        plots.time_series(log, tmp_path / "ts.png"),
        plots.time_series(log, tmp_path / "ts_jet.png", condition="jet_speed"),
        plots.track_map(log, tmp_path / "map.png"),
        plots.track_map(log, tmp_path / "map_late.png", time_range=(150.0, 300.0)),
    ):
        assert _is_png(path) and (tmp_path / path).stat().st_size > 10_000
    trends = plots.equilibria_trends(tmp_path / "trends.png", conditions=((8.5, 23.2),))
    assert _is_png(trends) and (tmp_path / "trends.png").stat().st_size > 10_000
    with pytest.raises(ValueError, match="condition"):
        plots.time_series(log, tmp_path / "bad.png", condition="airspeed")
    with pytest.raises(ValueError, match="time_range"):
        plots.track_map(log, tmp_path / "bad.png", time_range=(1e4, 2e4))
    # A time the flight's clock reaches as a sum of 2 ms ticks (150 s reads 149.99999999996)
    # is inside a range that starts there.
    drifted = {**log, "time": log["time"] - 4e-11}
    assert _is_png(plots.track_map(drifted, tmp_path / "d.png", time_range=(300.0, 300.0)))

    env = FlightLog(gym.make("AOSoar-v0", task="no_ramp", **SHORT), per="tick", every=50)
    _fly(env)
    csv_path = env.to_csv(tmp_path / "ticks.csv")
    assert _is_png(plots.time_series(csv_path, tmp_path / "ticks_ts.png"))
    assert _is_png(plots.track_map(env, tmp_path / "ticks_map.png"))


def test_cli_fly_and_map(tmp_path, capsys):
    out = tmp_path / "fly"
    argv = ["fly", "--policy", "hold", "--horizon-s", "5", "--decision-period-s", "1"]
    assert cli.main([*argv, "--out", str(out), "--quiet", "--frame"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert "mean throttle" in line and "ended: horizon" in line
    for name in ("flight.csv", "time_series.png", "track_map.png", "frame.png"):
        assert (out / name).stat().st_size > 0
    assert len(read_log(out / "flight.csv")["time"]) == 5

    out = tmp_path / "ticks"
    args = ["--policy", "random", "--per", "tick", "--every", "100", "--format", "parquet"]
    assert cli.main([*argv, *args, "--task", "no_ramp", "--out", str(out), "--quiet"]) == 0
    assert len(read_log(out / "flight.parquet")["time"]) == 25

    assert cli.main(["map", "--wind-speed", "9", "--slope-deg", "24", "--out", str(tmp_path)]) == 0
    assert _is_png(tmp_path / "excess_updraft_map.png")
    nested = tmp_path / "new" / "folder" / "m.png"
    assert cli.main(["map", "--wind-speed", "9", "--slope-deg", "24", "--out", str(nested)]) == 0
    assert _is_png(nested)


def test_cli_reports_bad_input_without_a_traceback(tmp_path, capsys):
    assert cli.main(["map", "--wind-speed", "40", "--out", str(tmp_path)]) == 2
    assert "aosoar map: jet_speed_mps: 40 is outside the allowed range" in capsys.readouterr().err
    missing = tmp_path / "missing.toml"
    assert cli.main(["fly", "--task", str(missing), "--out", str(tmp_path), "--quiet"]) == 2
    # The file is named once, then why (no empty key between them).
    assert f"aosoar fly: {missing}: cannot read the file" in capsys.readouterr().err
    # The benchmark's bad arguments: a usage error (exit status 2), not a traceback.
    for bad in (["--policies", "nope"], ["--policies", "hold", "--seeds", "5-3"]):
        with pytest.raises(SystemExit) as e:
            cli.main(["bench", *bad])
        assert e.value.code == 2
        assert "aosoar bench --policies: error:" in capsys.readouterr().err


def test_cli_bench_measures_the_env(capsys):
    """`aosoar bench` (the env's throughput) runs end to end on a tiny budget and prints
    each of its figures; the figures themselves are benchmarks (docs/performance.md), not tested."""
    assert cli.main(["bench", "--rounds", "2", "--steps", "1", "--decisions", "3"]) == 0
    out = capsys.readouterr().out
    for figure in ("Python overhead", "2 threads / 1 thread", "machine's ceiling", "reset:"):
        assert figure in out, out


def test_fly_function_summary(tmp_path):
    s = cli.fly(
        "no_ramp", "hold", 3, tmp_path, progress=False, horizon_s=3.0, decision_period_s=1.0
    )
    assert s["decisions"] == 3 and s["termination"] == "horizon"
    assert s["first_soared_s"] is None and 20 < s["mean_throttle_pct"] < 60
    assert set(s["paths"]) == {"log", "time_series", "track_map"}


def test_record_video_writes_an_episode(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo needs the video extra (moviepy)")
    from gymnasium.wrappers import RecordVideo

    env = gym.make(
        "AOSoar-v0", task="no_ramp", render_mode="rgb_array", decision_period_s=2.0, horizon_s=8.0
    )
    env = RecordVideo(env, str(tmp_path / "videos"), name_prefix="aosoar", disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
        done = terminated or truncated
    env.close()
    video = tmp_path / "videos" / "aosoar-episode-0.mp4"
    assert video.is_file() and video.stat().st_size > 1000
