"""A stable-baselines3 ``VecEnv`` over the native Rust batch, so SB3 trains at native speed.

``AOSoarSB3VecEnv(num_envs, task, ...)`` takes the same arguments as
:class:`aosoar_env.vector.AOSoarVectorEnv` and steps all envs in Rust threads with the GIL
released. It follows SB3's conventions rather than Gymnasium's:

* ``reset()`` returns the observations only; ``seed(s)`` before it makes env i start the episode a
  single ``AOSoar-v0`` gets from ``reset(seed=s + i)``;
* ``step`` returns ``(obs, rewards, dones, infos)`` with ``dones = terminated | truncated``; an env
  that is done is reset in the same step (the Rust batch's same-step autoreset): ``obs`` holds the
  new episode's first observation and ``infos[i]["terminal_observation"]`` the ended one's last,
  ``infos[i]["TimeLimit.truncated"]`` tells a horizon from a crash;
* each info also has the decision's ``cost``, ``throttle_pct`` and ``soared``.

Wrap it in ``stable_baselines3.common.vec_env.VecMonitor`` for episode returns in SB3's logs.
Requires ``stable-baselines3`` (imported when this module is).
"""

from __future__ import annotations

import os

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from . import _core
from .env import OBSERVATION_NAMES, single_spaces


class AOSoarSB3VecEnv(VecEnv):
    """``num_envs`` copies of ``AOSoar-v0`` in one Rust batch, as an SB3 ``VecEnv``."""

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
    ):
        if action_mode not in ("delta", "absolute"):
            raise ValueError(f"action_mode: {action_mode!r} is not 'delta' or 'absolute'")
        config = None if config is None else os.fspath(config)
        self._core = _core.VecEnvCore(
            os.fspath(task),
            int(num_envs),
            action_mode == "absolute",
            bool(turbulence),
            None if decision_period_s is None else float(decision_period_s),
            None if horizon_s is None else float(horizon_s),
            threads,
            config,
            autoreset="same_step",
        )
        single = _core.EnvCore(
            os.fspath(task),
            decision_period_s=decision_period_s,
            horizon_s=horizon_s,
            config=config,
        )
        self.render_mode = None
        self.task_name = single.task_name
        self.max_step_m = single.max_step_m
        self.decision_period_s = single.decision_period_s
        observation_space, action_space = single_spaces(action_mode, single.region_from_edge)
        super().__init__(int(num_envs), observation_space, action_space)
        n, n_obs = self.num_envs, len(OBSERVATION_NAMES)
        self._obs = np.zeros((n, n_obs), np.float32)
        self._final_obs = np.zeros((n, n_obs), np.float32)
        self._reward = np.zeros(n, np.float64)
        self._terminated = np.zeros(n, bool)
        self._truncated = np.zeros(n, bool)
        self._throttle = np.zeros(n, np.float64)
        self._cost = np.zeros(n, np.float64)
        self._soared = np.zeros(n, bool)
        self._actions: np.ndarray | None = None
        self._rng = np.random.default_rng()
        self._reset_done = False

    def reset(self) -> np.ndarray:
        base = self._seeds[0]
        if base is None:
            base = int(self._rng.integers(0, 2**63 - 1))
        self._core.reset(int(base) % 2**64, self._obs)
        self._reset_seeds()
        self._reset_done = True
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._obs.copy()

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed the next ``reset``: env i gets ``seed + i``."""
        if seed is None:
            seed = int(self._rng.integers(0, 2**32 - 1))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return list(self._seeds)

    def step_async(self, actions: np.ndarray) -> None:
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        if a.shape[1] != 2:
            raise ValueError(
                f"actions: expected shape ({self.num_envs}, 2), got {np.shape(actions)}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: not finite")
        if not self._reset_done:
            raise ValueError("step() before reset(): call reset() first")
        self._actions = np.ascontiguousarray(
            np.clip(a, self.action_space.low, self.action_space.high)
        )

    def step_wait(self):
        if self._actions is None:
            raise ValueError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        self._core.step(
            actions, self._obs, self._reward, self._terminated, self._truncated, self._throttle,
            self._cost, self._soared, self._final_obs,
        )  # fmt: skip
        dones = self._terminated | self._truncated
        infos = []
        for i in range(self.num_envs):
            info = {
                "cost": float(self._cost[i]),
                "throttle_pct": float(self._throttle[i]),
                "soared": bool(self._soared[i]),
            }
            if dones[i]:
                info["terminal_observation"] = self._final_obs[i].copy()
                info["TimeLimit.truncated"] = bool(self._truncated[i] and not self._terminated[i])
            infos.append(info)
        return self._obs.copy(), self._reward.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list:
        """The envs share their settings: ``render_mode``, ``task_name``, ``max_step_m``,
        ``decision_period_s``, the spaces."""
        if attr_name not in (
            "render_mode", "task_name", "max_step_m", "decision_period_s",
            "observation_space", "action_space",
        ):  # fmt: skip
            raise AttributeError(f"AOSoarSB3VecEnv envs have no attribute {attr_name!r}")
        return [getattr(self, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        raise AttributeError(f"AOSoarSB3VecEnv: {attr_name!r} cannot be set per env")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        raise AttributeError(f"AOSoarSB3VecEnv envs have no method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]
