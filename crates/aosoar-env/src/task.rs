//! Tasks (`configs/tasks/*.toml`): the conditions of a flight (jet speed and slope, constant,
//! scheduled or drawn per episode), where it starts, where setpoints may go, its horizon and
//! decision period, the AOSearch cost's gains and the faults flown (`[faults]`, docs/faults.md).
//! Selected by name or by a path to a TOML file.

use crate::observation::ObservationParams;
use aosoar_config::TunnelGeometry;
use aosoar_config::{ConfigError, SLOPE_RANGE_DEG, check_positive, check_range, from_toml_str};
use aosoar_flight::cost::CostGains;
use aosoar_flight::faults::{FaultKind, FaultSpec};
use aosoar_flight::schedule::Schedule;
use aosoar_wind::WindSpec;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The repository's tasks, compiled in.
pub const BUILT_IN: [(&str, &str); 8] = [
    (
        "default",
        include_str!("../../../configs/tasks/default.toml"),
    ),
    (
        "wind_sweep",
        include_str!("../../../configs/tasks/wind_sweep.toml"),
    ),
    (
        "slope_sweep",
        include_str!("../../../configs/tasks/slope_sweep.toml"),
    ),
    (
        "no_ramp",
        include_str!("../../../configs/tasks/no_ramp.toml"),
    ),
    ("cfd_21", include_str!("../../../configs/tasks/cfd_21.toml")),
    (
        "model_21",
        include_str!("../../../configs/tasks/model_21.toml"),
    ),
    ("faults", include_str!("../../../configs/tasks/faults.toml")),
    ("gusts", include_str!("../../../configs/tasks/gusts.toml")),
];

/// A condition: constant, piecewise-linear in time, or drawn uniformly per episode.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Condition {
    Constant(f64),
    Knots(Vec<[f64; 2]>),
    Uniform([f64; 2]),
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conditions {
    pub jet_speed_mps: Condition,
    pub slope_deg: Condition,
}

