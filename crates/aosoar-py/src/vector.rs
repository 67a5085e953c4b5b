//! The native vector env (`VecEnvCore`, wrapped by Python's `AOSoarVectorEnv`): all envs
//! stepped in Rust threads with the GIL released, into the caller's preallocated arrays.

use crate::convert::{check_sizes, context, episode_options, wind_argument};
use crate::errors::value_error;
use crate::interrupt::run_interruptibly;
use aosoar_flight::FlightError;
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Steps of fewer ticks a thread than this (20-40 ms of wall time) run without watching for
/// signals: Ctrl-C waits about that long either way, and the watch costs a thread's start
/// (~0.1 ms), most of a step of short decisions.
const WATCHED_TICKS: u64 = 20_000;

/// A batch of environments stepped in Rust threads (GIL released) into preallocated arrays.
#[pyclass(module = "aosoar_env._core")]
pub struct VecEnvCore {
    batch: aosoar_env::batch::Batch,
}

#[pymethods]
impl VecEnvCore {
    #[new]
    #[pyo3(signature = (task, num_envs, action_mode="delta", turbulence=true, decision_period_s=None, horizon_s=None, threads=None, config=None, autoreset="next_step", wind=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        task: &str,
        num_envs: usize,
        action_mode: &str,
        turbulence: bool,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        threads: Option<usize>,
        config: Option<PathBuf>,
        autoreset: &str,
        wind: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        use aosoar_env::batch::Autoreset;
        let autoreset = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            other => {
                return Err(value_error(format!(
                    "autoreset: {other:?} is not 'next_step' or 'same_step'"
                )));
            }
        };
        if num_envs == 0 {
            return Err(value_error("num_envs: must be at least 1"));
        }
        let ctx = context(config)?;
        let wind = wind_argument(wind)?;
        let (task, wind) = py
            .detach(|| ctx.make_task(task, decision_period_s, horizon_s, wind.as_ref()))
            .map_err(value_error)?;
        let threads =
            threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let mode: aosoar_env::batch::ActionMode = action_mode.parse().map_err(value_error)?;
        let mut batch = aosoar_env::batch::Batch::new(
            task,
            ctx.config.clone(),
            ctx.controller,
            wind,
            turbulence,
            mode,
            num_envs,
            threads,
        );
        batch.set_autoreset(autoreset);
        Ok(Self { batch })
    }

    /// Reset the envs `mask` selects (all without one) into their rows of `obs` (n x
    /// OBSERVATION_LEN, float32): env i with `seeds[i]`, or where that is None the next seed of
    /// its own stream; the options change the conditions of the episodes started here.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (seeds, obs, mask=None, jet_speed_mps=None, slope_deg=None, start_position_m=None, standby=None, turbulence_seed=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: Vec<Option<u64>>,
        mut obs: numpy::PyReadwriteArray2<'_, f32>,
        mask: Option<Vec<bool>>,
        jet_speed_mps: Option<&Bound<'_, PyAny>>,
        slope_deg: Option<&Bound<'_, PyAny>>,
        start_position_m: Option<[f64; 3]>,
        standby: Option<(f64, f64)>,
        turbulence_seed: Option<u64>,
    ) -> PyResult<()> {
        let options = episode_options(
            jet_speed_mps,
            slope_deg,
            start_position_m,
            standby,
            turbulence_seed,
        )?;
        let obs = obs.as_slice_mut().map_err(value_error)?;
        let n = self.batch.len();
        check_sizes(&[
            ("obs", obs.len(), n * aosoar_env::episode::OBSERVATION_LEN),
            ("seeds", seeds.len(), n),
            ("mask", mask.as_ref().map_or(n, Vec::len), n),
        ])?;
        let batch = &mut self.batch;
        py.detach(|| batch.reset_envs(&seeds, mask.as_deref(), &options, obs))
            .map_err(value_error)
    }

    /// The observation space's (low, high) bounds, the same for every env.
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = self.batch.observation_bounds();
        (lo.to_vec(), hi.to_vec())
    }

    /// Step all envs with `actions` (n x 2, float64) into the output arrays. In a step of 20,000
    /// ticks a thread or more, signals are looked for every 50 ms: when a handler raises
    /// (Ctrl-C), the step is rolled back whole (every env as before the call, the outputs
    /// holding that state) and the exception propagates. An
    /// error in one env ends that env alone (`terminations()`, `errors()`).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut obs: numpy::PyReadwriteArray2<'_, f32>,
        mut reward: numpy::PyReadwriteArray1<'_, f64>,
        mut terminated: numpy::PyReadwriteArray1<'_, bool>,
        mut truncated: numpy::PyReadwriteArray1<'_, bool>,
        mut info: numpy::PyReadwriteArray2<'_, f64>,
        mut final_obs: numpy::PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        let actions = actions.as_slice().map_err(value_error)?.to_vec();
        let out = aosoar_env::batch::StepOut {
            obs: obs.as_slice_mut().map_err(value_error)?,
            reward: reward.as_slice_mut().map_err(value_error)?,
            terminated: terminated.as_slice_mut().map_err(value_error)?,
            truncated: truncated.as_slice_mut().map_err(value_error)?,
            info: info.as_slice_mut().map_err(value_error)?,
            final_obs: final_obs.as_slice_mut().map_err(value_error)?,
        };
        let n = self.batch.len();
        let obs_len = n * aosoar_env::episode::OBSERVATION_LEN;
        check_sizes(&[
            ("obs", out.obs.len(), obs_len),
            ("final_obs", out.final_obs.len(), obs_len),
            ("reward", out.reward.len(), n),
            ("terminated", out.terminated.len(), n),
            ("truncated", out.truncated.len(), n),
            ("info", out.info.len(), n * aosoar_env::INFO_LEN),
        ])?;
        let batch = &mut self.batch;
        if batch.ticks_per_thread() < WATCHED_TICKS {
            return py.detach(|| batch.step(&actions, out)).map_err(value_error);
        }
        let (r, raised) = run_interruptibly(py, |stop| batch.step_until(&actions, out, stop));
        match (r, raised) {
            // Rolled back (the batch sees the stop flag set with the signal, also as it finishes):
            // every env as before the call, the outputs holding that state.
            (Err(FlightError::Interrupted), Some(signal)) => Err(signal),
            // The signal came in the instant between the batch's last look and its return: the
            // step completed, and the exception still propagates.
            (r, Some(signal)) => r.map_err(value_error).and(Err(signal)),
            (r, None) => r.map_err(value_error),
        }
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    /// Each env's `info` values now into `out` (n x INFO_LEN, float64): after a same-step
    /// autoreset, the new episodes' (what a single env's `reset` returns).
    fn current_info(&self, mut out: numpy::PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        let out = out.as_slice_mut().map_err(value_error)?;
        check_sizes(&[("out", out.len(), self.batch.len() * aosoar_env::INFO_LEN)])?;
        self.batch.current_info(out);
        Ok(())
    }

    /// Why each env's flight ended on the last step: `info["termination"]` of a single env,
    /// `"error"` where an error ended it (None where it flew on or was reset).
    fn terminations(&self) -> Vec<Option<String>> {
        self.batch.terminations()
    }

    /// The message of the error that ended each env's episode on the last step (None where none
    /// did).
    fn errors(&self) -> Vec<Option<String>> {
        self.batch.errors()
    }

    /// Make env `i`'s next step fail with `message`, as a controller or plant error would: for
    /// tests of the per-env error handling.
    fn _fail_next_step(&mut self, i: usize, message: &str) -> PyResult<()> {
        if i >= self.batch.len() {
            return Err(value_error(format!(
                "env {i}: the batch has {}",
                self.batch.len()
            )));
        }
        self.batch.fail_next_step(i, message);
        Ok(())
    }
}
