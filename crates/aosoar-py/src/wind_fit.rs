//! `WindComparison`: the wind model against a gridded field, for `aosoar fit-wind`.

use crate::convert::context;
use crate::errors::value_error;
use aosoar_wind::{CompareBox, Comparison, FitParameter, Grid, Placement, WindParams};
use numpy::{PyArray1, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

#[pyclass(module = "aosoar_env._core", frozen)]
pub struct WindComparison {
    comparison: Comparison,
    name: String,
    geometry: aosoar_config::TunnelGeometry,
    params: WindParams,
}

impl WindComparison {
    /// The configuration's wind parameters with `values` (`section.key` or `key` -> value) set.
    fn params_with(&self, values: &Bound<'_, PyDict>) -> PyResult<WindParams> {
        let mut p = self.params.clone();
        for (k, v) in values.iter() {
            let key: String = k.extract()?;
            let param = FitParameter::from_key(&key).ok_or_else(|| {
                let keys: Vec<&str> = FitParameter::ALL.iter().map(|p| p.key()).collect();
                value_error(format!(
                    "{key}: not a parameter a fit may change; they are {}",
                    keys.join(", ")
                ))
            })?;
            param
                .set(&mut p, v.extract::<f64>()?)
                .map_err(value_error)?;
        }
        Ok(p)
    }
}

#[pymethods]
impl WindComparison {
    #[new]
    #[pyo3(signature = (path, slope_deg, jet_speed_mps, placement=None, x_from_edge_m=None, z_above_edge_m=None, min_speed_ratio=None, config=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        slope_deg: f64,
        jet_speed_mps: f64,
        placement: Option<(f64, f64)>,
        x_from_edge_m: Option<[f64; 2]>,
        z_above_edge_m: Option<[f64; 2]>,
        min_speed_ratio: Option<f64>,
        config: Option<PathBuf>,
    ) -> PyResult<Self> {
        let ctx = context(config)?;
        let d = CompareBox::default();
        let cbox = CompareBox {
            x_from_edge_m: x_from_edge_m.unwrap_or(d.x_from_edge_m),
            z_above_edge_m: z_above_edge_m.unwrap_or(d.z_above_edge_m),
            min_speed_ratio: min_speed_ratio.unwrap_or(d.min_speed_ratio),
        };
        let placement = match placement {
            None => Placement::TopEdge,
            Some((x, z)) => Placement::Origin {
                x_origin_m: x,
                z_origin_m: z,
            },
        };
        let geometry = ctx.config.tunnel.clone();
        let params = ctx.config.wind.clone();
        let comparison = py
            .detach(|| {
                let grid = Grid::from_csv(&path)?;
                Comparison::new(
                    &grid,
                    jet_speed_mps,
                    slope_deg,
                    placement,
                    &geometry,
                    &params,
                    &cbox,
                )
            })
            .map_err(value_error)?;
        Ok(Self {
            comparison,
            name: path.display().to_string(),
            geometry,
            params,
        })
    }

    /// (key, lower, upper) of each parameter a fit may change.
    #[staticmethod]
    fn parameter_keys() -> Vec<(&'static str, f64, f64)> {
        FitParameter::ALL
            .iter()
            .map(|p| (p.key(), p.bounds().0, p.bounds().1))
            .collect()
    }

    /// The text of the configuration's `wind.toml`: the folder's file, else the built-in one.
    #[staticmethod]
    #[pyo3(signature = (config=None))]
    fn wind_toml(config: Option<PathBuf>) -> PyResult<String> {
        if let Some(path) = config.map(|d| d.join("wind.toml")).filter(|p| p.is_file()) {
            return std::fs::read_to_string(&path)
                .map_err(|e| value_error(format!("{}: {e}", path.display())));
        }
        Ok(aosoar_plant::config::builtin_file("wind.toml")
            .expect("built in")
            .to_string())
    }

    /// (key, lower, upper, the configuration's value) of each parameter a fit may change.
    fn parameters(&self) -> Vec<(&'static str, f64, f64, f64)> {
        FitParameter::ALL
            .iter()
            .map(|p| {
                let (lo, hi) = p.bounds();
                (p.key(), lo, hi, p.get(&self.params))
            })
            .collect()
    }

    /// (flow-angle MAE deg, speed MAE as a fraction, points) of the model with `values`.
    fn errors(&self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<(f64, f64, usize)> {
        let params = self.params_with(values)?;
        let e = py
            .detach(|| {
                self.comparison
                    .model_wind(&self.geometry, &params)
                    .map(|m| self.comparison.errors(&m))
            })
            .map_err(value_error)?;
        Ok((e.angle_mae_deg, e.speed_mae, e.points))
    }

    /// The model's (u, w) in m/s at the points, with `values`.
    #[allow(clippy::type_complexity)]
    fn model<'py>(
        &self,
        py: Python<'py>,
        values: &Bound<'py, PyDict>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let params = self.params_with(values)?;
        let m = py
            .detach(|| self.comparison.model_wind(&self.geometry, &params))
            .map_err(value_error)?;
        let u: Vec<f64> = m.iter().map(|v| v[0]).collect();
        let w: Vec<f64> = m.iter().map(|v| v[1]).collect();
        Ok((u.to_pyarray(py), w.to_pyarray(py)))
    }

    /// The points (tunnel frame, m) and the field's (u, w) there, m/s.
    #[allow(clippy::type_complexity)]
    fn points<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let c = &self.comparison;
        let u: Vec<f64> = c.field.iter().map(|v| v[0]).collect();
        let w: Vec<f64> = c.field.iter().map(|v| v[1]).collect();
        (
            c.x.to_pyarray(py),
            c.z.to_pyarray(py),
            u.to_pyarray(py),
            w.to_pyarray(py),
        )
    }

    /// The field's file.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    #[getter]
    fn slope_deg(&self) -> f64 {
        self.comparison.slope_deg
    }

    #[getter]
    fn jet_speed_mps(&self) -> f64 {
        self.comparison.jet_speed_mps
    }
}
