//! The context an env is made in: one configuration folder's (or the built-in) plant and
//! controller configuration, its wind model and glide polar, and the caches that make a second
//! env of the same task cheap (gridded fields, tasks' winds, the standbys already found). One
//! context per folder and version of its files, shared by every env and physics query of the
//! process.

use crate::episode;
use crate::error::EnvError;
use crate::task::Task;
use aosoar_autopilot::ControllerConfig;
use aosoar_plant::config::{ConfigPaths, PlantConfig};
use aosoar_plant::trim::GlidePolar;
use aosoar_wind::{BuiltinWind, Grid, GriddedWind, WindSource, WindSpec};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::SystemTime;

/// A wind given instead of a task's own: its spec and the folders its relative paths are looked
/// up in first.
pub type WindChoice = (WindSpec, Vec<PathBuf>);

type CsvKey = (PathBuf, Option<(SystemTime, u64)>, u64, u64);

/// Configuration, wind source and glide polar for one configuration folder (None = built in).
pub struct Context {
    pub config: Arc<PlantConfig>,
    /// The folder's `controller.toml`, else the built-in one.
    pub controller: ControllerConfig,
    pub builtin: WindSource,
    /// The same model as `builtin` (gridded fields fall back to it outside their grids).
    pub model: Arc<BuiltinWind>,
    pub polar: GlidePolar,
    /// The configuration folder, if any: its `tasks/` come before the built-in tasks.
    pub config_dir: Option<PathBuf>,
    /// CSV fields of physics queries, by path, file version, reference jet speed and slope.
    gridded: Mutex<HashMap<CsvKey, WindSource>>,
    /// Tasks' gridded winds, by [`WindSpec::cache_key`].
    winds: Mutex<HashMap<String, WindSource>>,
    /// The tasks' starting conditions whose standbys were found, with the wind they were found in:
    /// the check runs once per process, not at every make.
    standbys_found: Mutex<Vec<(String, WindSource)>>,
}

/// A configuration folder as the cache knows it: its path and its files' modification times, so
/// that editing a file gives a fresh context.
type ContextKey = Option<(PathBuf, Vec<Option<SystemTime>>)>;

fn context_key(config_dir: &Option<PathBuf>) -> ContextKey {
    config_dir.as_ref().map(|dir| {
        let stamps = aosoar_config::CONFIG_FILES
            .iter()
            .map(|f| {
                std::fs::metadata(dir.join(f))
                    .and_then(|m| m.modified())
                    .ok()
            })
            .collect();
        (dir.clone(), stamps)
    })
}

impl Context {
    /// The context of `config_dir` (None: the built-in configuration), loaded and checked once
    /// per folder and version of its files.
    pub fn get(config_dir: Option<PathBuf>) -> Result<Arc<Context>, EnvError> {
        static CACHE: OnceLock<Mutex<HashMap<ContextKey, Arc<Context>>>> = OnceLock::new();
        let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
        let key = context_key(&config_dir);
        if let Some(c) = cache.lock().expect("context cache").get(&key) {
            return Ok(c.clone());
        }
        let ctx = Arc::new(Self::load(config_dir)?);
        cache
            .lock()
            .expect("context cache")
            .insert(key, ctx.clone());
        Ok(ctx)
    }

    fn load(config_dir: Option<PathBuf>) -> Result<Context, EnvError> {
        let config = match &config_dir {
            None => PlantConfig::load(&ConfigPaths::default()),
            Some(dir) => PlantConfig::load_folder(dir),
        };
        let config = Arc::new(config?);
        let controller = match &config_dir {
            Some(dir) => match aosoar_config::file_in(dir, "controller.toml")? {
                Some(path) => ControllerConfig::load(&path)?,
                None => ControllerConfig::default_config(),
            },
            None => ControllerConfig::default_config(),
        };
        aosoar_flight::flight::check_timing(&config, &controller)?;
        let model = config.builtin_model()?;
        let builtin = WindSource::from_arc(model.clone());
        let polar = GlidePolar::standard(&config);
        Ok(Context {
            config,
            controller,
            builtin,
            model,
            polar,
            config_dir,
            gridded: Mutex::new(HashMap::new()),
            winds: Mutex::new(HashMap::new()),
            standbys_found: Mutex::new(Vec::new()),
        })
    }

