//! Weighted-least-squares (WLS) control allocation by Härkegård's active-set method (paper,
//! Sec. II-A; O. Härkegård, "Efficient active set algorithms for solving constrained least squares
//! problems in aircraft control allocation", CDC 2002; the algorithm of QCAT's `wls_alloc`).
//!
//! # Problem
//!
//! ```text
//! minimise   J(u) = ||Wu (u - u_p)||^2 + gamma ||Wv (G u - v)||^2
//! subject to u_min <= u <= u_max            (element-wise)
//! ```
//!
//! with `Wu = diag(wu)`, `Wv = diag(wv)`, all weights and `gamma` strictly positive. Written as one
//! least-squares problem, `J(u) = ||A u - b||^2` with the stacked
//!
//! ```text
//! A = [ sqrt(gamma) Wv G ]      b = [ sqrt(gamma) Wv v ]
//!     [       Wu         ]          [     Wu u_p       ]
//! ```
//!
//! Because `Wu` is diagonal with positive entries, `A` (and every subset of its columns) has full
//! column rank whatever `G` is: `sigma_min(A_F) >= min(wu_F)`. The problem is therefore strictly
//! convex with a unique optimum, and **`G` may be singular or rank deficient** (fewer objectives
//! than inputs, a zero row or column, repeated columns): that is allowed and handled.
//!
//! # Method
//!
//! Primal active-set iteration over working sets of saturated inputs. Each iteration solves the
//! least-squares subproblem of the free inputs (the others held at their bounds); if its solution
//! stays in the box the point moves there and the Lagrange multipliers of the working set are
//! checked (all non-negative: optimal; otherwise one with a negative multiplier is released, see
//! below), else the move is cut at the nearest bound and that bound joins the working set.
//!
//! The subproblem is solved by Householder QR of the free columns of `A`, with the rows sorted by
//! decreasing max-norm and column pivoting: with `gamma = 1e6 .. 1e10` the `G` rows of `A` are
//! `1e3 .. 1e5` times heavier than the `Wu` rows, a "stiff" weighted least-squares problem, for
//! which Householder QR with row sorting and column pivoting is row-wise backward stable
//! (Cox & Higham, BIT 1998), while the normal equations would square the condition number
//! (up to `~1e14` at `gamma = 1e10`). The factorisation is recomputed every iteration: at these
//! sizes (at most 16 x 8) that is cheaper and simpler than updating it. The subproblem is solved
//! for the free inputs themselves, not for a step from the current point, so the current point's
//! rounding does not enter the answer.
//!
//! Multipliers `lambda_i = s_i A_i^T r` (`s_i = -1` at a lower, `+1` at an upper bound) use the
//! subproblem residual `r` as the factorisation gives it, `Q [0; c_2]`, not `b - A u` evaluated
//! afterwards: in the heavy rows the residual is `O(1/sqrt(gamma))` while `b` is
//! `O(sqrt(gamma))`, and re-evaluating it would cancel away the digits the multipliers need (at
//! `gamma = 1e10` that once made a constraint with a clearly negative multiplier look optimal).
//! A multiplier counts as negative only below minus its rounding noise,
//! `c eps (||A_i|| ||r|| + ||P A_i|| (|d| + ||A_F|| ||u_F||) + wu_i |Wu u_p, Wu u|_i)` with
//! `c = 4 (n_v + n_u)`, `P` the projector onto the complement of the free columns' span (from the
//! factorisation) and `|d|` the size of the terms that make up the subproblem's right-hand side:
//! data rounding that the free inputs absorb does not count, data rounding they cannot absorb
//! does. Without the second and third terms, optima where an input sits at a bound with a
//! multiplier that is zero up to rounding (e.g. `v = G u`, `u_p = u` for a `u` on the boundary)
//! made the iteration cycle. Of the negative multipliers, the one with the largest first-order
//! cost decrease `lambda_i^2 / ||P A_i||^2` is released (scale-invariant in the input units,
//! unlike the most negative raw `lambda_i`). As a further guard against cycling, an input that
//! is released and at once blocked again with a zero step is not released at the next check.
//!
//! Termination: in exact arithmetic and without degeneracy, each iteration either adds a bound
//! (at most `n_u` in a row) or strictly lowers the cost, so no working set repeats; `max_iter`
//! bounds the iteration in any case. Warm-started from the previous solution (the 500 Hz loops), it
//! typically confirms optimality in one iteration.
//!
//! # Storage
//!
//! Sizes are runtime values (`n_v <= MAX_OBJECTIVES`, `n_u <= MAX_INPUTS`) and all work space
//! is fixed-capacity stack arrays, allocation-free. The code is generic over that capacity, but
//! only three copies exist: the general one (`MAX_OBJECTIVES x MAX_INPUTS`, any shape a user
//! passes from Python, loops over the actual sizes) and two for the shapes of the 500 Hz loops,
//! outer 3 x 3 and inner 3 x 4, whose sizes are constants there (and, in the QR, the number of
//! free inputs: one copy per count). These do exactly the same floating-point operations in
//! the same order, so their results are bit-identical to the general path's (a unit test
//! checks it); they only let the compiler unroll the tiny loops, drop bounds checks and zero
//! less work space, which matters at two calls per control tick.
//!
//! Bad input never panics and never produces NaN: it returns a [`WlsError`] naming the argument.

use std::fmt;

/// Largest number of inputs (columns of `G`).
pub const MAX_INPUTS: usize = 8;
/// Largest number of objectives (rows of `G`).
pub const MAX_OBJECTIVES: usize = 8;
const MAX_ROWS: usize = MAX_OBJECTIVES + MAX_INPUTS;

/// A free subproblem whose (pivoted-QR estimate of the) condition number exceeds this is reported
/// as [`WlsError::IllConditioned`]: beyond it a double-precision solution of the subproblem could
/// change in its fourth significant digit under rounding-level changes of the data. The estimate
/// never exceeds the true condition number, which itself is at most `||A||_F / min(wu)`, so
/// problems with `||A||_F / min(wu) <= 1e12` never get this error.
pub const MAX_CONDITION: f64 = 1e12;

/// Largest magnitude the scaled data (`sqrt(gamma) wv G`, `sqrt(gamma) wv v`, `wu u_p`, `wu`, and
/// these times the bounds) may reach: squares and sums of squares must not overflow.
pub const MAX_MAGNITUDE: f64 = 1e150;

/// Multiplier noise factor (module docs): `c = MULTIPLIER_TOL_PER_ROW * (n_v + n_u)`.
const MULTIPLIER_TOL_PER_ROW: f64 = 4.0;

/// Where an input ended up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Saturation {
    /// Strictly inside its bounds.
    #[default]
    Free,
    /// Exactly at `u_min`.
    Lower,
    /// Exactly at `u_max`.
    Upper,
}

