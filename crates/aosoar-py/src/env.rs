//! One env (`EnvCore`, wrapped by Python's `AOSoarEnv`) and the tasks' settings: each `step`
//! crosses the boundary once per decision, the 500 Hz loop runs with the GIL released.

use crate::convert::{context, episode_options, samples_dict, wind_argument};
use crate::errors::value_error;
use aosoar_env::episode::ActionMode;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// One environment's Rust side: a task and the episode being flown (`aosoar_env::Env`).
#[pyclass(module = "aosoar_env._core")]
pub struct EnvCore {
    env: aosoar_env::Env,
}

/// A single env's `info`: the episode's [`aosoar_env::INFO_FIELDS`] (the vector envs' rows hold
/// the same numbers) and why the flight ended (naming the faults begun before).
fn decision_info<'py>(py: Python<'py>, e: &aosoar_env::Episode) -> PyResult<Bound<'py, PyDict>> {
    let values = e.info();
    let info = PyDict::new(py);
    let mut at = 0;
    for (name, width) in aosoar_env::INFO_FIELDS {
        let v = &values[at..at + width];
        match (name, width) {
            ("soared", _) => info.set_item(name, v[0] != 0.0)?,
            (_, 1) => info.set_item(name, v[0])?,
            _ => info.set_item(name, PyArray1::from_slice(py, v))?,
        }
        at += width;
    }
    info.set_item("termination", e.termination())?;
    Ok(info)
}

/// An observation and its `info`, as Python gets them.
type Observed<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>);

fn observed<'py>(py: Python<'py>, e: &aosoar_env::Episode) -> PyResult<Observed<'py>> {
    Ok((
        PyArray1::from_slice(py, &e.observation()),
        decision_info(py, e)?,
    ))
}

#[pymethods]
impl EnvCore {
    #[new]
    #[pyo3(signature = (task, turbulence=true, decision_period_s=None, horizon_s=None, config=None, wind=None))]
    fn new(
        py: Python<'_>,
        task: &str,
        turbulence: bool,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        config: Option<PathBuf>,
        wind: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let ctx = context(config)?;
        let wind = wind_argument(wind)?;
        let env = py
            .detach(|| {
                aosoar_env::Env::new(
                    ctx,
                    task,
                    turbulence,
                    decision_period_s,
                    horizon_s,
                    wind.as_ref(),
                )
            })
            .map_err(value_error)?;
        Ok(Self { env })
    }

