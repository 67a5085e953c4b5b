"""The baselines' policy registry: which factory makes the policy a spec names.

A factory is ``factory(spec, env=None, *, seed=0) -> Policy`` (:class:`aosoar_env.policy.Policy`,
stable-baselines3's ``predict``), as the env's entry-point group ``aosoar_env.policies`` calls
one. Each policy family registers its factories in its own module with :func:`register`, under
names (``"aosearch"``) or ``fnmatch`` patterns over specs (``"ppo:*"``, ``"*.zip"``)::

    @register("my_policy")
    def _my_policy(spec, env=None, *, seed=0):
        return MyPolicy(seed)

:func:`aosoar_baselines.policies.make_policy` dispatches through :func:`find`. The env's own
``hold`` and ``random`` are registered here, first.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Callable

from aosoar_env.policy import BUILT_IN, PolicyFactory

# Names and patterns, in the order they were registered.
_BY_NAME: dict[str, PolicyFactory] = {}
# Factories for specs no name or pattern covers (a kept model, found by its file).
_MATCHERS: list[tuple[Callable[[str], bool], PolicyFactory]] = []


def _is_pattern(name: str) -> bool:
    return any(c in name for c in "*?[")


def register(
    *names: str, match: Callable[[str], bool] | None = None
) -> Callable[[PolicyFactory], PolicyFactory]:
    """Register the decorated factory for each of ``names`` (a policy name or an ``fnmatch``
    pattern over specs) and, with ``match``, for every spec ``match(spec)`` is true of.

    A name or pattern registered here must also be an entry point of the group
    ``aosoar_env.policies`` in ``baselines/pyproject.toml`` for the ``aosoar`` command line to
    find it (a test checks that the two agree); a ``match`` is this package's own.

    Args:
        *names: the policy names and patterns the factory makes.
        match: a test of the specs no name or pattern covers that it makes too.

    Returns:
        The decorator (it returns the factory unchanged).

    Raises:
        ValueError: one of ``names`` is registered already, for another factory.
    """

    def decorator(factory: PolicyFactory) -> PolicyFactory:
        for name in names:
            known = _BY_NAME.get(name)
            if known is not None and _identity(known) != _identity(factory):
                raise ValueError(f"policy {name!r} is registered twice ({known} and {factory})")
            _BY_NAME[name] = factory
        if match is not None:
            _MATCHERS.append((match, factory))
        return factory

    return decorator


def _identity(factory: PolicyFactory) -> tuple[str, str]:
    # The same function again (its module reloaded) is no second registration.
    return getattr(factory, "__module__", ""), getattr(factory, "__qualname__", repr(factory))


def names() -> tuple[str, ...]:
    """The registered policy names: the env's built-ins, then the others in alphabetical order
    (as :func:`aosoar_env.policy.available` lists the installed ones)."""
    own = sorted(n for n in _BY_NAME if not _is_pattern(n) and n not in BUILT_IN)
    return (*BUILT_IN, *own)


def patterns() -> tuple[str, ...]:
    """The registered ``fnmatch`` patterns, in the order they were registered (the order
    :func:`find` tries them in)."""
    return tuple(n for n in _BY_NAME if _is_pattern(n))


def find(spec: str) -> PolicyFactory | None:
    """The factory for ``spec``: the one registered under that name, else the first whose
    pattern ``spec`` matches, else the first whose ``match`` is true of it.

    Args:
        spec: a policy spec (a name, a path, ``ppo:PATH``).

    Returns:
        The factory, or None if no registered one makes ``spec``.
    """
    if spec in _BY_NAME and not _is_pattern(spec):
        return _BY_NAME[spec]
    for pattern in patterns():
        if fnmatch.fnmatchcase(spec, pattern):
            return _BY_NAME[pattern]
    for match, factory in _MATCHERS:
        if match(spec):
            return factory
    return None


for _name, _factory in BUILT_IN.items():  # the env's own: hold, random
    register(_name)(_factory)