/// One allocation problem. `g` is row-major `n_v x n_u`; `v`, `wv` have `n_v` entries; `u_min`,
/// `u_max`, `wu`, `u_pref` and `u_init` (if given) have `n_u`.
///
/// Defaults, for wrappers: `wv` and `wu` all ones, `u_pref` all zeros, `u_init` `None`.
#[derive(Clone, Copy, Debug)]
pub struct WlsProblem<'a> {
    /// Control effectiveness, row-major `n_v x n_u`.
    pub g: &'a [f64],
    /// Number of objectives (rows of `g`).
    pub n_v: usize,
    /// Number of inputs (columns of `g`).
    pub n_u: usize,
    /// Desired pseudo-control (objective) vector.
    pub v: &'a [f64],
    /// Lower bounds on the inputs.
    pub u_min: &'a [f64],
    /// Upper bounds on the inputs.
    pub u_max: &'a [f64],
    /// Diagonal of `Wv` (objective weights), all `> 0`.
    pub wv: &'a [f64],
    /// Diagonal of `Wu` (input weights), all `> 0`.
    pub wu: &'a [f64],
    /// Preferred input `u_p`.
    pub u_pref: &'a [f64],
    /// Warm start, e.g. the previous tick's solution. It is clipped into the box; inputs it puts
    /// at a bound start in the working set. Without it the solver starts at the box midpoint with
    /// an empty working set. (Inputs with `u_min == u_max` are constants and always start there.)
    pub u_init: Option<&'a [f64]>,
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WlsSettings {
    /// Weight of the objective error against the input preference; finite and `> 0`.
    pub gamma: f64,
    /// Iteration cap (one iteration = one free-subproblem solve). `0` returns the start point,
    /// not converged.
    pub max_iter: usize,
}

impl WlsSettings {
    /// Default `gamma` (Paparazzi stores its square root, 1000).
    pub const DEFAULT_GAMMA: f64 = 1e6;
    /// Default iteration cap.
    pub const DEFAULT_MAX_ITER: usize = 100;
}

impl Default for WlsSettings {
    fn default() -> Self {
        Self {
            gamma: Self::DEFAULT_GAMMA,
            max_iter: Self::DEFAULT_MAX_ITER,
        }
    }
}

/// The allocation. Always feasible (`u_min <= u <= u_max` exactly), also when not converged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WlsSolution {
    u: [f64; MAX_INPUTS],
    saturation: [Saturation; MAX_INPUTS],
    n_u: usize,
    /// Free-subproblem solves performed.
    pub iterations: usize,
    /// All multipliers non-negative (to working precision) within `max_iter` iterations.
    pub converged: bool,
    /// `J(u)` at the returned `u`, evaluated in double precision.
    pub cost: f64,
}

impl WlsSolution {
    /// The inputs, `n_u` entries.
    pub fn u(&self) -> &[f64] {
        &self.u[..self.n_u]
    }

    /// Per input: free, at its lower bound or at its upper bound (`n_u` entries). An input with
    /// `u_min == u_max` reports the bound it presses against (`Upper` if the cost would fall as
    /// it rose, else `Lower`).
    pub fn saturation(&self) -> &[Saturation] {
        &self.saturation[..self.n_u]
    }

    /// Number of inputs.
    pub fn n_u(&self) -> usize {
        self.n_u
    }
}

/// Why an allocation problem was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WlsError {
    /// `n_v` or `n_u` exceeds the capacity.
    TooLarge {
        arg: &'static str,
        value: usize,
        max: usize,
    },
    /// A slice has the wrong length.
    LengthMismatch {
        arg: &'static str,
        expected: usize,
        actual: usize,
    },
    /// A NaN or infinite entry.
    NonFinite {
        arg: &'static str,
        index: usize,
        value: f64,
    },
    /// `u_min[index] > u_max[index]`.
    InvertedBounds {
        index: usize,
        u_min: f64,
        u_max: f64,
    },
    /// A weight that is not strictly positive.
    NonPositiveWeight {
        arg: &'static str,
        index: usize,
        value: f64,
    },
    /// `gamma` not finite or not strictly positive.
    InvalidGamma { value: f64 },
    /// Scaled data too large for double precision (see [`MAX_MAGNITUDE`]).
    BadlyScaled { arg: &'static str, magnitude: f64 },
    /// A free subproblem is numerically singular (see [`MAX_CONDITION`]).
    IllConditioned { condition_estimate: f64 },
}

impl fmt::Display for WlsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooLarge { arg, value, max } => {
                write!(f, "wls_alloc: `{arg}` = {value} exceeds the capacity {max}")
            }
            Self::LengthMismatch {
                arg,
                expected,
                actual,
            } => write!(
                f,
                "wls_alloc: `{arg}` has {actual} entries, expected {expected}"
            ),
            Self::NonFinite { arg, index, value } => {
                write!(f, "wls_alloc: `{arg}[{index}]` = {value} is not finite")
            }
            Self::InvertedBounds {
                index,
                u_min,
                u_max,
            } => write!(
                f,
                "wls_alloc: `u_min[{index}]` = {u_min} is greater than `u_max[{index}]` = {u_max}"
            ),
            Self::NonPositiveWeight { arg, index, value } => write!(
                f,
                "wls_alloc: weight `{arg}[{index}]` = {value} must be strictly positive"
            ),
            Self::InvalidGamma { value } => write!(
                f,
                "wls_alloc: `gamma` = {value} must be finite and strictly positive"
            ),
            Self::BadlyScaled { arg, magnitude } => write!(
                f,
                "wls_alloc: scaled data `{arg}` reaches {magnitude:e}, beyond the {MAX_MAGNITUDE:e} \
                 double precision can square safely; rescale `g`, `v`, the bounds, the weights or `gamma`"
            ),
            Self::IllConditioned { condition_estimate } => write!(
                f,
                "wls_alloc: a free subproblem is numerically singular (condition estimate \
                 {condition_estimate:e} > {MAX_CONDITION:e}); `wu` is too small against \
                 `sqrt(gamma) * wv * g`"
            ),
        }
    }
}

impl std::error::Error for WlsError {}

/// Solve the WLS allocation problem. See the module docs.
pub fn wls_alloc(
    problem: &WlsProblem<'_>,
    settings: &WlsSettings,
) -> Result<WlsSolution, WlsError> {
    check_shape(problem, settings)?;
    // The shapes of the two 500 Hz loops (outer 3 x 3, inner 3 x 4) get work space of exactly
    // their size, and their sizes as constants: the same code and the same floating-point
    // operations in the same order (so bit-identical results), but with fixed trip counts the
    // compiler unrolls the loops over `n_v` and `n_u` and drops bounds checks, and the arrays
    // to zero are a fraction of the full capacity. Every other shape takes the general path.
    match (problem.n_v, problem.n_u) {
        (3, 3) => alloc::<3, 3, 6>(problem, settings, 3, 3),
        (3, 4) => alloc::<3, 4, 7>(problem, settings, 3, 4),
        (n_v, n_u) => alloc::<MAX_OBJECTIVES, MAX_INPUTS, MAX_ROWS>(problem, settings, n_v, n_u),
    }
}

