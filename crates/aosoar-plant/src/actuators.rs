//! Servos and motor command: first-order lag, rate limit and deflection limit (servos),
//! first-order lag of the motor's throttle for the `curve` propulsion model (the `chain` model's
//! ESC reads the command as sent; its rotor's inertia is the lag, `propulsion::rotor`). Integrated once per tick with the exact discretisation of the lag,
//! `x += (1 - exp(-dt/tau)) (u - x)`, then the rate and deflection limits.

use crate::aero::Surfaces;
use crate::config::ActuatorParams;

/// Commands to the actuators, as an autopilot sends them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ActuatorCommand {
    /// Surface deflections, rad (clipped to the limits).
    pub surfaces: Surfaces,
    /// Throttle, 0..1.
    pub throttle: f64,
}

/// The actuators' state: what the surfaces and the motor are actually doing.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Actuators {
    pub surfaces: Surfaces,
    /// The throttle the propulsion reads (0..1).
    pub throttle: f64,
    /// The rotor's speed, rev/s (the `chain` propulsion model's state; 0 for `curve`). A plant
    /// started with a non-finite value starts the rotor at its steady speed there.
    pub rotor_rev_per_s: f64,
}

/// Per-tick constants derived from the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorModel {
    servo_gain: f64,
    motor_gain: f64,
    max_step_rad: f64,
    elevator_limit_rad: f64,
    aileron_limit_rad: f64,
    rudder_limit_rad: f64,
}

impl ActuatorModel {
    /// `lagged_motor`: whether the throttle follows the command with `motor_time_constant_s`
    /// (else it is the command).
    pub fn new(p: &ActuatorParams, dt_s: f64, lagged_motor: bool) -> Self {
        Self {
            servo_gain: 1.0 - (-dt_s / p.servo_time_constant_s).exp(),
            motor_gain: if lagged_motor {
                1.0 - (-dt_s / p.motor_time_constant_s).exp()
            } else {
                1.0
            },
            max_step_rad: p.servo_rate_limit_deg_s.to_radians() * dt_s,
            elevator_limit_rad: p.elevator_limit_deg.to_radians(),
            aileron_limit_rad: p.aileron_limit_deg.to_radians(),
            rudder_limit_rad: p.rudder_limit_deg.to_radians(),
        }
    }

    /// Deflection limits (elevator, aileron, rudder), rad.
    pub fn limits_rad(&self) -> (f64, f64, f64) {
        (
            self.elevator_limit_rad,
            self.aileron_limit_rad,
            self.rudder_limit_rad,
        )
    }

    fn servo(&self, x: f64, cmd: f64, limit: f64) -> f64 {
        let target = cmd.clamp(-limit, limit);
        let step = (self.servo_gain * (target - x)).clamp(-self.max_step_rad, self.max_step_rad);
        (x + step).clamp(-limit, limit)
    }

    /// Advance the actuators one tick towards `cmd`. A non-finite command component holds that
    /// actuator where it is.
    pub fn step(&self, a: &mut Actuators, cmd: &ActuatorCommand) {
        let hold = |c: f64, x: f64| if c.is_finite() { c } else { x };
        let s = &mut a.surfaces;
        s.elevator = self.servo(
            s.elevator,
            hold(cmd.surfaces.elevator, s.elevator),
            self.elevator_limit_rad,
        );
        s.aileron_left = self.servo(
            s.aileron_left,
            hold(cmd.surfaces.aileron_left, s.aileron_left),
            self.aileron_limit_rad,
        );
        s.aileron_right = self.servo(
            s.aileron_right,
            hold(cmd.surfaces.aileron_right, s.aileron_right),
            self.aileron_limit_rad,
        );
        s.rudder = self.servo(
            s.rudder,
            hold(cmd.surfaces.rudder, s.rudder),
            self.rudder_limit_rad,
        );
        let t = hold(cmd.throttle, a.throttle).clamp(0.0, 1.0);
        a.throttle = (a.throttle + self.motor_gain * (t - a.throttle)).clamp(0.0, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PlantConfig;

    #[test]
    fn servo_respects_rate_and_deflection_limits() {
        let c = PlantConfig::default_config();
        let m = ActuatorModel::new(&c.aircraft.actuators, 0.002, true);
        let mut a = Actuators::default();
        let cmd = ActuatorCommand {
            surfaces: Surfaces {
                elevator: 10.0,
                ..Default::default()
            },
            throttle: 1.0,
        };
        let max_step = c.aircraft.actuators.servo_rate_limit_deg_s.to_radians() * 0.002;
        let mut last = 0.0;
        for _ in 0..2000 {
            m.step(&mut a, &cmd);
            assert!(a.surfaces.elevator - last <= max_step + 1e-15);
            last = a.surfaces.elevator;
        }
        assert!(
            (a.surfaces.elevator - c.aircraft.actuators.elevator_limit_deg.to_radians()).abs()
                < 1e-9
        );
        assert!((a.throttle - 1.0).abs() < 1e-6);
    }

    #[test]
    fn motor_lag_reaches_63_percent_after_one_time_constant() {
        let c = PlantConfig::default_config();
        let tau = c.aircraft.actuators.motor_time_constant_s;
        let m = ActuatorModel::new(&c.aircraft.actuators, 0.002, true);
        let mut a = Actuators::default();
        let cmd = ActuatorCommand {
            throttle: 1.0,
            ..Default::default()
        };
        let ticks = (tau / 0.002).round() as usize;
        for _ in 0..ticks {
            m.step(&mut a, &cmd);
        }
        let expected = 1.0 - (-(ticks as f64) * 0.002 / tau).exp();
        assert!((a.throttle - expected).abs() < 1e-12);
    }
}
