"""``AOSoar-v0``: the Gymnasium environment.

One step is one decision: the paper's INDI + WLS autopilot flies the 6-DOF aircraft for
``decision_period_s`` (default 5 s, AOSearch's averaging window) at 500 Hz, in Rust, towards the
setpoint the action chose; the reward is minus the AOSearch cost of that decision (paper eq. 6:
``k1*T + k2*|xdot| + k3*|zdot| + k4*|q|``, means over the decision), or minus the task's crash
penalty when the flight ended: a fixed part plus a part per decision left before the horizon (by
default the cost of holding the standby, so that ending a flight early never beats holding the
start).

Actions (clipped to the action space; NaN or inf raises ``ValueError`` and changes nothing):

* ``action_mode="delta"`` (default): ``Box(-1, 1, (2,))`` moves the setpoint along x (into the
  wind) and z by up to ``max_step_m`` each (0.5 m in the built-in tasks: the reference
  implementation's AOSearch's largest step; the paper's Algorithm 1 steps at most 0.3 m);
* ``action_mode="absolute"``: a ``Box`` of setpoints ``(x - x_edge, z - z_edge)`` in metres over
  the task's search region, relative to the ramp's top edge (which moves with the slope).

Setpoints are then clipped to the search region and kept the task's `clearance_m` (0.3 m) above the
ramp and, behind its top edge, above the ramp's plane extended; one outside the jet's core is
ignored.

Observation (``Box(float32, (23,))``, ``OBSERVATION_FIELDS`` names every entry with its unit;
``docs/env.md`` has the table with the bounds), what the aircraft itself knows, never the wind:
motion-capture position x, y, z (m, tunnel frame); velocity estimate (m/s); roll, pitch, yaw
estimate (rad); gyro p, q, r (rad/s); airspeed (m/s); the last throttle command (%); the last
decision's mean throttle (%), |xdot|, |zdot| (m/s), |pitch rate| (rad/s); the setpoint x, y, z (m);
the last decision's mean |pitch increment| the outer loop's WLS commanded (rad; the reference
implementation's later AOSearch cost term, not in the reward); the time left before the horizon
(s). The bounds are finite, derived from the configuration (the hall, the search region, the
controller's pitch limits, the horizon, ``configs/observation.toml``); every entry is clipped to
them.

Reset options (``reset(options={...})``; an unknown key raises ``ConfigError``) change the
conditions of the episode that reset starts: ``jet_speed_mps`` and ``slope_deg`` (a number, or a
schedule: a list of ``(time_s, value)`` knots), ``start`` (a position ``[x, y, z]`` in the
tunnel frame, m, or ``{"standby_throttle_pct": p, "standby_ahead_of_edge_m": d}``), and
``turbulence_seed`` (the seed of the turbulence and the sensors' noise).

State: ``get_state()`` / ``set_state()`` carry the whole simulator state (RNGs included), and
``pickle``, ``cloudpickle`` and ``copy.deepcopy`` use them: a copy flies on bit for bit as the
original would. ``spec.max_episode_steps`` (made with ``gymnasium.make``) is the number of
decisions to the task's horizon; the env truncates itself there (no ``TimeLimit`` on top).

Termination: crash (with the obstacle's name in ``info["termination"]``) or leaving the jet or
the hall; after a task's fault the reason names it (``"crash: ramp (after motor_failure at
212.3 s)"``, ``docs/faults.md``). Truncation: at the end of the first decision reaching the
task's horizon. Seeding: ``reset(seed=s)`` makes the episode reproducible bit for bit.

Rendering (:mod:`aosoar_env.render`): ``render_mode="rgb_array"`` makes ``render()`` return the
tunnel's side view as a (480, 720, 3) ``uint8`` frame; ``"human"`` shows it in a matplotlib
window after each reset and step (4 frames/s); with no interactive matplotlib backend (no
display) it warns once, when the env is made, and then draws nothing. The recent track (5 min)
is kept only when a render mode is set.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from ._args import config_folder, flag, optional_number, seed_value, wind_argument
from .errors import AOSoarError, ConfigError, StateError

#: Every entry of the observation, in order: (name, unit), as the Rust core writes them.
OBSERVATION_FIELDS: tuple[tuple[str, str], ...] = tuple(
    (str(n), str(u)) for n, u in _core.OBSERVATION_FIELDS
)
OBSERVATION_NAMES: tuple[str, ...] = tuple(n for n, _ in OBSERVATION_FIELDS)

#: The keys ``reset(options=...)`` takes (the vector env also ``reset_mask``).
RESET_OPTIONS = ("jet_speed_mps", "slope_deg", "start", "turbulence_seed")
STANDBY_KEYS = ("standby_throttle_pct", "standby_ahead_of_edge_m")


def _option_error(key: str, message: str, allowed=None) -> ConfigError:
    e = ConfigError(f"options.{key}: {message}")
    e.file, e.key, e.allowed = None, f"options.{key}", allowed
    return e


def core_options(options: dict | None, extra: tuple[str, ...] = ()) -> dict:
    """A reset's ``options`` as the Rust core's keyword arguments; an unknown key or a value of
    the wrong kind raises :class:`~aosoar_env.errors.ConfigError` naming it (the values' ranges
    are checked by the core, as a task's are). Keys in ``extra`` are left to the caller."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise AOSoarError(f"options: {options!r} is not a dict")
    allowed = RESET_OPTIONS + extra
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        raise _option_error(
            unknown[0], f"unknown option; the options are {', '.join(allowed)}", list(allowed)
        )
    out = {}
    for key in ("jet_speed_mps", "slope_deg"):
        if key in options:
            v = options[key]
            if isinstance(v, numbers.Real) and not isinstance(v, bool):
                out[key] = float(v)
            else:
                try:
                    out[key] = [(float(t), float(x)) for t, x in v]
                except (TypeError, ValueError):
                    raise _option_error(
                        key, f"{v!r} is not a number or a list of (time_s, value) knots"
                    ) from None
    if "start" in options:
        start = options["start"]
        if isinstance(start, dict):
            missing = [k for k in STANDBY_KEYS if k not in start]
            extra_keys = sorted(str(k) for k in start if k not in STANDBY_KEYS)
            if missing or extra_keys:
                raise _option_error(
                    "start",
                    f"a standby start takes {' and '.join(STANDBY_KEYS)}",
                    list(STANDBY_KEYS),
                )
            out["standby"] = tuple(float(start[k]) for k in STANDBY_KEYS)
        else:
            try:
                position = [float(v) for v in start]
            except (TypeError, ValueError):
                position = []
            if len(position) != 3:
                raise _option_error(
                    "start", f"{start!r} is not a position [x, y, z] (m) or a standby dict"
                )
            out["start_position_m"] = position
    if "turbulence_seed" in options:
        out["turbulence_seed"] = seed_value(options["turbulence_seed"], "options.turbulence_seed")
    return out


RENDER_MODES = ("human", "rgb_array")


def task_cost_gains(
    task: str | os.PathLike = "default", config: str | os.PathLike | None = None
) -> tuple[float, float, float, float]:
    """A task's cost gains ``(k1 per %, k2 s/m, k3 s/m, k4 s/rad)`` (its ``[cost]`` table), the
    weights of the reward's cost, for code that needs them without an env (a bare task name is
    looked up in ``config``'s ``tasks/`` first, as the envs do)."""
    return _core.task_settings(os.fspath(task), None if config is None else os.fspath(config))[1]


def check_modes(action_mode: str, render_mode: str | None) -> None:
    """The env's and the vector env's shared argument checks."""
    if action_mode not in ("delta", "absolute"):
        raise AOSoarError(f"action_mode: {action_mode!r} is not 'delta' or 'absolute'")
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise AOSoarError(f"render_mode: {render_mode!r} is not None, 'human' or 'rgb_array'")


def observation_space(bounds) -> spaces.Box:
    """The observation space from the core's ``observation_bounds`` (low, high)."""
    low, high = (np.asarray(b, np.float64).astype(np.float32) for b in bounds)
    return spaces.Box(low, high, dtype=np.float32)


def single_spaces(action_mode: str, region_from_edge, bounds) -> tuple[spaces.Box, spaces.Box]:
    """(observation space, action space) of one env; absolute actions span the search region."""
    observation = observation_space(bounds)
    if action_mode == "delta":
        return observation, spaces.Box(-1.0, 1.0, (2,), np.float32)
    (x0, x1), (z0, z1) = region_from_edge
    low, high = np.array([x0, z0], np.float32), np.array([x1, z1], np.float32)
    return observation, spaces.Box(low, high, dtype=np.float32)


class AOSoarEnv(gym.Env):
    """Autonomous orographic soaring in the simulated TU Delft Open Jet Facility.

    Args:
        task: A built-in task's name (``default``, ``wind_sweep``, ``slope_sweep``, ``no_ramp``,
            ``cfd_21``, ``model_21``, ``faults``, ``gusts``) or a task TOML file; a name is looked
            up in ``config``'s ``tasks/`` first.
        action_mode: ``"delta"`` (setpoint moves in units of the task's largest step) or
            ``"absolute"`` (setpoints relative to the ramp's top edge, m).
        turbulence: Dryden turbulence on (True) or the mean wind alone.
        decision_period_s: The length of one decision, s (None: the task's).
        horizon_s: The episode's length, s (None: the task's).
        config: A configuration folder (a copy of ``configs/``; None: the built-in one).
        render_mode: None, ``"human"`` or ``"rgb_array"``.
        wind: The mean wind flown instead of the task's: ``"model"``, a TOML file with a
            ``wind``, or a dict of gridded fields (``docs/wind.md``).

    Raises:
        ConfigError: A task, configuration or wind that cannot be used, naming its file and key.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}
    _spec = None

    def __init__(
        self,
        task: str | os.PathLike = "default",
        *,
        action_mode: str = "delta",
        turbulence: bool = True,
        decision_period_s: float | None = None,
        horizon_s: float | None = None,
        config: str | os.PathLike | None = None,
        render_mode: str | None = None,
        wind: str | os.PathLike | dict | None = None,
    ):
        check_modes(action_mode, render_mode)
        config = config_folder(config)
        wind = wind_argument(wind)
        # What __init__ was given: a pickled env is made again from it, then its state restored.
        self._init_kwargs = dict(
            task=task, action_mode=action_mode, turbulence=turbulence,
            decision_period_s=decision_period_s, horizon_s=horizon_s, config=config,
            render_mode=render_mode, wind=wind,
        )  # fmt: skip
        self._core = _core.EnvCore(
            os.fspath(task),
            flag(turbulence, "turbulence"),
            optional_number(decision_period_s, "decision_period_s"),
            optional_number(horizon_s, "horizon_s"),
            config,
            wind,
        )
        self.action_mode = action_mode
        self.render_mode = render_mode
        self.observation_space, self.action_space = single_spaces(
            action_mode, self._core.region_from_edge, self._core.observation_bounds
        )
        self._reset_done = False
        self._ended = False
        self._seeded = False
        self._config = config
        self._view = None
        self._track = None
        self._termination = None
        if render_mode is not None:
            from .render import Track

            self._track = Track()
        self._window = False
        if render_mode == "human":
            from .render import window_available

            self._window = window_available(stacklevel=4)  # warns if there is none
            if self._window:
                self._side_view()  # opens the window now

    @property
    def spec(self):
        """The ``EnvSpec`` ``gymnasium.make`` gave (None if made directly), with
        ``max_episode_steps`` the decisions to this task's horizon."""
        return self._spec

    @spec.setter
    def spec(self, value) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=self.max_episode_steps)
        self._spec = value

    @property
    def max_episode_steps(self) -> int:
        """Decisions from the start to the horizon, where the env truncates."""
        return math.ceil(self._core.horizon_s / self._core.decision_period_s - 1e-9)

    @property
    def horizon_s(self) -> float:
        return self._core.horizon_s

    @property
    def task_name(self) -> str:
        return self._core.task_name

    @property
    def config(self) -> str | None:
        """The configuration folder the env was made with (None: the built-in ``configs/``)."""
        return self._config

    @property
    def decision_period_s(self) -> float:
        return self._core.decision_period_s

    @property
    def max_step_m(self) -> float:
        """The setpoint move (m) of a delta action of 1."""
        return self._core.max_step_m

    @property
    def cost_gains(self) -> tuple[float, float, float, float]:
        """The task's cost gains ``(k1 per %, k2 s/m, k3 s/m, k4 s/rad)``: reward = -cost."""
        return self._core.cost_gains

    @property
    def soared_throttle_pct(self) -> float:
        """A decision "soared" (``info["soared"]``) below this mean throttle, %."""
        return self._core.soared_throttle_pct

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode.

        Args:
            seed: the episode's seed; without one, the next of the stream the last seeded reset
                started (the rule by which a vector env's envs draw their later episodes, so env
                i of a vector env seeded s equals this env seeded s + i through every episode),
                or, before any seeded reset, one drawn from ``np_random``.
            options: change this episode's conditions (the module's docs list the keys); the
                draws from the seed are the same with and without them.

        Returns:
            ``(observation, info)``.
        """
        if seed is not None:
            seed = seed_value(seed)
        kwargs = core_options(options)
        super().reset(seed=seed)
        if seed is not None:
            obs, info = self._core.reset(seed, **kwargs)
        elif self._seeded:
            obs, info = self._core.reset(None, **kwargs)
        else:
            obs, info = self._core.reset(int(self.np_random.integers(0, 2**63 - 1)), **kwargs)
        self._seeded = True
        self._reset_done = True
        self._ended = False
        if self._track is not None:
            self._track.clear()
            self._record(info)
        return obs, info

    def step(self, action):
        """Fly one decision (``decision_period_s`` of the 500 Hz closed loop) for ``action``.

        Args:
            action: Two numbers: in ``"delta"`` mode the setpoint's move along x and z in units
                of the task's largest step (clipped to [-1, 1]); in ``"absolute"`` mode the
                setpoint relative to the ramp's top edge, m (clipped to the search region).

        Returns:
            ``(observation, reward, terminated, truncated, info)``: the reward is minus the
            AOSearch cost of the decision (paper, eq. 6), ``terminated`` a crash or a flight out
            of the jet, ``truncated`` the horizon; ``info`` as in ``docs/env.md``.

        Raises:
            AOSoarError: The action has not two finite numbers.
            StateError: Before :meth:`reset`, or after the episode ended.
        """
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,):
            raise AOSoarError(f"action: expected shape (2,), got {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise AOSoarError(f"action: {a} is not finite")
        if not self._reset_done:
            raise StateError("step() before reset(): call reset() first")
        if self._ended:
            raise StateError(
                "step() after the episode ended (terminated or truncated): call reset() first"
            )
        a = np.clip(a, self.action_space.low, self.action_space.high)
        out = self._core.step(float(a[0]), float(a[1]), self.action_mode)
        self._ended = bool(out[2] or out[3])
        if self._track is not None:
            if self._core.trace_every > 0:
                ticks = self._core.trace()
                self._track.add_ticks(ticks["time"], ticks["x"], ticks["z"])
            self._record(out[4])
        return out

    def get_state(self) -> dict:
        """The env's whole state: the simulator's (``"core"``, bytes: the episode with the RNGs of
        the turbulence and the sensors, and the stream of the later episodes' seeds) and this
        wrapper's (``np_random``, where the episode is). For :meth:`set_state` of an env of the
        same task and configuration (made with the same arguments)."""
        return {
            "core": self._core.get_state(),
            "np_random": None if self._np_random is None else self._np_random.bit_generator.state,
            "reset_done": self._reset_done,
            "ended": self._ended,
            "seeded": self._seeded,
            "termination": self._termination,
        }

    def set_state(self, state: dict) -> None:
        """Continue from ``state`` (:meth:`get_state`): the env then flies on bit for bit as the
        one it was taken of. Raises :class:`~aosoar_env.errors.StateError`, changing nothing, for
        a state of another task, configuration or version. The rendering's recent track starts
        afresh."""
        try:
            core, rng = state["core"], state["np_random"]
            flags = [bool(state[k]) for k in ("reset_done", "ended", "seeded")]
        except (KeyError, TypeError):
            raise StateError("state: not an AOSoarEnv.get_state() dict") from None
        self._core.set_state(bytes(core))
        if rng is not None:
            self._np_random = np.random.Generator(np.random.PCG64())
            self._np_random.bit_generator.state = rng
        self._reset_done, self._ended, self._seeded = flags
        self._termination = state.get("termination")
        if self._track is not None:
            self._track.clear()

    def __getstate__(self) -> dict:
        return {"init": self._init_kwargs, "state": self.get_state(), "spec": self._spec}

    def __setstate__(self, pickled: dict) -> None:
        self.__init__(**pickled["init"])
        self.set_state(pickled["state"])
        self._spec = pickled["spec"]

    def _record(self, info: dict) -> None:
        """Track bookkeeping for rendering, after a reset or a step."""
        x, _, z = info["position"]
        self._track.add_decision(info["time"], x, z)
        self._termination = info["termination"]
        if self.render_mode == "human":
            self.render()

    def _side_view(self):
        if self._view is None:
            from .render import SideView

            self._view = SideView(
                interactive=self.render_mode == "human",
                fps=self.metadata["render_fps"],
                config=self._config,
            )
        return self._view

    def render(self):
        """The side view of the tunnel now (see :mod:`aosoar_env.render`): a (480, 720, 3)
        ``uint8`` array in ``rgb_array`` mode; drawn in the window (and None) in ``human``."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: pass render_mode='rgb_array'")
            return None
        if not self._reset_done:
            raise StateError("render() before reset(): call reset() first")
        if self.render_mode == "human" and not self._window:
            return None
        note = None if self._termination is None else f"ended: {self._termination}"
        return self._side_view().draw(
            self._core.sample(),
            top_edge=self._core.top_edge(),
            region=self._core.region(),
            track=self._track,
            note=note,
        )

    def close(self):
        if self._view is not None:
            self._view.close()
            self._view = None
