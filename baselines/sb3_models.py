"""The trained stable-baselines3 policies (PPO, SAC): loading a model with the observation
statistics it was trained with, and fitting it to the env it is flown in.

The policies (:mod:`aosoar_baselines.registry`):

* ``"ppo"`` / ``"sac"``: the trained policy kept in ``baselines/trained/<name>_default.zip``;
* ``"<algo>_<task>"`` (e.g. ``"sac_cfd_21"``): the one kept there trained on another task;
* ``"ppo:PATH"`` / ``"sac:PATH"`` and ``"PATH.zip"``: a stable-baselines3 ``.zip`` (the
  algorithm from the prefix, else from the file name).
"""

from __future__ import annotations

import json
import os
import re

import numpy as np

from aosoar_env.env import OBSERVATION_NAMES
from aosoar_env.policy import env_setting, single_spaces

from .registry import register

TRAINED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "trained")
# Where the observation holds the time left (its upper bound is the task's horizon).
TIME_LEFT = OBSERVATION_NAMES.index("time_left_s")
# The algorithms a model may be trained with.
ALGOS = ("ppo", "sac")


# What a model whose training record does not say (``max_step_m``) was trained with: the delta
# action's largest move of every built-in task until it was raised to the reference search's
# 0.5 m.
TRAINED_MAX_STEP_M = 0.3


class Trained:
    """A stable-baselines3 model, with the observation normalisation it was trained with
    (``<model>_vecnormalize.pkl`` beside the ``.zip``, written by :mod:`aosoar_baselines.train`).

    ``obs_len``: feed the model only the observation's first ``obs_len`` entries (a model
    trained before entries were appended to the observation; None: all). ``action_scale``: its
    actions times this (a delta-action model trained with another ``max_step_m``: its moves
    stay the ones it learned). :func:`_check_model_fits` sets both for the env it is made for.

    Args:
        model: the stable-baselines3 model.
        normalizer: its ``VecNormalize`` with the training's observation statistics (None: it
            was trained on raw observations).
        record: the training run's record (``<model>.json``), if there is one.
    """

    def __init__(self, model, normalizer=None, record: dict | None = None):
        self.model = model
        self.normalizer = normalizer
        self.record = record
        self.obs_len: int | None = None
        self.action_scale = 1.0
        # The time left as the model saw it at most, where a task's horizon is longer than the
        # one it was trained on (None: as the env gives it).
        self.time_left_max_s: float | None = None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The model's ``predict`` on the observation as it saw observations in training (cut,
        clipped, normalised), its actions rescaled to the moves it learned."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.obs_len is not None:
            obs = obs[..., : self.obs_len]
        if self.time_left_max_s is not None:
            obs = obs.copy()
            obs[..., TIME_LEFT] = np.minimum(obs[..., TIME_LEFT], self.time_left_max_s)
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs)
        action, state = self.model.predict(obs, state, episode_start, deterministic)
        if self.action_scale != 1.0:
            action = (np.asarray(action) * self.action_scale).astype(np.float32)
        return action, state


def load_sb3(path: str | os.PathLike, algo: str | None = None) -> Trained:
    """A stable-baselines3 PPO or SAC model, with the observation statistics saved beside it.

    Args:
        path: the model's ``.zip``: a final model or a training checkpoint.
        algo: ``"ppo"`` or ``"sac"``; None: the algorithm from the file name.

    Returns:
        The model as a :class:`Trained` policy, with its training run's record if there is one,
        not yet fitted to an env (:func:`_check_model_fits`).

    Raises:
        ValueError: the file is missing; the algorithm cannot be told from the file name; the
            model was trained on normalised observations and their statistics are missing.
    """
    import pickle

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ValueError(
            f"policy: no such file {path!r} (train one: python -m aosoar_baselines.train)"
        )
    from stable_baselines3 import PPO, SAC

    name = (algo or os.path.basename(path)).lower()
    if "sac" in name:
        model = SAC.load(path, device="cpu")
    elif "ppo" in name:
        model = PPO.load(path, device="cpu")
    else:
        raise ValueError(
            f"policy: cannot tell PPO from SAC for {path!r}; write ppo:PATH or sac:PATH"
        )
    stats = _normalizer_path(path)
    normalizer = None
    if stats is not None:
        with open(stats, "rb") as f:
            normalizer = pickle.load(f)
        normalizer.training = False
    return Trained(model, normalizer, _record(path))


def _record_paths(path: str) -> list[str]:
    """Where the training run's record of the model at ``path`` may be: ``<stem>.json`` beside a
    final model, ``../<prefix>.json`` for SB3's checkpoint
    ``checkpoints/<prefix>_<N>_steps.zip``."""
    if not path.endswith(".zip"):
        return []
    stem = path[: -len(".zip")]
    out = [stem + ".json"]
    checkpoint = re.fullmatch(r"(.*)_(\d+)_steps", stem)
    if checkpoint:
        prefix = os.path.basename(checkpoint[1])
        out.append(os.path.join(os.path.dirname(os.path.dirname(path)), prefix + ".json"))
    return out


def _record(path: str) -> dict | None:
    """The training run's record of the model at ``path``, if there is one."""
    for record in _record_paths(path):
        if os.path.isfile(record):
            with open(record) as f:
                return json.load(f)
    return None


