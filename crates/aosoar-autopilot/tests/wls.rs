//! WLS control allocation against an independent reference solver, the published Paparazzi test
//! case, KKT conditions, warm starts, the iteration cap, saturation flags and input errors.
//!
//! # The reference solver
//!
//! Exhaustive and in double-double arithmetic (~106-bit significand, unit roundoff ~1.2e-32),
//! sharing no code with the solver under test: for every one of the `3^n_u` assignments of the
//! inputs to {free, at lower bound, at upper bound} it solves the free inputs' normal equations
//! `H_FF x = h_F - H_FB u_B`, `H = gamma G^T Wv^2 G + Wu^2`, `h = gamma G^T Wv^2 v + Wu^2 u_p`,
//! built from the exact `gamma` (not its rounded square root), by Gaussian elimination with partial
//! pivoting; clips `x` into the box and keeps the feasible point of lowest cost `J` (evaluated in
//! double-double). The true optimum's active set gives the true optimum (up to double-double
//! rounding), every other candidate is feasible, so the minimum is the optimum. Squaring the
//! condition number costs nothing here: `kappa(A)^2 <= 1e21` in these tests, so the reference's
//! relative error is below ~1e-11 in `u` and far below what is checked in the cost.
//!
//! # Tolerances (derived, not fitted)
//!
//! Notation: `A`, `b` the stacked problem (`J(u) = ||A u - b||^2`), `m = n_v + n_u` rows,
//! `n = n_u` columns, `eps = f64::EPSILON`, `s(u) = ||A||_F ||u|| + ||b||`.
//!
//! * Backward error. Householder QR solves a least-squares problem exactly for data perturbed by
//!   `||dA|| <= c m n eps ||A||`, `||db|| <= c m n eps ||b||` (Higham, *Accuracy and Stability*,
//!   Thm 20.3, constant `c` small); we take `ebw = 10 m n eps`.
//! * Cost. If `û` is the exact optimum of the perturbed problem, then for any feasible `u`,
//!   `| ||(A+dA)u-(b+db)|| - ||Au-b|| | <= ebw s(u)`, and hence
//!   `sqrt(J(û)) - sqrt(J*) <= ebw (s(û) + s(u*))` — the condition number of the optimal residual
//!   norm with respect to the data is `s / sqrt(J*)`; that is the cost tolerance (relative:
//!   `ebw (s(û)+s(u*)) / sqrt(J*)`). `J(û) >= J*` must hold outright (û is feasible, J* optimal).
//! * Inputs. `J` is a quadratic with Hessian `2 A^T A >= 2 Wu^2`, and at the optimum the gradient
//!   is non-negative along any feasible direction, so for feasible `û`,
//!   `||Wu (û - u*)||^2 <= ||A (û - u*)||^2 <= J(û) - J*`: the input tolerance follows from the cost
//!   tolerance, `||Wu (û - u*)|| <= sqrt(d (2 sqrt(J*) + d))`, `d = ebw (s(û)+s(u*))`. When the
//!   active sets agree we also check the (normwise, first-order) least-squares perturbation bound
//!   of the free inputs, `||du_F|| <= ebw kappa (2||u_F|| + ||b_F||/||A_F||) + ebw kappa (kappa+1)
//!   ||r|| / ||A_F||`, with `kappa <= ||A_F||_F / min(wu_F)` (exact upper bound, since
//!   `sigma_min(A_F) >= min wu_F`), taking whichever bound is smaller.
//! * KKT. The gradient `g = 2 A^T (A û - b)` (double-double). Its rounding noise from the
//!   backward error is `2 ||A_i|| ebw (s(û) + kappa ||r||)`: free inputs need `|g_i|` below it,
//!   inputs at their lower (upper) bound need `g_i` above (below) minus (plus) it.

// Index loops over several arrays read best in this numerical code.
#![allow(clippy::needless_range_loop)]

use aosoar_autopilot::allocation::{
    MAX_INPUTS, MAX_OBJECTIVES, Saturation, WlsError, WlsProblem, WlsSettings, WlsSolution,
    wls_alloc,
};
use proptest::prelude::*;
use std::ops::{Add, Mul, Neg, Sub};

// ---------------------------------------------------------------------------------------------
// Double-double arithmetic (Dekker / Knuth error-free transformations; fma for the product).

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    fn f64(self) -> f64 {
        self.hi + self.lo
    }
    fn abs(self) -> Dd {
        if self.hi < 0.0 { -self } else { self }
    }
    fn lt(self, o: Dd) -> bool {
        self.hi < o.hi || (self.hi == o.hi && self.lo < o.lo)
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self - o * Dd::new(q1);
        let q2 = r.hi / o.hi;
        let r = r - o * Dd::new(q2);
        let q3 = r.hi / o.hi;
        let (h, l) = fast_two_sum(q1, q2);
        Dd { hi: h, lo: l } + Dd::new(q3)
    }
    fn sq(self) -> Dd {
        self * self
    }
}

impl Add for Dd {
    type Output = Dd;
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = fast_two_sum(s, e + t);
        let (hi, lo) = fast_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    fn sub(self, o: Dd) -> Dd {
        self + (-o)
    }
}

impl Mul for Dd {
    type Output = Dd;
    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        let (hi, lo) = fast_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi));
        Dd { hi, lo }
    }
}

