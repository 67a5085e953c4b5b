//! An episode of a task: decisions of `decision_period_s` each, between which the autopilot flies
//! the aircraft to the decided setpoint at 500 Hz. This is the step the Gymnasium environment (and
//! AOSearch) drives: one call per decision, the whole 500 Hz loop in Rust.

use crate::observation;
pub use crate::observation::OBSERVATION_LEN;
use crate::task::{Condition, Start, Task};
use aosoar_autopilot::ControllerConfig;
use aosoar_flight::cost::CostTerms;
use aosoar_flight::flight::{Flight, FlightError, Setup};
use aosoar_plant::FlightEnd;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::standby_position;
use aosoar_wind::WindSource;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The values of a decision's `info` (a single env's dict, a vector env's arrays), in order: each
/// name with its number of entries. Units: cost terms as in [`CostTerms`], position and setpoint
/// in the tunnel frame (m, truth, not what the aircraft knows), airspeed and jet speed m/s, slope
/// deg, time s (since the episode began), soared 0 or 1. `throttle_pct` is the commanded
/// throttle (what the cost weighs), `motor_throttle_pct` what the motor receives after the ESC's
/// start threshold; both decision means. `fault_kind` and `fault_time_s`: the latest fault begun
/// by then, its place in [`aosoar_flight::faults::KIND_NAMES`] and when it began (s since the
/// episode began); both -1 before any, and in tasks without faults (numbers, so that infos
/// compare equal, and never a fault's).
pub const INFO_FIELDS: [(&str, usize); 15] = [
    ("cost", 1),
    ("throttle_pct", 1),
    ("motor_throttle_pct", 1),
    ("abs_xdot", 1),
    ("abs_zdot", 1),
    ("abs_pitch_rate", 1),
    ("position", 3),
    ("setpoint", 3),
    ("airspeed", 1),
    ("jet_speed", 1),
    ("slope_deg", 1),
    ("time", 1),
    ("soared", 1),
    ("fault_kind", 1),
    ("fault_time_s", 1),
];
/// Entries of [`Episode::info`].
pub const INFO_LEN: usize = 19;

/// The episode's fault draws come from their own stream of its seed (this mixed in): a task
/// with faults draws its conditions and turbulence seed as the same task without them, and a
/// task without faults draws nothing more.
const FAULT_STREAM: u64 = 0xFA17_5EED_0000_0001;

/// How an action moves the setpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionMode {
    /// (dx, dz) in [-1, 1], times the task's largest step, added to the setpoint.
    Delta,
    /// (x, z) relative to the ramp's top edge, m.
    Absolute,
}

impl std::str::FromStr for ActionMode {
    type Err = String;

    /// `"delta"` or `"absolute"`, the names the envs' `action_mode` takes.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "delta" => Ok(ActionMode::Delta),
            "absolute" => Ok(ActionMode::Absolute),
            other => Err(format!(
                "action_mode: {other:?} is not 'delta' or 'absolute'"
            )),
        }
    }
}

/// What one decision gave.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Decision {
    /// Mean cost terms over the decision (throttle %, |xdot|, |zdot|, |q|).
    pub terms: CostTerms,
    /// The AOSearch cost of those means (paper eq. 6).
    pub cost: f64,
    /// Minus the cost, or minus the crash penalty when the flight ended.
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub end: Option<FlightEnd>,
    /// Mean throttle reaching the motor below the task's threshold over the decision.
    pub soared: bool,
    pub time_s: f64,
}

pub struct Episode {
    task: Task,
    flight: Flight,
    last: Decision,
    /// The observation's bounds ([`observation::bounds`]); observations are clipped to them.
    bounds: ([f64; OBSERVATION_LEN], [f64; OBSERVATION_LEN]),
}

/// Everything of an [`Episode`] that changes as it is flown.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct EpisodeState {
    flight: aosoar_flight::flight::FlightState,
    last: Decision,
}

/// What a reset may change of the task's conditions for the episode it starts (Gymnasium's
/// `reset(options=...)`); `None` keeps the task's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeOptions {
    /// The jet speed, m/s: constant, scheduled or drawn (as the task's `conditions`).
    pub jet_speed_mps: Option<Condition>,
    /// The ramp's slope, deg.
    pub slope_deg: Option<Condition>,
    /// Where the flight starts.
    pub start: Option<Start>,
    /// The seed of the turbulence and the sensors' noise (else drawn from the episode's seed).
    pub turbulence_seed: Option<u64>,
}