def _normalizer_path(path: str) -> str | None:
    """The observation statistics saved with the model at ``path``: ``<stem>_vecnormalize.pkl``
    beside a final model (``aosoar_baselines.train``), ``<prefix>_vecnormalize_<N>_steps.pkl``
    beside SB3's checkpoint ``<prefix>_<N>_steps.zip``; None for a model trained without them. Where
    the training run's record (``<stem>.json`` beside a final model, ``../<prefix>.json`` for a
    checkpoint under ``checkpoints/``) says it normalised, missing statistics raise: without them
    the policy would be fed raw observations and act on them silently. A model without its
    record and without statistics beside it loads as trained on raw observations."""
    if not path.endswith(".zip"):
        return None
    stem = path[: -len(".zip")]
    candidates = [(stem + "_vecnormalize.pkl", stem + ".json")]
    checkpoint = re.fullmatch(r"(.*)_(\d+)_steps", stem)
    if checkpoint:
        prefix = checkpoint[1]
        record = os.path.join(
            os.path.dirname(os.path.dirname(path)), os.path.basename(prefix) + ".json"
        )
        candidates.append((f"{prefix}_vecnormalize_{checkpoint[2]}_steps.pkl", record))
    for stats, _ in candidates:
        if os.path.isfile(stats):
            return stats
    for stats, record in candidates:
        if os.path.isfile(record):
            with open(record) as f:
                if json.load(f).get("vecnormalize"):
                    raise ValueError(
                        f"policy: {path!r} was trained on normalised observations ({record}), "
                        f"but their statistics {stats!r} are missing"
                    )
    return None


def _observation_prefix(trained, env_space) -> int | None:
    """The length of the trained observation if it is the first entries of the env's (entries
    are appended at the end, never moved: a model trained on an older 21-entry observation reads
    today's first 21), its bounds holding the env's there (a model trained before the space had
    finite bounds saw unbounded ones) but for ``time_left_s``, whose bound is the task's horizon
    (:func:`_check_model_fits` clips it), else None."""
    from gymnasium import spaces

    if not (isinstance(trained, spaces.Box) and isinstance(env_space, spaces.Box)):
        return None
    if len(trained.shape) != 1 or len(env_space.shape) != 1 or trained.dtype != env_space.dtype:
        return None
    n = trained.shape[0]
    if n > env_space.shape[0]:
        return None
    high = env_space.high[:n].copy()
    if n > TIME_LEFT:
        high[TIME_LEFT] = min(high[TIME_LEFT], trained.high[TIME_LEFT])
    holds = np.all(trained.low <= env_space.low[:n]) and np.all(trained.high >= high)
    return n if holds else None


def _check_model_fits(policy: Trained, env, spec: str) -> Trained:
    """A trained model only runs in an env of the spaces it was trained in (as SB3's
    ``check_for_correct_spaces``): an absolute-action env would read its moves as places. Three
    changes of the env since a model was trained are bridged, so that it acts as it learned:
    an observation that has gained entries at its end (the model reads its first ones), a task
    with a longer horizon (the time left it sees is clipped to its own horizon), and a delta
    action's ``max_step_m`` (the record's, else :data:`TRAINED_MAX_STEP_M`) that the env
    has changed (its actions are rescaled to the same moves)."""
    if env is None:
        return policy
    obs_space, act_space = single_spaces(env)
    m = policy.model
    prefix = None
    if m.observation_space != obs_space:
        prefix = _observation_prefix(m.observation_space, obs_space)
    if (m.observation_space != obs_space and prefix is None) or m.action_space != act_space:
        raise ValueError(
            f"policy {spec!r} was trained with observations {m.observation_space} and actions "
            f"{m.action_space}; this env has {obs_space} and {act_space}"
        )
    # The whole observation, only with wider bounds: nothing to cut.
    policy.obs_len = None if prefix == obs_space.shape[0] else prefix
    # A longer horizon than the model's: it sees at most the time left it trained with (the
    # first part of a longer task looks like the start of its own).
    n = obs_space.shape[0] if prefix is None else prefix
    trained_time_max = float(m.observation_space.high[TIME_LEFT]) if n > TIME_LEFT else np.inf
    if trained_time_max < float(obs_space.high[TIME_LEFT]):
        policy.time_left_max_s = trained_time_max
    if env_setting(env, "action_mode") == "delta":
        trained_step = float((policy.record or {}).get("max_step_m", TRAINED_MAX_STEP_M))
        policy.action_scale = trained_step / float(env_setting(env, "max_step_m"))
    return policy


def kept_models() -> list[str]:
    """The names of the models kept in :data:`TRAINED` (``ppo_default``, ``sac_cfd_21``, ...)."""
    return sorted(f[:-4] for f in os.listdir(TRAINED) if f.endswith(".zip"))


def _is_kept(spec: str) -> bool:
    """``spec`` names a model kept in :data:`TRAINED`: ``<algo>_<task>`` with its ``.zip``."""
    return bool(re.fullmatch(r"(ppo|sac)_\w+", spec)) and os.path.isfile(
        os.path.join(TRAINED, f"{spec}.zip")
    )


@register(*ALGOS)
def _default_model(spec: str, env=None, *, seed: int = 0) -> Trained:
    # The kept model trained on the default task.
    path = os.path.join(TRAINED, f"{spec}_default.zip")
    return _check_model_fits(load_sb3(path, spec), env, spec)


@register(*(f"{algo}:*" for algo in ALGOS))
def _algo_and_path(spec: str, env=None, *, seed: int = 0) -> Trained:
    algo, path = spec.split(":", 1)
    return _check_model_fits(load_sb3(path, algo), env, spec)


@register("*.zip")
def _zip_file(spec: str, env=None, *, seed: int = 0) -> Trained:
    return _check_model_fits(load_sb3(spec), env, spec)


@register(match=_is_kept)
def _kept_model(spec: str, env=None, *, seed: int = 0) -> Trained:
    path = os.path.join(TRAINED, f"{spec}.zip")
    return _check_model_fits(load_sb3(path, spec.split("_")[0]), env, spec)
