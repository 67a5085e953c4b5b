//! Outer loop (paper, Sec. II-A, eq. 3; Smeur et al., "Incremental control and guidance of hybrid
//! aircraft applied to a tailsitter UAV", JGCD 2020): position and velocity errors give a
//! linear-acceleration reference; INDI on the filtered measured acceleration gives increments of
//! roll, pitch and thrust, allocated by WLS (paper, eq. 5) so that the throttle falls to zero by
//! itself wherever the updraft carries the aircraft (its lower bound is 0). The heading reference
//! points at a virtual waypoint upstream on the jet's centre line (paper, eq. 2).

use crate::allocation::{WlsError, WlsProblem, WlsSettings, wls_alloc};
use crate::config::OuterParams;
use nalgebra::{Matrix3, Vector3};

/// What the outer loop asks of the inner loop.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct AttitudeThrustReference {
    pub roll_rad: f64,
    pub pitch_rad: f64,
    /// NED yaw (0 = nose upstream, positive = nose right).
    pub yaw_rad: f64,
    /// Thrust in thrust units (0..thrust_units_full).
    pub thrust: f64,
    /// The WLS saw thrust at its lower bound (0): the updraft carries the aircraft.
    pub thrust_saturated_low: bool,
    /// The pitch increment the WLS allocated (rad): `pitch_rad` less the filtered pitch. The
    /// reference implementation's later AOSearch cost weighs its magnitude (docs/aosearch.md).
    pub pitch_increment_rad: f64,
    /// The linear-acceleration reference (tunnel frame, m/s^2) these were allocated for.
    pub accel_reference_t: [f64; 3],
}

/// Inputs of one outer-loop evaluation (all filtered where the INDI law needs it).
#[derive(Debug, Clone, Copy)]
pub struct OuterInputs {
    pub setpoint_t: Vector3<f64>,
    pub position_t: Vector3<f64>,
    pub velocity_t: Vector3<f64>,
    /// Filtered measured acceleration over ground, tunnel frame.
    pub accel_filtered_t: Vector3<f64>,
    /// Filtered roll, pitch (rad) and thrust (units): the base of the increments.
    pub roll_filtered: f64,
    pub pitch_filtered: f64,
    pub thrust_filtered: f64,
    /// Body x axis in the tunnel frame (thrust direction).
    pub body_x_t: Vector3<f64>,
    pub airspeed_mps: f64,
    pub gravity_mps2: f64,
}

/// Linear-acceleration reference of eq. 3 with the reference implementation's bounds.
pub fn acceleration_reference(p: &OuterParams, i: &OuterInputs) -> Vector3<f64> {
    acceleration_reference_given(p, i, running_at_the_fence(p, i))
}

/// [`acceleration_reference`], with whether the aircraft runs at the fence known.
fn acceleration_reference_given(
    p: &OuterParams,
    i: &OuterInputs,
    running_at_the_fence: bool,
) -> Vector3<f64> {
    let e = i.setpoint_t - i.position_t;
    let mut speed_sp = Vector3::new(
        p.pos_gain_horizontal * e.x,
        p.pos_gain_horizontal * e.y,
        p.pos_gain_vertical * e.z,
    );
    let n = speed_sp.norm();
    if n > p.max_speed_mps {
        speed_sp *= p.max_speed_mps / n;
    }
    speed_sp.z = speed_sp.z.max(-p.max_descent_speed_mps);
    // Flying upstream, the air-relative speed along x is about the airspeed, so the wind along
    // x is about airspeed - v.x: a ground speed downstream faster than that less the minimum
    // airspeed would slow the aircraft towards the stall.
    let wind_x = i.airspeed_mps - i.velocity_t.x;
    speed_sp.x = speed_sp.x.max(p.min_airspeed_mps - wind_x);
    speed_sp.x = speed_sp.x.min(fence_stoppable_speed_mps(p, i));
    // Faster than that, height gives way: at zero throttle braking means pitching up, which
    // climbs, and a descent demand would pitch down against it.
    if running_at_the_fence {
        speed_sp.z = speed_sp.z.max(0.0);
    }
    let dv = speed_sp - i.velocity_t;
    let mut a = Vector3::new(
        p.speed_gain_horizontal * dv.x,
        p.speed_gain_horizontal * dv.y,
        p.speed_gain_vertical * dv.z,
    );
    let max_h = p.max_accel_horizontal_base_mps2
        + p.max_accel_horizontal_per_airspeed * i.airspeed_mps.max(0.0);
    let h = a.x.hypot(a.y);
    if h > max_h {
        a.x *= max_h / h;
        a.y *= max_h / h;
    }
    a.z =
        a.z.clamp(-p.max_accel_vertical_mps2, p.max_accel_vertical_mps2);
    a
}

/// The speed towards the geofence ahead (m/s) from which the aircraft stops before it at
/// `fence_decel_mps2` (v^2 = 2 a d).
pub fn fence_stoppable_speed_mps(p: &OuterParams, i: &OuterInputs) -> f64 {
    let room = (p.fence_x_max_m - i.position_t.x).max(0.0);
    (2.0 * p.fence_decel_mps2 * room).sqrt()
}

