//! `aosoar_env._core`: conversions only. Every function takes numpy arrays or Python scalars,
//! calls into the Rust crates (`aosoar_env` for the envs and their context) with the GIL
//! released, and returns numpy arrays. Errors of the crates become the exceptions of
//! `aosoar_env.errors` (all `ValueError`s) with their message.
//!
//! One module per domain: `physics` (wind, equilibria, trim), `control` (allocation, a flight
//! holding a setpoint), `env` (one env, the tasks), `vector` (the vector env), `wind_fit`,
//! `errors`; `convert` holds the conversions they share, `interrupt` the signal checks of
//! long batch work.

use pyo3::prelude::*;

mod control;
mod convert;
mod env;
mod errors;
mod interrupt;
mod physics;
mod vector;
mod wind_fit;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    physics::register(m)?;
    control::register(m)?;
    env::register(m)?;
    m.add_class::<vector::VecEnvCore>()?;
    m.add_class::<wind_fit::WindComparison>()?;
    errors::add_to(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The numbers of an env's `info`, in order: (name, entries), as the vector envs' rows hold them.
    m.add("INFO_FIELDS", aosoar_env::INFO_FIELDS.to_vec())?;
    // The entries of an observation, in order: (name, unit).
    m.add(
        "OBSERVATION_FIELDS",
        aosoar_env::OBSERVATION_FIELDS.to_vec(),
    )?;
    m.add("OBSERVATION_LEN", aosoar_env::OBSERVATION_LEN)?;
    // The fault kinds' names, in the order of `info["fault_kind"]`.
    m.add("FAULT_KINDS", aosoar_flight::faults::KIND_NAMES.to_vec())?;
    // The files of a configuration folder the crates read.
    m.add("CONFIG_FILES", aosoar_config::CONFIG_FILES.to_vec())?;
    Ok(())
}
