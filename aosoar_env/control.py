"""The autopilot's research reach: weighted-least-squares control allocation (paper, eq. 5).

``wls_alloc`` is the same Rust solver the INDI loops use (Haerkegard's active-set method, as in
QCAT ``wls_alloc``), exposed for research and tests.
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._args import whole_number

__all__ = ["wls_alloc"]


def _vec(a, name: str, n: int | None = None) -> np.ndarray:
    out = np.array(a, dtype=np.float64, order="C", ndmin=1)
    if out.ndim != 1 or (n is not None and out.shape[0] != n):
        raise ValueError(f"{name}: expected a vector of length {n}, got shape {out.shape}")
    return out


def wls_alloc(
    G,
    v,
    u_min,
    u_max,
    *,
    Wv=None,  # noqa: N803 - the paper's names
    Wu=None,  # noqa: N803
    u_pref=None,
    gamma: float = 1e6,
    u_init=None,
    max_iter: int = 100,
) -> tuple[np.ndarray, dict]:
    """Minimise ``||Wu (u - u_pref)||^2 + gamma ||Wv (G u - v)||^2`` s.t. ``u_min <= u <= u_max``
    (weighted-least-squares control allocation, Haerkegard's active-set method).

    Args:
        G: The control effectiveness, ``(n_v, n_u)`` (at most 8 x 8).
        v: The wanted pseudo-control, ``(n_v,)``.
        u_min, u_max: The inputs' bounds, ``(n_u,)``.
        Wv, Wu: The diagonals of the weighting matrices (None: ones).
        u_pref: The preferred inputs (None: zeros).
        gamma: The weight of the pseudo-control error against the inputs' (> 0).
        u_init: A warm start of the active set (None: the box's midpoint).
        max_iter: The most active-set iterations.

    Returns:
        ``(u, info)``: the inputs, and ``{"iterations", "converged", "cost", "saturation"}``,
        saturation per input one of ``"free"``, ``"lower"``, ``"upper"``.

    Raises:
        ValueError: Bad input (shapes, NaN, ``u_min > u_max``, non-positive weights or gamma).
    """
    g = np.array(G, dtype=np.float64, order="C", ndmin=2)
    if g.ndim != 2:
        raise ValueError(f"G: expected a 2-D matrix, got shape {g.shape}")
    n_v, n_u = g.shape
    args = [
        g,
        _vec(v, "v", n_v),
        _vec(u_min, "u_min", n_u),
        _vec(u_max, "u_max", n_u),
        None if Wv is None else _vec(Wv, "Wv", n_v),
        None if Wu is None else _vec(Wu, "Wu", n_u),
        None if u_pref is None else _vec(u_pref, "u_pref", n_u),
        float(gamma),
        None if u_init is None else _vec(u_init, "u_init", n_u),
        whole_number(max_iter, "max_iter", 0, 2**32 - 1),
    ]
    return _core.wls_alloc(*args)
