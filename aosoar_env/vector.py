"""The native vector env behind ``gymnasium.make_vec("AOSoar-v0", num_envs=N)``.

All envs are one Rust batch, stepped in parallel threads with the GIL released, writing into
arrays allocated once here. Semantics follow Gymnasium 1.x (``AutoresetMode.NEXT_STEP``, as in its
``CartPoleVectorEnv``): an env that terminated or truncated is reset by the next ``step``, which
ignores that env's action and returns its first observation with reward 0. Seeding:
``reset(seed=s)`` starts env i on the episode a single env gets from ``reset(seed=s + i)``.
"""

from __future__ import annotations

import os

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from .env import OBSERVATION_NAMES, check_modes, single_spaces


class AOSoarVectorEnv(VectorEnv):
    """``num_envs`` copies of ``AOSoar-v0`` in one Rust batch."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        task: str | os.PathLike = "default",
        *,
        action_mode: str = "delta",
        turbulence: bool = True,
        decision_period_s: float | None = None,
        horizon_s: float | None = None,
        threads: int | None = None,
        config: str | os.PathLike | None = None,
        render_mode: str | None = None,
    ):
        check_modes(action_mode, render_mode)
        if render_mode is not None:
            raise ValueError(
                f"render_mode: {render_mode!r}: the vector env does not render; render a single"
                " AOSoar-v0 (gymnasium.make) seeded like the env you want to watch"
            )
        self._core = _core.VecEnvCore(
            os.fspath(task),
            int(num_envs),
            action_mode == "absolute",
            bool(turbulence),
            None if decision_period_s is None else float(decision_period_s),
            None if horizon_s is None else float(horizon_s),
            threads,
            None if config is None else os.fspath(config),
        )
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        single = _core.EnvCore(
            os.fspath(task),
            decision_period_s=decision_period_s,
            horizon_s=horizon_s,
            config=None if config is None else os.fspath(config),
        )
        region, self._max_step_m = single.region_from_edge, single.max_step_m
        self.single_observation_space, self.single_action_space = single_spaces(action_mode, region)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n, n_obs = self.num_envs, len(OBSERVATION_NAMES)
        self._obs = np.zeros((n, n_obs), np.float32)
        self._reward = np.zeros(n, np.float64)
        self._terminated = np.zeros(n, bool)
        self._truncated = np.zeros(n, bool)
        self._throttle = np.zeros(n, np.float64)
        self._cost = np.zeros(n, np.float64)
        self._soared = np.zeros(n, bool)
        self._final_obs = np.zeros((n, n_obs), np.float32)
        self._reset_done = False

    @property
    def max_step_m(self) -> float:
        """The setpoint move (m) of a delta action of 1."""
        return self._max_step_m

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        base = seed if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        self._core.reset(int(base) % 2**64, self._obs)
        self._reset_done = True
        return self._obs.copy(), {}

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 2):
            raise ValueError(f"actions: expected shape ({self.num_envs}, 2), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: not finite")
        if not self._reset_done:
            raise ValueError("step() before reset(): call reset() first")
        low, high = self.single_action_space.low, self.single_action_space.high
        a = np.ascontiguousarray(np.clip(a, low, high))
        self._core.step(
            a, self._obs, self._reward, self._terminated, self._truncated, self._throttle,
            self._cost, self._soared, self._final_obs,
        )  # fmt: skip
        infos = {
            "cost": self._cost.copy(),
            "throttle_pct": self._throttle.copy(),
            "soared": self._soared.copy(),
        }
        return (
            self._obs.copy(),
            self._reward.copy(),
            self._terminated.copy(),
            self._truncated.copy(),
            infos,
        )