/// Where a flight starts: a given point, or the standby position of its conditions.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum Start {
    Position {
        position_m: [f64; 3],
    },
    Standby {
        standby_throttle_pct: f64,
        standby_ahead_of_edge_m: f64,
    },
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchRegion {
    pub x_from_edge_m: [f64; 2],
    pub z_above_edge_m: [f64; 2],
    pub max_step_m: f64,
    /// Setpoints stay at least this far above the ramp's surface and, behind the top edge, above
    /// the surface's plane extended (the crest's shear layer leaves the edge along it), m; 0 (the
    /// default): the box alone.
    #[serde(default)]
    pub clearance_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskCost {
    pub k1_per_pct: f64,
    pub k2_s_per_m: f64,
    pub k3_s_per_m: f64,
    pub k4_s_per_rad: f64,
    pub crash_penalty: f64,
    /// Added to the penalty per decision the crash leaves unflown before the horizon.
    pub crash_penalty_per_remaining_decision: f64,
    pub soared_throttle_pct: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    pub name: String,
    pub description: String,
    pub horizon_s: f64,
    pub decision_period_s: f64,
    pub conditions: Conditions,
    pub start: Start,
    pub search_region: SearchRegion,
    pub cost: TaskCost,
    /// The observation's bounds that no other file gives; without the table, those of the
    /// configuration folder's `observation.toml` ([`Task::load_in`]), else the built-in one.
    #[serde(default)]
    pub observation: Option<ObservationParams>,
    /// The mean wind flown: the built-in model (the default) or gridded fields
    /// ([`aosoar_wind::spec`]).
    #[serde(default)]
    pub wind: WindSpec,
    /// The faults flown (aosoar_flight::faults): none without the table.
    #[serde(default)]
    pub faults: Option<FaultSpec>,
    /// The folder of the task's file (None for a built-in task): relative field paths are
    /// looked up there first.
    #[serde(skip)]
    pub folder: Option<PathBuf>,
    /// Where the task came from (its file, or the built-in's name), for errors.
    #[serde(skip)]
    pub origin: String,
}

impl SearchRegion {
    /// The box at `slope_deg`: ((x_min, x_max), (z_min, z_max)), tunnel frame, m (relative to
    /// the ramp's top edge, which moves with the slope).
    pub fn bounds(&self, geometry: &TunnelGeometry, slope_deg: f64) -> ((f64, f64), (f64, f64)) {
        let (x_top, z_top) = geometry.ramp_top_edge(slope_deg);
        (
            (x_top + self.x_from_edge_m[0], x_top + self.x_from_edge_m[1]),
            (
                z_top + self.z_above_edge_m[0],
                z_top + self.z_above_edge_m[1],
            ),
        )
    }

    /// The lowest setpoint height at `x` (tunnel frame, m) that keeps `clearance_m`: above the
    /// ramp's surface where the ramp is and, behind the top edge, above the surface's plane
    /// extended: the flow separates at the sharp edge tangent to the surface, so the crest's
    /// shear layer (the wind falls from ~12 to ~1 m/s across it) rises behind the edge at about
    /// the ramp's angle (`docs/aosearch.md`).
    pub fn floor_z(&self, geometry: &TunnelGeometry, slope_deg: f64, x: f64) -> f64 {
        let (x_top, z_top) = geometry.ramp_top_edge(slope_deg);
        let under = if x >= x_top {
            geometry.ramp_surface_z(x, slope_deg).unwrap_or(z_top)
        } else {
            z_top + (x_top - x) * slope_deg.to_radians().tan()
        };
        under + self.clearance_m
    }
}

impl Condition {
    fn validate(&self, key: &str, min: f64, max: f64) -> Result<(), ConfigError> {
        match self {
            Condition::Constant(v) => check_range(key, *v, min, max),
            Condition::Uniform([a, b]) => {
                check_range(&format!("{key}.uniform[0]"), *a, min, max)?;
                check_range(&format!("{key}.uniform[1]"), *b, *a, max)
            }
            Condition::Knots(k) => Schedule::new(
                k.iter().map(|p| (p[0], p[1])).collect(),
                &format!("{key}.knots"),
                min,
                max,
            )
            .map(|_| ()),
        }
    }

    /// The smallest and largest value the condition takes in any episode.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Condition::Constant(v) => (*v, *v),
            Condition::Uniform([a, b]) => (*a, *b),
            Condition::Knots(k) => k.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |r, p| {
                (r.0.min(p[1]), r.1.max(p[1]))
            }),
        }
    }

    /// The schedule of one episode; `draw` in [0, 1) picks a uniform condition's value.
    pub fn schedule(&self, draw: f64) -> Schedule {
        match self {
            Condition::Constant(v) => Schedule::constant(*v),
            Condition::Uniform([a, b]) => Schedule::constant(a + (b - a) * draw),
            Condition::Knots(k) => Schedule::new(
                k.iter().map(|p| (p[0], p[1])).collect(),
                "knots",
                f64::MIN,
                f64::MAX,
            )
            .expect("validated when loaded"),
        }
    }
}

impl Task {
    /// [`Task::load`] for a configuration folder: a bare name is first looked up as
    /// `<config_dir>/tasks/<name>.toml` (a copied and edited `configs/` flies its own tasks), then
    /// among the built-ins.
    pub fn load_in(name_or_path: &str, config_dir: Option<&Path>) -> Result<Self, ConfigError> {
        let bare = !name_or_path.contains(['/', '\\', '.']);
        let in_folder = match config_dir.filter(|_| bare) {
            Some(dir) => {
                aosoar_config::file_in(&dir.join("tasks"), &format!("{name_or_path}.toml"))?
            }
            None => None,
        };
        let mut task = match in_folder {
            Some(path) => Self::load(&path.display().to_string())?,
            None => Self::load(name_or_path)?,
        };
        let observation = match config_dir.filter(|_| task.observation.is_none()) {
            Some(dir) => aosoar_config::file_in(dir, "observation.toml")?,
            None => None,
        };
        if let Some(path) = observation {
            let text = std::fs::read_to_string(&path).map_err(|e| {
                ConfigError::new("", format!("cannot read the file: {e}")).in_file(&path)
            })?;
            task.observation = Some(ObservationParams::from_str(
                &text,
                &path.display().to_string(),
            )?);
        }
        Ok(task)
    }

    /// The observation's bounds of this task ([`Task::observation`]).
    pub fn observation_params(&self) -> ObservationParams {
        self.observation.unwrap_or_default()
    }

