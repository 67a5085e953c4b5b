//! `configs/controller.toml`: every gain, weight, limit and filter of the autopilot.

use aosoar_config::{ConfigError, check_positive, check_range, from_toml_str};
use serde::Deserialize;
use std::path::Path;

const DEFAULT_CONTROLLER: &str = include_str!("../../../configs/controller.toml");

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoopParams {
    pub rate_hz: f64,
    pub filter_cutoff_hz: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct EstimationParams {
    pub position_bandwidth_rad_s: f64,
    pub attitude_correction: f64,
    pub gyro_bias_gain: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct OuterParams {
    pub pos_gain_horizontal: f64,
    pub pos_gain_vertical: f64,
    pub speed_gain_horizontal: f64,
    pub speed_gain_vertical: f64,
    pub max_speed_mps: f64,
    /// The speed setpoint downstream is bounded so that the airspeed stays above this (m/s).
    pub min_airspeed_mps: f64,
    /// The speed setpoint's descent bound (m/s): descending at zero throttle trades height for
    /// speed over ground that the loop must then brake.
    pub max_descent_speed_mps: f64,
    /// Geofence ahead: the furthest upstream the centre of gravity may go (tunnel x, m), and the
    /// deceleration (m/s^2) the speed setpoint towards it assumes to stop there.
    pub fence_x_max_m: f64,
    pub fence_decel_mps2: f64,
    /// The factor on `wv`'s z while the aircraft is faster towards the fence than it can stop from.
    pub fence_z_weight: f64,
    pub max_accel_horizontal_base_mps2: f64,
    pub max_accel_horizontal_per_airspeed: f64,
    pub max_accel_vertical_mps2: f64,
    pub accel_error_limit_mps2: [f64; 3],
    pub max_bank_deg: f64,
    pub min_pitch_deg: f64,
    pub max_pitch_deg: f64,
    pub lift_accel_per_rad_per_v2: f64,
    pub zero_lift_alpha_rad: f64,
    pub drag_per_lift_per_rad: f64,
    pub pitch_x_gain: f64,
    pub thrust_accel_per_unit: f64,
    pub thrust_units_full: f64,
    pub wv: [f64; 3],
    pub wu: [f64; 3],
    pub gamma: f64,
    pub preferred_thrust_increment: f64,
    pub max_iterations: usize,
    pub heading_waypoint_upstream_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct InnerParams {
    pub att_gain: [f64; 3],
    pub rate_gain: [f64; 3],
    pub max_rate_rad_s: [f64; 3],
    pub airspeed_clamp_mps: [f64; 2],
    pub roll_eff: [f64; 2],
    pub pitch_eff: [f64; 2],
    pub yaw_eff: [f64; 2],
    pub wv: [f64; 3],
    pub wu: [f64; 4],
    pub gamma: f64,
    pub max_iterations: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorModelParams {
    pub servo_filter_per_tick: f64,
    pub motor_filter_per_tick: f64,
    pub servo_rate_limit_deg_s: f64,
    pub elevator_limit_deg: f64,
    pub aileron_limit_deg: f64,
    pub rudder_limit_deg: f64,
}

/// The whole controller configuration.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    #[serde(rename = "loop")]
    pub loop_: LoopParams,
    pub estimation: EstimationParams,
    pub outer: OuterParams,
    pub inner: InnerParams,
    pub actuators: ActuatorModelParams,
}

impl ControllerConfig {
    /// The repository's `configs/controller.toml`, compiled in.
    pub fn default_config() -> Self {
        Self::from_str(DEFAULT_CONTROLLER, "configs/controller.toml (built in)")
            .expect("the built-in controller configuration is valid")
    }

    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ConfigError::new("", format!("cannot read the file: {e}")).in_file(path)
        })?;
        Self::from_str(&text, &path.display().to_string())
    }

    pub fn from_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let c: Self = from_toml_str(text, origin)?;
        c.validate().map_err(|e| e.in_file(origin))?;
        Ok(c)
    }

    pub fn dt_s(&self) -> f64 {
        1.0 / self.loop_.rate_hz
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let l = &self.loop_;
        check_range("loop.rate_hz", l.rate_hz, 50.0, 10_000.0)?;
        check_range(
            "loop.filter_cutoff_hz",
            l.filter_cutoff_hz,
            0.1,
            0.45 * l.rate_hz,
        )?;
        let e = &self.estimation;
        check_range(
            "estimation.position_bandwidth_rad_s",
            e.position_bandwidth_rad_s,
            0.1,
            100.0,
        )?;
        check_range(
            "estimation.attitude_correction",
            e.attitude_correction,
            0.0,
            1.0,
        )?;
        check_range("estimation.gyro_bias_gain", e.gyro_bias_gain, 0.0, 0.1)?;
        let o = &self.outer;
        let t = "outer";
        let k = |n: &str| format!("{t}.{n}");
        check_range(&k("pos_gain_horizontal"), o.pos_gain_horizontal, 0.0, 20.0)?;
        check_range(&k("pos_gain_vertical"), o.pos_gain_vertical, 0.0, 20.0)?;
        check_range(
            &k("speed_gain_horizontal"),
            o.speed_gain_horizontal,
            0.0,
            20.0,
        )?;
        check_range(&k("speed_gain_vertical"), o.speed_gain_vertical, 0.0, 20.0)?;
        check_positive(&k("max_speed_mps"), o.max_speed_mps, 20.0)?;
        check_range(&k("min_airspeed_mps"), o.min_airspeed_mps, 0.0, 30.0)?;
        check_positive(&k("max_descent_speed_mps"), o.max_descent_speed_mps, 20.0)?;
        check_range(&k("fence_x_max_m"), o.fence_x_max_m, -20.0, 20.0)?;
        check_positive(&k("fence_decel_mps2"), o.fence_decel_mps2, 50.0)?;
        check_range(&k("fence_z_weight"), o.fence_z_weight, 0.0, 1.0)?;
        check_positive(
            &k("max_accel_horizontal_base_mps2"),
            o.max_accel_horizontal_base_mps2,
            50.0,
        )?;
        check_range(
            &k("max_accel_horizontal_per_airspeed"),
            o.max_accel_horizontal_per_airspeed,
            0.0,
            5.0,
        )?;
        check_positive(
            &k("max_accel_vertical_mps2"),
            o.max_accel_vertical_mps2,
            50.0,
        )?;
        for (i, v) in o.accel_error_limit_mps2.iter().enumerate() {
            check_positive(&format!("{t}.accel_error_limit_mps2[{i}]"), *v, 100.0)?;
        }
        check_range(&k("max_bank_deg"), o.max_bank_deg, 1.0, 80.0)?;
        check_range(&k("min_pitch_deg"), o.min_pitch_deg, -80.0, 0.0)?;
        check_range(&k("max_pitch_deg"), o.max_pitch_deg, 0.0, 80.0)?;
        check_positive(
            &k("lift_accel_per_rad_per_v2"),
            o.lift_accel_per_rad_per_v2,
            100.0,
        )?;
        check_range(&k("zero_lift_alpha_rad"), o.zero_lift_alpha_rad, -0.5, 0.5)?;
        check_range(
            &k("drag_per_lift_per_rad"),
            o.drag_per_lift_per_rad,
            0.0,
            10.0,
        )?;
        check_range(&k("pitch_x_gain"), o.pitch_x_gain, 0.0, 10.0)?;
        check_positive(&k("thrust_accel_per_unit"), o.thrust_accel_per_unit, 1.0)?;
        check_positive(&k("thrust_units_full"), o.thrust_units_full, 1e6)?;
        for (i, v) in o.wv.iter().enumerate() {
            check_positive(&format!("{t}.wv[{i}]"), *v, 1e6)?;
        }
        for (i, v) in o.wu.iter().enumerate() {
            check_positive(&format!("{t}.wu[{i}]"), *v, 1e6)?;
        }
        check_positive(&k("gamma"), o.gamma, 1e12)?;
        check_range(
            &k("preferred_thrust_increment"),
            o.preferred_thrust_increment,
            -o.thrust_units_full,
            0.0,
        )?;
        check_range(&k("max_iterations"), o.max_iterations as f64, 1.0, 1000.0)?;
        check_positive(
            &k("heading_waypoint_upstream_m"),
            o.heading_waypoint_upstream_m,
            1000.0,
        )?;
        let i = &self.inner;
        for a in 0..3 {
            check_range(&format!("inner.att_gain[{a}]"), i.att_gain[a], 0.0, 100.0)?;
            check_range(&format!("inner.rate_gain[{a}]"), i.rate_gain[a], 0.0, 200.0)?;
            check_positive(
                &format!("inner.max_rate_rad_s[{a}]"),
                i.max_rate_rad_s[a],
                20.0,
            )?;
            check_positive(&format!("inner.wv[{a}]"), i.wv[a], 1e6)?;
        }
        check_positive("inner.airspeed_clamp_mps[0]", i.airspeed_clamp_mps[0], 50.0)?;
        check_range(
            "inner.airspeed_clamp_mps[1]",
            i.airspeed_clamp_mps[1],
            i.airspeed_clamp_mps[0],
            100.0,
        )?;
        for (n, eff) in [
            ("roll_eff", i.roll_eff),
            ("pitch_eff", i.pitch_eff),
            ("yaw_eff", i.yaw_eff),
        ] {
            let at = |v: f64| eff[0] + eff[1] * v * v;
            let (lo, hi) = (at(i.airspeed_clamp_mps[0]), at(i.airspeed_clamp_mps[1]));
            if !(lo.is_finite() && hi.is_finite())
                || lo == 0.0
                || hi == 0.0
                || lo.signum() != hi.signum()
            {
                return Err(ConfigError::new(
                    format!("inner.{n}"),
                    format!(
                        "{eff:?} gives an effectiveness that is zero or changes sign within the airspeed clamp"
                    ),
                ));
            }
        }
        for (a, w) in i.wu.iter().enumerate() {
            check_positive(&format!("inner.wu[{a}]"), *w, 1e6)?;
        }
        check_positive("inner.gamma", i.gamma, 1e12)?;
        check_range("inner.max_iterations", i.max_iterations as f64, 1.0, 1000.0)?;
        let a = &self.actuators;
        check_range(
            "actuators.servo_filter_per_tick",
            a.servo_filter_per_tick,
            1e-4,
            1.0,
        )?;
        check_range(
            "actuators.motor_filter_per_tick",
            a.motor_filter_per_tick,
            1e-4,
            1.0,
        )?;
        check_positive(
            "actuators.servo_rate_limit_deg_s",
            a.servo_rate_limit_deg_s,
            5000.0,
        )?;
        check_positive("actuators.elevator_limit_deg", a.elevator_limit_deg, 60.0)?;
        check_positive("actuators.aileron_limit_deg", a.aileron_limit_deg, 60.0)?;
        check_positive("actuators.rudder_limit_deg", a.rudder_limit_deg, 60.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_loads() {
        let c = ControllerConfig::default_config();
        assert_eq!(c.outer.gamma, 1e6);
    }

    #[test]
    fn bad_gain_names_key() {
        let text = DEFAULT_CONTROLLER.replace(
            "gamma = 1.0e6                    # ref/paper",
            "gamma = -1.0",
        );
        let e = ControllerConfig::from_str(&text, "c.toml").unwrap_err();
        assert_eq!(e.key, "outer.gamma");
        assert!(e.to_string().starts_with("c.toml: outer.gamma"));
    }
}
