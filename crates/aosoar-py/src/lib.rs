//! `aosoar_env._core`: conversions only. Every function takes numpy arrays or Python scalars,
//! calls into the Rust crates with the GIL released, and returns numpy arrays. Errors of the
//! crates (invalid configuration, bad input) become `ValueError`s with their message.

use aosoar_plant::config::{ConfigPaths, PlantConfig};
use aosoar_plant::equilibria::{self, SearchWindow};
use aosoar_plant::trim::{self as trimming, GlidePolar};
use aosoar_wind::spec::FieldData;
use aosoar_wind::{BuiltinWind, FieldSpec, Grid, GriddedWind, PlacementSpec, WindSource, WindSpec};
use numpy::ndarray::ArrayD;
use numpy::{
    IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

/// Configuration, wind source and glide polar for one configuration folder (None = built in).
struct Context {
    config: Arc<PlantConfig>,
    /// The folder's `controller.toml`, else the built-in one.
    controller: aosoar_autopilot::ControllerConfig,
    builtin: WindSource,
    /// The same model as `builtin` (gridded fields fall back to it outside their grids).
    model: Arc<BuiltinWind>,
    polar: GlidePolar,
    gridded: Mutex<HashMap<(PathBuf, u64, u64), WindSource>>,
    /// Tasks' gridded winds, by [`WindSpec::cache_key`].
    winds: Mutex<HashMap<String, WindSource>>,
    /// The tasks' starting conditions whose standbys were found, with the wind they were found in:
    /// the check runs once per process, not at every make.
    standbys_found: Mutex<Vec<(String, WindSource)>>,
    /// The configuration folder, if any: its `tasks/` come before the built-in tasks.
    config_dir: Option<PathBuf>,
}

mod errors;
mod wind_fit;
use errors::{state_error, value_error};

/// A configuration folder as the cache knows it: its path and its files' modification times, so
/// that editing a file gives a fresh context.
type ContextKey = Option<(PathBuf, Vec<Option<std::time::SystemTime>>)>;

fn context_key(config_dir: &Option<PathBuf>) -> ContextKey {
    config_dir.as_ref().map(|dir| {
        let stamps = [
            "aircraft.toml",
            "tunnel.toml",
            "wind.toml",
            "simulation.toml",
            "controller.toml",
        ]
        .iter()
        .map(|f| {
            std::fs::metadata(dir.join(f))
                .and_then(|m| m.modified())
                .ok()
        })
        .collect();
        (dir.clone(), stamps)
    })
}

fn context(config_dir: Option<PathBuf>) -> PyResult<Arc<Context>> {
    static CACHE: OnceLock<Mutex<HashMap<ContextKey, Arc<Context>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    let key = context_key(&config_dir);
    if let Some(c) = cache.lock().expect("context cache").get(&key) {
        return Ok(c.clone());
    }
    let config = match &config_dir {
        None => PlantConfig::load(&ConfigPaths::default()),
        Some(dir) => PlantConfig::load_folder(dir),
    };
    let config = Arc::new(config.map_err(value_error)?);
    let controller = match config_dir.as_ref().map(|d| d.join("controller.toml")) {
        Some(path) if path.exists() => {
            aosoar_autopilot::ControllerConfig::load(&path).map_err(value_error)?
        }
        _ => aosoar_autopilot::ControllerConfig::default_config(),
    };
    aosoar_flight::flight::check_timing(&config, &controller).map_err(value_error)?;
    let model = config.builtin_model().map_err(value_error)?;
    let builtin = WindSource::from_arc(model.clone());
    let polar = GlidePolar::standard(&config);
    let ctx = Arc::new(Context {
        config,
        controller,
        builtin,
        model,
        polar,
        gridded: Mutex::new(HashMap::new()),
        winds: Mutex::new(HashMap::new()),
        standbys_found: Mutex::new(Vec::new()),
        config_dir: config_dir.clone(),
    });
    cache
        .lock()
        .expect("context cache")
        .insert(key, ctx.clone());
    Ok(ctx)
}

impl Context {
    /// The wind of a physics query: the model, or a CSV field at `slope_deg` placed by the
    /// configuration's `[csv_grid]` origin, the model's wind outside its grid.
    fn wind_source(
        &self,
        model: &str,
        csv_jet_speed: Option<f64>,
        slope_deg: f64,
    ) -> PyResult<WindSource> {
        if model == "builtin" {
            return Ok(self.builtin.clone());
        }
        let path = PathBuf::from(model);
        let reference = match csv_jet_speed {
            Some(v) => v,
            None => jet_speed_from_name(&path).ok_or_else(|| {
                value_error(format!(
                    "model: cannot tell the jet speed the CSV {} was computed at; pass csv_jet_speed \
                     (or name the file like '..._8.5.csv')",
                    path.display()
                ))
            })?,
        };
        let key = (path.clone(), reference.to_bits(), slope_deg.to_bits());
        if let Some(w) = self.gridded.lock().expect("gridded cache").get(&key) {
            return Ok(w.clone());
        }
        let grid = Grid::from_csv(&path).map_err(value_error)?;
        let field = GriddedWind::new(
            &grid,
            reference,
            Some(slope_deg),
            aosoar_wind::Placement::Origin {
                x_origin_m: self.config.csv_grid.x_origin_m,
                z_origin_m: self.config.csv_grid.z_origin_m,
            },
            self.config.tunnel.clone(),
            self.config.wind.clone(),
            Some(&self.model),
        )
        .map_err(value_error)?;
        let w = WindSource::new(field);
        self.gridded
            .lock()
            .expect("gridded cache")
            .insert(key, w.clone());
        Ok(w)
    }
}

impl Context {
    /// The wind a task flies: `spec` (with the folders its relative paths are looked up in
    /// first) if given, else the task's own; checked against the task's slopes and search region.
    fn task_wind(
        &self,
        task: &aosoar_flight::Task,
        spec: Option<&(WindSpec, Vec<PathBuf>)>,
    ) -> PyResult<WindSource> {
        let wind = self.load_wind(task, spec)?;
        aosoar_flight::episode::check_wind(
            task,
            &self.config.tunnel,
            &wind,
            "conditions.slope_deg",
        )
        .map_err(|e| value_error(e.in_file(&task.origin)))?;
        Ok(wind)
    }

    /// `spec` (or the task's own wind) loaded, once per spec and file version; not checked.
    fn load_wind(
        &self,
        task: &aosoar_flight::Task,
        spec: Option<&(WindSpec, Vec<PathBuf>)>,
    ) -> PyResult<WindSource> {
        let mut folders = task.wind_folders(self.config_dir.as_deref());
        let spec = match spec {
            Some((s, first)) => {
                folders.splice(0..0, first.iter().cloned());
                s
            }
            None => &task.wind,
        };
        let key = spec.cache_key(&folders);
        if let Some(w) = key
            .as_ref()
            .and_then(|k| self.winds.lock().expect("wind cache").get(k).cloned())
        {
            return Ok(w);
        }
        let w = spec
            .load(
                &folders,
                &task.origin,
                &self.config.tunnel,
                &self.config.wind,
                &self.model,
            )
            .map_err(value_error)?;
        if let Some(k) = key {
            self.winds.lock().expect("wind cache").insert(k, w.clone());
        }
        Ok(w)
    }

    /// The wind of a physics query at `slope_deg`: `wind` if given (as the envs take it), else
    /// `task`'s (a name or path) if given, else `model` (the model or a CSV). Slopes outside a
    /// field's are refused; outside its grid the model's wind stands in.
    fn query_wind(
        &self,
        model: &str,
        csv_jet_speed: Option<f64>,
        slope_deg: f64,
        task: Option<&str>,
        wind: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<WindSource> {
        let spec = wind_argument(wind)?;
        if spec.is_none() && task.is_none() {
            return self.wind_source(model, csv_jet_speed, slope_deg);
        }
        if model != "builtin" {
            return Err(value_error(
                "model: give either model (a CSV) or wind= / task=, not both",
            ));
        }
        let task =
            aosoar_flight::Task::load_in(task.unwrap_or("default"), self.config_dir.as_deref())
                .map_err(value_error)?;
        let w = self.load_wind(&task, spec.as_ref())?;
        aosoar_flight::episode::check_wind_slopes(&w, (slope_deg, slope_deg), "slope_deg")
            .map_err(value_error)?;
        Ok(w)
    }
}

/// A `wind` argument: None (the task's), `"model"`, a path to a TOML file with a `wind` (its
/// folder comes first for relative paths), or a dict `{"fields": [...], "placement": ...}` whose
/// fields have a `"path"` or the arrays `"x"`, `"z"`, `"u"`, `"w"`, and `"slope_deg"`,
/// `"jet_speed_mps"`.
fn wind_argument(wind: Option<&Bound<'_, PyAny>>) -> PyResult<Option<(WindSpec, Vec<PathBuf>)>> {
    use pyo3::types::PyList;
    let Some(w) = wind.filter(|w| !w.is_none()) else {
        return Ok(None);
    };
    let bad = |key: &str, message: String| {
        errors::config_error_as::<errors::ConfigError>(&aosoar_config::ConfigError::new(
            key, message,
        ))
    };
    if let Ok(text) = w.extract::<PathBuf>() {
        if text.as_os_str() == "model" {
            return Ok(Some((WindSpec::Model, vec![])));
        }
        let (spec, folder) = WindSpec::from_toml_file(&text).map_err(value_error)?;
        return Ok(Some((spec, vec![folder])));
    }
    let d = w.cast::<PyDict>().map_err(|_| {
        bad(
            "wind",
            "must be None, \"model\", a path to a TOML file with a `wind`, or a dict with \"fields\"".into(),
        )
    })?;
    for k in d.keys() {
        let k: String = k.extract()?;
        if !["fields", "placement"].contains(&k.as_str()) {
            return Err(bad(
                &format!("wind.{k}"),
                "unknown key; the keys are \"fields\" and \"placement\"".into(),
            ));
        }
    }
    let placement = match d.get_item("placement")? {
        None => PlacementSpec::TopEdge,
        Some(p) if p.extract::<String>().is_ok_and(|s| s == "top_edge") => PlacementSpec::TopEdge,
        Some(p) => {
            let get = |k: &str| -> PyResult<f64> {
                p.get_item(k).and_then(|v| v.extract::<f64>()).map_err(|_| {
                    bad(
                        "wind.placement",
                        "must be \"top_edge\" or {\"x_origin_m\": ..., \"z_origin_m\": ...}".into(),
                    )
                })
            };
            PlacementSpec::Origin {
                x_origin_m: get("x_origin_m")?,
                z_origin_m: get("z_origin_m")?,
            }
        }
    };
    let fields = d
        .get_item("fields")?
        .ok_or_else(|| bad("wind.fields", "missing".into()))?;
    let fields = fields
        .cast::<PyList>()
        .map_err(|_| bad("wind.fields", "must be a list of dicts".into()))?;
    let mut out = vec![];
    for (i, f) in fields.iter().enumerate() {
        let key = format!("wind.fields[{i}]");
        let f = f
            .cast::<PyDict>()
            .map_err(|_| bad(&key, "must be a dict".into()))?;
        let number = |k: &str| -> PyResult<f64> {
            f.get_item(k)?
                .ok_or_else(|| bad(&format!("{key}.{k}"), "missing".into()))?
                .extract::<f64>()
                .map_err(|_| bad(&format!("{key}.{k}"), "must be a number".into()))
        };
        let array = |k: &str| -> PyResult<Vec<f64>> {
            let a = f.get_item(k)?.ok_or_else(|| {
                bad(
                    &format!("{key}.{k}"),
                    "missing (give \"path\" or the arrays x, z, u, w)".into(),
                )
            })?;
            let a: PyReadonlyArrayDyn<'_, f64> = a
                .extract()
                .map_err(|_| bad(&format!("{key}.{k}"), "must be a float64 array".into()))?;
            Ok(a.as_array().iter().copied().collect())
        };
        let allowed = [
            "path",
            "x",
            "z",
            "u",
            "w",
            "slope_deg",
            "jet_speed_mps",
            "name",
        ];
        for k in f.keys() {
            let k: String = k.extract()?;
            if !allowed.contains(&k.as_str()) {
                return Err(bad(
                    &format!("{key}.{k}"),
                    format!("unknown key; the keys are {}", allowed.join(", ")),
                ));
            }
        }
        let data = match f.get_item("path")? {
            Some(p) => FieldData::Path(
                p.extract::<PathBuf>()
                    .map_err(|_| bad(&format!("{key}.path"), "must be a path".into()))?,
            ),
            None => {
                let name = match f.get_item("name")? {
                    Some(n) => n.extract::<String>()?,
                    None => format!("wind.fields[{i}] (arrays)"),
                };
                FieldData::Grid(Arc::new(
                    Grid::from_arrays(
                        &name,
                        &array("x")?,
                        &array("z")?,
                        &array("u")?,
                        &array("w")?,
                    )
                    .map_err(value_error)?,
                ))
            }
        };
        out.push(FieldSpec {
            data,
            slope_deg: number("slope_deg")?,
            jet_speed_mps: number("jet_speed_mps")?,
        });
    }
    Ok(Some((
        WindSpec::Fields {
            fields: out,
            placement,
        },
        vec![],
    )))
}

/// `..._8.5.csv` -> 8.5 (the naming of the shared CFD files).
fn jet_speed_from_name(path: &std::path::Path) -> Option<f64> {
    let stem = path.file_stem()?.to_str()?;
    stem.rsplit('_').next()?.parse::<f64>().ok()
}

fn check_conditions(wind_speed: f64, slope_deg: f64) -> PyResult<()> {
    aosoar_plant::plant::check_conditions(wind_speed, slope_deg).map_err(value_error)
}

/// Broadcast-free element-wise map over same-shaped arrays (Python broadcasts before calling).
fn same_shape(a: &PyReadonlyArrayDyn<'_, f64>, b: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<()> {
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
fn map_points<const N: usize>(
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
    let source = ctx.query_wind(model, csv_jet_speed, slope_deg, task, wind)?;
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
    let source = ctx.query_wind(model, csv_jet_speed, slope_deg, task, wind)?;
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
    let source = ctx.query_wind(model, csv_jet_speed, slope_deg, task, wind)?;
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
    let wind = match wind_argument(wind)? {
        None => ctx.builtin.clone(),
        Some(spec) => {
            let task = aosoar_flight::Task::load("default").map_err(value_error)?;
            let w = ctx.load_wind(&task, Some(&spec))?;
            let slopes = (slope_deg, slope_deg);
            aosoar_flight::episode::check_wind_slopes(&w, slopes, "slope_deg")
                .map_err(value_error)?;
            let point = |_| ((setpoint[0], setpoint[0]), (setpoint[2], setpoint[2]));
            aosoar_flight::episode::check_wind_covers(
                &w,
                slopes,
                point,
                "setpoint",
                "the setpoint",
            )
            .map_err(value_error)?;
            w
        }
    };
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

/// Flight samples as a dict of numpy columns (tunnel frame, m, m/s, deg, rad/s, %).
fn samples_dict<'py>(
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

/// A task by name or path, with the env's overrides applied and validated.
/// A task with the env's overrides, validated, its decision period checked against the plant's
/// tick (`ctx`'s configuration).
fn load_task(
    py: Python<'_>,
    ctx: &Context,
    task: &str,
    decision_period_s: Option<f64>,
    horizon_s: Option<f64>,
    wind: Option<&Bound<'_, PyAny>>,
) -> PyResult<(aosoar_flight::Task, WindSource)> {
    let mut task =
        aosoar_flight::Task::load_in(task, ctx.config_dir.as_deref()).map_err(value_error)?;
    if let Some(d) = decision_period_s {
        task.decision_period_s = d;
    }
    if let Some(h) = horizon_s {
        task.horizon_s = h;
    }
    task.validate().map_err(value_error)?;
    task.check_ticks(ctx.config.dt_s()).map_err(value_error)?;
    // The wind of every slope the task flies, solved now (once per process and configuration,
    // in parallel): resets then never wait for a solve (the reset's budget: well under 10 ms, docs/performance.md).
    let spec = wind_argument(wind)?;
    let wind = py.detach(|| ctx.task_wind(&task, spec.as_ref()))?;
    let (lo, hi) = task.conditions.slope_deg.range();
    py.detach(|| wind.presolve(lo, hi));
    let starts = format!("{:?} {:?}", task.conditions, task.start);
    let found = |w: &WindSource| {
        ctx.standbys_found
            .lock()
            .expect("standby cache")
            .iter()
            .any(|(s, x)| *s == starts && x.ptr_eq(w))
    };
    if !found(&wind) {
        py.detach(|| aosoar_flight::episode::check_standbys(&task, &ctx.config, &wind))
            .map_err(value_error)?;
        ctx.standbys_found
            .lock()
            .expect("standby cache")
            .push((starts, wind.clone()));
    }
    Ok((task, wind))
}

/// A condition from Python: a number (constant) or a sequence of (time s, value) knots.
fn condition(v: &Bound<'_, PyAny>, key: &str) -> PyResult<aosoar_flight::task::Condition> {
    use aosoar_flight::task::Condition;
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
fn episode_options(
    jet_speed_mps: Option<&Bound<'_, PyAny>>,
    slope_deg: Option<&Bound<'_, PyAny>>,
    start_position_m: Option<[f64; 3]>,
    standby: Option<(f64, f64)>,
    turbulence_seed: Option<u64>,
) -> PyResult<aosoar_flight::EpisodeOptions> {
    use aosoar_flight::task::Start;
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
    Ok(aosoar_flight::EpisodeOptions {
        jet_speed_mps: jet_speed_mps
            .map(|v| condition(v, "jet_speed_mps"))
            .transpose()?,
        slope_deg: slope_deg.map(|v| condition(v, "slope_deg")).transpose()?,
        start,
        turbulence_seed,
    })
}

/// One environment's Rust side: a task and the episode being flown. Python's `AOSoarEnv` wraps it;
/// each `step` crosses the boundary once per decision, the 500 Hz loop runs with the GIL released.
#[pyclass(module = "aosoar_env._core")]
struct EnvCore {
    ctx: Arc<Context>,
    task: aosoar_flight::Task,
    /// The mean wind flown (the task's, or the `wind` the env was made with).
    wind: WindSource,
    turbulence: bool,
    episode: Option<aosoar_flight::Episode>,
    /// The seeds of the episodes after the last seeded reset (the batch's rule).
    seeds: Option<aosoar_flight::batch::EpisodeSeeds>,
    /// Record every n-th tick of the episode (0: none), for the per-tick flight log.
    trace_every: usize,
    /// Ticks flown in this episode, what `trace_every` counts.
    trace_ticks: u64,
    trace: Vec<aosoar_flight::Sample>,
}

/// A single env's `info`: the episode's [`aosoar_flight::INFO_FIELDS`] (the vector envs' rows hold
/// the same numbers) and why the flight ended.
fn decision_info<'py>(py: Python<'py>, e: &aosoar_flight::Episode) -> PyResult<Bound<'py, PyDict>> {
    let values = e.info();
    let info = PyDict::new(py);
    let mut at = 0;
    for (name, width) in aosoar_flight::INFO_FIELDS {
        let v = &values[at..at + width];
        match (name, width) {
            ("soared", _) => info.set_item(name, v[0] != 0.0)?,
            (_, 1) => info.set_item(name, v[0])?,
            _ => info.set_item(name, PyArray1::from_slice(py, v))?,
        }
        at += width;
    }
    info.set_item("termination", e.last().end.map(|e| e.reason()))?;
    Ok(info)
}

impl EnvCore {
    /// An episode of this env's task from `seed` with `options`, made with the GIL released.
    fn new_episode(
        &self,
        py: Python<'_>,
        seed: u64,
        options: &aosoar_flight::EpisodeOptions,
    ) -> PyResult<aosoar_flight::Episode> {
        let (task, ctx, turbulence) = (&self.task, &self.ctx, self.turbulence);
        py.detach(|| {
            aosoar_flight::Episode::with_options(
                task,
                ctx.config.clone(),
                ctx.controller,
                self.wind.clone(),
                seed,
                turbulence,
                options,
            )
        })
        .map_err(value_error)
    }
}

#[pymethods]
impl EnvCore {
    #[new]
    #[pyo3(signature = (task, turbulence=true, decision_period_s=None, horizon_s=None, config=None, wind=None))]
    fn new(
        py: Python<'_>,
        task: &str,
        turbulence: bool,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        config: Option<PathBuf>,
        wind: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let ctx = context(config)?;
        let (task, wind) = load_task(py, &ctx, task, decision_period_s, horizon_s, wind)?;
        Ok(Self {
            ctx,
            task,
            wind,
            turbulence,
            episode: None,
            seeds: None,
            trace_every: 0,
            trace_ticks: 0,
            trace: Vec::new(),
        })
    }

    /// Start the episode of `seed`, or without one the next of the stream the last seeded reset
    /// started (the batch's rule for its envs' later episodes); the options change its
    /// conditions (`aosoar_flight::EpisodeOptions`). Returns (observation, info).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (seed=None, jet_speed_mps=None, slope_deg=None, start_position_m=None, standby=None, turbulence_seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        jet_speed_mps: Option<&Bound<'py, PyAny>>,
        slope_deg: Option<&Bound<'py, PyAny>>,
        start_position_m: Option<[f64; 3]>,
        standby: Option<(f64, f64)>,
        turbulence_seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let options = episode_options(
            jet_speed_mps,
            slope_deg,
            start_position_m,
            standby,
            turbulence_seed,
        )?;
        let mut seeds = match seed {
            Some(s) => aosoar_flight::batch::EpisodeSeeds::after(s),
            None => self
                .seeds
                .clone()
                .ok_or_else(|| state_error("reset(): the first reset needs a seed"))?,
        };
        let seed = seed.unwrap_or_else(|| seeds.next_seed());
        let episode = self.new_episode(py, seed, &options)?;
        let obs = PyArray1::from_slice(py, &episode.observation());
        let info = decision_info(py, &episode)?;
        self.episode = Some(episode);
        self.seeds = Some(seeds);
        self.trace_ticks = 0;
        Ok((obs, info))
    }

    /// Fly one decision for the action (a, b): a setpoint move in max steps (delta) or a setpoint
    /// relative to the top edge, m (`absolute`). Returns (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (a, b, absolute=false))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        a: f64,
        b: f64,
        absolute: bool,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let episode = self
            .episode
            .as_mut()
            .ok_or_else(|| state_error("step() before reset(): call reset() first"))?;
        let mode = if absolute {
            aosoar_flight::episode::ActionMode::Absolute
        } else {
            aosoar_flight::episode::ActionMode::Delta
        };
        let every = self.trace_every as u64;
        let (trace, ticks) = (&mut self.trace, &mut self.trace_ticks);
        trace.clear();
        let d = py
            .detach(|| {
                let mut kept_last = false;
                let d = episode.step_action_traced(a, b, mode, |f| {
                    *ticks += 1;
                    kept_last = every > 0 && (ticks.is_multiple_of(every) || f.ended().is_some());
                    if kept_last {
                        trace.push(f.sample());
                    }
                })?;
                // The last tick of a flight is kept at its horizon too, not only at a crash.
                if every > 0 && d.truncated && !kept_last {
                    trace.push(episode.flight().sample());
                }
                Ok::<_, aosoar_flight::flight::FlightError>(d)
            })
            .map_err(value_error)?;
        let obs = PyArray1::from_slice(py, &episode.observation());
        Ok((
            obs,
            d.reward,
            d.terminated,
            d.truncated,
            decision_info(py, episode)?,
        ))
    }

    /// The ticks recorded during the last step (see `trace_every`), as numpy columns.
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        samples_dict(py, &self.trace)
    }

    /// Record every n-th 500 Hz tick of the episode (counted from its start) and its last one
    /// for `trace()` (0: record nothing).
    #[getter]
    fn get_trace_every(&self) -> usize {
        self.trace_every
    }
    #[setter]
    fn set_trace_every(&mut self, every: usize) {
        self.trace_every = every;
    }

    /// The true state now (position, attitude, ... as in `trace()`, one row), for rendering.
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self
            .episode
            .as_ref()
            .ok_or_else(|| state_error("reset() first"))?;
        samples_dict(py, &[e.flight().sample()])
    }

    /// The search region now: ((x_min, x_max), (z_min, z_max)), tunnel frame, m.
    fn region(&self) -> PyResult<((f64, f64), (f64, f64))> {
        self.episode
            .as_ref()
            .map(|e| e.region())
            .ok_or_else(|| state_error("reset() first"))
    }

    /// The top edge now, (x, z).
    fn top_edge(&self) -> PyResult<(f64, f64)> {
        let e = self
            .episode
            .as_ref()
            .ok_or_else(|| state_error("reset() first"))?;
        Ok(self
            .ctx
            .config
            .tunnel
            .ramp_top_edge(e.flight().plant().slope_deg()))
    }

    /// The current setpoint, tunnel frame.
    fn setpoint(&self) -> PyResult<[f64; 3]> {
        self.episode
            .as_ref()
            .map(|e| e.flight().setpoint())
            .ok_or_else(|| state_error("reset() first"))
    }

    /// The env's whole state as bytes (`aosoar_flight::state`): the episode (RNGs included) and
    /// the stream of its later episodes' seeds.
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        let state = aosoar_flight::state::EnvState {
            task: self.task.name.clone(),
            episode: self.episode.as_ref().map(|e| e.snapshot()),
            seeds: self.seeds.clone(),
            trace_ticks: self.trace_ticks,
        };
        pyo3::types::PyBytes::new(py, &state.to_bytes())
    }

    /// Continue from `state` (`get_state()` of an env of the same task and configuration): the
    /// env then flies on bit for bit as the one it was taken of. Refused (`StateError`), and
    /// nothing changed, for bytes of another task, configuration or version.
    fn set_state(&mut self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let s = aosoar_flight::state::EnvState::from_bytes(state).map_err(state_error)?;
        if s.task != self.task.name {
            return Err(state_error(format!(
                "state: taken of task {:?}, this env flies {:?}",
                s.task, self.task.name
            )));
        }
        let episode = match &s.episode {
            None => None,
            Some(es) => {
                // The static parts (configuration, geometry, wind) come from this env; the
                // state fills in what changes.
                let mut e = match self.episode.take() {
                    Some(e) => e,
                    None => self.new_episode(py, 0, &aosoar_flight::EpisodeOptions::default())?,
                };
                let restored = e.restore(es);
                if let Err(err) = restored {
                    self.episode = Some(e);
                    return Err(match err {
                        aosoar_flight::FlightError::Config(c) => state_error(c.to_string()),
                        other => value_error(other),
                    });
                }
                Some(e)
            }
        };
        self.episode = episode;
        self.seeds = s.seeds;
        self.trace_ticks = s.trace_ticks;
        self.trace.clear();
        Ok(())
    }

    /// The observation space's (low, high) bounds (`aosoar_flight::observation::bounds`).
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) =
            aosoar_flight::observation::bounds(&self.task, &self.ctx.config, &self.ctx.controller);
        (lo.to_vec(), hi.to_vec())
    }

    #[getter]
    fn decision_period_s(&self) -> f64 {
        self.task.decision_period_s
    }
    #[getter]
    fn horizon_s(&self) -> f64 {
        self.task.horizon_s
    }
    #[getter]
    fn max_step_m(&self) -> f64 {
        self.task.search_region.max_step_m
    }
    #[getter]
    fn region_from_edge(&self) -> ((f64, f64), (f64, f64)) {
        region_from_edge(&self.task)
    }
    #[getter]
    fn task_name(&self) -> String {
        self.task.name.clone()
    }
    /// The task's cost gains (k1 per %, k2 and k3 s/m, k4 s/rad): the reward is minus this cost.
    #[getter]
    fn cost_gains(&self) -> (f64, f64, f64, f64) {
        cost_gains(&self.task)
    }
    /// A decision "soared" below this mean throttle, %.
    #[getter]
    fn soared_throttle_pct(&self) -> f64 {
        self.task.cost.soared_throttle_pct
    }
}

