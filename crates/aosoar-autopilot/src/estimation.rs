//! State estimation from the sensors alone: attitude from the gyro, corrected towards each
//! motion-capture attitude, with the gyro's bias estimated from the corrections (Mahony et al.,
//! "Nonlinear complementary filters on the special orthogonal group", IEEE TAC 2008) — a gyro
//! bias b left in the rate loop would hold the attitude off its reference by b / K_att; position, velocity and the accelerometer's bias from a third-order
//! complementary filter of the accelerometer and the motion-capture position (error poles all at
//! -w: gains 3w, 3w^2, w^3), with the capture latency compensated by comparing each sample with
//! the estimate of when it was taken. Without the bias state an accelerometer bias b would hold
//! the INDI outer loop off its setpoint by b / (K_v K_pos); real autopilots estimate it likewise.

use crate::config::EstimationParams;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Sensor outputs, as the autopilot receives them (the plant's `SensorReadings`, converted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    pub time_s: f64,
    /// Body rates, rad/s (FRD).
    pub gyro_rad_s: [f64; 3],
    /// Specific force, m/s^2 (FRD).
    pub accel_mps2: [f64; 3],
    /// Pitot airspeed, m/s.
    pub airspeed_mps: f64,
    /// Latest motion-capture position, tunnel frame (x upstream, y left, z up), m.
    pub mocap_position_m: [f64; 3],
    /// Latest motion-capture attitude: body FRD -> local NED (tunnel x, -y, -z), [w, x, y, z].
    pub mocap_attitude_wxyz: [f64; 4],
    /// When that motion-capture sample was taken, s.
    pub mocap_time_s: f64,
}

impl Measurements {
    pub fn is_finite(&self) -> bool {
        self.time_s.is_finite()
            && self.gyro_rad_s.iter().all(|v| v.is_finite())
            && self.accel_mps2.iter().all(|v| v.is_finite())
            && self.airspeed_mps.is_finite()
            && self.mocap_position_m.iter().all(|v| v.is_finite())
            && self.mocap_attitude_wxyz.iter().all(|v| v.is_finite())
            && self.mocap_time_s.is_finite()
    }
}

fn quat(wxyz: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]))
}

/// Tunnel <-> local NED (flip y and z).
#[inline]
pub fn flip(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// The estimate the control loops use.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    pub position_t: Vector3<f64>,
    pub velocity_t: Vector3<f64>,
    pub attitude_nb: UnitQuaternion<f64>,
    /// Body rates, gyro less its estimated bias, rad/s.
    pub omega_b: Vector3<f64>,
    /// Estimated gyro bias, rad/s.
    pub gyro_bias_b: Vector3<f64>,
    /// Measured acceleration over ground, tunnel frame (specific force rotated, plus gravity,
    /// less the estimated accelerometer bias).
    pub acceleration_t: Vector3<f64>,
    /// Estimated accelerometer bias, expressed in the tunnel frame, m/s^2.
    pub accel_bias_t: Vector3<f64>,
    pub airspeed_mps: f64,
}

/// Ticks of position history kept for the latency compensation: 64 ms at 500 Hz, more than the
/// largest latency compensated (`MAX_LATENCY_S`; a flight checks its plant against both, the
/// history in seconds at the plant's tick rate being `(HISTORY - 1) / tick_hz`).
pub const HISTORY: usize = 32;
/// Largest motion-capture latency the estimator can compensate, s.
pub const MAX_LATENCY_S: f64 = 0.05;

#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Estimator {
    params: EstimationParams,
    gravity_mps2: f64,
    dt_s: f64,
    est: Estimate,
    last_mocap_time_s: f64,
    /// Ring buffer of (time, predicted position); `head` is the next slot, `len` the fill.
    history: [(f64, Vector3<f64>); HISTORY],
    head: usize,
    len: usize,
}

impl Estimator {
    pub fn new(params: &EstimationParams, dt_s: f64, gravity_mps2: f64) -> Self {
        Self {
            params: *params,
            gravity_mps2,
            dt_s,
            est: Estimate {
                position_t: Vector3::zeros(),
                velocity_t: Vector3::zeros(),
                attitude_nb: UnitQuaternion::identity(),
                omega_b: Vector3::zeros(),
                gyro_bias_b: Vector3::zeros(),
                acceleration_t: Vector3::zeros(),
                accel_bias_t: Vector3::zeros(),
                airspeed_mps: 0.0,
            },
            last_mocap_time_s: f64::NEG_INFINITY,
            history: [(f64::NEG_INFINITY, Vector3::zeros()); HISTORY],
            head: 0,
            len: 0,
        }
    }

    /// Initialise from the first measurements (at rest over ground).
    pub fn reset(&mut self, m: &Measurements) {
        self.est.position_t = Vector3::from(m.mocap_position_m);
        self.est.velocity_t = Vector3::zeros();
        self.est.attitude_nb = quat(m.mocap_attitude_wxyz);
        self.est.omega_b = Vector3::from(m.gyro_rad_s);
        self.est.gyro_bias_b = Vector3::zeros();
        self.est.acceleration_t = Vector3::zeros();
        self.est.accel_bias_t = Vector3::zeros();
        self.est.airspeed_mps = m.airspeed_mps;
        self.last_mocap_time_s = m.mocap_time_s;
        self.len = 0;
        self.head = 0;
    }

    /// The predicted position at the recorded tick nearest to `t`.
    fn position_at(&self, t: f64) -> Option<Vector3<f64>> {
        let mut best: Option<(f64, Vector3<f64>)> = None;
        for k in 0..self.len {
            let (tk, pk) = self.history[(self.head + HISTORY - 1 - k) % HISTORY];
            let d = (tk - t).abs();
            match best {
                Some((bd, _)) if bd <= d => break, // times only grow further apart going back
                _ => best = Some((d, pk)),
            }
        }
        best.map(|b| b.1)
    }

