//! The reinforcement-learning task around a flight (`aosoar_flight`): tasks
//! (`configs/tasks/*.toml`), episodes of decisions with their observation, reward and `info`,
//! batches of envs stepped in threads with Gymnasium's and stable-baselines3's autoreset, their
//! saved state, and the context (configuration, wind, caches) they are made in. Knows nothing of
//! Python: the bindings only convert.

pub mod batch;
pub mod context;
pub mod env;
pub mod episode;
pub mod error;
pub mod observation;
pub mod state;
pub mod task;
pub mod wind_argument;

pub use aosoar_flight::{CostGains, CostTerms, Flight, FlightError, Sample, Schedule, Setup};
pub use context::{Context, WindChoice};
pub use env::Env;
pub use episode::{Decision, Episode, EpisodeOptions, INFO_FIELDS, INFO_LEN};
pub use error::EnvError;
pub use observation::{OBSERVATION_FIELDS, OBSERVATION_LEN};
pub use task::Task;