/// A batch of environments stepped in Rust threads (GIL released) into preallocated arrays.
#[pyclass(module = "aosoar_env._core")]
struct VecEnvCore {
    batch: aosoar_flight::batch::Batch,
}

#[pymethods]
impl VecEnvCore {
    #[new]
    #[pyo3(signature = (task, num_envs, absolute=false, turbulence=true, decision_period_s=None, horizon_s=None, threads=None, config=None, autoreset="next_step", wind=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        task: &str,
        num_envs: usize,
        absolute: bool,
        turbulence: bool,
        decision_period_s: Option<f64>,
        horizon_s: Option<f64>,
        threads: Option<usize>,
        config: Option<PathBuf>,
        autoreset: &str,
        wind: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        use aosoar_flight::batch::Autoreset;
        let autoreset = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            other => {
                return Err(value_error(format!(
                    "autoreset: {other:?} is not 'next_step' or 'same_step'"
                )));
            }
        };
        if num_envs == 0 {
            return Err(value_error("num_envs: must be at least 1"));
        }
        let ctx = context(config)?;
        let (task, wind) = load_task(py, &ctx, task, decision_period_s, horizon_s, wind)?;
        let threads =
            threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let mode = if absolute {
            aosoar_flight::batch::ActionMode::Absolute
        } else {
            aosoar_flight::batch::ActionMode::Delta
        };
        let mut batch = aosoar_flight::batch::Batch::new(
            task,
            ctx.config.clone(),
            ctx.controller,
            wind,
            turbulence,
            mode,
            num_envs,
            threads,
        );
        batch.set_autoreset(autoreset);
        Ok(Self { batch })
    }

    /// Reset the envs `mask` selects (all without one) into their rows of `obs` (n x
    /// OBSERVATION_LEN, float32): env i with `seeds[i]`, or where that is None the next seed of
    /// its own stream; the options change the conditions of the episodes started here.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (seeds, obs, mask=None, jet_speed_mps=None, slope_deg=None, start_position_m=None, standby=None, turbulence_seed=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: Vec<Option<u64>>,
        mut obs: numpy::PyReadwriteArray2<'_, f32>,
        mask: Option<Vec<bool>>,
        jet_speed_mps: Option<&Bound<'_, PyAny>>,
        slope_deg: Option<&Bound<'_, PyAny>>,
        start_position_m: Option<[f64; 3]>,
        standby: Option<(f64, f64)>,
        turbulence_seed: Option<u64>,
    ) -> PyResult<()> {
        let options = episode_options(
            jet_speed_mps,
            slope_deg,
            start_position_m,
            standby,
            turbulence_seed,
        )?;
        let obs = obs.as_slice_mut().map_err(value_error)?;
        let n = self.batch.len();
        check_sizes(&[
            (
                "obs",
                obs.len(),
                n * aosoar_flight::episode::OBSERVATION_LEN,
            ),
            ("seeds", seeds.len(), n),
            ("mask", mask.as_ref().map_or(n, Vec::len), n),
        ])?;
        let batch = &mut self.batch;
        py.detach(|| batch.reset_envs(&seeds, mask.as_deref(), &options, obs))
            .map_err(value_error)
    }

    /// The observation space's (low, high) bounds, the same for every env.
    #[getter]
    fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = self.batch.observation_bounds();
        (lo.to_vec(), hi.to_vec())
    }

    /// Step all envs with `actions` (n x 2, float64) into the output arrays.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut obs: numpy::PyReadwriteArray2<'_, f32>,
        mut reward: numpy::PyReadwriteArray1<'_, f64>,
        mut terminated: numpy::PyReadwriteArray1<'_, bool>,
        mut truncated: numpy::PyReadwriteArray1<'_, bool>,
        mut info: numpy::PyReadwriteArray2<'_, f64>,
        mut final_obs: numpy::PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        let actions = actions.as_slice().map_err(value_error)?.to_vec();
        let out = aosoar_flight::batch::StepOut {
            obs: obs.as_slice_mut().map_err(value_error)?,
            reward: reward.as_slice_mut().map_err(value_error)?,
            terminated: terminated.as_slice_mut().map_err(value_error)?,
            truncated: truncated.as_slice_mut().map_err(value_error)?,
            info: info.as_slice_mut().map_err(value_error)?,
            final_obs: final_obs.as_slice_mut().map_err(value_error)?,
        };
        let n = self.batch.len();
        let obs_len = n * aosoar_flight::episode::OBSERVATION_LEN;
        check_sizes(&[
            ("obs", out.obs.len(), obs_len),
            ("final_obs", out.final_obs.len(), obs_len),
            ("reward", out.reward.len(), n),
            ("terminated", out.terminated.len(), n),
            ("truncated", out.truncated.len(), n),
            ("info", out.info.len(), n * aosoar_flight::INFO_LEN),
        ])?;
        let batch = &mut self.batch;
        py.detach(|| batch.step(&actions, out)).map_err(value_error)
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    /// Each env's `info` values now into `out` (n x INFO_LEN, float64): after a same-step
    /// autoreset, the new episodes' (what a single env's `reset` returns).
    fn current_info(&self, mut out: numpy::PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        let out = out.as_slice_mut().map_err(value_error)?;
        check_sizes(&[("out", out.len(), self.batch.len() * aosoar_flight::INFO_LEN)])?;
        self.batch.current_info(out);
        Ok(())
    }

    /// Why each env's flight ended on the last step: `info["termination"]` of a single env
    /// (None where it flew on or was reset).
    fn terminations(&self) -> Vec<Option<String>> {
        self.batch
            .last_ends()
            .iter()
            .map(|e| e.map(|e| e.reason()))
            .collect()
    }
}

