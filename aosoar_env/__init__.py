"""AOSoar: autonomous orographic soaring of a micro air vehicle in a simulated wind tunnel.

The physics lives in Rust (``aosoar_env._core``); this package is its Python face.
See ``aosoar_env.physics`` for the plant's research API.

Frames and units: positions in the *tunnel frame* (origin at the nozzle exit plane, on the
jet's centre line, at the height of the nozzle's lower lip; x upstream into the wind, z up,
y to the left seen from an aircraft facing the wind), metres, seconds, m/s; angles in degrees
where a name ends in ``_deg``.
"""

import gymnasium as _gym

from . import control, physics, vector

__all__ = ["control", "physics", "vector"]

if "AOSoar-v0" not in _gym.registry:
    _gym.register(
        id="AOSoar-v0",
        entry_point="aosoar_env.env:AOSoarEnv",
        vector_entry_point="aosoar_env.vector:AOSoarVectorEnv",
    )
__version__ = "0.1.0"