/// [`wls_alloc`] with work space for up to `NV` objectives and `NU` inputs (`NR = NV + NU`
/// rows); `n_v`, `n_u` are the problem's (checked) sizes, passed as literals by the
/// fixed-shape callers so that they are constants here once inlined.
#[inline(always)]
fn alloc<const NV: usize, const NU: usize, const NR: usize>(
    problem: &WlsProblem<'_>,
    settings: &WlsSettings,
    n_v: usize,
    n_u: usize,
) -> Result<WlsSolution, WlsError> {
    // Filled in place (`load` also checks the values) rather than returned by value: moving the
    // struct out of a `Result` cost a copy per call.
    let mut scaled = Scaled::<NV, NU, NR>::zeroed(n_v, n_u);
    scaled.load(problem, settings.gamma)?;
    scaled.solve(problem, settings.max_iter)
}

fn check_len(arg: &'static str, s: &[f64], expected: usize) -> Result<(), WlsError> {
    if s.len() == expected {
        Ok(())
    } else {
        Err(WlsError::LengthMismatch {
            arg,
            expected,
            actual: s.len(),
        })
    }
}

fn check_finite(arg: &'static str, s: &[f64]) -> Result<(), WlsError> {
    match s.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(WlsError::NonFinite {
            arg,
            index,
            value: s[index],
        }),
    }
}

fn check_weights(arg: &'static str, s: &[f64]) -> Result<(), WlsError> {
    // `!(x > 0)` also catches NaN, though finiteness is checked first.
    match s
        .iter()
        .position(|&x| x.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
    {
        None => Ok(()),
        Some(index) => Err(WlsError::NonPositiveWeight {
            arg,
            index,
            value: s[index],
        }),
    }
}

/// Sizes, lengths and `gamma`: what must hold before the data can be read.
fn check_shape(p: &WlsProblem<'_>, s: &WlsSettings) -> Result<(), WlsError> {
    if p.n_v > MAX_OBJECTIVES {
        return Err(WlsError::TooLarge {
            arg: "n_v",
            value: p.n_v,
            max: MAX_OBJECTIVES,
        });
    }
    if p.n_u > MAX_INPUTS {
        return Err(WlsError::TooLarge {
            arg: "n_u",
            value: p.n_u,
            max: MAX_INPUTS,
        });
    }
    check_len("g", p.g, p.n_v * p.n_u)?;
    check_len("v", p.v, p.n_v)?;
    check_len("u_min", p.u_min, p.n_u)?;
    check_len("u_max", p.u_max, p.n_u)?;
    check_len("wv", p.wv, p.n_v)?;
    check_len("wu", p.wu, p.n_u)?;
    check_len("u_pref", p.u_pref, p.n_u)?;
    if let Some(u0) = p.u_init {
        check_len("u_init", u0, p.n_u)?;
    }
    if !(s.gamma.is_finite() && s.gamma > 0.0) {
        return Err(WlsError::InvalidGamma { value: s.gamma });
    }
    Ok(())
}

/// The checks of the values, each argument in turn, in the order their errors take precedence:
/// non-finite entries, inverted bounds, weights. Run only when the one-pass screen in
/// [`Scaled::load`] has found something wrong, to name it.
fn check_values(p: &WlsProblem<'_>) -> Result<(), WlsError> {
    check_finite("g", p.g)?;
    check_finite("v", p.v)?;
    check_finite("u_min", p.u_min)?;
    check_finite("u_max", p.u_max)?;
    check_finite("wv", p.wv)?;
    check_finite("wu", p.wu)?;
    check_finite("u_pref", p.u_pref)?;
    if let Some(u0) = p.u_init {
        check_finite("u_init", u0)?;
    }
    for i in 0..p.n_u {
        if p.u_min[i] > p.u_max[i] {
            return Err(WlsError::InvertedBounds {
                index: i,
                u_min: p.u_min[i],
                u_max: p.u_max[i],
            });
        }
    }
    check_weights("wv", p.wv)?;
    check_weights("wu", p.wu)?;
    Ok(())
}

/// Running max-magnitude that turns NaN (from `inf * 0`) into infinity.
#[inline]
fn grow(m: f64, x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        m.max(x.abs())
    }
}

#[inline]
fn sumsq(x: &[f64]) -> f64 {
    x.iter().map(|a| a * a).sum::<f64>()
}

/// Work space of the free subproblem: its solution and its factorisation (zeroed once per call;
/// each solve writes the block it uses).
struct Work<const NU: usize, const NR: usize> {
    x: [f64; NU],
    /// The right-hand side, `Q^T d` after the factorisation.
    c: [f64; NR],
    /// Householder vectors below (and on) the diagonal, `R` above it, column-major.
    q: [[f64; NR]; NU],
    taus: [f64; NU],
    /// Row order of the factorisation: entry `pos` is row `r` (`< n_v` top, else Wu of free).
    order: [usize; NR],
}

/// The free subproblem of one iteration, as the multiplier check reads it.
struct Subproblem<'a, const NU: usize, const NR: usize> {
    free: &'a [usize],
    fixed: &'a [usize],
    /// The input that must not be released at this check (anti-cycling), or `usize::MAX`.
    keep: usize,
    /// The scale of the right-hand side's rounding error ([`Scaled::free_rhs`]).
    rhs_terms2: f64,
    work: &'a Work<NU, NR>,
}

/// The stacked problem `A`, `b` and the norms the tolerances need.
struct Scaled<const NV: usize, const NU: usize, const NR: usize> {
    n_v: usize,
    n_u: usize,
    /// Top block of `A`, `sqrt(gamma) wv_j g_ji`, row-major.
    a: [[f64; NU]; NV],
    /// Top block of `b`, `sqrt(gamma) wv_j v_j`.
    b: [f64; NV],
    wu: [f64; NU],
    /// Bottom block of `b`, `wu_i u_p_i`.
    wu_up: [f64; NU],
    lo: [f64; NU],
    hi: [f64; NU],
    /// `||A_i||_2^2`, squared column norms of `A`.
    col_norm2: [f64; NU],
}

// The numerical kernels index several arrays with one index; range loops read best there.
#[allow(clippy::needless_range_loop)]
impl<const NV: usize, const NU: usize, const NR: usize> Scaled<NV, NU, NR> {
    fn zeroed(n_v: usize, n_u: usize) -> Self {
        const { assert!(NR == NV + NU) };
        debug_assert!(n_v <= NV && n_u <= NU);
        Self {
            n_v,
            n_u,
            a: [[0.0; NU]; NV],
            b: [0.0; NV],
            wu: [0.0; NU],
            wu_up: [0.0; NU],
            lo: [0.0; NU],
            hi: [0.0; NU],
            col_norm2: [0.0; NU],
        }
    }