    /// Start the episode of `seed`, or without one the next of the stream the last seeded reset
    /// started (the batch's rule for its envs' later episodes); the options change its
    /// conditions (`aosoar_env::EpisodeOptions`). Returns (observation, info).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (seed=None, jet_speed_mps=None, slope_deg=None, start_position_m=None, standby=None, turbulence_seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        jet_speed_mps: Option<&Bound<'py, PyAny>>,
        slope_deg: Option<&Bound<'py, PyAny>>,
        start_position_m: Option<[f64; 3]>,
        standby: Option<(f64, f64)>,
        turbulence_seed: Option<u64>,
    ) -> PyResult<Observed<'py>> {
        let options = episode_options(
            jet_speed_mps,
            slope_deg,
            start_position_m,
            standby,
            turbulence_seed,
        )?;
        let env = &mut self.env;
        py.detach(|| env.reset(seed, &options))
            .map_err(value_error)?;
        observed(py, self.env.episode().map_err(value_error)?)
    }

    /// Fly one decision for the action (a, b), read as `action_mode` says: a setpoint move in
    /// max steps (`"delta"`) or a setpoint relative to the top edge, m (`"absolute"`). Returns
    /// (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (a, b, action_mode="delta"))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        a: f64,
        b: f64,
        action_mode: &str,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let mode: ActionMode = action_mode.parse().map_err(value_error)?;
        let env = &mut self.env;
        let d = py.detach(|| env.step(a, b, mode)).map_err(value_error)?;
        let (obs, info) = observed(py, self.env.episode().map_err(value_error)?)?;
        Ok((obs, d.reward, d.terminated, d.truncated, info))
    }

    /// The ticks recorded during the last step (see `trace_every`), as numpy columns.
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        samples_dict(py, self.env.trace())
    }

    /// Record every n-th 500 Hz tick of the episode (counted from its start) and its last one
    /// for `trace()` (0: record nothing).
    #[getter]
    fn get_trace_every(&self) -> usize {
        self.env.trace_every()
    }
    #[setter]
    fn set_trace_every(&mut self, every: usize) {
        self.env.set_trace_every(every);
    }

    /// The true state now (position, attitude, ... as in `trace()`, one row), for rendering.
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.env.episode().map_err(value_error)?;
        samples_dict(py, &[e.flight().sample()])
    }

    /// The search region now: ((x_min, x_max), (z_min, z_max)), tunnel frame, m.
    fn region(&self) -> PyResult<((f64, f64), (f64, f64))> {
        Ok(self.env.episode().map_err(value_error)?.region())
    }

    /// The top edge now, (x, z).
    fn top_edge(&self) -> PyResult<(f64, f64)> {
        self.env.top_edge().map_err(value_error)
    }

    /// The current setpoint, tunnel frame.
    fn setpoint(&self) -> PyResult<[f64; 3]> {
        Ok(self.env.episode().map_err(value_error)?.flight().setpoint())
    }

    /// The env's whole state as bytes (`aosoar_env::state`): the episode (RNGs included) and
    /// the stream of its later episodes' seeds.
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.env.state().to_bytes())
    }

    /// Continue from `state` (`get_state()` of an env of the same task and configuration): the
    /// env then flies on bit for bit as the one it was taken of. Refused (`StateError`), and
    /// nothing changed, for bytes of another task, configuration or version.
    fn set_state(&mut self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let env = &mut self.env;
        py.detach(|| env.set_state(state)).map_err(value_error)
    }

    /// The observation space's (low, high) bounds (`aosoar_env::observation::bounds`).
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let ctx = self.env.context();
        let (lo, hi) =
            aosoar_env::observation::bounds(self.env.task(), &ctx.config, &ctx.controller);
        (lo.to_vec(), hi.to_vec())
    }

    #[getter]
    fn decision_period_s(&self) -> f64 {
        self.env.task().decision_period_s
    }
    #[getter]
    fn horizon_s(&self) -> f64 {
        self.env.task().horizon_s
    }
    #[getter]
    fn max_step_m(&self) -> f64 {
        self.env.task().search_region.max_step_m
    }
    #[getter]
    fn region_from_edge(&self) -> ((f64, f64), (f64, f64)) {
        region_from_edge(self.env.task())
    }
    #[getter]
    fn task_name(&self) -> String {
        self.env.task().name.clone()
    }
    /// The task's cost gains (k1 per %, k2 and k3 s/m, k4 s/rad): the reward is minus this cost.
    #[getter]
    fn cost_gains(&self) -> (f64, f64, f64, f64) {
        cost_gains(self.env.task())
    }
    /// A decision "soared" below this mean throttle, %.
    #[getter]
    fn soared_throttle_pct(&self) -> f64 {
        self.env.task().cost.soared_throttle_pct
    }
}

/// A task's settings without an env (nothing solved, nothing flown): its search region relative
/// to the ramp's top edge, ((x0, x1), (z0, z1)) in m, and its cost gains (k1 per %, k2 and k3
/// s/m, k4 s/rad).
#[pyfunction]
#[allow(clippy::type_complexity)]
#[pyo3(signature = (task, config=None))]
fn task_settings(
    task: &str,
    config: Option<PathBuf>,
) -> PyResult<(((f64, f64), (f64, f64)), (f64, f64, f64, f64))> {
    let t = aosoar_env::Task::load_in(task, config.as_deref()).map_err(value_error)?;
    Ok((region_from_edge(&t), cost_gains(&t)))
}

/// A task's search region relative to the top edge, ((x0, x1), (z0, z1)), m.
fn region_from_edge(t: &aosoar_env::Task) -> ((f64, f64), (f64, f64)) {
    let r = &t.search_region;
    (
        (r.x_from_edge_m[0], r.x_from_edge_m[1]),
        (r.z_above_edge_m[0], r.z_above_edge_m[1]),
    )
}

/// A task's cost gains (k1 per %, k2 and k3 s/m, k4 s/rad).
fn cost_gains(t: &aosoar_env::Task) -> (f64, f64, f64, f64) {
    let g = t.cost_gains();
    (g.k1_per_pct, g.k2_s_per_m, g.k3_s_per_m, g.k4_s_per_rad)
}

/// The built-in task names.
#[pyfunction]
fn task_names() -> Vec<&'static str> {
    aosoar_env::task::BUILT_IN.iter().map(|(n, _)| *n).collect()
}

/// Validate a configuration folder; raises ValueError naming the file, key and allowed range.
#[pyfunction]
fn check_config(config: PathBuf) -> PyResult<()> {
    context(Some(config)).map(|_| ())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_config, m)?)?;
    m.add_function(wrap_pyfunction!(task_names, m)?)?;
    m.add_function(wrap_pyfunction!(task_settings, m)?)?;
    m.add_class::<EnvCore>()
}
