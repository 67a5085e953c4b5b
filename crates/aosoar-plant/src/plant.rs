//! The plant: one 500 Hz tick of the aircraft in the tunnel. Actuators move towards the command,
//! the wind (mean field plus Dryden turbulence) is sampled at the centre of gravity and held over
//! the tick, the rigid body is integrated with RK4, the world geometry is checked for contacts,
//! and the sensors are read. The plant knows no controller: it takes actuator commands and gives
//! sensor readings.

use crate::actuators::{ActuatorCommand, ActuatorModel, Actuators};
use crate::aircraft::{Aircraft, mass_model};
use crate::config::PlantConfig;
use crate::faults::PlantFaults;
use crate::rigid_body::{RigidBodyState, rk4_step, tunnel_to_ned};
use crate::sensors::{SensorReadings, SensorTruth, Sensors};
use aosoar_config::{ConfigError, SLOPE_RANGE_DEG, check_range};
use aosoar_geometry::{Obstacle, World};
use aosoar_wind::{Dryden, WindSampler, WindSource};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::sync::Arc;

/// Allowed jet speeds, m/s.
pub const JET_SPEED_RANGE_MPS: (f64, f64) = (0.0, 30.0);

/// Why a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FlightEnd {
    /// The aircraft touched an obstacle (its name in `Obstacle::name`).
    Crash(Obstacle),
    /// It left the jet (above its upper free boundary or beside its side edges).
    LeftJet,
    /// It reached the hall's walls or ceiling.
    LeftHall,
    /// The state stopped being finite.
    NonFinite,
}

impl FlightEnd {
    pub fn reason(&self) -> String {
        match self {
            FlightEnd::Crash(o) => format!("crash: {}", o.name()),
            FlightEnd::LeftJet => "left the jet".into(),
            FlightEnd::LeftHall => "left the hall".into(),
            FlightEnd::NonFinite => "non-finite state".into(),
        }
    }
}

/// Where and how a flight starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    pub body: RigidBodyState,
    pub actuators: Actuators,
}

/// What the wind did at the aircraft on the last tick (truth, for logs and tests).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindAtAircraft {
    pub mean_t: Vector3<f64>,
    /// The gust the airframe feels (u and w span-averaged over the wing).
    pub gust_t: Vector3<f64>,
    /// The gust at a point, what the pitot reads.
    pub point_gust_t: Vector3<f64>,
    pub turbulence_intensity: f64,
}

pub struct Plant {
    config: Arc<PlantConfig>,
    /// The airframe and propeller with their constants taken once (the config does not change).
    aircraft: Aircraft,
    mass: crate::rigid_body::MassModel,
    actuator_model: ActuatorModel,
    wind: WindSampler,
    turbulence: Dryden,
    /// The wing's span average of the u and w gusts over their point value (per flight).
    gust_span_average: f64,
    turbulence_enabled: bool,
    world: World,
    sensors: Sensors,
    state: RigidBodyState,
    actuators: Actuators,
    time_s: f64,
    jet_speed_mps: f64,
    slope_deg: f64,
    wind_at_aircraft: WindAtAircraft,
    readings: SensorReadings,
    ended: Option<FlightEnd>,
    dt_s: f64,
    /// The faults acting now (none unless the flight's plan sets some).
    faults: PlantFaults,
    /// Whether any fault acts: one flag on the hot path instead of the faults' comparisons.
    faulted: bool,
}

/// Everything of a [`Plant`] that changes as it flies (its configuration and the geometry and
/// wind built from it stay with the plant): [`Plant::snapshot`] and [`Plant::restore`].
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PlantState {
    sensors: crate::sensors::Sensors,
    turbulence: Dryden,
    turbulence_enabled: bool,
    state: RigidBodyState,
    actuators: Actuators,
    time_s: f64,
    jet_speed_mps: f64,
    slope_deg: f64,
    wind_at_aircraft: WindAtAircraft,
    readings: SensorReadings,
    ended: Option<FlightEnd>,
    wind_blended: bool,
    faults: PlantFaults,
}