    /// A built-in task by name, or a TOML file by path. An unknown name lists the known ones.
    pub fn load(name_or_path: &str) -> Result<Self, ConfigError> {
        if let Some((_, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_str(
                text,
                &format!("configs/tasks/{name_or_path}.toml (built in)"),
            );
        }
        let path = Path::new(name_or_path);
        if path.extension().is_some_and(|e| e == "toml") || path.exists() {
            let text = std::fs::read_to_string(path).map_err(|e| {
                ConfigError::new("", format!("cannot read the file: {e}")).in_file(path)
            })?;
            let mut task = Self::from_str(&text, &path.display().to_string())?;
            task.folder = path.parent().map(Path::to_path_buf);
            return Ok(task);
        }
        let known: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
        Err(ConfigError::new(
            "task",
            format!(
                "unknown task {name_or_path:?}; known tasks: {}, or a path to a .toml file",
                known.join(", ")
            ),
        ))
    }

    pub fn from_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let mut t: Self = from_toml_str(text, origin)?;
        t.origin = origin.to_string();
        t.validate().map_err(|e| e.in_file(origin))?;
        Ok(t)
    }

    /// The folders a relative field path of this task's `wind` is looked up in, in order: the
    /// task file's folder, the configuration folder, the shared CFD folder.
    pub fn wind_folders(&self, config_dir: Option<&Path>) -> Vec<PathBuf> {
        self.folder
            .iter()
            .cloned()
            .chain(config_dir.map(Path::to_path_buf))
            .chain(std::iter::once(aosoar_config::cfd_dir()))
            .collect()
    }

    /// The decision period must be a whole number of the plant's ticks (`dt_s`): a flight flies
    /// whole ticks, and the crash penalty and AOSearch's averaging window count in decisions.
    pub fn check_ticks(&self, dt_s: f64) -> Result<(), ConfigError> {
        let ticks = self.decision_period_s / dt_s;
        if (ticks - ticks.round()).abs() <= 1e-9 * ticks.max(1.0) {
            Ok(())
        } else {
            Err(ConfigError::new(
                "decision_period_s",
                format!(
                    "{} s is not a whole number of the plant's {dt_s} s ticks",
                    self.decision_period_s
                ),
            ))
        }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("horizon_s", self.horizon_s, 1.0, 24.0 * 3600.0)?;
        check_range("decision_period_s", self.decision_period_s, 0.002, 600.0)?;
        if self.decision_period_s > self.horizon_s {
            return Err(ConfigError::new(
                "horizon_s",
                format!(
                    "{} s is shorter than one decision (decision_period_s = {} s)",
                    self.horizon_s, self.decision_period_s
                ),
            ));
        }
        let (jmin, jmax) = aosoar_plant::plant::JET_SPEED_RANGE_MPS;
        self.conditions
            .jet_speed_mps
            .validate("conditions.jet_speed_mps", jmin, jmax)?;
        self.conditions.slope_deg.validate(
            "conditions.slope_deg",
            SLOPE_RANGE_DEG.0,
            SLOPE_RANGE_DEG.1,
        )?;
        match &self.start {
            Start::Position { position_m } => {
                for (k, v) in position_m.iter().enumerate() {
                    check_range(&format!("start.position_m[{k}]"), *v, -50.0, 50.0)?;
                }
            }
            Start::Standby {
                standby_throttle_pct,
                standby_ahead_of_edge_m,
            } => {
                check_range(
                    "start.standby_throttle_pct",
                    *standby_throttle_pct,
                    1.0,
                    90.0,
                )?;
                check_range(
                    "start.standby_ahead_of_edge_m",
                    *standby_ahead_of_edge_m,
                    -2.0,
                    3.0,
                )?;
            }
        }
        let r = &self.search_region;
        check_range(
            "search_region.x_from_edge_m[0]",
            r.x_from_edge_m[0],
            -5.0,
            5.0,
        )?;
        check_range(
            "search_region.x_from_edge_m[1]",
            r.x_from_edge_m[1],
            r.x_from_edge_m[0],
            5.0,
        )?;
        check_range(
            "search_region.z_above_edge_m[0]",
            r.z_above_edge_m[0],
            -2.0,
            5.0,
        )?;
        check_range(
            "search_region.z_above_edge_m[1]",
            r.z_above_edge_m[1],
            r.z_above_edge_m[0],
            5.0,
        )?;
        check_positive("search_region.max_step_m", r.max_step_m, 2.0)?;
        check_range("search_region.clearance_m", r.clearance_m, 0.0, 2.0)?;
        let c = &self.cost;
        check_range("cost.k1_per_pct", c.k1_per_pct, 0.0, 1e4)?;
        check_range("cost.k2_s_per_m", c.k2_s_per_m, 0.0, 1e4)?;
        check_range("cost.k3_s_per_m", c.k3_s_per_m, 0.0, 1e4)?;
        check_range("cost.k4_s_per_rad", c.k4_s_per_rad, 0.0, 1e4)?;
        check_range("cost.crash_penalty", c.crash_penalty, 0.0, 1e9)?;
        check_range(
            "cost.crash_penalty_per_remaining_decision",
            c.crash_penalty_per_remaining_decision,
            0.0,
            1e6,
        )?;
        check_range(
            "cost.soared_throttle_pct",
            c.soared_throttle_pct,
            0.0,
            100.0,
        )?;
        if let Some(f) = &self.faults {
            f.validate()?;
            self.check_jet_steps(f)?;
        }
        self.observation
            .map_or(Ok(()), |o| o.validate())
            .map_err(|e| e.in_table("observation"))
    }

