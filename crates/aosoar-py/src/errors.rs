//! The exceptions Python sees (re-exported by `aosoar_env.errors`): every one a `ValueError`, so
//! code that caught `ValueError` still does. A crate's error becomes the class of what it is
//! about, its message unchanged; a configuration error carries its file, key and allowed values.

use aosoar_config::Allowed;
use aosoar_flight::FlightError;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    aosoar_env.errors,
    AOSoarError,
    PyValueError,
    "Every error AOSoar raises (a ValueError)."
);
create_exception!(
    aosoar_env.errors,
    ConfigError,
    AOSoarError,
    "A configuration value that cannot be used: `.file` (or None), `.key` (dotted), `.allowed` \
     (a (min, max) range, a list of names, or None)."
);
create_exception!(
    aosoar_env.errors,
    FieldError,
    ConfigError,
    "A wind field (a gridded CSV) that cannot be used: `.file` names it."
);
create_exception!(
    aosoar_env.errors,
    SetpointError,
    AOSoarError,
    "A setpoint, start or action the flight refuses (outside the jet, in a solid, not finite)."
);
create_exception!(
    aosoar_env.errors,
    StateError,
    AOSoarError,
    "A call the env's state does not allow (step before reset, after the end), or a saved state \
     that does not restore into this env."
);

/// A crate's error as the Python exception of its kind.
pub trait ToPyError {
    fn to_py_error(self) -> PyErr;
}

/// The exception of `e`'s kind with its message (the bindings' one conversion of errors).
pub fn value_error(e: impl ToPyError) -> PyErr {
    e.to_py_error()
}

/// A configuration error as `class` with its attributes set.
pub fn config_error_as<T: pyo3::PyTypeInfo>(e: &aosoar_config::ConfigError) -> PyErr {
    let err = PyErr::new::<T, _>(e.to_string());
    Python::attach(|py| {
        let v = err.value(py);
        let allowed = match &e.allowed {
            None => py.None(),
            Some(Allowed::Range { min, max, .. }) => (*min, *max)
                .into_pyobject(py)
                .map(|t| t.into_any().unbind())?,
            Some(Allowed::OneOf(names)) => names
                .clone()
                .into_pyobject(py)
                .map(|t| t.into_any().unbind())?,
        };
        v.setattr("file", e.file.clone())?;
        v.setattr("key", e.key.clone())?;
        v.setattr("allowed", allowed)
    })
    .expect("setting an exception's attributes");
    err
}

impl ToPyError for aosoar_config::ConfigError {
    fn to_py_error(self) -> PyErr {
        if self.key == "state" {
            return StateError::new_err(self.to_string());
        }
        config_error_as::<ConfigError>(&self)
    }
}

impl ToPyError for FlightError {
    fn to_py_error(self) -> PyErr {
        match self {
            FlightError::Config(e) => e.to_py_error(),
            FlightError::Setpoint(_) => SetpointError::new_err(self.to_string()),
            FlightError::Autopilot(_) => AOSoarError::new_err(self.to_string()),
            FlightError::Interrupted => {
                pyo3::exceptions::PyKeyboardInterrupt::new_err(self.to_string())
            }
        }
    }
}

/// Errors of arguments and of the solvers: the base class, with their message.
macro_rules! as_aosoar_error {
    ($($t:ty),*) => {$(
        impl ToPyError for $t {
            fn to_py_error(self) -> PyErr {
                AOSoarError::new_err(self.to_string())
            }
        }
    )*};
}
as_aosoar_error!(
    String,
    &str,
    numpy::AsSliceError,
    aosoar_plant::trim::TrimError,
    aosoar_autopilot::allocation::WlsError
);

/// A gridded field's error: `.file` the field, `.key` its line (`"line N"`, or `""`).
impl ToPyError for aosoar_wind::gridded::WindError {
    fn to_py_error(self) -> PyErr {
        let key = self.line.map_or(String::new(), |l| format!("line {l}"));
        let err = PyErr::new::<FieldError, _>(self.to_string());
        Python::attach(|py| {
            let v = err.value(py);
            v.setattr("file", self.file)?;
            v.setattr("key", key)?;
            v.setattr("allowed", py.None())
        })
        .expect("setting an exception's attributes");
        err
    }
}

impl ToPyError for aosoar_env::EnvError {
    fn to_py_error(self) -> PyErr {
        use aosoar_env::EnvError;
        match self {
            EnvError::Config(e) => e.to_py_error(),
            EnvError::Field(e) => e.to_py_error(),
            EnvError::Flight(e) => e.to_py_error(),
            EnvError::State(m) => state_error(m),
            EnvError::Other(m) => AOSoarError::new_err(m),
        }
    }
}

/// The env's call order: a call its state does not allow (`StateError`).
pub fn state_error(message: impl Into<String>) -> PyErr {
    StateError::new_err(message.into())
}

pub fn add_to(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AOSoarError", py.get_type::<AOSoarError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("FieldError", py.get_type::<FieldError>())?;
    m.add("SetpointError", py.get_type::<SetpointError>())?;
    m.add("StateError", py.get_type::<StateError>())?;
    Ok(())
}
