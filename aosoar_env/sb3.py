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
* each info is a single env's ``info`` of the decision (its cost and terms, mean throttle,
  position, setpoint, airspeed, jet speed, slope, time, soared, termination), as
  ``DummyVecEnv`` over single envs gives it; ``reset_infos[i]`` the info of env i's current
  episode's start (after ``reset()``, and for an env reset in the last step).

Wrap it in ``stable_baselines3.common.vec_env.VecMonitor`` for episode returns in SB3's logs.
Requires ``stable-baselines3`` (imported when this module is).
"""

from __future__ import annotations

import os

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from ._args import seed_value
from .env import AOSoarEnv
from .vector import NativeBatch, info_columns, info_dict

# The settings every env of the batch shares, what ``get_attr`` answers.
_SHARED = (
    "render_mode", "task_name", "max_step_m", "decision_period_s", "action_mode", "cost_gains",
    "soared_throttle_pct", "metadata", "observation_space", "action_space", "config",
)  # fmt: skip


class AOSoarSB3VecEnv(VecEnv):
    """``num_envs`` copies of ``AOSoar-v0`` in one Rust batch, as an SB3 ``VecEnv`` (SB3's
    same-step autoreset: a finished episode's last observation is in ``infos[i]
    ["terminal_observation"]``).

    Args:
        num_envs: How many envs.
        task, action_mode, turbulence, decision_period_s, horizon_s, config, wind: As for the
            single env (:class:`aosoar_env.env.AOSoarEnv`), the same for every env.
        threads: The threads stepping the batch (None: one per core).

    Raises:
        ConfigError: A task, configuration or wind that cannot be used.
    """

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
        wind: str | os.PathLike | dict | None = None,
    ):
        self._batch = NativeBatch(
            num_envs, task, action_mode=action_mode, turbulence=turbulence,
            decision_period_s=decision_period_s, horizon_s=horizon_s, threads=threads,
            config=config, autoreset="same_step", wind=wind,
        )  # fmt: skip
        self.render_mode = None
        self.task_name = self._batch.task_name
        self.max_step_m = self._batch.max_step_m
        self.decision_period_s = self._batch.decision_period_s
        self.action_mode = self._batch.action_mode
        self.cost_gains = self._batch.cost_gains
        self.soared_throttle_pct = self._batch.soared_throttle_pct
        self.config = self._batch.config
        super().__init__(
            self._batch.num_envs, self._batch.observation_space, self._batch.action_space
        )
        self._actions: np.ndarray | None = None
        self._rng = np.random.default_rng()

    def reset(self) -> np.ndarray:
        """Reset every env: after ``seed(s)``, env i with ``s + i``; otherwise each with the next
        episode of its own stream (as ``DummyVecEnv``'s envs continue their RNGs), or, before any
        seeded reset, from a random base."""
        base = self._seeds[0]
        if base is None and not self._batch.reset_done:
            base = int(self._rng.integers(0, 2**63 - 1))
        self._batch.reset(base)
        self._reset_seeds()
        now = self._batch.current_info()
        self.reset_infos = [info_dict(now, i, None) for i in range(self.num_envs)]
        return self._batch.obs.copy()

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed the next ``reset``: env i gets ``seed + i``."""
        if seed is None:
            seed = int(self._rng.integers(0, 2**32 - 1))
        seed = seed_value(seed, count=self.num_envs)
        self._seeds = [seed + i for i in range(self.num_envs)]
        return list(self._seeds)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = self._batch.check_actions(actions)

    def step_wait(self):
        if self._actions is None:
            raise ValueError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        b = self._batch
        b.step(actions)
        dones = b.terminated | b.truncated
        ends, errors = b.core.terminations(), b.core.errors()
        columns = info_columns(b.info)
        infos = []
        for i in range(self.num_envs):
            info = info_dict(columns, i, ends[i], errors[i])
            # As DummyVecEnv sets it: on every step, True only at the horizon.
            info["TimeLimit.truncated"] = bool(b.truncated[i] and not b.terminated[i])
            if dones[i]:
                info["terminal_observation"] = b.final_obs[i].copy()
            infos.append(info)
        if dones.any():
            now = b.current_info()
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = info_dict(now, int(i), None)
        return b.obs.copy(), b.reward.astype(np.float32), dones, infos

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
        ``decision_period_s``, ``action_mode``, ``cost_gains``, ``soared_throttle_pct``,
        ``metadata``, the spaces, ``config``."""
        if attr_name not in _SHARED:
            raise AttributeError(
                f"AOSoarSB3VecEnv envs have no attribute {attr_name!r}; they share "
                f"{', '.join(_SHARED)}"
            )
        # ``metadata`` is the envs' own (as DummyVecEnv's envs give it), not VecEnv's.
        value = AOSoarEnv.metadata if attr_name == "metadata" else getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        raise AttributeError(f"AOSoarSB3VecEnv: {attr_name!r} cannot be set per env")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        raise AttributeError(f"AOSoarSB3VecEnv envs have no method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]
