//! The physics queries: the wind and its turbulence at points, the excess updraft and the
//! soaring equilibria, the glide polar, trim and the tunnel's geometry.

use crate::convert::{check_conditions, context, map_points, same_shape, wind_argument};
use crate::errors::value_error;
use aosoar_plant::equilibria::{self, SearchWindow};
use aosoar_plant::trim as trimming;
use numpy::ndarray::ArrayD;
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

#[pyfunction]
#[pyo3(signature = (airspeed, config=None))]
fn sink_rate<'py>(
    py: Python<'py>,
    airspeed: PyReadonlyArrayDyn<'py, f64>,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let ctx = context(config)?;
    let v = airspeed.as_array().to_owned();
    let out = py.detach(|| v.mapv(|s| ctx.polar.sink_rate(s)));
    Ok(out.into_pyarray(py))
}

#[pyfunction]
#[pyo3(signature = (x, y, z, wind_speed, slope_deg, model="builtin", csv_jet_speed=None, config=None, task=None, wind=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn wind<'py>(
    py: Python<'py>,
    x: PyReadonlyArrayDyn<'py, f64>,
    y: PyReadonlyArrayDyn<'py, f64>,
    z: PyReadonlyArrayDyn<'py, f64>,
    wind_speed: f64,
    slope_deg: f64,
    model: &str,
    csv_jet_speed: Option<f64>,
    config: Option<PathBuf>,
    task: Option<&str>,
    wind: Option<&Bound<'py, PyAny>>,
) -> PyResult<(
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
)> {
    check_conditions(wind_speed, slope_deg)?;
    same_shape(&x, &z)?;
    same_shape(&x, &y)?;
    let ctx = context(config)?;
    let source = ctx
        .query_wind(
            model,
            csv_jet_speed,
            slope_deg,
            task,
            wind_argument(wind)?.as_ref(),
        )
        .map_err(value_error)?;
    let (x, y, z) = (
        x.as_array().to_owned(),
        y.as_array().to_owned(),
        z.as_array().to_owned(),
    );
    let [u, v, w] = py.detach(|| {
        let mut s = source.sampler();
        s.set_conditions(wind_speed, slope_deg);
        map_points(&x, &y, &z, |p| s.mean(p).velocity)
    });
    Ok((u.into_pyarray(py), v.into_pyarray(py), w.into_pyarray(py)))
}

#[pyfunction]
#[pyo3(signature = (x, y, z, wind_speed, slope_deg, config=None))]
fn turbulence_intensity<'py>(
    py: Python<'py>,
    x: PyReadonlyArrayDyn<'py, f64>,
    y: PyReadonlyArrayDyn<'py, f64>,
    z: PyReadonlyArrayDyn<'py, f64>,
    wind_speed: f64,
    slope_deg: f64,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    check_conditions(wind_speed, slope_deg)?;
    same_shape(&x, &z)?;
    same_shape(&x, &y)?;
    let ctx = context(config)?;
    let (x, y, z) = (
        x.as_array().to_owned(),
        y.as_array().to_owned(),
        z.as_array().to_owned(),
    );
    let [out] = py.detach(|| {
        let mut s = ctx.builtin.sampler();
        s.set_conditions(wind_speed, slope_deg);
        map_points(&x, &y, &z, |p| [s.turbulence_intensity(p)])
    });
    Ok(out.into_pyarray(py))
}

#[pyfunction]
#[pyo3(signature = (slope_deg, config=None))]
fn ramp_top_edge(slope_deg: f64, config: Option<PathBuf>) -> PyResult<(f64, f64)> {
    check_conditions(0.0, slope_deg)?;
    Ok(context(config)?.config.tunnel.ramp_top_edge(slope_deg))
}

/// The tunnel's floor height (tunnel frame, m) and nozzle height (m) of the simulation's own
/// configuration, for drawing it.
#[pyfunction]
#[pyo3(signature = (config=None))]
fn tunnel_floor_and_nozzle(config: Option<PathBuf>) -> PyResult<(f64, f64, f64)> {
    let g = &context(config)?.config.tunnel;
    Ok((g.floor_z(), g.nozzle_height_m, g.ramp_hinge_x_m))
}

