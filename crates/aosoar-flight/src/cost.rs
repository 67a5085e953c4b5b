//! The AOSearch cost (paper, eq. 6): `C = k1 T + k2 |xdot| + k3 |zdot| + k4 |q|`, T the throttle
//! in %, xdot and zdot the ground speeds (m/s) along x and z, q the pitch rate (rad/s), averaged
//! over a decision window. Computed from what the aircraft measures (motion-capture velocity
//! estimate, gyro), as on board.

use serde::Deserialize;

/// Gains of eq. 6 (paper: k1 = 9.6, k2 = 1.6, k3 = 1.0, k4 = 10), from a task's `[cost]` table;
/// [`CostGains::default`] is the built-in `default` task's (`configs/tasks/default.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostGains {
    pub k1_per_pct: f64,
    pub k2_s_per_m: f64,
    pub k3_s_per_m: f64,
    pub k4_s_per_rad: f64,
}

impl Default for CostGains {
    fn default() -> Self {
        crate::Task::load("default")
            .expect("the built-in default task is valid")
            .cost_gains()
    }
}

/// Running means of the cost's terms.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CostTerms {
    /// The commanded throttle, %: what the cost weighs (the onboard search read the command).
    pub throttle_pct: f64,
    /// The throttle the motor receives after the ESC's start threshold, %: logged beside it.
    pub motor_throttle_pct: f64,
    pub abs_xdot_mps: f64,
    pub abs_zdot_mps: f64,
    pub abs_pitch_rate_rad_s: f64,
    pub samples: u64,
}

impl CostTerms {
    #[inline]
    pub fn add(
        &mut self,
        throttle_pct: f64,
        motor_throttle_pct: f64,
        xdot: f64,
        zdot: f64,
        pitch_rate: f64,
    ) {
        self.throttle_pct += throttle_pct;
        self.motor_throttle_pct += motor_throttle_pct;
        self.abs_xdot_mps += xdot.abs();
        self.abs_zdot_mps += zdot.abs();
        self.abs_pitch_rate_rad_s += pitch_rate.abs();
        self.samples += 1;
    }

    /// Means over the samples added.
    pub fn mean(&self) -> CostTerms {
        let n = self.samples.max(1) as f64;
        CostTerms {
            throttle_pct: self.throttle_pct / n,
            motor_throttle_pct: self.motor_throttle_pct / n,
            abs_xdot_mps: self.abs_xdot_mps / n,
            abs_zdot_mps: self.abs_zdot_mps / n,
            abs_pitch_rate_rad_s: self.abs_pitch_rate_rad_s / n,
            samples: self.samples,
        }
    }

    /// Cost of the mean terms.
    pub fn cost(&self, k: &CostGains) -> f64 {
        let m = self.mean();
        k.k1_per_pct * m.throttle_pct
            + k.k2_s_per_m * m.abs_xdot_mps
            + k.k3_s_per_m * m.abs_zdot_mps
            + k.k4_s_per_rad * m.abs_pitch_rate_rad_s
    }
}
