"""AOSoar: autonomous orographic soaring of a micro air vehicle in a simulated wind tunnel.

The physics lives in Rust (``aosoar_env._core``); this package is its Python face.
See ``aosoar_env.physics`` for the plant's research API, ``gymnasium.make("AOSoar-v0")`` for the
environment (registered in any process where the package is installed, no import needed).

Frames and units: positions in the *tunnel frame* (origin at the nozzle exit plane, on the
jet's centre line, at the height of the nozzle's lower lip; x upstream into the wind, z up,
y to the left seen from an aircraft facing the wind), metres, seconds, m/s; angles in degrees
where a name ends in ``_deg``.
"""

import importlib as _importlib

from . import _gym_plugin

_gym_plugin.install()

__all__ = ["control", "errors", "physics", "vector"]


def __getattr__(name: str):
    # The submodules load on first use: the start-up hook imports this package in every process.
    if name == "__version__":  # the crates' version (Cargo.toml), the one the wheel carries
        return _importlib.import_module(f"{__name__}._core").__version__
    if name in __all__:
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
