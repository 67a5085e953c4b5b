//! Dryden turbulence, MIL-F-8785C (sec. 3.7.2) / MIL-HDBK-1797 forms, for a fixed step `dt`.
//!
//! Spectra (spatial frequency Omega, one-sided; L the length scale, sigma the intensity, b span):
//! * `Phi_u = sigma^2 (2L/pi) / (1 + (L Omega)^2)`: transfer function `sqrt(2L/(pi V)) / (1 + T s)`
//!   with `T = L/V`. Realised exactly as the AR(1) process `u' = a u + sqrt(1-a^2) n`,
//!   `a = exp(-dt/T)` (variance sigma^2, correlation `exp(-V tau / L)`).
//! * `Phi_v = Phi_w = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2`: transfer function
//!   `(1 + sqrt3 T s) / (1 + T s)^2` = `sqrt3 / (1 + T s) + (1 - sqrt3) / (1 + T s)^2`, realised as
//!   two cascaded lags (the first exact AR(1), the second driven by it, zero-order hold) whose
//!   output is normalised by its exact discrete stationary variance (closed-form Lyapunov
//!   solution), so the variance is sigma^2 exactly and the correlation that of Dryden to O(dt/T).
//! * Rotary gusts, the wing span entering because the scale L is not large against it:
//!   `p_g`: `Phi_p = sigma^2/L * 0.8 (pi L / (4b))^(1/3) / (1 + (4b Omega/pi)^2)`, a first-order
//!   process with time constant `4b/(pi V)` and variance
//!   `sigma_p^2 = sigma^2 * 0.8 pi^2 / (8 b L) * (pi L/(4b))^(1/3)` (integral of Phi_p).
//!   `q_g = -(s/V) / (1 + (4b/(pi V)) s) w_g` and `r_g = (s/V) / (1 + (3b/(pi V)) s) v_g`,
//!   i.e. `q_g = -pi/(4b) (w_g - lowpass(w_g))`, `r_g = pi/(3b) (v_g - lowpass(v_g))`: the
//!   signs of MIL-HDBK-1797 (MIL-F-8785C prints the opposite ones, for gust rates added to the
//!   body's). These are the air's rotation in Etkin's sense (q = -dw/dx, r = dv/dx, which the
//!   plant subtracts from the body's rates): in frozen turbulence the nose meets the gust x/V
//!   before the centre of gravity, so dw/dx = (1/V) dw_g/dt.
//!
//! * The wing feels the span average of `u_g` and `w_g`, not their value at one point: with the
//!   scale L not large against the span b, [`span_average_factor`] (about 0.52 at L = 0.3 m,
//!   b = 1.1 m) scales their intensity where the plant applies them. The generator's own output
//!   stays the point gust of the spectra above.
//!
//! Axes as in the MIL spec: body axes, x forward (along the airspeed), y right, z down; rotation
//! about those axes. The states are kept at unit intensity and scaled by the `sigma` of each
//! step, so the intensity can follow the aircraft through the regions of the mean model.
//! Coefficients depend on the airspeed; they are recomputed when it changes by more than 0.5 %.

use crate::params::TurbulenceParams;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::PI;

/// Gust in body axes (x forward, y right, z down).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gust {
    /// (u_g, v_g, w_g), m/s.
    pub velocity: [f64; 3],
    /// (p_g, q_g, r_g), rad/s.
    pub rotation: [f64; 3],
}

#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Coeffs {
    airspeed: f64,
    a: f64,
    sa: f64,
    a_p: f64,
    sa_p: f64,
    a_q: f64,
    a_r: f64,
    /// Normalisation of the two-lag output sqrt3 x1 + (1 - sqrt3) x2.
    k_lat: f64,
}