/// Rotation of the air as the aircraft feels it, body axes (Etkin & Reid, "Dynamics of Flight",
/// sec. 7.4): p = dw/dy, q = -dw/dx, r = dv/dx of the wind's body-axis components.
fn air_rotation_b(gradient_t: &[[f64; 3]; 3], r_tb: &Matrix3<f64>) -> Vector3<f64> {
    let g_t = Matrix3::from_fn(|i, j| gradient_t[i][j]);
    // Only three entries of G_b = R^T G_t R are needed: G_b[i][j] = r_i . (G_t r_j), r_k the
    // columns of R (body axes in the tunnel frame).
    let (r0, r1, r2) = (r_tb.column(0), r_tb.column(1), r_tb.column(2));
    let (g_r0, g_r1) = (g_t * r0, g_t * r1);
    Vector3::new(r2.dot(&g_r1), -r2.dot(&g_r0), r1.dot(&g_r0))
}

impl Plant {
    /// A plant at rest at `initial`; `seed` drives the turbulence and the sensors.
    pub fn new(
        config: Arc<PlantConfig>,
        wind: &WindSource,
        initial: InitialState,
        jet_speed_mps: f64,
        slope_deg: f64,
        seed: u64,
    ) -> Result<Self, ConfigError> {
        check_conditions(jet_speed_mps, slope_deg)?;
        let dt_s = config.dt_s();
        let a = &config.aircraft;
        let world = World::new(&config.tunnel, &a.collider, slope_deg)?;
        let mut plant = Self {
            aircraft: Aircraft::new(a, config.simulation.air_density_kgm3),
            mass: mass_model(a, config.simulation.gravity_mps2),
            actuator_model: ActuatorModel::new(
                &a.actuators,
                dt_s,
                crate::propulsion::Propulsion::new(&a.propulsion, 1.0).lagged_command(),
            ),
            wind: wind.sampler(),
            turbulence: Dryden::new(seed, &config.wind.turbulence, dt_s, a.geometry.span_m),
            gust_span_average: aosoar_wind::span_average_factor(
                a.geometry.span_m,
                config.wind.turbulence.length_scale_m,
            ),
            turbulence_enabled: true,
            world,
            sensors: Sensors::new(&a.sensors, seed),
            state: initial.body,
            actuators: initial.actuators,
            time_s: 0.0,
            jet_speed_mps,
            slope_deg,
            wind_at_aircraft: WindAtAircraft::default(),
            readings: SensorReadings {
                gyro_rad_s: Vector3::zeros(),
                accel_mps2: Vector3::zeros(),
                airspeed_mps: 0.0,
                mocap_position_m: initial.body.position_t,
                mocap_attitude: initial.body.attitude_nb,
                mocap_time_s: 0.0,
            },
            ended: None,
            dt_s,
            faults: PlantFaults::default(),
            faulted: false,
            config,
        };
        plant.reset(initial, jet_speed_mps, slope_deg, seed)?;
        Ok(plant)
    }

    /// Start a new flight (same configuration and wind source).
    pub fn reset(
        &mut self,
        initial: InitialState,
        jet_speed_mps: f64,
        slope_deg: f64,
        seed: u64,
    ) -> Result<(), ConfigError> {
        check_conditions(jet_speed_mps, slope_deg)?;
        if !initial.body.is_finite() {
            return Err(ConfigError::new("initial_state", "must be finite"));
        }
        self.state = initial.body;
        self.actuators = initial.actuators;
        self.time_s = 0.0;
        self.ended = None;
        self.set_faults(PlantFaults::default())?;
        self.turbulence.reset(seed);
        self.sensors.reset(
            // A different stream from the turbulence's, from the same seed.
            seed ^ 0x9E37_79B9_7F4A_7C15,
            0.0,
            &initial.body.position_t,
            &initial.body.attitude_nb,
        );
        self.set_conditions(jet_speed_mps, slope_deg)?;
        self.world.reset_cache();
        let air = self.sample_wind();
        if !self.actuators.rotor_rev_per_s.is_finite() {
            let v = self.axial_airspeed(&air);
            self.actuators.rotor_rev_per_s = self
                .aircraft
                .propulsion()
                .steady_rev_per_s(self.actuators.throttle, v);
        }
        self.readings = self.read_sensors(&air, None);
        Ok(())
    }

