//! The observation an agent gets at a decision: what the aircraft itself knows (never the wind),
//! the last decision's cost terms, the setpoint and the time left. Its layout (name and unit of
//! every entry) and its bounds live here, so that the Python side reads them instead of keeping
//! its own list.

use crate::task::Task;
use aosoar_autopilot::ControllerConfig;
use aosoar_config::{ConfigError, SLOPE_RANGE_DEG, check_positive, from_toml_str};
use aosoar_plant::config::PlantConfig;
use serde::Deserialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// Length of the observation.
pub const OBSERVATION_LEN: usize = 23;

/// Every entry of the observation in order: (name, unit). Positions and setpoints in the tunnel
/// frame; angles the estimate's roll, pitch, yaw (Z-Y-X Euler angles of body to tunnel frame).
pub const OBSERVATION_FIELDS: [(&str, &str); OBSERVATION_LEN] = [
    ("x", "m"),
    ("y", "m"),
    ("z", "m"),
    ("vx", "m/s"),
    ("vy", "m/s"),
    ("vz", "m/s"),
    ("roll", "rad"),
    ("pitch", "rad"),
    ("yaw", "rad"),
    ("p", "rad/s"),
    ("q", "rad/s"),
    ("r", "rad/s"),
    ("airspeed", "m/s"),
    ("throttle_cmd_pct", "%"),
    ("mean_throttle_pct", "%"),
    ("mean_abs_xdot", "m/s"),
    ("mean_abs_zdot", "m/s"),
    ("mean_abs_pitch_rate", "rad/s"),
    ("setpoint_x", "m"),
    ("setpoint_y", "m"),
    ("setpoint_z", "m"),
    ("mean_abs_pitch_increment", "rad"),
    ("time_left_s", "s"),
];

const BUILT_IN: &str = include_str!("../../../configs/observation.toml");

/// `configs/observation.toml`: the bounds no other file gives.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationParams {
    /// Bound of every speed entry (velocity, airspeed, mean |xdot|, |zdot|), m/s.
    pub speed_bound_mps: f64,
    /// Bound of the gyro rates and the mean |pitch rate|, rad/s.
    pub rate_bound_rad_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationFile {
    observation: ObservationParams,
}

impl ObservationParams {
    /// The repository's `configs/observation.toml`, compiled in.
    pub fn built_in() -> Self {
        Self::from_str(BUILT_IN, "configs/observation.toml (built in)")
            .expect("the built-in observation.toml is valid")
    }

    pub fn from_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let f: ObservationFile = from_toml_str(text, origin)?;
        f.observation
            .validate()
            .map_err(|e| e.in_table("observation").in_file(origin))?;
        Ok(f.observation)
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("speed_bound_mps", self.speed_bound_mps, 1e3)?;
        check_positive("rate_bound_rad_s", self.rate_bound_rad_s, 1e3)
    }
}

impl Default for ObservationParams {
    fn default() -> Self {
        Self::built_in()
    }
}

/// The observation space's bounds (low, high) for a task: derived from the hall (positions), the
/// task's search region over every slope a flight may set (setpoints; y, always 0, within the
/// hall's width: a space with equal bounds is flagged by Gymnasium's checker), the controller's
/// pitch limits (the pitch increment), its horizon (time left) and [`ObservationParams`].
pub fn bounds(
    task: &Task,
    plant: &PlantConfig,
    controller: &ControllerConfig,
) -> ([f64; OBSERVATION_LEN], [f64; OBSERVATION_LEN]) {
    let g = &plant.tunnel;
    let o = task.observation_params();
    let (v, w) = (o.speed_bound_mps, o.rate_bound_rad_s);
    let floor = g.floor_z();
    // The hall reaches from its end downstream to the back of the nozzle block.
    let (x_lo, x_hi) = (-g.hall_length_m, g.nozzle_block_depth_m);
    let (y_hi, z_hi) = (0.5 * g.hall_width_m, floor + g.hall_height_m);
    // The search region moves with the ramp's top edge: its union over every slope a flight may
    // set (a reset's options may leave the task's range; the edge moves monotonically with the
    // slope, so the ends of the range bound it).
    let (s_lo, s_hi) = SLOPE_RANGE_DEG;
    let (((ax0, ax1), (az0, az1)), ((bx0, bx1), (bz0, bz1))) = (
        task.search_region.bounds(g, s_lo),
        task.search_region.bounds(g, s_hi),
    );
    let pitch_span = (controller.outer.max_pitch_deg - controller.outer.min_pitch_deg).to_radians();
    let low = [
        x_lo,
        -y_hi,
        floor,
        -v,
        -v,
        -v,
        -PI,
        -FRAC_PI_2,
        -PI,
        -w,
        -w,
        -w,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        ax0.min(bx0),
        -y_hi,
        az0.min(bz0),
        0.0,
        0.0,
    ];
    let high = [
        x_hi,
        y_hi,
        z_hi,
        v,
        v,
        v,
        PI,
        FRAC_PI_2,
        PI,
        w,
        w,
        w,
        v,
        100.0,
        100.0,
        v,
        v,
        w,
        ax1.max(bx1),
        y_hi,
        az1.max(bz1),
        pitch_span,
        task.horizon_s,
    ];
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bound_is_finite_and_ordered() {
        let p = PlantConfig::default_config();
        let c = ControllerConfig::default_config();
        for (name, _) in crate::task::BUILT_IN {
            let t = Task::load(name).unwrap();
            let (lo, hi) = bounds(&t, &p, &c);
            for i in 0..OBSERVATION_LEN {
                assert!(lo[i].is_finite() && hi[i].is_finite(), "{name} {i}");
                assert!(
                    lo[i] <= hi[i],
                    "{name}: {} {} > {}",
                    OBSERVATION_FIELDS[i].0,
                    lo[i],
                    hi[i]
                );
            }
            assert_eq!(hi[OBSERVATION_LEN - 1], t.horizon_s);
        }
    }

    #[test]
    fn a_bad_bound_names_its_key() {
        let text = BUILT_IN.replace("speed_bound_mps = 40.0", "speed_bound_mps = -1.0");
        let e = ObservationParams::from_str(&text, "o.toml").unwrap_err();
        assert_eq!(e.key, "observation.speed_bound_mps");
        assert_eq!(e.file.as_deref(), Some("o.toml"));
    }
}