impl EpisodeOptions {
    /// `task` with these options applied, validated: an error names the key in `options`.
    pub fn apply(&self, task: &Task) -> Result<Task, aosoar_config::ConfigError> {
        let mut t = task.clone();
        if let Some(c) = &self.jet_speed_mps {
            t.conditions.jet_speed_mps = c.clone();
        }
        if let Some(c) = &self.slope_deg {
            t.conditions.slope_deg = c.clone();
        }
        if let Some(s) = &self.start {
            t.start = s.clone();
        }
        // Named as the options name them: `options.slope_deg`, not the task's
        // `conditions.slope_deg`.
        t.validate().map_err(|mut e| {
            if let Some(k) = e.key.strip_prefix("conditions.") {
                e.key = k.to_string();
                e.message = e.message.replace("conditions.", "");
            }
            e.in_table("options")
        })?;
        Ok(t)
    }

    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// A uniform draw in [0, 1) from 53 random bits.
fn unit(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// The standby start at the given jet speed (m/s) and slope (deg): on the vertical
/// `ahead_of_edge_m` ahead of the top edge, else the nearest one (0.1 m steps, forward first, up
/// to 0.6 m away) where holding position needs `throttle_pct` inside the jet's core (in some
/// conditions the band is high enough that it is not on the first).
fn standby(
    plant: &PlantConfig,
    wind: &WindSource,
    jet_mps: f64,
    slope_deg: f64,
    ahead_of_edge_m: f64,
    throttle_pct: f64,
) -> Result<[f64; 3], FlightError> {
    let mut s = wind.sampler();
    s.set_conditions(jet_mps, slope_deg);
    let offsets = [
        0.0, 0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.4, -0.4, 0.5, -0.5, 0.6, -0.6,
    ];
    let (x, z) = offsets
        .iter()
        .find_map(|d| {
            standby_position(
                plant,
                &s,
                slope_deg,
                ahead_of_edge_m + d,
                throttle_pct / 100.0,
            )
        })
        .ok_or_else(|| {
            FlightError::Setpoint(format!(
                "no standby position needing {throttle_pct} % at jet {jet_mps:.2} m/s, slope \
                 {slope_deg:.2} deg"
            ))
        })?;
    Ok([x, 0.0, z])
}

/// For a task that starts at a standby: that a standby exists over the ranges its episodes start
/// in (jet speed every 0.1 m/s x the slope's ends and middle), so that a task whose
/// conditions reach beyond the standby's is refused when it is loaded, not at a random reset of a
/// training run. The steps are fine enough to catch a gap inside a range: in a CFD field the
/// 20 % point can leave the jet's core for a few tenths of a m/s and come back.
pub fn check_standbys(task: &Task, plant: &PlantConfig, wind: &WindSource) -> Result<(), String> {
    let Start::Standby {
        standby_throttle_pct,
        standby_ahead_of_edge_m,
    } = task.start
    else {
        return Ok(());
    };
    // The values an episode starts from, drawn as `Episode::new` draws them (a constant or a
    // schedule has one), at most `step` apart (at least the ends and the middle).
    let starts = |c: &crate::task::Condition, step: f64| {
        let (lo, hi) = (c.schedule(0.0).value(0.0), c.schedule(1.0).value(0.0));
        let n = ((hi - lo).abs() / step).ceil().clamp(2.0, 1000.0) as usize;
        let mut v: Vec<f64> = (0..=n)
            .map(|i| c.schedule(i as f64 / n as f64).value(0.0))
            .collect();
        v.dedup();
        v
    };
    let slopes = starts(&task.conditions.slope_deg, f64::INFINITY);
    for jet in starts(&task.conditions.jet_speed_mps, 0.1) {
        for &slope in &slopes {
            if let Err(e) = standby(
                plant,
                wind,
                jet,
                slope,
                standby_ahead_of_edge_m,
                standby_throttle_pct,
            ) {
                let e = e.to_string();
                return Err(format!(
                    "task {:?}: {}; its episodes may start there (conditions.jet_speed_mps, \
                     conditions.slope_deg): narrow them, or change start.standby_throttle_pct",
                    task.name,
                    e.trim_start_matches("setpoint: ")
                ));
            }
        }
    }
    Ok(())
}

/// That `wind` holds data for every slope the task flies (a gridded field, or set of fields, has
/// its own slopes; nothing is extrapolated), and over the whole search region at each of them (the
/// ends of the slopes, the fields' own slopes between them, and midway): a field that does not
/// cover where setpoints may go is refused when the task is loaded, not met in flight. Keys:
/// `conditions.slope_deg` (or `options.slope_deg` for `key_prefix` "options"), `search_region`.
pub fn check_wind(
    task: &Task,
    geometry: &aosoar_config::TunnelGeometry,
    wind: &WindSource,
    slope_key: &str,
) -> Result<(), aosoar_config::ConfigError> {
    let slopes = task.conditions.slope_deg.range();
    check_wind_slopes(wind, slopes, slope_key)?;
    check_wind_covers(
        wind,
        slopes,
        |s| task.search_region.bounds(geometry, s),
        "search_region",
        "the search region",
    )
}

/// That `wind` holds data for every slope in `lo..=hi` (deg): a gridded field, or a set of them,
/// has its own slopes and nothing is extrapolated. Key of the error: `key`.
pub fn check_wind_slopes(
    wind: &WindSource,
    (lo, hi): (f64, f64),
    key: &str,
) -> Result<(), aosoar_config::ConfigError> {
    let field = wind.field();
    let (flo, fhi) = field.slope_range_deg();
    let tol = 1e-9;
    if lo < flo - tol || hi > fhi + tol {
        let asked = if lo == hi {
            format!("the slope {lo} deg is")
        } else {
            format!("the slopes {lo}..{hi} deg are")
        };
        return Err(aosoar_config::ConfigError::new(
            key,
            format!(
                "{asked} asked for, but {} holds slopes {flo}..{fhi} deg only (nothing is \
                 extrapolated): narrow the slopes or add fields",
                field.describe()
            ),
        ));
    }
    Ok(())
}

/// That the tunnel-frame box `bounds(slope)` ((x0, x1), (z0, z1) m) lies inside `wind`'s data at
/// the ends of `lo..=hi`, midway and at the fields' own slopes between (a model covers
/// everything). `what` names the box in the message, `key` is the error's key.
pub fn check_wind_covers(
    wind: &WindSource,
    (lo, hi): (f64, f64),
    bounds: impl Fn(f64) -> ((f64, f64), (f64, f64)),
    key: &str,
    what: &str,
) -> Result<(), aosoar_config::ConfigError> {
    let field = wind.field();
    let mut slopes = vec![lo, hi, 0.5 * (lo + hi)];
    slopes.extend(
        field
            .node_slopes_deg()
            .into_iter()
            .filter(|s| (lo..=hi).contains(s)),
    );
    for s in slopes {
        let Some(((cx0, cx1), (cz0, cz1))) = field.coverage(s) else {
            continue;
        };
        let ((x0, x1), (z0, z1)) = bounds(s);
        if x0 < cx0 || x1 > cx1 || z0 < cz0 || z1 > cz1 {
            return Err(aosoar_config::ConfigError::new(
                key,
                format!(
                    "at {s:.2} deg {what} (x {x0:.2}..{x1:.2} m, z {z0:.2}..{z1:.2} m, tunnel \
                     frame) reaches beyond {} (x {cx0:.2}..{cx1:.2} m, z {cz0:.2}..{cz1:.2} m)",
                    field.describe()
                ),
            ));
        }
    }
    Ok(())
}

impl Episode {
    /// Draw the episode's conditions from `seed`, start where the task says, hold the start.
    pub fn new(
        task: &Task,
        plant: Arc<PlantConfig>,
        controller: ControllerConfig,
        wind: WindSource,
        seed: u64,
        turbulence: bool,
    ) -> Result<Self, FlightError> {
        Self::with_options(
            task,
            plant,
            controller,
            wind,
            seed,
            turbulence,
            &EpisodeOptions::default(),
        )
    }

    /// [`Episode::new`] with the task's conditions changed by `options` for this episode. The
    /// draws from `seed` are the same with and without options, so an option changes only what
    /// it names.
    pub fn with_options(
        task: &Task,
        plant: Arc<PlantConfig>,
        controller: ControllerConfig,
        wind: WindSource,
        seed: u64,
        turbulence: bool,
        options: &EpisodeOptions,
    ) -> Result<Self, FlightError> {
        let changed;
        let task = if options.is_empty() {
            task
        } else {
            changed = options.apply(task)?;
            if changed.conditions.slope_deg != task.conditions.slope_deg {
                check_wind(&changed, &plant.tunnel, &wind, "options.slope_deg")?;
            }
            &changed
        };
        task.check_ticks(plant.dt_s())?;
        let bounds = observation::bounds(task, &plant, &controller);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let jet = task.conditions.jet_speed_mps.schedule(unit(&mut rng));
        let slope = task.conditions.slope_deg.schedule(unit(&mut rng));
        let start = match task.start {
            Start::Position { position_m } => position_m,
            Start::Standby {
                standby_throttle_pct,
                standby_ahead_of_edge_m,
            } => standby(
                &plant,
                &wind,
                jet.value(0.0),
                slope.value(0.0),
                standby_ahead_of_edge_m,
                standby_throttle_pct,
            )?,
        };
        let setup = Setup {
            plant,
            controller,
            wind,
            jet_speed_mps: jet,
            slope_deg: slope,
            cost_gains: task.cost_gains(),
            turbulence,
        };
        let plant_seed = rng.next_u64();
        let mut flight = Flight::new(setup, start, options.turbulence_seed.unwrap_or(plant_seed))?;
        if let Some(faults) = &task.faults {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ FAULT_STREAM);
            flight.set_faults(faults.plan(|| unit(&mut rng)));
        }
        let last = Decision {
            terms: CostTerms::default(),
            cost: 0.0,
            reward: 0.0,
            terminated: false,
            truncated: false,
            end: None,
            soared: false,
            time_s: 0.0,
        };
        Ok(Self {
            task: task.clone(),
            flight,
            last,
            bounds,
        })
    }

    /// The search region at the current slope: ((x_min, x_max), (z_min, z_max)), tunnel frame
    /// ([`SearchRegion::bounds`](crate::task::SearchRegion::bounds)).
    pub fn region(&self) -> ((f64, f64), (f64, f64)) {
        let plant = self.flight.plant();
        self.task
            .search_region
            .bounds(&plant.config().tunnel, plant.slope_deg())
    }

    /// The lowest setpoint height at `x` (tunnel frame, m) at the current slope:
    /// [`SearchRegion::floor_z`](crate::task::SearchRegion::floor_z).
    pub fn floor_z(&self, x: f64) -> f64 {
        let plant = self.flight.plant();
        self.task
            .search_region
            .floor_z(&plant.config().tunnel, plant.slope_deg(), x)
    }

    /// Fly one decision towards the setpoint (x, z) (tunnel frame, m; y held at 0). The setpoint
    /// is clipped to the search region and raised to the clearance floor ([`Episode::floor_z`]);
    /// a non-finite one is refused and changes nothing. A
    /// setpoint the flight refuses (outside the jet's core) keeps the previous one.
    pub fn step(&mut self, x: f64, z: f64) -> Result<Decision, FlightError> {
        self.step_traced(x, z, |_| {})
    }

    /// [`Episode::step`], calling `each` after every 500 Hz tick (for a per-tick flight log).
    pub fn step_traced(
        &mut self,
        x: f64,
        z: f64,
        each: impl FnMut(&Flight),
    ) -> Result<Decision, FlightError> {
        self.fly(x, z, each, &AtomicBool::new(false))
    }

    /// [`Episode::step`], stopping with [`FlightError::Interrupted`] soon after `stop` is set
    /// ([`Flight::run_until`]); the episode is then part of the way through the decision, and
    /// the caller restores a [`Episode::snapshot`] taken before it.
    pub fn step_until(
        &mut self,
        x: f64,
        z: f64,
        stop: &AtomicBool,
    ) -> Result<Decision, FlightError> {
        self.fly(x, z, |_| {}, stop)
    }

    fn fly(
        &mut self,
        x: f64,
        z: f64,
        each: impl FnMut(&Flight),
        stop: &AtomicBool,
    ) -> Result<Decision, FlightError> {
        if !(x.is_finite() && z.is_finite()) {
            return Err(FlightError::Setpoint(format!(
                "action ({x}, {z}) is not finite"
            )));
        }
        if self.last.terminated || self.last.truncated {
            return Err(FlightError::Setpoint(
                "the episode is over: reset first".into(),
            ));
        }
        let ((x0, x1), (z0, z1)) = self.region();
        let x = x.clamp(x0, x1);
        let z = z.clamp(z0, z1).max(self.floor_z(x).min(z1));
        let sp = [x, 0.0, z];
        if self.flight.check_setpoint(sp).is_ok() {
            self.flight.set_setpoint(sp)?;
        }
        self.flight.take_window();
        let end = self
            .flight
            .run_until(self.task.decision_period_s, each, stop)?;
        let terms = self.flight.window().mean();
        let cost = self.flight.window().cost(self.flight.cost_gains());
        let time_s = self.flight.plant().time_s();
        let terminated = end.is_some();
        self.last = Decision {
            terms,
            cost,
            reward: if terminated {
                -self.crash_penalty(time_s)
            } else {
                -cost
            },
            terminated,
            // Half a tick of slack: the clock sums 2 ms steps and drifts by ~1e-8 s in 30 min.
            truncated: !terminated
                && time_s >= self.task.horizon_s - 0.5 * self.flight.plant().dt_s(),
            end,
            soared: terms.motor_throttle_pct < self.task.cost.soared_throttle_pct,
            time_s,
        };
        Ok(self.last)
    }

    /// The penalty of a flight ending at `time_s`: the task's fixed part plus its part per decision
    /// left unflown, so that ending early never costs less than flying on.
    pub fn crash_penalty(&self, time_s: f64) -> f64 {
        let c = &self.task.cost;
        let slack = 0.5 * self.flight.plant().dt_s();
        let left = ((self.task.horizon_s - time_s - slack) / self.task.decision_period_s)
            .ceil()
            .max(0.0);
        c.crash_penalty + c.crash_penalty_per_remaining_decision * left
    }

    /// Fly one decision for an action in `mode`'s units (see [`ActionMode`]).
    pub fn step_action(
        &mut self,
        a: f64,
        b: f64,
        mode: ActionMode,
    ) -> Result<Decision, FlightError> {
        self.step_action_traced(a, b, mode, |_| {})
    }

    /// [`Episode::step_action`], stopping soon after `stop` is set ([`Episode::step_until`]).
    pub fn step_action_until(
        &mut self,
        a: f64,
        b: f64,
        mode: ActionMode,
        stop: &AtomicBool,
    ) -> Result<Decision, FlightError> {
        let (x, z) = self.action_setpoint(a, b, mode);
        self.step_until(x, z, stop)
    }

    /// [`Episode::step_action`], calling `each` after every tick.
    pub fn step_action_traced(
        &mut self,
        a: f64,
        b: f64,
        mode: ActionMode,
        each: impl FnMut(&Flight),
    ) -> Result<Decision, FlightError> {
        let (x, z) = self.action_setpoint(a, b, mode);
        self.step_traced(x, z, each)
    }

    /// The setpoint (x, z) (tunnel frame, m) an action in `mode`'s units asks for.
    fn action_setpoint(&self, a: f64, b: f64, mode: ActionMode) -> (f64, f64) {
        match mode {
            ActionMode::Delta => {
                let sp = self.flight.setpoint();
                let step = self.task.search_region.max_step_m;
                (sp[0] + a * step, sp[2] + b * step)
            }
            ActionMode::Absolute => {
                let plant = self.flight.plant();
                let (xe, ze) = plant.config().tunnel.ramp_top_edge(plant.slope_deg());
                (xe + a, ze + b)
            }
        }
    }

    /// The episode's changing state: the flight's and the last decision.
    pub fn snapshot(&self) -> EpisodeState {
        EpisodeState {
            flight: self.flight.snapshot(),
            last: self.last,
        }
    }

    /// Continue from `s`, a [`Episode::snapshot`] of an episode of the same task and
    /// configuration, bit for bit.
    pub fn restore(&mut self, s: &EpisodeState) -> Result<(), FlightError> {
        self.flight.restore(&s.flight)?;
        self.last = s.last;
        Ok(())
    }

    pub fn last(&self) -> &Decision {
        &self.last
    }

    pub fn flight(&self) -> &Flight {
        &self.flight
    }

    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The last decision's `info` values ([`INFO_FIELDS`]); after a reset, the episode's start
    /// (cost terms 0, time 0). Why the flight ended is [`Decision::end`].
    pub fn info(&self) -> [f64; INFO_LEN] {
        let d = &self.last;
        let s = self.flight.sample();
        let (p, sp) = (s.position_m, s.setpoint_m);
        [
            d.cost,
            d.terms.throttle_pct,
            d.terms.motor_throttle_pct,
            d.terms.abs_xdot_mps,
            d.terms.abs_zdot_mps,
            d.terms.abs_pitch_rate_rad_s,
            p[0],
            p[1],
            p[2],
            sp[0],
            sp[1],
            sp[2],
            s.airspeed_mps,
            s.jet_speed_mps,
            s.slope_deg,
            d.time_s,
            f64::from(u8::from(d.soared)),
            self.fault().map_or(-1.0, |f| f.kind.index() as f64),
            self.fault().map_or(-1.0, |f| f.time_s),
        ]
    }

    /// The latest fault begun by now (None before any, and in a task without faults).
    pub fn fault(&self) -> Option<aosoar_flight::faults::Fault> {
        self.flight
            .faults()
            .begun(self.flight.plant().time_s())
            .last()
            .copied()
    }

    /// Why the flight ended, naming the faults begun before it ([`Flight::end_reason`]):
    /// `info["termination"]`.
    pub fn termination(&self) -> Option<String> {
        self.last.end.and(self.flight.end_reason())
    }

    /// What the aircraft itself knows, as f32 ([`observation::OBSERVATION_FIELDS`]): motion-capture
    /// position (3, m), velocity estimate (3, m/s), roll/pitch/yaw estimate (3, rad), gyro rates
    /// (3, rad/s), airspeed (m/s), the last throttle command (%), the last decision's mean cost
    /// terms (throttle %, |xdot|, |zdot|, |q|), the current setpoint (3, m), the last decision's
    /// mean |pitch increment| of the outer loop's WLS (rad), and the time left before the
    /// horizon (s). Never the wind. Each entry is clipped to [`Episode::observation_bounds`].
    pub fn observation(&self) -> [f32; OBSERVATION_LEN] {
        let ap = self.flight.autopilot();
        let e = ap.estimate();
        let (r, p, y) = e.attitude_nb.euler_angles();
        // What reaches the autopilot: a mocap fault shows.
        let m = &self.flight.readings();
        let t = &self.last.terms;
        let sp = ap.setpoint();
        let v = [
            m.mocap_position_m.x,
            m.mocap_position_m.y,
            m.mocap_position_m.z,
            e.velocity_t.x,
            e.velocity_t.y,
            e.velocity_t.z,
            r,
            p,
            y,
            m.gyro_rad_s.x,
            m.gyro_rad_s.y,
            m.gyro_rad_s.z,
            m.airspeed_mps,
            100.0 * self.flight.commands().throttle,
            t.throttle_pct,
            t.abs_xdot_mps,
            t.abs_zdot_mps,
            t.abs_pitch_rate_rad_s,
            sp[0],
            sp[1],
            sp[2],
            t.abs_pitch_increment_rad,
            self.task.horizon_s - self.last.time_s,
        ];
        let (lo, hi) = &self.bounds;
        // Clipped in f64 against the same bounds the space has in f32: rounding is monotone, so
        // the f32 value stays inside the f32 bound.
        std::array::from_fn(|i| v[i].clamp(lo[i], hi[i]) as f32)
    }

    /// The observation's (low, high) bounds ([`observation::bounds`] of this episode's task).
    pub fn observation_bounds(&self) -> &([f64; OBSERVATION_LEN], [f64; OBSERVATION_LEN]) {
        &self.bounds
    }
}

#[cfg(test)]
mod info_layout {
    use super::*;

