//! A batch of episodes stepped together, in parallel threads, writing into caller-provided
//! arrays: what the native vector env drives. Autoreset follows Gymnasium 1.x's "next step" mode:
//! an episode that ended on one call is reset on the next, whose action it ignores; or, for
//! stable-baselines3, in "same step" mode: reset at once, the final observation kept apart.

use crate::episode::{Episode, EpisodeOptions, INFO_LEN, OBSERVATION_LEN};
use crate::task::Task;
use aosoar_autopilot::ControllerConfig;
use aosoar_flight::flight::FlightError;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::FlightEnd;
use aosoar_wind::WindSource;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Arc;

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
        let slots = (0..num_envs)
            .map(|i| Slot {
                episode: None,
                seeds: EpisodeSeeds::after(i as u64),
                needs_reset: true,
                last_end: None,
            })
            .collect();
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
            slot.episode = Some(e);
            slot.seeds = stream;
            slot.needs_reset = false;
            slot.last_end = None;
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
    pub fn step(&mut self, actions: &[f64], out: StepOut<'_>) -> Result<(), FlightError> {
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
            .map(|s| s.needs_reset.then(|| s.seeds.next_seed()))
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
        let run = |w: EnvStep<'_>| -> Result<(), FlightError> {
            if let Some(seed) = reset_seeds[w.i] {
                let e = maker.episode(seed, &EpisodeOptions::default())?;
                w.obs.copy_from_slice(&e.observation());
                w.fin.copy_from_slice(w.obs);
                w.info.copy_from_slice(&e.info());
                w.slot.episode = Some(e);
                w.slot.needs_reset = false;
                w.slot.last_end = None;
                (*w.reward, *w.term, *w.trunc) = (0.0, false, false);
                return Ok(());
            }
            let e = w
                .slot
                .episode
                .as_mut()
                .ok_or_else(|| FlightError::Setpoint("reset() first".into()))?;
            let d = e.step_action(actions[2 * w.i], actions[2 * w.i + 1], mode)?;
            w.slot.needs_reset = d.terminated || d.truncated;
            w.slot.last_end = d.end;
            w.obs.copy_from_slice(&e.observation());
            w.fin.copy_from_slice(w.obs);
            w.info.copy_from_slice(&e.info());
            if same_step && w.slot.needs_reset {
                let e = maker.episode(w.slot.seeds.next_seed(), &EpisodeOptions::default())?;
                w.obs.copy_from_slice(&e.observation());
                w.slot.episode = Some(e);
                w.slot.needs_reset = false;
            }
            (*w.reward, *w.term, *w.trunc) = (d.reward, d.terminated, d.truncated);
            Ok(())
        };
        map_all(self.pool.as_ref(), work, run).map(|_| ())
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
}
