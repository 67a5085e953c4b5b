"""AOSearch: the paper's local search for a soaring position (Algorithm 1), and the reference
implementation's later variant of it.

After every decision the search reads the decision's cost ``C = k1*T + k2*|xdot| + k3*|zdot| +
k4*|q|`` (the means the env puts in its observation, weighed with the env's task's gains: the
numbers the env's reward negates) and picks the next setpoint move:

* ``C < threshold`` (43): stay;
* otherwise a step of ``S`` m (0.3 / 0.2 / 0.1 / 0.05 m as ``C`` reaches 3 / 2 / 1.5 / 0 times the
  threshold) in a direction: the same as before while the cost falls; back (the opposite one,
  marking ``returned``) when it rose; a random one of forward (+x, into the wind), backward, up,
  down right after a return. The very first direction is random too.

It therefore searches again by itself when the cost rises above the threshold: as the reference
implementation does (it forgets the last cost while it stays), that first step goes in a random
direction, since the move before the stay says nothing about what changed. Its random choices
come from the seed it is given. It is a policy with stable-baselines3's ``predict`` signature, for
the env's default ``action_mode="delta"``: the action is the step divided by the env's largest
step (``max_step_m``, 0.5 m in the built-in tasks).

The ``reference`` variant (``configs/aosearch.toml``'s ``[reference]``, the policy
``aosearch_ref``; docs/aosearch.md) follows the same rules with the reference code's later
numbers and three differences: eight directions (:data:`DIRECTIONS_8`: the four and the
diagonals, a diagonal moving ``S`` along x and along z); threshold 50 and steps 0.5 / 0.3 / 0.1 /
0.05 m at 5 / 3 / 1.5 / 0 times it; the cost's last term ``k4 * |pitch increment|``, the mean
magnitude of the outer WLS's commanded pitch increment (the observation's
``mean_abs_pitch_increment``, rad) instead of the pitch rate; and, with
``cost_since_last_move``, the cost it compares is the mean over all decisions since its last
move (a running mean that a move restarts; the decisions are equally long, so the mean of their
means is the running mean).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass

import numpy as np

from aosoar_env.env import OBSERVATION_NAMES, task_cost_gains
from aosoar_env.policy import env_setting, needs_delta_actions

from ._configs import builtin
from .registry import register

# The built-in settings: the checkout's configs/aosearch.toml (a wheel's copy of it).
CONFIG = builtin("aosearch.toml")
VARIANTS = ("paper", "reference")
# The AOSearch policies and the variant each flies (None: the one aosearch.toml selects).
AOSEARCH_VARIANTS = {"aosearch": None, "aosearch_ref": "reference"}

# Forward (+x, into the wind), backward, up, down, as (dx, dz).
DIRECTIONS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
# The reference variant's: those four, then the diagonals, each S along x and S along z (the
# reference code scales the unit vectors (+-1, +-1) by the step, as it does the four).
DIRECTIONS_8 = np.concatenate([DIRECTIONS, [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]]])
# The observation's cost terms each variant weighs with the task's (k1, k2, k3, k4).
_TERMS = {
    "paper": [
        OBSERVATION_NAMES.index(n)
        for n in ("mean_throttle_pct", "mean_abs_xdot", "mean_abs_zdot", "mean_abs_pitch_rate")
    ],
    "reference": [
        OBSERVATION_NAMES.index(n)
        for n in (
            "mean_throttle_pct", "mean_abs_xdot", "mean_abs_zdot", "mean_abs_pitch_increment",
        )
    ],
}  # fmt: skip
_TABLE_KEYS = {
    "paper": ("threshold", "cost_over_threshold", "step_m"),
    "reference": ("threshold", "cost_over_threshold", "step_m", "cost_since_last_move"),
}


@dataclass(frozen=True)
class AOSearchConfig:
    """One variant's own numbers (a table of ``configs/aosearch.toml``); the cost's gains are the
    task's. The defaults are the paper's."""

    threshold: float = 43.0
    cost_over_threshold: tuple[float, ...] = (3.0, 2.0, 1.5, 0.0)
    step_m: tuple[float, ...] = (0.3, 0.2, 0.1, 0.05)
    variant: str = "paper"
    # Reference variant only: compare the mean cost over the decisions since the last move.
    cost_since_last_move: bool = False

    @property
    def directions(self) -> np.ndarray:
        """The directions the variant steps in, as (dx, dz) rows."""
        return DIRECTIONS_8 if self.variant == "reference" else DIRECTIONS

    @property
    def cost_terms(self) -> list[int]:
        """The observation's indices of the cost's four terms, in the order of the gains."""
        return _TERMS[self.variant]

    @classmethod
    def load(cls, path: str | os.PathLike = CONFIG, variant: str | None = None) -> AOSearchConfig:
        """Read and check ``path`` (both variants' tables) and return one variant.

        Args:
            path: an ``aosearch.toml``; by default the built-in ``configs/aosearch.toml``.
            variant: ``"paper"`` or ``"reference"``; None: the one the file's ``variant`` key
                selects.

        Returns:
            The variant's settings.

        Raises:
            ValueError: an unknown ``variant``, or a bad file (naming the file, the key and what
                it must be).
        """
        path = os.fspath(path)
        with open(path, "rb") as f:
            t = tomllib.load(f)
        if variant is not None and variant not in VARIANTS:
            raise ValueError(
                f"variant: {variant!r} must be one of {', '.join(map(repr, VARIANTS))}"
            )
        if "threshold" in t and not any(v in t for v in VARIANTS):
            raise ValueError(
                f"{path}: the settings are per variant now: put threshold, cost_over_threshold "
                'and step_m under [paper], and add variant = "paper" and a [reference] table '
                "(see configs/aosearch.toml)"
            )
        _check_keys(path, "", t, ("variant", *VARIANTS))
        chosen = t["variant"]
        if not isinstance(chosen, str) or chosen not in VARIANTS:
            raise ValueError(
                f"{path}: variant: {chosen!r} must be one of {', '.join(map(repr, VARIANTS))}"
            )
        configs = {name: _table(path, name, t[name]) for name in VARIANTS}
        return configs[variant or chosen]

    @classmethod
    def for_folder(
        cls, config_dir: str | os.PathLike | None, variant: str | None = None
    ) -> AOSearchConfig:
        """A configuration folder's settings: ``<config_dir>/aosearch.toml`` if the folder has
        one, else ``configs/aosearch.toml``.

        Args:
            config_dir: a configuration folder (a copy of ``configs/``); None: the built-in one.
            variant: ``"paper"`` or ``"reference"``; None: the one the file selects.

        Returns:
            The variant's settings.

        Raises:
            ValueError: as :meth:`load`.
        """
        if config_dir is not None:
            path = os.path.join(os.fspath(config_dir), "aosearch.toml")
            if os.path.isfile(path):
                return cls.load(path, variant)
        return cls.load(variant=variant)

    def step_size(self, cost: float) -> float:
        """The step (m) after a decision of cost ``cost``: that of the first factor of
        ``cost_over_threshold`` whose multiple of the threshold ``cost`` reaches, else the last."""
        for factor, step in zip(self.cost_over_threshold, self.step_m, strict=True):
            if cost >= factor * self.threshold:
                return step
        return self.step_m[-1]


def _check_keys(path: str, table: str, t: dict, keys: tuple[str, ...]) -> None:
    where = f"[{table}] " if table else ""
    unknown = sorted(set(t) - set(keys))
    missing = [k for k in keys if k not in t]
    if unknown or missing:
        raise ValueError(
            f"{path}: {where}the keys are {', '.join(keys)}"
            + (f"; unknown: {', '.join(unknown)}" if unknown else "")
            + (f"; missing: {', '.join(missing)}" if missing else "")
        )


def _table(path: str, name: str, t) -> AOSearchConfig:
    """One variant's table, checked; errors name the key as ``<variant>.<key>``."""
    if not isinstance(t, dict):
        raise ValueError(f"{path}: {name}: must be a table ([{name}])")
    _check_keys(path, name, t, _TABLE_KEYS[name])

    def number(key, x, ok, what):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not ok(x):
            raise ValueError(f"{path}: {name}.{key}: {x!r} must be {what}")
        return float(x)

    def numbers(key, ok, what):
        v = t[key]
        if not isinstance(v, list) or not v:
            raise ValueError(f"{path}: {name}.{key}: {v!r} must be a non-empty list")
        return tuple(number(key, x, ok, what) for x in v)

    threshold = number("threshold", t["threshold"], lambda x: 0 < x < math.inf, "a finite cost > 0")
    factors = numbers("cost_over_threshold", lambda x: 0 <= x < math.inf, "finite and >= 0")
    steps = numbers("step_m", lambda x: 0 < x < math.inf, "a finite step > 0 m")
    if len(factors) != len(steps):
        raise ValueError(
            f"{path}: {name}.cost_over_threshold and {name}.step_m must be as long as each "
            f"other ({len(factors)} and {len(steps)})"
        )
    if list(factors) != sorted(factors, reverse=True):
        raise ValueError(f"{path}: {name}.cost_over_threshold: {list(factors)} must be decreasing")
    since_move = t.get("cost_since_last_move", False)
    if not isinstance(since_move, bool):
        raise ValueError(
            f"{path}: {name}.cost_since_last_move: {since_move!r} must be true or false"
        )
    return AOSearchConfig(threshold, factors, steps, name, since_move)


class _Search:
    """The search state of one env."""

    def __init__(self, rng: np.random.Generator, directions: np.ndarray):
        self.rng = rng
        self.directions = directions
        self.previous_cost = np.inf
        self.direction = self._random_direction()
        self.returned = False
        self.first = True
        # The decision costs since the last move (cost_since_last_move): their sum and number.
        self.cost_sum, self.decisions = 0.0, 0

    def _random_direction(self) -> np.ndarray:
        return self.directions[self.rng.integers(len(self.directions))]

    def decide(self, cost: float, config: AOSearchConfig) -> np.ndarray:
        """The setpoint move (dx, dz) in metres after a decision of cost ``cost``."""
        if self.first:
            # Right after reset the observation holds no decision yet: measure first.
            self.first = False
            return np.zeros(2)
        if config.cost_since_last_move:
            # The running mean since the last move: equally long decisions, so the mean of
            # their means.
            self.cost_sum += cost
            self.decisions += 1
            cost = self.cost_sum / self.decisions
        if cost < config.threshold:
            # Stay, and forget: the next search starts afresh, in a random direction.
            self.previous_cost = np.inf
            self.returned = True
            return np.zeros(2)
        else:
            if cost < self.previous_cost:
                if self.returned:
                    self.direction = self._random_direction()
                    self.returned = False
            else:
                self.direction = -self.direction
                self.returned = True
            move = self.direction * config.step_size(cost)
        self.previous_cost = cost
        self.cost_sum, self.decisions = 0.0, 0
        return move


class AOSearch:
    """Algorithm 1 of the paper as a policy (or the reference variant, with the reference
    ``config``): ``predict(obs) -> (action, None)``.

    ``obs`` is one observation (23,) or a batch (n, 23); each env of a batch has its own search
    state, restarted where ``episode_start`` is true (and for all envs at the first call).

    Args:
        seed: fixes the random directions; env i of a batch uses the stream ``(seed, i)``.
        max_step_m: the env's largest setpoint move, m (its ``max_step_m``): an action is the
            move divided by it.
        gains: weigh the observation's cost terms: the env's ``cost_gains`` (what
            :func:`aosoar_baselines.policies.make_policy` passes), by default the ``default``
            task's.
        config: the variant and its numbers, by default ``configs/aosearch.toml``'s selected
            one.

    Raises:
        ValueError: ``max_step_m`` is not > 0, ``gains`` are not four finite numbers >= 0, or
            the variant's largest step exceeds ``max_step_m``.
    """

    def __init__(
        self,
        seed: int = 0,
        *,
        max_step_m: float = 0.5,
        gains: tuple[float, float, float, float] | None = None,
        config: AOSearchConfig | None = None,
    ):
        if not max_step_m > 0:
            raise ValueError(f"max_step_m: {max_step_m} must be > 0")
        self.gains = tuple(float(g) for g in (task_cost_gains() if gains is None else gains))
        if len(self.gains) != 4 or not all(np.isfinite(g) and g >= 0 for g in self.gains):
            raise ValueError(f"gains: {gains!r} must be four finite numbers >= 0")
        self.config = config or AOSearchConfig.load()
        if max(self.config.step_m) > max_step_m + 1e-12:
            raise ValueError(
                f"AOSearch's largest step {max(self.config.step_m)} m exceeds the env's"
                f" max_step_m {max_step_m} m"
            )
        self.seed = int(seed)
        self.max_step_m = float(max_step_m)
        self._terms = self.config.cost_terms
        self._searches: list[_Search] = []
        self._episodes: list[int] = []

    def _restart(self, i: int) -> None:
        rng = np.random.default_rng([self.seed, i, self._episodes[i]])
        self._episodes[i] += 1
        self._searches[i] = _Search(rng, self.config.directions)

    def cost(self, obs: np.ndarray) -> float:
        """The cost of the decision an observation reports, as this variant weighs it."""
        return float(np.dot(self.gains, np.asarray(obs, np.float64)[self._terms]))

    def reset(self) -> None:
        """Forget every env's search (the next ``predict`` starts afresh)."""
        self._searches, self._episodes = [], []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The next setpoint move of each env, after the decision its observation reports.

        Args:
            observation: one observation, or a batch of one per env.
            state: unused (stable-baselines3's signature).
            episode_start: per env, whether an episode starts here (its search restarts).
            deterministic: unused: the random choices come from the seed.

        Returns:
            ``(actions, None)``: the moves divided by ``max_step_m``, float32.

        Raises:
            ValueError: an observation does not have the env's number of entries.
        """
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        n = batch.shape[0]
        if batch.shape[1] != len(OBSERVATION_NAMES):
            raise ValueError(f"observation: expected {len(OBSERVATION_NAMES)} values per env")
        if len(self._searches) != n:
            self._searches, self._episodes = [None] * n, [0] * n
            for i in range(n):
                self._restart(i)
        elif episode_start is not None:
            for i in np.flatnonzero(np.asarray(episode_start, bool).reshape(-1)):
                self._restart(int(i))
        actions = np.stack(
            [
                s.decide(self.cost(o), self.config) / self.max_step_m
                for s, o in zip(self._searches, batch, strict=True)
            ]
        ).astype(np.float32)
        return (actions[0] if single else actions), None


@register(*AOSEARCH_VARIANTS)
def _make_aosearch(spec: str, env=None, *, seed: int = 0) -> AOSearch:
    """The policy ``aosearch`` or ``aosearch_ref`` for ``env``: its largest step, its task's
    cost gains and its configuration folder's ``aosearch.toml`` (without an env, the built-in
    one's)."""
    needs_delta_actions(spec, env)
    variant = AOSEARCH_VARIANTS[spec]
    if env is None:
        return AOSearch(seed, config=AOSearchConfig.load(variant=variant))
    return AOSearch(
        seed,
        max_step_m=float(env_setting(env, "max_step_m")),
        gains=env_setting(env, "cost_gains"),
        config=AOSearchConfig.for_folder(env_setting(env, "config"), variant),
    )
