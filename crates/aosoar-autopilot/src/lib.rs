//! The AOSoar autopilot (paper, Sec. II-A): INDI inner and outer loops with weighted-least-squares
//! control allocation, one set of gains for navigating, searching and soaring. It knows nothing of
//! the plant: it reads sensor outputs ([`Measurements`]) and its own configuration
//! (`configs/controller.toml`), and commands actuators ([`Commands`]).
//!
//! Frames: positions and setpoints in the tunnel frame (x upstream, y left, z up); attitude as
//! body FRD relative to the local NED frame (tunnel x, -y, -z).

pub mod allocation;
pub mod config;
pub mod estimation;
pub mod filters;
pub mod guidance;
pub mod indi;

pub use allocation::WlsError;
pub use config::ControllerConfig;
pub use estimation::{Estimate, Measurements};

use estimation::{Estimator, flip};
use filters::FilterBank;
use guidance::{AttitudeThrustReference, OuterInputs};
use nalgebra::{UnitQuaternion, Vector3};

/// Actuator commands (surface deflections in rad, positive trailing edge down / rudder trailing
/// edge left; throttle 0..1).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Commands {
    pub elevator_rad: f64,
    pub aileron_left_rad: f64,
    pub aileron_right_rad: f64,
    pub rudder_rad: f64,
    pub throttle: f64,
}

/// Why the autopilot refused an input.
#[derive(Debug, Clone, PartialEq)]
pub enum AutopilotError {
    NonFiniteSetpoint,
    NonFiniteMeasurement,
    Allocation(WlsError),
}

impl std::fmt::Display for AutopilotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFiniteSetpoint => write!(f, "setpoint: must be finite"),
            Self::NonFiniteMeasurement => write!(f, "measurements: a sensor output is not finite"),
            Self::Allocation(e) => write!(f, "allocation: {e}"),
        }
    }
}

impl std::error::Error for AutopilotError {}

/// Internal signals worth logging.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    pub reference: AttitudeThrustReference,
    pub omega_dot_filtered: [f64; 3],
}

#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Autopilot {
    config: ControllerConfig,
    dt_s: f64,
    gravity_mps2: f64,
    estimator: Estimator,
    gyro_filter: FilterBank<3>,
    accel_filter: FilterBank<3>,
    attitude_filter: FilterBank<2>,
    actuator_filter: FilterBank<5>,
    omega_filtered_prev: [f64; 3],
    /// The autopilot's model of its actuators: 4 surfaces (rad) and thrust (units).
    actuator_model: [f64; 5],
    warm_outer: [f64; 3],
    warm_inner: [f64; 4],
    setpoint_t: Vector3<f64>,
    diagnostics: Diagnostics,
    initialised: bool,
}

