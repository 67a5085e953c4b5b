//! A batch of episodes stepped together, in parallel threads, writing into caller-provided
//! arrays: what the native vector env drives. Autoreset follows Gymnasium 1.x's "next step" mode:
//! an episode that ended on one call is reset on the next, whose action it ignores; or, for
//! stable-baselines3, in "same step" mode: reset at once, the final observation kept apart.

use crate::episode::{Episode, EpisodeOptions, EpisodeState, INFO_LEN, OBSERVATION_LEN};
use crate::task::Task;
use aosoar_autopilot::ControllerConfig;
use aosoar_flight::flight::FlightError;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::FlightEnd;
use aosoar_wind::WindSource;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pub use crate::episode::ActionMode;

/// When an ended episode is reset (Gymnasium's `AutoresetMode` names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autoreset {
    /// On the next step, which ignores the env's action and returns reward 0.
    NextStep,
    /// In the step that ended it: `obs` gets the new episode's first observation and
    /// `final_obs` the ended one's last (stable-baselines3's `terminal_observation`).
    SameStep,
}

/// One env's part of a batch step: its slot and its rows of the outputs.
struct EnvStep<'a> {
    i: usize,
    slot: &'a mut Slot,
    obs: &'a mut [f32],
    fin: &'a mut [f32],
    reward: &'a mut f64,
    term: &'a mut bool,
    trunc: &'a mut bool,
    info: &'a mut [f64],
}

/// The seeds of an env's later episodes, drawn from the seed it was last reset with. The one
/// rule a single env (`reset()` without a seed) and every env of a batch (autoreset, or a reset
/// without a seed) follow, so that env i of a batch seeded s flies the episodes of a single env
/// seeded s + i, the later ones included.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct EpisodeSeeds(Xoshiro256PlusPlus);

impl EpisodeSeeds {
    /// The stream after a reset with `seed`.
    pub fn after(seed: u64) -> Self {
        Self(Xoshiro256PlusPlus::seed_from_u64(
            seed ^ 0xA5A5_5A5A_F00D_CAFE,
        ))
    }

    /// The next episode's seed.
    pub fn next_seed(&mut self) -> u64 {
        self.0.next_u64()
    }
}

struct Slot {
    /// Boxed: each env's hot state in its own allocation, so that two threads stepping
    /// neighbouring envs never write the same cache line.
    episode: Option<Box<Episode>>,
    /// Draws the seeds of this env's later episodes.
    seeds: EpisodeSeeds,
    needs_reset: bool,
    /// Why the flight of the last step ended (None if it did not, or the step reset it).
    last_end: Option<FlightEnd>,
    /// That end as `info["termination"]` words it, naming the faults begun before it.
    last_termination: Option<String>,
    /// The message of the error that ended this env's episode on the last step.
    last_error: Option<String>,
    /// Where this env was when the step under way began: what an interrupted step rolls back to.
    saved: Option<Saved>,
    /// A test's stand-in for a controller or plant error on this env's next step.
    fail_next: Option<String>,
}

/// A slot as a step found it.
struct Saved {
    episode: Option<EpisodeState>,
    /// The episode an autoreset in this step replaced (put back as it was).
    replaced: Option<Box<Episode>>,
    seeds: EpisodeSeeds,
    needs_reset: bool,
    last_end: Option<FlightEnd>,
    last_termination: Option<String>,
    last_error: Option<String>,
}

impl Slot {
    fn new(i: usize) -> Self {
        Self {
            episode: None,
            seeds: EpisodeSeeds::after(i as u64),
            needs_reset: true,
            last_end: None,
            last_termination: None,
            last_error: None,
            saved: None,
            fail_next: None,
        }
    }

    fn save(&mut self) {
        self.saved = Some(Saved {
            episode: self.episode.as_ref().map(|e| e.snapshot()),
            replaced: None,
            seeds: self.seeds.clone(),
            needs_reset: self.needs_reset,
            last_end: self.last_end,
            last_termination: self.last_termination.clone(),
            last_error: self.last_error.clone(),
        });
    }

    /// This env's episode back to where the step began ([`Slot::save`]): the one an autoreset
    /// replaced, put back, and its state restored.
    fn restore_episode(&mut self) {
        let Some(saved) = self.saved.as_mut() else {
            return;
        };
        if let Some(old) = saved.replaced.take() {
            self.episode = Some(old);
        }
        if let (Some(e), Some(state)) = (self.episode.as_mut(), &saved.episode) {
            e.restore(state)
                .expect("a batch's own snapshot restores into its own episode");
        }
    }

