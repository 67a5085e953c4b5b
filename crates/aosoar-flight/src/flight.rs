//! A closed-loop flight: plant + autopilot + schedules + cost, ticked at the plant's rate.

use crate::cost::{CostGains, CostTerms};
use crate::faults::{FaultPlan, FaultState};
use crate::schedule::Schedule;
use aosoar_autopilot::estimation::MAX_LATENCY_S;
use aosoar_autopilot::{Autopilot, AutopilotError, Commands, ControllerConfig, Measurements};
use aosoar_config::ConfigError;
use aosoar_plant::actuators::{ActuatorCommand, Actuators};
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::{FlightEnd, Plant, check_conditions, hover_start};
use aosoar_plant::sensors::SensorReadings;
use aosoar_plant::trim::{Trim, glide, powered};
use aosoar_wind::WindSource;
use nalgebra::Vector3;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Slopes from schedules are applied in steps of this size (deg): a ramp moving every tick would
/// otherwise rebuild the ramp's collider every tick.
pub const SLOPE_QUANTUM_DEG: f64 = 0.01;

/// [`Flight::run_until`] looks at its stop flag this often: 64 ticks are 0.128 s of flight at
/// 500 Hz and well under a millisecond of wall time, so a stop is seen promptly and the flag's
/// reads cost nothing measurable.
pub const STOP_CHECK_TICKS: u64 = 64;

#[derive(Debug, Clone, PartialEq)]
pub enum FlightError {
    Config(ConfigError),
    Autopilot(AutopilotError),
    Setpoint(String),
    /// The caller's stop flag was set while flying ([`Flight::run_until`]): the flight stopped
    /// between two ticks, part of the way through.
    Interrupted,
}

impl std::fmt::Display for FlightError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Config(e) => write!(f, "{e}"),
            Self::Autopilot(e) => write!(f, "{e}"),
            Self::Setpoint(s) => write!(f, "setpoint: {s}"),
            Self::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for FlightError {}

impl From<ConfigError> for FlightError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<AutopilotError> for FlightError {
    fn from(e: AutopilotError) -> Self {
        Self::Autopilot(e)
    }
}

/// Everything a flight is made of except its seed and start.
#[derive(Clone)]
pub struct Setup {
    pub plant: Arc<PlantConfig>,
    pub controller: ControllerConfig,
    pub wind: WindSource,
    pub jet_speed_mps: Schedule,
    pub slope_deg: Schedule,
    pub cost_gains: CostGains,
    pub turbulence: bool,
}

/// One tick's record (truth and what the autopilot did), for logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub position_m: [f64; 3],
    pub velocity_mps: [f64; 3],
    /// Roll, pitch, yaw (rad) relative to the local NED frame.
    pub euler_rad: [f64; 3],
    pub omega_rad_s: [f64; 3],
    /// The autopilot's throttle command, %.
    pub throttle_pct: f64,
    /// The throttle the motor receives (after the ESC's start threshold), %.
    pub motor_throttle_pct: f64,
    /// The propeller's speed, rpm (0 for the `curve` propulsion model).
    pub rotor_rpm: f64,
    /// Elevator, left aileron, right aileron, rudder (rad), actual.
    pub surfaces_rad: [f64; 4],
    pub airspeed_mps: f64,
    pub jet_speed_mps: f64,
    pub slope_deg: f64,
    pub setpoint_m: [f64; 3],
    pub wind_mps: [f64; 3],
}

/// Everything of a [`Flight`] that changes as it flies: [`Flight::snapshot`], [`Flight::restore`].
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FlightState {
    jet_speed_mps: Schedule,
    slope_deg: Schedule,
    turbulence: bool,
    plant: aosoar_plant::plant::PlantState,
    autopilot: Autopilot,
    last_commands: Commands,
    window: CostTerms,
    total: CostTerms,
    ended: Option<FlightEnd>,
    faults: FaultState,
}

pub struct Flight {
    setup: Setup,
    plant: Plant,
    autopilot: Autopilot,
    last_commands: Commands,
    window: CostTerms,
    total: CostTerms,
    ended: Option<FlightEnd>,
    faults: FaultState,
}

