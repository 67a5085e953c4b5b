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

Observation (``Box(float32, (22,))``), what the aircraft itself knows, never the wind:
motion-capture position x, y, z (m, tunnel frame); velocity estimate (m/s); roll, pitch, yaw
estimate (rad); gyro p, q, r (rad/s); airspeed (m/s); the last throttle command (%); the last
decision's mean throttle (%), |xdot|, |zdot| (m/s), |pitch rate| (rad/s); the setpoint x, y, z (m);
the last decision's mean |pitch increment| the outer loop's WLS commanded (rad; the reference
implementation's later AOSearch cost term, not in the reward; appended last, so that the entries
before it keep their indices).

Termination: crash (with the obstacle's name in ``info["termination"]``) or leaving the jet or
the hall. Truncation: at the end of the first decision reaching the task's horizon. Seeding:
``reset(seed=s)`` makes the episode reproducible bit for bit.

Rendering (:mod:`aosoar_env.render`): ``render_mode="rgb_array"`` makes ``render()`` return the
tunnel's side view as a (480, 720, 3) ``uint8`` frame; ``"human"`` shows it in a matplotlib
window after each reset and step (4 frames/s); with no interactive matplotlib backend (no
display) it warns once, when the env is made, and then draws nothing. The recent track (5 min)
is kept only when a render mode is set.
"""

from __future__ import annotations

import os

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from ._args import config_folder, seed_value

OBSERVATION_NAMES = (
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r", "airspeed",
    "throttle_cmd_pct", "mean_throttle_pct", "mean_abs_xdot", "mean_abs_zdot",
    "mean_abs_pitch_rate", "setpoint_x", "setpoint_y", "setpoint_z", "mean_abs_pitch_increment",
)  # fmt: skip
if len(OBSERVATION_NAMES) != _core.OBSERVATION_LEN:  # the extension and this list must agree
    raise ImportError(
        f"aosoar_env: the Rust core's observation has {_core.OBSERVATION_LEN} entries, "
        f"OBSERVATION_NAMES {len(OBSERVATION_NAMES)}: rebuild the extension (maturin develop)"
    )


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
        raise ValueError(f"action_mode: {action_mode!r} is not 'delta' or 'absolute'")
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode: {render_mode!r} is not None, 'human' or 'rgb_array'")


def single_spaces(action_mode: str, region_from_edge) -> tuple[spaces.Box, spaces.Box]:
    """(observation space, action space) of one env; absolute actions span the search region."""
    observation = spaces.Box(-np.inf, np.inf, (len(OBSERVATION_NAMES),), np.float32)
    if action_mode == "delta":
        return observation, spaces.Box(-1.0, 1.0, (2,), np.float32)
    (x0, x1), (z0, z1) = region_from_edge
    low, high = np.array([x0, z0], np.float32), np.array([x1, z1], np.float32)
    return observation, spaces.Box(low, high, dtype=np.float32)


class AOSoarEnv(gym.Env):
    """Autonomous orographic soaring in the simulated TU Delft Open Jet Facility."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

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
    ):
        check_modes(action_mode, render_mode)
        config = config_folder(config)
        self._core = _core.EnvCore(
            os.fspath(task),
            bool(turbulence),
            None if decision_period_s is None else float(decision_period_s),
            None if horizon_s is None else float(horizon_s),
            config,
        )
        self.action_mode = action_mode
        self.render_mode = render_mode
        self.observation_space, self.action_space = single_spaces(
            action_mode, self._core.region_from_edge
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
        """Start an episode: that of ``seed``; without one, the next of the stream the last seeded
        reset started (the rule by which a vector env's envs draw their later episodes, so env i
        of a vector env seeded s equals this env seeded s + i through every episode), or, before
        any seeded reset, one drawn from ``np_random``. ``options`` are not used."""
        if seed is not None:
            seed = seed_value(seed)
        super().reset(seed=seed)
        if seed is not None:
            obs, info = self._core.reset(seed)
        elif self._seeded:
            obs, info = self._core.reset(None)
        else:
            obs, info = self._core.reset(int(self.np_random.integers(0, 2**63 - 1)))
        self._seeded = True
        self._reset_done = True
        self._ended = False
        if self._track is not None:
            self._track.clear()
            self._record(info)
        return obs, info

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,):
            raise ValueError(f"action: expected shape (2,), got {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: {a} is not finite")
        if not self._reset_done:
            raise ValueError("step() before reset(): call reset() first")
        if self._ended:
            raise ValueError(
                "step() after the episode ended (terminated or truncated): call reset() first"
            )
        a = np.clip(a, self.action_space.low, self.action_space.high)
        out = self._core.step(float(a[0]), float(a[1]), self.action_mode == "absolute")
        self._ended = bool(out[2] or out[3])
        if self._track is not None:
            if self._core.trace_every > 0:
                ticks = self._core.trace()
                self._track.add_ticks(ticks["time"], ticks["x"], ticks["z"])
            self._record(out[4])
        return out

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
            raise ValueError("render() before reset(): call reset() first")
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
