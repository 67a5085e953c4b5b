//! Faults as a task flies them (`[faults]` of `configs/tasks/*.toml`, docs/faults.md): what each
//! is, when it comes, and what it does on the way between the plant, the sensors and the
//! autopilot. The flight owns that way, so the faults of the sensors (a motion-capture dropout,
//! a position glitch) act here, on what reaches the autopilot; the faults of the aircraft and its
//! air (motor, battery, servo, elevator, gust) are set on the plant
//! ([`aosoar_plant::faults::PlantFaults`]); a jet-speed step is added to the jet's schedule.
//!
//! A task's [`FaultSpec`] lists faults with a time, fixed or drawn; an episode draws its
//! [`FaultPlan`] from its seed, and the flight follows it. A flight without a plan runs none of
//! this code: it flies bit for bit as before faults existed.

use aosoar_config::{ConfigError, check_positive, check_range};
use aosoar_plant::Plant;
use aosoar_plant::faults::{PlantFaults, Surface};
use aosoar_plant::sensors::SensorReadings;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The longest window a fault may last, s (a dropout, a glitch, a gust): longer ones are other
/// failures than these.
pub const MAX_WINDOW_S: f64 = 600.0;

/// The latest a fault may come, s: a task's longest horizon. A fault later than an episode's
/// horizon (a task flown with a shorter `horizon_s`) never comes.
pub const MAX_TIME_S: f64 = 24.0 * 3600.0;

/// Which way a discrete gust blows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GustAxis {
    /// Tunnel z, up: a positive amplitude is an updraft.
    Vertical,
    /// Along the jet's flow (tunnel -x, downstream): a positive amplitude is a stronger
    /// headwind for the aircraft facing the jet.
    Horizontal,
}

/// The battery a sag leaves: volts, or a fraction of `propulsion.motor.battery_voltage_v`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Voltage {
    Volts(f64),
    Fraction(f64),
}

/// One fault with its size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FaultKind {
    /// The motor is cut off for good: no thrust from then on, the propeller windmills.
    MotorFailure,
    /// The battery's voltage drops (a failed cell, a sagging pack) for good.
    BatterySag(Voltage),
    /// No new motion-capture samples reach the autopilot for `duration_s`: it dead-reckons.
    MocapDropout { duration_s: f64 },
    /// The motion-capture position is off by `offset_m` (tunnel frame) in the samples captured
    /// for `duration_s`, or in one sample (None).
    MocapGlitch {
        offset_m: [f64; 3],
        duration_s: Option<f64>,
    },
    /// A servo stuck for good where it was.
    StuckServo(Surface),
    /// The elevator keeps this fraction of its effect for good.
    ElevatorEffectiveness(f64),
    /// A discrete gust, 1 - cos in time: `amplitude_mps / 2 (1 - cos(2 pi tau / duration_s))`.
    Gust {
        axis: GustAxis,
        amplitude_mps: f64,
        duration_s: f64,
    },
    /// The jet speed steps by `step_mps` for good, on top of its schedule.
    JetStep { step_mps: f64 },
}

/// The kinds' names, in the order of [`FaultKind::index`] (`info["fault_kind"]`).
pub const KIND_NAMES: [&str; 8] = [
    "motor_failure",
    "battery_sag",
    "mocap_dropout",
    "mocap_glitch",
    "stuck_servo",
    "elevator_effectiveness",
    "gust",
    "jet_step",
];

impl FaultKind {
    /// Its place in [`KIND_NAMES`].
    pub fn index(&self) -> usize {
        KIND_NAMES
            .iter()
            .position(|n| *n == self.name())
            .expect("every kind is named")
    }

    /// The name a task file gives it.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::MotorFailure => "motor_failure",
            FaultKind::BatterySag(_) => "battery_sag",
            FaultKind::MocapDropout { .. } => "mocap_dropout",
            FaultKind::MocapGlitch { .. } => "mocap_glitch",
            FaultKind::StuckServo(_) => "stuck_servo",
            FaultKind::ElevatorEffectiveness(_) => "elevator_effectiveness",
            FaultKind::Gust { .. } => "gust",
            FaultKind::JetStep { .. } => "jet_step",
        }
    }

    /// How long it lasts after its time, s (None: for good).
    fn window_s(&self) -> Option<f64> {
        match *self {
            FaultKind::MocapDropout { duration_s } => Some(duration_s),
            FaultKind::MocapGlitch { duration_s, .. } => duration_s,
            FaultKind::Gust { duration_s, .. } => Some(duration_s),
            _ => None,
        }
    }
}

/// A fault of one episode: what, and when (s after the episode's start).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    pub kind: FaultKind,
    pub time_s: f64,
}

impl Fault {
    pub fn started(&self, t: f64) -> bool {
        t >= self.time_s
    }

    /// Started and not over (a one-sample glitch: until its sample has passed, see
    /// [`FaultState`]).
    fn within(&self, t: f64) -> bool {
        self.started(t) && self.kind.window_s().is_none_or(|d| t < self.time_s + d)
    }

