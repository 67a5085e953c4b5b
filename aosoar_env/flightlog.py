"""Flight logs: a Gymnasium wrapper recording an ``AOSoarEnv``'s flights, and their files.

``FlightLog(env, per="decision")`` records one row per decision (step) from the step's ``info``;
``FlightLog(env, per="tick", every=n)`` records every n-th 500 Hz control tick of the flight (and
the last tick of an episode) with the full state. Episodes are numbered from 0 in the order they
are reset; ``decision`` counts the decisions of an episode from 1 (a tick row carries the number
of the decision it belongs to). ``every`` keeps, per decision, every n-th decision (and the last
one of each episode).

Frame and units: the tunnel frame (x upstream into the wind, y to the left seen facing the wind,
z up; origin at the nozzle's lower lip on the jet's centre line); metres, seconds, m/s, rad/s,
degrees where a name ends in ``_deg``, percent in ``_pct``. ``UNITS`` maps every column to its
unit; Parquet files carry it in their schema's metadata.

Per decision (:data:`DECISION_COLUMNS`): ``time`` is the decision's end; ``x, y, z`` and
``airspeed`` are the state there; ``setpoint_*`` the setpoint flown to; ``cost`` (the AOSearch
cost, paper eq. 6) and its terms ``throttle_pct`` (the decision's *mean* commanded throttle),
``abs_xdot``, ``abs_zdot``, ``abs_pitch_rate`` (means over the decision); ``motor_throttle_pct``
(the decision's mean throttle reaching the motor, after the ESC's start threshold); ``jet_speed``
and ``slope_deg`` at the end; ``soared`` (mean motor throttle below the task's threshold),
``reward``, ``terminated``,
``truncated`` and ``termination`` (why the flight ended, empty while it goes on).

Per tick (:data:`TICK_COLUMNS`): the true state (``EnvCore.trace()``): position, velocity,
setpoint, Euler angles, body rates ``p, q, r``, control surfaces, the throttle *command* at that
tick and the throttle reaching the motor, the propeller's speed (``rotor_rpm``), airspeed, jet
speed and slope.

``log.columns`` is a dict of numpy arrays; ``to_csv``/``to_parquet`` write it and
:func:`read_log` reads either file back into the same dict. No pandas needed; Parquet needs
pyarrow.
"""

from __future__ import annotations

import csv
import json
import os

import gymnasium as gym
import numpy as np

__all__ = ["DECISION_COLUMNS", "TICK_COLUMNS", "UNITS", "FlightLog", "read_log"]

DECISION_COLUMNS = (
    "episode", "decision", "time", "x", "y", "z", "setpoint_x", "setpoint_y", "setpoint_z",
    "cost", "throttle_pct", "motor_throttle_pct", "abs_xdot", "abs_zdot", "abs_pitch_rate",
    "airspeed", "jet_speed", "slope_deg", "soared", "reward", "terminated", "truncated",
    "termination",
)  # fmt: skip
TICK_COLUMNS = (
    "episode", "decision", "time", "x", "y", "z", "vx", "vy", "vz",
    "setpoint_x", "setpoint_y", "setpoint_z", "roll_deg", "pitch_deg", "yaw_deg", "p", "q", "r",
    "elevator_deg", "aileron_left_deg", "aileron_right_deg", "rudder_deg", "throttle_pct",
    "motor_throttle_pct", "rotor_rpm", "airspeed", "jet_speed", "slope_deg",
)  # fmt: skip

UNITS = {
    "episode": "", "decision": "", "time": "s",
    "x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s", "vz": "m/s",
    "setpoint_x": "m", "setpoint_y": "m", "setpoint_z": "m",
    "roll_deg": "deg", "pitch_deg": "deg", "yaw_deg": "deg",
    "p": "rad/s", "q": "rad/s", "r": "rad/s",
    "elevator_deg": "deg", "aileron_left_deg": "deg", "aileron_right_deg": "deg",
    "rudder_deg": "deg", "throttle_pct": "%", "motor_throttle_pct": "%", "rotor_rpm": "rpm",
    "airspeed": "m/s", "jet_speed": "m/s",
    "slope_deg": "deg", "cost": "", "abs_xdot": "m/s", "abs_zdot": "m/s",
    "abs_pitch_rate": "rad/s", "soared": "", "reward": "", "terminated": "", "truncated": "",
    "termination": "",
}  # fmt: skip
"""Unit of each column ("" for counts, flags, text and the dimensionless cost)."""

FRAME = (
    "tunnel frame: x upstream into the wind, y left seen facing the wind, z up; origin at the"
    " nozzle's lower lip on the jet's centre line"
)

_INT = {"episode", "decision"}
_BOOL = {"soared", "terminated", "truncated"}
_STR = {"termination"}


def _typed(name: str, values) -> np.ndarray:
    """A column as numpy: int64, bool, str or float64 by its name."""
    if name in _INT:
        return np.asarray(values, dtype=np.int64)
    if name in _BOOL:
        return np.asarray(values, dtype=bool)
    if name in _STR:
        return np.asarray(["" if v is None else str(v) for v in values], dtype=str)
    return np.asarray(values, dtype=np.float64)


