//! Python values to the crates' types and back: the `wind` argument, a reset's options, flight
//! samples as numpy columns, and the checks of array arguments' shapes.

use crate::errors::{self, value_error};
use aosoar_env::WindChoice;
use aosoar_env::wind_argument::{ArgValue, wind_choice};
use numpy::ndarray::ArrayD;
use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;

/// The context of a `config` argument (None: the built-in configuration).
pub fn context(config: Option<PathBuf>) -> PyResult<Arc<aosoar_env::Context>> {
    aosoar_env::Context::get(config).map_err(value_error)
}

/// A Python value as the `wind` argument reads it (`aosoar_env::wind_argument`).
struct PyArg<'py>(Bound<'py, PyAny>);

impl ArgValue for PyArg<'_> {
    fn as_path(&self) -> Option<PathBuf> {
        self.0.extract().ok()
    }
    fn as_number(&self) -> Option<f64> {
        self.0.extract().ok()
    }
    fn as_text(&self) -> Option<String> {
        self.0.extract().ok()
    }
    fn as_float_array(&self) -> Option<Vec<f64>> {
        let a: PyReadonlyArrayDyn<'_, f64> = self.0.extract().ok()?;
        Some(a.as_array().iter().copied().collect())
    }
    fn as_list(&self) -> Option<Vec<Self>> {
        let list = self.0.cast::<PyList>().ok()?;
        Some(list.iter().map(PyArg).collect())
    }
    fn as_map(&self) -> Option<Vec<(String, Self)>> {
        let d = self.0.cast::<PyDict>().ok()?;
        let key = |k: &Bound<'_, PyAny>| k.str().map_or_else(|_| String::new(), |s| s.to_string());
        Some(d.iter().map(|(k, v)| (key(&k), PyArg(v))).collect())
    }
    fn item(&self, key: &str) -> Option<Self> {
        self.0.get_item(key).ok().map(PyArg)
    }
}

/// A `wind` argument: None (the task's), `"model"`, a path to a TOML file with a `wind`, or a
/// dict of fields (`aosoar_env::wind_argument`).
pub fn wind_argument(wind: Option<&Bound<'_, PyAny>>) -> PyResult<Option<WindChoice>> {
    match wind.filter(|w| !w.is_none()) {
        None => Ok(None),
        Some(w) => wind_choice(&PyArg(w.clone()))
            .map(Some)
            .map_err(value_error),
    }
}

pub fn check_conditions(wind_speed: f64, slope_deg: f64) -> PyResult<()> {
    aosoar_plant::plant::check_conditions(wind_speed, slope_deg).map_err(value_error)
}

/// Broadcast-free element-wise map over same-shaped arrays (Python broadcasts before calling).
pub fn same_shape(
    a: &PyReadonlyArrayDyn<'_, f64>,
    b: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<()> {
    if a.shape() != b.shape() {
        return Err(value_error(format!(
            "arrays must have the same shape, got {:?} and {:?}",
            a.shape(),
            b.shape()
        )));
    }
    Ok(())
}

/// Evaluate `f` at every point (x, y, z) of same-shaped arrays, giving `N` arrays of that shape
/// (in standard layout, whatever the inputs' strides).
pub fn map_points<const N: usize>(
    x: &ArrayD<f64>,
    y: &ArrayD<f64>,
    z: &ArrayD<f64>,
    f: impl Fn([f64; 3]) -> [f64; N],
) -> [ArrayD<f64>; N] {
    let mut values: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(x.len()));
    for ((xi, yi), zi) in x.iter().zip(y.iter()).zip(z.iter()) {
        let p = [*xi, *yi, *zi];
        // A point that is not a point has no value: NaN, not the field's value outside the jet.
        let out = if p.iter().all(|c| c.is_finite()) {
            f(p)
        } else {
            [f64::NAN; N]
        };
        for (column, v) in values.iter_mut().zip(out) {
            column.push(v);
        }
    }
    values.map(|v| ArrayD::from_shape_vec(x.raw_dim(), v).expect("one value per point"))
}