    /// The plant's changing state, RNGs included.
    pub fn snapshot(&self) -> PlantState {
        PlantState {
            sensors: self.sensors.clone(),
            turbulence: self.turbulence.clone(),
            turbulence_enabled: self.turbulence_enabled,
            state: self.state,
            actuators: self.actuators,
            time_s: self.time_s,
            jet_speed_mps: self.jet_speed_mps,
            slope_deg: self.slope_deg,
            wind_at_aircraft: self.wind_at_aircraft,
            readings: self.readings,
            ended: self.ended,
            wind_blended: self.wind.is_blended(),
            faults: self.faults,
        }
    }

    /// Continue from `s` (a [`Plant::snapshot`] of a plant of the same configuration): the flight
    /// goes on bit for bit as the snapshotted one would. A state of another sensor configuration
    /// is refused.
    pub fn restore(&mut self, s: &PlantState) -> Result<(), ConfigError> {
        if s.sensors.params() != &self.config.aircraft.sensors {
            return Err(ConfigError::new(
                "state",
                "it was taken of a plant with other sensors (aircraft.toml [sensors])",
            ));
        }
        if !s.state.is_finite() && s.ended.is_none() {
            return Err(ConfigError::new("state", "a flying state must be finite"));
        }
        check_conditions(s.jet_speed_mps, s.slope_deg)?;
        s.faults.check()?;
        if s.slope_deg != self.world.slope_deg() {
            self.world.set_slope(s.slope_deg)?;
        }
        self.world.reset_cache();
        self.set_faults(s.faults)?;
        self.wind
            .restore(s.jet_speed_mps, s.slope_deg, s.wind_blended);
        self.sensors = s.sensors.clone();
        self.turbulence = s.turbulence.clone();
        self.turbulence_enabled = s.turbulence_enabled;
        self.state = s.state;
        self.actuators = s.actuators;
        self.time_s = s.time_s;
        self.jet_speed_mps = s.jet_speed_mps;
        self.slope_deg = s.slope_deg;
        self.wind_at_aircraft = s.wind_at_aircraft;
        self.readings = s.readings;
        self.ended = s.ended;
        Ok(())
    }

    /// Change the jet speed (m/s) and the ramp's slope (deg), e.g. from a schedule.
    pub fn set_conditions(
        &mut self,
        jet_speed_mps: f64,
        slope_deg: f64,
    ) -> Result<(), ConfigError> {
        check_conditions(jet_speed_mps, slope_deg)?;
        if slope_deg != self.world.slope_deg() {
            self.world.set_slope(slope_deg)?;
        }
        self.jet_speed_mps = jet_speed_mps;
        self.slope_deg = slope_deg;
        self.wind.set_conditions(jet_speed_mps, slope_deg);
        Ok(())
    }

    /// The faults acting now ([`PlantFaults`]).
    pub fn faults(&self) -> &PlantFaults {
        &self.faults
    }

    /// Fly with `faults` from the next tick on (a flight's fault plan sets them; none after a
    /// reset). Values that cannot be flown are refused and change nothing.
    pub fn set_faults(&mut self, faults: PlantFaults) -> Result<(), ConfigError> {
        faults.check()?;
        let nominal = self.config.aircraft.propulsion.motor.battery_voltage_v;
        self.aircraft
            .propulsion_mut()
            .set_battery_voltage(faults.battery_voltage_v.unwrap_or(nominal));
        self.faults = faults;
        self.faulted = !faults.is_none();
        Ok(())
    }

    /// Turbulence on (default) or off (mean wind only).
    pub fn set_turbulence(&mut self, enabled: bool) {
        self.turbulence_enabled = enabled;
    }