/// The standard deviation of the average of a gust component transverse to the span (u or w)
/// over a span `b`, relative to its value at a point: the variance of the spatial mean of a
/// homogeneous field, `rho = (2/b^2) int_0^b (b - r) g(r) dr`, with Dryden's transverse correlation
/// `g(r) = (1 - r/(2L)) exp(-r/L)` (the correlation of the `Phi_v = Phi_w` form above). With
/// `x = b/L` the integral is closed: `rho = 2 I(x) / x^2`,
/// `I = x (1 - e^-x) - (1 + x/2)(1 - (1 + x) e^-x) + 1 - (1 + x + x^2/2) e^-x`. Tends to 1 as
/// `L >> b` (the MIL forms' own assumption) and to `sqrt(L/b)` scaling as `L << b`. A scale on
/// the intensity only: the averaged gust is also smoother in time than the point gust, which this
/// leaves out.
pub fn span_average_factor(span_m: f64, length_m: f64) -> f64 {
    let x = span_m / length_m;
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    if x < 1e-3 {
        // rho = 1 - x^2/4 + O(x^3) (the closed form cancels here).
        return (1.0 - 0.25 * x * x).sqrt();
    }
    let e = (-x).exp();
    let i =
        x * (1.0 - e) - (1.0 + 0.5 * x) * (1.0 - (1.0 + x) * e) + 1.0 - (1.0 + x + 0.5 * x * x) * e;
    (2.0 * i / (x * x)).max(0.0).sqrt()
}

/// Seeded Dryden gust generator; same seed, same sequence, bit for bit.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Dryden {
    rng: Xoshiro256PlusPlus,
    dt: f64,
    span: f64,
    length: f64,
    k_p: f64,
    c: Coeffs,
    fresh: bool,
    u: f64,
    v: [f64; 2],
    w: [f64; 2],
    p: f64,
    v_lp: f64,
    w_lp: f64,
}

const SQRT3: f64 = 1.732_050_807_568_877_2;