impl Autopilot {
    pub fn new(config: ControllerConfig, gravity_mps2: f64) -> Self {
        let (fc, fs) = (config.loop_.filter_cutoff_hz, config.loop_.rate_hz);
        let dt_s = config.dt_s();
        Self {
            estimator: Estimator::new(&config.estimation, dt_s, gravity_mps2),
            gyro_filter: FilterBank::new(fc, fs),
            accel_filter: FilterBank::new(fc, fs),
            attitude_filter: FilterBank::new(fc, fs),
            actuator_filter: FilterBank::new(fc, fs),
            omega_filtered_prev: [0.0; 3],
            actuator_model: [0.0; 5],
            warm_outer: [0.0; 3],
            warm_inner: [0.0; 4],
            setpoint_t: Vector3::zeros(),
            diagnostics: Diagnostics::default(),
            initialised: false,
            dt_s,
            gravity_mps2,
            config,
        }
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    fn limits_rad(&self) -> [f64; 4] {
        let a = &self.config.actuators;
        [
            a.elevator_limit_deg.to_radians(),
            a.aileron_limit_deg.to_radians(),
            a.aileron_limit_deg.to_radians(),
            a.rudder_limit_deg.to_radians(),
        ]
    }

    /// Start from the first measurements and the actuators' positions at hand-over (as the
    /// autopilot's own commands of the moment would be): `commands` in the order of [`Commands`].
    pub fn reset(
        &mut self,
        m: &Measurements,
        commands: &Commands,
        setpoint_t: [f64; 3],
    ) -> Result<(), AutopilotError> {
        if !m.is_finite() {
            return Err(AutopilotError::NonFiniteMeasurement);
        }
        self.set_setpoint(setpoint_t)?;
        self.estimator.reset(m);
        let est = *self.estimator.estimate();
        self.gyro_filter.reset(m.gyro_rad_s);
        self.omega_filtered_prev = m.gyro_rad_s;
        self.accel_filter.reset([0.0; 3]);
        let (roll, pitch, _) = est.attitude_nb.euler_angles();
        self.attitude_filter.reset([roll, pitch]);
        let full = self.config.outer.thrust_units_full;
        self.actuator_model = [
            commands.elevator_rad,
            commands.aileron_left_rad,
            commands.aileron_right_rad,
            commands.rudder_rad,
            commands.throttle * full,
        ];
        self.actuator_filter.reset(self.actuator_model);
        self.warm_outer = [0.0; 3];
        self.warm_inner = [0.0; 4];
        self.initialised = true;
        Ok(())
    }

    /// Set the position setpoint (tunnel frame, m). A non-finite one is refused and changes
    /// nothing.
    pub fn set_setpoint(&mut self, setpoint_t: [f64; 3]) -> Result<(), AutopilotError> {
        if !setpoint_t.iter().all(|v| v.is_finite()) {
            return Err(AutopilotError::NonFiniteSetpoint);
        }
        self.setpoint_t = Vector3::from(setpoint_t);
        Ok(())
    }

    pub fn setpoint(&self) -> [f64; 3] {
        self.setpoint_t.into()
    }

    pub fn estimate(&self) -> &Estimate {
        self.estimator.estimate()
    }

    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// One 500 Hz control step: measurements in, actuator commands out. On an error the
    /// autopilot's state is left as it was.
    pub fn step(&mut self, m: &Measurements) -> Result<Commands, AutopilotError> {
        if !m.is_finite() {
            return Err(AutopilotError::NonFiniteMeasurement);
        }
        if !self.initialised {
            let hold = Commands::default();
            self.reset(m, &hold, m.mocap_position_m)?;
        }
        let saved = *self;
        match self.step_inner(m) {
            Ok(c) => Ok(c),
            Err(e) => {
                *self = saved;
                Err(e)
            }
        }
    }

    fn step_inner(&mut self, m: &Measurements) -> Result<Commands, AutopilotError> {
        let est = *self.estimator.update(m);
        let omega_f = self.gyro_filter.update(m.gyro_rad_s);
        let omega_dot_f = Vector3::new(
            (omega_f[0] - self.omega_filtered_prev[0]) / self.dt_s,
            (omega_f[1] - self.omega_filtered_prev[1]) / self.dt_s,
            (omega_f[2] - self.omega_filtered_prev[2]) / self.dt_s,
        );
        self.omega_filtered_prev = omega_f;
        let accel_f = Vector3::from(self.accel_filter.update(est.acceleration_t.into()));
        let (roll, pitch, _yaw) = est.attitude_nb.euler_angles();
        let [roll_f, pitch_f] = self.attitude_filter.update([roll, pitch]);
        let act_f = self.actuator_filter.update(self.actuator_model);

        let body_x_t = flip(&(est.attitude_nb * Vector3::x()));
        let outer_in = OuterInputs {
            setpoint_t: self.setpoint_t,
            position_t: est.position_t,
            velocity_t: est.velocity_t,
            accel_filtered_t: accel_f,
            roll_filtered: roll_f,
            pitch_filtered: pitch_f,
            thrust_filtered: act_f[4],
            body_x_t,
            airspeed_mps: est.airspeed_mps,
            gravity_mps2: self.gravity_mps2,
        };
        let outer = self.config.outer;
        let reference = guidance::step(&outer, &outer_in, &mut self.warm_outer)
            .map_err(AutopilotError::Allocation)?;
        let q_ref = UnitQuaternion::from_euler_angles(
            reference.roll_rad,
            reference.pitch_rad,
            reference.yaw_rad,
        );
        let surfaces = indi::step(
            &self.config.inner,
            &est.attitude_nb,
            &q_ref,
            &est.omega_b,
            &omega_dot_f,
            &[act_f[0], act_f[1], act_f[2], act_f[3]],
            &self.limits_rad(),
            est.airspeed_mps,
            &mut self.warm_inner,
        )
        .map_err(AutopilotError::Allocation)?;
        let full = outer.thrust_units_full;
        let commands = Commands {
            elevator_rad: surfaces[indi::ELEVATOR],
            aileron_left_rad: surfaces[indi::AILERON_LEFT],
            aileron_right_rad: surfaces[indi::AILERON_RIGHT],
            rudder_rad: surfaces[indi::RUDDER],
            throttle: reference.thrust / full,
        };
        self.update_actuator_model(&commands);
        self.diagnostics = Diagnostics {
            reference,
            omega_dot_filtered: omega_dot_f.into(),
        };
        Ok(commands)
    }

    /// The autopilot's model of its servos (first order per tick, rate-limited) and motor.
    fn update_actuator_model(&mut self, c: &Commands) {
        let a = &self.config.actuators;
        let max_step = a.servo_rate_limit_deg_s.to_radians() * self.dt_s;
        let targets = [
            c.elevator_rad,
            c.aileron_left_rad,
            c.aileron_right_rad,
            c.rudder_rad,
        ];
        let limits = self.limits_rad();
        for k in 0..4 {
            let step = (a.servo_filter_per_tick * (targets[k] - self.actuator_model[k]))
                .clamp(-max_step, max_step);
            self.actuator_model[k] = (self.actuator_model[k] + step).clamp(-limits[k], limits[k]);
        }
        let t = c.throttle * self.config.outer.thrust_units_full;
        self.actuator_model[4] += a.motor_filter_per_tick * (t - self.actuator_model[4]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(t: f64) -> Measurements {
        Measurements {
            time_s: t,
            gyro_rad_s: [0.0; 3],
            accel_mps2: [0.0, 0.0, -9.81],
            airspeed_mps: 9.0,
            mocap_position_m: [-1.0, 0.0, 1.4],
            mocap_attitude_wxyz: [1.0, 0.0, 0.0, 0.0],
            mocap_time_s: (t * 360.0).floor() / 360.0,
        }
    }

    #[test]
    fn bad_inputs_are_refused_and_change_nothing() {
        let mut a = Autopilot::new(ControllerConfig::default_config(), 9.81);
        a.reset(&level(0.0), &Commands::default(), [-1.0, 0.0, 1.4])
            .unwrap();
        for i in 1..50 {
            a.step(&level(i as f64 * 0.002)).unwrap();
        }
        let reference = a;
        assert_eq!(
            a.set_setpoint([f64::NAN, 0.0, 1.0]),
            Err(AutopilotError::NonFiniteSetpoint)
        );
        assert_eq!(a.setpoint(), [-1.0, 0.0, 1.4]);
        let mut bad = level(0.1);
        bad.gyro_rad_s[1] = f64::INFINITY;
        assert_eq!(a.step(&bad), Err(AutopilotError::NonFiniteMeasurement));
        // The next good step is the one it would have taken without the bad inputs.
        let mut b = reference;
        assert_eq!(a.step(&level(0.1)).unwrap(), b.step(&level(0.1)).unwrap());
    }
}