    /// The 1 - cos gust's wind at `t`, tunnel frame, m/s (zero outside its window).
    fn gust_t(&self, t: f64) -> Vector3<f64> {
        let FaultKind::Gust {
            axis,
            amplitude_mps,
            duration_s,
        } = self.kind
        else {
            return Vector3::zeros();
        };
        if !self.within(t) {
            return Vector3::zeros();
        }
        let tau = t - self.time_s;
        let v = 0.5 * amplitude_mps * (1.0 - (std::f64::consts::TAU * tau / duration_s).cos());
        match axis {
            GustAxis::Vertical => Vector3::new(0.0, 0.0, v),
            GustAxis::Horizontal => Vector3::new(-v, 0.0, 0.0),
        }
    }
}

/// The faults of one episode, drawn from its task's [`FaultSpec`].
pub type FaultPlan = Vec<Fault>;

/// The motion-capture sample a dropout holds: the last one delivered before it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Held {
    position_m: Vector3<f64>,
    attitude: nalgebra::UnitQuaternion<f64>,
    time_s: f64,
}

/// A flight's faults as they go: the plan and what its sensor faults hold (part of the
/// flight's snapshot, so a restored flight goes on bit for bit).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultState {
    plan: FaultPlan,
    /// Per fault of the plan: a dropout's held sample, once it has begun.
    held: Vec<Option<Held>>,
    /// Per fault of the plan: the capture time of the one sample a one-sample glitch corrupts,
    /// once it has come.
    glitched_s: Vec<Option<f64>>,
}

impl FaultState {
    pub fn new(plan: FaultPlan) -> Self {
        let n = plan.len();
        Self {
            plan,
            held: vec![None; n],
            glitched_s: vec![None; n],
        }
    }

    pub fn plan(&self) -> &[Fault] {
        &self.plan
    }

    pub fn is_empty(&self) -> bool {
        self.plan.is_empty()
    }

    /// The jet speed's step at `t`, m/s (the sum of the steps begun).
    pub fn jet_step_mps(&self, t: f64) -> f64 {
        self.plan
            .iter()
            .filter(|f| f.started(t))
            .map(|f| match f.kind {
                FaultKind::JetStep { step_mps } => step_mps,
                _ => 0.0,
            })
            .sum()
    }

    /// The plant's faults at `t`: a stuck servo sticks where the plant has it when its fault
    /// begins, and stays there.
    fn plant_faults(&self, plant: &Plant, t: f64) -> PlantFaults {
        let now = plant.faults();
        let nominal_v = plant.config().aircraft.propulsion.motor.battery_voltage_v;
        let mut f = PlantFaults::default();
        for fault in self.plan.iter().filter(|f| f.started(t)) {
            match fault.kind {
                FaultKind::MotorFailure => f.motor_failed = true,
                FaultKind::BatterySag(v) => {
                    let v = match v {
                        Voltage::Volts(v) => v,
                        Voltage::Fraction(k) => k * nominal_v,
                    };
                    // Two sags: the lower voltage.
                    f.battery_voltage_v = Some(f.battery_voltage_v.map_or(v, |w: f64| w.min(v)));
                }
                FaultKind::StuckServo(s) => {
                    let i = s.index();
                    f.stuck_rad[i] =
                        now.stuck_rad[i].or_else(|| Some(s.get(&plant.actuators().surfaces)));
                }
                FaultKind::ElevatorEffectiveness(k) => f.elevator_effectiveness *= k,
                FaultKind::Gust { .. } => f.gust_t += fault.gust_t(t),
                _ => {}
            }
        }
        f
    }

