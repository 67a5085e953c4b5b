//! What the aircraft can measure: gyro and accelerometer (white noise plus a bias drawn once per
//! flight), the pitot airspeed (noise), and motion capture (position and attitude with noise,
//! sampled at its own rate and delivered after its latency, held between samples).
//! Every random stream comes from the flight's seed.

use crate::config::SensorParams;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::VecDeque;

/// One tick's sensor outputs: everything an autopilot is allowed to see.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorReadings {
    /// Body rates, rad/s (FRD).
    pub gyro_rad_s: Vector3<f64>,
    /// Specific force, m/s^2 (FRD): what an accelerometer reads (0, 0, -g) when level at rest.
    pub accel_mps2: Vector3<f64>,
    /// Indicated airspeed along the pitot (body x), m/s.
    pub airspeed_mps: f64,
    /// Motion capture position, tunnel frame, m (latest delivered sample).
    pub mocap_position_m: Vector3<f64>,
    /// Motion capture attitude, body FRD to the local north-east-down frame (N = tunnel x,
    /// E = -tunnel y, D = -tunnel z).
    pub mocap_attitude: UnitQuaternion<f64>,
    /// Time the delivered motion-capture sample was taken, s.
    pub mocap_time_s: f64,
}

/// Truth handed to the sensor models each tick.
pub struct SensorTruth<'a> {
    pub time_s: f64,
    pub omega_b: &'a Vector3<f64>,
    pub specific_force_b: &'a Vector3<f64>,
    pub axial_airspeed_mps: f64,
    pub position_t: &'a Vector3<f64>,
    pub attitude_nb: &'a UnitQuaternion<f64>,
}

/// The sensor models' state.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Sensors {
    params: SensorParams,
    rng: Xoshiro256PlusPlus,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    next_capture_s: f64,
    in_flight: VecDeque<(f64, Vector3<f64>, UnitQuaternion<f64>)>,
    delivered: (f64, Vector3<f64>, UnitQuaternion<f64>),
}

impl Sensors {
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    pub fn new(params: &SensorParams, seed: u64) -> Self {
        let mut s = Self {
            params: params.clone(),
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            next_capture_s: 0.0,
            in_flight: VecDeque::new(),
            delivered: (
                f64::NEG_INFINITY,
                Vector3::zeros(),
                UnitQuaternion::identity(),
            ),
        };
        s.reset(seed, 0.0, &Vector3::zeros(), &UnitQuaternion::identity());
        s
    }

    fn gauss(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
    }

    fn gauss3(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.gauss(), self.gauss(), self.gauss()) * sigma
    }

    /// Start a flight: new biases, the motion capture primed with the initial pose.
    pub fn reset(
        &mut self,
        seed: u64,
        time_s: f64,
        position_t: &Vector3<f64>,
        attitude_nb: &UnitQuaternion<f64>,
    ) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        self.gyro_bias = self.gauss3(self.params.gyro_bias_rad_s);
        self.accel_bias = self.gauss3(self.params.accel_bias_mps2);
        self.in_flight.clear();
        self.delivered = (time_s, *position_t, *attitude_nb);
        self.next_capture_s = time_s;
    }

    /// Read every sensor at this tick.
    pub fn read(&mut self, truth: &SensorTruth<'_>) -> SensorReadings {
        let p = self.params.clone();
        let gyro = truth.omega_b + self.gyro_bias + self.gauss3(p.gyro_noise_rad_s);
        let accel = truth.specific_force_b + self.accel_bias + self.gauss3(p.accel_noise_mps2);
        let airspeed = truth.axial_airspeed_mps + p.airspeed_noise_mps * self.gauss();

        // Motion capture: capture at its rate, deliver after the latency.
        if truth.time_s + 1e-12 >= self.next_capture_s {
            let pos = truth.position_t + self.gauss3(p.mocap_noise_m);
            // Attitude noise: a small rotation whose angle per axis is ~ position noise / marker
            // baseline.
            // The rotation by the small vector `tilt` (~0.01 rad) as the normalised quaternion
            // (1, tilt/2): its angle is off by tilt^2/12 relative (1e-5), and it needs no sin/cos.
            let tilt = self.gauss3(p.mocap_noise_m / p.mocap_marker_baseline_m);
            let half = 0.5 * tilt;
            let att = truth.attitude_nb
                * UnitQuaternion::from_quaternion(Quaternion::new(1.0, half.x, half.y, half.z));
            self.in_flight.push_back((truth.time_s, pos, att));
            self.next_capture_s += 1.0 / p.mocap_rate_hz;
            if self.next_capture_s < truth.time_s {
                self.next_capture_s = truth.time_s + 1.0 / p.mocap_rate_hz;
            }
        }
        while let Some(&(t, _, _)) = self.in_flight.front() {
            if t + p.mocap_latency_s <= truth.time_s + 1e-12 {
                self.delivered = self.in_flight.pop_front().expect("front exists");
            } else {
                break;
            }
        }
        SensorReadings {
            gyro_rad_s: gyro,
            accel_mps2: accel,
            airspeed_mps: airspeed,
            mocap_position_m: self.delivered.1,
            mocap_attitude: self.delivered.2,
            mocap_time_s: self.delivered.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PlantConfig;

    #[test]
    fn mocap_arrives_after_its_latency_and_at_its_rate() {
        let c = PlantConfig::default_config();
        let p = c.aircraft.sensors.clone();
        let mut s = Sensors::new(&p, 1);
        let q = UnitQuaternion::identity();
        let mut deliveries = Vec::new();
        let mut last_t = f64::NEG_INFINITY;
        for i in 0..1000 {
            let t = i as f64 * 0.002;
            let pos = Vector3::new(t, 0.0, 0.0); // moves 1 m/s in x
            let r = s.read(&SensorTruth {
                time_s: t,
                omega_b: &Vector3::zeros(),
                specific_force_b: &Vector3::zeros(),
                axial_airspeed_mps: 0.0,
                position_t: &pos,
                attitude_nb: &q,
            });
            if r.mocap_time_s > last_t && t > 0.1 {
                deliveries.push(r.mocap_time_s);
                assert!(t - r.mocap_time_s >= p.mocap_latency_s - 1e-9);
                // The delivered position is where the aircraft was when captured.
                assert!((r.mocap_position_m.x - r.mocap_time_s).abs() < 6.0 * p.mocap_noise_m);
            }
            last_t = r.mocap_time_s;
        }
        let rate = (deliveries.len() - 1) as f64 / (deliveries.last().unwrap() - deliveries[0]);
        // The 500 Hz tick quantises 360 Hz captures: the mean rate is still 360 Hz.
        assert!(
            (rate - p.mocap_rate_hz).abs() / p.mocap_rate_hz < 0.05,
            "rate {rate}"
        );
    }

    #[test]
    fn same_seed_same_readings() {
        let p = PlantConfig::default_config().aircraft.sensors;
        let run = |seed| {
            let mut s = Sensors::new(&p, seed);
            let z = Vector3::zeros();
            let q = UnitQuaternion::identity();
            (0..50)
                .map(|i| {
                    s.read(&SensorTruth {
                        time_s: i as f64 * 0.002,
                        omega_b: &z,
                        specific_force_b: &z,
                        axial_airspeed_mps: 9.0,
                        position_t: &z,
                        attitude_nb: &q,
                    })
                    .gyro_rad_s
                    .x
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }
}