    /// That the jet speed stays a jet's (within the plant's range, above 1 m/s) with all the
    /// task's jet steps on top of any of its conditions' speeds.
    fn check_jet_steps(&self, f: &FaultSpec) -> Result<(), ConfigError> {
        let steps: Vec<(usize, f64)> = f
            .list
            .iter()
            .enumerate()
            .filter_map(|(i, e)| match e.fault(0.0).kind {
                FaultKind::JetStep { step_mps } => Some((i, step_mps)),
                _ => None,
            })
            .collect();
        let (lo, hi) = self.conditions.jet_speed_mps.range();
        let up: f64 = steps.iter().map(|s| s.1.max(0.0)).sum();
        let down: f64 = steps.iter().map(|s| s.1.min(0.0)).sum();
        let (jmin, jmax) = (1.0, aosoar_plant::plant::JET_SPEED_RANGE_MPS.1);
        for (i, _) in steps {
            if hi + up > jmax || lo + down < jmin {
                return Err(ConfigError::new(
                    format!("faults.list[{i}].step_mps"),
                    format!(
                        "the jet's {lo}..{hi} m/s with the task's steps ({down:+} .. {up:+} m/s)                          leaves [{jmin}, {jmax}] m/s"
                    ),
                ));
            }
        }
        Ok(())
    }