class FlightLog(gym.Wrapper):
    """Record the flights of an ``AOSoarEnv`` (see the module's doc for the columns).

    ``per="decision"`` keeps every ``every``-th decision (and each episode's last); ``per="tick"``
    sets ``env.unwrapped._core.trace_every = every`` and keeps the ticks that records (every
    ``every``-th 500 Hz tick and the last one of a flight). The wrapper changes nothing else.
    """

    def __init__(self, env: gym.Env, per: str = "decision", every: int = 1):
        super().__init__(env)
        if per not in ("decision", "tick"):
            raise ValueError(f"per: {per!r} is not 'decision' or 'tick'")
        if int(every) != every or every < 1:
            raise ValueError(f"every: {every!r} is not a whole number >= 1")
        core = getattr(env.unwrapped, "_core", None)
        if core is None or not hasattr(core, "trace"):
            raise TypeError("FlightLog wraps an AOSoarEnv (gym.make('AOSoar-v0', ...))")
        self.per, self.every = per, int(every)
        self.episode = -1
        self._decision = 0
        self._chunks: list[dict[str, np.ndarray]] = []
        self._columns: dict[str, np.ndarray] | None = None
        if per == "tick":
            core.trace_every = self.every

    @property
    def names(self) -> tuple[str, ...]:
        """The columns' names, in file order."""
        return DECISION_COLUMNS if self.per == "decision" else TICK_COLUMNS

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.episode += 1
        self._decision = 0
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._decision += 1
        last = bool(terminated or truncated)
        if self.per == "tick":
            ticks = self.env.unwrapped._core.trace()
            n = len(ticks["time"])
            chunk = {k: np.asarray(v, np.float64) for k, v in ticks.items()}
            chunk["episode"] = np.full(n, self.episode, np.int64)
            chunk["decision"] = np.full(n, self._decision, np.int64)
            self._append(chunk)
        elif self._decision % self.every == 0 or last:
            x, y, z = info["position"]
            sx, sy, sz = info["setpoint"]
            row = dict(
                episode=self.episode, decision=self._decision, time=info["time"],
                x=x, y=y, z=z, setpoint_x=sx, setpoint_y=sy, setpoint_z=sz,
                reward=reward, terminated=bool(terminated), truncated=bool(truncated),
            )  # fmt: skip
            for name in DECISION_COLUMNS:
                if name not in row:
                    row[name] = info[name]
            self._append({k: _typed(k, [v]) for k, v in row.items()})
        return obs, reward, terminated, truncated, info

    def _append(self, chunk: dict[str, np.ndarray]) -> None:
        self._chunks.append(chunk)
        self._columns = None

    def clear(self) -> None:
        """Forget the rows recorded so far (the episode count goes on)."""
        self._chunks.clear()
        self._columns = None

    def __len__(self) -> int:
        return sum(len(c["time"]) for c in self._chunks)

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """The log as numpy columns, in file order (a fresh dict of shared arrays)."""
        if self._columns is None:
            names = list(self.names)
            if self._chunks:  # columns the core may add beyond the known ones
                names += [k for k in self._chunks[0] if k not in names]
            self._columns = {
                k: _typed(k, np.concatenate([c[k] for c in self._chunks]) if self._chunks else [])
                for k in names
            }
        return dict(self._columns)

    def to_csv(self, path: str | os.PathLike) -> str:
        """Write the log as CSV (a header of column names; units in :data:`UNITS`)."""
        return write_csv(self.columns, path)

    def to_parquet(self, path: str | os.PathLike) -> str:
        """Write the log as Parquet (needs pyarrow), with units and frame in its metadata."""
        return write_parquet(self.columns, path)


def write_csv(columns: dict[str, np.ndarray], path: str | os.PathLike) -> str:
    """Write a dict of equal-length columns as CSV; returns the path."""
    names = list(columns)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows(zip(*(np.asarray(columns[k]).tolist() for k in names), strict=True))
    return os.fspath(path)


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError as e:
        raise ImportError(
            "Parquet flight logs need pyarrow: pip install pyarrow (or use CSV)"
        ) from e
    return pyarrow


def write_parquet(columns: dict[str, np.ndarray], path: str | os.PathLike) -> str:
    """Write a dict of equal-length columns as Parquet (units and frame in the schema's
    metadata); returns the path."""
    pa = _pyarrow()
    table = pa.table({k: pa.array(np.asarray(v)) for k, v in columns.items()})
    units = {k: UNITS.get(k, "") for k in columns}
    table = table.replace_schema_metadata(
        {"aosoar.units": json.dumps(units), "aosoar.frame": FRAME}
    )
    pa.parquet.write_table(table, path)
    return os.fspath(path)


def _parse(name: str, values: list[str]) -> np.ndarray:
    if name in _BOOL:
        return np.array([v in ("True", "true", "1") for v in values], dtype=bool)
    if name in _INT or name in _STR or name in UNITS:
        return _typed(name, values)
    try:  # a column we do not know: numbers if they all parse
        return np.asarray(values, dtype=np.float64)
    except ValueError:
        return np.asarray(values, dtype=str)


def read_log(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a flight log written by :class:`FlightLog` (``.csv``, or ``.parquet``/``.pq``) into
    a dict of numpy columns, as ``FlightLog.columns`` gives them."""
    path = os.fspath(path)
    if path.endswith((".parquet", ".pq")):
        table = _pyarrow().parquet.read_table(path)
        return {
            k: _typed(k, table.column(k).to_numpy(zero_copy_only=False))
            if k in UNITS
            else table.column(k).to_numpy(zero_copy_only=False)
            for k in table.column_names
        }
    with open(path, newline="") as f:
        rows = csv.reader(f)
        names = next(rows, None)
        if names is None:
            raise ValueError(f"{path}: empty file, not a flight log")
        data = list(zip(*rows, strict=True)) or [() for _ in names]
    return {k: _parse(k, list(v)) for k, v in zip(names, data, strict=True)}
