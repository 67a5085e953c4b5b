"""The native vector env behind ``gymnasium.make_vec("AOSoar-v0", num_envs=N)``.

All envs are one Rust batch, stepped in parallel threads with the GIL released, writing into
arrays allocated once here. Semantics follow Gymnasium 1.x (``AutoresetMode.NEXT_STEP``, as in its
``CartPoleVectorEnv``): an env that terminated or truncated is reset by the next ``step``, which
ignores that env's action and returns its first observation with reward 0. Seeding:
``reset(seed=s)`` starts env i on the episode a single env gets from ``reset(seed=s + i)``;
``reset(seed=[s0, s1, ...])`` env i on that of ``s_i`` (None: the next of its own stream).
``reset(options={"reset_mask": m, ...})`` resets only the envs where ``m`` is True (Gymnasium
1.x's partial reset; the other envs' observations stay as they were, their infos masked out);
the other options are a single env's (:mod:`aosoar_env.env`), for every env reset.
"""

from __future__ import annotations

import os

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._args import (
    config_folder,
    flag,
    optional_number,
    seed_value,
    whole_number,
    wind_argument,
)
from .env import OBSERVATION_NAMES, check_modes, core_options, single_spaces
from .errors import AOSoarError, StateError

#: The numbers of an env's ``info`` in the order the Rust batch writes them: (name, entries).
INFO_FIELDS: list[tuple[str, int]] = [(str(n), int(w)) for n, w in _core.INFO_FIELDS]
INFO_LEN = sum(w for _, w in INFO_FIELDS)


def info_columns(rows: np.ndarray) -> dict[str, np.ndarray]:
    """The ``info`` fields of every env from the batch's rows (n x ``INFO_LEN``): arrays of shape
    (n,), or (n, 3) for ``position`` and ``setpoint``; ``soared`` as bool."""
    out, at = {}, 0
    for name, width in INFO_FIELDS:
        col = rows[:, at] if width == 1 else rows[:, at : at + width]
        out[name] = col.astype(bool) if name == "soared" else col.copy()
        at += width
    return out


def info_dict(
    columns: dict[str, np.ndarray], i: int, termination: str | None, error: str | None = None
) -> dict:
    """Env i's ``info`` as a single env gives it (floats, arrays for the vectors, a bool), and
    ``error``, the message, where an error ended the env's episode (``termination`` "error")."""
    # ``info_columns`` has the types already: ``item()`` gives a float, or a bool for ``soared``.
    d = {name: col[i].copy() if col.ndim == 2 else col[i].item() for name, col in columns.items()}
    d["termination"] = termination
    if error is not None:
        d["error"] = error
    return d