impl Dryden {
    pub fn new(seed: u64, params: &TurbulenceParams, dt_s: f64, span_m: f64) -> Self {
        let length = params.length_scale_m.max(1e-3);
        let span = span_m.max(1e-3);
        let k_p = (0.8 * PI * PI / (8.0 * span * length)).sqrt()
            * (PI * length / (4.0 * span)).powf(1.0 / 6.0);
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            dt: dt_s,
            span,
            length,
            k_p,
            c: Coeffs::default(),
            fresh: true,
            u: 0.0,
            v: [0.0; 2],
            w: [0.0; 2],
            p: 0.0,
            v_lp: 0.0,
            w_lp: 0.0,
        }
    }

    /// Restart the sequence from `seed` (as if new).
    pub fn reset(&mut self, seed: u64) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        self.fresh = true;
        self.c = Coeffs::default();
    }

    fn coeffs(&mut self, v: f64) {
        let a = (-self.dt * v / self.length).exp();
        let p12 = a / (1.0 + a);
        let p22 = (2.0 * a * (1.0 - a) * p12 + (1.0 - a) * (1.0 - a)) / (1.0 - a * a);
        let (c1, c2) = (SQRT3, 1.0 - SQRT3);
        let var = c1 * c1 + 2.0 * c1 * c2 * p12 + c2 * c2 * p22;
        let a_p = (-self.dt * PI * v / (4.0 * self.span)).exp();
        self.c = Coeffs {
            airspeed: v,
            a,
            sa: (1.0 - a * a).sqrt(),
            a_p,
            sa_p: (1.0 - a_p * a_p).sqrt(),
            a_q: a_p,
            a_r: (-self.dt * PI * v / (3.0 * self.span)).exp(),
            k_lat: 1.0 / var.sqrt(),
        };
    }

    #[inline]
    fn n(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Advance one step `dt` at `airspeed_mps` with intensity `sigma_mps` (same on all axes).
    #[inline]
    pub fn step(&mut self, airspeed_mps: f64, sigma_mps: f64) -> Gust {
        let v = if airspeed_mps.is_finite() {
            airspeed_mps.max(0.5)
        } else {
            0.5
        };
        if (v - self.c.airspeed).abs() > 0.005 * self.c.airspeed || self.c.airspeed == 0.0 {
            self.coeffs(v);
        }
        if self.fresh {
            // Start in the stationary state (approximately for the second lag).
            self.fresh = false;
            self.u = self.n();
            self.v = [self.n(), 0.0];
            self.v[1] = self.v[0];
            self.w = [self.n(), 0.0];
            self.w[1] = self.w[0];
            self.p = self.n();
            self.v_lp = 0.0;
            self.w_lp = 0.0;
        }
        let c = self.c;
        let (n1, n2, n3, n4) = (self.n(), self.n(), self.n(), self.n());
        self.u = c.a * self.u + c.sa * n1;
        self.v = [
            c.a * self.v[0] + c.sa * n2,
            c.a * self.v[1] + (1.0 - c.a) * self.v[0],
        ];
        self.w = [
            c.a * self.w[0] + c.sa * n3,
            c.a * self.w[1] + (1.0 - c.a) * self.w[0],
        ];
        self.p = c.a_p * self.p + c.sa_p * n4;
        let vg = c.k_lat * (SQRT3 * self.v[0] + (1.0 - SQRT3) * self.v[1]);
        let wg = c.k_lat * (SQRT3 * self.w[0] + (1.0 - SQRT3) * self.w[1]);
        self.v_lp += (1.0 - c.a_r) * (vg - self.v_lp);
        self.w_lp += (1.0 - c.a_q) * (wg - self.w_lp);
        let s = if sigma_mps.is_finite() {
            sigma_mps.max(0.0)
        } else {
            0.0
        };
        Gust {
            velocity: [s * self.u, s * vg, s * wg],
            rotation: [
                s * self.k_p * self.p,
                -s * PI / (4.0 * self.span) * (wg - self.w_lp),
                s * PI / (3.0 * self.span) * (vg - self.v_lp),
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(l: f64) -> TurbulenceParams {
        TurbulenceParams {
            ti_core: 0.005,
            ti_ramp: 0.02,
            ti_mixing: 0.14,
            ti_separated: 0.14,
            ramp_layer_m: 0.3,
            ramp_wake_decay_m: 1.0,
            length_scale_m: l,
        }
    }

    /// Variance and integral length (V times the integral of the normalised autocorrelation,
    /// to a lag of 8 L/V, where the Dryden correlations are below 1e-3).
    fn stats(x: &[f64], dt: f64, v: f64, l: f64) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n;
        let mut integral = 0.0;
        for lag in 0..(8.0 * l / v / dt) as usize {
            let c: f64 = (0..x.len() - lag)
                .map(|k| (x[k] - m) * (x[k + lag] - m))
                .sum::<f64>()
                / (x.len() - lag) as f64
                / var;
            integral += if lag == 0 { 0.5 * c } else { c } * dt;
        }
        (var, integral * v)
    }

    #[test]
    fn variance_and_length_scale_match_dryden() {
        let (dt, v, sigma, l) = (0.002, 8.5, 0.4, 0.3);
        let mut d = Dryden::new(7, &params(l), dt, 1.1);
        let n = 600_000; // 1200 s, ~34000 correlation times L/V
        let (mut u, mut w) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            let g = d.step(v, sigma);
            u.push(g.velocity[0]);
            w.push(g.velocity[2]);
        }
        let (vu, lu) = stats(&u, dt, v, l);
        let (vw, lw) = stats(&w, dt, v, l);
        // Sampling error of the variance ~ sqrt(2 T_int / T) ~ 1 %; allow 4 %.
        assert!(
            (vu.sqrt() / sigma - 1.0).abs() < 0.04,
            "sigma_u {}",
            vu.sqrt()
        );
        assert!(
            (vw.sqrt() / sigma - 1.0).abs() < 0.04,
            "sigma_w {}",
            vw.sqrt()
        );
        // Integral scales: L for u; L/2 for v and w (R = (1 - xi/2L) exp(-xi/L)).
        assert!((lu / l - 1.0).abs() < 0.1, "L_u {lu}");
        assert!((lw / (0.5 * l) - 1.0).abs() < 0.15, "L_w {lw}");
    }

    /// The closed form against the double integral over the span done numerically (the mean
    /// of g(|y1 - y2|) over the span squared, midpoint rule), and its limits.
    #[test]
    fn span_average_factor_is_the_variance_of_the_span_mean() {
        for (b, l) in [(1.1, 0.3), (1.1, 0.1), (1.1, 0.5), (1.1, 3.0), (2.0, 0.05)] {
            let n = 2000;
            let h = b / n as f64;
            let g = |r: f64| (1.0 - r / (2.0 * l)) * (-r / l).exp();
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    sum += g(((i as f64 - j as f64) * h).abs());
                }
            }
            let numeric = (sum / (n * n) as f64).sqrt();
            let closed = span_average_factor(b, l);
            assert!(
                (closed - numeric).abs() < 2e-3,
                "b {b}, L {l}: {closed} vs {numeric}"
            );
        }
        assert!((span_average_factor(1.1, 0.3) - 0.5155).abs() < 1e-3);
        assert!((span_average_factor(1.1, 1e4) - 1.0).abs() < 1e-4);
        assert!((span_average_factor(1e-6, 0.3) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn rotary_gust_intensity_follows_the_spec() {
        let (dt, v, sigma, l, b) = (0.002, 9.0, 0.5, 0.3, 1.1);
        let mut d = Dryden::new(3, &params(l), dt, b);
        let n = 400_000;
        let p: Vec<f64> = (0..n).map(|_| d.step(v, sigma).rotation[0]).collect();
        let sp = (p.iter().map(|a| a * a).sum::<f64>() / n as f64).sqrt();
        let expect =
            sigma * (0.8 * PI * PI / (8.0 * b * l)).sqrt() * (PI * l / (4.0 * b)).powf(1.0 / 6.0);
        assert!((sp / expect - 1.0).abs() < 0.05, "{sp} vs {expect}");
    }

    /// The pitch and yaw gusts are the air's rotation as the plant uses it (Etkin: q = -dw/dx,
    /// r = dv/dx): in frozen turbulence dw/dx = (1/V) dw/dt, so q_g follows -(1/V) dw_g/dt and
    /// r_g follows +(1/V) dv_g/dt, both seen through the spec's smoothing over the airframe (a lag
    /// of 4b/(pi V) and 3b/(pi V)), here applied to the gust velocities independently.
    #[test]
    fn pitch_and_yaw_gusts_are_the_air_s_rotation_in_frozen_turbulence() {
        let (dt, v, sigma, l, b) = (0.002, 9.0, 0.5, 0.3, 1.1);
        let mut d = Dryden::new(5, &params(l), dt, b);
        let g: Vec<Gust> = (0..200_000).map(|_| d.step(v, sigma)).collect();
        let corr = |x: &[f64], y: &[f64]| {
            let n = x.len() as f64;
            let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
            let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
            let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
            let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
            sxy / (sxx * syy).sqrt()
        };
        let smooth = |x: Vec<f64>, tau: f64| -> Vec<f64> {
            let k = dt / (tau + dt);
            let mut y = 0.0;
            x.iter()
                .map(|a| {
                    y += k * (a - y);
                    y
                })
                .collect()
        };
        let w = smooth(
            g.iter().map(|s| s.velocity[2]).collect(),
            4.0 * b / (PI * v),
        );
        let vy = smooth(
            g.iter().map(|s| s.velocity[1]).collect(),
            3.0 * b / (PI * v),
        );
        let ks = 1..g.len() - 1;
        let q_air: Vec<f64> = ks
            .clone()
            .map(|k| -(w[k + 1] - w[k - 1]) / (2.0 * dt * v))
            .collect();
        let r_air: Vec<f64> = ks
            .clone()
            .map(|k| (vy[k + 1] - vy[k - 1]) / (2.0 * dt * v))
            .collect();
        let q_g: Vec<f64> = ks.clone().map(|k| g[k].rotation[1]).collect();
        let r_g: Vec<f64> = ks.map(|k| g[k].rotation[2]).collect();
        let (cq, cr) = (corr(&q_g, &q_air), corr(&r_g, &r_air));
        println!("corr(q_g, -dw/dt / V) = {cq:.3}, corr(r_g, dv/dt / V) = {cr:.3}");
        // The sign is the physics (the opposite convention gives -0.98); not 1 because the
        // gusts' own discretisation differs from this smoothing by O(dt).
        assert!(cq > 0.9 && cr > 0.9, "q {cq}, r {cr}");
    }

    #[test]
    fn same_seed_same_sequence_and_reset() {
        let p = params(0.3);
        let mut a = Dryden::new(42, &p, 0.002, 1.1);
        let mut b = Dryden::new(42, &p, 0.002, 1.1);
        let mut c = Dryden::new(43, &p, 0.002, 1.1);
        let sa: Vec<Gust> = (0..1000)
            .map(|k| a.step(8.0 + 0.001 * k as f64, 0.1))
            .collect();
        let sb: Vec<Gust> = (0..1000)
            .map(|k| b.step(8.0 + 0.001 * k as f64, 0.1))
            .collect();
        assert_eq!(sa, sb);
        assert_ne!(sa[10], c.step(8.0, 0.1));
        a.reset(42);
        assert_eq!(a.step(8.0, 0.1), sa[0]);
        // Zero intensity, zero gust; NaN inputs stay finite.
        let g = b.step(f64::NAN, f64::NAN);
        assert!(g.velocity.iter().chain(&g.rotation).all(|v| v.is_finite()));
    }
}