    /// Back to where the step began ([`Slot::save`]).
    fn roll_back(&mut self) {
        self.restore_episode();
        let Some(s) = self.saved.take() else { return };
        self.seeds = s.seeds;
        self.needs_reset = s.needs_reset;
        self.last_end = s.last_end;
        self.last_termination = s.last_termination;
        self.last_error = s.last_error;
    }

    /// Start a new episode in this slot, keeping the one it replaces for a roll-back.
    fn start(&mut self, e: Box<Episode>) {
        let old = self.episode.replace(e);
        if let Some(saved) = self.saved.as_mut().filter(|s| s.replaced.is_none()) {
            saved.replaced = old;
        }
        self.needs_reset = false;
        self.last_end = None;
        self.last_termination = None;
        self.last_error = None;
    }
}

/// What a new episode of the batch is made from.
struct EpisodeMaker {
    task: Task,
    plant: Arc<PlantConfig>,
    controller: ControllerConfig,
    wind: WindSource,
    turbulence: bool,
}

impl EpisodeMaker {
    fn episode(&self, seed: u64, options: &EpisodeOptions) -> Result<Box<Episode>, FlightError> {
        Episode::with_options(
            &self.task,
            self.plant.clone(),
            self.controller,
            self.wind.clone(),
            seed,
            self.turbulence,
            options,
        )
        .map(Box::new)
    }
}

pub struct Batch {
    maker: EpisodeMaker,
    mode: ActionMode,
    autoreset: Autoreset,
    slots: Vec<Slot>,
    /// Worker threads kept for the batch's life (None: work on the caller's thread).
    pool: Option<rayon::ThreadPool>,
}

/// `f` of every item, in order, on the pool's threads if there is a pool (one item per task, so
/// idle workers steal the rest and a thread the host slows down takes fewer), else here.
fn map_all<T: Send, R: Send>(
    pool: Option<&rayon::ThreadPool>,
    items: Vec<T>,
    f: impl Fn(T) -> Result<R, FlightError> + Sync + Send,
) -> Result<Vec<R>, FlightError> {
    match pool {
        Some(pool) => {
            use rayon::prelude::*;
            pool.install(|| {
                items
                    .into_par_iter()
                    .with_max_len(1)
                    .map(f)
                    .collect::<Vec<_>>()
            })
            .into_iter()
            .collect()
        }
        None => items.into_iter().map(f).collect(),
    }
}

/// Per-env outputs of one batch step.
pub struct StepOut<'a> {
    pub obs: &'a mut [f32],
    pub reward: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    /// Each env's decision `info` (n x [`INFO_LEN`], [`crate::INFO_FIELDS`]): of the decision
    /// flown, also where its episode ended and was reset in the same step; of the new episode
    /// where the step reset it (next-step autoreset).
    pub info: &'a mut [f64],
    /// The last observation of each env (n x [`OBSERVATION_LEN`]): equal to `obs` unless an
    /// episode ended and was reset in the same step.
    pub final_obs: &'a mut [f32],
}

/// Owned outputs for `n` envs, for Rust callers of [`Batch::step`] (Python passes numpy arrays).
#[derive(Debug, Clone, PartialEq)]
pub struct StepBuffers {
    pub obs: Vec<f32>,
    pub reward: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub info: Vec<f64>,
    pub final_obs: Vec<f32>,
}

impl StepBuffers {
    pub fn new(n: usize) -> Self {
        Self {
            obs: vec![0.0; n * OBSERVATION_LEN],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            info: vec![0.0; n * INFO_LEN],
            final_obs: vec![0.0; n * OBSERVATION_LEN],
        }
    }

    pub fn step_out(&mut self) -> StepOut<'_> {
        StepOut {
            obs: &mut self.obs,
            reward: &mut self.reward,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            info: &mut self.info,
            final_obs: &mut self.final_obs,
        }
    }
}