#[pyfunction]
#[pyo3(signature = (x, z, wind_speed, slope_deg, model="builtin", csv_jet_speed=None, config=None, task=None, wind=None))]
#[allow(clippy::too_many_arguments)]
fn excess_updraft<'py>(
    py: Python<'py>,
    x: PyReadonlyArrayDyn<'py, f64>,
    z: PyReadonlyArrayDyn<'py, f64>,
    wind_speed: f64,
    slope_deg: f64,
    model: &str,
    csv_jet_speed: Option<f64>,
    config: Option<PathBuf>,
    task: Option<&str>,
    wind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    check_conditions(wind_speed, slope_deg)?;
    same_shape(&x, &z)?;
    let ctx = context(config)?;
    let source = ctx
        .query_wind(
            model,
            csv_jet_speed,
            slope_deg,
            task,
            wind_argument(wind)?.as_ref(),
        )
        .map_err(value_error)?;
    let (x, z) = (x.as_array().to_owned(), z.as_array().to_owned());
    let y = ArrayD::zeros(x.raw_dim());
    let [out] = py.detach(|| {
        let mut s = source.sampler();
        s.set_conditions(wind_speed, slope_deg);
        map_points(&x, &y, &z, |[px, py, pz]| {
            [equilibria::excess_updraft(&ctx.polar, &s, px, py, pz)]
        })
    });
    Ok(out.into_pyarray(py))
}

#[pyfunction]
#[pyo3(signature = (wind_speed, slope_deg, dx=0.02, model="builtin", csv_jet_speed=None, config=None, task=None, wind=None))]
#[allow(clippy::too_many_arguments)]
fn soaring_equilibria<'py>(
    py: Python<'py>,
    wind_speed: f64,
    slope_deg: f64,
    dx: f64,
    model: &str,
    csv_jet_speed: Option<f64>,
    config: Option<PathBuf>,
    task: Option<&str>,
    wind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    check_conditions(wind_speed, slope_deg)?;
    if !(dx.is_finite() && (0.001..=0.5).contains(&dx)) {
        return Err(value_error(format!(
            "dx: {dx} is outside the allowed range [0.001, 0.5] m"
        )));
    }
    let ctx = context(config)?;
    let source = ctx
        .query_wind(
            model,
            csv_jet_speed,
            slope_deg,
            task,
            wind_argument(wind)?.as_ref(),
        )
        .map_err(value_error)?;
    let points = py.detach(|| {
        let mut s = source.sampler();
        s.set_conditions(wind_speed, slope_deg);
        let window = SearchWindow {
            dx_m: dx,
            ..Default::default()
        };
        equilibria::soaring_equilibria(&ctx.polar, &s, &ctx.config.tunnel, slope_deg, &window)
    });
    let d = PyDict::new(py);
    d.set_item("x", PyArray1::from_iter(py, points.iter().map(|p| p.x_m)))?;
    d.set_item("z", PyArray1::from_iter(py, points.iter().map(|p| p.z_m)))?;
    d.set_item(
        "airspeed",
        PyArray1::from_iter(py, points.iter().map(|p| p.airspeed_mps)),
    )?;
    d.set_item(
        "stable",
        PyArray1::from_iter(py, points.iter().map(|p| p.stable)),
    )?;
    Ok(d)
}

/// Trim of the full model: power-off glide (gamma=None) or a given air-relative flight path.
#[pyfunction]
#[pyo3(signature = (airspeed, gamma_deg=None, config=None))]
fn trim<'py>(
    py: Python<'py>,
    airspeed: f64,
    gamma_deg: Option<f64>,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let ctx = context(config)?;
    let t = match gamma_deg {
        None => trimming::glide(&ctx.config, airspeed),
        Some(g) => trimming::powered(&ctx.config, airspeed, g.to_radians()),
    }
    .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("airspeed", t.airspeed_mps)?;
    d.set_item("alpha_deg", t.alpha_rad.to_degrees())?;
    d.set_item("pitch_deg", t.pitch_rad.to_degrees())?;
    d.set_item("elevator_deg", t.elevator_rad.to_degrees())?;
    d.set_item("throttle_pct", 100.0 * t.throttle)?;
    d.set_item("gamma_deg", t.gamma_rad.to_degrees())?;
    d.set_item("sink_rate", t.sink_rate_mps)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sink_rate, m)?)?;
    m.add_function(wrap_pyfunction!(wind, m)?)?;
    m.add_function(wrap_pyfunction!(turbulence_intensity, m)?)?;
    m.add_function(wrap_pyfunction!(ramp_top_edge, m)?)?;
    m.add_function(wrap_pyfunction!(tunnel_floor_and_nozzle, m)?)?;
    m.add_function(wrap_pyfunction!(excess_updraft, m)?)?;
    m.add_function(wrap_pyfunction!(soaring_equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(trim, m)?)?;
    Ok(())
}
