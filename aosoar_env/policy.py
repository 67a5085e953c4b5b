"""Policies for the ``aosoar`` command line: the :class:`Policy` protocol and the registry that
finds a policy by name.

A policy is any object with stable-baselines3's ``predict(observation, state=None,
episode_start=None, deterministic=True) -> (action, state)``. :func:`make_policy` makes one from
a spec: ``hold`` and ``random`` are built in; any other comes from a factory that an installed
distribution registers in the entry-point group ``aosoar_env.policies``, whose name is a policy
name or an ``fnmatch`` pattern over specs (``*.zip``, ``ppo:*``)::

    [project.entry-points."aosoar_env.policies"]
    my_policy = "my_package.policies:make_policy"

A factory is called as ``factory(spec, env, seed=seed)`` and returns a :class:`Policy`. The
``aosoar-baselines`` distribution (the repository's ``baselines/`` folder, imported as
``aosoar_baselines``) registers ``aosearch``, ``aosearch_ref``, ``ppo``, ``sac`` and
stable-baselines3 ``.zip`` files this way. This package never imports it: without it installed,
those names are an error that says where they come from.
"""

from __future__ import annotations

import fnmatch
import importlib.metadata
import os
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

GROUP = "aosoar_env.policies"
# Where the repository's other policies come from, for the error naming it.
BASELINES = (
    "aosearch, aosearch_ref, ppo, sac and stable-baselines3 .zip files come with the"
    " aosoar-baselines distribution (pip install aosoar_baselines-*.whl, or pip install -e"
    " ./baselines in the repository's checkout)"
)


@runtime_checkable
class Policy(Protocol):
    """What the command line and the benchmark fly: stable-baselines3's ``predict``."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]: ...


PolicyFactory = Callable[..., Policy]


class PolicyNotFound(ValueError):
    """No built-in policy and no installed distribution's factory matches the spec."""


class Hold:
    """Keep the setpoint where it is (the task's start): zero setpoint moves."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = (2,) if obs.ndim == 1 else (obs.shape[0], 2)
        return np.zeros(shape, np.float32), None


class RandomActions:
    """Uniform random actions in the env's action space, from ``seed``."""

    def __init__(self, action_space, seed: int = 0):
        self.space = action_space
        self.rng = np.random.default_rng(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = self.space.shape if obs.ndim == 1 else (obs.shape[0], *self.space.shape)
        a = self.rng.uniform(self.space.low, self.space.high, size=shape)
        return a.astype(np.float32), None


def env_setting(env, name: str):
    """A setting shared by an env's envs (a single env, a Gymnasium or an SB3 vector env,
    wrapped or not)."""
    if hasattr(env, "env_method"):  # an SB3 VecEnv (Gymnasium's vector envs have none)
        return env.get_attr(name)[0]
    inner = getattr(env, "unwrapped", env)
    if not hasattr(inner, name) and hasattr(inner, "get_attr"):
        # Gymnasium's SyncVectorEnv / AsyncVectorEnv over single envs.
        return inner.get_attr(name)[0]
    return getattr(inner, name)


def single_spaces(env):
    """The observation and action spaces of one of an env's envs."""
    return (
        getattr(env, "single_observation_space", env.observation_space),
        getattr(env, "single_action_space", env.action_space),
    )


def needs_delta_actions(spec: str, env) -> None:
    """Raise unless ``env`` (if given) takes setpoint moves: a policy whose actions are moves
    (hold's zero, AOSearch's steps) would in ``action_mode="absolute"`` be read as positions."""
    if env is not None and env_setting(env, "action_mode") != "delta":
        raise ValueError(f"policy {spec!r} needs action_mode='delta' (its actions are moves)")


def _hold(spec: str, env=None, *, seed: int = 0) -> Policy:
    needs_delta_actions(spec, env)
    return Hold()


def _random(spec: str, env=None, *, seed: int = 0) -> Policy:
    if env is None:
        raise ValueError("policy 'random' needs the env (for its action space)")
    return RandomActions(single_spaces(env)[1], seed)


BUILT_IN: dict[str, PolicyFactory] = {"hold": _hold, "random": _random}


def _entry_points() -> list[importlib.metadata.EntryPoint]:
    # One entry per name (a distribution installed twice, e.g. editable and not, lists it twice).
    seen: dict[str, importlib.metadata.EntryPoint] = {}
    for ep in importlib.metadata.entry_points(group=GROUP):
        seen.setdefault(ep.name, ep)
    return list(seen.values())


def available() -> list[str]:
    """The specs one can ask for: the built-in names, then the installed distributions' names
    and patterns."""
    names = [ep.name for ep in _entry_points() if ep.name not in BUILT_IN]
    return [*BUILT_IN, *sorted(names, key=_is_pattern)]


def describe() -> str:
    """The specs :func:`available` lists, for a command line's help: ``hold, random (built in)``
    and the installed distributions' names and patterns, or where the repository's others come
    from when none is installed."""
    installed = available()[len(BUILT_IN) :]
    where = f"installed: {', '.join(installed)}" if installed else "more come with aosoar-baselines"
    return f"{', '.join(BUILT_IN)} (built in); {where}"


def _is_pattern(name: str) -> bool:
    return any(c in name for c in "*?[")


def factory(spec: str | os.PathLike) -> PolicyFactory:
    """The factory for ``spec``: a built-in one, else an installed distribution's whose entry
    point is named ``spec``, else the first whose name is a pattern that ``spec`` matches.
    Raises :class:`PolicyNotFound` naming what is available and where the rest comes from."""
    spec = os.fspath(spec)
    if spec in BUILT_IN:
        return BUILT_IN[spec]
    eps = _entry_points()
    for ep in eps:
        if ep.name == spec:
            return ep.load()
    for ep in eps:
        if _is_pattern(ep.name) and fnmatch.fnmatchcase(spec, ep.name):
            return ep.load()
    names = available()
    # The hint where the repository's other policies come from, unless they are installed.
    hint = "" if "aosearch" in names else f"; {BASELINES}"
    raise PolicyNotFound(
        f"policy: no installed package provides {spec!r} (available: {', '.join(names)}){hint}"
    )


def make_policy(spec: str | os.PathLike, env=None, *, seed: int = 0) -> Policy:
    """The policy named by ``spec`` for ``env`` (a single env or a vector env of AOSoar-v0),
    seeded with ``seed``: see the module's doc."""
    spec = os.fspath(spec)
    return factory(spec)(spec, env, seed=seed)