/// One env's part of a step: a reset if its episode ended on the last call, else one decision
/// (and, in same-step mode, the reset of an episode it ends).
fn step_env(
    w: &mut EnvStep<'_>,
    maker: &EpisodeMaker,
    reset_seed: Option<u64>,
    [a, b]: [f64; 2],
    mode: ActionMode,
    same_step: bool,
    stop: &AtomicBool,
) -> Result<(), FlightError> {
    if let Some(message) = w.slot.fail_next.take() {
        return Err(FlightError::Setpoint(message));
    }
    if let Some(seed) = reset_seed {
        let e = maker.episode(seed, &EpisodeOptions::default())?;
        w.obs.copy_from_slice(&e.observation());
        w.fin.copy_from_slice(w.obs);
        w.info.copy_from_slice(&e.info());
        w.slot.start(e);
        (*w.reward, *w.term, *w.trunc) = (0.0, false, false);
        return Ok(());
    }
    let e = w
        .slot
        .episode
        .as_mut()
        .ok_or_else(|| FlightError::Setpoint("reset() first".into()))?;
    let d = e.step_action_until(a, b, mode, stop)?;
    w.slot.needs_reset = d.terminated || d.truncated;
    w.slot.last_end = d.end;
    w.slot.last_termination = e.termination();
    w.obs.copy_from_slice(&e.observation());
    w.fin.copy_from_slice(w.obs);
    w.info.copy_from_slice(&e.info());
    (*w.reward, *w.term, *w.trunc) = (d.reward, d.terminated, d.truncated);
    if same_step && w.slot.needs_reset {
        let e = maker.episode(w.slot.seeds.next_seed(), &EpisodeOptions::default())?;
        w.obs.copy_from_slice(&e.observation());
        // The step reports the episode that ended, though the next one has begun.
        let (end, termination) = (w.slot.last_end, w.slot.last_termination.take());
        w.slot.start(e);
        (w.slot.last_end, w.slot.last_termination) = (end, termination);
    }
    Ok(())
}

/// An env's observation (and final observation) and `info` rows as its episode stands (zeros
/// before its first reset).
fn write_rows_as_they_are(e: Option<&Episode>, obs: &mut [f32], fin: &mut [f32], info: &mut [f64]) {
    match e {
        Some(e) => {
            obs.copy_from_slice(&e.observation());
            info.copy_from_slice(&e.info());
        }
        None => {
            obs.fill(0.0);
            info.fill(0.0);
        }
    }
    fin.copy_from_slice(obs);
}

/// End env `w`'s episode because of `message`: back where the step began, truncated with reward
/// 0, its termination `"error"`; reset next, or at once in same-step mode.
fn end_with_error(w: &mut EnvStep<'_>, maker: &EpisodeMaker, message: String, same_step: bool) {
    let slot = &mut *w.slot;
    slot.restore_episode();
    write_rows_as_they_are(slot.episode.as_deref(), w.obs, w.fin, w.info);
    (*w.reward, *w.term, *w.trunc) = (0.0, false, true);
    slot.needs_reset = true;
    slot.last_end = None;
    slot.last_termination = None;
    slot.last_error = Some(message);
    if same_step {
        let next = catch_unwind(AssertUnwindSafe(|| {
            maker.episode(slot.seeds.next_seed(), &EpisodeOptions::default())
        }));
        match next {
            Ok(Ok(e)) => {
                w.obs.copy_from_slice(&e.observation());
                let message = slot.last_error.take();
                slot.start(e);
                slot.last_error = message;
            }
            Ok(Err(e)) => {
                let m = slot.last_error.get_or_insert_default();
                m.push_str(&format!("; and the next episode could not start: {e}"));
            }
            Err(_) => {
                let m = slot.last_error.get_or_insert_default();
                m.push_str("; and the next episode's start panicked");
            }
        }
    }
}

