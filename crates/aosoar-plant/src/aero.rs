//! Aerodynamic forces and moments of the airframe (without the propeller), body frame FRD.
//!
//! Linear stability and control derivatives (Etkin & Reid, "Dynamics of Flight", ch. 4), with the
//! lift and the attached-flow drag blended into flat-plate coefficients past stall through the
//! sigmoid of Beard & McLain ("Small Unmanned Aircraft", 2012, eqs. 4.9-4.10). Lift and drag act in
//! the wind axes and are rotated into the body by alpha (the stability-axis transform).

use crate::config::{AeroCoefficients, WingGeometry};
use nalgebra::Vector3;

/// Control-surface deflections, rad. Positive: trailing edge down (elevator, ailerons), trailing
/// edge left (rudder) — so +elevator pitches down, +left/-right aileron rolls right.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Surfaces {
    pub elevator: f64,
    pub aileron_left: f64,
    pub aileron_right: f64,
    pub rudder: f64,
}

/// Below this airspeed the non-dimensional rates are meaningless; forces go to zero with q anyway.
const MIN_AIRSPEED_MPS: f64 = 0.1;

/// Angle of attack and sideslip of an air-relative velocity in the body frame, rad.
pub fn alpha_beta(v_air_b: &Vector3<f64>) -> (f64, f64, f64) {
    let airspeed = v_air_b.norm();
    let alpha = v_air_b.z.atan2(v_air_b.x);
    let beta = if airspeed > MIN_AIRSPEED_MPS {
        (v_air_b.y / airspeed).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    (airspeed, alpha, beta)
}

/// Blend factor of Beard & McLain eq. 4.10: 0 in attached flow, 1 far past stall; `c` is
/// e^{M alpha0}, a constant of the aircraft (taken once per flight on the hot path).
#[inline]
fn stall_blend(alpha: f64, c: f64, m: f64) -> f64 {
    // One exponential: a = e^{-M(alpha - alpha0)} = c / e, b = e^{M(alpha + alpha0)} = c e with
    // e = e^{M alpha}, c = e^{M alpha0}.
    let e = (m * alpha).exp();
    let (a, b) = (c / e, c * e);
    if !a.is_finite() || !b.is_finite() {
        return 1.0;
    }
    (1.0 + a + b) / ((1.0 + a) * (1.0 + b))
}

/// Lift and drag coefficients at `alpha` (no rate or control terms), for polars and trim.
pub fn static_cl_cd(c: &AeroCoefficients, alpha: f64, cl_extra: f64) -> (f64, f64) {
    let exp_m_alpha0 = (c.stall_blend_per_rad * c.stall_alpha_rad).exp();
    let sigma = stall_blend(alpha, exp_m_alpha0, c.stall_blend_per_rad);
    cl_cd(c, sigma, alpha, alpha.sin_cos(), cl_extra)
}

/// `static_cl_cd` with the stall blend and sin and cos of alpha given (the hot path has the
/// blend from the flight's constants and sin and cos from the velocity).
#[inline]
fn cl_cd(
    c: &AeroCoefficients,
    sigma: f64,
    alpha: f64,
    (s, co): (f64, f64),
    cl_extra: f64,
) -> (f64, f64) {
    let cl_attached = c.cl0 + c.cl_alpha_per_rad * alpha + cl_extra;
    let cl_plate = 2.0 * s.signum() * s * s * co;
    let cl = (1.0 - sigma) * cl_attached + sigma * cl_plate;
    let cd_attached = c.cd0 + c.induced_k * cl_attached * cl_attached;
    let cd_plate = c.cd0 + 2.0 * s * s;
    let cd = (1.0 - sigma) * cd_attached + sigma * cd_plate;
    (cl, cd)
}

/// Force and moment, body frame, N and N m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

/// Airframe aerodynamics for an air-relative velocity `v_air_b` (body, m/s) and the body's rate
/// relative to the air `omega_air_b` (rad/s).
pub fn airframe_wrench(
    c: &AeroCoefficients,
    g: &WingGeometry,
    rho: f64,
    v_air_b: &Vector3<f64>,
    omega_air_b: &Vector3<f64>,
    s: &Surfaces,
) -> Wrench {
    Airframe::new(c, g, rho).wrench(v_air_b, omega_air_b, s)
}

/// The airframe of one aircraft in air of one density, with the products of constants that
/// `airframe_wrench` needs taken once (the plant keeps one per flight and evaluates it four times
/// a tick).
#[derive(Debug, Clone)]
pub struct Airframe {
    c: AeroCoefficients,
    span_m: f64,
    mean_chord_m: f64,
    /// 1/2 rho S: the dynamic pressure times the wing area per airspeed squared, kg/m.
    half_rho_area: f64,
    /// e^{M alpha0} of the stall blend.
    exp_m_alpha0: f64,
}

impl Airframe {
    pub fn new(c: &AeroCoefficients, g: &WingGeometry, rho: f64) -> Self {
        Self {
            c: c.clone(),
            span_m: g.span_m,
            mean_chord_m: g.mean_chord_m,
            half_rho_area: 0.5 * rho * g.wing_area_m2,
            exp_m_alpha0: (c.stall_blend_per_rad * c.stall_alpha_rad).exp(),
        }
    }

    /// `airframe_wrench` of this airframe.
    #[inline]
    pub fn wrench(
        &self,
        v_air_b: &Vector3<f64>,
        omega_air_b: &Vector3<f64>,
        s: &Surfaces,
    ) -> Wrench {
        let c = &self.c;
        // |v|^2 from the x-z part that sin and cos of alpha need anyway (`alpha_beta` inline).
        let uw2 = v_air_b.x * v_air_b.x + v_air_b.z * v_air_b.z;
        let airspeed2 = uw2 + v_air_b.y * v_air_b.y;
        let airspeed = airspeed2.sqrt();
        if airspeed < MIN_AIRSPEED_MPS {
            return Wrench {
                force: Vector3::zeros(),
                moment: Vector3::zeros(),
            };
        }
        // The transcendentals first, back to back: few values are live across the libm calls
        // (each call spills every live float register).
        let alpha = v_air_b.z.atan2(v_air_b.x);
        let sigma = stall_blend(alpha, self.exp_m_alpha0, c.stall_blend_per_rad);
        let beta = if airspeed > MIN_AIRSPEED_MPS {
            (v_air_b.y / airspeed).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        };
        let qbar_s = self.half_rho_area * airspeed2;
        let half_over_v = 0.5 / airspeed;
        let half_span_over_v = self.span_m * half_over_v;
        let half_chord_over_v = self.mean_chord_m * half_over_v;
        let (p_hat, q_hat, r_hat) = (
            omega_air_b.x * half_span_over_v,
            omega_air_b.y * half_chord_over_v,
            omega_air_b.z * half_span_over_v,
        );
        let aileron = 0.5 * (s.aileron_left - s.aileron_right);
        let flap = 0.5 * (s.aileron_left + s.aileron_right);

        let cl_extra = c.cl_q * q_hat + c.cl_de_per_rad * s.elevator + c.cl_flap_per_rad * flap;
        // sin and cos of alpha straight from the velocity's x-z components (no trigonometry).
        // (sqrt, not hypot: airspeeds are far from overflow, and hypot's care costs ~10 ns.)
        let uw = uw2.sqrt();
        let (sa, ca) = if uw > 0.0 {
            (v_air_b.z / uw, v_air_b.x / uw)
        } else {
            (0.0, 1.0)
        };
        let (cl, cd) = cl_cd(c, sigma, alpha, (sa, ca), cl_extra);
        let cy = c.cy_beta_per_rad * beta + c.cy_dr_per_rad * s.rudder;

        let roll = c.cl_beta_per_rad * beta
            + c.cl_p * p_hat
            + c.cl_r * r_hat
            + c.cl_da_per_rad * aileron
            + c.cl_dr_per_rad * s.rudder;
        let pitch =
            c.cm0 + c.cm_alpha_per_rad * alpha + c.cm_q * q_hat + c.cm_de_per_rad * s.elevator;
        let yaw = c.cn_beta_per_rad * beta
            + c.cn_p * p_hat
            + c.cn_r * r_hat
            + c.cn_da_per_rad * aileron
            + c.cn_dr_per_rad * s.rudder;

        // Lift is normal to the air-relative velocity in the x-z plane, drag along it.
        let fx = qbar_s * (-cd * ca + cl * sa);
        let fz = qbar_s * (-cd * sa - cl * ca);
        let fy = qbar_s * cy;
        let qbar_sb = qbar_s * self.span_m;
        Wrench {
            force: Vector3::new(fx, fy, fz),
            moment: Vector3::new(
                qbar_sb * roll,
                qbar_s * self.mean_chord_m * pitch,
                qbar_sb * yaw,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PlantConfig;

    fn cfg() -> PlantConfig {
        PlantConfig::default_config()
    }

    #[test]
    fn lift_opposes_gravity_in_level_flight() {
        let c = cfg();
        let a = &c.aircraft;
        let alpha: f64 = 0.08;
        let v = Vector3::new(10.0 * alpha.cos(), 0.0, 10.0 * alpha.sin());
        let w = airframe_wrench(
            &a.aero,
            &a.geometry,
            1.225,
            &v,
            &Vector3::zeros(),
            &Surfaces::default(),
        );
        assert!(w.force.z < 0.0, "lift points up (-z body)");
        assert!(w.force.y.abs() < 1e-12);
        // Drag is along -v_air.
        let drag = -w.force.dot(&v.normalize());
        assert!(drag > 0.0);
    }

    #[test]
    fn controls_have_their_documented_signs() {
        let c = cfg();
        let a = &c.aircraft;
        let v = Vector3::new(10.0, 0.0, 0.5);
        let base = airframe_wrench(
            &a.aero,
            &a.geometry,
            1.225,
            &v,
            &Vector3::zeros(),
            &Surfaces::default(),
        );
        let with =
            |s: Surfaces| airframe_wrench(&a.aero, &a.geometry, 1.225, &v, &Vector3::zeros(), &s);
        let e = with(Surfaces {
            elevator: 0.1,
            ..Default::default()
        });
        assert!(e.moment.y < base.moment.y, "+elevator pitches down");
        let ail = with(Surfaces {
            aileron_left: 0.1,
            aileron_right: -0.1,
            ..Default::default()
        });
        assert!(
            ail.moment.x > base.moment.x,
            "+left/-right aileron rolls right"
        );
        let r = with(Surfaces {
            rudder: 0.1,
            ..Default::default()
        });
        assert!(r.moment.z < base.moment.z, "+rudder yaws left");
    }

    #[test]
    fn lift_peaks_near_the_stall_angle() {
        let c = cfg().aircraft.aero;
        let alphas: Vec<f64> = (0..400).map(|i| i as f64 * 0.001).collect();
        let (imax, _) = alphas
            .iter()
            .map(|&a| static_cl_cd(&c, a, 0.0).0)
            .enumerate()
            .fold(
                (0, f64::MIN),
                |(bi, bv), (i, v)| if v > bv { (i, v) } else { (bi, bv) },
            );
        let alpha_peak = alphas[imax];
        assert!(
            (alpha_peak - c.stall_alpha_rad).abs() < 0.05,
            "peak at {alpha_peak}"
        );
    }
}