/// The first of `(argument, values given, values expected)` whose sizes differ, as a
/// `ValueError` naming it.
fn check_sizes(sizes: &[(&str, usize, usize)]) -> PyResult<()> {
    match sizes.iter().find(|(_, got, want)| got != want) {
        Some((name, got, want)) => Err(value_error(format!(
            "{name}: expected {want} values, got {got}"
        ))),
        None => Ok(()),
    }
}

/// A task's settings without an env (nothing solved, nothing flown): its search region relative
/// to the ramp's top edge, ((x0, x1), (z0, z1)) in m, and its cost gains (k1 per %, k2 and k3
/// s/m, k4 s/rad).
#[pyfunction]
#[allow(clippy::type_complexity)]
#[pyo3(signature = (task, config=None))]
fn task_settings(
    task: &str,
    config: Option<PathBuf>,
) -> PyResult<(((f64, f64), (f64, f64)), (f64, f64, f64, f64))> {
    let t = aosoar_flight::Task::load_in(task, config.as_deref()).map_err(value_error)?;
    Ok((region_from_edge(&t), cost_gains(&t)))
}

/// A task's search region relative to the top edge, ((x0, x1), (z0, z1)), m.
fn region_from_edge(t: &aosoar_flight::Task) -> ((f64, f64), (f64, f64)) {
    let r = &t.search_region;
    (
        (r.x_from_edge_m[0], r.x_from_edge_m[1]),
        (r.z_above_edge_m[0], r.z_above_edge_m[1]),
    )
}

