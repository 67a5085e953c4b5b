//! The AOSearch cost (paper, eq. 6): `C = k1 T + k2 |xdot| + k3 |zdot| + k4 |q|`, T the throttle
//! in %, xdot and zdot the ground speeds (m/s) along x and z, q the pitch rate (rad/s), averaged
//! over a decision window. Computed from what the aircraft measures (motion-capture velocity
//! estimate, gyro), as on board. [`CostTerms`] also averages the magnitude of the outer loop's
//! commanded pitch increment, the last term of the reference implementation's later cost
//! (docs/aosearch.md), which the env's cost and reward leave out.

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
        /// The `[cost]` table of the default task, of which only the gains are read here.
        #[derive(Deserialize)]
        struct Cost {
            k1_per_pct: f64,
            k2_s_per_m: f64,
            k3_s_per_m: f64,
            k4_s_per_rad: f64,
        }
        #[derive(Deserialize)]
        struct DefaultTask {
            cost: Cost,
        }
        let task: DefaultTask = toml::from_str(include_str!("../../../configs/tasks/default.toml"))
            .expect("the built-in default task is valid");
        let c = task.cost;
        CostGains {
            k1_per_pct: c.k1_per_pct,
            k2_s_per_m: c.k2_s_per_m,
            k3_s_per_m: c.k3_s_per_m,
            k4_s_per_rad: c.k4_s_per_rad,
        }
    }
}

/// Running means of the cost's terms (sums until [`CostTerms::mean`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CostTerms {
    /// The commanded throttle, %: what the cost weighs (the onboard search read the command).
    pub throttle_pct: f64,
    /// The throttle the motor receives after the ESC's start threshold, %: logged beside it.
    pub motor_throttle_pct: f64,
    pub abs_xdot_mps: f64,
    pub abs_zdot_mps: f64,
    pub abs_pitch_rate_rad_s: f64,
    /// |pitch increment| the outer loop's WLS allocated (rad, the guidance's `du[1]`): not in
    /// [`CostTerms::cost`]; the reference implementation's later search weighs it instead of
    /// the pitch rate.
    pub abs_pitch_increment_rad: f64,
    pub samples: u64,
}

impl CostTerms {
    /// One tick: throttle (%), ground speeds along x and z (m/s), pitch rate (rad/s) and the
    /// outer loop's commanded pitch increment (rad).
    #[inline]
    pub fn add(
        &mut self,
        throttle_pct: f64,
        motor_throttle_pct: f64,
        xdot: f64,
        zdot: f64,
        pitch_rate: f64,
        pitch_increment: f64,
    ) {
        self.throttle_pct += throttle_pct;
        self.motor_throttle_pct += motor_throttle_pct;
        self.abs_xdot_mps += xdot.abs();
        self.abs_zdot_mps += zdot.abs();
        self.abs_pitch_rate_rad_s += pitch_rate.abs();
        self.abs_pitch_increment_rad += pitch_increment.abs();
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
            abs_pitch_increment_rad: self.abs_pitch_increment_rad / n,
            samples: self.samples,
        }
    }

    /// Cost of the mean terms (paper eq. 6: the pitch rate, not the pitch increment).
    pub fn cost(&self, k: &CostGains) -> f64 {
        let m = self.mean();
        k.k1_per_pct * m.throttle_pct
            + k.k2_s_per_m * m.abs_xdot_mps
            + k.k3_s_per_m * m.abs_zdot_mps
            + k.k4_s_per_rad * m.abs_pitch_rate_rad_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each term's mean is the mean of the magnitudes added; the pitch increment stays out of
    /// the cost.
    #[test]
    fn the_means_are_those_of_what_was_added_and_the_pitch_increment_is_not_in_the_cost() {
        let mut t = CostTerms::default();
        assert_eq!(t.mean().abs_pitch_increment_rad, 0.0);
        let ticks = [
            (20.0, 0.1, -0.2, 0.3, -0.02),
            (10.0, -0.3, 0.4, -0.1, 0.06),
            (0.0, 0.2, 0.0, 0.2, -0.01),
        ];
        for (thr, xdot, zdot, q, dtheta) in ticks {
            t.add(thr, 0.5 * thr, xdot, zdot, q, dtheta);
        }
        let m = t.mean();
        assert_eq!(m.samples, 3);
        assert!((m.motor_throttle_pct - 5.0).abs() < 1e-12);
        assert!((m.abs_pitch_increment_rad - 0.09 / 3.0).abs() < 1e-15);
        assert!((m.abs_pitch_rate_rad_s - 0.6 / 3.0).abs() < 1e-15);
        assert!((m.throttle_pct - 10.0).abs() < 1e-12);
        assert!((m.abs_xdot_mps - 0.2).abs() < 1e-15 && (m.abs_zdot_mps - 0.2).abs() < 1e-15);
        let k = CostGains {
            k1_per_pct: 9.6,
            k2_s_per_m: 1.6,
            k3_s_per_m: 1.0,
            k4_s_per_rad: 10.0,
        };
        let mut without = t;
        without.abs_pitch_increment_rad = 0.0;
        assert_eq!(t.cost(&k), without.cost(&k));
        assert!((t.cost(&k) - (96.0 + 0.32 + 0.2 + 2.0)).abs() < 1e-12);
    }
}