#[test]
fn double_double_is_accurate() {
    // (1 + 2^-30)^2 - 1 = 2^-29 + 2^-60; f64 loses the 2^-60.
    let x = Dd::new(1.0 + 2f64.powi(-30));
    let y = x * x - Dd::new(1.0);
    assert_eq!(y.f64(), 2f64.powi(-29) + 2f64.powi(-60));
    assert_eq!(x.hi * x.hi - 1.0, 2f64.powi(-29));
    let third = Dd::new(1.0).div(Dd::new(3.0));
    let back = third * Dd::new(3.0) - Dd::new(1.0);
    assert!(back.f64().abs() < 1e-31);
}

// ---------------------------------------------------------------------------------------------
// Owned problem data and the reference solver.

#[derive(Clone, Debug)]
struct Case {
    n_v: usize,
    n_u: usize,
    g: Vec<f64>,
    v: Vec<f64>,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    wv: Vec<f64>,
    wu: Vec<f64>,
    u_pref: Vec<f64>,
    gamma: f64,
}

impl Case {
    fn problem<'a>(&'a self, u_init: Option<&'a [f64]>) -> WlsProblem<'a> {
        WlsProblem {
            g: &self.g,
            n_v: self.n_v,
            n_u: self.n_u,
            v: &self.v,
            u_min: &self.u_min,
            u_max: &self.u_max,
            wv: &self.wv,
            wu: &self.wu,
            u_pref: &self.u_pref,
            u_init,
        }
    }

    fn solve(&self, u_init: Option<&[f64]>, max_iter: usize) -> Result<WlsSolution, WlsError> {
        wls_alloc(
            &self.problem(u_init),
            &WlsSettings {
                gamma: self.gamma,
                max_iter,
            },
        )
    }

    /// `G u - v` in double-double.
    fn objective_error(&self, u: &[Dd]) -> Vec<Dd> {
        (0..self.n_v)
            .map(|j| {
                let mut acc = -Dd::new(self.v[j]);
                for i in 0..self.n_u {
                    acc = acc + Dd::new(self.g[j * self.n_u + i]) * u[i];
                }
                acc
            })
            .collect()
    }

    /// `J(u)` in double-double, with the exact `gamma`.
    fn cost(&self, u: &[Dd]) -> Dd {
        let mut wu_part = Dd::ZERO;
        for i in 0..self.n_u {
            wu_part = wu_part + (Dd::new(self.wu[i]) * (u[i] - Dd::new(self.u_pref[i]))).sq();
        }
        let mut wv_part = Dd::ZERO;
        for (j, e) in self.objective_error(u).into_iter().enumerate() {
            wv_part = wv_part + (Dd::new(self.wv[j]) * e).sq();
        }
        wu_part + Dd::new(self.gamma) * wv_part
    }

    /// `grad J(u) = 2 (gamma G^T Wv^2 (G u - v) + Wu^2 (u - u_p))` in double-double.
    fn gradient(&self, u: &[Dd]) -> Vec<Dd> {
        let e = self.objective_error(u);
        (0..self.n_u)
            .map(|i| {
                let mut acc = Dd::ZERO;
                for (j, ej) in e.iter().enumerate() {
                    acc = acc + Dd::new(self.g[j * self.n_u + i]) * Dd::new(self.wv[j]).sq() * *ej;
                }
                let wu = Dd::new(self.wu[i]).sq() * (u[i] - Dd::new(self.u_pref[i]));
                (Dd::new(self.gamma) * acc + wu) * Dd::new(2.0)
            })
            .collect()
    }

    /// Norms of the stacked problem in f64: column norms of `A`, `||A||_F`, `||b||`.
    fn norms(&self) -> (Vec<f64>, f64, f64) {
        let sg = self.gamma.sqrt();
        let col: Vec<f64> = (0..self.n_u)
            .map(|i| {
                let mut c2 = self.wu[i] * self.wu[i];
                for j in 0..self.n_v {
                    c2 += (sg * self.wv[j] * self.g[j * self.n_u + i]).powi(2);
                }
                c2.sqrt()
            })
            .collect();
        let fro = col.iter().map(|c| c * c).sum::<f64>().sqrt();
        let mut b2 = 0.0;
        for j in 0..self.n_v {
            b2 += (sg * self.wv[j] * self.v[j]).powi(2);
        }
        for i in 0..self.n_u {
            b2 += (self.wu[i] * self.u_pref[i]).powi(2);
        }
        (col, fro, b2.sqrt())
    }
}

struct Reference {
    u: Vec<Dd>,
    cost: Dd,
    /// Where it lies: 0 inside the box, 1 at the lower bound, 2 at the upper bound.
    active: Vec<u8>,
}

/// Solve `M x = y` (`k x k`, row-major) by Gaussian elimination with partial pivoting.
fn gauss(mut m: Vec<Dd>, mut y: Vec<Dd>, k: usize) -> Vec<Dd> {
    for c in 0..k {
        let mut p = c;
        for r in c + 1..k {
            if m[p * k + c].abs().lt(m[r * k + c].abs()) {
                p = r;
            }
        }
        if p != c {
            for j in 0..k {
                m.swap(c * k + j, p * k + j);
            }
            y.swap(c, p);
        }
        let piv = m[c * k + c];
        for r in c + 1..k {
            let f = m[r * k + c].div(piv);
            for j in c..k {
                m[r * k + j] = m[r * k + j] - f * m[c * k + j];
            }
            y[r] = y[r] - f * y[c];
        }
    }
    let mut x = vec![Dd::ZERO; k];
    for c in (0..k).rev() {
        let mut acc = y[c];
        for j in c + 1..k {
            acc = acc - m[c * k + j] * x[j];
        }
        x[c] = acc.div(m[c * k + c]);
    }
    x
}