fn measurements(r: &SensorReadings, time_s: f64) -> Measurements {
    let q = r.mocap_attitude.quaternion();
    Measurements {
        time_s,
        gyro_rad_s: r.gyro_rad_s.into(),
        accel_mps2: r.accel_mps2.into(),
        airspeed_mps: r.airspeed_mps,
        mocap_position_m: r.mocap_position_m.into(),
        mocap_attitude_wxyz: [q.w, q.i, q.j, q.k],
        mocap_time_s: r.mocap_time_s,
    }
}

fn actuator_command(c: &Commands) -> ActuatorCommand {
    ActuatorCommand {
        surfaces: Surfaces {
            elevator: c.elevator_rad,
            aileron_left: c.aileron_left_rad,
            aileron_right: c.aileron_right_rad,
            rudder: c.rudder_rad,
        },
        throttle: c.throttle,
    }
}

/// What the autopilot assumes of the plant's timing. It runs once per plant tick and integrates,
/// filters and differentiates at its own `loop.rate_hz`: the two rates must be one (a mismatch
/// flies a mistimed controller, which may leave the jet). Its estimator compensates the
/// motion-capture latency from a position history of [`MAX_LATENCY_S`]: a longer latency would
/// be compensated wrongly without a word.
pub fn check_timing(plant: &PlantConfig, controller: &ControllerConfig) -> Result<(), ConfigError> {
    let (tick_hz, loop_hz) = (plant.simulation.tick_hz, controller.loop_.rate_hz);
    if tick_hz != loop_hz {
        return Err(ConfigError::new(
            "loop.rate_hz",
            format!(
                "{loop_hz} Hz must equal the plant's simulation.tick_hz ({tick_hz} Hz, \
                 simulation.toml): the autopilot runs once per plant tick; change either file"
            ),
        )
        .in_file("controller.toml"));
    }
    let latency_s = plant.aircraft.sensors.mocap_latency_s;
    // The history is kept in ticks: at a faster tick rate it spans less time.
    let history_s = (aosoar_autopilot::estimation::HISTORY - 1) as f64 / tick_hz;
    let max_s = MAX_LATENCY_S.min(history_s);
    if latency_s > max_s {
        return Err(ConfigError::new(
            "sensors.mocap_latency_s",
            format!(
                "{latency_s} s is more than the {max_s} s the autopilot's estimator compensates \
                 (at most {MAX_LATENCY_S} s, and its position history spans \
                 {history_s} s at {tick_hz} Hz)"
            ),
        )
        .in_file("aircraft.toml"));
    }
    Ok(())
}

fn quantised(slope_deg: f64) -> f64 {
    (slope_deg / SLOPE_QUANTUM_DEG).round() * SLOPE_QUANTUM_DEG
}

/// [`Flight::check_setpoint`] for a setup at a jet speed (m/s) and slope (deg), before a flight
/// exists.
fn check_setpoint_in(
    setup: &Setup,
    jet_speed_mps: f64,
    slope_deg: f64,
    sp: [f64; 3],
) -> Result<(), FlightError> {
    if !sp.iter().all(|v| v.is_finite()) {
        return Err(FlightError::Setpoint(format!("{sp:?} is not finite")));
    }
    let g = &setup.plant.tunnel;
    // `simulation.setpoint_margin_m`: room for the aircraft about its setpoint.
    let m = setup.plant.simulation.setpoint_margin_m;
    let [x, y, z] = sp;
    let half = 0.5 * g.nozzle_width_m - m;
    let ground = g
        .ramp_surface_z(x, slope_deg)
        .unwrap_or(if x < g.ramp_top_edge(slope_deg).0 {
            g.floor_z()
        } else {
            0.0
        });
    let mut s = setup.wind.sampler();
    s.set_conditions(jet_speed_mps.max(1.0), slope_deg);
    let top = s.jet_upper_edge_z(x) - m;
    let x_min = -g.hall_length_m + 1.0;
    if !(x <= -m && x >= x_min) {
        return Err(FlightError::Setpoint(format!(
            "x = {x} m is outside the jet's reach [{x_min}, {}] m",
            -m
        )));
    }
    // The outer loop's geofence stops the aircraft short of a setpoint beyond it: accepting
    // one would be a setpoint never reached.
    let fence = setup.controller.outer.fence_x_max_m;
    if x > fence {
        return Err(FlightError::Setpoint(format!(
            "x = {x} m is ahead of the controller's geofence (controller.toml \
             [outer] fence_x_max_m = {fence} m), which the aircraft does not pass"
        )));
    }
    if y.abs() > half {
        return Err(FlightError::Setpoint(format!(
            "y = {y} m is outside the jet's core |y| <= {half} m"
        )));
    }
    if z < ground + m || z > top {
        return Err(FlightError::Setpoint(format!(
            "z = {z} m at x = {x} m is outside the jet's core [{:.3}, {top:.3}] m",
            ground + m
        )));
    }
    Ok(())
}

