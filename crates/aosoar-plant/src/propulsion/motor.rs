//! The brushless motor on its battery, as a DC motor: the ESC applies `duty x battery voltage`
//! against the back-EMF `K_e omega` through the winding's and (scaled by the duty) the battery's
//! resistance; the current, within the ESC's limit, gives the torque `K_t i` (SI units: K_t = K_e
//! = 60 / (2 pi KV)). Hughes & Drury, "Electric Motors and Drives", ch. 3.

use super::esc::EscDrive;
use serde::Deserialize;

/// `[propulsion.motor]` of `configs/aircraft.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    pub kv_rpm_per_v: f64,
    pub winding_resistance_ohm: f64,
    pub current_limit_a: f64,
    /// Bearing friction, cogging and iron losses as one dry friction torque, N m: the rotor at
    /// rest starts turning only when the airflow's or the motor's torque exceeds it.
    pub friction_torque_nm: f64,
    pub battery_voltage_v: f64,
    pub battery_resistance_ohm: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motor {
    /// K_t = K_e, N m / A = V s / rad.
    k: f64,
    winding_ohm: f64,
    battery_ohm: f64,
    battery_v: f64,
    current_limit_a: f64,
    pub friction_torque_nm: f64,
}

impl Motor {
    pub fn new(p: &MotorParams) -> Self {
        Self {
            k: 60.0 / (2.0 * std::f64::consts::PI * p.kv_rpm_per_v),
            winding_ohm: p.winding_resistance_ohm,
            battery_ohm: p.battery_resistance_ohm,
            battery_v: p.battery_voltage_v,
            current_limit_a: p.current_limit_a,
            friction_torque_nm: p.friction_torque_nm,
        }
    }

    /// The motor current (A) at PWM duty `duty` (0..1) and shaft speed `omega_rad_s`.
    #[inline]
    pub fn current_a(&self, drive: EscDrive, duty: f64, omega_rad_s: f64) -> f64 {
        if duty <= 0.0 {
            // The ESC is off: the bridge is open, the motor turns freely.
            return 0.0;
        }
        // The battery's resistance is seen through the PWM: v_motor = d (V_b - R_b d i).
        let ohm = self.winding_ohm + self.battery_ohm * duty * duty;
        let i = (duty * self.battery_v - self.k * omega_rad_s) / ohm;
        match drive {
            EscDrive::Freewheeling => i.clamp(0.0, self.current_limit_a),
            EscDrive::Braking => i.clamp(-self.current_limit_a, self.current_limit_a),
        }
    }

    /// The electromagnetic torque on the shaft (N m, positive driving the propeller).
    #[inline]
    pub fn torque_nm(&self, drive: EscDrive, duty: f64, omega_rad_s: f64) -> f64 {
        self.k * self.current_a(drive, duty, omega_rad_s)
    }

    /// d(torque)/d(omega) where the current is not limited (N m s): the electrical damping,
    /// `-K^2 / R`, for the rotor's semi-implicit step.
    #[inline]
    pub fn damping(&self, drive: EscDrive, duty: f64, omega_rad_s: f64) -> f64 {
        let i = self.current_a(drive, duty, omega_rad_s);
        let limited = match drive {
            EscDrive::Freewheeling => i <= 0.0 || i >= self.current_limit_a,
            EscDrive::Braking => i.abs() >= self.current_limit_a,
        };
        if duty <= 0.0 || limited {
            0.0
        } else {
            -self.k * self.k / (self.winding_ohm + self.battery_ohm * duty * duty)
        }
    }

    /// Run on a battery of `volts` (open circuit), e.g. a sagging one.
    pub fn set_battery_voltage(&mut self, volts: f64) {
        self.battery_v = volts;
    }

    /// The no-load speed at full duty, rad/s.
    pub fn top_speed_rad_s(&self) -> f64 {
        self.battery_v / self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor() -> Motor {
        Motor::new(&MotorParams {
            kv_rpm_per_v: 1000.0,
            winding_resistance_ohm: 0.1,
            current_limit_a: 20.0,
            friction_torque_nm: 0.003,
            battery_voltage_v: 11.1,
            battery_resistance_ohm: 0.0,
        })
    }

    /// Below the back-EMF a freewheeling ESC gives no torque, a braking one brakes; above it both
    /// drive alike; the current limit caps both ways.
    #[test]
    fn freewheeling_gives_nothing_below_the_back_emf_braking_brakes() {
        let m = motor();
        let omega = 0.5 * m.top_speed_rad_s();
        assert_eq!(m.torque_nm(EscDrive::Freewheeling, 0.4, omega), 0.0);
        assert!(m.torque_nm(EscDrive::Braking, 0.4, omega) < 0.0);
        let (f, b) = (
            m.torque_nm(EscDrive::Freewheeling, 0.6, omega),
            m.torque_nm(EscDrive::Braking, 0.6, omega),
        );
        assert!(f > 0.0 && (f - b).abs() < 1e-15);
        let k = 60.0 / (2.0 * std::f64::consts::PI * 1000.0);
        assert!((m.torque_nm(EscDrive::Braking, 1.0, 0.0) - 20.0 * k).abs() < 1e-12);
        assert!((m.torque_nm(EscDrive::Braking, 0.1, 2.0 * omega) + 20.0 * k).abs() < 1e-12);
        assert_eq!(m.torque_nm(EscDrive::Braking, 0.0, omega), 0.0);
    }

    #[test]
    fn damping_is_the_derivative_of_the_torque() {
        let m = motor();
        let omega = 0.55 * m.top_speed_rad_s();
        let h = 1e-4;
        let fd = (m.torque_nm(EscDrive::Braking, 0.6, omega + h)
            - m.torque_nm(EscDrive::Braking, 0.6, omega - h))
            / (2.0 * h);
        assert!((fd - m.damping(EscDrive::Braking, 0.6, omega)).abs() < 1e-9);
    }
}