fn reference(case: &Case) -> Reference {
    let (n_v, n_u) = (case.n_v, case.n_u);
    assert!(n_u <= 7, "enumeration is for small problems");
    let gamma = Dd::new(case.gamma);
    let mut h = vec![Dd::ZERO; n_u * n_u];
    let mut rhs = vec![Dd::ZERO; n_u];
    for i in 0..n_u {
        for k in 0..n_u {
            let mut acc = Dd::ZERO;
            for j in 0..n_v {
                acc = acc
                    + Dd::new(case.wv[j]).sq()
                        * Dd::new(case.g[j * n_u + i])
                        * Dd::new(case.g[j * n_u + k]);
            }
            h[i * n_u + k] = gamma * acc;
        }
        h[i * n_u + i] = h[i * n_u + i] + Dd::new(case.wu[i]).sq();
        let mut acc = Dd::ZERO;
        for j in 0..n_v {
            acc =
                acc + Dd::new(case.wv[j]).sq() * Dd::new(case.g[j * n_u + i]) * Dd::new(case.v[j]);
        }
        rhs[i] = gamma * acc + Dd::new(case.wu[i]).sq() * Dd::new(case.u_pref[i]);
    }

    let mut best: Option<Reference> = None;
    let total = 3usize.pow(n_u as u32);
    for code in 0..total {
        let mut active = vec![0u8; n_u];
        let mut c = code;
        for a in active.iter_mut() {
            *a = (c % 3) as u8;
            c /= 3;
        }
        let mut u = vec![Dd::ZERO; n_u];
        let free: Vec<usize> = (0..n_u).filter(|&i| active[i] == 0).collect();
        for i in 0..n_u {
            match active[i] {
                1 => u[i] = Dd::new(case.u_min[i]),
                2 => u[i] = Dd::new(case.u_max[i]),
                _ => {}
            }
        }
        if !free.is_empty() {
            let k = free.len();
            let mut m = vec![Dd::ZERO; k * k];
            let mut y = vec![Dd::ZERO; k];
            for (a, &i) in free.iter().enumerate() {
                for (bb, &l) in free.iter().enumerate() {
                    m[a * k + bb] = h[i * n_u + l];
                }
                let mut acc = rhs[i];
                for l in 0..n_u {
                    if active[l] != 0 {
                        acc = acc - h[i * n_u + l] * u[l];
                    }
                }
                y[a] = acc;
            }
            let x = gauss(m, y, k);
            for (a, &i) in free.iter().enumerate() {
                let lo = Dd::new(case.u_min[i]);
                let hi = Dd::new(case.u_max[i]);
                u[i] = if x[a].lt(lo) {
                    lo
                } else if hi.lt(x[a]) {
                    hi
                } else {
                    x[a]
                };
            }
        }
        let cost = case.cost(&u);
        if best.as_ref().is_none_or(|b| cost.lt(b.cost)) {
            best = Some(Reference { u, cost, active });
        }
    }
    // Label by where the optimum lies (a "free" candidate clipped onto a bound can tie).
    let mut best = best.unwrap();
    for i in 0..n_u {
        let x = best.u[i].f64();
        best.active[i] = if x <= case.u_min[i] {
            1
        } else if x >= case.u_max[i] {
            2
        } else {
            0
        };
    }
    best
}

// ---------------------------------------------------------------------------------------------
// Checks.

#[derive(Default, Debug)]
struct Stats {
    cases: usize,
    max_rel_cost: f64,
    max_cost_ratio: f64,
    max_rel_u: f64,
    /// Same, over the cases whose free subproblem is well conditioned (LS bound < 1e-8 ||u_F||).
    max_rel_u_well_conditioned: f64,
    max_u_ratio: f64,
    max_kkt_ratio: f64,
    active_set_mismatch: usize,
    max_iterations: usize,
    total_iterations: usize,
}

fn dd_vec(u: &[f64]) -> Vec<Dd> {
    u.iter().map(|&x| Dd::new(x)).collect()
}

fn check_saturation(case: &Case, sol: &WlsSolution) {
    for i in 0..case.n_u {
        let (u, lo, hi) = (sol.u()[i], case.u_min[i], case.u_max[i]);
        assert!(lo <= u && u <= hi, "u[{i}] = {u} outside [{lo}, {hi}]");
        match sol.saturation()[i] {
            Saturation::Free => assert!(lo < u && u < hi, "free u[{i}] = {u} at a bound"),
            Saturation::Lower => assert_eq!(u, lo),
            Saturation::Upper => assert_eq!(u, hi),
        }
    }
}

/// KKT conditions at `û` with the gradient in double-double; returns the largest violation as a
/// fraction of its tolerance `2 ||A_i|| ebw (s(û) + kappa ||r||)` (module docs), panics above 1.
fn check_kkt(case: &Case, sol: &WlsSolution) -> f64 {
    let n_u = case.n_u;
    let (col, fro, b_norm) = case.norms();
    let ebw = 10.0 * (case.n_v + n_u) as f64 * n_u as f64 * f64::EPSILON;
    let u_hat = dd_vec(sol.u());
    let s_hat = fro * sol.u().iter().map(|a| a * a).sum::<f64>().sqrt() + b_norm;
    let kappa = fro / case.wu.iter().cloned().fold(f64::INFINITY, f64::min);
    let r_norm = case.cost(&u_hat).f64().sqrt();
    let g = case.gradient(&u_hat);
    let mut worst = 0.0f64;
    for i in 0..n_u {
        let tol = 2.0 * col[i] * ebw * (s_hat + kappa * r_norm);
        let gi = g[i].f64();
        let (lo, hi, u) = (case.u_min[i], case.u_max[i], sol.u()[i]);
        let violation = if lo == hi {
            0.0
        } else if u == lo {
            (-gi).max(0.0)
        } else if u == hi {
            gi.max(0.0)
        } else {
            gi.abs()
        };
        assert!(
            violation <= tol,
            "KKT: input {i} gradient {gi:e} (u = {u}, [{lo}, {hi}]) violates by {violation:e} > {tol:e}: {case:?}"
        );
        worst = worst.max(violation / tol);
    }
    worst
}