    pub fn estimate(&self) -> &Estimate {
        &self.est
    }

    /// One tick of the filter.
    pub fn update(&mut self, m: &Measurements) -> &Estimate {
        let dt = self.dt_s;
        let omega = Vector3::from(m.gyro_rad_s) - self.est.gyro_bias_b;
        // Attitude: integrate the gyro (exact for a constant rate over the tick).
        self.est.attitude_nb *= UnitQuaternion::from_scaled_axis(omega * dt);
        // Acceleration over ground from the accelerometer.
        let f_n = self.est.attitude_nb * Vector3::from(m.accel_mps2);
        let mut a_t = flip(&f_n) - self.est.accel_bias_t;
        a_t.z -= self.gravity_mps2;
        // Predict.
        self.est.position_t += self.est.velocity_t * dt + a_t * (0.5 * dt * dt);
        self.est.velocity_t += a_t * dt;
        self.history[self.head] = (m.time_s, self.est.position_t);
        self.head = (self.head + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        // Correct with a new motion-capture sample, against the estimate of its capture time.
        if m.mocap_time_s > self.last_mocap_time_s {
            let gap = (m.mocap_time_s - self.last_mocap_time_s).min(0.1);
            self.last_mocap_time_s = m.mocap_time_s;
            let then = self
                .position_at(m.mocap_time_s)
                .unwrap_or(self.est.position_t);
            let innovation = Vector3::from(m.mocap_position_m) - then;
            let w = self.params.position_bandwidth_rad_s;
            let (kp, kv, kb) = ((3.0 * w * gap).min(1.0), 3.0 * w * w * gap, w * w * w * gap);
            let dp = innovation * kp;
            self.est.position_t += dp;
            self.est.velocity_t += innovation * kv;
            self.est.accel_bias_t -= innovation * kb;
            for k in 0..self.len {
                self.history[(self.head + HISTORY - 1 - k) % HISTORY].1 += dp;
            }
            let target = quat(m.mocap_attitude_wxyz);
            let err = (self.est.attitude_nb.inverse() * target).scaled_axis();
            self.est.gyro_bias_b -= err * self.params.gyro_bias_gain;
            self.est.attitude_nb = self
                .est
                .attitude_nb
                .slerp(&target, self.params.attitude_correction);
        }
        self.est.omega_b = omega;
        self.est.acceleration_t = a_t;
        self.est.airspeed_mps = m.airspeed_mps;
        &self.est
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ControllerConfig;

    #[test]
    fn learns_the_accelerometer_and_gyro_biases() {
        let c = ControllerConfig::default_config();
        let dt = c.dt_s();
        let mut e = Estimator::new(&c.estimation, dt, 9.81);
        let m = |t: f64| Measurements {
            time_s: t,
            gyro_rad_s: [0.003, -0.002, 0.001],
            // Level and at rest, with a 0.05 m/s^2 bias along body x and a gyro bias.
            accel_mps2: [0.05, 0.0, -9.81],
            airspeed_mps: 9.0,
            mocap_position_m: [0.0, 0.0, 1.0],
            mocap_attitude_wxyz: [1.0, 0.0, 0.0, 0.0],
            mocap_time_s: (t * 360.0).floor() / 360.0,
        };
        e.reset(&m(0.0));
        // 20 s: the bias loop's time constant is ~2.5 s with the configured gains.
        for i in 1..10_000 {
            e.update(&m(i as f64 * dt));
        }
        let est = e.estimate();
        assert!(
            (est.accel_bias_t.x - 0.05).abs() < 1e-3,
            "{:?}",
            est.accel_bias_t
        );
        assert!(
            (est.gyro_bias_b - Vector3::new(0.003, -0.002, 0.001)).norm() < 1e-5,
            "{:?}",
            est.gyro_bias_b
        );
        assert!(est.position_t.x.abs() < 1e-4 && est.velocity_t.x.abs() < 1e-3);
    }

    #[test]
    fn tracks_a_constant_velocity_from_delayed_mocap() {
        let c = ControllerConfig::default_config();
        let dt = c.dt_s();
        let mut e = Estimator::new(&c.estimation, dt, 9.81);
        // The plant's default latency (configs/aircraft.toml).
        let lat = 0.01;
        let level = [1.0, 0.0, 0.0, 0.0];
        let meas = |t: f64| {
            // Captures every 1/360 s, delivered `lat` later; the aircraft moves at 0.5 m/s in x.
            let tc = (((t - lat) * 360.0).floor() / 360.0).max(0.0);
            Measurements {
                time_s: t,
                gyro_rad_s: [0.0; 3],
                accel_mps2: [0.0, 0.0, -9.81],
                airspeed_mps: 9.0,
                mocap_position_m: [0.5 * tc, 0.0, 1.0],
                mocap_attitude_wxyz: level,
                mocap_time_s: tc,
            }
        };
        e.reset(&meas(0.0));
        for i in 1..2500 {
            e.update(&meas(i as f64 * dt));
        }
        let t = 2499.0 * dt;
        let est = e.estimate();
        assert!(
            (est.velocity_t.x - 0.5).abs() < 0.01,
            "{}",
            est.velocity_t.x
        );
        // Latency compensated: the position is where the aircraft is now, not 10 ms ago.
        assert!(
            (est.position_t.x - 0.5 * t).abs() < 0.003,
            "{} vs {}",
            est.position_t.x,
            0.5 * t
        );
    }
}
