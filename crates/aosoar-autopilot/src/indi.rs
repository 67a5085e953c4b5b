//! Inner loop (paper, Sec. II-A, eqs. 1 and 4; Smeur, de Croon & Chu, "Adaptive incremental
//! nonlinear dynamic inversion for attitude control of micro air vehicles", JGCD 2016): the
//! attitude error gives a rate reference, the rate error an angular-acceleration reference `nu`;
//! the surface increments `du` solve `G du = nu - omega_dot_f` by WLS over the four surfaces, on
//! top of the filtered actuator state. `G` is the configured effectiveness scheduled with the
//! measured airspeed, `A + B V^2` (the paper's quadratic fit).

use crate::allocation::{WlsError, WlsProblem, WlsSettings, wls_alloc};
use crate::config::InnerParams;
use nalgebra::{UnitQuaternion, Vector3};

/// Surface order used by the inner loop.
pub const ELEVATOR: usize = 0;
pub const AILERON_LEFT: usize = 1;
pub const AILERON_RIGHT: usize = 2;
pub const RUDDER: usize = 3;

/// Effectiveness `A + B V^2` with V clamped (rad/s^2 per rad).
pub fn scheduled(eff: [f64; 2], airspeed_mps: f64, clamp: [f64; 2]) -> f64 {
    let v = airspeed_mps.clamp(clamp[0], clamp[1]);
    eff[0] + eff[1] * v * v
}

/// The 3 x 4 effectiveness, row-major: rows roll, pitch, yaw acceleration; columns elevator,
/// left aileron, right aileron, rudder.
pub fn effectiveness(p: &InnerParams, airspeed_mps: f64) -> [f64; 12] {
    let roll = scheduled(p.roll_eff, airspeed_mps, p.airspeed_clamp_mps);
    let pitch = scheduled(p.pitch_eff, airspeed_mps, p.airspeed_clamp_mps);
    let yaw = scheduled(p.yaw_eff, airspeed_mps, p.airspeed_clamp_mps);
    [
        0.0,
        0.5 * roll,
        -0.5 * roll,
        0.0, //
        pitch,
        0.0,
        0.0,
        0.0, //
        0.0,
        0.0,
        0.0,
        yaw,
    ]
}

/// Rate reference from the attitude error (eq. 4's inner PD, quaternion form: the error rotation
/// in body axes, the short way round).
pub fn rate_reference(
    p: &InnerParams,
    attitude: &UnitQuaternion<f64>,
    reference: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    let err = attitude.inverse() * reference;
    let q = err.quaternion();
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let e = Vector3::new(q.i, q.j, q.k) * (2.0 * sign);
    let mut r = Vector3::zeros();
    for k in 0..3 {
        r[k] = (p.att_gain[k] * e[k]).clamp(-p.max_rate_rad_s[k], p.max_rate_rad_s[k]);
    }
    r
}

/// One inner-loop step: surface commands (rad) within the limits.
#[allow(clippy::too_many_arguments)]
pub fn step(
    p: &InnerParams,
    attitude: &UnitQuaternion<f64>,
    reference: &UnitQuaternion<f64>,
    omega_b: &Vector3<f64>,
    omega_dot_filtered: &Vector3<f64>,
    actuators_filtered: &[f64; 4],
    limits_rad: &[f64; 4],
    airspeed_mps: f64,
    warm: &mut [f64; 4],
) -> Result<[f64; 4], WlsError> {
    let rate_sp = rate_reference(p, attitude, reference);
    let mut nu = Vector3::zeros();
    for k in 0..3 {
        nu[k] = p.rate_gain[k] * (rate_sp[k] - omega_b[k]);
    }
    let v = nu - omega_dot_filtered;
    let g = effectiveness(p, airspeed_mps);
    let mut u_min = [0.0; 4];
    let mut u_max = [0.0; 4];
    // Preferred: every surface back to neutral (this also centres the ailerons' common mode,
    // which no objective sees).
    let mut u_pref = [0.0; 4];
    for k in 0..4 {
        u_pref[k] = -actuators_filtered[k];
        u_min[k] = -limits_rad[k] - actuators_filtered[k];
        u_max[k] = limits_rad[k] - actuators_filtered[k];
    }
    let sol = wls_alloc(
        &WlsProblem {
            g: &g,
            n_v: 3,
            n_u: 4,
            v: v.as_slice(),
            u_min: &u_min,
            u_max: &u_max,
            wv: &p.wv,
            wu: &p.wu,
            u_pref: &u_pref,
            // The previous solution; the solver clips it into this tick's box.
            u_init: Some(&warm[..]),
        },
        &WlsSettings {
            gamma: p.gamma,
            max_iter: p.max_iterations,
        },
    )?;
    warm.copy_from_slice(sol.u());
    let mut u = [0.0; 4];
    for k in 0..4 {
        u[k] = (actuators_filtered[k] + sol.u()[k]).clamp(-limits_rad[k], limits_rad[k]);
    }
    Ok(u)
}