    /// Before the tick at `t`: set the plant's faults and note what the sensor faults hold.
    pub fn update(&mut self, plant: &mut Plant, t: f64) -> Result<(), ConfigError> {
        let f = self.plant_faults(plant, t);
        if f != *plant.faults() {
            plant.set_faults(f)?;
        }
        let r = plant.readings();
        for (i, fault) in self.plan.iter().enumerate() {
            match fault.kind {
                FaultKind::MocapDropout { .. } if fault.within(t) && self.held[i].is_none() => {
                    self.held[i] = Some(Held {
                        position_m: r.mocap_position_m,
                        attitude: r.mocap_attitude,
                        time_s: r.mocap_time_s,
                    });
                }
                FaultKind::MocapGlitch {
                    duration_s: None, ..
                } if self.glitched_s[i].is_none() && r.mocap_time_s >= fault.time_s => {
                    self.glitched_s[i] = Some(r.mocap_time_s);
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The readings as they reach the autopilot at `t`: held through a dropout, off by a
    /// glitch's offset in the samples it corrupts (keyed on when the sample was captured).
    pub fn sensed(&self, r: &SensorReadings, t: f64) -> SensorReadings {
        let mut out = *r;
        for (i, fault) in self.plan.iter().enumerate() {
            match fault.kind {
                FaultKind::MocapDropout { .. } if fault.within(t) => {
                    let h = self.held[i].unwrap_or(Held {
                        position_m: r.mocap_position_m,
                        attitude: r.mocap_attitude,
                        time_s: r.mocap_time_s,
                    });
                    out.mocap_position_m = h.position_m;
                    out.mocap_attitude = h.attitude;
                    out.mocap_time_s = h.time_s;
                }
                FaultKind::MocapGlitch {
                    offset_m,
                    duration_s,
                } => {
                    let captured = r.mocap_time_s;
                    let hit = match duration_s {
                        Some(d) => captured >= fault.time_s && captured < fault.time_s + d,
                        None => {
                            let first = self.glitched_s[i]
                                .or((captured >= fault.time_s).then_some(captured));
                            first == Some(captured)
                        }
                    };
                    if hit {
                        out.mocap_position_m += Vector3::from(offset_m);
                    }
                }
                _ => {}
            }
        }
        out
    }

    /// The faults begun by `t`, in the order they began.
    pub fn begun(&self, t: f64) -> Vec<Fault> {
        let mut v: Vec<Fault> = self.plan.iter().copied().filter(|f| f.started(t)).collect();
        v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        v
    }
}

/// When a fault comes: at a time, or drawn uniformly per episode (s after the start).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum FaultTime {
    At(f64),
    Drawn(Uniform),
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uniform {
    pub uniform: [f64; 2],
}

impl FaultTime {
    /// The time for a draw in [0, 1).
    pub fn at(&self, draw: f64) -> f64 {
        match *self {
            FaultTime::At(t) => t,
            FaultTime::Drawn(Uniform { uniform: [a, b] }) => a + (b - a) * draw,
        }
    }

    /// The latest time it can come, s.
    pub fn latest(&self) -> f64 {
        self.at(1.0)
    }
}

/// A fault's `kind` in a task file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KindName {
    MotorFailure,
    BatterySag,
    MocapDropout,
    MocapGlitch,
    StuckServo,
    ElevatorEffectiveness,
    Gust,
    JetStep,
}

/// One `[[faults.list]]` entry of a task file: its kind, time and the sizes its kind takes
/// (and no others: [`FaultEntry::validate`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEntry {
    pub kind: KindName,
    pub time_s: FaultTime,
    /// A dropout's, glitch's or gust's window, s.
    pub duration_s: Option<f64>,
    /// A battery sag's voltage, V ...
    pub voltage_v: Option<f64>,
    /// ... or fraction of the nominal voltage.
    pub voltage_fraction: Option<f64>,
    /// A glitch's jump of the position, tunnel frame, m.
    pub offset_m: Option<[f64; 3]>,
    /// A stuck servo's surface.
    pub surface: Option<Surface>,
    /// The elevator's remaining effect, 0..1.
    pub factor: Option<f64>,
    pub axis: Option<GustAxis>,
    /// A gust's peak, m/s (signed: see [`GustAxis`]).
    pub amplitude_mps: Option<f64>,
    /// A jet-speed step, m/s (signed).
    pub step_mps: Option<f64>,
}

/// How an episode picks from the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pick {
    /// Every listed fault.
    All,
    /// One of them, drawn per episode (each equally likely).
    One,
}

/// `[faults]` of a task file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    pub pick: Pick,
    pub list: Vec<FaultEntry>,
}