    /// The air at the aircraft for this tick: mean wind plus gust (tunnel frame) and the air's
    /// rotation (body frame) from the mean field's gradient plus the rotary gusts.
    fn sample_wind(&mut self) -> AirAtAircraft {
        let p = self.state.position_t;
        let pos = [p.x, p.y, p.z];
        let (mean, ti) = self.wind.mean_and_intensity(pos);
        let mean_t = Vector3::from(mean.velocity);
        let r_tb = self.state.rotation_tb();
        let mut rotation_b = air_rotation_b(&mean.gradient, &r_tb);
        let mut gust_t = Vector3::zeros();
        let mut point_gust_t = Vector3::zeros();
        if self.turbulence_enabled && self.jet_speed_mps > 0.0 {
            let airspeed = (mean_t - self.state.velocity_t).norm();
            let g = self.turbulence.step(airspeed, ti * self.jet_speed_mps);
            // Dryden gusts are body-axis components (MIL-F-8785C) at a point; the wing feels the
            // span average of u and w (aosoar_wind::span_average_factor), v acts on the fin. The
            // pitot is a point probe: it reads the point gust.
            let k = self.gust_span_average;
            point_gust_t = r_tb * Vector3::from(g.velocity);
            gust_t = r_tb * Vector3::new(k * g.velocity[0], g.velocity[1], k * g.velocity[2]);
            rotation_b += Vector3::from(g.rotation);
        }
        // Only when there is one: adding a zero would turn a -0.0 into +0.0.
        if self.faulted && self.faults.gust_t != Vector3::zeros() {
            gust_t += self.faults.gust_t;
            point_gust_t += self.faults.gust_t;
        }
        self.wind_at_aircraft = WindAtAircraft {
            mean_t,
            gust_t,
            point_gust_t,
            turbulence_intensity: ti,
        };
        AirAtAircraft {
            velocity_t: mean_t + gust_t,
            at_pitot_t: mean_t + point_gust_t,
            rotation_b,
        }
    }

    /// The airspeed along the body x axis (the propeller's), m/s.
    fn axial_airspeed(&self, air: &AirAtAircraft) -> f64 {
        let s = &self.state;
        s.attitude_nb
            .inverse_transform_vector(&tunnel_to_ned(&(s.velocity_t - air.velocity_t)))
            .x
    }

    /// The actuators as the airframe feels them: an elevator of reduced effectiveness deflects
    /// less in effect. (Its lift and moment are linear in its deflection, aero.rs: a factor on
    /// its effect is the same factor on the deflection.)
    fn felt_actuators(&self) -> Actuators {
        let mut a = self.actuators;
        if self.faulted {
            a.surfaces.elevator *= self.faults.elevator_effectiveness;
        }
        a
    }

    fn wrench(
        &self,
        s: &RigidBodyState,
        air: &AirAtAircraft,
        actuators: &Actuators,
    ) -> crate::aero::Wrench {
        let v_air_t = s.velocity_t - air.velocity_t;
        let v_air_b = s
            .attitude_nb
            .inverse_transform_vector(&tunnel_to_ned(&v_air_t));
        let omega_air_b = s.omega_b - air.rotation_b;
        self.aircraft.wrench(&v_air_b, &omega_air_b, actuators)
    }

    /// Read the sensors at the current state; `force_b` is the body force the accelerometer
    /// integrates over its sample (the tick's RK4-weighted mean force, as a delta-velocity IMU
    /// reports it), or None to evaluate it at the current state.
    fn read_sensors(
        &mut self,
        air: &AirAtAircraft,
        force_b: Option<Vector3<f64>>,
    ) -> SensorReadings {
        let s = self.state;
        let force_b = force_b.unwrap_or_else(|| self.wrench(&s, air, &self.felt_actuators()).force);
        let specific_force_b = force_b / self.mass.mass_kg;
        let v_air_b = s
            .attitude_nb
            .inverse_transform_vector(&tunnel_to_ned(&(s.velocity_t - air.at_pitot_t)));
        self.sensors.read(&SensorTruth {
            time_s: self.time_s,
            omega_b: &s.omega_b,
            specific_force_b: &specific_force_b,
            axial_airspeed_mps: v_air_b.x,
            position_t: &s.position_t,
            attitude_nb: &s.attitude_nb,
        })
    }