/// The aircraft is faster towards the fence than it can stop from.
pub fn running_at_the_fence(p: &OuterParams, i: &OuterInputs) -> bool {
    i.velocity_t.x > fence_stoppable_speed_mps(p, i)
}

/// Angle of the air's flow above the horizon (rad), as the aircraft can estimate it: the angle of
/// attack that gives the measured specific force at the measured airspeed (configured lift
/// model), less the pitch. Holding position over ground, the air-relative flight path is minus
/// the flow angle and pitch = alpha + flight path.
pub fn flow_angle_estimate(p: &OuterParams, i: &OuterInputs, specific_force: f64) -> f64 {
    let v = i.airspeed_mps.max(1.0);
    let alpha = p.zero_lift_alpha_rad + specific_force / (p.lift_accel_per_rad_per_v2 * v * v);
    alpha - i.pitch_filtered
}

/// Outer-loop control effectiveness: rows x, y, z acceleration (tunnel); columns roll (rad),
/// pitch (rad), thrust as the acceleration it gives (m/s^2; the column is body x, a unit vector,
/// as in the reference implementation). In those units `Wu`'s 1 on thrust is small against
/// gamma = 1e6 and the allocation delivers the demanded acceleration; in thrust units
/// (0.00158 m/s^2 each) gamma g^2 would be 2.5 against Wu^2 = 1 and the regularisation would
/// withhold ~30 % of every thrust increment (60 % on z, where Wv is 0.5). Roll tilts the measured
/// specific force sideways; thrust acts along body x. Pitch changes the angle of attack and so lift (normal to the flow, tilted forward by
/// the flow angle) and drag (along it): that is the z entry. For x the instantaneous effect in a
/// strong updraft is forward (the tilted lift), but over the outer loop's bandwidth pitching up
/// makes the aircraft climb out of the surplus that pushes it and so slows it; with the
/// instantaneous sign a zero-throttle hold runs away upstream (docs/control.md). The x entry is
/// therefore the reference implementation's: the body tilting the measured specific force back.
#[rustfmt::skip]
pub fn effectiveness(p: &OuterParams, i: &OuterInputs) -> Matrix3<f64> {
    let specific = i.accel_filtered_t + Vector3::new(0.0, 0.0, i.gravity_mps2);
    let f = specific.norm().max(0.5 * i.gravity_mps2);
    let v = i.airspeed_mps.max(1.0);
    let dlift = p.lift_accel_per_rad_per_v2 * v * v;
    let ddrag = p.drag_per_lift_per_rad * f;
    let (s_f, c_f) = flow_angle_estimate(p, i, f).sin_cos();
    let (s_phi, c_phi) = i.roll_filtered.sin_cos();
    let t = i.body_x_t;
    // x against pitch: the measured specific force tilted by the body, scaled by `pitch_x_gain`;
    // this project's own entry, not the reference code's (docs/control.md gives both).
    let x_per_pitch = p.pitch_x_gain * f;
    Matrix3::new(
        0.0,        -x_per_pitch * c_phi,                t.x,
        -f * c_phi, 0.0,                                 t.y,
        -f * s_phi, (dlift * c_f + ddrag * s_f) * c_phi, t.z,
    )
}