/// Compare a converged solution with the reference; returns nothing, panics with context.
fn check_against_reference(case: &Case, sol: &WlsSolution, r: &Reference, stats: &mut Stats) {
    let (n_v, n_u) = (case.n_v, case.n_u);
    assert!(sol.converged, "not converged: {case:?} {sol:?}");
    assert!(sol.u().iter().all(|x| x.is_finite()));
    check_saturation(case, sol);
    let (col, fro, b_norm) = case.norms();
    let m = (n_v + n_u) as f64;
    let ebw = 10.0 * m * n_u as f64 * f64::EPSILON;
    let u_hat = dd_vec(sol.u());
    let j_hat = case.cost(&u_hat);
    let j_star = r.cost;
    let u_star: Vec<f64> = r.u.iter().map(|x| x.f64()).collect();
    let norm = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>().sqrt();
    let s_hat = fro * norm(sol.u()) + b_norm;
    let s_star = fro * norm(&u_star) + b_norm;

    // Cost: J(û) >= J* (to double-double rounding), sqrt(J(û)) - sqrt(J*) <= ebw (s(û) + s(u*)).
    let dj = (j_hat - j_star).f64();
    let j_star_f = j_star.f64();
    assert!(
        dj >= -1e-26 * (j_star_f + s_star * s_star),
        "reference not optimal? dJ = {dj:e}, J* = {j_star_f:e}: {case:?}"
    );
    let dj = dj.max(0.0);
    let d_sqrt = dj / (j_hat.f64().sqrt() + j_star_f.sqrt()).max(f64::MIN_POSITIVE);
    let d_tol = ebw * (s_hat + s_star);
    assert!(
        d_sqrt <= d_tol,
        "cost: sqrt(J) error {d_sqrt:e} > tolerance {d_tol:e} (J* = {j_star_f:e}): {case:?}\n{sol:?}\n{u_star:?}"
    );
    stats.max_cost_ratio = stats.max_cost_ratio.max(d_sqrt / d_tol);
    // Relative cost error, where J* is not itself at the rounding level of the data.
    if j_star_f > (1e-8 * s_star).powi(2) {
        stats.max_rel_cost = stats.max_rel_cost.max(dj / j_star_f);
    }

    // Inputs: ||Wu (û - u*)|| <= sqrt(d (2 sqrt(J*) + d)), or the LS perturbation bound.
    let du: Vec<f64> = (0..n_u).map(|i| (u_hat[i] - r.u[i]).f64()).collect();
    let wdu = norm(
        &du.iter()
            .zip(&case.wu)
            .map(|(d, w)| d * w)
            .collect::<Vec<_>>(),
    );
    let convexity_bound = (d_tol * (2.0 * j_star_f.sqrt() + d_tol)).sqrt();
    assert!(
        wdu <= convexity_bound,
        "u: ||Wu du|| = {wdu:e} > {convexity_bound:e}: {case:?}\n{sol:?}\n{u_star:?}"
    );
    let mut u_ratio = wdu / convexity_bound.max(f64::MIN_POSITIVE);
    let same_active = (0..n_u).all(|i| {
        let s = match sol.saturation()[i] {
            Saturation::Free => 0,
            Saturation::Lower => 1,
            Saturation::Upper => 2,
        };
        s == r.active[i] || case.u_min[i] == case.u_max[i]
    });
    // kappa bound of the free part.
    let free: Vec<usize> = (0..n_u).filter(|&i| r.active[i] == 0).collect();
    let r_norm = j_hat.f64().sqrt();
    if same_active && !free.is_empty() {
        let af = free.iter().map(|&i| col[i] * col[i]).sum::<f64>().sqrt();
        let kappa = af
            / free
                .iter()
                .map(|&i| case.wu[i])
                .fold(f64::INFINITY, f64::min);
        let uf = norm(&free.iter().map(|&i| u_star[i]).collect::<Vec<_>>());
        let duf = norm(&free.iter().map(|&i| du[i]).collect::<Vec<_>>());
        let ls_bound =
            ebw * kappa * (2.0 * uf + b_norm / af) + ebw * kappa * (kappa + 1.0) * r_norm / af;
        let wmin = free
            .iter()
            .map(|&i| case.wu[i])
            .fold(f64::INFINITY, f64::min);
        // Convexity bound restated for the unweighted free error.
        let bound = ls_bound.min(convexity_bound / wmin);
        assert!(
            duf <= bound,
            "u (free): ||du_F|| = {duf:e} > {bound:e}: {case:?}\n{sol:?}\n{u_star:?}"
        );
        u_ratio = u_ratio.max(duf / bound.max(f64::MIN_POSITIVE));
        if ls_bound < 1e-8 * uf {
            stats.max_rel_u_well_conditioned = stats.max_rel_u_well_conditioned.max(duf / uf);
        }
    } else if !same_active {
        stats.active_set_mismatch += 1;
    }
    stats.max_u_ratio = stats.max_u_ratio.max(u_ratio);
    let u_scale = u_star.iter().map(|x| x.abs()).fold(0.0, f64::max);
    if u_scale > 0.0 {
        let du_max = du.iter().map(|x| x.abs()).fold(0.0, f64::max);
        stats.max_rel_u = stats.max_rel_u.max(du_max / u_scale);
    }

    stats.max_kkt_ratio = stats.max_kkt_ratio.max(check_kkt(case, sol));
    stats.cases += 1;
    stats.max_iterations = stats.max_iterations.max(sol.iterations);
    stats.total_iterations += sol.iterations;
}