impl Batch {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        task: Task,
        plant: Arc<PlantConfig>,
        controller: ControllerConfig,
        wind: WindSource,
        turbulence: bool,
        mode: ActionMode,
        num_envs: usize,
        threads: usize,
    ) -> Self {
        let slots = (0..num_envs).map(Slot::new).collect();
        Self {
            maker: EpisodeMaker {
                task,
                plant,
                controller,
                wind,
                turbulence,
            },
            mode,
            autoreset: Autoreset::NextStep,
            slots,
            pool: (threads > 1).then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("aosoar-batch-{i}"))
                    .build()
                    .expect("batch thread pool")
            }),
        }
    }

    pub fn set_autoreset(&mut self, autoreset: Autoreset) {
        self.autoreset = autoreset;
    }

    pub fn autoreset(&self) -> Autoreset {
        self.autoreset
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Reset every env: env i starts the episode of seed `seed + i` (as a single env reset with
    /// that seed would), and draws its later episodes' seeds from it. All or nothing: if one
    /// episode cannot start, no env changes.
    pub fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), FlightError> {
        let seeds: Vec<Option<u64>> = (0..self.slots.len() as u64)
            .map(|i| Some(seed.wrapping_add(i)))
            .collect();
        self.reset_envs(&seeds, None, &EpisodeOptions::default(), obs)
    }

    /// Reset every env without a seed: each starts the next episode of its own stream (as a
    /// single env's `reset()` without a seed does). All or nothing, as `reset`.
    pub fn reset_next(&mut self, obs: &mut [f32]) -> Result<(), FlightError> {
        let seeds = vec![None; self.slots.len()];
        self.reset_envs(&seeds, None, &EpisodeOptions::default(), obs)
    }

    /// Reset the envs `mask` selects (all without one): env i starts the episode of `seeds[i]`
    /// and draws its later seeds from it, or with `None` the next episode of its own stream;
    /// `options` change the conditions of the episodes started here (not of later autoresets).
    /// Only the reset envs' rows of `obs` are written. All or nothing: if one episode cannot
    /// start, no env changes.
    pub fn reset_envs(
        &mut self,
        seeds: &[Option<u64>],
        mask: Option<&[bool]>,
        options: &EpisodeOptions,
        obs: &mut [f32],
    ) -> Result<(), FlightError> {
        let n = self.slots.len();
        if seeds.len() != n || mask.is_some_and(|m| m.len() != n) {
            return Err(FlightError::Setpoint(format!(
                "reset: {n} envs, but {} seeds and a mask of {}",
                seeds.len(),
                mask.map_or(n, <[bool]>::len)
            )));
        }
        // (env, its episode's seed, the stream its later seeds come from).
        let picked: Vec<(usize, u64, EpisodeSeeds)> = (0..n)
            .filter(|&i| mask.is_none_or(|m| m[i]))
            .map(|i| match seeds[i] {
                Some(s) => (i, s, EpisodeSeeds::after(s)),
                None => {
                    let mut stream = self.slots[i].seeds.clone();
                    (i, stream.next_seed(), stream)
                }
            })
            .collect();
        let maker = &self.maker;
        let episodes = map_all(
            self.pool.as_ref(),
            picked.iter().map(|p| p.1).collect(),
            |s| maker.episode(s, options),
        )?;
        for ((i, _, stream), e) in picked.into_iter().zip(episodes) {
            obs[i * OBSERVATION_LEN..(i + 1) * OBSERVATION_LEN].copy_from_slice(&e.observation());
            let slot = &mut self.slots[i];
            slot.start(e);
            slot.seeds = stream;
        }
        Ok(())
    }

    /// The observation's (low, high) bounds, the same for every env of the batch.
    pub fn observation_bounds(&self) -> ([f64; OBSERVATION_LEN], [f64; OBSERVATION_LEN]) {
        crate::observation::bounds(&self.maker.task, &self.maker.plant, &self.maker.controller)
    }

    /// Step every env with `actions` (n x 2, in the action mode's units). Envs that ended on the
    /// previous call are reset instead (reward 0, not done), with their next seed. The batch's
    /// worker threads take the envs one at a time (work stealing: a thread the host slows down
    /// takes fewer) and write each env's rows of the outputs directly; an env's result depends on
    /// its own state only, so the assignment does not change it.
    ///
    /// An error (or a panic) in one env's controller, plant or reset ends that env's episode
    /// alone: it is put back where the failed decision began, reported truncated with reward 0,
    /// its termination is `"error"` and [`Batch::errors`] has the message; the others step on,
    /// and it is reset as any ended env is. Only a call the whole batch cannot take (the wrong
    /// number of actions, a non-finite one) is refused, before anything changes.
    pub fn step(&mut self, actions: &[f64], out: StepOut<'_>) -> Result<(), FlightError> {
        self.step_until(actions, out, &AtomicBool::new(false))
    }

    /// [`Batch::step`], stopped soon after `stop` is set (each env looks at it every
    /// [`aosoar_flight::flight::STOP_CHECK_TICKS`] ticks, and before it starts): the step is then
    /// rolled back whole. Every env is back where the step began (episodes, seed streams, what
    /// ended), the outputs' rows hold that state (each env's current observation and `info`,
    /// reward 0, not done), and the call returns [`FlightError::Interrupted`]; so it does when
    /// `stop` is set as the last env finishes. A step done before `stop` is set completes.
    pub fn step_until(
        &mut self,
        actions: &[f64],
        out: StepOut<'_>,
        stop: &AtomicBool,
    ) -> Result<(), FlightError> {
        let n = self.slots.len();
        if actions.len() != 2 * n {
            return Err(FlightError::Setpoint(format!(
                "actions: expected {} values, got {}",
                2 * n,
                actions.len()
            )));
        }
        if let Some(v) = actions.iter().find(|v| !v.is_finite()) {
            return Err(FlightError::Setpoint(format!("action {v} is not finite")));
        }
        let reset_seeds: Vec<Option<u64>> = self
            .slots
            .iter_mut()
            .map(|s| {
                s.save();
                s.needs_reset.then(|| s.seeds.next_seed())
            })
            .collect();
        let (mode, same_step) = (self.mode, self.autoreset == Autoreset::SameStep);
        let maker = &self.maker;
        let StepOut {
            obs,
            reward,
            terminated,
            truncated,
            info,
            final_obs,
        } = out;
        let work: Vec<EnvStep<'_>> = self
            .slots
            .iter_mut()
            .zip(obs.chunks_mut(OBSERVATION_LEN))
            .zip(final_obs.chunks_mut(OBSERVATION_LEN))
            .zip(reward.iter_mut())
            .zip(terminated.iter_mut())
            .zip(truncated.iter_mut())
            .zip(info.chunks_mut(INFO_LEN))
            .enumerate()
            .map(
                |(i, ((((((slot, obs), fin), reward), term), trunc), info))| EnvStep {
                    i,
                    slot,
                    obs,
                    fin,
                    reward,
                    term,
                    trunc,
                    info,
                },
            )
            .collect();
        let run = |mut w: EnvStep<'_>| -> Result<(), FlightError> {
            if stop.load(Ordering::Relaxed) {
                return Err(FlightError::Interrupted);
            }
            let (action, seed) = ([actions[2 * w.i], actions[2 * w.i + 1]], reset_seeds[w.i]);
            let flown = catch_unwind(AssertUnwindSafe(|| {
                step_env(&mut w, maker, seed, action, mode, same_step, stop)
            }));
            match flown {
                Ok(Err(FlightError::Interrupted)) => return Err(FlightError::Interrupted),
                Ok(Ok(())) => {}
                Ok(Err(e)) => end_with_error(&mut w, maker, e.to_string(), same_step),
                Err(panic) => {
                    let what = panic
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "a panic".into());
                    end_with_error(&mut w, maker, format!("panic: {what}"), same_step);
                }
            }
            Ok(())
        };
        // Only an interrupt fails the work (every other error ends its env alone). A stop set
        // as the last env finished rolls the step back too: whoever set it gets what it asked.
        let flown = map_all(self.pool.as_ref(), work, run);
        match flown {
            Ok(_) if !stop.load(Ordering::Relaxed) => {
                for s in &mut self.slots {
                    s.saved = None;
                }
                Ok(())
            }
            _ => {
                for (i, s) in self.slots.iter_mut().enumerate() {
                    s.roll_back();
                    let row = i * OBSERVATION_LEN..(i + 1) * OBSERVATION_LEN;
                    write_rows_as_they_are(
                        s.episode.as_deref(),
                        &mut obs[row.clone()],
                        &mut final_obs[row],
                        &mut info[i * INFO_LEN..(i + 1) * INFO_LEN],
                    );
                    (reward[i], terminated[i], truncated[i]) = (0.0, false, false);
                }
                Err(FlightError::Interrupted)
            }
        }
    }

    /// The 500 Hz ticks the busiest thread flies in one step: the envs it takes (all envs over
    /// the threads, rounded up) times a decision's ticks. What a caller weighs before it watches
    /// for signals during a step.
    pub fn ticks_per_thread(&self) -> u64 {
        let threads = self.pool.as_ref().map_or(1, |p| p.current_num_threads());
        let per_decision = (self.maker.task.decision_period_s / self.maker.plant.dt_s()).round();
        self.slots.len().div_ceil(threads) as u64 * per_decision as u64
    }

    /// Make env `i`'s next step fail with `message`, as a controller or plant error would (for
    /// tests of how a batch handles one).
    #[doc(hidden)]
    pub fn fail_next_step(&mut self, i: usize, message: &str) {
        if let Some(s) = self.slots.get_mut(i) {
            s.fail_next = Some(message.to_string());
        }
    }

    /// Why each env ended on the last step, as `info["termination"]` names it: the flight's end
    /// and the faults begun before it ([`Episode::termination`]), `"error"` where an error ended
    /// it ([`Batch::errors`]), None where it flew on or was reset.
    pub fn terminations(&self) -> Vec<Option<String>> {
        self.slots
            .iter()
            .map(|s| {
                s.last_error
                    .as_ref()
                    .map(|_| "error".to_string())
                    .or_else(|| s.last_termination.clone())
            })
            .collect()
    }

    /// The message of the error that ended each env's episode on the last step (None where
    /// none did).
    pub fn errors(&self) -> Vec<Option<String>> {
        self.slots.iter().map(|s| s.last_error.clone()).collect()
    }

    /// Each env's `info` now (n x [`INFO_LEN`]): after a step that reset an env in the same
    /// step, its new episode's (what a single env's `reset` returns); zeros before any reset.
    pub fn current_info(&self, out: &mut [f64]) {
        for (slot, row) in self.slots.iter().zip(out.chunks_mut(INFO_LEN)) {
            match slot.episode.as_deref() {
                Some(e) => row.copy_from_slice(&e.info()),
                None => row.fill(0.0),
            }
        }
    }

    /// Why each env's flight ended on the last step (None where it flew on, or was reset).
    pub fn last_ends(&self) -> Vec<Option<FlightEnd>> {
        self.slots.iter().map(|s| s.last_end).collect()
    }

    /// Env i's episode (None before the first reset).
    pub fn episode(&self, i: usize) -> Option<&Episode> {
        self.slots.get(i).and_then(|s| s.episode.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn env_i_of_a_batch_seeded_s_is_a_single_episode_seeded_s_plus_i() {
        let plant = Arc::new(PlantConfig::default_config());
        let wind = plant.builtin_wind().unwrap();
        let mut task = Task::load("default").unwrap();
        task.decision_period_s = 1.0;
        let c = ControllerConfig::default_config();
        let n = 3;
        let mut b = Batch::new(
            task.clone(),
            plant.clone(),
            c,
            wind.clone(),
            true,
            ActionMode::Delta,
            n,
            2,
        );
        let mut out = StepBuffers::new(n);
        b.reset(10, &mut out.obs).unwrap();
        let actions = vec![0.5, -0.2, 0.0, 0.0, -0.5, 0.3];
        b.step(&actions, out.step_out()).unwrap();
        let (obs, r) = (&out.obs, &out.reward);
        for i in 0..n {
            let mut e =
                Episode::new(&task, plant.clone(), c, wind.clone(), 10 + i as u64, true).unwrap();
            let sp = e.flight().setpoint();
            let step = task.search_region.max_step_m;
            let d = e
                .step(
                    sp[0] + actions[2 * i] * step,
                    sp[2] + actions[2 * i + 1] * step,
                )
                .unwrap();
            assert_eq!(d.reward, r[i]);
            assert_eq!(
                &e.observation()[..],
                &obs[i * OBSERVATION_LEN..(i + 1) * OBSERVATION_LEN]
            );
            assert_eq!(&e.info()[..], &out.info[i * INFO_LEN..(i + 1) * INFO_LEN]);
        }
    }

    /// Same-step autoreset gives, in one step, what next-step autoreset gives in two: the ended
    /// episode's last observation (as `final_obs`) and the next episode's first one.
    #[test]
    fn same_step_autoreset_is_next_step_autoreset_folded_into_one_step() {
        let plant = Arc::new(PlantConfig::default_config());
        let wind = plant.builtin_wind().unwrap();
        let mut task = Task::load("no_ramp").unwrap();
        task.decision_period_s = 0.5;
        task.horizon_s = 1.0;
        let n = 2;
        let run = |autoreset, steps| {
            let mut b = Batch::new(
                task.clone(),
                plant.clone(),
                ControllerConfig::default_config(),
                wind.clone(),
                true,
                ActionMode::Delta,
                n,
                2,
            );
            b.set_autoreset(autoreset);
            let mut out = StepBuffers::new(n);
            b.reset(3, &mut out.obs).unwrap();
            let mut trace = vec![];
            for _ in 0..steps {
                b.step(&[0.1, 0.0, 0.0, -0.1], out.step_out()).unwrap();
                trace.push(out.clone());
            }
            trace
        };
        let next = run(Autoreset::NextStep, 3);
        let same = run(Autoreset::SameStep, 2);
        // Step 2 truncates (horizon 1 s): same-step returns next-step's step 3 observation.
        assert!(next[1].truncated.iter().all(|&t| t) && same[1].truncated.iter().all(|&t| t));
        assert_eq!(same[1].final_obs, next[1].obs);
        assert_eq!(same[1].obs, next[2].obs);
        assert_eq!(same[1].reward, next[1].reward);
        assert_eq!(same[0].obs, next[0].obs);
        // The info of the decision flown, also in the step that reset it; next-step's reset step
        // has the new episode's (time 0).
        assert_eq!(same[1].info, next[1].info);
        let time = crate::INFO_FIELDS
            .iter()
            .take_while(|f| f.0 != "time")
            .map(|f| f.1)
            .sum::<usize>();
        assert!((0..n).all(|i| next[2].info[i * INFO_LEN + time] == 0.0));
        assert!((0..n).all(|i| next[1].info[i * INFO_LEN + time] > 0.9));
    }

    fn batch_of(task: &Task, n: usize, threads: usize, autoreset: Autoreset) -> Batch {
        let plant = Arc::new(PlantConfig::default_config());
        let wind = plant.builtin_wind().unwrap();
        let mut b = Batch::new(
            task.clone(),
            plant,
            ControllerConfig::default_config(),
            wind,
            true,
            ActionMode::Delta,
            n,
            threads,
        );
        b.set_autoreset(autoreset);
        b
    }

    /// An error in one env ends its episode alone: it is truncated where the failed decision
    /// began, with termination "error" and the message; the others fly as they would have, and
    /// the next step resets it.
    #[test]
    fn an_error_in_one_env_ends_that_env_alone() {
        let mut task = Task::load("default").unwrap();
        task.decision_period_s = 0.5;
        let n = 3;
        let actions = [0.2, -0.1, 0.4, 0.3, -0.3, 0.0];
        let mut clean = batch_of(&task, n, 2, Autoreset::NextStep);
        let mut faulty = batch_of(&task, n, 2, Autoreset::NextStep);
        let (mut a, mut b) = (StepBuffers::new(n), StepBuffers::new(n));
        clean.reset(7, &mut a.obs).unwrap();
        faulty.reset(7, &mut b.obs).unwrap();
        let start = b.obs.clone();
        faulty.fail_next_step(1, "injected controller error");
        clean.step(&actions, a.step_out()).unwrap();
        faulty.step(&actions, b.step_out()).unwrap();
        let row = |v: &[f32], i: usize| v[i * OBSERVATION_LEN..(i + 1) * OBSERVATION_LEN].to_vec();
        for i in [0, 2] {
            assert_eq!(row(&a.obs, i), row(&b.obs, i));
            assert_eq!(a.reward[i], b.reward[i]);
        }
        assert_eq!(
            row(&b.obs, 1),
            row(&start, 1),
            "back where the decision began"
        );
        assert_eq!(
            (b.reward[1], b.terminated[1], b.truncated[1]),
            (0.0, false, true)
        );
        assert_eq!(faulty.terminations()[1].as_deref(), Some("error"));
        assert!(
            faulty.errors()[1]
                .as_ref()
                .unwrap()
                .contains("injected controller error")
        );
        assert_eq!(faulty.errors()[0], None);
        // Next step: env 1 starts its next episode (reward 0, not done); the others fly on.
        clean.step(&actions, a.step_out()).unwrap();
        faulty.step(&actions, b.step_out()).unwrap();
        assert_eq!(
            (b.reward[1], b.terminated[1], b.truncated[1]),
            (0.0, false, false)
        );
        assert_eq!(faulty.terminations(), vec![None, None, None]);
        for i in [0, 2] {
            assert_eq!(row(&a.obs, i), row(&b.obs, i));
        }
    }

    /// In same-step mode the failed env's next episode starts in the same step, its last
    /// observation kept in `final_obs`.
    #[test]
    fn an_error_in_same_step_mode_resets_the_env_at_once() {
        let mut task = Task::load("default").unwrap();
        task.decision_period_s = 0.5;
        let mut b = batch_of(&task, 2, 1, Autoreset::SameStep);
        let mut out = StepBuffers::new(2);
        b.reset(3, &mut out.obs).unwrap();
        let start = out.obs.clone();
        b.fail_next_step(0, "boom");
        b.step(&[0.0; 4], out.step_out()).unwrap();
        assert!(out.truncated[0] && !out.truncated[1]);
        assert_eq!(out.final_obs[..OBSERVATION_LEN], start[..OBSERVATION_LEN]);
        assert_ne!(out.obs[..OBSERVATION_LEN], start[..OBSERVATION_LEN]);
        assert_eq!(b.terminations()[0].as_deref(), Some("error"));
        b.step(&[0.0; 4], out.step_out()).unwrap();
        assert!(
            !out.truncated[0] && out.reward[0] < 0.0,
            "the new episode flies"
        );
    }

    /// A step stopped part of the way through is rolled back whole: the outputs hold the state
    /// it began from, and stepping again gives what an uninterrupted twin gives, bit for bit.
    #[test]
    fn an_interrupted_step_is_rolled_back_whole() {
        let mut task = Task::load("default").unwrap();
        // 150,000 ticks a decision: ~0.2 s of wall time an env, much longer than the stop's
        // delay below.
        task.decision_period_s = 300.0;
        let n = 2;
        let actions = [0.5, 0.2, -0.4, 0.1];
        for threads in [1, 2] {
            let mut twin = batch_of(&task, n, threads, Autoreset::NextStep);
            let mut b = batch_of(&task, n, threads, Autoreset::NextStep);
            let (mut t, mut o) = (StepBuffers::new(n), StepBuffers::new(n));
            twin.reset(21, &mut t.obs).unwrap();
            b.reset(21, &mut o.obs).unwrap();
            let start = o.obs.clone();
            let stop = AtomicBool::new(false);
            let began = std::time::Instant::now();
            let r = std::thread::scope(|s| {
                s.spawn(|| {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    stop.store(true, Ordering::Relaxed);
                });
                b.step_until(&actions, o.step_out(), &stop)
            });
            assert_eq!(r, Err(FlightError::Interrupted));
            assert!(began.elapsed().as_secs_f64() < 0.2, "stopped promptly");
            assert_eq!(o.obs, start);
            assert_eq!(o.final_obs, start);
            assert_eq!(o.reward, vec![0.0; n]);
            twin.step(&actions, t.step_out()).unwrap();
            b.step(&actions, o.step_out()).unwrap();
            assert_eq!(t, o, "{threads} threads");
        }
    }

    #[test]
    fn a_step_asked_to_stop_before_it_starts_changes_nothing() {
        let mut task = Task::load("no_ramp").unwrap();
        task.decision_period_s = 0.5;
        let mut b = batch_of(&task, 2, 2, Autoreset::NextStep);
        let mut out = StepBuffers::new(2);
        b.reset(1, &mut out.obs).unwrap();
        let before: Vec<_> = (0..2).map(|i| b.episode(i).unwrap().snapshot()).collect();
        let r = b.step_until(&[0.1; 4], out.step_out(), &AtomicBool::new(true));
        assert_eq!(r, Err(FlightError::Interrupted));
        for (i, s) in before.iter().enumerate() {
            let now = b.episode(i).unwrap().snapshot();
            assert_eq!(format!("{now:?}"), format!("{s:?}"));
        }
    }

    /// The batch words an ending as the single env does, naming the faults begun before it, in
    /// both autoreset modes (same-step mode has started the next episode by then).
    #[test]
    fn an_ending_after_a_fault_is_named_in_both_autoreset_modes() {
        let text = format!(
            "{}\n[faults]\npick = \"all\"\n[[faults.list]]\nkind = \"motor_failure\"\ntime_s = 2.0\n",
            crate::task::BUILT_IN[0].1
        );
        let task = Task::from_str(&text, "t.toml").unwrap();
        for autoreset in [Autoreset::NextStep, Autoreset::SameStep] {
            let mut b = batch_of(&task, 1, 1, autoreset);
            let mut out = StepBuffers::new(1);
            b.reset(1, &mut out.obs).unwrap();
            let mut ended = None;
            for _ in 0..40 {
                b.step(&[0.0, 0.0], out.step_out()).unwrap();
                if out.terminated[0] {
                    ended = b.terminations()[0].clone();
                    break;
                }
            }
            let ended = ended.expect("the motor failure ends the flight");
            assert!(
                ended.ends_with("(after motor_failure at 2.0 s)"),
                "{autoreset:?}: {ended}"
            );
            assert_eq!(
                b.last_ends()[0].map(|e| e.reason()).as_deref(),
                ended.split(" (").next()
            );
        }
    }
}
