"""The plant's research API: glide polar, wind field, ramp geometry and soaring equilibria.

Everything is vectorised over numpy arrays (inputs broadcast against each other) and computed
in Rust with the full 6-DOF aircraft model and the built-in (or a gridded CSV) wind field.

Frame: the tunnel frame (see :mod:`aosoar_env`): x upstream, z up, origin at the nozzle's lower
lip on the jet's centre line. The wind's x component ``u`` is therefore negative in the jet.

``config`` arguments take a folder with any of ``aircraft.toml``, ``tunnel.toml``, ``wind.toml``,
``simulation.toml``, ``controller.toml``; files missing from it fall back to the built-in ones
(the repository's ``configs/`` as they were when the extension was built).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from . import _core
from ._args import config_folder, whole_number, wind_argument

__all__ = [
    "Equilibria",
    "check_config",
    "excess_updraft",
    "fly",
    "ramp_top_edge",
    "sink_rate",
    "soaring_equilibria",
    "trim",
    "turbulence_intensity",
    "wind",
]

PathLike = str | os.PathLike


def _config(config: PathLike | None) -> str | None:
    return config_folder(config)


def _model(model: str | os.PathLike) -> str:
    model = os.fspath(model)
    if model != "builtin" and not os.path.isfile(model):
        raise ValueError(f"model: {model!r} is neither 'builtin' nor an existing CSV file")
    return model


def _arrays(*values):
    arrays = np.broadcast_arrays(*[np.asarray(v, dtype=np.float64) for v in values])
    return [np.array(a, dtype=np.float64, order="C") for a in arrays]


def _out(a: np.ndarray):
    """numpy's convention: a 0-d result comes back as a numpy scalar."""
    return a[()]


def sink_rate(airspeed, config: PathLike | None = None) -> np.ndarray:
    """Still-air sink rate (m/s, positive down), power off, at ``airspeed`` (m/s).

    From the full model's trimmed glide (not a separate formula). NaN where no steady power-off
    glide exists: below 7.76 m/s (the stall: the model's CLmax is 1.06, ``configs/aircraft.toml``)
    and above 24.4 m/s, where the windmilling propeller's drag exceeds the weight even in a
    vertical dive.
    """
    (v,) = _arrays(airspeed)
    return _out(_core.sink_rate(v, _config(config)))


def _query_wind(task, wind) -> tuple:
    """``task`` and ``wind`` as the core's physics queries take them."""
    return (None if task is None else os.fspath(task)), wind_argument(wind)


