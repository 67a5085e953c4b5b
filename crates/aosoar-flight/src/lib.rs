//! One flight: the plant and the autopilot wired together at 500 Hz. The autopilot sees only the
//! plant's sensor outputs; its commands go to the plant's actuators. The jet speed and the slope
//! follow schedules; the AOSearch cost terms (paper, eq. 6) are accumulated from what the
//! aircraft itself measures. Faults ([`faults`]) act on the way between plant and autopilot. The same step serves `fly()`, the env crate's episodes and the
//! benchmark.

pub mod cost;
pub mod faults;
pub mod flight;
pub mod schedule;

pub use cost::{CostGains, CostTerms};
pub use flight::{Flight, FlightError, Sample, Setup};
pub use schedule::Schedule;
