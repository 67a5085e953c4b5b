//! The rotor's speed from the torque balance on the shaft: `I dOmega/dt = Q_motor - Q_air -
//! Q_friction`, with dry friction holding a rotor at rest until the torque on it exceeds the
//! friction torque. Stepped once per plant tick (semi-implicit Euler: the motor's electrical
//! damping and the propeller's are stiff against the rotor's small inertia); its steady speed is
//! what the trims use.

use super::esc::Esc;
use super::motor::Motor;
use super::propeller::Propeller;
use std::f64::consts::TAU;

/// The drive train: ESC, motor, propeller and the rotor's inertia.
#[derive(Debug, Clone)]
pub struct Rotor {
    pub esc: Esc,
    pub motor: Motor,
    pub propeller: Propeller,
    pub inertia_kgm2: f64,
}

impl Rotor {
    /// The torque accelerating the rotor (N m) at PWM duty `duty` (0..1), speed `rev_per_s` > 0
    /// and axial airspeed `v`, friction included.
    fn net_torque(&self, duty: f64, rev_per_s: f64, v: f64) -> f64 {
        let motor = self.motor.torque_nm(self.esc.drive, duty, TAU * rev_per_s);
        let (_, air) = self.propeller.thrust_torque(rev_per_s, v);
        motor - air - self.motor.friction_torque_nm
    }

    /// Whether the rotor at rest starts turning: the torque on it beats the dry friction.
    fn starts(&self, duty: f64, v: f64) -> bool {
        self.net_torque(duty, 0.0, v) > 0.0
    }

    /// The rotor speed (rev/s) after `dt_s` from `rev_per_s` at throttle command `throttle` and
    /// axial airspeed `v` (held over the step).
    pub fn step(&self, throttle: f64, rev_per_s: f64, v: f64, dt_s: f64) -> f64 {
        let duty = self.esc.duty(throttle);
        if rev_per_s <= 0.0 && !self.starts(duty, v) {
            return 0.0;
        }
        let n = rev_per_s.max(0.0);
        let net = self.net_torque(duty, n, v);
        // Linearised damping (N m per rev/s): the motor's exactly, the propeller's by difference.
        let h = 1e-3 * (1.0 + n);
        let air_slope =
            (self.propeller.thrust_torque(n + h, v).1 - self.propeller.thrust_torque(n, v).1) / h;
        let slope = TAU * self.motor.damping(self.esc.drive, duty, TAU * n) - air_slope;
        let inertia = TAU * self.inertia_kgm2;
        let next = n + dt_s * net / (inertia - dt_s * slope.min(0.0));
        // Dry friction stops the rotor, it never reverses it.
        next.max(0.0)
    }

    /// The speed (rev/s) the rotor settles at from rest at throttle command `throttle` and axial
    /// airspeed `v`: 0 if it does not start, else the first speed where the torques balance.
    pub fn steady_rev_per_s(&self, throttle: f64, v: f64) -> f64 {
        let duty = self.esc.duty(throttle);
        if !self.starts(duty, v) {
            return 0.0;
        }
        // Above twice the motor's no-load speed, or an advance of 5 cm per revolution (a tenth of
        // this class's pitch), no rotor turns.
        let top = 2.0 * self.motor.top_speed_rad_s() / TAU + v / 0.05;
        let (mut lo, mut hi) = (0.0, 2.0);
        while self.net_torque(duty, hi, v) > 0.0 {
            lo = hi;
            hi += 2.0;
            if hi > top {
                return top;
            }
        }
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if self.net_torque(duty, mid, v) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}