/// A task's cost gains (k1 per %, k2 and k3 s/m, k4 s/rad).
fn cost_gains(t: &aosoar_flight::Task) -> (f64, f64, f64, f64) {
    let g = t.cost_gains();
    (g.k1_per_pct, g.k2_s_per_m, g.k3_s_per_m, g.k4_s_per_rad)
}

/// The built-in task names.
#[pyfunction]
fn task_names() -> Vec<&'static str> {
    aosoar_flight::task::BUILT_IN
        .iter()
        .map(|(n, _)| *n)
        .collect()
}

/// Validate a configuration folder; raises ValueError naming the file, key and allowed range.
#[pyfunction]
fn check_config(config: PathBuf) -> PyResult<()> {
    context(Some(config)).map(|_| ())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sink_rate, m)?)?;
    m.add_function(wrap_pyfunction!(wind, m)?)?;
    m.add_function(wrap_pyfunction!(turbulence_intensity, m)?)?;
    m.add_function(wrap_pyfunction!(ramp_top_edge, m)?)?;
    m.add_function(wrap_pyfunction!(tunnel_floor_and_nozzle, m)?)?;
    m.add_function(wrap_pyfunction!(excess_updraft, m)?)?;
    m.add_function(wrap_pyfunction!(soaring_equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(trim, m)?)?;
    m.add_function(wrap_pyfunction!(check_config, m)?)?;
    m.add_function(wrap_pyfunction!(wls_alloc, m)?)?;
    m.add_function(wrap_pyfunction!(fly, m)?)?;
    m.add_function(wrap_pyfunction!(task_names, m)?)?;
    m.add_function(wrap_pyfunction!(task_settings, m)?)?;
    errors::add_to(m)?;
    m.add_class::<wind_fit::WindComparison>()?;
    m.add_class::<EnvCore>()?;
    m.add_class::<VecEnvCore>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The numbers of an env's `info`, in order: (name, entries), as the vector envs' rows hold them.
    m.add("INFO_FIELDS", aosoar_flight::INFO_FIELDS.to_vec())?;
    // The entries of an observation, in order: (name, unit).
    m.add(
        "OBSERVATION_FIELDS",
        aosoar_flight::OBSERVATION_FIELDS.to_vec(),
    )?;
    m.add("OBSERVATION_LEN", aosoar_flight::OBSERVATION_LEN)?;
    Ok(())
}