impl Flight {
    /// A flight starting trimmed (for the local wind, throttle free but at least 0) at `start`,
    /// holding `start` as its setpoint.
    pub fn new(setup: Setup, start_m: [f64; 3], seed: u64) -> Result<Self, FlightError> {
        let jet = setup.jet_speed_mps.value(0.0);
        let slope = quantised(setup.slope_deg.value(0.0));
        if jet <= 0.0 {
            return Err(FlightError::Setpoint(
                "a flight needs a jet (speed > 0) at its start".into(),
            ));
        }
        check_timing(&setup.plant, &setup.controller)?;
        check_conditions(jet, slope)?;
        // A start outside the jet has no trim: say where it is, not that the trim failed.
        check_setpoint_in(&setup, jet, slope, start_m)?;
        let initial = Self::trimmed_start(&setup, start_m, jet, slope)?;
        let mut plant = Plant::new(setup.plant.clone(), &setup.wind, initial, jet, slope, seed)?;
        plant.set_turbulence(setup.turbulence);
        let autopilot = Autopilot::new(setup.controller, setup.plant.simulation.gravity_mps2);
        let mut f = Self {
            setup,
            plant,
            autopilot,
            last_commands: Commands::default(),
            window: CostTerms::default(),
            total: CostTerms::default(),
            ended: None,
            faults: FaultState::default(),
        };
        let c = Commands {
            elevator_rad: initial.actuators.surfaces.elevator,
            throttle: initial.actuators.throttle,
            ..Default::default()
        };
        let m = measurements(f.plant.readings(), 0.0);
        f.autopilot.reset(&m, &c, start_m)?;
        f.last_commands = c;
        Ok(f)
    }

    fn trimmed_start(
        setup: &Setup,
        start_m: [f64; 3],
        jet: f64,
        slope: f64,
    ) -> Result<aosoar_plant::InitialState, FlightError> {
        let mut s = setup.wind.sampler();
        s.set_conditions(jet, slope);
        let (airspeed, gamma) = aosoar_plant::equilibria::hover_flight_path(&s, start_m);
        // Where the updraft carries the aircraft (excess updraft >= 0) no throttle >= 0 trims the
        // flight path exactly: start in the power-off glide attitude for the local airspeed then.
        let t = powered(&setup.plant, airspeed, gamma)
            .or_else(|_| {
                glide(&setup.plant, airspeed).map(|g| Trim {
                    pitch_rad: g.alpha_rad + gamma,
                    ..g
                })
            })
            .map_err(|e| {
                FlightError::Setpoint(format!(
                    "no trimmed start at {start_m:?} ({airspeed:.2} m/s wind): {e}"
                ))
            })?;
        Ok(hover_start(
            Vector3::from(start_m),
            t.pitch_rad,
            t.elevator_rad,
            t.throttle.clamp(0.0, 1.0),
        ))
    }

    /// The flight's changing state: the plant's (RNGs included), the autopilot's, the schedules
    /// and the cost sums.
    pub fn snapshot(&self) -> FlightState {
        FlightState {
            jet_speed_mps: self.setup.jet_speed_mps.clone(),
            slope_deg: self.setup.slope_deg.clone(),
            turbulence: self.setup.turbulence,
            plant: self.plant.snapshot(),
            autopilot: self.autopilot,
            last_commands: self.last_commands,
            window: self.window,
            total: self.total,
            ended: self.ended,
            faults: self.faults.clone(),
        }
    }

    /// Continue from `s` (a [`Flight::snapshot`] of a flight of the same configuration) bit for
    /// bit; a state of another controller or sensor configuration is refused and changes
    /// nothing.
    pub fn restore(&mut self, s: &FlightState) -> Result<(), FlightError> {
        if s.autopilot.config() != &self.setup.controller {
            return Err(FlightError::Config(ConfigError::new(
                "state",
                "it was taken of a flight with another controller configuration (controller.toml)",
            )));
        }
        self.plant.restore(&s.plant)?;
        self.setup.jet_speed_mps = s.jet_speed_mps.clone();
        self.setup.slope_deg = s.slope_deg.clone();
        self.setup.turbulence = s.turbulence;
        self.autopilot = s.autopilot;
        self.last_commands = s.last_commands;
        self.window = s.window;
        self.total = s.total;
        self.ended = s.ended;
        self.faults = s.faults.clone();
        Ok(())
    }

