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
import warnings
from dataclasses import dataclass

import numpy as np

from . import _core
from ._args import config_folder, flag, whole_number, wind_argument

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
    """Still-air sink rate, power off.

    From the full model's trimmed glide (not a separate formula).

    Args:
        airspeed: m/s (an array or a number).
        config: A configuration folder (None: the built-in configuration).

    Returns:
        The sink rate, m/s, positive down; NaN where no steady power-off glide exists: below
        7.76 m/s (the stall: the model's CLmax is 1.06, ``configs/aircraft.toml``) and above
        24.4 m/s, where the windmilling propeller's drag exceeds the weight even in a vertical
        dive.
    """
    (v,) = _arrays(airspeed)
    return _out(_core.sink_rate(v, _config(config)))


def _query_wind(task, wind) -> tuple:
    """``task`` and ``wind`` as the core's physics queries take them."""
    return (None if task is None else os.fspath(task)), wind_argument(wind)


def _jet_speed(jet_speed_mps, wind_speed, function: str) -> float:
    """The jet speed argument, m/s, under its name or its former one (``wind_speed``)."""
    if wind_speed is not None:
        if jet_speed_mps is not None:
            raise TypeError(f"{function}(): give jet_speed_mps, not also wind_speed")
        warnings.warn(
            f"{function}(): wind_speed is now jet_speed_mps", DeprecationWarning, stacklevel=3
        )
        jet_speed_mps = wind_speed
    if jet_speed_mps is None:
        raise TypeError(f"{function}() missing required keyword argument: 'jet_speed_mps'")
    return float(jet_speed_mps)


def _csv_jet_speed(csv_jet_speed_mps, csv_jet_speed, function: str) -> float | None:
    """The CSV's jet speed argument, m/s, under its name or its former one."""
    if csv_jet_speed is not None:
        if csv_jet_speed_mps is not None:
            raise TypeError(f"{function}(): give csv_jet_speed_mps, not also csv_jet_speed")
        warnings.warn(
            f"{function}(): csv_jet_speed is now csv_jet_speed_mps",
            DeprecationWarning,
            stacklevel=3,
        )
        return csv_jet_speed
    return csv_jet_speed_mps