    /// Scales the data into `A`, `b` and the column norms, and checks it in the same pass: every
    /// entry for finiteness (`x * 0` is `+-0` for finite `x`, NaN for NaN and infinities, so the
    /// sum of these is zero only if all entries are finite; a few entries are added before the
    /// multiplication, and should such a sum overflow, the screen fails and `check_values` just
    /// finds nothing), the bounds for order and the weights for sign. Only if that screen fails
    /// does [`check_values`] run, to name the first offender as checking the arguments one by
    /// one would. Then the magnitude limits ([`MAX_MAGNITUDE`]).
    #[inline(always)]
    fn load(&mut self, p: &WlsProblem<'_>, gamma: f64) -> Result<(), WlsError> {
        let (n_v, n_u) = (self.n_v, self.n_u);
        let sg = gamma.sqrt();
        let mut screen = 0.0f64;
        let mut ordered = true;
        let mut w_min = f64::INFINITY;
        let mut max_u = 0.0f64;
        let mut max_wu = 0.0f64;
        let mut max_wu_up = 0.0f64;
        for i in 0..n_u {
            let (lo, hi, w, up) = (p.u_min[i], p.u_max[i], p.wu[i], p.u_pref[i]);
            screen += (lo + hi + w + up) * 0.0;
            ordered &= lo <= hi;
            w_min = w_min.min(w);
            let wu_up = w * up;
            self.wu[i] = w;
            self.wu_up[i] = wu_up;
            self.lo[i] = lo;
            self.hi[i] = hi;
            // ||A_i||^2 = wu_i^2 + sum_j a_ji^2; the rows' loop below adds the sum.
            self.col_norm2[i] = w * w;
            max_u = max_u.max(lo.abs()).max(hi.abs());
            max_wu = max_wu.max(w);
            max_wu_up = grow(max_wu_up, wu_up);
        }
        if let Some(u0) = p.u_init {
            for &x in u0 {
                screen += x * 0.0;
            }
        }
        let mut max_a = 0.0f64;
        let mut max_b = 0.0f64;
        for j in 0..n_v {
            let (wv, v) = (p.wv[j], p.v[j]);
            screen += (wv + v) * 0.0;
            w_min = w_min.min(wv);
            let w = sg * wv;
            let g_row = &p.g[j * n_u..(j + 1) * n_u];
            for ((a, &g), c2) in self.a[j][..n_u]
                .iter_mut()
                .zip(g_row)
                .zip(&mut self.col_norm2[..n_u])
            {
                screen += g * 0.0;
                let x = w * g;
                *a = x;
                max_a = grow(max_a, x);
                *c2 += x * x;
            }
            self.b[j] = w * v;
            max_b = grow(max_b, self.b[j]);
        }
        if !(screen == 0.0 && ordered && w_min > 0.0) {
            check_values(p)?;
        }
        if max_a > MAX_MAGNITUDE {
            return Err(WlsError::BadlyScaled {
                arg: "sqrt(gamma) * wv * g",
                magnitude: max_a,
            });
        }
        if max_b > MAX_MAGNITUDE {
            return Err(WlsError::BadlyScaled {
                arg: "sqrt(gamma) * wv * v",
                magnitude: max_b,
            });
        }
        if max_wu > MAX_MAGNITUDE {
            return Err(WlsError::BadlyScaled {
                arg: "wu",
                magnitude: max_wu,
            });
        }
        if max_wu_up > MAX_MAGNITUDE {
            return Err(WlsError::BadlyScaled {
                arg: "wu * u_pref",
                magnitude: max_wu_up,
            });
        }
        let au = max_a.max(max_wu) * max_u;
        if au > MAX_MAGNITUDE {
            return Err(WlsError::BadlyScaled {
                arg: "A * u_min, A * u_max",
                magnitude: au,
            });
        }
        Ok(())
    }

    /// Residual `d = b - A u`: top `n_v` entries in `dt`, bottom `n_u` in `db`.
    #[inline]
    fn residual(&self, u: &[f64; NU], dt: &mut [f64; NV], db: &mut [f64; NU]) {
        for j in 0..self.n_v {
            let row = &self.a[j];
            let mut acc = self.b[j];
            for i in 0..self.n_u {
                acc -= row[i] * u[i];
            }
            dt[j] = acc;
        }
        for i in 0..self.n_u {
            db[i] = self.wu_up[i] - self.wu[i] * u[i];
        }
    }

    /// The active-set iteration (Haerkegard): from the start point, solve the free subproblem,
    /// step to the nearest bound it crosses (that input joins the working set) or, with no bound
    /// crossed, release the working-set input of the most negative multiplier; optimal when none
    /// is negative.
    #[inline(always)]
    fn solve(&self, p: &WlsProblem<'_>, max_iter: usize) -> Result<WlsSolution, WlsError> {
        let (n_v, n_u) = (self.n_v, self.n_u);
        let (mut u, mut ws) = self.start(p.u_init);
        let mut dt = [0.0; NV];
        let mut db = [0.0; NU];
        let mut rhs = [0.0; NV];
        let mut work = Work {
            x: [0.0; NU],
            c: [0.0; NR],
            q: [[0.0; NR]; NU],
            taus: [0.0; NU],
            order: [0; NR],
        };
        // Anti-cycling: the input released at the last multiplier check, and one that must not
        // be released at the next (it was released and at once blocked again with a zero step:
        // its multiplier's sign was rounding noise).
        let mut last_released = usize::MAX;
        let mut keep = usize::MAX;
        let mut free_buf = [0usize; NU];
        let mut fixed_buf = [0usize; NU];
        let mut iterations = 0;
        let mut converged = false;

        while iterations < max_iter {
            iterations += 1;
            // Free subproblem in the free inputs themselves (not in a step from the current
            // point, which would add the rounding error of the current point's magnitude):
            // min ||A_F u_F - (b - A_B u_B)||, with rows of the fixed inputs' `Wu` dropped.
            // Both index lists ascending, as the loops over all inputs they replace.
            let (mut n_f, mut n_b) = (0, 0);
            for i in 0..n_u {
                if ws[i] == 0 {
                    free_buf[n_f] = i;
                    n_f += 1;
                } else {
                    fixed_buf[n_b] = i;
                    n_b += 1;
                }
            }
            let (free, fixed) = (&free_buf[..n_f], &fixed_buf[..n_b]);
            let rhs_terms2 = self.free_rhs(fixed, &u, &mut rhs);
            self.solve_free(free, &rhs, &self.wu_up, &mut work)?;
            let target = &work.x;

            if let Some((alpha, blocking, side)) = self.nearest_crossing(free, &u, target) {
                let alpha = alpha.clamp(0.0, 1.0);
                for &i in free {
                    u[i] = (u[i] + alpha * (target[i] - u[i])).clamp(self.lo[i], self.hi[i]);
                }
                u[blocking] = if side < 0 {
                    self.lo[blocking]
                } else {
                    self.hi[blocking]
                };
                ws[blocking] = side;
                if alpha == 0.0 && blocking == last_released {
                    keep = blocking;
                }
                last_released = usize::MAX;
                continue;
            }

            // Full move: inside the box by the test above.
            for &i in free {
                u[i] = target[i];
            }
            // Optimal unless an input of the working set that may be released has a negative
            // multiplier; with none (e.g. an empty working set) nothing below is needed.
            if fixed.iter().all(|&i| self.lo[i] == self.hi[i] || i == keep) {
                converged = true;
                break;
            }
            // Residual of the subproblem's exact solution from the factorisation; the fixed
            // inputs' `Wu` rows from the data.
            self.free_residual(free, &rhs, &work, &mut dt, &mut db);
            for &i in fixed {
                db[i] = self.wu_up[i] - self.wu[i] * u[i];
            }
            let release = self.to_release(
                Subproblem {
                    free,
                    fixed,
                    keep,
                    rhs_terms2,
                    work: &work,
                },
                &u,
                &ws,
                &dt,
                &db,
            );
            keep = usize::MAX;
            let Some(release) = release else {
                converged = true;
                break;
            };
            ws[release] = 0;
            last_released = release;
        }

        self.residual(&u, &mut dt, &mut db);
        let cost = sumsq(&dt[..n_v]) + sumsq(&db[..n_u]);
        let saturation = self.saturation(&u, &mut ws, &dt, &db);
        let mut u_out = [0.0; MAX_INPUTS];
        u_out[..n_u].copy_from_slice(&u[..n_u]);
        Ok(WlsSolution {
            u: u_out,
            saturation,
            n_u,
            iterations,
            converged,
            cost,
        })
    }

