//! One env: a task and the episode being flown, the stream of its later episodes' seeds (the
//! batch's rule) and, on request, a trace of the ticks of each decision. What a single
//! Gymnasium env holds; [`crate::batch::Batch`] is the vector env's.

use crate::batch::EpisodeSeeds;
use crate::context::{Context, WindChoice};
use crate::episode::{ActionMode, Decision, Episode, EpisodeOptions};
use crate::error::EnvError;
use crate::state::EnvState;
use crate::task::Task;
use aosoar_flight::{FlightError, Sample};
use aosoar_wind::WindSource;
use std::sync::Arc;

pub struct Env {
    ctx: Arc<Context>,
    task: Task,
    /// The mean wind flown (the task's, or the one the env was made with).
    wind: WindSource,
    turbulence: bool,
    episode: Option<Episode>,
    /// The seeds of the episodes after the last seeded reset (the batch's rule).
    seeds: Option<EpisodeSeeds>,
    /// Record every n-th tick of the episode (0: none), for the per-tick flight log.
    trace_every: usize,
    /// Ticks flown in this episode, what `trace_every` counts.
    trace_ticks: u64,
    trace: Vec<Sample>,
}

fn before_reset() -> EnvError {
    EnvError::State("reset() first".into())
}

impl Env {
    /// An env of `task` (a name or path) in `ctx`, with the overrides and the wind given
    /// ([`Context::make_task`]).
    pub fn new(
        ctx: Arc<Context>,
        task: &str,
        turbulence: bool,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        wind: Option<&WindChoice>,
    ) -> Result<Self, EnvError> {
        let (task, wind) = ctx.make_task(task, decision_period_s, horizon_s, wind)?;
        Ok(Self {
            ctx,
            task,
            wind,
            turbulence,
            episode: None,
            seeds: None,
            trace_every: 0,
            trace_ticks: 0,
            trace: Vec::new(),
        })
    }

    pub fn context(&self) -> &Context {
        &self.ctx
    }

    pub fn task(&self) -> &Task {
        &self.task
    }

    fn new_episode(&self, seed: u64, options: &EpisodeOptions) -> Result<Episode, EnvError> {
        Ok(Episode::with_options(
            &self.task,
            self.ctx.config.clone(),
            self.ctx.controller,
            self.wind.clone(),
            seed,
            self.turbulence,
            options,
        )?)
    }

    /// Start the episode of `seed`, or without one the next of the stream the last seeded reset
    /// started; the options change its conditions.
    pub fn reset(&mut self, seed: Option<u64>, options: &EpisodeOptions) -> Result<(), EnvError> {
        let mut seeds = match seed {
            Some(s) => EpisodeSeeds::after(s),
            None => self
                .seeds
                .clone()
                .ok_or_else(|| EnvError::State("reset(): the first reset needs a seed".into()))?,
        };
        let seed = seed.unwrap_or_else(|| seeds.next_seed());
        let episode = self.new_episode(seed, options)?;
        self.episode = Some(episode);
        self.seeds = Some(seeds);
        self.trace_ticks = 0;
        Ok(())
    }

    /// Fly one decision for the action (a, b) read in `mode`, recording the trace if asked to.
    pub fn step(&mut self, a: f64, b: f64, mode: ActionMode) -> Result<Decision, EnvError> {
        let episode = self
            .episode
            .as_mut()
            .ok_or_else(|| EnvError::State("step() before reset(): call reset() first".into()))?;
        let every = self.trace_every as u64;
        let (trace, ticks) = (&mut self.trace, &mut self.trace_ticks);
        trace.clear();
        let mut kept_last = false;
        let d = episode.step_action_traced(a, b, mode, |f| {
            *ticks += 1;
            kept_last = every > 0 && (ticks.is_multiple_of(every) || f.ended().is_some());
            if kept_last {
                trace.push(f.sample());
            }
        })?;
        // The last tick of a flight is kept at its horizon too, not only at a crash.
        if every > 0 && d.truncated && !kept_last {
            trace.push(episode.flight().sample());
        }
        Ok(d)
    }

    /// The episode being flown.
    pub fn episode(&self) -> Result<&Episode, EnvError> {
        self.episode.as_ref().ok_or_else(before_reset)
    }

    /// The ticks recorded during the last step.
    pub fn trace(&self) -> &[Sample] {
        &self.trace
    }

    pub fn trace_every(&self) -> usize {
        self.trace_every
    }

    /// Record every n-th 500 Hz tick of the episode (counted from its start) and its last one
    /// (0: record nothing).
    pub fn set_trace_every(&mut self, every: usize) {
        self.trace_every = every;
    }

    /// The ramp's top edge now, (x, z), m.
    pub fn top_edge(&self) -> Result<(f64, f64), EnvError> {
        let e = self.episode()?;
        Ok(self
            .ctx
            .config
            .tunnel
            .ramp_top_edge(e.flight().plant().slope_deg()))
    }

    /// The env's whole state: the episode (RNGs included) and the stream of its later episodes'
    /// seeds.
    pub fn state(&self) -> EnvState {
        EnvState {
            task: self.task.name.clone(),
            episode: self.episode.as_ref().map(|e| e.snapshot()),
            seeds: self.seeds.clone(),
            trace_ticks: self.trace_ticks,
        }
    }

    /// Continue from `state` (of an env of the same task and configuration): the env then flies
    /// on bit for bit as the one it was taken of. Refused, and nothing changed, for a state of
    /// another task, configuration or version.
    pub fn set_state(&mut self, bytes: &[u8]) -> Result<(), EnvError> {
        let s = EnvState::from_bytes(bytes).map_err(EnvError::State)?;
        if s.task != self.task.name {
            return Err(EnvError::State(format!(
                "state: taken of task {:?}, this env flies {:?}",
                s.task, self.task.name
            )));
        }
        let episode = match &s.episode {
            None => None,
            Some(es) => {
                // The static parts (configuration, geometry, wind) come from this env; the
                // state fills in what changes.
                let mut e = match self.episode.take() {
                    Some(e) => e,
                    None => self.new_episode(0, &EpisodeOptions::default())?,
                };
                if let Err(err) = e.restore(es) {
                    self.episode = Some(e);
                    return Err(match err {
                        FlightError::Config(c) => EnvError::State(c.to_string()),
                        other => EnvError::Flight(other),
                    });
                }
                Some(e)
            }
        };
        self.episode = episode;
        self.seeds = s.seeds;
        self.trace_ticks = s.trace_ticks;
        self.trace.clear();
        Ok(())
    }
}
