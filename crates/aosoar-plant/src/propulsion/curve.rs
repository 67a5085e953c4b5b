//! The propulsion as one curve (the `curve` model): thrust and torque of the 8.5x4 in propeller
//! against throttle and airspeed, the rotor speed proportional to the throttle, and the
//! windmilling drag of the idle rotor (paper, Sec. III-C: the sink rate rises
//! sharply near 9.8 m/s because the non-folding propeller starts windmilling). The idle rotor's
//! windmilling drag is `1/2 rho V^2 (pi D^2/4) cd_windmill` above the onset airspeed.
//!
//! Thrust `T = rho n^2 D^4 C_T(J)`, torque `Q = rho n^2 D^5 C_Q(J)`, advance ratio `J = V/(n D)`
//! (McCormick, "Aerodynamics, Aeronautics and Flight Mechanics", ch. 6), with
//! `C_T = C_T0 (1 - (J/J_0)^2)` and `C_Q = C_Q0 (1 - (J/J_0)^2)^e`. The torque falls more slowly
//! than the thrust (the blades' profile drag stays): with e = 1/2 the efficiency
//! `eta = J C_T / (2 pi C_Q)` is `(C_T0 / 2 pi C_Q0) J sqrt(1 - (J/J_0)^2)`, zero at J = 0 and
//! J_0 with its peak at J_0 / sqrt 2, where small fixed-pitch propellers peak. (With e = 1, the
//! thrust's shape, eta would grow linearly to J_0 and pass 1.) The thrust line is the body x axis
//! through the centre of gravity.

use serde::Deserialize;

/// `[propulsion.curve]` of `configs/aircraft.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveParams {
    pub ct0: f64,
    pub j_zero_thrust: f64,
    pub cq0: f64,
    /// Torque `C_Q = cq0 (1 - (J/J_0)^2)^e`, e this: it falls more slowly than the thrust, so the
    /// efficiency `J C_T / (2 pi C_Q)` stays below 1.
    pub cq_shape_exponent: f64,
    pub max_rev_per_s: f64,
    /// The ESC's start threshold, %: below it the motor is off (the rotor windmills freely);
    /// above it the rotor speed rises linearly to `max_rev_per_s` at 100 %. 0: none.
    #[serde(default)]
    pub esc_start_throttle_pct: f64,
    pub windmill_onset_mps: f64,
    pub windmill_onset_width_mps: f64,
    pub cd_windmill: f64,
    /// The windmilling drag left at rotor speed n is `(1 - (n/n0)^a)^b`, a and b these two.
    pub windmill_unload_speed_exponent: f64,
    pub windmill_unload_exponent: f64,
}

/// A curve model with the propeller's diameter (m).
#[derive(Debug, Clone, PartialEq)]
pub struct PropulsionParams {
    pub diameter_m: f64,
    pub curve: CurveParams,
}

/// Smooth 0 -> 1 step of the windmilling onset (tanh, centred on the onset airspeed).
pub fn windmill_onset(p: &CurveParams, airspeed_mps: f64) -> f64 {
    let x = (airspeed_mps - p.windmill_onset_mps) / p.windmill_onset_width_mps;
    // Beyond |x| = 10 the step is flat to 2e-9: skip the transcendental on the hot path.
    if x > 10.0 {
        1.0
    } else if x < -10.0 {
        0.0
    } else {
        // 0.5 (1 + tanh x) as the logistic 1 / (1 + e^{-2x}): the same step, one `exp` instead
        // of a `tanh` (half the time).
        1.0 / (1.0 + (-2.0 * x).exp())
    }
}

/// `x^e` for x >= 0, with the small exponents the configs use taken without `powf`
/// (a libm call of ~20 ns, on the plant's hot path four times a tick).
#[inline]
fn pow(x: f64, e: f64) -> f64 {
    if e == 0.5 {
        x.sqrt()
    } else if e == 1.0 {
        x
    } else if e == 2.0 {
        x * x
    } else if e == 3.0 {
        x * x * x
    } else {
        x.powf(e)
    }
}

/// Propeller force along body x (N, negative = drag) and its reaction torque about body x (N m)
/// for the motor's current throttle fraction (0..1) and the axial airspeed (m/s).
pub fn propeller(
    p: &PropulsionParams,
    rho: f64,
    throttle: f64,
    axial_airspeed_mps: f64,
) -> (f64, f64) {
    CurvePropeller::new(p, rho).thrust_torque(throttle, axial_airspeed_mps)
}