    /// A task by name or path: the configuration folder's `tasks/` first, then the built-in ones.
    pub fn task(&self, name_or_path: &str) -> Result<Task, EnvError> {
        Ok(Task::load_in(name_or_path, self.config_dir.as_deref())?)
    }

    /// The wind of a physics query: the model (`model == "builtin"`), or the CSV field at
    /// `model` at `slope_deg`, placed by the configuration's `[csv_grid]` origin, the model's
    /// wind outside its grid. `csv_jet_speed` is the jet speed the CSV was computed at (None: read
    /// from its name, `..._8.5.csv`).
    pub fn csv_wind(
        &self,
        model: &str,
        csv_jet_speed: Option<f64>,
        slope_deg: f64,
    ) -> Result<WindSource, EnvError> {
        if model == "builtin" {
            return Ok(self.builtin.clone());
        }
        let path = PathBuf::from(model);
        let reference = match csv_jet_speed {
            Some(v) => v,
            None => aosoar_wind::gridded::jet_speed_from_name(&path).ok_or_else(|| {
                EnvError::Other(format!(
                    "model: cannot tell the jet speed the CSV {} was computed at; pass csv_jet_speed \
                     (or name the file like '..._8.5.csv')",
                    path.display()
                ))
            })?,
        };
        let key = (
            path.clone(),
            aosoar_wind::spec::file_stamp(&path),
            reference.to_bits(),
            slope_deg.to_bits(),
        );
        if let Some(w) = self.gridded.lock().expect("gridded cache").get(&key) {
            return Ok(w.clone());
        }
        let grid = Grid::from_csv(&path)?;
        let field = GriddedWind::new(
            &grid,
            reference,
            Some(slope_deg),
            aosoar_wind::Placement::Origin {
                x_origin_m: self.config.csv_grid.x_origin_m,
                z_origin_m: self.config.csv_grid.z_origin_m,
            },
            self.config.tunnel.clone(),
            self.config.wind.clone(),
            Some(&self.model),
        )?;
        let w = WindSource::new(field);
        self.gridded
            .lock()
            .expect("gridded cache")
            .insert(key, w.clone());
        Ok(w)
    }

    /// The wind a task flies: `choice` if given, else the task's own; checked against the task's
    /// slopes and search region.
    pub fn task_wind(
        &self,
        task: &Task,
        choice: Option<&WindChoice>,
    ) -> Result<WindSource, EnvError> {
        let wind = self.load_wind(task, choice)?;
        episode::check_wind(task, &self.config.tunnel, &wind, "conditions.slope_deg")
            .map_err(|e| e.in_file(&task.origin))?;
        Ok(wind)
    }

    /// `choice` (or the task's own wind) loaded, once per spec and file version; not checked.
    /// `task` gives the folders relative paths are looked up in and the origin errors name.
    pub fn load_wind(
        &self,
        task: &Task,
        choice: Option<&WindChoice>,
    ) -> Result<WindSource, EnvError> {
        let mut folders = task.wind_folders(self.config_dir.as_deref());
        let spec = match choice {
            Some((s, first)) => {
                folders.splice(0..0, first.iter().cloned());
                s
            }
            None => &task.wind,
        };
        let key = spec.cache_key(&folders);
        if let Some(w) = key
            .as_ref()
            .and_then(|k| self.winds.lock().expect("wind cache").get(k).cloned())
        {
            return Ok(w);
        }
        let w = spec.load(
            &folders,
            &task.origin,
            &self.config.tunnel,
            &self.config.wind,
            &self.model,
        )?;
        if let Some(k) = key {
            self.winds.lock().expect("wind cache").insert(k, w.clone());
        }
        Ok(w)
    }