    /// One tick: actuators, wind, dynamics, geometry, sensors. Returns why the flight ended, if
    /// it did (then further steps change nothing).
    pub fn step(&mut self, command: &ActuatorCommand) -> Option<FlightEnd> {
        if self.ended.is_some() {
            return self.ended;
        }
        if !self.faulted {
            self.actuator_model.step(&mut self.actuators, command);
        } else {
            let command = self.faulted(command);
            self.actuator_model.step(&mut self.actuators, &command);
            self.faults.hold_stuck(&mut self.actuators.surfaces);
        }
        let air = self.sample_wind();
        // The rotor's speed over the tick, from the torques at its start.
        let v = self.axial_airspeed(&air);
        self.actuators.rotor_rev_per_s = self.aircraft.propulsion().step_rotor(
            self.actuators.throttle,
            self.actuators.rotor_rev_per_s,
            v,
            self.dt_s,
        );
        let mass = &self.mass;
        // The actuators themselves when no fault acts (no copy on the hot path).
        let felt_copy;
        let felt = if self.faulted {
            felt_copy = self.felt_actuators();
            &felt_copy
        } else {
            &self.actuators
        };
        // RK4's stage weights 1, 2, 2, 1 (/6) also give the mean force over the tick.
        let mut stage = 0;
        let mut mean_force_b = Vector3::zeros();
        let next = rk4_step(&self.state, self.dt_s, |s| {
            let w = self.wrench(s, &air, felt);
            let weight = if stage == 0 || stage == 3 {
                1.0 / 6.0
            } else {
                2.0 / 6.0
            };
            mean_force_b += w.force * weight;
            stage += 1;
            mass.derivative(s, &w.force, &w.moment)
        });
        self.state = next;
        self.time_s += self.dt_s;
        self.ended = self.check_end();
        if self.ended.is_none() {
            self.readings = self.read_sensors(&air, Some(mean_force_b));
        }
        self.ended
    }

    /// The command as the faults let it reach the actuators: none to a failed motor, scaled by
    /// the voltage for the `curve` model on a sagging battery.
    fn faulted(&self, command: &ActuatorCommand) -> ActuatorCommand {
        let mut c = *command;
        if self.faults.motor_failed {
            c.throttle = 0.0;
        } else if let (Some(v), crate::propulsion::Propulsion::Curve(_)) =
            (self.faults.battery_voltage_v, self.aircraft.propulsion())
        {
            c.throttle *= v / self.config.aircraft.propulsion.motor.battery_voltage_v;
        }
        c
    }

    fn check_end(&mut self) -> Option<FlightEnd> {
        let s = &self.state;
        if !s.is_finite() {
            return Some(FlightEnd::NonFinite);
        }
        let r = s.rotation_tb();
        let rot = [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
        ];
        let p = s.position_t;
        if let Some(contact) = self.world.check([p.x, p.y, p.z], rot) {
            return Some(match contact.obstacle {
                Obstacle::HallWall | Obstacle::HallCeiling => FlightEnd::LeftHall,
                o => FlightEnd::Crash(o),
            });
        }
        let half_width = 0.5 * self.config.tunnel.nozzle_width_m;
        if p.y.abs() > half_width || p.z > self.wind.jet_upper_edge_z(p.x) {
            return Some(FlightEnd::LeftJet);
        }
        None
    }