    /// Fly `plan`'s faults (`crate::faults`), from the start: set before the first tick.
    pub fn set_faults(&mut self, plan: FaultPlan) {
        self.faults = FaultState::new(plan);
    }

    pub fn faults(&self) -> &FaultState {
        &self.faults
    }

    /// The sensor readings as they reach the autopilot (the plant's, through the sensor
    /// faults).
    pub fn readings(&self) -> aosoar_plant::sensors::SensorReadings {
        let r = self.plant.readings();
        if self.faults.is_empty() {
            *r
        } else {
            self.faults.sensed(r, self.plant.time_s())
        }
    }

    /// Why the flight ended, naming the faults begun before: "crash: ramp (after
    /// motor_failure at 212.3 s)".
    pub fn end_reason(&self) -> Option<String> {
        let end = self.ended?;
        let begun = self.faults.begun(self.plant.time_s());
        if begun.is_empty() {
            return Some(end.reason());
        }
        let list: Vec<String> = begun
            .iter()
            .map(|f| format!("{} at {:.1} s", f.kind.name(), f.time_s))
            .collect();
        Some(format!("{} (after {})", end.reason(), list.join(", ")))
    }

    /// Refuse setpoints outside the jet, in solids, ahead of the geofence or non-finite; the
    /// flight is unchanged then.
    pub fn check_setpoint(&self, sp: [f64; 3]) -> Result<(), FlightError> {
        check_setpoint_in(
            &self.setup,
            self.plant.jet_speed_mps(),
            self.plant.slope_deg(),
            sp,
        )
    }

    pub fn set_setpoint(&mut self, sp: [f64; 3]) -> Result<(), FlightError> {
        self.check_setpoint(sp)?;
        self.autopilot.set_setpoint(sp)?;
        Ok(())
    }

    pub fn setpoint(&self) -> [f64; 3] {
        self.autopilot.setpoint()
    }

    /// One 500 Hz tick; returns why the flight ended, if it did.
    pub fn tick(&mut self) -> Result<Option<FlightEnd>, FlightError> {
        if self.ended.is_some() {
            return Ok(self.ended);
        }
        let t = self.plant.time_s();
        let mut jet = self.setup.jet_speed_mps.value(t);
        let slope = quantised(self.setup.slope_deg.value(t));
        if !self.faults.is_empty() {
            jet += self.faults.jet_step_mps(t);
            self.faults.update(&mut self.plant, t)?;
        }
        if jet != self.plant.jet_speed_mps() || slope != self.plant.slope_deg() {
            self.plant.set_conditions(jet, slope)?;
        }
        // The plant's readings themselves when no fault acts (no copy on the hot path).
        let sensed;
        let r = if self.faults.is_empty() {
            self.plant.readings()
        } else {
            sensed = self.faults.sensed(self.plant.readings(), t);
            &sensed
        };
        let m = measurements(r, t);
        let c = self.autopilot.step(&m)?;
        self.last_commands = c;
        self.ended = self.plant.step(&actuator_command(&c));
        let v = self.autopilot.estimate().velocity_t;
        let throttle_pct = 100.0 * c.throttle;
        let motor_pct = 100.0 * self.plant.motor_throttle();
        let dtheta = self.autopilot.diagnostics().reference.pitch_increment_rad;
        self.window
            .add(throttle_pct, motor_pct, v.x, v.z, m.gyro_rad_s[1], dtheta);
        self.total
            .add(throttle_pct, motor_pct, v.x, v.z, m.gyro_rad_s[1], dtheta);
        Ok(self.ended)
    }

    /// Fly `seconds` (or until the flight ends), calling `each` after every tick.
    pub fn run(
        &mut self,
        seconds: f64,
        each: impl FnMut(&Flight),
    ) -> Result<Option<FlightEnd>, FlightError> {
        self.run_until(seconds, each, &AtomicBool::new(false))
    }