    /// The wind of a physics query at `slope_deg`: `choice` if given (as the envs take it), else
    /// `task`'s (a name or path) if given, else `model` (the model or a CSV, [`Self::csv_wind`]).
    /// Slopes outside a field's are refused; outside its grid the model's wind stands in.
    pub fn query_wind(
        &self,
        model: &str,
        csv_jet_speed: Option<f64>,
        slope_deg: f64,
        task: Option<&str>,
        choice: Option<&WindChoice>,
    ) -> Result<WindSource, EnvError> {
        if choice.is_none() && task.is_none() {
            return self.csv_wind(model, csv_jet_speed, slope_deg);
        }
        if model != "builtin" {
            return Err("model: give either model (a CSV) or wind= / task=, not both".into());
        }
        let task = self.task(task.unwrap_or("default"))?;
        let w = self.load_wind(&task, choice)?;
        episode::check_wind_slopes(&w, (slope_deg, slope_deg), "slope_deg")?;
        Ok(w)
    }

    /// The wind of a single flight holding `setpoint` at `slope_deg`: the model, or `choice`
    /// checked to cover that slope and the setpoint.
    pub fn flight_wind(
        &self,
        choice: Option<&WindChoice>,
        slope_deg: f64,
        setpoint: [f64; 3],
    ) -> Result<WindSource, EnvError> {
        let Some(choice) = choice else {
            return Ok(self.builtin.clone());
        };
        // The default task only lends its lookup folders and its origin for errors.
        let task = Task::load("default")?;
        let w = self.load_wind(&task, Some(choice))?;
        let slopes = (slope_deg, slope_deg);
        episode::check_wind_slopes(&w, slopes, "slope_deg")?;
        let point = |_| ((setpoint[0], setpoint[0]), (setpoint[2], setpoint[2]));
        episode::check_wind_covers(&w, slopes, point, "setpoint", "the setpoint")?;
        Ok(w)
    }

    /// A task with an env's overrides, validated, its decision period checked against the plant's
    /// tick, and the wind it flies (`choice`, else its own). The wind of every slope the task
    /// flies is solved now (once per process and configuration, in parallel), so that resets
    /// never wait for a solve (the reset's budget: well under 10 ms, docs/performance.md); the
    /// task's standbys are checked once per process.
    pub fn make_task(
        &self,
        name_or_path: &str,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        choice: Option<&WindChoice>,
    ) -> Result<(Task, WindSource), EnvError> {
        let mut task = self.task(name_or_path)?;
        if let Some(d) = decision_period_s {
            task.decision_period_s = d;
        }
        if let Some(h) = horizon_s {
            task.horizon_s = h;
        }
        task.validate()?;
        task.check_ticks(self.config.dt_s())?;
        let wind = self.task_wind(&task, choice)?;
        let (lo, hi) = task.conditions.slope_deg.range();
        wind.presolve(lo, hi);
        self.check_standbys_once(&task, &wind)?;
        Ok((task, wind))
    }

    fn check_standbys_once(&self, task: &Task, wind: &WindSource) -> Result<(), EnvError> {
        let starts = format!("{:?} {:?}", task.conditions, task.start);
        let found = self
            .standbys_found
            .lock()
            .expect("standby cache")
            .iter()
            .any(|(s, w)| *s == starts && w.ptr_eq(wind));
        if !found {
            episode::check_standbys(task, &self.config, wind)?;
            // A task (or a configuration) under which no episode can start is refused now, with
            // the reason, rather than at every reset: one episode is made as a reset makes it.
            episode::Episode::with_options(
                task,
                self.config.clone(),
                self.controller,
                wind.clone(),
                0,
                false,
                &episode::EpisodeOptions::default(),
            )
            .map_err(|e| {
                aosoar_config::ConfigError::new(
                    "start",
                    format!("no episode of task {:?} can start: {e}", task.name),
                )
                .in_file(&task.origin)
            })?;
            self.standbys_found
                .lock()
                .expect("standby cache")
                .push((starts, wind.clone()));
        }
        Ok(())
    }
}

/// A `wind` argument given as a path: `"model"`, or a TOML file with a `wind` (its folder comes
/// first for relative paths).
pub fn wind_from_path(path: &Path) -> Result<WindChoice, EnvError> {
    if path.as_os_str() == "model" {
        return Ok((WindSpec::Model, vec![]));
    }
    let (spec, folder) = WindSpec::from_toml_file(path)?;
    Ok((spec, vec![folder]))
}