impl FaultEntry {
    /// The keys this entry has of those a kind may take.
    fn sizes(&self) -> Vec<&'static str> {
        [
            ("duration_s", self.duration_s.is_some()),
            ("voltage_v", self.voltage_v.is_some()),
            ("voltage_fraction", self.voltage_fraction.is_some()),
            ("offset_m", self.offset_m.is_some()),
            ("surface", self.surface.is_some()),
            ("factor", self.factor.is_some()),
            ("axis", self.axis.is_some()),
            ("amplitude_mps", self.amplitude_mps.is_some()),
            ("step_mps", self.step_mps.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, set)| set.then_some(k))
        .collect()
    }

    /// That the entry has the sizes its kind needs, none it does not take, and values in range;
    /// keys relative to the entry (`time_s`, `duration_s`, ...).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let (needs, may): (&[&str], &[&str]) = match self.kind {
            KindName::MotorFailure => (&[], &[]),
            KindName::BatterySag => (&[], &["voltage_v", "voltage_fraction"]),
            KindName::MocapDropout => (&["duration_s"], &[]),
            KindName::MocapGlitch => (&["offset_m"], &["duration_s"]),
            KindName::StuckServo => (&["surface"], &[]),
            KindName::ElevatorEffectiveness => (&["factor"], &[]),
            KindName::Gust => (&["axis", "amplitude_mps", "duration_s"], &[]),
            KindName::JetStep => (&["step_mps"], &[]),
        };
        let kind = self.fault(0.0).kind.name();
        for key in self.sizes() {
            if !needs.contains(&key) && !may.contains(&key) {
                return Err(ConfigError::new(
                    key,
                    format!("a {kind} fault takes no {key} (it takes: {})", {
                        let all: Vec<&str> = needs.iter().chain(may).copied().collect();
                        if all.is_empty() {
                            "its time only".to_string()
                        } else {
                            all.join(", ")
                        }
                    }),
                ));
            }
        }
        for key in needs {
            if !self.sizes().contains(key) {
                return Err(ConfigError::new(
                    *key,
                    format!("a {kind} fault needs {key}"),
                ));
            }
        }
        match self.time_s {
            FaultTime::At(t) => check_range("time_s", t, 0.0, MAX_TIME_S)?,
            FaultTime::Drawn(Uniform { uniform: [a, b] }) => {
                check_range("time_s.uniform[0]", a, 0.0, MAX_TIME_S)?;
                check_range("time_s.uniform[1]", b, a, MAX_TIME_S)?;
            }
        }
        if let Some(d) = self.duration_s {
            check_positive("duration_s", d, MAX_WINDOW_S)?;
        }
        if self.kind == KindName::BatterySag {
            match (self.voltage_v, self.voltage_fraction) {
                (Some(v), None) => check_positive("voltage_v", v, 100.0)?,
                (None, Some(k)) => check_positive("voltage_fraction", k, 1.0)?,
                _ => {
                    return Err(ConfigError::new(
                        "voltage_v",
                        "a BatterySag fault needs one of voltage_v (V) and voltage_fraction",
                    ));
                }
            }
        }
        if let Some(o) = self.offset_m {
            for (k, v) in o.iter().enumerate() {
                check_range(&format!("offset_m[{k}]"), *v, -10.0, 10.0)?;
            }
        }
        if let Some(k) = self.factor {
            check_range("factor", k, 0.0, 1.0)?;
        }
        if let Some(a) = self.amplitude_mps {
            check_range("amplitude_mps", a, -10.0, 10.0)?;
        }
        if let Some(s) = self.step_mps {
            check_range("step_mps", s, -30.0, 30.0)?;
        }
        Ok(())
    }

    /// The fault at the drawn time (the entry validated).
    pub fn fault(&self, draw: f64) -> Fault {
        let kind = match self.kind {
            KindName::MotorFailure => FaultKind::MotorFailure,
            KindName::BatterySag => FaultKind::BatterySag(match self.voltage_v {
                Some(v) => Voltage::Volts(v),
                None => Voltage::Fraction(self.voltage_fraction.unwrap_or(1.0)),
            }),
            KindName::MocapDropout => FaultKind::MocapDropout {
                duration_s: self.duration_s.unwrap_or(0.0),
            },
            KindName::MocapGlitch => FaultKind::MocapGlitch {
                offset_m: self.offset_m.unwrap_or_default(),
                duration_s: self.duration_s,
            },
            KindName::StuckServo => {
                FaultKind::StuckServo(self.surface.unwrap_or(Surface::Elevator))
            }
            KindName::ElevatorEffectiveness => {
                FaultKind::ElevatorEffectiveness(self.factor.unwrap_or(1.0))
            }
            KindName::Gust => FaultKind::Gust {
                axis: self.axis.unwrap_or(GustAxis::Vertical),
                amplitude_mps: self.amplitude_mps.unwrap_or(0.0),
                duration_s: self.duration_s.unwrap_or(1.0),
            },
            KindName::JetStep => FaultKind::JetStep {
                step_mps: self.step_mps.unwrap_or(0.0),
            },
        };
        Fault {
            kind,
            time_s: self.time_s.at(draw),
        }
    }
}