class NativeBatch:
    """One Rust batch of ``AOSoar-v0`` envs and the output arrays it writes into, allocated once:
    what the Gymnasium vector env and the stable-baselines3 VecEnv both drive.

    ``autoreset``: ``"next_step"`` (Gymnasium) or ``"same_step"`` (SB3; ``final_obs`` then holds
    the last observation of an episode that ended and was reset in the step)."""

    def __init__(
        self,
        num_envs: int,
        task: str | os.PathLike,
        *,
        action_mode: str,
        turbulence: bool,
        decision_period_s: float | None,
        horizon_s: float | None,
        threads: int | None,
        config: str | os.PathLike | None,
        autoreset: str = "next_step",
        wind: str | os.PathLike | dict | None = None,
    ):
        check_modes(action_mode, None)
        num_envs = whole_number(num_envs, "num_envs", 1)
        threads = None if threads is None else whole_number(threads, "threads", 1)
        config = config_folder(config)
        decision_period_s = optional_number(decision_period_s, "decision_period_s")
        horizon_s = optional_number(horizon_s, "horizon_s")
        wind = wind_argument(wind)
        self.core = _core.VecEnvCore(
            os.fspath(task), num_envs, action_mode, flag(turbulence, "turbulence"),
            decision_period_s, horizon_s, threads, config, autoreset=autoreset, wind=wind,
        )  # fmt: skip
        single = _core.EnvCore(
            os.fspath(task), decision_period_s=decision_period_s, horizon_s=horizon_s,
            config=config, wind=wind,
        )  # fmt: skip
        self.num_envs = num_envs
        self.config = config
        self.task_name = single.task_name
        self.max_step_m = single.max_step_m
        self.decision_period_s = single.decision_period_s
        self.action_mode = action_mode
        self.cost_gains = single.cost_gains
        self.soared_throttle_pct = single.soared_throttle_pct
        self.observation_space, self.action_space = single_spaces(
            action_mode, single.region_from_edge, self.core.observation_bounds
        )
        n, n_obs = self.num_envs, len(OBSERVATION_NAMES)
        self.obs = np.zeros((n, n_obs), np.float32)
        self.final_obs = np.zeros((n, n_obs), np.float32)
        self.reward = np.zeros(n, np.float64)
        self.terminated = np.zeros(n, bool)
        self.truncated = np.zeros(n, bool)
        self.info = np.zeros((n, INFO_LEN), np.float64)
        self._now = np.zeros((n, INFO_LEN), np.float64)
        self.reset_done = False

    def reset(
        self,
        seed: int | list | None,
        mask: np.ndarray | None = None,
        options: dict | None = None,
    ) -> None:
        """Env i starts the episode a single env gets from ``reset(seed=seed + i)``; with a list
        of seeds, that of ``seed[i]`` (None: the next of its own stream); without a seed (after
        a seeded reset) each env starts the next episode of its own stream, as a single env's
        unseeded ``reset()`` does. ``mask``: only the envs where it is True; ``options``: a single
        env's reset options, for every env reset here."""
        kwargs = core_options(options)
        if isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != self.num_envs:
                raise AOSoarError(f"seed: {len(seed)} seeds for {self.num_envs} envs")
            seeds = [None if s is None else seed_value(s, f"seed[{i}]") for i, s in enumerate(seed)]
        elif seed is not None:
            base = seed_value(seed, count=self.num_envs)
            seeds = [base + i for i in range(self.num_envs)]
        else:
            seeds = [None] * self.num_envs
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != bool:
                raise AOSoarError(
                    f"reset_mask: expected a bool array of shape ({self.num_envs},), got"
                    f" {mask.dtype} {mask.shape}"
                )
        if not self.reset_done and (mask is not None or any(s is None for s in seeds)):
            raise StateError("reset(): the first reset needs a seed for every env and no mask")
        self.core.reset(seeds, self.obs, None if mask is None else mask.tolist(), **kwargs)
        self.reset_done = True

    def check_actions(self, actions) -> np.ndarray:
        """``actions`` as a C-contiguous (n, 2) float64 array clipped to the action space; a
        wrong shape, a non-finite value or a step before reset raises ``ValueError``."""
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 2):
            raise AOSoarError(f"actions: expected shape ({self.num_envs}, 2), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise AOSoarError("actions: not finite")
        if not self.reset_done:
            raise StateError("step() before reset(): call reset() first")
        low, high = self.action_space.low, self.action_space.high
        return np.ascontiguousarray(np.clip(a, low, high))

    def step(self, actions: np.ndarray) -> None:
        """Step every env (in Rust threads, GIL released) with actions from ``check_actions``."""
        self.core.step(
            actions, self.obs, self.reward, self.terminated, self.truncated, self.info,
            self.final_obs,
        )  # fmt: skip

    def current_info(self) -> dict[str, np.ndarray]:
        """Every env's ``info`` fields now (after a reset: its new episode's)."""
        self.core.current_info(self._now)
        return info_columns(self._now)


class AOSoarVectorEnv(VectorEnv):
    """``num_envs`` copies of ``AOSoar-v0`` in one Rust batch, stepped in Rust threads with the
    GIL released (Gymnasium's next-step autoreset, as ``SyncVectorEnv`` over single envs).

    Args:
        num_envs: How many envs.
        task, action_mode, turbulence, decision_period_s, horizon_s, config, wind: As for the
            single env (:class:`aosoar_env.env.AOSoarEnv`), the same for every env.
        threads: The threads stepping the batch (None: one per core).
        render_mode: None (the vector env does not render).

    Raises:
        ConfigError: A task, configuration or wind that cannot be used.
    """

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
        wind: str | os.PathLike | dict | None = None,
    ):
        check_modes(action_mode, render_mode)
        if render_mode is not None:
            raise ValueError(
                f"render_mode: {render_mode!r}: the vector env does not render; render a single"
                " AOSoar-v0 (gymnasium.make) seeded like the env you want to watch"
            )
        self._batch = NativeBatch(
            num_envs, task, action_mode=action_mode, turbulence=turbulence,
            decision_period_s=decision_period_s, horizon_s=horizon_s, threads=threads,
            config=config, wind=wind,
        )  # fmt: skip
        self.num_envs = self._batch.num_envs
        self.render_mode = render_mode
        self.single_observation_space = self._batch.observation_space
        self.single_action_space = self._batch.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def max_step_m(self) -> float:
        """The setpoint move (m) of a delta action of 1."""
        return self._batch.max_step_m

    @property
    def action_mode(self) -> str:
        return self._batch.action_mode

    @property
    def cost_gains(self) -> tuple[float, float, float, float]:
        """The task's cost gains ``(k1 per %, k2 s/m, k3 s/m, k4 s/rad)``: reward = -cost."""
        return self._batch.cost_gains

    @property
    def config(self) -> str | None:
        """The configuration folder the envs were made with (None: the built-in ``configs/``)."""
        return self._batch.config

    @property
    def soared_throttle_pct(self) -> float:
        """A decision "soared" below this mean throttle, %."""
        return self._batch.soared_throttle_pct

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset the envs.

        Args:
            seed: one int: env i as a single env reset with ``seed + i``; a list: env i with
                ``seed[i]`` (None: the next episode of its own stream); None: each env the next
                episode of its own stream (before any seeded reset, from a base drawn from
                ``np_random``).
            options: a single env's reset options (for every env reset here), and
                ``reset_mask``: a bool array, reset only the envs where it is True.

        Returns:
            ``(observations, infos)``; with a mask, the other envs' observations as they were
            and their infos' ``_key`` masks False.
        """
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        core_options(options)  # check the keys before anything changes
        if seed is not None and not isinstance(seed, (list, tuple, np.ndarray)):
            seed = seed_value(seed, count=self.num_envs)
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is None and not self._batch.reset_done:
            if mask is not None:
                raise StateError("reset(): the first reset resets every env (no reset_mask)")
            seed = int(self.np_random.integers(0, 2**63 - 1 - self.num_envs))
        self._batch.reset(seed, mask=mask, options=options)
        reset = np.ones(self.num_envs, bool) if mask is None else np.asarray(mask, bool)
        infos = self._infos(self._batch.current_info(), [None] * self.num_envs, reset)
        return self._batch.obs.copy(), infos

    def _infos(
        self,
        columns: dict[str, np.ndarray],
        ends: list[str | None],
        present=None,
        errors: list[str | None] | None = None,
    ) -> dict:
        """Gymnasium's vector ``infos``: every field of a single env's ``info`` for every env, each
        with its ``_key`` mask (all True: each env has an info at every step, as in
        ``SyncVectorEnv``; after a partial reset, the reset envs), ``termination`` an object
        array (None where the flight goes on); ``error`` (masked to the envs it ended) the message
        where an error ended an env's episode, whose ``termination`` is then "error"."""
        infos = {}
        everyone = np.ones(self.num_envs, bool) if present is None else np.asarray(present, bool)
        for name, col in columns.items():
            infos[name] = col
            infos[f"_{name}"] = everyone.copy()
        infos["termination"] = np.array(ends, dtype=object)
        infos["_termination"] = everyone.copy()
        if errors is not None and any(e is not None for e in errors):
            infos["error"] = np.array(errors, dtype=object)
            infos["_error"] = np.array([e is not None for e in errors])
        return infos

    def step(self, actions):
        """Step every env; an env that ended on the previous step is reset instead (Gymnasium's
        next-step autoreset: reward 0, not done, and the new episode's ``info``, as a single env's
        ``reset`` gives it). ``infos`` hold every field of a single env's ``info`` (the decision's
        cost and its terms, mean throttle, position, setpoint, airspeed, jet speed, slope, time,
        soared, termination), the same values as ``SyncVectorEnv`` over single envs."""
        b = self._batch
        b.step(b.check_actions(actions))
        infos = self._infos(info_columns(b.info), b.core.terminations(), errors=b.core.errors())
        return b.obs.copy(), b.reward.copy(), b.terminated.copy(), b.truncated.copy(), infos