    /// The start point and its working set (0 free, -1 at the lower bound, +1 at the upper
    /// bound): `u_init` clamped into the box, else the box's midpoint.
    #[inline(always)]
    fn start(&self, u_init: Option<&[f64]>) -> ([f64; NU], [i8; NU]) {
        let n_u = self.n_u;
        let mut u = [0.0; NU];
        let mut ws = [0i8; NU];
        match u_init {
            Some(u0) => {
                for i in 0..n_u {
                    let x = u0[i].clamp(self.lo[i], self.hi[i]);
                    u[i] = x;
                    ws[i] = if x == self.lo[i] {
                        -1
                    } else if x == self.hi[i] {
                        1
                    } else {
                        0
                    };
                }
            }
            None => {
                for i in 0..n_u {
                    // Midpoint without overflow; exact when the bounds are equal.
                    u[i] = (0.5 * self.lo[i] + 0.5 * self.hi[i]).clamp(self.lo[i], self.hi[i]);
                }
            }
        }
        // An input with equal bounds is a constant: always in the working set, never released
        // (its multiplier may have either sign).
        for i in 0..n_u {
            if self.lo[i] == self.hi[i] {
                u[i] = self.lo[i];
                ws[i] = -1;
            }
        }
        (u, ws)
    }

    /// The free subproblem's top right-hand side `b - A_B u_B` into `rhs`; returns the sum of
    /// squares of the magnitudes of the terms that make it up, the scale of its rounding error
    /// (the result may cancel to far less).
    #[inline(always)]
    fn free_rhs(&self, fixed: &[usize], u: &[f64; NU], rhs: &mut [f64; NV]) -> f64 {
        let mut rhs_terms2 = 0.0;
        for j in 0..self.n_v {
            let row = &self.a[j];
            let mut acc = self.b[j];
            let mut mag = self.b[j].abs();
            for &i in fixed {
                acc -= row[i] * u[i];
                mag += (row[i] * u[i]).abs();
            }
            rhs[j] = acc;
            rhs_terms2 += mag * mag;
        }
        rhs_terms2
    }

    /// The nearest bound the move from `u` to `target` would cross: (fraction of the move,
    /// input, side), the smallest fraction, the first input on ties; None if `target` is inside
    /// the box.
    #[inline(always)]
    fn nearest_crossing(
        &self,
        free: &[usize],
        u: &[f64; NU],
        target: &[f64; NU],
    ) -> Option<(f64, usize, i8)> {
        let mut alpha = f64::INFINITY;
        let mut blocking = None;
        for &i in free {
            let (bound, side) = if target[i] < self.lo[i] {
                (self.lo[i], -1)
            } else if target[i] > self.hi[i] {
                (self.hi[i], 1)
            } else {
                continue;
            };
            let t = (bound - u[i]) / (target[i] - u[i]);
            if t < alpha {
                alpha = t;
                blocking = Some((i, side));
            }
        }
        blocking.map(|(i, side)| (alpha, i, side))
    }

    /// The input of the working set to release: of those whose multiplier is negative beyond
    /// its rounding noise, the one of the largest first-order cost decrease; None at the optimum.
    ///
    /// Multipliers lambda_i = s_i A_i^T r of the working set. Rounding noise on lambda_i (first
    /// order, from the row-wise backward error of the factorisation and the direct evaluation of
    /// the fixed inputs' own rows):
    ///   c eps (||A_i|| ||r|| + ||P A_i|| (||d|| + ||A_F|| ||u_F||) + wu_i |Wu u_p - Wu u|_i)
    /// where ||d|| and the last term take the magnitudes of the terms summed, not of the
    /// (possibly cancelled) sums, with c = 4 (n_v + n_u); below minus that it counts as negative.
    /// Of the negative ones, the one with the largest first-order cost decrease
    /// lambda_i^2 / ||P A_i||^2 is released.
    ///
    /// The tolerance is a sum of products of non-negative numbers (or NaN, which never passes
    /// `lambda < -tol`), so `lambda < -tol` implies `lambda < 0`: only a negative lambda_i needs
    /// it, and its norms are computed then (those common to all inputs once). A converged point
    /// with saturated inputs, the usual case, needs none.
    #[inline(always)]
    fn to_release(
        &self,
        sub: Subproblem<'_, NU, NR>,
        u: &[f64; NU],
        ws: &[i8; NU],
        dt: &[f64; NV],
        db: &[f64; NU],
    ) -> Option<usize> {
        let (n_v, n_u) = (self.n_v, self.n_u);
        let rows = (n_v + n_u) as f64;
        let c = MULTIPLIER_TOL_PER_ROW * rows * f64::EPSILON;
        let mut noise: Option<(f64, f64)> = None;
        let mut best = 0.0;
        let mut release = None;
        for &i in sub.fixed {
            if self.lo[i] == self.hi[i] || i == sub.keep {
                continue;
            }
            let mut g = self.wu[i] * db[i];
            for j in 0..n_v {
                g += self.a[j][i] * dt[j];
            }
            let lambda = f64::from(ws[i]) * g;
            if lambda < 0.0 {
                let (r_norm, data_noise) = *noise.get_or_insert_with(|| {
                    let r_norm = (sumsq(&dt[..n_v]) + sumsq(&db[..n_u])).sqrt();
                    let mut d2 = sub.rhs_terms2;
                    let mut af2 = 0.0;
                    let mut x2 = 0.0;
                    for &i in sub.free {
                        d2 += self.wu_up[i] * self.wu_up[i];
                        af2 += self.col_norm2[i];
                        x2 += u[i] * u[i];
                    }
                    // sqrt(d2) + sqrt(af2 x2) <= sqrt(2 (d2 + af2 x2)): one square root.
                    (r_norm, (2.0 * (d2 + af2 * x2)).sqrt())
                });
                let perp = self.perp_norm(i, sub.free.len(), sub.work);
                let tol = c
                    * (self.col_norm2[i].sqrt() * r_norm
                        + perp * data_noise
                        + self.wu[i] * (self.wu_up[i].abs() + (self.wu[i] * u[i]).abs()));
                if lambda < -tol {
                    let score = lambda / perp.max(f64::MIN_POSITIVE);
                    if score < best {
                        best = score;
                        release = Some(i);
                    }
                }
            }
        }
        release
    }