def wind(
    x,
    z,
    *,
    jet_speed_mps: float | None = None,
    slope_deg: float,
    y=0.0,
    model: str | os.PathLike = "builtin",
    csv_jet_speed_mps: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
    wind_speed: float | None = None,
    csv_jet_speed: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean wind at tunnel-frame points, for a jet speed and a ramp slope.

    Args:
        x, z: Tunnel-frame coordinates, m (arrays broadcast against each other and ``y``).
        jet_speed_mps: The jet's speed at the nozzle, m/s (formerly ``wind_speed``).
        slope_deg: The ramp's slope, deg.
        y: Tunnel-frame y, m.
        model: ``"builtin"`` (the physics-based field) or the path of a CSV with columns
            ``x,z,v_x,v_z[,v_mag]`` like the shared CFD files, scaled with ``jet_speed_mps`` from
            the speed it was computed at, placed by the configuration's ``[csv_grid]`` origin;
            outside its grid, the built-in model's wind at ``slope_deg``.
        csv_jet_speed_mps: The jet speed the CSV was computed at, m/s (formerly
            ``csv_jet_speed``; None: read from a name ending in ``_<speed>.csv``).
        config: A configuration folder (None: the built-in configuration).
        task: A built-in task's name or a task file: its wind.
        wind: Any wind the envs take (``"model"``, a TOML file, a dict of fields:
            ``docs/wind.md``), ahead of the task's; a field is placed as the task or the dict
            says and its slopes must include ``slope_deg``.

    Returns:
        ``(u, w)``, m/s, tunnel frame (``u < 0`` in the jet), of the points' shape.
    """
    xa, ya, za = _arrays(x, y, z)
    u, _v, w = _core.wind(
        xa,
        ya,
        za,
        _jet_speed(jet_speed_mps, wind_speed, "wind"),
        float(slope_deg),
        _model(model),
        _csv_jet_speed(csv_jet_speed_mps, csv_jet_speed, "wind"),
        _config(config),
        *_query_wind(task, wind),
    )
    return _out(u), _out(w)


def turbulence_intensity(
    x,
    z,
    *,
    jet_speed_mps: float | None = None,
    slope_deg: float,
    y=0.0,
    config: PathLike | None = None,
    wind_speed: float | None = None,
) -> np.ndarray:
    """Turbulence intensity of the built-in model at tunnel-frame points.

    Args:
        x, z, y: Tunnel-frame coordinates, m (broadcast against each other).
        jet_speed_mps: The jet's speed, m/s (formerly ``wind_speed``).
        slope_deg: The ramp's slope, deg.
        config: A configuration folder (None: the built-in configuration).

    Returns:
        sigma / jet speed at each point, of the points' shape.
    """
    xa, ya, za = _arrays(x, y, z)
    speed = _jet_speed(jet_speed_mps, wind_speed, "turbulence_intensity")
    return _out(_core.turbulence_intensity(xa, ya, za, speed, float(slope_deg), _config(config)))


def ramp_top_edge(slope_deg: float, config: PathLike | None = None) -> tuple[float, float]:
    """The ramp's top edge.

    Args:
        slope_deg: The ramp's slope, deg.
        config: A configuration folder (None: the built-in configuration).

    Returns:
        ``(x, z)`` of the top edge, tunnel frame, m.
    """
    return _core.ramp_top_edge(float(slope_deg), _config(config))


def excess_updraft(
    x,
    z,
    *,
    jet_speed_mps: float | None = None,
    slope_deg: float,
    model: str | os.PathLike = "builtin",
    csv_jet_speed_mps: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
    wind_speed: float | None = None,
    csv_jet_speed: float | None = None,
) -> np.ndarray:
    """Updraft minus the sink rate at the local airspeed (paper, Sec. V).

    Zero where the aircraft can hold its position at zero throttle; NaN where no power-off glide
    exists at the local wind speed (see :func:`sink_rate`): too slow (solids, the separated region
    behind the crest) or too fast (above 24.4 m/s: jet speeds of ~19 m/s and more over the ramp).

    Args:
        x, z: Tunnel-frame coordinates, m (broadcast against each other).
        jet_speed_mps, slope_deg, model, csv_jet_speed_mps, config, task, wind: As in
            :func:`wind`.

    Returns:
        The excess updraft, m/s (positive: the aircraft climbs at zero throttle), of the points'
        shape.
    """
    xa, za = _arrays(x, z)
    return _out(
        _core.excess_updraft(
            xa,
            za,
            _jet_speed(jet_speed_mps, wind_speed, "excess_updraft"),
            float(slope_deg),
            _model(model),
            _csv_jet_speed(csv_jet_speed_mps, csv_jet_speed, "excess_updraft"),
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
    jet_speed_mps: float | None = None,
    slope_deg: float,
    dx: float = 0.02,
    model: str | os.PathLike = "builtin",
    csv_jet_speed_mps: float | None = None,
    config: PathLike | None = None,
    task: str | os.PathLike | None = None,
    wind=None,
    wind_speed: float | None = None,
    csv_jet_speed: float | None = None,
) -> Equilibria:
    """The zero-throttle soaring equilibria of given conditions: the zero set of the excess
    updraft within 2.5 m of the ramp's top edge (a trim of the full model at each point).

    Args:
        jet_speed_mps, slope_deg, model, csv_jet_speed_mps, config, task, wind: As in
            :func:`wind` (``task="cfd_21"``: in its CFD field).
        dx: The spacing of the vertical lines searched, m.

    Returns:
        The points, with their airspeed (m/s) and whether each is vertically stable.
    """
    d = _core.soaring_equilibria(
        _jet_speed(jet_speed_mps, wind_speed, "soaring_equilibria"),
        float(slope_deg),
        float(dx),
        _model(model),
        _csv_jet_speed(csv_jet_speed_mps, csv_jet_speed, "soaring_equilibria"),
        _config(config),
        *_query_wind(task, wind),
    )
    return Equilibria(d["x"], d["z"], d["airspeed"], d["stable"])


def trim(airspeed: float, gamma_deg: float | None = None, config: PathLike | None = None) -> dict:
    """Trim of the full model.

    Args:
        airspeed: m/s.
        gamma_deg: The air-relative flight path, deg, with the throttle free (0: level flight,
            e.g. holding position in the bare jet); None: the power-off glide.
        config: A configuration folder (None: the built-in configuration).

    Returns:
        A dict with airspeed, alpha_deg, pitch_deg, elevator_deg, throttle_pct, gamma_deg and
        sink_rate.

    Raises:
        AOSoarError: No trim exists at that airspeed and flight path.
    """
    return _core.trim(float(airspeed), gamma_deg, _config(config))


def fly(
    setpoint,
    seconds: float,
    *,
    jet_speed_mps: float | None = None,
    slope_deg: float,
    seed: int = 0,
    turbulence: bool = True,
    every: int = 1,
    start=None,
    config: PathLike | None = None,
    wind=None,
    wind_speed: float | None = None,
) -> dict:
    """Fly the closed loop (the 6-DOF plant and the paper's INDI + WLS autopilot at 500 Hz)
    holding a setpoint, starting trimmed.

    Args:
        setpoint: (x, y, z), tunnel frame, m.
        seconds: How long, s (at most a day).
        jet_speed_mps: The jet's speed, m/s (formerly ``wind_speed``).
        slope_deg: The ramp's slope, deg.
        seed: The turbulence's seed.
        turbulence: Dryden turbulence on (True) or the mean wind alone.
        every: A sample every this many control ticks (30 min at every=1 is 900,000 samples per
            array: decimate long flights).
        start: Where the flight starts, (x, y, z), m (None: the setpoint).
        config: A configuration folder (None: the built-in configuration).
        wind: The mean wind flown, as the envs take it (None: the built-in model; a gridded
            field must hold ``slope_deg`` and the setpoint).

    Returns:
        numpy arrays: time, x/y/z, vx/vy/vz, setpoint_x/y/z, roll/pitch/yaw_deg, p/q/r,
        elevator/aileron_left/aileron_right/rudder_deg, throttle_pct, motor_throttle_pct,
        rotor_rpm, airspeed, jet_speed, slope_deg; plus ``mean_cost_terms`` (the AOSearch cost and
        its terms over the flight, and the mean ``abs_pitch_increment`` of the outer loop's WLS,
        rad, which the cost leaves out) and ``end`` (None, or why the flight ended).

    Raises:
        SetpointError: The setpoint or the start is outside the jet, in a solid, or ahead of
            the controller's geofence (``fence_x_max_m``).
    """
    return _core.fly(
        _point(setpoint, "setpoint"),
        float(seconds),
        _jet_speed(jet_speed_mps, wind_speed, "fly"),
        float(slope_deg),
        whole_number(seed, "seed", 0),
        flag(turbulence, "turbulence"),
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
    """Load and validate a configuration folder.

    Args:
        config: The folder.

    Raises:
        ConfigError: A value that cannot be used, naming its file, key and allowed range.
    """
    _core.check_config(os.fspath(config))