// ---------------------------------------------------------------------------------------------
// Random problems (seeded; SplitMix64).

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    fn log_range(&mut self, lo_exp: f64, hi_exp: f64) -> f64 {
        10f64.powf(self.range(lo_exp, hi_exp))
    }
    fn int(&mut self, a: usize, b: usize) -> usize {
        a + (self.next() % (b - a + 1) as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

const GAMMAS: [f64; 5] = [1e-2, 1.0, 1e2, 1e6, 1e10];

fn random_case(rng: &mut Rng, gamma: f64) -> Case {
    let n_v = rng.int(1, 6);
    let n_u = rng.int(1, 6);
    let g_scale = rng.log_range(-2.0, 1.0);
    let mut g: Vec<f64> = (0..n_v * n_u)
        .map(|_| g_scale * rng.range(-1.0, 1.0))
        .collect();
    // Singular or rank-deficient G in a quarter of the cases.
    if rng.chance(0.25) {
        match rng.int(0, 3) {
            0 => {
                let j = rng.int(0, n_v - 1);
                for i in 0..n_u {
                    g[j * n_u + i] = 0.0;
                }
            }
            1 => {
                let i = rng.int(0, n_u - 1);
                for j in 0..n_v {
                    g[j * n_u + i] = 0.0;
                }
            }
            2 if n_u > 1 => {
                let (a, b) = (rng.int(0, n_u - 1), rng.int(0, n_u - 1));
                let f = rng.range(-2.0, 2.0);
                for j in 0..n_v {
                    g[j * n_u + b] = f * g[j * n_u + a];
                }
            }
            _ => {
                let x: Vec<f64> = (0..n_v).map(|_| rng.range(-1.0, 1.0)).collect();
                let y: Vec<f64> = (0..n_u).map(|_| g_scale * rng.range(-1.0, 1.0)).collect();
                for j in 0..n_v {
                    for i in 0..n_u {
                        g[j * n_u + i] = x[j] * y[i];
                    }
                }
            }
        }
    }
    let u_scale = rng.log_range(-1.0, 3.0);
    let mut u_min = Vec::new();
    let mut u_max = Vec::new();
    for _ in 0..n_u {
        let c = u_scale * rng.range(-1.0, 1.0);
        if rng.chance(0.05) {
            u_min.push(c);
            u_max.push(c);
        } else {
            u_min.push(c - u_scale * rng.range(0.0, 1.5));
            u_max.push(c + u_scale * rng.range(0.0, 1.5));
        }
    }
    // v reachable by some u inside a box twice as wide (so saturation is common), plus noise.
    let target: Vec<f64> = (0..n_u)
        .map(|i| {
            let mid = 0.5 * (u_min[i] + u_max[i]);
            let half = 0.5 * (u_max[i] - u_min[i]) + 0.1 * u_scale;
            mid + 2.0 * half * rng.range(-1.0, 1.0)
        })
        .collect();
    let mut v: Vec<f64> = (0..n_v)
        .map(|j| {
            let gu: f64 = (0..n_u).map(|i| g[j * n_u + i] * target[i]).sum();
            gu + if rng.chance(0.5) {
                g_scale * u_scale * rng.range(-0.5, 0.5)
            } else {
                0.0
            }
        })
        .collect();
    let wv = (0..n_v).map(|_| rng.log_range(-1.0, 2.0)).collect();
    let wu = (0..n_u).map(|_| rng.log_range(-1.0, 1.0)).collect();
    let mut u_pref: Vec<f64> = (0..n_u)
        .map(|i| {
            if rng.chance(0.3) {
                0.0
            } else {
                let mid = 0.5 * (u_min[i] + u_max[i]);
                mid + (0.75 * (u_max[i] - u_min[i]) + 0.1 * u_scale) * rng.range(-1.0, 1.0)
            }
        })
        .collect();
    // Degenerate cases: a point with some inputs exactly at a bound that zeroes both cost terms,
    // so those inputs sit at their bounds with multipliers that are zero up to rounding.
    if rng.chance(0.15) {
        let point: Vec<f64> = (0..n_u)
            .map(|i| match rng.int(0, 2) {
                0 => u_min[i],
                1 => u_max[i],
                _ => rng.range(u_min[i], u_max[i]),
            })
            .collect();
        for (j, vj) in v.iter_mut().enumerate() {
            *vj = (0..n_u).map(|i| g[j * n_u + i] * point[i]).sum();
        }
        u_pref = point;
    }
    Case {
        n_v,
        n_u,
        g,
        v,
        u_min,
        u_max,
        wv,
        wu,
        u_pref,
        gamma,
    }
}

fn random_init(rng: &mut Rng, case: &Case) -> Vec<f64> {
    (0..case.n_u)
        .map(|i| {
            let (lo, hi) = (case.u_min[i], case.u_max[i]);
            match rng.int(0, 3) {
                0 => lo,
                1 => hi,
                _ => {
                    let w = hi - lo + 1e-3;
                    rng.range(lo - 0.3 * w, hi + 0.3 * w)
                }
            }
        })
        .collect()
}

fn case_count(default: usize) -> usize {
    std::env::var("WLS_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
fn random_problems_match_reference_cold_and_warm() {
    let n = case_count(1500);
    let mut rng = Rng(0x5EED_0001);
    for &gamma in &GAMMAS {
        let mut cold = Stats::default();
        let mut warm = Stats::default();
        let mut restart = Stats::default();
        let mut warm_opt = 0usize;
        for _ in 0..n {
            let case = random_case(&mut rng, gamma);
            let r = reference(&case);
            let sol = case.solve(None, 100).expect("valid problem");
            check_against_reference(&case, &sol, &r, &mut cold);
            let u0 = random_init(&mut rng, &case);
            let ws = case.solve(Some(&u0), 100).expect("valid problem");
            check_against_reference(&case, &ws, &r, &mut warm);
            // Warm start from the optimum: the same answer, confirmed in one iteration unless
            // the optimum is degenerate (an input at a bound with a multiplier that is zero to
            // rounding; then a few releases that cannot lower the cost may follow).
            let again = case.solve(Some(sol.u()), 100).unwrap();
            check_against_reference(&case, &again, &r, &mut restart);
            assert!(
                again.iterations <= case.n_u + 1,
                "{case:?} {sol:?} {again:?}"
            );
            if again.iterations == 1 {
                warm_opt += 1;
            }
        }
        println!("gamma {gamma:e}: cold {cold:?}");
        println!("gamma {gamma:e}: warm {warm:?}");
        println!("gamma {gamma:e}: restart at the optimum {restart:?}");
        println!("gamma {gamma:e}: warm start at the optimum: {warm_opt}/{n} in one iteration");
    }
}

// ---------------------------------------------------------------------------------------------
// The published case (Paparazzi `test_alloc.c`, answer from MATLAB lsqlin).

fn published_case(gamma: f64) -> Case {
    let u_c = [4614.0, 4210.0, 4210.0, 4614.0, 4210.0, 4210.0];
    let du_min: Vec<f64> = u_c.iter().map(|x| -x).collect();
    let du_max: Vec<f64> = u_c.iter().map(|x| 9600.0 - x).collect();
    #[rustfmt::skip]
    let g = vec![
        0.0, -0.015, 0.015, 0.0, -0.015, 0.015,
        0.015, -0.01, -0.01, 0.015, -0.01, -0.01,
        0.103, 0.103, 0.103, -0.103, -0.103, -0.103,
        -0.0009, -0.0009, -0.0009, -0.0009, -0.0009, -0.0009,
    ];
    Case {
        n_v: 4,
        n_u: 6,
        g,
        v: vec![240.0, -240.5658, 600.0, 1.8532],
        u_pref: du_min.clone(),
        u_min: du_min,
        u_max: du_max,
        wv: vec![100.0, 100.0, 1.0, 10.0],
        wu: vec![1.0; 6],
        gamma,
    }
}

const PUBLISHED_DU: [f64; 6] = [-4614.0, 426.064612091305, 5390.0, -4614.0, -4210.0, 5390.0];

#[test]
fn published_case_large_gamma_matches_lsqlin() {
    let case = published_case(1e10);
    let mut stats = Stats::default();
    let sol = case.solve(None, 100).unwrap();
    check_against_reference(&case, &sol, &reference(&case), &mut stats);
    let mut max_rel = 0.0f64;
    for (i, (&got, &want)) in sol.u().iter().zip(&PUBLISHED_DU).enumerate() {
        let rel = (got - want).abs() / want.abs();
        max_rel = max_rel.max(rel);
        assert!(rel <= 1e-6, "du[{i}] = {got}, lsqlin {want}, rel {rel:e}");
    }
    let sat = [
        Saturation::Lower,
        Saturation::Free,
        Saturation::Upper,
        Saturation::Lower,
        Saturation::Lower,
        Saturation::Upper,
    ];
    assert_eq!(sol.saturation(), &sat);
    println!(
        "published case, gamma 1e10: du = {:?}, max rel error vs lsqlin {max_rel:e}, {} iterations",
        sol.u(),
        sol.iterations
    );
}

#[test]
fn published_case_gamma_1e6_matches_reference() {
    let case = published_case(1e6);
    let r = reference(&case);
    let mut stats = Stats::default();
    for u0 in [None, Some(PUBLISHED_DU.to_vec()), Some(vec![0.0; 6])] {
        let sol = case.solve(u0.as_deref(), 100).unwrap();
        check_against_reference(&case, &sol, &r, &mut stats);
        let du2 = sol.u()[1] - PUBLISHED_DU[1];
        // The large-gamma limit is off by O(1/gamma) in the free input: ~1.5e-3 here.
        assert!(du2.abs() < 5e-3 && du2.abs() > 1e-4, "{du2}");
        println!(
            "published case, gamma 1e6 (start {:?}): du = {:?}, du[1] - lsqlin = {du2:e}, {} iterations; reference du[1] = {:?}",
            u0,
            sol.u(),
            sol.iterations,
            r.u[1].f64()
        );
    }
    println!("{stats:?}");
}

// ---------------------------------------------------------------------------------------------
// Iteration cap, warm start, special structure.

#[test]
fn iteration_cap_is_respected() {
    let case = published_case(1e6);
    let full = case.solve(None, 100).unwrap();
    assert!(full.converged);
    let needed = full.iterations;
    assert!(
        needed >= 3,
        "the cold published case needs several iterations: {needed}"
    );
    for cap in 0..needed {
        let s = case.solve(None, cap).unwrap();
        assert!(!s.converged, "cap {cap}");
        assert_eq!(s.iterations, cap);
        check_saturation(&case, &s);
        assert!(s.cost.is_finite());
    }
    let s = case.solve(None, needed).unwrap();
    assert!(s.converged);
    assert_eq!(s.u(), full.u());
    // max_iter = 0 returns the (clipped) start point.
    let s = case
        .solve(Some(&[-1e9, 0.0, 1e9, 0.0, 0.0, 0.0]), 0)
        .unwrap();
    assert_eq!(s.u(), &[-4614.0, 0.0, 5390.0, 0.0, 0.0, 0.0]);
    assert_eq!(
        &s.saturation()[..3],
        &[Saturation::Lower, Saturation::Free, Saturation::Upper]
    );
}

#[test]
fn warm_start_at_the_optimum_takes_one_iteration() {
    let case = published_case(1e6);
    let cold = case.solve(None, 100).unwrap();
    let warm = case.solve(Some(cold.u()), 100).unwrap();
    assert!(warm.converged);
    assert_eq!(warm.iterations, 1);
    for (a, b) in warm.u().iter().zip(cold.u()) {
        assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()));
    }
}

#[test]
fn zero_and_singular_effectiveness() {
    // G = 0: the objective cannot be influenced, u = clip(u_p).
    let case = Case {
        n_v: 2,
        n_u: 3,
        g: vec![0.0; 6],
        v: vec![1.0, -2.0],
        u_min: vec![-1.0, -1.0, 0.0],
        u_max: vec![1.0, 1.0, 0.0],
        wv: vec![1.0, 1.0],
        wu: vec![1.0, 2.0, 3.0],
        u_pref: vec![0.5, 3.0, 0.0],
        gamma: 1e6,
    };
    let s = case.solve(None, 100).unwrap();
    assert_eq!(s.u(), &[0.5, 1.0, 0.0]);
    assert!(s.converged);
    // Two identical columns: the split between them follows Wu (equal weights: equal split).
    let case = Case {
        n_v: 1,
        n_u: 2,
        g: vec![1.0, 1.0],
        v: vec![1.0],
        u_min: vec![-10.0, -10.0],
        u_max: vec![10.0, 10.0],
        wv: vec![1.0],
        wu: vec![1.0, 1.0],
        u_pref: vec![0.0, 0.0],
        gamma: 1e10,
    };
    let s = case.solve(None, 100).unwrap();
    assert!((s.u()[0] - 0.5).abs() < 1e-9 && (s.u()[0] - s.u()[1]).abs() < 1e-12);
}

#[test]
fn maximum_size_works() {
    let mut rng = Rng(77);
    for _ in 0..50 {
        let mut case = random_case(&mut rng, 1e6);
        // Grow to 8 x 8 keeping the random style.
        let (n_v, n_u) = (MAX_OBJECTIVES, MAX_INPUTS);
        case.g = (0..n_v * n_u).map(|_| rng.range(-1.0, 1.0)).collect();
        case.v = (0..n_v).map(|_| rng.range(-5.0, 5.0)).collect();
        case.wv = vec![1.0; n_v];
        case.wu = (0..n_u).map(|_| rng.log_range(-1.0, 1.0)).collect();
        case.u_min = vec![-1.0; n_u];
        case.u_max = vec![1.0; n_u];
        case.u_pref = vec![0.0; n_u];
        case.n_v = n_v;
        case.n_u = n_u;
        let s = case.solve(None, 100).unwrap();
        assert!(s.converged);
        check_saturation(&case, &s);
        // KKT directly (the enumeration would be 3^8 per case; the KKT check suffices here).
        check_kkt(&case, &s);
    }
}

// ---------------------------------------------------------------------------------------------
// Errors.

fn small_case() -> Case {
    Case {
        n_v: 2,
        n_u: 2,
        g: vec![1.0, 0.5, -0.5, 1.0],
        v: vec![0.3, 0.1],
        u_min: vec![-1.0, -1.0],
        u_max: vec![1.0, 1.0],
        wv: vec![1.0, 1.0],
        wu: vec![1.0, 1.0],
        u_pref: vec![0.0, 0.0],
        gamma: 1e6,
    }
}

fn err_of(case: &Case, u_init: Option<&[f64]>) -> WlsError {
    let e = case.solve(u_init, 100).expect_err("must be rejected");
    assert!(!e.to_string().is_empty());
    e
}

#[test]
fn bad_input_gives_errors() {
    let ok = small_case();
    assert!(ok.solve(None, 100).is_ok());

    // Sizes beyond capacity.
    let mut c = ok.clone();
    c.n_u = MAX_INPUTS + 1;
    assert!(matches!(
        err_of(&c, None),
        WlsError::TooLarge { arg: "n_u", .. }
    ));
    let mut c = ok.clone();
    c.n_v = MAX_OBJECTIVES + 1;
    assert!(matches!(
        err_of(&c, None),
        WlsError::TooLarge { arg: "n_v", .. }
    ));

    // Length mismatches, each argument.
    type Field = fn(&mut Case) -> &mut Vec<f64>;
    let fields: [(&str, Field); 7] = [
        ("g", |c| &mut c.g),
        ("v", |c| &mut c.v),
        ("u_min", |c| &mut c.u_min),
        ("u_max", |c| &mut c.u_max),
        ("wv", |c| &mut c.wv),
        ("wu", |c| &mut c.wu),
        ("u_pref", |c| &mut c.u_pref),
    ];
    for (name, f) in fields {
        let mut c = ok.clone();
        f(&mut c).push(0.5);
        match err_of(&c, None) {
            WlsError::LengthMismatch { arg, .. } => assert_eq!(arg, name),
            e => panic!("{name}: {e}"),
        }
        assert!(err_of(&c, None).to_string().contains(&format!("`{name}`")));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut c = ok.clone();
            f(&mut c)[1] = bad;
            match err_of(&c, None) {
                WlsError::NonFinite { arg, index, .. } => assert_eq!((arg, index), (name, 1)),
                e => panic!("{name}: {e}"),
            }
        }
    }
    assert!(matches!(
        err_of(&ok, Some(&[0.0])),
        WlsError::LengthMismatch { arg: "u_init", .. }
    ));
    assert!(matches!(
        err_of(&ok, Some(&[0.0, f64::NAN])),
        WlsError::NonFinite {
            arg: "u_init",
            index: 1,
            ..
        }
    ));

    // Inverted bounds (equal bounds are fine).
    let mut c = ok.clone();
    c.u_min[1] = 2.0;
    assert!(matches!(
        err_of(&c, None),
        WlsError::InvertedBounds { index: 1, .. }
    ));
    assert!(err_of(&c, None).to_string().contains("`u_min[1]`"));
    let mut c = ok.clone();
    c.u_min[1] = 1.0;
    let s = c.solve(None, 100).unwrap();
    assert_eq!(s.u()[1], 1.0);

    // Weights.
    for (name, bad) in [("wv", 0.0), ("wv", -1.0), ("wu", 0.0), ("wu", -1e-300)] {
        let mut c = ok.clone();
        if name == "wv" {
            c.wv[0] = bad;
        } else {
            c.wu[0] = bad;
        }
        match err_of(&c, None) {
            WlsError::NonPositiveWeight { arg, index: 0, .. } => assert_eq!(arg, name),
            e => panic!("{name}: {e}"),
        }
    }

    // gamma.
    for gamma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut c = ok.clone();
        c.gamma = gamma;
        assert!(matches!(err_of(&c, None), WlsError::InvalidGamma { .. }));
        assert!(err_of(&c, None).to_string().contains("`gamma`"));
    }

    // Scaling beyond double precision.
    let mut c = ok.clone();
    c.g[0] = 1e200;
    assert!(matches!(err_of(&c, None), WlsError::BadlyScaled { .. }));
    let mut c = ok.clone();
    c.wv[0] = 1e300;
    c.g[0] = 0.0;
    c.gamma = 1e300;
    assert!(matches!(err_of(&c, None), WlsError::BadlyScaled { .. }));

    // Ill-conditioned free subproblem: G singular and Wu negligible against sqrt(gamma) Wv G.
    let mut c = ok.clone();
    c.wu = vec![1e-20, 1e-20];
    c.g = vec![1.0, 1.0, 1.0, 1.0];
    c.gamma = 1e10;
    c.u_min = vec![-1e30, -1e30];
    c.u_max = vec![1e30, 1e30];
    assert!(matches!(err_of(&c, None), WlsError::IllConditioned { .. }));
}