    /// Each input's side at the solution; an input with equal bounds takes the side it presses
    /// against (`A_i^T d > 0`: it would rise). The solution has the full capacity whatever the
    /// work space's; entries from `n_u` on stay `Free`.
    #[inline(always)]
    fn saturation(
        &self,
        u: &[f64; NU],
        ws: &mut [i8; NU],
        dt: &[f64; NV],
        db: &[f64; NU],
    ) -> [Saturation; MAX_INPUTS] {
        let mut saturation = [Saturation::Free; MAX_INPUTS];
        for i in 0..self.n_u {
            if self.lo[i] == self.hi[i] {
                let mut g = self.wu[i] * db[i];
                for j in 0..self.n_v {
                    g += self.a[j][i] * dt[j];
                }
                ws[i] = if g > 0.0 { 1 } else { -1 };
            }
            saturation[i] = match ws[i] {
                -1 => Saturation::Lower,
                1 => Saturation::Upper,
                _ if u[i] <= self.lo[i] => Saturation::Lower,
                _ if u[i] >= self.hi[i] => Saturation::Upper,
                _ => Saturation::Free,
            };
        }
        saturation
    }

    /// Least-squares solution of the free inputs, `min_x ||A_F x - d||`, where `d` has the top
    /// entries `dt` and, for free input `i`, the bottom entry `db[i]` (rows of `A` belonging to
    /// the `Wu` entries of fixed inputs are dropped: they do not depend on `x`). Writes `x_i` to
    /// `work.x[i]` for the free `i`, and keeps the factorisation for [`Self::free_residual`] and
    /// [`Self::perp_norm`]. Fails if the condition estimate
    /// `max|R_kk| / min|R_kk|` exceeds [`MAX_CONDITION`].
    #[inline(always)]
    fn solve_free(
        &self,
        free: &[usize],
        dt: &[f64; NV],
        db: &[f64; NU],
        work: &mut Work<NU, NR>,
    ) -> Result<(), WlsError> {
        // For the small work spaces (the loops' shapes), one copy of the factorisation per
        // number of free inputs: with `free.len()` a constant the compiler unrolls the QR's
        // loops completely (same operations, same order). The general work space keeps one copy.
        if NU <= 4 {
            match free.len() {
                0 => Ok(()),
                1 => self.solve_free_sized(&free[..1], dt, db, work),
                2 => self.solve_free_sized(&free[..2], dt, db, work),
                3 => self.solve_free_sized(&free[..3], dt, db, work),
                4 => self.solve_free_sized(&free[..4], dt, db, work),
                // Not reached (at most `NU` inputs are free); the compiler removes it.
                _ => self.solve_free_sized(free, dt, db, work),
            }
        } else {
            self.solve_free_sized(free, dt, db, work)
        }
    }

    /// [`Self::solve_free`]; inlined into each of its calls so that a constant `free.len()`
    /// reaches the loops.
    #[inline(always)]
    fn solve_free_sized(
        &self,
        free: &[usize],
        dt: &[f64; NV],
        db: &[f64; NU],
        work: &mut Work<NU, NR>,
    ) -> Result<(), WlsError> {
        let Work {
            x: x_out,
            c,
            q,
            taus,
            order,
        } = work;
        let n_f = free.len();
        if n_f == 0 {
            return Ok(());
        }
        let n_v = self.n_v;
        let m = n_v + n_f;

        // Row order by decreasing max-norm over the free columns: stable insertion sort
        // (m <= 16) that moves the keys along with the rows, so no comparison looks a key up
        // through `order`.
        let mut sorted = [0.0f64; NR];
        for r in 0..m {
            let key = if r < n_v {
                let row = &self.a[r];
                free.iter().fold(0.0f64, |k, &i| k.max(row[i].abs()))
            } else {
                self.wu[free[r - n_v]]
            };
            let mut pos = r;
            while pos > 0 && sorted[pos - 1] < key {
                sorted[pos] = sorted[pos - 1];
                order[pos] = order[pos - 1];
                pos -= 1;
            }
            sorted[pos] = key;
            order[pos] = r;
        }

        // Column-major work matrix (column k = free input free[perm[k]]), every entry of its
        // m x n_f block written, and right-hand side; with the columns' squared norms.
        for (c, &r) in c[..m].iter_mut().zip(&order[..m]) {
            *c = if r < n_v { dt[r] } else { db[free[r - n_v]] };
        }
        let mut norm2 = [0.0f64; NU];
        for (k, ((col, &i), n2)) in q.iter_mut().zip(free).zip(&mut norm2).enumerate() {
            let col = &mut col[..m];
            for (x, &r) in col.iter_mut().zip(&order[..m]) {
                *x = if r < n_v {
                    self.a[r][i]
                } else if r - n_v == k {
                    self.wu[i]
                } else {
                    0.0
                };
            }
            *n2 = sumsq(col);
        }

        // Householder QR with column pivoting; R overwrites the upper triangle of q. At step k,
        // `norm2[j]` is the squared norm of column j in rows k..m, computed as the previous
        // step's reflection produced those entries: the same sum in the same order as computing
        // it afresh here, so exact (no downdating of norms, hence no safeguard needed).
        let mut perm = [0usize; NU];
        for (k, p) in perm[..n_f].iter_mut().enumerate() {
            *p = k;
        }
        let mut rdiag = [0.0f64; NU];
        for k in 0..n_f {
            // Pivot: the largest remaining column (the first of equals).
            let mut best = k;
            let mut best_sq = -1.0;
            for (j, &sq) in norm2.iter().enumerate().take(n_f).skip(k) {
                if sq > best_sq {
                    best_sq = sq;
                    best = j;
                }
            }
            if best != k {
                q.swap(k, best);
                perm.swap(k, best);
                norm2.swap(k, best);
            }
            let norm = best_sq.sqrt();
            if norm.is_nan() || norm <= 0.0 {
                return Err(WlsError::IllConditioned {
                    condition_estimate: f64::INFINITY,
                });
            }
            let x0 = q[k][k];
            let alpha = if x0 >= 0.0 { -norm } else { norm };
            let v0 = x0 - alpha;
            // v^T v = 2 norm (norm + |x0|) = -2 alpha v0, no cancellation.
            let tau = -1.0 / (alpha * v0); // 2 / v^T v
            q[k][k] = v0;
            let (head, tail) = q.split_at_mut(k + 1);
            let v = &head[k][k..m];
            for (col, n2) in tail[..n_f - k - 1].iter_mut().zip(&mut norm2[k + 1..n_f]) {
                // `reflect`, with the squares of the new entries below row k summed on the way.
                let col = &mut col[k..m];
                let mut s = 0.0;
                for (a, b) in v.iter().zip(col.iter()) {
                    s += a * b;
                }
                let f = s * tau;
                col[0] -= f * v[0];
                let mut sq = 0.0;
                for (a, b) in v[1..].iter().zip(col[1..].iter_mut()) {
                    *b -= f * a;
                    sq += *b * *b;
                }
                *n2 = sq;
            }
            reflect(v, tau, &mut c[k..m]);
            rdiag[k] = alpha;
            taus[k] = tau;
        }

        let mut rmax = 0.0f64;
        let mut rmin = f64::INFINITY;
        for r in &rdiag[..n_f] {
            rmax = rmax.max(r.abs());
            rmin = rmin.min(r.abs());
        }
        let kappa = rmax / rmin;
        if kappa.is_nan() || kappa > MAX_CONDITION {
            return Err(WlsError::IllConditioned {
                condition_estimate: kappa,
            });
        }

        // Back substitution R x = c; x_out[free[perm[k]]] = x[k].
        let mut x = [0.0f64; NU];
        for k in (0..n_f).rev() {
            let mut acc = c[k];
            for j in k + 1..n_f {
                acc -= q[j][k] * x[j];
            }
            x[k] = acc / rdiag[k];
        }
        for k in 0..n_f {
            let xi = x[k];
            if !xi.is_finite() {
                return Err(WlsError::IllConditioned {
                    condition_estimate: kappa,
                });
            }
            x_out[free[perm[k]]] = xi;
        }

        Ok(())
    }