    pub fn cost_gains(&self) -> CostGains {
        let c = &self.cost;
        CostGains {
            k1_per_pct: c.k1_per_pct,
            k2_s_per_m: c.k2_s_per_m,
            k3_s_per_m: c.k3_s_per_m,
            k4_s_per_rad: c.k4_s_per_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `model_21` is `cfd_21` in the wind model: everything but the name, the description and
    /// the wind is the same, so the two measure the gap between the winds only.
    #[test]
    fn model_21_is_cfd_21_in_the_model() {
        let cfd = Task::load("cfd_21").unwrap();
        let mut model = Task::load("model_21").unwrap();
        assert_eq!(model.wind, WindSpec::Model);
        assert_ne!(cfd.wind, WindSpec::Model);
        model.name = cfd.name.clone();
        model.description = cfd.description.clone();
        model.wind = cfd.wind.clone();
        model.origin = cfd.origin.clone();
        model.folder = cfd.folder.clone();
        assert_eq!(model, cfd);
    }

    #[test]
    fn built_in_tasks_load() {
        for (name, _) in BUILT_IN {
            let t = Task::load(name).unwrap();
            assert_eq!(t.name, name);
        }
        let w = Task::load("wind_sweep").unwrap();
        let s = w.conditions.jet_speed_mps.schedule(0.0);
        assert_eq!(s.value(0.0), 8.5);
        assert_eq!(s.value(1200.0), 9.8);
        assert_eq!(
            Task::load("default")
                .unwrap()
                .conditions
                .slope_deg
                .schedule(0.5)
                .value(0.0),
            23.5
        );
    }

    #[test]
    fn a_config_folders_own_tasks_come_before_the_built_in_ones() {
        let dir = std::env::temp_dir().join(format!("aosoar-task-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("tasks")).unwrap();
        let edited = BUILT_IN[0]
            .1
            .replace("horizon_s = 600.0", "horizon_s = 30.0");
        assert_ne!(edited, BUILT_IN[0].1, "the edit applies");
        std::fs::write(dir.join("tasks").join("default.toml"), edited).unwrap();
        assert_eq!(
            Task::load_in("default", Some(&dir)).unwrap().horizon_s,
            30.0
        );
        // Names the folder does not have, and no folder, are the built-ins.
        assert_eq!(Task::load_in("default", None).unwrap().horizon_s, 600.0);
        let w = Task::load_in("wind_sweep", Some(&dir)).unwrap();
        assert_eq!(w.horizon_s, Task::load("wind_sweep").unwrap().horizon_s);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The fault tasks: `faults` one fault a episode drawn from its list, `gusts` its gusts.
    #[test]
    fn the_fault_tasks_list_their_faults() {
        let f = Task::load("faults").unwrap().faults.unwrap();
        assert_eq!(f.pick, aosoar_flight::faults::Pick::One);
        assert!(f.list.len() >= 8, "{}", f.list.len());
        let g = Task::load("gusts").unwrap().faults.unwrap();
        assert!(
            g.list
                .iter()
                .all(|e| e.kind == aosoar_flight::faults::KindName::Gust)
        );
        assert!(Task::load("default").unwrap().faults.is_none());
    }

    /// A task's faults are refused naming the key: a kind that does not exist, a negative
    /// duration, a key no fault takes, a jet step out of the jet's range.
    #[test]
    fn bad_faults_are_refused_naming_the_key() {
        let base = BUILT_IN[0].1;
        let with = |faults: &str| Task::from_str(&format!("{base}\n{faults}"), "t.toml");
        let head = "[faults]\npick = \"one\"\n[[faults.list]]\n";
        let e = with(&format!("{head}kind = \"engine_fire\"\ntime_s = 1.0\n")).unwrap_err();
        assert_eq!(e.key, "kind", "{e}");
        assert!(e.to_string().contains("motor_failure"), "{e}");
        let e = with(&format!(
            "{head}kind = \"mocap_dropout\"\ntime_s = 1.0\nduration_s = -1.0\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].duration_s", "{e}");
        assert!(e.to_string().starts_with("t.toml"), "{e}");
        let e = with(&format!(
            "{head}kind = \"motor_failure\"\ntime_s = 1.0\nvolts = 9.0\n"
        ))
        .unwrap_err();
        assert!(e.to_string().contains("volts"), "{e}");
        let e = with("[faults]\npick = \"some\"\nlist = []\n").unwrap_err();
        assert_eq!(e.key, "pick", "{e}");
        let e = with("[faults]\npick = \"all\"\nlist = []\nextra = 1\n").unwrap_err();
        assert!(e.to_string().contains("extra"), "{e}");
        let e = with(&format!(
            "{head}kind = \"jet_step\"\ntime_s = 1.0\nstep_mps = 25.0\n"
        ))
        .unwrap_err();
        assert_eq!(e.key, "faults.list[0].step_mps", "{e}");
        // Before the start.
        let e = with(&format!("{head}kind = \"motor_failure\"\ntime_s = -5.0\n")).unwrap_err();
        assert_eq!(e.key, "faults.list[0].time_s", "{e}");
    }

    #[test]
    fn unknown_task_lists_the_known_ones() {
        let e = Task::load("windsweep").unwrap_err().to_string();
        for (name, _) in BUILT_IN {
            assert!(e.contains(name), "{e}");
        }
    }

    #[test]
    fn invalid_values_name_file_and_key() {
        let text = BUILT_IN[0].1.replace(
            "slope_deg = { uniform = [21.0, 26.0] }",
            "slope_deg = { uniform = [21.0, 60.0] }",
        );
        let e = Task::from_str(&text, "t.toml").unwrap_err();
        assert_eq!(e.key, "conditions.slope_deg.uniform[1]");
        assert!(e.to_string().starts_with("t.toml"));
        let text = BUILT_IN[1].1.replace("[1050.0, 9.8]", "[10.0, 9.8]");
        assert!(
            Task::from_str(&text, "t.toml")
                .unwrap_err()
                .key
                .starts_with("conditions.jet_speed_mps.knots")
        );
    }
}