    #[test]
    fn info_fields_fill_info_len() {
        assert_eq!(INFO_FIELDS.iter().map(|f| f.1).sum::<usize>(), INFO_LEN);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts() -> (Arc<PlantConfig>, WindSource) {
        let p = Arc::new(PlantConfig::default_config());
        let w = p.builtin_wind().unwrap();
        (p, w)
    }

    /// The model's jet as a user's own [`aosoar_wind::WindField`]: the model's field at one
    /// slope, held on a grid that covers only `x_max` and above (to test the coverage check).
    struct OneSlope {
        model: Arc<aosoar_wind::BuiltinWind>,
        slope_deg: f64,
        x_min: f64,
    }

    impl aosoar_wind::WindField for OneSlope {
        fn geometry(&self) -> &aosoar_config::TunnelGeometry {
            self.model.geometry()
        }
        fn params(&self) -> &aosoar_wind::WindParams {
            self.model.params()
        }
        fn bracket(&self, _slope_deg: f64) -> (i64, f64) {
            (0, 0.0)
        }
        fn node(&self, _k: i64) -> Arc<aosoar_wind::field::Field> {
            self.model.field_at(self.slope_deg)
        }
        fn slope_range_deg(&self) -> (f64, f64) {
            (self.slope_deg, self.slope_deg)
        }
        fn coverage(&self, _slope_deg: f64) -> Option<((f64, f64), (f64, f64))> {
            Some(((self.x_min, 0.5), (-0.55, 5.0)))
        }
        fn describe(&self) -> String {
            "a test field".into()
        }
    }

    /// Any `WindField` flies: an episode of a task at one slope in a user's field is the same
    /// flight as in the model it copies; a task whose slopes or search region the field does not
    /// hold is refused, naming the key.
    #[test]
    fn any_wind_field_flies_and_is_checked_against_the_task() {
        let (p, w) = parts();
        let model = p.builtin_model().unwrap();
        let mut task = Task::load("default").unwrap();
        task.conditions.slope_deg = crate::task::Condition::Constant(23.0);
        let own = WindSource::new(OneSlope {
            model: model.clone(),
            slope_deg: 23.0,
            x_min: -8.0,
        });
        check_wind(&task, &p.tunnel, &own, "conditions.slope_deg").unwrap();
        let c = ControllerConfig::default_config();
        let mut a = Episode::new(&task, p.clone(), c, own.clone(), 3, true).unwrap();
        let mut b = Episode::new(&task, p.clone(), c, w.clone(), 3, true).unwrap();
        let [x, _, z] = a.flight.setpoint();
        assert_eq!(b.flight.setpoint(), [x, 0.0, z], "the same standby");
        for _ in 0..3 {
            let (da, db) = (a.step(x, z).unwrap(), b.step(x, z).unwrap());
            assert!(
                (da.cost - db.cost).abs() < 1e-6 * db.cost.abs().max(1.0),
                "{da:?} {db:?}"
            );
        }
        assert!(own.field().describe().contains("test field"));
        // Slopes the field does not hold.
        task.conditions.slope_deg = crate::task::Condition::Uniform([22.0, 24.0]);
        let e = check_wind(&task, &p.tunnel, &own, "conditions.slope_deg").unwrap_err();
        assert_eq!(e.key, "conditions.slope_deg");
        assert!(e.message.contains("23..23"), "{e}");
        // A search region beyond the field's grid.
        task.conditions.slope_deg = crate::task::Condition::Constant(23.0);
        let short = WindSource::new(OneSlope {
            model,
            slope_deg: 23.0,
            x_min: -2.0,
        });
        let e = check_wind(&task, &p.tunnel, &short, "conditions.slope_deg").unwrap_err();
        assert_eq!(e.key, "search_region");
        // ... and an episode's options that leave the field's slopes.
        let opts = EpisodeOptions {
            slope_deg: Some(crate::task::Condition::Constant(25.0)),
            ..Default::default()
        };
        let e = Episode::with_options(&task, p.clone(), c, own, 3, true, &opts)
            .err()
            .unwrap();
        assert!(
            matches!(&e, FlightError::Config(c) if c.key == "options.slope_deg"),
            "{e}"
        );
    }

    /// A task whose episodes could start where no standby exists is refused when checked (not
    /// at the reset that draws such conditions); the built-in tasks pass.
    #[test]
    fn a_task_reaching_beyond_the_standby_is_refused_before_any_episode() {
        let (p, w) = parts();
        for name in ["default", "wind_sweep", "slope_sweep", "no_ramp"] {
            check_standbys(&Task::load(name).unwrap(), &p, &w).unwrap();
        }
        let mut task = Task::load("default").unwrap();
        task.conditions.slope_deg = crate::task::Condition::Uniform([21.0, 30.0]);
        let e = check_standbys(&task, &p, &w).unwrap_err();
        assert!(e.contains("slope 30.00 deg"), "{e}");
        assert!(e.contains("conditions.slope_deg"), "{e}");
        // And the reset that draws it would have failed.
        task.conditions.slope_deg = crate::task::Condition::Constant(30.0);
        assert!(Episode::new(&task, p, ControllerConfig::default_config(), w, 1, false).is_err());
    }

    /// In the shared CFD field at 21.3 deg the 20 % standby is not inside the jet's core from
    /// 8.02 to 8.24 m/s (the field's updraft is stronger than the model's): a range across that
    /// gap is refused although its ends and middle have a standby; cfd_21's own range passes.
    #[test]
    fn a_gap_inside_the_jet_speed_range_is_found() {
        let dir = aosoar_config::cfd_dir();
        if !dir.join("2d_ojf_213_8.5.csv").exists() {
            println!(
                "SKIPPED: CFD folder {} not found (set AOSOAR_CFD_DIR)",
                dir.display()
            );
            return;
        }
        let (p, _) = parts();
        let mut task = Task::load("cfd_21").unwrap();
        let model = p.builtin_model().unwrap();
        let wind = task
            .wind
            .load(
                &task.wind_folders(None),
                &task.origin,
                &p.tunnel,
                &p.wind,
                &model,
            )
            .unwrap();
        check_standbys(&task, &p, &wind).unwrap();
        task.conditions.jet_speed_mps = crate::task::Condition::Uniform([8.0, 10.0]);
        let e = check_standbys(&task, &p, &wind).unwrap_err();
        assert!(e.contains("jet 8.10 m/s"), "{e}");
    }

    /// Setpoints are kept the task's clearance above the ramp and, behind the edge, above the
    /// ramp's plane extended; the box's own floor rules where it is higher.
    #[test]
    fn setpoints_keep_their_clearance_from_the_ramp_and_the_edge() {
        let (p, w) = parts();
        let task = Task::load("wind_sweep").unwrap();
        let clearance = task.search_region.clearance_m;
        assert!(clearance > 0.0);
        let mut e =
            Episode::new(&task, p, ControllerConfig::default_config(), w, 1, false).unwrap();
        let (x_top, z_top) = e.flight().plant().config().tunnel.ramp_top_edge(23.2);
        let ((_, _), (z0, _)) = e.region();
        // Behind the edge: the ramp's plane extended, plus the clearance (0.3 m behind a
        // 23.2 deg ramp the plane lies 0.129 m above the edge).
        let behind = x_top - 0.3;
        let plane = z_top + 0.3 * 23.2_f64.to_radians().tan();
        assert!((plane - z_top - 0.1286).abs() < 1e-4);
        assert!((e.floor_z(behind) - (plane + clearance)).abs() < 1e-12);
        // Continuous at the edge.
        assert!((e.floor_z(x_top - 1e-9) - e.floor_z(x_top)).abs() < 1e-6);
        // Ahead of it the ramp falls away: the floor follows the surface.
        let ahead = x_top + 1.0;
        let surface = e
            .flight()
            .plant()
            .config()
            .tunnel
            .ramp_surface_z(ahead, 23.2);
        assert!((e.floor_z(ahead) - (surface.unwrap() + clearance)).abs() < 1e-12);
        assert!(e.floor_z(ahead) < e.floor_z(behind));
        e.step(behind, z0 - 1.0).unwrap();
        assert!((e.flight().setpoint()[2] - (plane + clearance)).abs() < 1e-12);
        e.step(ahead, z0 - 1.0).unwrap();
        assert!((e.flight().setpoint()[2] - e.floor_z(ahead).max(z0)).abs() < 1e-12);
    }

    /// The observation's entry before the time left is the decision's mean |pitch increment|:
    /// 0 after reset, then finite and > 0, the window's mean.
    #[test]
    fn the_observation_holds_the_decisions_mean_pitch_increment() {
        let (p, w) = parts();
        let task = Task::load("default").unwrap();
        let mut e = Episode::new(&task, p, ControllerConfig::default_config(), w, 3, true).unwrap();
        assert_eq!(e.observation()[OBSERVATION_LEN - 2], 0.0);
        assert_eq!(e.observation()[OBSERVATION_LEN - 1], task.horizon_s as f32);
        let sp = e.flight().setpoint();
        let d = e.step(sp[0] + 0.3, sp[2] - 0.3).unwrap();
        let o = e.observation();
        let m = d.terms.abs_pitch_increment_rad;
        assert!(m.is_finite() && m > 0.0 && m < 1.0, "{m}");
        assert_eq!(o[OBSERVATION_LEN - 2], m as f32);
        assert_eq!(o[OBSERVATION_LEN - 1], (task.horizon_s - d.time_s) as f32);
        assert_eq!(e.flight().window().mean().abs_pitch_increment_rad, m);
        // The setpoint keeps its place before it.
        assert_eq!(o[OBSERVATION_LEN - 5], e.flight().setpoint()[0] as f32);
    }

    #[test]
    fn same_seed_same_episode_and_standby_start() {
        let (p, w) = parts();
        let task = Task::load("default").unwrap();
        let run = |seed| {
            let mut e = Episode::new(
                &task,
                p.clone(),
                ControllerConfig::default_config(),
                w.clone(),
                seed,
                true,
            )
            .unwrap();
            let sp = e.flight().setpoint();
            (0..3)
                .map(|_| e.step(sp[0], sp[2]).unwrap())
                .collect::<Vec<_>>()
        };
        let a = run(5);
        assert_eq!(a, run(5));
        assert_ne!(a, run(6));
        // Held at the standby position the aircraft needs about the task's 20 %.
        assert!(
            (a[2].terms.throttle_pct - 20.0).abs() < 5.0,
            "{}",
            a[2].terms.throttle_pct
        );
        assert!(a.iter().all(|d| !d.terminated && d.reward == -d.cost));
    }

    /// A task's faults draw from their own stream: the `faults` task (the default task's
    /// conditions) flies the default task's episode of the same seed bit for bit until its fault
    /// comes (60 s at the earliest).
    #[test]
    fn faults_leave_the_draws_of_the_conditions_and_the_turbulence_alone() {
        let (p, w) = parts();
        let c = ControllerConfig::default_config();
        let plain = Task::load("default").unwrap();
        let faulted = Task::load("faults").unwrap();
        for seed in [1, 2] {
            let mut a = Episode::new(&plain, p.clone(), c, w.clone(), seed, true).unwrap();
            let mut b = Episode::new(&faulted, p.clone(), c, w.clone(), seed, true).unwrap();
            let plan = b.flight().faults().plan().to_vec();
            assert_eq!(plan.len(), 1);
            assert!((60.0..=300.0).contains(&plan[0].time_s), "{plan:?}");
            let sp = a.flight().setpoint();
            for _ in 0..3 {
                assert_eq!(a.step(sp[0], sp[2]).unwrap(), b.step(sp[0], sp[2]).unwrap());
            }
            assert_eq!(a.flight().sample(), b.flight().sample());
            assert_eq!(a.observation(), b.observation());
            assert!(b.fault().is_none() && b.info()[INFO_LEN - 1] == -1.0);
        }
        // Another seed, another fault or time.
        let plans: Vec<_> = (0..8)
            .map(|seed| {
                Episode::new(&faulted, p.clone(), c, w.clone(), seed, false)
                    .unwrap()
                    .flight()
                    .faults()
                    .plan()
                    .to_vec()
            })
            .collect();
        assert!(plans.windows(2).any(|p| p[0] != p[1]));
        let kinds: std::collections::BTreeSet<_> = plans.iter().map(|p| p[0].kind.name()).collect();
        assert!(kinds.len() > 2, "{kinds:?}");
    }

    /// A motor failure at the standby: the aircraft cannot hold without thrust and the episode
    /// ends with the physical reason and the fault named; info gives the fault's time.
    #[test]
    fn an_episode_ended_after_a_fault_names_it() {
        let (p, w) = parts();
        let text = format!(
            "{}\n[faults]\npick = \"all\"\n[[faults.list]]\nkind = \"motor_failure\"\ntime_s = 2.0\n",
            crate::task::BUILT_IN[0].1
        );
        let task = Task::from_str(&text, "t.toml").unwrap();
        let mut e = Episode::new(&task, p, ControllerConfig::default_config(), w, 1, true).unwrap();
        let sp = e.flight().setpoint();
        let mut d = e.step(sp[0], sp[2]).unwrap();
        assert_eq!(e.fault().unwrap().kind.name(), "motor_failure");
        assert_eq!(e.info()[INFO_LEN - 1], 2.0);
        for _ in 0..20 {
            if d.terminated {
                break;
            }
            d = e.step(sp[0], sp[2]).unwrap();
        }
        assert!(d.terminated, "{d:?}");
        let r = e.termination().unwrap();
        assert!(r.ends_with(" (after motor_failure at 2.0 s)"), "{r}");
        assert!(r.starts_with(&d.end.unwrap().reason()), "{r}");
    }

    #[test]
    fn a_crash_costs_at_least_the_rest_of_the_horizon_at_the_standby() {
        let (p, w) = parts();
        let task = Task::load("default").unwrap();
        let e = Episode::new(&task, p, ControllerConfig::default_config(), w, 1, false).unwrap();
        let standby = task.cost.k1_per_pct
            * match task.start {
                Start::Standby {
                    standby_throttle_pct,
                    ..
                } => standby_throttle_pct,
                _ => unreachable!(),
            };
        // 600 s horizon, 5 s decisions: a crash in the first decision leaves 120 unflown.
        assert_eq!(e.crash_penalty(2.0), 1000.0 + 120.0 * standby);
        assert_eq!(e.crash_penalty(600.0), 1000.0);
        assert!(e.crash_penalty(300.0) > 60.0 * standby);
    }

    #[test]
    fn non_finite_action_is_refused_and_changes_nothing() {
        let (p, w) = parts();
        let task = Task::load("no_ramp").unwrap();
        let mut e = Episode::new(&task, p, ControllerConfig::default_config(), w, 1, true).unwrap();
        let t = e.flight().plant().time_s();
        assert!(e.step(f64::NAN, 1.0).is_err());
        assert_eq!(e.flight().plant().time_s(), t);
        let d = e.step(-1.5, 1.4).unwrap();
        assert!((d.time_s - 5.0).abs() < 1e-9);
        assert!((d.terms.throttle_pct - 38.0).abs() < 4.0);
    }

    #[test]
    fn a_horizon_of_n_decisions_truncates_after_n_despite_the_clocks_rounding() {
        let (p, w) = parts();
        let mut task = Task::load("no_ramp").unwrap();
        task.horizon_s = 1800.0;
        task.decision_period_s = 300.0;
        let mut e =
            Episode::new(&task, p, ControllerConfig::default_config(), w, 1, false).unwrap();
        let sp = e.flight().setpoint();
        let steps: Vec<_> = (0..6).map(|_| e.step(sp[0], sp[2]).unwrap()).collect();
        assert!(steps[..5].iter().all(|d| !d.truncated));
        assert!(steps[5].truncated, "t = {}", steps[5].time_s);
    }
}