    /// Residual `d - A_F x` of the last [`Self::solve_free`] (`rhs` the top entries of its `d`):
    /// top rows into `dt`, the free inputs' bottom rows into `db`. Computed as `Q [0; c_2]`,
    /// applying the reflections in reverse. Unlike `b - A u` evaluated afterwards, this does not
    /// cancel in the heavy rows (their residual is O(1/sqrt(gamma)) while `b` there is
    /// O(sqrt(gamma))): it keeps the row-wise accuracy of the factorisation, which is what makes
    /// the multipliers trustworthy at gamma = 1e10. Only the multiplier check needs it, so it is
    /// not part of every solve.
    #[inline(always)]
    fn free_residual(
        &self,
        free: &[usize],
        rhs: &[f64; NV],
        work: &Work<NU, NR>,
        dt: &mut [f64; NV],
        db: &mut [f64; NU],
    ) {
        // One copy per number of free inputs for the small work spaces, as in `solve_free`.
        if NU <= 4 {
            match free.len() {
                1 => self.free_residual_sized(&free[..1], rhs, work, dt, db),
                2 => self.free_residual_sized(&free[..2], rhs, work, dt, db),
                3 => self.free_residual_sized(&free[..3], rhs, work, dt, db),
                4 => self.free_residual_sized(&free[..4], rhs, work, dt, db),
                _ => self.free_residual_sized(free, rhs, work, dt, db),
            }
        } else {
            self.free_residual_sized(free, rhs, work, dt, db)
        }
    }

    #[inline(always)]
    fn free_residual_sized(
        &self,
        free: &[usize],
        rhs: &[f64; NV],
        work: &Work<NU, NR>,
        dt: &mut [f64; NV],
        db: &mut [f64; NU],
    ) {
        let (n_v, n_f) = (self.n_v, free.len());
        if n_f == 0 {
            dt[..n_v].copy_from_slice(&rhs[..n_v]);
            return;
        }
        let m = n_v + n_f;
        let mut w = [0.0f64; NR];
        w[n_f..m].copy_from_slice(&work.c[n_f..m]);
        for k in (0..n_f).rev() {
            reflect(&work.q[k][k..m], work.taus[k], &mut w[k..m]);
        }
        for (&w, &r) in w[..m].iter().zip(&work.order[..m]) {
            if r < n_v {
                dt[r] = w;
            } else {
                db[free[r - n_v]] = w;
            }
        }
    }

    /// For an input `i` in the working set, `||P A_i||`: the part of column `i` of `A` outside
    /// the span of the free columns (the factorisation's `Q^T A_i` below row `n_f`, and the
    /// input's own `Wu` row, which no free column touches). It scales how far releasing `i` can
    /// lower the cost (`lambda_i^2 / ||P A_i||^2` to first order) and how much rounding noise
    /// the data put on `lambda_i`. `work` holds the factorisation of the `n_f` free columns.
    fn perp_norm(&self, i: usize, n_f: usize, work: &Work<NU, NR>) -> f64 {
        let n_v = self.n_v;
        let m = n_v + n_f;
        let mut y = [0.0f64; NR];
        if n_f == 0 {
            for j in 0..n_v {
                y[j] = self.a[j][i];
            }
        } else {
            for (y, &r) in y[..m].iter_mut().zip(&work.order[..m]) {
                if r < n_v {
                    *y = self.a[r][i];
                }
            }
            for k in 0..n_f {
                reflect(&work.q[k][k..m], work.taus[k], &mut y[k..m]);
            }
        }
        (sumsq(&y[n_f..m]) + self.wu[i] * self.wu[i]).sqrt()
    }
}