// ---------------------------------------------------------------------------------------------
// Property: arbitrary (also hostile) input never panics and never yields NaN or an infeasible u.

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -10.0f64..10.0,
        1 => proptest::num::f64::ANY,
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 2000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]
    #[test]
    fn never_panics_never_nan(
        n_v in 0usize..=9,
        n_u in 0usize..=9,
        data in proptest::collection::vec(any_f64(), 0..140),
        gamma in prop_oneof![Just(1e6), Just(1e10), any_f64()],
        warm in any::<bool>(),
        max_iter in 0usize..20,
    ) {
        let take = |k: usize, off: usize| -> Vec<f64> {
            (0..k).map(|i| data.get(off + i).copied().unwrap_or(1.0)).collect()
        };
        let nu = n_u.min(MAX_INPUTS);
        let g = take(n_v * n_u, 0);
        let v = take(n_v, 72);
        let a = take(nu, 80);
        let b = take(nu, 88);
        let u_min: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x.min(*y)).collect();
        let u_max: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x.max(*y)).collect();
        let wv: Vec<f64> = take(n_v, 96).iter().map(|x| x.abs()).collect();
        let wu: Vec<f64> = take(nu, 104).iter().map(|x| x.abs()).collect();
        let u_pref = take(nu, 112);
        let u_init = take(nu, 120);
        let p = WlsProblem {
            g: &g, n_v, n_u, v: &v, u_min: &u_min, u_max: &u_max, wv: &wv, wu: &wu,
            u_pref: &u_pref, u_init: if warm { Some(&u_init) } else { None },
        };
        if let Ok(s) = wls_alloc(&p, &WlsSettings { gamma, max_iter }) {
            prop_assert!(s.cost.is_finite());
            for i in 0..n_u {
                let u = s.u()[i];
                prop_assert!(u.is_finite() && u_min[i] <= u && u <= u_max[i]);
            }
        }
    }
}
