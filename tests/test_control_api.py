"""aosoar_env.control.wls_alloc and aosoar_env.physics.fly."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aosoar_env import control, physics

# Paparazzi test_alloc.c (reference file): 4 objectives x 6 inputs, answer from MATLAB lsqlin.
B = np.array(
    [
        [0, -0.015, 0.015, 0, -0.015, 0.015],
        [0.015, -0.01, -0.01, 0.015, -0.01, -0.01],
        [0.103, 0.103, 0.103, -0.103, -0.103, -0.103],
        [-0.0009] * 6,
    ]
)
U_C = np.array([4614, 4210, 4210, 4614, 4210, 4210], dtype=float)
V = np.array([240, -240.5658, 600, 1.8532])
WV = np.array([100, 100, 1, 10], dtype=float)
LSQLIN = np.array([-4614, 426.064612091305, 5390, -4614, -4210, 5390])


def test_published_case_in_the_large_gamma_limit():
    u, info = control.wls_alloc(B, V, -U_C, 9600 - U_C, Wv=WV, u_pref=-U_C, gamma=1e10)
    assert info["converged"]
    # The reference answer is the gamma -> inf limit: a bounded solve matches it to ~1e-7 there.
    np.testing.assert_allclose(u, LSQLIN, rtol=1e-6, atol=1e-6)
    assert info["saturation"] == ["lower", "free", "upper", "lower", "lower", "upper"]


def _projected_gradient(G, v, lo, hi, wv, wu, up, gamma, iters=20000):
    """An independent, slow solver: projected gradient on the stacked least squares."""
    A = np.vstack([np.sqrt(gamma) * wv[:, None] * G, np.diag(wu)])
    b = np.concatenate([np.sqrt(gamma) * wv * v, wu * up])
    step = 1.0 / np.linalg.norm(A, 2) ** 2
    u = np.clip(np.zeros_like(lo), lo, hi)
    for _ in range(iters):
        u = np.clip(u - step * A.T @ (A @ u - b), lo, hi)
    return u, float(np.sum((A @ u - b) ** 2))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n_v=st.integers(1, 4), n_u=st.integers(1, 4))
def test_matches_an_independent_solver(seed, n_v, n_u):
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(n_v, n_u))
    v = rng.normal(size=n_v) * 2
    lo = -rng.uniform(0.1, 1.0, n_u)
    hi = rng.uniform(0.1, 1.0, n_u)
    wv, wu = rng.uniform(0.5, 2.0, n_v), rng.uniform(0.5, 2.0, n_u)
    up = rng.uniform(lo, hi)
    gamma = 10.0  # moderate: the gradient solver converges in its iteration budget
    u, info = control.wls_alloc(G, v, lo, hi, Wv=wv, Wu=wu, u_pref=up, gamma=gamma)
    _, j_ref = _projected_gradient(G, v, lo, hi, wv, wu, up, gamma)
    assert info["converged"]
    # The active-set answer is exact: its cost, computed here from u, can only be lower than the
    # iterative one's, and the iterative one is within its own convergence error (1e-9
    # relative) of the optimum; the cost the solver reports is that one.
    j = float(gamma * np.sum((wv * (G @ u - v)) ** 2) + np.sum((wu * (u - up)) ** 2))
    assert j <= j_ref * (1 + 1e-9) + 1e-12
    assert info["cost"] == pytest.approx(j, rel=1e-9, abs=1e-12)
    assert np.all(u >= lo) and np.all(u <= hi)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"u_min": [1.0, 0.0], "u_max": [0.0, 1.0]}, "u_min"),
        ({"v": [np.nan, 0.0]}, "v"),
        ({"Wu": [1.0, -1.0]}, "wu"),
        ({"G": np.ones((2, 3))}, "u_min"),
        ({"max_iter": 2.5}, "max_iter: 2.5 is not a whole number"),
        ({"max_iter": -1}, "max_iter"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"G": np.eye(2), "v": [0.0, 0.0], "u_min": [-1.0, -1.0], "u_max": [1.0, 1.0]}
    args.update(kwargs)
    G, v, lo, hi = args.pop("G"), args.pop("v"), args.pop("u_min"), args.pop("u_max")
    with pytest.raises(ValueError, match=match):
        control.wls_alloc(G, v, lo, hi, **args)


def test_fly_holds_position_in_the_bare_jet_on_38_percent_throttle():
    # Required: no ramp (slope 0, the plate flat at lip height), jet 8.5 m/s, a setpoint in the
    # jet core: within +-5 cm after settling, with 38 +- 4 % throttle.
    sp = [-1.5, 0.0, 1.4]
    log = physics.fly(sp, 20.0, jet_speed_mps=8.5, slope_deg=0.0, seed=3, every=10)
    assert log["end"] is None
    settled = log["time"] > 10.0
    err = np.sqrt((log["x"] - sp[0]) ** 2 + (log["y"] - sp[1]) ** 2 + (log["z"] - sp[2]) ** 2)[
        settled
    ]
    assert err.max() < 0.05
    assert log["throttle_pct"][settled].mean() == pytest.approx(38.0, abs=4.0)


def test_fly_refuses_a_setpoint_outside_the_jet():
    # The error says where the setpoint is, not that no trim exists there.
    with pytest.raises(ValueError, match="z = 4.5 m at x = -1.5 m is outside the jet's core"):
        physics.fly([-1.5, 0.0, 4.5], 1.0, jet_speed_mps=8.5, slope_deg=0.0)
    with pytest.raises(ValueError, match="y = 2 m is outside the jet's core"):
        physics.fly([-1.5, 2.0, 1.4], 1.0, jet_speed_mps=8.5, slope_deg=0.0)
    with pytest.raises(ValueError, match="not finite"):
        physics.fly([np.nan, 0.0, 1.4], 1.0, jet_speed_mps=8.5, slope_deg=0.0)
    # Inside the jet but ahead of the geofence (-0.45 m): the aircraft would stop short of it.
    with pytest.raises(ValueError, match="x = -0.35 m is ahead of the controller's geofence"):
        physics.fly([-0.35, 0.0, 1.4], 1.0, jet_speed_mps=8.5, slope_deg=0.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"seed": -1}, "seed: -1 is outside"), ({"every": 0}, "every"), ({"every": 1.5}, "every")],
)
def test_fly_refuses_bad_counts(kwargs, match):
    with pytest.raises(ValueError, match=match):
        physics.fly([-1.5, 0.0, 1.4], 1.0, jet_speed_mps=8.5, slope_deg=0.0, **kwargs)