    pub fn state(&self) -> &RigidBodyState {
        &self.state
    }
    pub fn actuators(&self) -> &Actuators {
        &self.actuators
    }
    pub fn readings(&self) -> &SensorReadings {
        &self.readings
    }
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    pub fn jet_speed_mps(&self) -> f64 {
        self.jet_speed_mps
    }
    pub fn slope_deg(&self) -> f64 {
        self.slope_deg
    }
    pub fn ended(&self) -> Option<FlightEnd> {
        self.ended
    }
    pub fn wind_at_aircraft(&self) -> &WindAtAircraft {
        &self.wind_at_aircraft
    }
    pub fn config(&self) -> &Arc<PlantConfig> {
        &self.config
    }
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }
    /// The throttle the motor receives (0..1, after the ESC's start threshold).
    pub fn motor_throttle(&self) -> f64 {
        self.aircraft
            .propulsion()
            .motor_throttle(self.actuators.throttle)
    }

    /// The propeller's thrust now, N along body x (negative: the drag of an idle or windmilling
    /// rotor), in the wind of the last tick.
    pub fn thrust_n(&self) -> f64 {
        let w = &self.wind_at_aircraft;
        let air = AirAtAircraft {
            velocity_t: w.mean_t + w.gust_t,
            at_pitot_t: w.mean_t + w.point_gust_t,
            rotation_b: Vector3::zeros(),
        };
        let a = &self.actuators;
        self.aircraft
            .propulsion()
            .thrust_torque(a.throttle, a.rotor_rev_per_s, self.axial_airspeed(&air))
            .0
    }

    /// True airspeed, m/s.
    pub fn airspeed_mps(&self) -> f64 {
        (self.state.velocity_t - self.wind_at_aircraft.mean_t - self.wind_at_aircraft.gust_t).norm()
    }
}

/// The air at the aircraft, held over one tick.
#[derive(Debug, Clone, Copy)]
struct AirAtAircraft {
    /// What the airframe flies in: the mean wind plus the span-averaged gust, tunnel frame.
    velocity_t: Vector3<f64>,
    /// What the pitot reads: the mean wind plus the gust at a point, tunnel frame.
    at_pitot_t: Vector3<f64>,
    rotation_b: Vector3<f64>,
}

/// Jet speed within range and slope within 0-45 deg.
pub fn check_conditions(jet_speed_mps: f64, slope_deg: f64) -> Result<(), ConfigError> {
    check_range(
        "jet_speed_mps",
        jet_speed_mps,
        JET_SPEED_RANGE_MPS.0,
        JET_SPEED_RANGE_MPS.1,
    )?;
    check_range("slope_deg", slope_deg, SLOPE_RANGE_DEG.0, SLOPE_RANGE_DEG.1)
}

/// A wings-level pose facing the wind at `position_t` with ground velocity zero and the given
/// pitch (rad), actuators at rest with the given elevator (rad) and throttle (0..1).
pub fn hover_start(
    position_t: Vector3<f64>,
    pitch_rad: f64,
    elevator_rad: f64,
    throttle: f64,
) -> InitialState {
    InitialState {
        body: RigidBodyState {
            position_t,
            velocity_t: Vector3::zeros(),
            attitude_nb: UnitQuaternion::from_euler_angles(0.0, pitch_rad, 0.0),
            omega_b: Vector3::zeros(),
        },
        actuators: Actuators {
            surfaces: crate::aero::Surfaces {
                elevator: elevator_rad,
                ..Default::default()
            },
            throttle,
            rotor_rev_per_s: f64::NAN,
        },
    }
}

/// Held in place by the trim for the local mean wind at `position_t`: the start and the constant
/// command of a hover (benchmarks, open-loop tests). The throttle is what the trim needs there,
/// clamped to 0..1; the wind sampler must be set to the conditions of interest.
pub fn trimmed_hover(
    cfg: &PlantConfig,
    wind: &WindSampler,
    position_t: Vector3<f64>,
) -> Result<(InitialState, ActuatorCommand), crate::trim::TrimError> {
    let p = position_t;
    let (speed, gamma) = crate::equilibria::hover_flight_path(wind, [p.x, p.y, p.z]);
    let t = crate::trim::powered(cfg, speed, gamma)?;
    let throttle = t.throttle.clamp(0.0, 1.0);
    let command = ActuatorCommand {
        surfaces: crate::aero::Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle,
    };
    Ok((
        hover_start(position_t, t.pitch_rad, t.elevator_rad, throttle),
        command,
    ))
}
