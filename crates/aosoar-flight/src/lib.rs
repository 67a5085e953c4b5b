//! One flight: the plant and the autopilot wired together at 500 Hz. The autopilot sees only the
//! plant's sensor outputs; its commands go to the plant's actuators. The jet speed and the slope
//! follow schedules; the AOSearch cost terms (paper, eq. 6) are accumulated from what the
//! aircraft itself measures. The same step serves `fly()`, the Gymnasium env and the benchmark.

pub mod batch;
pub mod cost;
pub mod episode;
pub mod flight;
pub mod observation;
pub mod schedule;
pub mod state;
pub mod task;

pub use cost::{CostGains, CostTerms};
pub use episode::{Decision, Episode, EpisodeOptions, INFO_FIELDS, INFO_LEN};
pub use flight::{Flight, FlightError, Sample, Setup};
pub use observation::{OBSERVATION_FIELDS, OBSERVATION_LEN};
pub use schedule::Schedule;
pub use task::Task;