/// The propeller of one aircraft in air of one density, with the products of constants that
/// `propeller` needs taken once (the plant keeps one per flight and evaluates it four times a
/// tick).
#[derive(Debug, Clone)]
pub struct CurvePropeller {
    p: CurveParams,
    /// J_0 D: the advance per revolution at zero thrust, m.
    j0_d: f64,
    /// rho D^4 C_T0 and rho D^5 C_Q0: thrust and torque per (rev/s)^2 at J = 0.
    thrust_per_n2: f64,
    torque_per_n2: f64,
    /// 1/2 rho (pi D^2/4) cd_windmill: the idle rotor's drag per airspeed squared, kg/m.
    windmill_drag_per_v2: f64,
    /// The ESC's start threshold as a throttle fraction, and the rotor speed per throttle
    /// fraction above it, rev/s.
    esc_start: f64,
    rev_per_s_per_throttle: f64,
}

impl CurvePropeller {
    pub fn new(p: &PropulsionParams, rho: f64) -> Self {
        let d = p.diameter_m;
        let p = &p.curve;
        let disk_area = std::f64::consts::PI * d * d / 4.0;
        Self {
            p: p.clone(),
            j0_d: p.j_zero_thrust * d,
            thrust_per_n2: rho * d.powi(4) * p.ct0,
            torque_per_n2: rho * d.powi(5) * p.cq0,
            windmill_drag_per_v2: 0.5 * rho * disk_area * p.cd_windmill,
            esc_start: p.esc_start_throttle_pct / 100.0,
            rev_per_s_per_throttle: p.max_rev_per_s / (1.0 - p.esc_start_throttle_pct / 100.0),
        }
    }

    /// The throttle the motor receives (0..1): above the start threshold, rescaled onto 0..1.
    #[inline]
    pub fn motor_throttle(&self, throttle: f64) -> f64 {
        ((throttle.clamp(0.0, 1.0) - self.esc_start) / (1.0 - self.esc_start)).max(0.0)
    }