    /// [`Flight::run`], looking at `stop` every [`STOP_CHECK_TICKS`] ticks: once it is set, the
    /// flight stops there and returns [`FlightError::Interrupted`], part of the way through (a
    /// caller that wants the flight back where it began restores a [`Flight::snapshot`]).
    pub fn run_until(
        &mut self,
        seconds: f64,
        mut each: impl FnMut(&Flight),
        stop: &AtomicBool,
    ) -> Result<Option<FlightEnd>, FlightError> {
        let ticks = (seconds / self.plant.dt_s()).round() as u64;
        for k in 0..ticks {
            if k % STOP_CHECK_TICKS == 0 && stop.load(Ordering::Relaxed) {
                return Err(FlightError::Interrupted);
            }
            let end = self.tick()?;
            each(self);
            if end.is_some() {
                return Ok(end);
            }
        }
        Ok(None)
    }

    /// The cost terms since the last call (the decision window), reset.
    pub fn take_window(&mut self) -> CostTerms {
        std::mem::take(&mut self.window)
    }

    pub fn window(&self) -> &CostTerms {
        &self.window
    }

    pub fn total(&self) -> &CostTerms {
        &self.total
    }

    pub fn cost_gains(&self) -> &CostGains {
        &self.setup.cost_gains
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }

    pub fn ended(&self) -> Option<FlightEnd> {
        self.ended
    }

    pub fn commands(&self) -> &Commands {
        &self.last_commands
    }

    pub fn sample(&self) -> Sample {
        let s = self.plant.state();
        let (r, p, y) = s.euler();
        let a: &Actuators = self.plant.actuators();
        let w = self.plant.wind_at_aircraft();
        Sample {
            time_s: self.plant.time_s(),
            position_m: s.position_t.into(),
            velocity_mps: s.velocity_t.into(),
            euler_rad: [r, p, y],
            omega_rad_s: s.omega_b.into(),
            throttle_pct: 100.0 * self.last_commands.throttle,
            motor_throttle_pct: 100.0 * self.plant.motor_throttle(),
            rotor_rpm: 60.0 * a.rotor_rev_per_s,
            surfaces_rad: [
                a.surfaces.elevator,
                a.surfaces.aileron_left,
                a.surfaces.aileron_right,
                a.surfaces.rudder,
            ],
            airspeed_mps: self.plant.airspeed_mps(),
            jet_speed_mps: self.plant.jet_speed_mps(),
            slope_deg: self.plant.slope_deg(),
            setpoint_m: self.setpoint(),
            wind_mps: (w.mean_t + w.gust_t).into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_controller_must_run_at_the_plant_s_tick_rate() {
        let plant = PlantConfig::default_config();
        let mut controller = ControllerConfig::default_config();
        assert!(check_timing(&plant, &controller).is_ok());
        controller.loop_.rate_hz = 250.0;
        let e = check_timing(&plant, &controller).unwrap_err().to_string();
        assert!(
            e.contains("loop.rate_hz")
                && e.contains("250 Hz")
                && e.contains("tick_hz (500 Hz, simulation.toml)"),
            "{e}"
        );
    }

    #[test]
    fn the_motion_capture_latency_must_be_one_the_estimator_compensates() {
        let mut plant = PlantConfig::default_config();
        let controller = ControllerConfig::default_config();
        plant.aircraft.sensors.mocap_latency_s = MAX_LATENCY_S;
        assert!(check_timing(&plant, &controller).is_ok());
        plant.aircraft.sensors.mocap_latency_s = 0.2;
        let e = check_timing(&plant, &controller).unwrap_err().to_string();
        assert!(
            e.contains("aircraft.toml")
                && e.contains("sensors.mocap_latency_s")
                && e.contains("0.2 s"),
            "{e}"
        );
        // At 1 kHz the 32-tick history spans 31 ms: a 40 ms latency no longer fits.
        let mut fast = PlantConfig::default_config();
        let mut controller = ControllerConfig::default_config();
        fast.simulation.tick_hz = 1000.0;
        controller.loop_.rate_hz = 1000.0;
        fast.aircraft.sensors.mocap_latency_s = 0.04;
        let e = check_timing(&fast, &controller).unwrap_err().to_string();
        assert!(e.contains("0.031 s") && e.contains("1000 Hz"), "{e}");
        fast.aircraft.sensors.mocap_latency_s = 0.03;
        assert!(check_timing(&fast, &controller).is_ok());
    }
}
