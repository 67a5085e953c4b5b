//! What making and flying an env can fail with, each kind kept apart so that the bindings raise
//! the exception of its kind with the crate's message unchanged.

use aosoar_config::ConfigError;
use aosoar_flight::FlightError;
use aosoar_wind::gridded::WindError;
use std::fmt;

#[derive(Debug, Clone)]
pub enum EnvError {
    /// A configuration or task value that cannot be used (file, key, allowed values).
    Config(ConfigError),
    /// A gridded wind field that cannot be used.
    Field(WindError),
    /// The flight refused a setpoint or start, or its autopilot failed.
    Flight(FlightError),
    /// A call the env's state does not allow (step before reset), or a saved state that does not
    /// restore into this env.
    State(String),
    /// Anything else: an argument, a task whose standby cannot be found.
    Other(String),
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvError::Config(e) => e.fmt(f),
            EnvError::Field(e) => e.fmt(f),
            EnvError::Flight(e) => e.fmt(f),
            EnvError::State(m) | EnvError::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for EnvError {}

impl From<ConfigError> for EnvError {
    fn from(e: ConfigError) -> Self {
        EnvError::Config(e)
    }
}

impl From<WindError> for EnvError {
    fn from(e: WindError) -> Self {
        EnvError::Field(e)
    }
}

impl From<FlightError> for EnvError {
    fn from(e: FlightError) -> Self {
        EnvError::Flight(e)
    }
}

impl From<String> for EnvError {
    fn from(m: String) -> Self {
        EnvError::Other(m)
    }
}

impl From<&str> for EnvError {
    fn from(m: &str) -> Self {
        EnvError::Other(m.to_owned())
    }
}
