//! The controller on its own: WLS control allocation, and a closed-loop flight holding one
//! setpoint (`fly`).

use crate::convert::{check_conditions, context, samples_dict, wind_argument};
use crate::errors::value_error;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// WLS control allocation (Haerkegard's active set): minimise
/// ||Wu (u - u_pref)||^2 + gamma ||Wv (G u - v)||^2 subject to u_min <= u <= u_max.
#[pyfunction]
#[pyo3(signature = (g, v, u_min, u_max, wv=None, wu=None, u_pref=None, gamma=1e6, u_init=None, max_iter=100))]
#[allow(clippy::too_many_arguments)]
fn wls_alloc<'py>(
    py: Python<'py>,
    g: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    u_min: PyReadonlyArray1<'py, f64>,
    u_max: PyReadonlyArray1<'py, f64>,
    wv: Option<PyReadonlyArray1<'py, f64>>,
    wu: Option<PyReadonlyArray1<'py, f64>>,
    u_pref: Option<PyReadonlyArray1<'py, f64>>,
    gamma: f64,
    u_init: Option<PyReadonlyArray1<'py, f64>>,
    max_iter: usize,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    use aosoar_autopilot::allocation::{Saturation, WlsProblem, WlsSettings};
    let shape = g.shape();
    let (n_v, n_u) = (shape[0], shape[1]);
    let g: Vec<f64> = g.as_array().iter().copied().collect(); // row-major whatever the strides
    let vec = |a: &PyReadonlyArray1<'py, f64>| a.as_array().to_vec();
    let ones = |n: usize| vec![1.0; n];
    let (v, u_min, u_max) = (vec(&v), vec(&u_min), vec(&u_max));
    let wv = wv.as_ref().map_or_else(|| ones(n_v), vec);
    let wu = wu.as_ref().map_or_else(|| ones(n_u), vec);
    let u_pref = u_pref.as_ref().map_or_else(|| vec![0.0; n_u], vec);
    let u_init = u_init.as_ref().map(vec);
    let solution = py
        .detach(|| {
            aosoar_autopilot::allocation::wls_alloc(
                &WlsProblem {
                    g: &g,
                    n_v,
                    n_u,
                    v: &v,
                    u_min: &u_min,
                    u_max: &u_max,
                    wv: &wv,
                    wu: &wu,
                    u_pref: &u_pref,
                    u_init: u_init.as_deref(),
                },
                &WlsSettings { gamma, max_iter },
            )
        })
        .map_err(value_error)?;
    let info = PyDict::new(py);
    info.set_item("iterations", solution.iterations)?;
    info.set_item("converged", solution.converged)?;
    info.set_item("cost", solution.cost)?;
    let sat: Vec<&str> = solution
        .saturation()
        .iter()
        .map(|s| match s {
            Saturation::Free => "free",
            Saturation::Lower => "lower",
            Saturation::Upper => "upper",
        })
        .collect();
    info.set_item("saturation", sat)?;
    Ok((PyArray1::from_slice(py, solution.u()), info))
}

/// Fly the closed loop (plant + INDI/WLS autopilot) holding `setpoint` for `seconds`; a time
/// series every `every` control ticks.
#[pyfunction]
#[pyo3(signature = (setpoint, seconds, wind_speed, slope_deg, seed=0, turbulence=true, every=1, start=None, config=None, wind=None))]
#[allow(clippy::too_many_arguments)]
fn fly<'py>(
    py: Python<'py>,
    setpoint: [f64; 3],
    seconds: f64,
    wind_speed: f64,
    slope_deg: f64,
    seed: u64,
    turbulence: bool,
    every: usize,
    start: Option<[f64; 3]>,
    config: Option<PathBuf>,
    wind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use aosoar_flight::{CostGains, Flight, Schedule, Setup};
    check_conditions(wind_speed, slope_deg)?;
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 24.0 * 3600.0) {
        return Err(value_error(format!(
            "seconds: {seconds} is outside the allowed range (0, 86400]"
        )));
    }
    if every == 0 {
        return Err(value_error("every: must be at least 1"));
    }
    let ctx = context(config)?;
    let wind = ctx
        .flight_wind(wind_argument(wind)?.as_ref(), slope_deg, setpoint)
        .map_err(value_error)?;
    let setup = Setup {
        plant: ctx.config.clone(),
        controller: ctx.controller,
        wind,
        jet_speed_mps: Schedule::constant(wind_speed),
        slope_deg: Schedule::constant(slope_deg),
        // The cost terms of the log weighed as the default task weighs them.
        cost_gains: CostGains::default(),
        turbulence,
    };
    let mut flight = Flight::new(setup, start.unwrap_or(setpoint), seed).map_err(value_error)?;
    flight.set_setpoint(setpoint).map_err(value_error)?;
    let (samples, end) = py.detach(|| {
        let mut out = Vec::new();
        let mut k = 0usize;
        let end = flight.run(seconds, |f| {
            k += 1;
            if k.is_multiple_of(every) || f.ended().is_some() {
                out.push(f.sample());
            }
        });
        (out, end)
    });
    let end = end.map_err(value_error)?;
    let d = samples_dict(py, &samples)?;
    let t = flight.total().mean();
    let cost = PyDict::new(py);
    cost.set_item("cost", flight.total().cost(flight.cost_gains()))?;
    cost.set_item("throttle_pct", t.throttle_pct)?;
    cost.set_item("motor_throttle_pct", t.motor_throttle_pct)?;
    cost.set_item("abs_xdot", t.abs_xdot_mps)?;
    cost.set_item("abs_zdot", t.abs_zdot_mps)?;
    cost.set_item("abs_pitch_rate", t.abs_pitch_rate_rad_s)?;
    cost.set_item("abs_pitch_increment", t.abs_pitch_increment_rad)?;
    d.set_item("mean_cost_terms", cost)?;
    d.set_item("end", end.map(|e| e.reason()))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(wls_alloc, m)?)?;
    m.add_function(wrap_pyfunction!(fly, m)?)?;
    Ok(())
}
