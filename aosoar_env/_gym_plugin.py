"""``AOSoar-v0`` in Gymnasium's registry in every process where the package is installed,
without ``import aosoar_env``.

Gymnasium 1.x loads no plugins, so the wheel installs ``aosoar_env_gymnasium.pth``, which Python
runs at start-up: it imports this light module (the standard library only), which registers the
env as soon as Gymnasium's registry is imported, or at once if it already is. Gymnasium versions
that read the ``gymnasium.envs`` entry points call :func:`register` through them.
"""

from __future__ import annotations

import importlib.machinery
import sys

ENV_ID = "AOSoar-v0"
_REGISTRY = "gymnasium.envs.registration"


def register() -> None:
    """Put ``AOSoar-v0`` (single env and native vector env) into Gymnasium's registry, once."""
    from gymnasium.envs.registration import register as gym_register
    from gymnasium.envs.registration import registry

    if ENV_ID not in registry:
        gym_register(
            id=ENV_ID,
            entry_point="aosoar_env.env:AOSoarEnv",
            vector_entry_point="aosoar_env.vector:AOSoarVectorEnv",
            # The env truncates itself at its task's horizon (and its spec says after how many
            # decisions: AOSoarEnv.spec): no TimeLimit on top.
            max_episode_steps=None,
        )


# The finder and the loader are duck-typed, not subclasses of importlib.abc's: that module would
# cost ~25 ms at every interpreter start-up (it imports typing and importlib.resources).
class _AfterRegistryLoader:
    """Gymnasium's own loader of its registry module, then :func:`register`."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._loader.exec_module(module)
        register()


class _RegistryHook:
    def find_spec(self, name, path, target=None):
        if name != _REGISTRY:
            return None
        sys.meta_path.remove(self)  # once, and not to find itself below
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is not None and spec.loader is not None:
            spec.loader = _AfterRegistryLoader(spec.loader)
        return spec


def install() -> None:
    """Register now if Gymnasium's registry is loaded, else when it is."""
    if _REGISTRY in sys.modules:
        register()
    elif not any(isinstance(f, _RegistryHook) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegistryHook())