/// Applies the Householder reflection `I - tau v v^T` to `x` (as long as `v`).
#[inline]
fn reflect(v: &[f64], tau: f64, x: &mut [f64]) {
    let mut s = 0.0;
    for (a, b) in v.iter().zip(x.iter()) {
        s += a * b;
    }
    let f = s * tau;
    for (a, b) in v.iter().zip(x.iter_mut()) {
        *b -= f * a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(clippy::too_many_arguments)]
    fn problem<'a>(
        g: &'a [f64],
        n_v: usize,
        n_u: usize,
        v: &'a [f64],
        u_min: &'a [f64],
        u_max: &'a [f64],
        wv: &'a [f64],
        wu: &'a [f64],
        u_pref: &'a [f64],
    ) -> WlsProblem<'a> {
        WlsProblem {
            g,
            n_v,
            n_u,
            v,
            u_min,
            u_max,
            wv,
            wu,
            u_pref,
            u_init: None,
        }
    }

    #[test]
    fn scalar_matches_closed_form() {
        // min (u - 1)^2 + gamma (2 u - 3)^2  ->  u = (1 + 6 gamma) / (1 + 4 gamma).
        for gamma in [1e-3, 1.0, 1e6, 1e10] {
            let p = problem(
                &[2.0],
                1,
                1,
                &[3.0],
                &[-10.0],
                &[10.0],
                &[1.0],
                &[1.0],
                &[1.0],
            );
            let s = wls_alloc(
                &p,
                &WlsSettings {
                    gamma,
                    max_iter: 10,
                },
            )
            .unwrap();
            let expect = (1.0 + 6.0 * gamma) / (1.0 + 4.0 * gamma);
            assert!(
                (s.u()[0] - expect).abs() <= 4.0 * f64::EPSILON * expect,
                "{gamma}"
            );
            assert!(s.converged);
            assert_eq!(s.saturation(), &[Saturation::Free]);
        }
    }

    #[test]
    fn scalar_saturates_at_upper_bound() {
        let p = problem(
            &[2.0],
            1,
            1,
            &[3.0],
            &[-1.0],
            &[1.0],
            &[1.0],
            &[1.0],
            &[0.0],
        );
        let s = wls_alloc(&p, &WlsSettings::default()).unwrap();
        assert_eq!(s.u(), &[1.0]);
        assert_eq!(s.saturation(), &[Saturation::Upper]);
        assert!(s.converged);
        // From the optimum as a warm start: one iteration confirms it.
        let p = WlsProblem {
            u_init: Some(&[5.0]),
            ..p
        };
        let s = wls_alloc(&p, &WlsSettings::default()).unwrap();
        assert_eq!((s.u()[0], s.iterations, s.converged), (1.0, 1, true));
    }

    #[test]
    fn empty_problem() {
        let p = problem(&[], 0, 0, &[], &[], &[], &[], &[], &[]);
        let s = wls_alloc(&p, &WlsSettings::default()).unwrap();
        assert!(s.u().is_empty() && s.converged && s.cost == 0.0);
        // No objectives: u = clip(u_pref).
        let p = problem(
            &[],
            0,
            2,
            &[],
            &[-1.0, -1.0],
            &[1.0, 1.0],
            &[],
            &[1.0, 3.0],
            &[0.5, 7.0],
        );
        let s = wls_alloc(&p, &WlsSettings::default()).unwrap();
        assert_eq!(s.u(), &[0.5, 1.0]);
    }

    #[test]
    fn qr_solves_known_least_squares() {
        // Free subproblem of a 2 x 2 with everything free, checked against the normal equations
        // solved by hand: A = [[1, 2], [3, 4], [1, 0], [0, 1]], d = [1, 2, 0, 0].
        let p = problem(
            &[1.0, 2.0, 3.0, 4.0],
            2,
            2,
            &[1.0, 2.0],
            &[-1e9, -1e9],
            &[1e9, 1e9],
            &[1.0, 1.0],
            &[1.0, 1.0],
            &[0.0, 0.0],
        );
        let s = wls_alloc(
            &p,
            &WlsSettings {
                gamma: 1.0,
                max_iter: 5,
            },
        )
        .unwrap();
        // A^T A = [[11, 14], [14, 21]], A^T d = [7, 10]; det = 35.
        let expect = [
            (21.0 * 7.0 - 14.0 * 10.0) / 35.0,
            (11.0 * 10.0 - 14.0 * 7.0) / 35.0,
        ];
        for (got, want) in s.u().iter().zip(expect) {
            assert!((got - want).abs() < 1e-15, "{:?}", s.u());
        }
        assert_eq!(s.iterations, 1);
    }

    #[test]
    fn one_pass_screen_reports_as_the_checks_in_turn() {
        // Several faults at once: the first argument in check order is named (g, v, u_min,
        // u_max, wv, wu, u_pref, u_init; then inverted bounds; then weights).
        let g = [1.0, f64::NAN, 0.5, 1.0];
        let p = WlsProblem {
            u_init: Some(&[f64::INFINITY, 0.0]),
            ..problem(
                &g,
                2,
                2,
                &[0.0, f64::NAN],
                &[2.0, -1.0],
                &[1.0, 1.0],
                &[0.0, 1.0],
                &[1.0, -1.0],
                &[f64::NAN, 0.0],
            )
        };
        let s = WlsSettings::default();
        let e = |p: &WlsProblem<'_>| wls_alloc(p, &s).unwrap_err();
        assert!(matches!(
            e(&p),
            WlsError::NonFinite {
                arg: "g",
                index: 1,
                ..
            }
        ));
        let p = WlsProblem { g: &[1.0; 4], ..p };
        assert!(matches!(e(&p), WlsError::NonFinite { arg: "v", .. }));
        let p = WlsProblem { v: &[0.0; 2], ..p };
        assert!(matches!(e(&p), WlsError::NonFinite { arg: "u_pref", .. }));
        let p = WlsProblem {
            u_pref: &[0.0; 2],
            ..p
        };
        assert!(matches!(e(&p), WlsError::NonFinite { arg: "u_init", .. }));
        let p = WlsProblem { u_init: None, ..p };
        assert!(matches!(e(&p), WlsError::InvertedBounds { index: 0, .. }));
        let p = WlsProblem {
            u_min: &[-1.0; 2],
            ..p
        };
        assert!(matches!(
            e(&p),
            WlsError::NonPositiveWeight { arg: "wv", .. }
        ));
        let p = WlsProblem { wv: &[1.0; 2], ..p };
        assert!(matches!(
            e(&p),
            WlsError::NonPositiveWeight {
                arg: "wu",
                index: 1,
                ..
            }
        ));
        // Finite data whose sum in the screen overflows is still only finite data: here
        // rejected for its scale, not as non-finite.
        let p = problem(
            &[1.0],
            1,
            1,
            &[0.0],
            &[1.5e308],
            &[1.7e308],
            &[1.0],
            &[1.0],
            &[1.6e308],
        );
        assert!(matches!(e(&p), WlsError::BadlyScaled { .. }));
    }

    #[test]
    fn fixed_shape_paths_match_the_general_path_bit_for_bit() {
        // The 3 x 3 and 3 x 4 copies against the general work space on random problems (some
        // bounds collapsed or cut so that inputs saturate, warm and cold starts): identical bits
        // in u, cost, saturation, iterations, or the same error.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let s = WlsSettings::default();
        for n_u in [3, 4] {
            for case in 0..2000 {
                let g: Vec<f64> = (0..3 * n_u).map(|_| 10.0 * rnd()).collect();
                let v: Vec<f64> = (0..3).map(|_| 30.0 * rnd()).collect();
                let wv: Vec<f64> = (0..3).map(|_| 1.5 + rnd()).collect();
                let wu: Vec<f64> = (0..n_u).map(|_| 1.5 + rnd()).collect();
                let mut u_min: Vec<f64> = (0..n_u).map(|_| -0.5 + 0.4 * rnd()).collect();
                let u_max: Vec<f64> = (0..n_u).map(|_| 0.5 + 0.4 * rnd()).collect();
                if case % 7 == 0 {
                    u_min[case % n_u] = u_max[case % n_u];
                }
                let u_pref: Vec<f64> = (0..n_u).map(|_| 0.3 * rnd()).collect();
                let u0: Vec<f64> = (0..n_u).map(|_| rnd()).collect();
                let p = WlsProblem {
                    u_init: if case % 2 == 0 { Some(&u0) } else { None },
                    ..problem(&g, 3, n_u, &v, &u_min, &u_max, &wv, &wu, &u_pref)
                };
                let general = alloc::<MAX_OBJECTIVES, MAX_INPUTS, MAX_ROWS>(&p, &s, 3, n_u);
                let fixed = wls_alloc(&p, &s);
                match (general, fixed) {
                    (Ok(a), Ok(b)) => {
                        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(a.u()), bits(b.u()), "{n_u} {case}");
                        assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "{n_u} {case}");
                        assert_eq!(a, b, "{n_u} {case}");
                    }
                    (a, b) => assert_eq!(a, b, "{n_u} {case}"),
                }
            }
        }
    }

    #[test]
    fn error_messages_name_the_argument() {
        let e = WlsError::NonPositiveWeight {
            arg: "wu",
            index: 2,
            value: 0.0,
        };
        assert!(e.to_string().contains("`wu[2]`"));
        let e = WlsError::InvertedBounds {
            index: 1,
            u_min: 2.0,
            u_max: 1.0,
        };
        assert!(e.to_string().contains("`u_min[1]`"));
        let e = WlsError::IllConditioned {
            condition_estimate: 1e20,
        };
        assert!(e.to_string().contains("singular"));
    }
}