    /// `propeller` of this propeller.
    #[inline]
    pub fn thrust_torque(&self, throttle: f64, axial_airspeed_mps: f64) -> (f64, f64) {
        let p = &self.p;
        let v = axial_airspeed_mps.max(0.0);
        // With no start threshold (the default) this is throttle * max_rev_per_s, exactly.
        let n = (throttle.clamp(0.0, 1.0) - self.esc_start).max(0.0) * self.rev_per_s_per_throttle;

        // Driven thrust: the C_T(J) curve down to zero thrust; beyond it the ESC freewheels.
        // With J = V/(n D), the shape 1 - (J/J_0)^2 is 1 - (V/(n J_0 D))^2.
        let (mut thrust, mut torque) = (0.0, 0.0);
        if n > 0.0 {
            let j_over_j0 = v / (n * self.j0_d);
            let shape = 1.0 - j_over_j0 * j_over_j0;
            if shape > 0.0 {
                let n2 = n * n;
                thrust = self.thrust_per_n2 * n2 * shape;
                torque = self.torque_per_n2 * n2 * pow(shape, p.cq_shape_exponent);
            }
        }

        // Windmilling drag of the idle rotor, fading out as the motor drives the rotor up to the
        // zero-thrust speed n_0 = V / (J_0 D), where the driven thrust takes over: the drag left is
        // (1 - (n/n_0)^a)^b, continuous and monotone in throttle, with no dead band between
        // windmilling and thrust. (a, b) = (1, 2) unloads the rotor fastest at zero throttle;
        // a > 1 makes the first percent of throttle do little, as when the ESC freewheels below
        // the speed at which the airflow already spins the rotor.
        if v > 0.0 {
            let onset = windmill_onset(p, v);
            if onset > 0.0 {
                // n / n_0 = n J_0 D / V.
                let speed = (n * self.j0_d / v).min(1.0);
                let left = pow(
                    (1.0 - pow(speed, p.windmill_unload_speed_exponent)).max(0.0),
                    p.windmill_unload_exponent,
                );
                thrust -= onset * self.windmill_drag_per_v2 * (v * v) * left;
            }
        }
        (thrust, torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PlantConfig;

    fn p() -> PropulsionParams {
        let a = PlantConfig::default_config().aircraft.propulsion;
        PropulsionParams {
            diameter_m: a.diameter_m,
            curve: a.curve,
        }
    }

    #[test]
    fn thrust_grows_with_throttle_and_falls_with_airspeed() {
        let p = p();
        let mut last = f64::MIN;
        for i in 0..=20 {
            let (t, _) = propeller(&p, 1.225, i as f64 / 20.0, 8.5);
            assert!(t >= last - 1e-12, "monotone in throttle");
            last = t;
        }
        let (t1, _) = propeller(&p, 1.225, 0.6, 5.0);
        let (t2, _) = propeller(&p, 1.225, 0.6, 9.0);
        assert!(t1 > t2);
    }

    #[test]
    fn zero_thrust_at_the_zero_thrust_advance_ratio() {
        let p = p();
        let throttle = 0.5;
        let v = p.curve.j_zero_thrust * throttle * p.curve.max_rev_per_s * p.diameter_m;
        let (t, q) = propeller(&p, 1.225, throttle, v * 0.999_999);
        assert!(t.abs() < 1e-3 && q.abs() < 1e-3, "{t} {q}");
    }

    /// The efficiency `T V / (2 pi n Q)` of the driven propeller stays below 1 and peaks near
    /// J_0 / sqrt 2 (e = 1/2), as small fixed-pitch propellers do.
    #[test]
    fn propeller_efficiency_is_below_one_and_peaks_inside_the_driven_range() {
        let p = p();
        let n = 100.0;
        let d = p.diameter_m;
        let (mut best, mut best_j) = (0.0_f64, 0.0);
        for i in 1..200 {
            let j = p.curve.j_zero_thrust * i as f64 / 200.0;
            let (t, q) = propeller(&p, 1.225, n / p.curve.max_rev_per_s, j * n * d);
            let eta = t * j * n * d / (2.0 * std::f64::consts::PI * n * q);
            assert!(eta > 0.0 && eta < 1.0, "eta {eta} at J {j}");
            if eta > best {
                (best, best_j) = (eta, j);
            }
        }
        let expected =
            p.curve.ct0 / (2.0 * std::f64::consts::PI * p.curve.cq0) * p.curve.j_zero_thrust * 0.5;
        assert!((best - expected).abs() < 1e-3, "{best} vs {expected}");
        assert!(
            (best_j - p.curve.j_zero_thrust / 2f64.sqrt()).abs() < 0.01,
            "{best_j}"
        );
    }

    #[test]
    fn windmilling_drag_switches_on_near_the_onset() {
        let p = p();
        let (below, _) = propeller(
            &p,
            1.225,
            0.0,
            p.curve.windmill_onset_mps - 5.0 * p.curve.windmill_onset_width_mps,
        );
        let (above, _) = propeller(
            &p,
            1.225,
            0.0,
            p.curve.windmill_onset_mps + 5.0 * p.curve.windmill_onset_width_mps,
        );
        assert!(below.abs() < 1e-3 * above.abs());
        assert!(above < 0.0);
    }

    /// An ESC start threshold: below it throttle does nothing (the rotor windmills); above it the
    /// propeller is the one without a threshold at the throttle mapped onto the ESC's range.
    #[test]
    fn esc_start_threshold_is_a_dead_zone_then_the_same_curve() {
        let plain = p();
        let mut esc = p();
        esc.curve.esc_start_throttle_pct = 4.8;
        let d0 = 0.048;
        for v in [8.5, 10.5, 11.5] {
            let idle = propeller(&esc, 1.225, 0.0, v);
            for t in [0.01, 0.03, 0.0479] {
                assert_eq!(
                    propeller(&esc, 1.225, t, v),
                    idle,
                    "dead below the start, {v} m/s"
                );
            }
            for t in [0.1, 0.38, 0.7, 1.0] {
                let (a, qa) = propeller(&esc, 1.225, t, v);
                let (b, qb) = propeller(&plain, 1.225, (t - d0) / (1.0 - d0), v);
                assert!(
                    (a - b).abs() < 1e-12 && (qa - qb).abs() < 1e-12,
                    "{t} at {v} m/s"
                );
            }
        }
    }

    /// The unloading shape: (a, b) = (1, 2) unloads fastest at zero throttle; a = 2 leaves the
    /// first percent of throttle almost without effect; both reach zero drag at n0, monotone.
    #[test]
    fn windmilling_drag_unloads_as_configured() {
        let v = 10.5;
        let drag = |p: &PropulsionParams, throttle: f64| -propeller(p, 1.225, throttle, v).0;
        let fast = p();
        let mut slow = p();
        slow.curve.windmill_unload_speed_exponent = 2.0;
        slow.curve.windmill_unload_exponent = 1.0;
        let n0_throttle =
            v / (fast.curve.j_zero_thrust * fast.diameter_m) / fast.curve.max_rev_per_s;
        for p in [&fast, &slow] {
            let full = drag(p, 0.0);
            assert!(full > 0.0 && drag(p, n0_throttle).abs() < 1e-9);
            let mut last = full;
            for i in 1..=20 {
                let d = drag(p, n0_throttle * i as f64 / 20.0);
                assert!(d <= last + 1e-12);
                last = d;
            }
        }
        let x = 0.01 / n0_throttle; // 1 % throttle as a fraction of n0
        let full = drag(&fast, 0.0);
        assert!((drag(&fast, 0.01) / full - (1.0 - x).powi(2)).abs() < 1e-9);
        assert!((drag(&slow, 0.01) / full - (1.0 - x * x)).abs() < 1e-9);
    }
}