/// Flight samples as a dict of numpy columns (tunnel frame, m, m/s, deg, rad/s, %).
pub fn samples_dict<'py>(
    py: Python<'py>,
    samples: &[aosoar_flight::Sample],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col =
        |f: &dyn Fn(&aosoar_flight::Sample) -> f64| PyArray1::from_iter(py, samples.iter().map(f));
    d.set_item("time", col(&|s| s.time_s))?;
    for (i, name) in ["x", "y", "z"].iter().enumerate() {
        d.set_item(*name, col(&|s| s.position_m[i]))?;
        d.set_item(format!("v{name}"), col(&|s| s.velocity_mps[i]))?;
        d.set_item(format!("setpoint_{name}"), col(&|s| s.setpoint_m[i]))?;
    }
    for (i, name) in ["roll_deg", "pitch_deg", "yaw_deg"].iter().enumerate() {
        d.set_item(*name, col(&|s| s.euler_rad[i].to_degrees()))?;
    }
    for (i, name) in ["p", "q", "r"].iter().enumerate() {
        d.set_item(*name, col(&|s| s.omega_rad_s[i]))?;
    }
    for (i, name) in [
        "elevator_deg",
        "aileron_left_deg",
        "aileron_right_deg",
        "rudder_deg",
    ]
    .iter()
    .enumerate()
    {
        d.set_item(*name, col(&|s| s.surfaces_rad[i].to_degrees()))?;
    }
    d.set_item("throttle_pct", col(&|s| s.throttle_pct))?;
    d.set_item("motor_throttle_pct", col(&|s| s.motor_throttle_pct))?;
    d.set_item("rotor_rpm", col(&|s| s.rotor_rpm))?;
    d.set_item("airspeed", col(&|s| s.airspeed_mps))?;
    d.set_item("jet_speed", col(&|s| s.jet_speed_mps))?;
    d.set_item("slope_deg", col(&|s| s.slope_deg))?;
    Ok(d)
}

/// A condition from Python: a number (constant) or a sequence of (time s, value) knots.
pub fn condition(v: &Bound<'_, PyAny>, key: &str) -> PyResult<aosoar_env::task::Condition> {
    use aosoar_env::task::Condition;
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Condition::Constant(x));
    }
    v.extract::<Vec<[f64; 2]>>()
        .map(Condition::Knots)
        .map_err(|_| {
            errors::config_error_as::<errors::ConfigError>(&aosoar_config::ConfigError::new(
                format!("options.{key}"),
                "must be a number or a list of (time_s, value) knots",
            ))
        })
}

/// A reset's options (already checked for their names by the Python side) as the episode's.
#[allow(clippy::too_many_arguments)]
pub fn episode_options(
    jet_speed_mps: Option<&Bound<'_, PyAny>>,
    slope_deg: Option<&Bound<'_, PyAny>>,
    start_position_m: Option<[f64; 3]>,
    standby: Option<(f64, f64)>,
    turbulence_seed: Option<u64>,
) -> PyResult<aosoar_env::EpisodeOptions> {
    use aosoar_env::task::Start;
    let start = match (start_position_m, standby) {
        (Some(position_m), None) => Some(Start::Position { position_m }),
        (None, Some((standby_throttle_pct, standby_ahead_of_edge_m))) => Some(Start::Standby {
            standby_throttle_pct,
            standby_ahead_of_edge_m,
        }),
        (None, None) => None,
        (Some(_), Some(_)) => {
            return Err(value_error(
                "options: a start position and a standby start exclude each other",
            ));
        }
    };
    Ok(aosoar_env::EpisodeOptions {
        jet_speed_mps: jet_speed_mps
            .map(|v| condition(v, "jet_speed_mps"))
            .transpose()?,
        slope_deg: slope_deg.map(|v| condition(v, "slope_deg")).transpose()?,
        start,
        turbulence_seed,
    })
}

/// The first of `(argument, values given, values expected)` whose sizes differ, as a
/// `ValueError` naming it.
pub fn check_sizes(sizes: &[(&str, usize, usize)]) -> PyResult<()> {
    match sizes.iter().find(|(_, got, want)| got != want) {
        Some((name, got, want)) => Err(value_error(format!(
            "{name}: expected {want} values, got {got}"
        ))),
        None => Ok(()),
    }
}
