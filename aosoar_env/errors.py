"""The exceptions AOSoar raises. Every one is a ``ValueError`` (code that catches ``ValueError``
keeps working); the class says what went wrong, the message says where.

* :class:`AOSoarError`: the base class, and what a bad argument raises.
* :class:`ConfigError`: a configuration value that cannot be used. Attributes: ``file`` (the file
  it was read from, or None), ``key`` (the dotted key, ``"aircraft.mass_kg"``; ``"options.x"`` for
  a reset's option), ``allowed`` (a ``(min, max)`` range, a list of names, or None).
* :class:`FieldError`: a wind field (gridded CSV) that cannot be used (a :class:`ConfigError`;
  ``file`` names the field, ``key`` its line).
* :class:`SetpointError`: a setpoint, start or action the flight refuses (outside the jet's core,
  ahead of the controller's geofence, in a solid, not finite).
* :class:`StateError`: a call the env's state does not allow (a step before the first reset or
  after the episode ended), or a saved state (``set_state``) that does not restore into this env.
"""

from ._core import AOSoarError, ConfigError, FieldError, SetpointError, StateError

__all__ = ["AOSoarError", "ConfigError", "FieldError", "SetpointError", "StateError"]