impl FaultSpec {
    /// Every entry valid (keys `faults.list[i].<key>`), and at least one entry.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.list.is_empty() {
            return Err(ConfigError::new(
                "faults.list",
                "needs at least one [[faults.list]] entry",
            ));
        }
        for (i, e) in self.list.iter().enumerate() {
            e.validate()
                .map_err(|e| e.in_table(&format!("faults.list[{i}]")))?;
        }
        Ok(())
    }

    /// An episode's faults from `draw` (uniform draws in [0, 1), taken in order): for `one`, a
    /// draw picks the entry and a second its time; for `all`, a draw per entry for its time.
    pub fn plan(&self, mut draw: impl FnMut() -> f64) -> FaultPlan {
        match self.pick {
            Pick::One => {
                let n = self.list.len();
                let i = ((draw() * n as f64) as usize).min(n - 1);
                vec![self.list[i].fault(draw())]
            }
            Pick::All => self.list.iter().map(|e| e.fault(draw())).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Result<FaultSpec, ConfigError> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Doc {
            faults: FaultSpec,
        }
        let d: Doc = aosoar_config::from_toml_str(text, "t.toml")?;
        d.faults.validate().map_err(|e| e.in_file("t.toml"))?;
        Ok(d.faults)
    }

    #[test]
    fn a_spec_parses_and_draws_its_plan() {
        let s = spec(
            r#"
            [faults]
            pick = "all"
            [[faults.list]]
            kind = "motor_failure"
            time_s = 120.0
            [[faults.list]]
            kind = "gust"
            time_s = { uniform = [60.0, 300.0] }
            axis = "vertical"
            amplitude_mps = 1.5
            duration_s = 2.0
            "#,
        )
        .unwrap();
        let mut draws = [0.5].into_iter().cycle();
        let plan = s.plan(|| draws.next().unwrap());
        assert_eq!(plan.len(), 2);
        assert_eq!(plan[0].time_s, 120.0);
        assert_eq!(plan[1].time_s, 180.0);
        assert_eq!(plan[1].kind.name(), "gust");
    }

    #[test]
    fn pick_one_takes_one_entry_per_draw() {
        let s = spec(
            r#"
            [faults]
            pick = "one"
            [[faults.list]]
            kind = "motor_failure"
            time_s = 10.0
            [[faults.list]]
            kind = "jet_step"
            time_s = 20.0
            step_mps = 0.5
            "#,
        )
        .unwrap();
        let mut d = [0.75, 0.0].into_iter();
        let plan = s.plan(|| d.next().unwrap());
        assert_eq!(plan.len(), 1);
        assert_eq!(plan[0].kind, FaultKind::JetStep { step_mps: 0.5 });
        let mut d = [0.0, 0.0].into_iter();
        assert_eq!(
            s.plan(|| d.next().unwrap())[0].kind,
            FaultKind::MotorFailure
        );
    }

    #[test]
    fn bad_entries_are_refused_naming_the_key() {
        let head = "[faults]\npick = \"one\"\n[[faults.list]]\n";
        let e = spec(&format!("{head}kind = \"motor_fail\"\ntime_s = 1.0\n")).unwrap_err();
        assert_eq!(e.key, "kind");
        assert!(e.to_string().contains("motor_failure"), "{e}");
        let e = spec(&format!(
            "{head}kind = \"mocap_dropout\"\ntime_s = 1.0\nduration_s = -0.5\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].duration_s");
        let e = spec(&format!(
            "{head}kind = \"motor_failure\"\ntime_s = 1.0\nduraton_s = 1.0\n"
        ))
        .unwrap_err();
        assert!(e.to_string().contains("duraton_s"), "{e}");
        let e = spec(&format!(
            "{head}kind = \"motor_failure\"\ntime_s = 1.0\nfactor = 0.5\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].factor");
        let e = spec(&format!(
            "{head}kind = \"gust\"\ntime_s = 1.0\naxis = \"vertical\"\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].amplitude_mps");
        let e = spec(&format!(
            "{head}kind = \"motor_failure\"\ntime_s = {{ uniform = [300.0, 100.0] }}\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].time_s.uniform[1]");
        let e = spec(&format!("{head}kind = \"motor_failure\"\ntime_s = -1.0\n")).unwrap_err();
        assert_eq!(e.key, "faults.list[0].time_s");
        let e = spec(&format!(
            "{head}kind = \"battery_sag\"\ntime_s = 1.0\nvoltage_v = 9.0\nvoltage_fraction = 0.8\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].voltage_v");
        let e = spec("[faults]\npick = \"one\"\nlist = []\n").unwrap_err();
        assert_eq!(e.key, "faults.list");
    }

    #[test]
    fn a_gust_is_one_minus_cosine_over_its_window() {
        let f = Fault {
            kind: FaultKind::Gust {
                axis: GustAxis::Vertical,
                amplitude_mps: 2.0,
                duration_s: 1.0,
            },
            time_s: 10.0,
        };
        assert_eq!(f.gust_t(9.99), Vector3::zeros());
        assert!((f.gust_t(10.5).z - 2.0).abs() < 1e-12);
        assert!((f.gust_t(10.25).z - 1.0).abs() < 1e-12);
        assert_eq!(f.gust_t(11.0), Vector3::zeros());
        let h = Fault {
            kind: FaultKind::Gust {
                axis: GustAxis::Horizontal,
                amplitude_mps: 2.0,
                duration_s: 1.0,
            },
            time_s: 10.0,
        };
        assert!((h.gust_t(10.5).x + 2.0).abs() < 1e-12, "along the jet: -x");
    }
}

/// Each fault's physical effect on a closed-loop flight in the bare jet (the `no_ramp` task's
/// start), turbulence off so that only the fault differs between a faulted and an intact flight.
#[cfg(test)]
mod effects {
    use super::*;
    use crate::cost::CostGains;
    use crate::flight::{Flight, Setup};
    use crate::schedule::Schedule;
    use aosoar_autopilot::ControllerConfig;
    use aosoar_plant::config::PlantConfig;
    use aosoar_wind::WindSource;
    use std::sync::{Arc, OnceLock};

    const START: [f64; 3] = [-1.5, 0.0, 1.4];

    fn parts() -> (Arc<PlantConfig>, WindSource) {
        static P: OnceLock<(Arc<PlantConfig>, WindSource)> = OnceLock::new();
        P.get_or_init(|| {
            let p = Arc::new(PlantConfig::default_config());
            let w = p.builtin_wind().unwrap();
            (p, w)
        })
        .clone()
    }

    fn flight(jet_mps: f64, plan: FaultPlan) -> Flight {
        let (plant, wind) = parts();
        let setup = Setup {
            plant,
            controller: ControllerConfig::default_config(),
            wind,
            jet_speed_mps: Schedule::constant(jet_mps),
            slope_deg: Schedule::constant(0.0),
            cost_gains: CostGains::default(),
            turbulence: false,
        };
        let mut f = Flight::new(setup, START, 7).unwrap();
        f.set_faults(plan);
        f
    }

    fn at(kind: FaultKind, time_s: f64) -> FaultPlan {
        vec![Fault { kind, time_s }]
    }

    fn fly(f: &mut Flight, seconds: f64) {
        assert_eq!(f.run(seconds, |_| {}).unwrap(), None, "the flight ended");
    }

    fn error_m(f: &Flight) -> f64 {
        let p = f.plant().state().position_t;
        (p - Vector3::from(f.setpoint())).norm()
    }

    /// The motor cut: the ESC gets nothing whatever the autopilot asks (it asks for more as
    /// the aircraft sinks), and the propeller drags instead of pulling. Above the windmilling
    /// onset (9.8 m/s airspeed) the idle rotor windmills: in the `curve` model (the default) its
    /// windmilling drag (in an 11 m/s jet: the sinking aircraft's airspeed stays above the
    /// onset), in the `chain` model a rotor the airflow keeps turning (10 m/s).
    #[test]
    fn a_motor_failure_cuts_the_thrust_and_the_propeller_windmills() {
        let mut f = flight(11.0, at(FaultKind::MotorFailure, 1.0));
        fly(&mut f, 0.9);
        assert!(f.plant().motor_throttle() > 0.3 && f.plant().thrust_n() > 0.5);
        fly(&mut f, 0.6);
        assert!(f.plant().faults().motor_failed);
        // The `curve` model's motor follows its command with `motor_time_constant_s`: it has
        // spun down 0.5 s later.
        assert!(
            f.plant().motor_throttle() < 1e-4,
            "{}",
            f.plant().motor_throttle()
        );
        assert!(f.commands().throttle > 0.5, "the autopilot still asks");
        let drag = f.plant().thrust_n();
        assert!(drag < -0.1, "windmilling drag: {drag} N");
        // The chain model: the rotor turns on in the airflow, unpowered.
        let (plant, wind) = parts();
        let mut cfg = (*plant).clone();
        cfg.aircraft.propulsion.model = aosoar_plant::propulsion::PropulsionModel::Chain;
        let setup = Setup {
            plant: Arc::new(cfg),
            controller: ControllerConfig::default_config(),
            wind,
            jet_speed_mps: Schedule::constant(10.0),
            slope_deg: Schedule::constant(0.0),
            cost_gains: CostGains::default(),
            turbulence: false,
        };
        let mut c = Flight::new(setup, START, 7).unwrap();
        c.set_faults(at(FaultKind::MotorFailure, 1.0));
        fly(&mut c, 0.9);
        let powered_rpm = c.sample().rotor_rpm;
        fly(&mut c, 0.6);
        let s = c.sample();
        assert_eq!(s.motor_throttle_pct, 0.0);
        assert!(
            s.rotor_rpm > 500.0 && s.rotor_rpm < powered_rpm,
            "windmilling at {} rpm (powered {powered_rpm})",
            s.rotor_rpm
        );
        assert!(c.plant().thrust_n() < 0.0);
    }

    /// The thrust after 0.3 s at the trim's constant command for the bare jet at 8.5 m/s, with
    /// the battery at `volts` (None: intact), in `model`.
    fn open_loop_thrust(
        model: aosoar_plant::propulsion::PropulsionModel,
        volts: Option<f64>,
    ) -> f64 {
        let (plant, wind) = parts();
        let mut cfg = (*plant).clone();
        cfg.aircraft.propulsion.model = model;
        let cfg = Arc::new(cfg);
        let mut s = wind.sampler();
        s.set_conditions(8.5, 0.0);
        let (init, cmd) =
            aosoar_plant::plant::trimmed_hover(&cfg, &s, Vector3::from(START)).unwrap();
        let mut p = aosoar_plant::Plant::new(cfg, &wind, init, 8.5, 0.0, 1).unwrap();
        p.set_turbulence(false);
        p.set_faults(PlantFaults {
            battery_voltage_v: volts,
            ..Default::default()
        })
        .unwrap();
        for _ in 0..150 {
            p.step(&cmd);
        }
        p.thrust_n()
    }

    /// A battery at 80 % of its voltage: the same throttle gives less thrust (in both
    /// propulsion models), so holding the start needs more throttle.
    #[test]
    fn a_battery_sag_gives_less_thrust_at_the_same_throttle() {
        use aosoar_plant::propulsion::PropulsionModel::{Chain, Curve};
        for model in [Curve, Chain] {
            let (a, b) = (
                open_loop_thrust(model, None),
                open_loop_thrust(model, Some(0.8 * 11.1)),
            );
            assert!(a > 0.5 && b < 0.85 * a, "{model:?}: {b} N against {a} N");
        }
        let mut intact = flight(8.5, vec![]);
        let mut sagged = flight(8.5, at(FaultKind::BatterySag(Voltage::Fraction(0.8)), 0.0));
        fly(&mut intact, 0.01);
        fly(&mut sagged, 0.01);
        let v = sagged.plant().faults().battery_voltage_v.unwrap();
        assert!((v - 0.8 * 11.1).abs() < 1e-9, "{v}");
        // Held for 5 s, the sagged flight needs more throttle for the same position.
        fly(&mut intact, 5.0);
        fly(&mut sagged, 5.0);
        let (ta, tb) = (intact.commands().throttle, sagged.commands().throttle);
        assert!(tb > 1.1 * ta, "throttle {tb} against {ta}");
        assert!(error_m(&sagged) < 0.05, "{}", error_m(&sagged));
    }

    /// Through a 1 s dropout the autopilot's motion-capture sample stays the one before it (its
    /// time does not advance), the estimator dead-reckons on the IMU, and the flight holds its
    /// setpoint within 0.2 m; after it, new samples come again and the error closes.
    #[test]
    fn through_a_mocap_dropout_the_autopilot_dead_reckons_and_holds() {
        let mut f = flight(8.5, at(FaultKind::MocapDropout { duration_s: 1.0 }, 2.0));
        fly(&mut f, 2.0);
        let before = f.readings().mocap_time_s;
        let mut worst: f64 = 0.0;
        let mut times = vec![];
        f.run(0.99, |f| {
            times.push(f.readings().mocap_time_s);
            worst = worst.max(error_m(f));
        })
        .unwrap();
        assert!(
            times.iter().all(|t| *t == before),
            "no new sample reached it"
        );
        assert!(
            f.plant().readings().mocap_time_s > before + 0.9,
            "the plant's went on"
        );
        assert!(worst < 0.2, "held within {worst} m");
        fly(&mut f, 2.0);
        assert!(f.readings().mocap_time_s > before + 2.9);
        assert!(error_m(&f) < 0.05, "{}", error_m(&f));
    }

    /// A 0.3 m jump in one motion-capture sample: the estimate jumps towards it (by the
    /// filter's gain), then recovers; the aircraft itself barely moves.
    #[test]
    fn a_mocap_glitch_makes_the_estimate_jump_then_recover() {
        let glitch = FaultKind::MocapGlitch {
            offset_m: [0.0, 0.0, 0.3],
            duration_s: None,
        };
        let mut f = flight(8.5, at(glitch, 2.0));
        let mut intact = flight(8.5, vec![]);
        fly(&mut f, 2.0);
        fly(&mut intact, 2.0);
        let estimate_error =
            |f: &Flight| f.autopilot().estimate().position_t.z - f.plant().state().position_t.z;
        let mut normal: f64 = 0.0;
        intact
            .run(0.1, |f| normal = normal.max(estimate_error(f).abs()))
            .unwrap();
        let mut jump: f64 = 0.0;
        let mut glitched = 0;
        let mut last = f64::NAN;
        f.run(0.1, |f| {
            let r = f.readings();
            if r.mocap_time_s != last {
                last = r.mocap_time_s;
                let off = r.mocap_position_m.z - f.plant().readings().mocap_position_m.z;
                glitched += usize::from(off > 0.29);
            }
            jump = jump.max(estimate_error(f));
        })
        .unwrap();
        assert_eq!(glitched, 1, "one sample");
        // One sample moves the estimate by the filter's position gain (3 w / 360 Hz) times the
        // jump: ~1 cm, ten times its error otherwise.
        assert!(
            jump > 0.005 && jump > 5.0 * normal,
            "the estimate jumped by {jump} m ({normal} m otherwise)"
        );
        fly(&mut f, 2.0);
        let e = estimate_error(&f);
        assert!(e.abs() < 0.005, "recovered to {e} m");
        assert!(error_m(&f) < 0.05, "{}", error_m(&f));
        // For a duration: every sample captured in it is off.
        let glitch = FaultKind::MocapGlitch {
            offset_m: [0.0, 0.0, 0.3],
            duration_s: Some(0.05),
        };
        let mut g = flight(8.5, at(glitch, 2.0));
        fly(&mut g, 2.0);
        let mut n = 0;
        let mut last = f64::NAN;
        g.run(0.2, |g| {
            let r = g.readings();
            if r.mocap_time_s != last {
                last = r.mocap_time_s;
                n += usize::from(
                    r.mocap_position_m.z - g.plant().readings().mocap_position_m.z > 0.29,
                );
            }
        })
        .unwrap();
        // 0.05 s at 360 Hz: 18 samples.
        assert!((17..=19).contains(&n), "{n}");
    }

    /// A stuck elevator stays where it was while the autopilot commands it elsewhere.
    #[test]
    fn a_stuck_servo_stays_put() {
        let mut f = flight(8.5, at(FaultKind::StuckServo(Surface::Elevator), 1.0));
        fly(&mut f, 1.0);
        let at_fault = f.plant().actuators().surfaces.elevator;
        let mut moved: f64 = 0.0;
        let mut commanded: f64 = 0.0;
        // The setpoint moves: the autopilot commands the elevator about.
        f.set_setpoint([START[0], 0.0, START[2] + 0.3]).unwrap();
        f.run(1.0, |f| {
            moved = moved.max((f.plant().actuators().surfaces.elevator - at_fault).abs());
            commanded = commanded.max((f.commands().elevator_rad - at_fault).abs());
        })
        .unwrap();
        assert!(
            moved < 1e-4,
            "moved by {moved} rad (a tick's servo step at most)"
        );
        assert!(commanded > 0.01, "commanded {commanded} rad away");
        assert_eq!(
            f.plant().faults().stuck_rad[0],
            Some(f.plant().actuators().surfaces.elevator)
        );
    }

    /// An elevator at half its effect gives half the pitching moment of a deflection: the pitch
    /// acceleration of an elevator step over its intact twin's.
    #[test]
    fn an_elevator_at_half_effect_gives_half_the_pitching_moment() {
        let (plant, wind) = parts();
        let mut s = wind.sampler();
        s.set_conditions(8.5, 0.0);
        let response = |k: f64, step: f64| {
            let (init, mut cmd) =
                aosoar_plant::plant::trimmed_hover(&plant, &s, Vector3::from(START)).unwrap();
            let mut p = aosoar_plant::Plant::new(plant.clone(), &wind, init, 8.5, 0.0, 1).unwrap();
            p.set_turbulence(false);
            p.set_faults(PlantFaults {
                elevator_effectiveness: k,
                ..Default::default()
            })
            .unwrap();
            cmd.surfaces.elevator += step;
            for _ in 0..25 {
                p.step(&cmd);
            }
            p.state().omega_b.y
        };
        let intact = response(1.0, 0.05) - response(1.0, 0.0);
        let half = response(0.5, 0.05) - response(0.5, 0.0);
        assert!(intact.abs() > 0.05, "{intact}");
        assert!(
            (half / intact - 0.5).abs() < 0.05,
            "{half} against {intact}"
        );
    }

    /// A 1 - cos gust of 1.5 m/s over 2 s: the wind at the aircraft follows the shape, peak at
    /// mid-window, zero after; vertical up, horizontal along the jet (tunnel -x).
    #[test]
    fn a_gust_adds_a_one_minus_cosine_to_the_wind_at_the_aircraft() {
        for (axis, k) in [(GustAxis::Vertical, 2), (GustAxis::Horizontal, 0)] {
            let gust = FaultKind::Gust {
                axis,
                amplitude_mps: 1.5,
                duration_s: 2.0,
            };
            let mut f = flight(8.5, at(gust, 1.0));
            let mut worst: f64 = 0.0;
            let mut peak: f64 = 0.0;
            f.run(4.0, |f| {
                // The gust of the tick just flown, sampled at its start.
                let t = f.plant().time_s() - f.plant().dt_s();
                let tau = t - 1.0;
                let want = if (0.0..2.0).contains(&tau) {
                    0.75 * (1.0 - (std::f64::consts::PI * tau).cos())
                } else {
                    0.0
                };
                let sign = if k == 0 { -1.0 } else { 1.0 };
                let got = sign * f.plant().wind_at_aircraft().gust_t[k];
                worst = worst.max((got - want).abs());
                peak = peak.max(got);
            })
            .unwrap();
            assert!(worst < 1e-9, "{axis:?}: off the shape by {worst}");
            assert!((peak - 1.5).abs() < 1e-4, "{axis:?}: peak {peak}");
            assert_eq!(f.plant().faults().gust_t, Vector3::zeros());
        }
    }

    /// A jet step of +0.5 m/s at 1 s: the jet speed steps and stays.
    #[test]
    fn a_jet_step_steps_the_jet_speed() {
        let mut f = flight(8.5, at(FaultKind::JetStep { step_mps: 0.5 }, 1.0));
        fly(&mut f, 0.998);
        assert_eq!(f.plant().jet_speed_mps(), 8.5);
        fly(&mut f, 0.004);
        assert_eq!(f.plant().jet_speed_mps(), 9.0);
        fly(&mut f, 3.0);
        assert_eq!(f.plant().jet_speed_mps(), 9.0);
        assert!(error_m(&f) < 0.1, "{}", error_m(&f));
    }

    /// A flight's fault state is part of its snapshot: restored in the middle of a dropout and a
    /// stuck servo, it goes on bit for bit.
    #[test]
    fn a_restored_faulted_flight_goes_on_bit_for_bit() {
        let plan = vec![
            Fault {
                kind: FaultKind::MocapDropout { duration_s: 1.0 },
                time_s: 1.0,
            },
            Fault {
                kind: FaultKind::StuckServo(Surface::Rudder),
                time_s: 1.2,
            },
        ];
        let mut a = flight(8.5, plan.clone());
        fly(&mut a, 1.5);
        let snap = a.snapshot();
        fly(&mut a, 1.0);
        let mut b = flight(8.5, vec![]);
        b.restore(&snap).unwrap();
        fly(&mut b, 1.0);
        assert_eq!(a.sample(), b.sample());
        assert_eq!(a.faults(), b.faults());
    }

    /// The end of a faulted flight names its faults.
    #[test]
    fn the_end_names_the_faults_begun_before_it() {
        let mut f = flight(10.0, at(FaultKind::MotorFailure, 0.5));
        let end = f.run(20.0, |_| {}).unwrap();
        assert!(end.is_some());
        let r = f.end_reason().unwrap();
        assert!(r.ends_with(" (after motor_failure at 0.5 s)"), "{r}");
        assert!(r.starts_with(&end.unwrap().reason()), "{r}");
    }
}