def wind(
    x,
    z,
    *,
    wind_speed: float,
    slope_deg: float,
    y=0.0,
    model: str | os.PathLike = "builtin",
    csv_jet_speed: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean wind ``(u, w)`` in m/s at tunnel-frame points, for a jet speed (m/s) and ramp slope.

    ``model`` is ``"builtin"`` (the physics-based field) or the path of a CSV with columns
    ``x,z,v_x,v_z[,v_mag]`` like the shared CFD files, scaled with ``wind_speed`` from the speed it
    was computed at (``csv_jet_speed``; by default read from a name ending in ``_<speed>.csv``),
    placed by the configuration's ``[csv_grid]`` origin; outside its grid, the built-in model's wind
    at ``slope_deg``.

    ``task`` (a built-in task's name or a task file) gives its wind, ``wind`` any wind the envs
    take (``"model"``, a TOML file, a dict of fields: ``docs/wind.md``), ahead of the task's; a
    field is placed as the task or the dict says and its slopes must include ``slope_deg``.
    """
    xa, ya, za = _arrays(x, y, z)
    u, _v, w = _core.wind(
        xa,
        ya,
        za,
        float(wind_speed),
        float(slope_deg),
        _model(model),
        csv_jet_speed,
        _config(config),
        *_query_wind(task, wind),
    )
    return _out(u), _out(w)


def turbulence_intensity(
    x, z, *, wind_speed: float, slope_deg: float, y=0.0, config: PathLike | None = None
) -> np.ndarray:
    """Turbulence intensity (sigma / jet speed) of the built-in model at tunnel-frame points."""
    xa, ya, za = _arrays(x, y, z)
    return _out(
        _core.turbulence_intensity(xa, ya, za, float(wind_speed), float(slope_deg), _config(config))
    )


def ramp_top_edge(slope_deg: float, config: PathLike | None = None) -> tuple[float, float]:
    """``(x, z)`` of the ramp's top edge in the tunnel frame, m."""
    return _core.ramp_top_edge(float(slope_deg), _config(config))


def excess_updraft(
    x,
    z,
    *,
    wind_speed: float,
    slope_deg: float,
    model: str | os.PathLike = "builtin",
    csv_jet_speed: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
) -> np.ndarray:
    """Updraft minus the sink rate at the local airspeed, m/s (paper, Sec. V).

    Zero where the aircraft can hold its position at zero throttle; NaN where no power-off glide
    exists at the local wind speed (see :func:`sink_rate`): too slow (solids, the separated region
    behind the crest) or too fast (above 24.4 m/s: jet speeds of ~19 m/s and more over the ramp).
    ``task`` and ``wind``: the wind to use, as in :func:`wind`.
    """
    xa, za = _arrays(x, z)
    return _out(
        _core.excess_updraft(
            xa,
            za,
            float(wind_speed),
            float(slope_deg),
            _model(model),
            csv_jet_speed,
            _config(config),
            *_query_wind(task, wind),
        )
    )


@dataclass(frozen=True)
class Equilibria:
    """Zero-throttle equilibrium points (tunnel frame, m) found on vertical lines every ``dx``.

    ``stable`` marks points where the excess updraft falls with height (vertically stable).
    """

    x: np.ndarray
    z: np.ndarray
    airspeed: np.ndarray
    stable: np.ndarray

    def __len__(self) -> int:
        return len(self.x)


def soaring_equilibria(
    *,
    wind_speed: float,
    slope_deg: float,
    dx: float = 0.02,
    model: str | os.PathLike = "builtin",
    csv_jet_speed: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
) -> Equilibria:
    """The zero-throttle soaring equilibria of given conditions: the zero set of the excess
    updraft within 2.5 m of the ramp's top edge (a trim of the full model at each point).
    ``task`` and ``wind``: the wind to use, as in :func:`wind` (``task="cfd_21"``: in its CFD
    field)."""
    d = _core.soaring_equilibria(
        float(wind_speed),
        float(slope_deg),
        float(dx),
        _model(model),
        csv_jet_speed,
        _config(config),
        *_query_wind(task, wind),
    )
    return Equilibria(d["x"], d["z"], d["airspeed"], d["stable"])


def trim(airspeed: float, gamma_deg: float | None = None, config: PathLike | None = None) -> dict:
    """Trim of the full model at ``airspeed`` (m/s): the power-off glide when ``gamma_deg`` is
    None, else flight on that air-relative flight path with the throttle free (``gamma_deg=0``:
    level flight, e.g. holding position in the bare jet). Keys: airspeed, alpha_deg, pitch_deg,
    elevator_deg, throttle_pct, gamma_deg, sink_rate."""
    return _core.trim(float(airspeed), gamma_deg, _config(config))


def fly(
    setpoint,
    seconds: float,
    *,
    wind_speed: float,
    slope_deg: float,
    seed: int = 0,
    turbulence: bool = True,
    every: int = 1,
    start=None,
    config: PathLike | None = None,
    wind=None,
) -> dict:
    """Fly the closed loop (the 6-DOF plant and the paper's INDI + WLS autopilot at 500 Hz)
    holding ``setpoint`` (tunnel frame, m) for ``seconds``, starting trimmed at ``start``
    (default: the setpoint). Returns numpy arrays sampled every ``every`` control ticks — time,
    x/y/z, vx/vy/vz, setpoint_x/y/z, roll/pitch/yaw_deg, p/q/r, elevator/aileron_left/
    aileron_right/rudder_deg, throttle_pct, airspeed, jet_speed, slope_deg — plus
    ``mean_cost_terms`` (the AOSearch cost and its terms over the flight, and the mean
    ``abs_pitch_increment`` of the outer loop's WLS, rad, which the cost leaves out) and ``end``
    (None, or why the flight ended). 30 min at every=1 is 900,000 samples per array: decimate
    long flights. ``wind``: the mean wind flown, as the envs take it (None: the built-in model;
    a gridded field must hold ``slope_deg``).
    """
    return _core.fly(
        _point(setpoint, "setpoint"),
        float(seconds),
        float(wind_speed),
        float(slope_deg),
        whole_number(seed, "seed", 0),
        bool(turbulence),
        whole_number(every, "every", 1),
        None if start is None else _point(start, "start"),
        _config(config),
        wind_argument(wind),
    )


def _point(p, name: str) -> list[float]:
    """A tunnel-frame point (x, y, z) in m, or a ValueError naming the argument."""
    values = [float(c) for c in np.ravel(np.asarray(p, dtype=np.float64))]
    if len(values) != 3:
        raise ValueError(f"{name}: expected (x, y, z) in m, got {len(values)} values")
    return values


def check_config(config: PathLike) -> None:
    """Load and validate a configuration folder; raises ValueError naming file, key and range."""
    _core.check_config(os.fspath(config))
