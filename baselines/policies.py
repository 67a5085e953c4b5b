"""Every policy the harness runs, behind one factory: ``make_policy(spec, env, seed=...)``.

``spec`` is one of

* ``"hold"``: hold the start (the standby position): action 0 (delta mode);
* ``"random"``: uniform random actions from the env's action space, seeded (these two are the
  env's own, :mod:`aosoar_env.policy`);
* ``"aosearch"``: the paper's search (:mod:`aosoar_baselines.aosearch`; the variant
  ``configs/aosearch.toml``'s ``variant`` selects, the paper's Algorithm 1 unless changed);
* ``"aosearch_ref"``: the reference implementation's later variant of it (its ``[reference]``);
* ``"ppo"`` / ``"sac"``: the trained policy kept in ``baselines/trained/<name>_default.zip``
  (trained on the 23-entry observation; a model trained on an older, shorter observation reads
  its first entries, and one trained with other delta steps has its actions rescaled to the moves
  it learned); ``"<algo>_<task>"`` (e.g. ``"sac_cfd_21"``): the one kept there trained on another
  task;
* a path to a stable-baselines3 ``.zip`` (PPO or SAC), optionally as ``ppo:PATH`` / ``sac:PATH``:
  a final model or a training checkpoint (``checkpoints/<name>_<N>_steps.zip``), each with the
  observation statistics saved beside it (loaded with it; refused if they are missing while the
  training run's record says it normalised).

Each returns an object with stable-baselines3's ``predict(obs, state=None, episode_start=None,
deterministic=True) -> (action, state)`` (:class:`aosoar_env.policy.Policy`). Each family's
factories live in its own module and are registered there by name or pattern
(:mod:`aosoar_baselines.registry`): the AOSearch policies in :mod:`aosoar_baselines.aosearch`,
the stable-baselines3 models in :mod:`aosoar_baselines.sb3_models`; :func:`make_policy`
dispatches through that registry, and :data:`NAMES` are its names. The package's entry points
(``baselines/pyproject.toml``, group ``aosoar_env.policies``) register this factory for every
name and pattern but the env's own two, so that ``aosoar fly --policy`` finds them.
"""

from __future__ import annotations

import os

from . import registry

# The families register their policies as they are imported (the order of these imports is the
# order their patterns are tried in); their names are importable from here too.
from .aosearch import AOSEARCH_VARIANTS, AOSearch, AOSearchConfig  # noqa: F401
from .sb3_models import (  # noqa: F401
    TIME_LEFT,
    TRAINED,
    TRAINED_MAX_STEP_M,
    Trained,
    _check_model_fits,
    kept_models,
    load_sb3,
)

# The policies by name: the env's hold and random, then this package's.
NAMES = registry.names()


def make_policy(spec: str | os.PathLike, env=None, *, seed: int = 0):
    """The policy named by ``spec`` (see the module's doc) for ``env``.

    Args:
        spec: a policy's name, a kept model's name or a path to a stable-baselines3 ``.zip``
            (optionally as ``ppo:PATH`` / ``sac:PATH``).
        env: a single env or a vector env of AOSoar-v0, delta actions unless the policy is a
            trained absolute-action model; None for a policy that needs none (all but
            ``random``; a trained model is then not fitted to an env).
        seed: the policy's random choices (``random``'s actions, AOSearch's directions).

    Returns:
        A :class:`aosoar_env.policy.Policy`.

    Raises:
        ValueError: ``spec`` names no policy; a model's file or the statistics it was trained
            with are missing, or its algorithm cannot be told; the policy does not fit ``env``
            (delta actions, a model's spaces).
    """
    spec = os.fspath(spec)
    factory = registry.find(spec)
    if factory is None:
        raise ValueError(
            f"policy: {spec!r} is not one of {', '.join(NAMES)}, a kept model"
            f" ({', '.join(kept_models())}) or a .zip file"
        )
    return factory(spec, env, seed=seed)