/// One outer-loop step: the attitude and thrust references.
pub fn step(
    p: &OuterParams,
    i: &OuterInputs,
    warm: &mut [f64; 3],
) -> Result<AttitudeThrustReference, WlsError> {
    let running = running_at_the_fence(p, i);
    let a_ref = acceleration_reference_given(p, i, running);
    let mut err = a_ref - i.accel_filtered_t;
    for k in 0..3 {
        let l = p.accel_error_limit_mps2[k];
        err[k] = err[k].clamp(-l, l);
    }
    let g = effectiveness(p, i);
    // Running at the fence, x comes before z in the allocation too: pitch acts more on z than on
    // x, and with z's weight a compromise would leave the aircraft too little pitch to brake.
    let mut wv = p.wv;
    if running {
        wv[2] *= p.fence_z_weight;
    }
    let g_row_major = [
        g[(0, 0)],
        g[(0, 1)],
        g[(0, 2)],
        g[(1, 0)],
        g[(1, 1)],
        g[(1, 2)],
        g[(2, 0)],
        g[(2, 1)],
        g[(2, 2)],
    ];
    let bank = p.max_bank_deg.to_radians();
    // Thrust increments as accelerations (m/s^2), their bounds and preference converted from
    // thrust units.
    let per_unit = p.thrust_accel_per_unit;
    let u_min = [
        -bank - i.roll_filtered,
        p.min_pitch_deg.to_radians() - i.pitch_filtered,
        -i.thrust_filtered * per_unit,
    ];
    let u_max = [
        bank - i.roll_filtered,
        p.max_pitch_deg.to_radians() - i.pitch_filtered,
        (p.thrust_units_full - i.thrust_filtered) * per_unit,
    ];
    // Preferred increments: roll and pitch back to level, thrust just below zero.
    let u_pref = [
        -i.roll_filtered,
        -i.pitch_filtered,
        p.preferred_thrust_increment * per_unit,
    ];
    let sol = wls_alloc(
        &WlsProblem {
            g: &g_row_major,
            n_v: 3,
            n_u: 3,
            v: err.as_slice(),
            u_min: &u_min,
            u_max: &u_max,
            wv: &wv,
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
    let du = sol.u();
    warm.copy_from_slice(du);
    let yaw_t = (-i.position_t.y).atan2(p.heading_waypoint_upstream_m - i.position_t.x);
    let thrust = (i.thrust_filtered + du[2] / per_unit).clamp(0.0, p.thrust_units_full);
    Ok(AttitudeThrustReference {
        roll_rad: i.roll_filtered + du[0],
        pitch_rad: i.pitch_filtered + du[1],
        // Tunnel yaw is positive to the left; NED yaw positive to the right.
        yaw_rad: -yaw_t,
        thrust,
        thrust_saturated_low: thrust <= 1e-9 * p.thrust_units_full,
        pitch_increment_rad: du[1],
        accel_reference_t: a_ref.into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At rest 1 m ahead of the nozzle's exit, airspeed 9 m/s, pitch level.
    fn at_rest(setpoint_t: Vector3<f64>) -> OuterInputs {
        OuterInputs {
            setpoint_t,
            position_t: Vector3::new(-1.0, 0.0, 1.5),
            velocity_t: Vector3::zeros(),
            accel_filtered_t: Vector3::zeros(),
            roll_filtered: 0.0,
            pitch_filtered: 0.0,
            thrust_filtered: 0.0,
            body_x_t: Vector3::x(),
            airspeed_mps: 9.0,
            gravity_mps2: 9.81,
        }
    }

    /// A setpoint far below asks for no faster a descent than `max_descent_speed_mps`.
    #[test]
    fn descent_is_bounded() {
        let p = crate::ControllerConfig::default_config().outer;
        let a = acceleration_reference(&p, &at_rest(Vector3::new(-1.0, 0.0, 0.0)));
        let expected = -p.speed_gain_vertical * p.max_descent_speed_mps;
        assert!((a.z - expected).abs() < 1e-12, "{a:?}");
    }

    /// A setpoint far downstream asks for no more ground speed downstream than keeps the
    /// airspeed at `min_airspeed_mps`: in the bare jet's 8.5 m/s, 8.5 - min.
    #[test]
    fn downstream_speed_keeps_the_airspeed_floor() {
        let p = crate::ControllerConfig::default_config().outer;
        let mut i = at_rest(Vector3::new(-4.0, 0.0, 1.5));
        i.airspeed_mps = 8.5;
        let a = acceleration_reference(&p, &i);
        let speed_sp = -(i.airspeed_mps - p.min_airspeed_mps);
        assert!(speed_sp > -p.max_speed_mps, "the floor binds here");
        assert!(
            (a.x - p.speed_gain_horizontal * speed_sp).abs() < 1e-12,
            "{a:?}"
        );
    }

    /// Running at the fence faster than it can stop from, the loop brakes (x demand downstream)
    /// and asks for no descent, however far below the setpoint lies.
    #[test]
    fn running_at_the_fence_brakes_and_lets_height_go() {
        let p = crate::ControllerConfig::default_config().outer;
        let mut i = at_rest(Vector3::new(p.fence_x_max_m + 0.5, 0.0, 0.5));
        i.position_t.x = p.fence_x_max_m - 0.05;
        i.velocity_t = Vector3::new(0.5, 0.0, -0.1);
        assert!(running_at_the_fence(&p, &i));
        let a = acceleration_reference(&p, &i);
        assert!(a.x < 0.0, "{a:?}");
        assert!(a.z >= 0.0, "{a:?}");
        // Slow enough to stop, the same aircraft may descend.
        i.velocity_t.x = 0.0;
        let a = acceleration_reference(&p, &i);
        assert!(a.z < 0.0, "{a:?}");
    }

    /// The pitch increment reported is the one the WLS allocated: the commanded pitch less the
    /// filtered pitch it is added to.
    #[test]
    fn the_pitch_increment_is_the_commanded_pitch_less_the_filtered_one() {
        let p = crate::ControllerConfig::default_config().outer;
        let pitch = 0.1_f64;
        let i = OuterInputs {
            // 0.3 m under the setpoint: the loop asks for a climb, pitch among its means.
            setpoint_t: Vector3::new(-1.0, 0.0, 1.7),
            position_t: Vector3::new(-1.0, 0.0, 1.4),
            velocity_t: Vector3::zeros(),
            accel_filtered_t: Vector3::zeros(),
            roll_filtered: 0.0,
            pitch_filtered: pitch,
            thrust_filtered: 0.2 * p.thrust_units_full,
            body_x_t: Vector3::new(pitch.cos(), 0.0, pitch.sin()),
            airspeed_mps: 9.0,
            gravity_mps2: 9.81,
        };
        let r = step(&p, &i, &mut [0.0; 3]).unwrap();
        assert!(r.pitch_increment_rad.abs() > 1e-6, "{r:?}");
        assert!((r.pitch_rad - (pitch + r.pitch_increment_rad)).abs() < 1e-15);
    }
}
