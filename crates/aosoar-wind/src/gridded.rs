//! Gridded wind fields: a regular x-z grid of (u, w) read from a CSV with header
//! `x,z,v_x,v_z[,v_mag]` (the shared OJF CFD files: `v_x` is the speed in the flow direction,
//! towards -x in the tunnel frame, so `u = -v_x`, `w = v_z`) or given as arrays, placed in the
//! tunnel frame, scaled with the jet speed (`v * U / U_field`, as the reference consumer does),
//! bilinear between nodes; solid cells (all zeros) stay zero. Outside its grid a field falls back
//! to the built-in model at its slope (documented in `docs/wind.md`), never to a silent zero. The
//! turbulence intensity follows the field's own speed: `ti_core` where the speed is the column's
//! peak, up to `ti_mixing` where it is half of it (`4 r (1 - r)`), and `ti_separated` in the slow
//! air below the jet. A [`FieldSet`] holds fields at several slopes, linear between them.

use crate::BuiltinWind;
use crate::field::Field;
use crate::params::WindParams;
use crate::source::WindField;
use aosoar_config::TunnelGeometry;
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// A gridded field that cannot be used: the file, the line where known, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct WindError {
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for WindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.file, l, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for WindError {}

impl WindError {
    pub fn new(file: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            line: None,
            message: message.into(),
        }
    }
}

/// A regular grid of wind in the field's own coordinates (m) at the speed it was made at: node
/// (ix, iz) at `iz * nx + ix`, `u` along +x of the tunnel frame (upstream; the jet has u < 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Where the grid came from (a path, or a name given with arrays), for errors.
    pub name: String,
    pub x0: f64,
    pub z0: f64,
    pub dx: f64,
    pub dz: f64,
    pub nx: usize,
    pub nz: usize,
    /// (u, w) per node, m/s.
    pub velocity: Vec<[f64; 2]>,
}

/// The jet speeds a gridded field may have been made at, m/s: from a field normalised to
/// (about) unit speed to well above any tunnel's.
pub const FIELD_JET_SPEED_RANGE_MPS: (f64, f64) = (0.01, 100.0);

/// The jet speed a CFD field was computed at, from its file's name: `..._8.5.csv` -> 8.5 (the
/// naming of the shared CFD files).
pub fn jet_speed_from_name(path: &Path) -> Option<f64> {
    let stem = path.file_stem()?.to_str()?;
    stem.rsplit('_').next()?.parse::<f64>().ok()
}

impl Grid {
    pub fn from_csv(path: &Path) -> Result<Self, WindError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| WindError::new(&name, format!("cannot read the file: {e}")))?;
        Self::from_csv_str(&text, &name)
    }

    /// As `from_csv`, from the file's text (`name` is used in errors).
    pub fn from_csv_str(text: &str, name: &str) -> Result<Self, WindError> {
        let err = |line: Option<usize>, message: String| WindError {
            file: name.to_string(),
            line,
            message,
        };
        // A byte-order mark (editors on Windows write one) is not part of the first column's name.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text.lines().enumerate();
        let (_, header) = lines
            .next()
            .ok_or_else(|| err(Some(1), "empty file, expected a header x,z,v_x,v_z".into()))?;
        let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
        let find = |n: &str| {
            cols.iter()
                .position(|c| *c == n)
                .ok_or_else(|| err(Some(1), format!("missing column `{n}` in the header")))
        };
        let (cx, cz, cu, cw) = (find("x")?, find("z")?, find("v_x")?, find("v_z")?);
        let mut rows: Vec<[f64; 4]> = vec![];
        let mut line_of_row = vec![];
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != cols.len() {
                return Err(err(
                    Some(i + 1),
                    format!("{} fields, the header has {}", f.len(), cols.len()),
                ));
            }
            let mut v = [0.0; 4];
            for (k, &c) in [cx, cz, cu, cw].iter().enumerate() {
                let s = f[c].trim();
                v[k] = s.parse::<f64>().map_err(|_| {
                    err(
                        Some(i + 1),
                        format!("`{s}` in column `{}` is not a number", cols[c]),
                    )
                })?;
                if !v[k].is_finite() {
                    return Err(err(
                        Some(i + 1),
                        format!("non-finite value `{s}` in column `{}`", cols[c]),
                    ));
                }
            }
            // The flow-direction speed v_x is -u in the tunnel frame.
            rows.push([v[0], v[1], -v[2], v[3]]);
            line_of_row.push(i + 1);
        }
        if rows.is_empty() {
            return Err(err(None, "no data rows".into()));
        }
        // Regular grid: distinct x and z values, equally spaced, every pair present once.
        let axis = |k: usize, label: &str| -> Result<(f64, f64, usize), WindError> {
            let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
            regular_axis(&v).map_err(|e| match e {
                AxisError::TooFew | AxisError::NotAscending => err(
                    None,
                    format!("grid needs at least 2 distinct {label} values"),
                ),
                AxisError::Uneven(x) => err(
                    None,
                    format!("{label} values are not equally spaced (at {label} = {x})"),
                ),
            })
        };
        let (x0, dx, nx) = axis(0, "x")?;
        let (z0, dz, nz) = axis(1, "z")?;
        if nx * nz != rows.len() {
            return Err(err(
                None,
                format!(
                    "not a rectangular grid: {} rows for {nx} x values by {nz} z values",
                    rows.len()
                ),
            ));
        }
        let mut velocity = vec![[f64::NAN; 2]; nx * nz];
        for (r, line) in rows.iter().zip(line_of_row) {
            let ix = ((r[0] - x0) / dx).round() as usize;
            let iz = ((r[1] - z0) / dz).round() as usize;
            let k = iz * nx + ix;
            if !velocity[k][0].is_nan() {
                return Err(err(
                    Some(line),
                    format!("duplicate grid point x = {}, z = {}", r[0], r[1]),
                ));
            }
            velocity[k] = [r[2], r[3]];
        }
        Ok(Self {
            name: name.to_string(),
            x0,
            z0,
            dx,
            dz,
            nx,
            nz,
            velocity,
        })
    }

    /// A grid from its axes (ascending, equally spaced, m) and `u`, `w` (m/s, tunnel-frame
    /// directions) at node (ix, iz) = `iz * x.len() + ix`.
    pub fn from_arrays(
        name: &str,
        x: &[f64],
        z: &[f64],
        u: &[f64],
        w: &[f64],
    ) -> Result<Self, WindError> {
        let err = |m: String| WindError::new(name, m);
        let axis = |v: &[f64], label: &str| -> Result<(f64, f64, usize), WindError> {
            if let Some(b) = v.iter().find(|a| !a.is_finite()) {
                return Err(err(format!("{label}: non-finite value {b}")));
            }
            regular_axis(v).map_err(|e| {
                err(match e {
                    AxisError::TooFew => {
                        format!("{label}: needs at least 2 values, got {}", v.len())
                    }
                    AxisError::NotAscending => format!("{label}: values must ascend"),
                    AxisError::Uneven(a) => {
                        format!("{label}: values are not equally spaced (at {label} = {a})")
                    }
                })
            })
        };
        let (x0, dx, nx) = axis(x, "x")?;
        let (z0, dz, nz) = axis(z, "z")?;
        for (label, a) in [("u", u), ("w", w)] {
            if a.len() != nx * nz {
                return Err(err(format!(
                    "{label}: {} values for a grid of {nz} z by {nx} x values (shape (len(z), len(x)))",
                    a.len()
                )));
            }
            if let Some(k) = a.iter().position(|v| !v.is_finite()) {
                return Err(err(format!(
                    "{label}: non-finite value at x = {}, z = {}",
                    x[k % nx],
                    z[k / nx]
                )));
            }
        }
        Ok(Self {
            name: name.to_string(),
            x0,
            z0,
            dx,
            dz,
            nx,
            nz,
            velocity: u.iter().zip(w).map(|(a, b)| [*a, *b]).collect(),
        })
    }

    fn is_solid(&self, ix: usize, iz: usize) -> bool {
        self.velocity[iz * self.nx + ix] == [0.0, 0.0]
    }

    /// The ramp in the grid's solid (all-zero) cells: per column the top of the solid rising from
    /// the bottom; the ramp is the run of columns falling from the highest such top towards +x
    /// (the nozzle) to where the tops stop falling (the lip); a line fitted through its surface
    /// (half a cell above the last solid node, end columns left out) gives the top edge and the
    /// slope. Returns ((x, z) of the top edge in the grid's coordinates, slope deg), or None.
    pub fn ramp_top_edge(&self) -> Option<((f64, f64), f64)> {
        let h = 0.5 * self.dz;
        let tops: Vec<Option<f64>> = (0..self.nx)
            .map(|ix| {
                if !self.is_solid(ix, 0) {
                    return None;
                }
                let mut iz = 0;
                while iz + 1 < self.nz && self.is_solid(ix, iz + 1) {
                    iz += 1;
                }
                (iz + 1 < self.nz).then_some(self.z0 + iz as f64 * self.dz + h)
            })
            .collect();
        // The highest top, its first column (the edge's side) where several share it.
        let (i_top, z_top) = tops
            .iter()
            .enumerate()
            .filter_map(|(i, t)| t.map(|z| (i, z)))
            .fold(None, |best: Option<(usize, f64)>, (i, z)| match best {
                Some((_, b)) if b >= z => best,
                _ => Some((i, z)),
            })?;
        // Walk towards +x while the tops do not rise (the solid cells make a staircase); the
        // lowest top of the walk is the lip, and the ramp's surface is what stands 0.1 m above it.
        let mut walk = vec![];
        let mut i = i_top;
        while i < self.nx {
            let Some(z) = tops[i] else { break };
            if walk.last().is_some_and(|&(_, prev)| z > prev + 1e-9) {
                break;
            }
            walk.push((self.x0 + i as f64 * self.dx, z));
            i += 1;
        }
        let lip = walk.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let pts: Vec<(f64, f64)> = walk.into_iter().filter(|p| p.1 > lip + 0.1).collect();
        if pts.len() < 8 || z_top - lip < 0.2 {
            return None;
        }
        let inner = &pts[2..pts.len() - 2];
        let n = inner.len() as f64;
        let (sx, sz) = inner.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let (mx, mz) = (sx / n, sz / n);
        let (sxx, sxz) = inner.iter().fold((0.0, 0.0), |a, p| {
            (a.0 + (p.0 - mx).powi(2), a.1 + (p.0 - mx) * (p.1 - mz))
        });
        let m = sxz / sxx;
        let x_edge = pts[0].0 - 0.5 * self.dx;
        Some(((x_edge, mz + m * (x_edge - mx)), (-m).atan().to_degrees()))
    }
}

/// Why a grid's axis is not regular.
enum AxisError {
    TooFew,
    NotAscending,
    /// The first value off the equal spacing.
    Uneven(f64),
}

/// An axis's (first value, spacing, count): at least 2 values, ascending, equally spaced (to
/// 1e-3 of the spacing).
fn regular_axis(v: &[f64]) -> Result<(f64, f64, usize), AxisError> {
    if v.len() < 2 {
        return Err(AxisError::TooFew);
    }
    let d = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
    if d <= 0.0 {
        return Err(AxisError::NotAscending);
    }
    match v
        .iter()
        .enumerate()
        .find(|(i, a)| (*a - (v[0] + *i as f64 * d)).abs() > 1e-3 * d)
    {
        Some((_, a)) => Err(AxisError::Uneven(*a)),
        None => Ok((v[0], d, v.len())),
    }
}

/// Where a grid lies in the tunnel frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// The tunnel frame's origin (nozzle exit, lower lip) at these grid coordinates, m:
    /// tunnel `x = x_grid - x_origin_m`, `z = z_grid - z_origin_m`.
    Origin { x_origin_m: f64, z_origin_m: f64 },
    /// The ramp's top edge found in the grid's solid cells on the tunnel's top edge at the
    /// field's slope (the robust alignment of two ramps that differ slightly in hinge and length).
    TopEdge,
}

/// One gridded field, placed in the tunnel, at unit jet speed.
pub struct GriddedWind {
    field: Arc<Field>,
    geometry: TunnelGeometry,
    params: WindParams,
    /// The slope the field was made at; None: flown at any slope (a one-off query).
    slope_deg: Option<f64>,
    jet_speed_mps: f64,
    origin: (f64, f64),
    name: String,
}

/// How far the slope of a ramp found in a field's solid cells may be from the declared slope
/// before `TopEdge` placement refuses the field (the shared fields: 0.1-0.2 deg).
const TOP_EDGE_SLOPE_TOLERANCE_DEG: f64 = 2.0;

impl GriddedWind {
    /// Place `grid`, made at `jet_speed_mps` and (if given) `slope_deg`, with `placement`;
    /// outside its grid the wind is `fallback`'s at the slope (still air without one).
    pub fn new(
        grid: &Grid,
        jet_speed_mps: f64,
        slope_deg: Option<f64>,
        placement: Placement,
        geometry: TunnelGeometry,
        params: WindParams,
        fallback: Option<&BuiltinWind>,
    ) -> Result<Self, WindError> {
        let err = |m: String| WindError::new(&grid.name, m);
        // The field is scaled by U / U_field: a reference speed near zero (or huge) gives an
        // infinite (or vanishing) wind rather than an error.
        let (lo, hi) = FIELD_JET_SPEED_RANGE_MPS;
        if !(jet_speed_mps.is_finite() && (lo..=hi).contains(&jet_speed_mps)) {
            return Err(err(format!(
                "the jet speed the field was made at, {jet_speed_mps} m/s, must be > 0, in \
                 [{lo}, {hi}] m/s (the field is scaled by U / U_field)"
            )));
        }
        if let Some(s) = slope_deg {
            let (lo, hi) = aosoar_config::SLOPE_RANGE_DEG;
            if !(s.is_finite() && (lo..=hi).contains(&s)) {
                return Err(err(format!("slope {s} deg is outside {lo}..{hi} deg")));
            }
        }
        params
            .validate()
            .map_err(|e| err(format!("wind parameters: {e}")))?;
        let (x_offset_m, z_offset_m) = match placement {
            Placement::Origin {
                x_origin_m,
                z_origin_m,
            } => {
                if !(x_origin_m.is_finite() && z_origin_m.is_finite()) {
                    return Err(err(
                        "placement: x_origin_m and z_origin_m must be finite".into()
                    ));
                }
                (x_origin_m, z_origin_m)
            }
            Placement::TopEdge => {
                let slope = slope_deg.ok_or_else(|| {
                    err("placement top_edge needs the slope the field was made at".into())
                })?;
                let ((xe, ze), found) = grid.ramp_top_edge().ok_or_else(|| {
                    err(
                        "placement top_edge: no ramp in the field's solid (all-zero) cells; \
                         place it with x_origin_m and z_origin_m"
                            .into(),
                    )
                })?;
                if (found - slope).abs() > TOP_EDGE_SLOPE_TOLERANCE_DEG {
                    return Err(err(format!(
                        "placement top_edge: the ramp in the field's solid cells slopes {found:.2} deg, \
                         not the {slope} deg given for it (tolerance {TOP_EDGE_SLOPE_TOLERANCE_DEG} deg)"
                    )));
                }
                let (xt, zt) = geometry.ramp_top_edge(slope);
                (xe - xt, ze - zt)
            }
        };
        let (nx, nz) = (grid.nx, grid.nz);
        let (x0, z0, dx, dz) = (grid.x0, grid.z0, grid.dx, grid.dz);
        let vel: Vec<[f64; 2]> = grid
            .velocity
            .iter()
            .map(|v| [v[0] / jet_speed_mps, v[1] / jet_speed_mps])
            .collect();
        let t = &params.turbulence;
        // TI and the jet's upper edge from the field itself, per column.
        let mut ti = vec![t.ti_core; nx * nz];
        let mut edge = vec![z0 - z_offset_m; nx];
        for ix in 0..nx {
            let sp = |iz: usize| vel[iz * nx + ix][0].hypot(vel[iz * nx + ix][1]);
            let top = (0..nz).map(sp).fold(0.0, f64::max);
            if top <= 0.0 {
                continue;
            }
            // Upper edge: the highest point at half the column's peak speed (erf centre line).
            let ie = (0..nz).rev().find(|&iz| sp(iz) >= 0.5 * top).unwrap_or(0);
            let (a, b) = (sp(ie), if ie + 1 < nz { sp(ie + 1) } else { sp(ie) });
            let frac = if a > b {
                (a - 0.5 * top) / (a - b)
            } else {
                0.0
            };
            edge[ix] = z0 + (ie as f64 + frac.clamp(0.0, 1.0)) * dz - z_offset_m;
            let below_peak = (0..nz)
                .max_by(|&p, &q| sp(p).total_cmp(&sp(q)))
                .unwrap_or(0);
            for iz in 0..nz {
                let r = (sp(iz) / top).clamp(0.0, 1.0);
                let solid = vel[iz * nx + ix] == [0.0, 0.0];
                let mut v = t.ti_core.max(t.ti_mixing * 4.0 * r * (1.0 - r));
                if iz < below_peak && r < 0.5 && !solid {
                    v = v.max(t.ti_separated * (1.0 - 2.0 * r).max(0.0));
                }
                ti[iz * nx + ix] = v;
            }
        }
        let fallback = fallback.map(|b| b.field_at(slope_deg.unwrap_or(0.0)));
        let field = Field::from_nodes(
            (x0 - x_offset_m, z0 - z_offset_m, dx, dz, nx, nz),
            &vel,
            &ti,
            edge,
            t.ti_core,
        )
        .with_fallback(fallback);
        Ok(Self {
            field: Arc::new(field),
            geometry,
            params,
            slope_deg,
            jet_speed_mps,
            origin: (x_offset_m, z_offset_m),
            name: grid.name.clone(),
        })
    }

    /// A CSV field with the tunnel origin at (`x_offset_m`, `z_offset_m`) of its grid, flown at
    /// any slope, still air outside its grid (a one-off query of a file).
    pub fn from_csv(
        path: &Path,
        reference_jet_speed_mps: f64,
        x_offset_m: f64,
        z_offset_m: f64,
        geometry: TunnelGeometry,
        params: WindParams,
    ) -> Result<Self, WindError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| WindError::new(&name, format!("cannot read the file: {e}")))?;
        Self::from_csv_str(
            &text,
            &name,
            reference_jet_speed_mps,
            (x_offset_m, z_offset_m),
            geometry,
            params,
        )
    }

    /// As `from_csv`, from the file's text (`name` is used in errors).
    pub fn from_csv_str(
        text: &str,
        name: &str,
        reference_jet_speed_mps: f64,
        (x_origin_m, z_origin_m): (f64, f64),
        geometry: TunnelGeometry,
        params: WindParams,
    ) -> Result<Self, WindError> {
        let grid = Grid::from_csv_str(text, name)?;
        let placement = Placement::Origin {
            x_origin_m,
            z_origin_m,
        };
        Self::new(
            &grid,
            reference_jet_speed_mps,
            None,
            placement,
            geometry,
            params,
            None,
        )
    }

    pub fn field(&self) -> Arc<Field> {
        self.field.clone()
    }

    /// The slope the field was made at, if given.
    pub fn slope_deg(&self) -> Option<f64> {
        self.slope_deg
    }

    pub fn jet_speed_mps(&self) -> f64 {
        self.jet_speed_mps
    }

    /// Where the tunnel origin lies in the grid's own coordinates, m (after placement).
    pub fn origin_m(&self) -> (f64, f64) {
        self.origin
    }

    pub fn name(&self) -> &str {
        &self.name
    }
}

impl WindField for GriddedWind {
    fn geometry(&self) -> &TunnelGeometry {
        &self.geometry
    }

    fn params(&self) -> &WindParams {
        &self.params
    }

    fn bracket(&self, _slope_deg: f64) -> (i64, f64) {
        (0, 0.0)
    }

    fn node(&self, _k: i64) -> Arc<Field> {
        self.field.clone()
    }

    fn slope_range_deg(&self) -> (f64, f64) {
        match self.slope_deg {
            Some(s) => (s, s),
            None => aosoar_config::SLOPE_RANGE_DEG,
        }
    }

    fn coverage(&self, _slope_deg: f64) -> Option<((f64, f64), (f64, f64))> {
        Some(self.field.extent())
    }

    fn node_slopes_deg(&self) -> Vec<f64> {
        self.slope_deg.into_iter().collect()
    }

    fn describe(&self) -> String {
        match self.slope_deg {
            Some(s) => format!(
                "gridded field {} ({s} deg, {} m/s)",
                self.name, self.jet_speed_mps
            ),
            None => format!("gridded field {} ({} m/s)", self.name, self.jet_speed_mps),
        }
    }
}

/// Gridded fields at several slopes, linear in the slope between neighbours, or at one slope and
/// several jet speeds, linear in the jet speed between neighbours (each field scaled to unit jet
/// speed first, so between two speeds the field's shape moves from one to the other: the
/// Reynolds-number dependence the fields hold). Outside the set's slopes or speeds the nearest
/// end's field stands, scaled by U / U_field; tasks and episode options are checked against the
/// set's slopes before they fly (`aosoar-env`).
pub struct FieldSet {
    fields: Vec<GriddedWind>,
    axis: Axis,
}

/// What a [`FieldSet`]'s fields are spread over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Slope,
    JetSpeed,
}

impl FieldSet {
    /// Fields at distinct slopes, or at one slope and distinct jet speeds.
    pub fn new(mut fields: Vec<GriddedWind>, origin: &str) -> Result<Self, WindError> {
        if fields.is_empty() {
            return Err(WindError::new(origin, "wind.fields: no fields"));
        }
        let mut slopes = vec![];
        for f in &fields {
            let s = f.slope_deg.ok_or_else(|| {
                WindError::new(origin, format!("wind.fields: {} has no slope_deg", f.name))
            })?;
            slopes.push(s);
        }
        let one_slope = slopes.iter().all(|s| *s == slopes[0]);
        let axis = if one_slope && fields.len() > 1 {
            Axis::JetSpeed
        } else {
            Axis::Slope
        };
        let key = |f: &GriddedWind| match axis {
            Axis::Slope => f.slope_deg.unwrap(),
            Axis::JetSpeed => f.jet_speed_mps,
        };
        fields.sort_by(|a, b| key(a).total_cmp(&key(b)));
        for p in fields.windows(2) {
            if key(&p[0]) == key(&p[1]) {
                let message = match axis {
                    Axis::JetSpeed => format!(
                        "wind.fields: {} and {} are both at {} deg and {} m/s; give one field per \
                         slope and jet speed",
                        p[0].name, p[1].name, slopes[0], p[0].jet_speed_mps
                    ),
                    Axis::Slope => format!(
                        "wind.fields: {} and {} are both at {} deg among fields at other slopes; \
                         give one field per slope (fields at several jet speeds are interpolated \
                         only when all are at one slope)",
                        p[0].name,
                        p[1].name,
                        p[0].slope_deg.unwrap()
                    ),
                };
                return Err(WindError::new(origin, message));
            }
        }
        Ok(Self { fields, axis })
    }

    pub fn fields(&self) -> &[GriddedWind] {
        &self.fields
    }

    fn slope(&self, k: usize) -> f64 {
        self.fields[k].slope_deg.expect("checked in new")
    }

    /// Node `k`'s place on the set's axis: its slope (deg) or its jet speed (m/s).
    fn coordinate(&self, k: usize) -> f64 {
        match self.axis {
            Axis::Slope => self.slope(k),
            Axis::JetSpeed => self.fields[k].jet_speed_mps,
        }
    }

    /// The node at or below `c` on the axis and the weight of the one above; the ends clamp.
    fn bracket_axis(&self, c: f64) -> (i64, f64) {
        let n = self.fields.len();
        // At or below the first node, and NaN: the first field.
        if c.is_nan() || c <= self.coordinate(0) {
            return (0, 0.0);
        }
        if c >= self.coordinate(n - 1) {
            return (n as i64 - 1, 0.0);
        }
        let k = (0..n - 1).rfind(|&k| self.coordinate(k) <= c).unwrap_or(0);
        let w = (c - self.coordinate(k)) / (self.coordinate(k + 1) - self.coordinate(k));
        (k as i64, w)
    }
}

impl WindField for FieldSet {
    fn geometry(&self) -> &TunnelGeometry {
        &self.fields[0].geometry
    }

    fn params(&self) -> &WindParams {
        &self.fields[0].params
    }

    /// Over jet speeds: the slowest field (the sampler asks [`WindField::bracket_at`]).
    fn bracket(&self, slope_deg: f64) -> (i64, f64) {
        match self.axis {
            Axis::Slope => self.bracket_axis(slope_deg),
            Axis::JetSpeed => (0, 0.0),
        }
    }

    fn bracket_at(&self, slope_deg: f64, jet_speed_mps: f64) -> (i64, f64) {
        match self.axis {
            Axis::Slope => self.bracket_axis(slope_deg),
            Axis::JetSpeed => self.bracket_axis(jet_speed_mps),
        }
    }

    fn node(&self, k: i64) -> Arc<Field> {
        let k = k.clamp(0, self.fields.len() as i64 - 1) as usize;
        self.fields[k].field.clone()
    }

    fn slope_range_deg(&self) -> (f64, f64) {
        (self.slope(0), self.slope(self.fields.len() - 1))
    }

    fn node_slopes_deg(&self) -> Vec<f64> {
        let mut s: Vec<f64> = (0..self.fields.len()).map(|k| self.slope(k)).collect();
        s.dedup();
        s
    }

    /// Where both fields around the slope hold data (over jet speeds: where all of them do).
    fn coverage(&self, slope_deg: f64) -> Option<((f64, f64), (f64, f64))> {
        let nodes: Vec<i64> = match self.axis {
            Axis::JetSpeed => (0..self.fields.len() as i64).collect(),
            Axis::Slope => {
                let (k, w) = self.bracket(slope_deg);
                if w == 0.0 { vec![k] } else { vec![k, k + 1] }
            }
        };
        nodes.iter().map(|&k| self.node(k).extent()).reduce(|a, b| {
            (
                (a.0.0.max(b.0.0), a.0.1.min(b.0.1)),
                (a.1.0.max(b.1.0), a.1.1.min(b.1.1)),
            )
        })
    }

    fn describe(&self) -> String {
        let names: Vec<String> = self
            .fields
            .iter()
            .map(|f| {
                format!(
                    "{} ({} deg, {} m/s)",
                    f.name,
                    f.slope_deg.unwrap_or(f64::NAN),
                    f.jet_speed_mps
                )
            })
            .collect();
        format!("gridded fields {}", names.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WindSource;

    fn load(text: &str) -> Result<GriddedWind, WindError> {
        let (g, p) = crate::repository_config().unwrap();
        GriddedWind::from_csv_str(text, "t.csv", 8.0, (1.0, 0.5), g, p)
    }

    fn grid_csv() -> String {
        let mut s = String::from("x,z,v_x,v_z,v_mag\n");
        for iz in 0..3 {
            for ix in 0..4 {
                let (x, z) = (ix as f64 * 0.5, iz as f64 * 0.5);
                let (vx, vz) = if iz == 0 { (0.0, 0.0) } else { (8.0 + x, z) };
                s += &format!("{x},{z},{vx},{vz},{}\n", f64::hypot(vx, vz));
            }
        }
        s
    }

    #[test]
    fn values_scale_map_and_solids_stay_zero() {
        let w = Arc::new(load(&grid_csv()).unwrap());
        let mut s = WindSource::from_arc(w).sampler();
        s.set_conditions(10.0, 23.0);
        // CSV node (1.0, 1.0) is tunnel (0.0, 0.5): v_x = 9 -> u = -9 * 10/8.
        let v = s.mean([0.0, 0.0, 0.5]).velocity;
        assert!(
            (v[0] + 9.0 * 1.25).abs() < 1e-5 && (v[2] - 1.25).abs() < 1e-5,
            "{v:?}"
        );
        // Bilinear between nodes: d u/d x = -1.25.
        let g = s.mean([0.1, 0.0, 0.3]).gradient;
        assert!((g[0][0] + 1.25).abs() < 1e-4, "{g:?}");
        assert_eq!(s.mean([0.0, 0.0, -0.5]).velocity, [0.0; 3]);
        assert!(s.turbulence_intensity([0.0, 0.0, -0.5]).is_finite());
    }

    #[test]
    fn a_byte_order_mark_is_not_part_of_the_header() {
        let text = "x,z,v_x,v_z\n0,0,-8,0\n1,0,-8,0\n0,1,-8,0\n1,1,-8,0\n";
        let plain = Grid::from_csv_str(text, "a.csv").unwrap();
        let marked = Grid::from_csv_str(&format!("\u{feff}{text}"), "a.csv").unwrap();
        assert_eq!(plain.velocity, marked.velocity);
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        let e = load("x,z,v_x\n0,0,1\n").err().unwrap();
        assert!(
            e.to_string().contains("t.csv") && e.message.contains("`v_z`"),
            "{e}"
        );
        let mut bad = grid_csv();
        bad = bad.replacen("0.5,0,0,0,0\n", "0.5,0,0,0\n", 1);
        let e = load(&bad).err().unwrap();
        assert_eq!(e.line, Some(3), "{e}");
        let e = load(&grid_csv().replacen("0.5,0.5,8.5", "0.5,0.5,NaN", 1))
            .err()
            .unwrap();
        assert!(e.message.contains("non-finite") && e.line == Some(7), "{e}");
        let e = load(&grid_csv().replacen("0.5,0.5,8.5", "0.5,0.5,abc", 1))
            .err()
            .unwrap();
        assert!(e.message.contains("not a number"), "{e}");
        // A missing row: not rectangular.
        let text = grid_csv();
        let mut lines: Vec<&str> = text.lines().collect();
        lines.remove(5);
        let e = load(&lines.join("\n")).err().unwrap();
        assert!(e.message.contains("rectangular"), "{e}");
        let e = load("").err().unwrap();
        assert!(e.message.contains("header"), "{e}");
        let (g, p) = crate::repository_config().unwrap();
        let e = GriddedWind::from_csv(Path::new("/nonexistent/w.csv"), 8.0, 0.0, 0.0, g, p)
            .err()
            .unwrap();
        assert!(e.to_string().contains("/nonexistent/w.csv"), "{e}");
    }

    /// A synthetic tunnel-like grid in its own coordinates: a ramp of `slope_deg` rising from
    /// (x = 5, z = 0.5) towards -x as solid staircase cells, uniform flow `(u, w)` elsewhere.
    fn ramp_grid(slope_deg: f64, u: f64, w: f64) -> Grid {
        let (nx, nz, h) = (121, 81, 0.05);
        let t = slope_deg.to_radians().tan();
        let (x_hinge, lip, length) = (5.0, 0.5, 2.44);
        let x_top = x_hinge - length * slope_deg.to_radians().cos();
        let mut v = vec![[u, w]; nx * nz];
        for iz in 0..nz {
            for ix in 0..nx {
                let (x, z) = (ix as f64 * h, iz as f64 * h);
                let under_ramp = x >= x_top && x <= x_hinge && z <= lip + (x_hinge - x) * t;
                if under_ramp || (x > x_hinge && z <= lip) || z == 0.0 {
                    v[iz * nx + ix] = [0.0, 0.0];
                }
            }
        }
        let x: Vec<f64> = (0..nx).map(|i| i as f64 * h).collect();
        let z: Vec<f64> = (0..nz).map(|i| i as f64 * h).collect();
        let (us, ws): (Vec<f64>, Vec<f64>) = v.iter().map(|p| (p[0], p[1])).unzip();
        Grid::from_arrays("ramp", &x, &z, &us, &ws).unwrap()
    }

    /// [`ramp_grid`] made at `jet` m/s (u = -jet, updraft `w`), placed by origin (5, 0.5).
    fn ramp_field(slope: f64, jet: f64, w: f64) -> GriddedWind {
        let (geo, p) = crate::repository_config().unwrap();
        let place = Placement::Origin {
            x_origin_m: 5.0,
            z_origin_m: 0.5,
        };
        GriddedWind::new(
            &ramp_grid(slope, -jet, w),
            jet,
            Some(slope),
            place,
            geo,
            p,
            None,
        )
        .unwrap()
    }

    #[test]
    fn the_top_edge_is_found_in_the_solid_cells_and_placed_on_the_tunnels() {
        let g = ramp_grid(23.0, -8.0, 1.0);
        let ((xe, ze), slope) = g.ramp_top_edge().unwrap();
        let x_top = 5.0 - 2.44 * 23f64.to_radians().cos();
        let z_top = 0.5 + 2.44 * 23f64.to_radians().sin();
        assert!(
            (xe - x_top).abs() < 0.06 && (ze - z_top).abs() < 0.06,
            "{xe} {ze}"
        );
        assert!((slope - 23.0).abs() < 1.0, "{slope}");
        let (geo, p) = crate::repository_config().unwrap();
        let w = GriddedWind::new(
            &g,
            8.0,
            Some(23.0),
            Placement::TopEdge,
            geo.clone(),
            p.clone(),
            None,
        )
        .unwrap();
        let (xo, zo) = w.origin_m();
        let (xt, zt) = geo.ramp_top_edge(23.0);
        assert!((xe - xo - xt).abs() < 1e-12 && (ze - zo - zt).abs() < 1e-12);
        // A declared slope the ramp does not have is refused.
        let e = GriddedWind::new(
            &g,
            8.0,
            Some(30.0),
            Placement::TopEdge,
            geo.clone(),
            p.clone(),
            None,
        )
        .err()
        .unwrap();
        assert!(e.message.contains("slopes") && e.file == "ramp", "{e}");
        // A field without a ramp cannot be placed on it.
        let flat =
            Grid::from_arrays("flat", &[0.0, 1.0], &[0.0, 1.0], &[-8.0; 4], &[0.0; 4]).unwrap();
        let e = GriddedWind::new(&flat, 8.0, Some(23.0), Placement::TopEdge, geo, p, None)
            .err()
            .unwrap();
        assert!(e.message.contains("no ramp"), "{e}");
    }

    #[test]
    fn outside_its_grid_a_field_is_the_models_wind_not_still_air() {
        let (geo, p) = crate::repository_config().unwrap();
        let model = BuiltinWind::new(geo.clone(), p.clone()).unwrap();
        let g = ramp_grid(23.0, -8.0, 1.0);
        let w = GriddedWind::new(
            &g,
            8.0,
            Some(23.0),
            Placement::TopEdge,
            geo,
            p,
            Some(&model),
        )
        .unwrap();
        let ((x0, _), (_, z1)) = w.coverage(23.0).unwrap();
        let mut s = WindSource::new(w).sampler();
        s.set_conditions(8.0, 23.0);
        let mut m = WindSource::new(model).sampler();
        m.set_conditions(8.0, 23.0);
        // Inside: the grid's uniform flow; outside (below its first column, above its top row):
        // the model's.
        let inside = s.mean([x0 + 1.0, 0.0, z1 - 1.0]).velocity;
        assert!(
            (inside[0] + 8.0).abs() < 1e-4 && (inside[2] - 1.0).abs() < 1e-4,
            "{inside:?}"
        );
        for p in [[x0 - 0.5, 0.0, 2.5], [-1.0, 0.0, z1 + 0.2]] {
            let (a, b) = (s.mean(p).velocity, m.mean(p).velocity);
            assert!(
                (a[0] - b[0]).abs() < 1e-4 && (a[2] - b[2]).abs() < 1e-4,
                "{p:?}: {a:?} vs {b:?}"
            );
        }
        let v = s.mean([x0 - 0.5, 0.0, 2.5]).velocity[0];
        assert!(v < -6.0, "the model's jet, not zero: {v}");
    }

    #[test]
    fn a_set_is_linear_in_the_slope_between_its_fields() {
        let field = |slope: f64, w: f64| ramp_field(slope, 8.0, w);
        let set = FieldSet::new(vec![field(25.0, 2.0), field(21.0, 1.0)], "t.toml").unwrap();
        assert_eq!(set.slope_range_deg(), (21.0, 25.0));
        assert_eq!(set.bracket(23.0), (0, 0.5));
        assert_eq!(set.bracket(20.0), (0, 0.0));
        assert_eq!(set.bracket(26.0), (1, 0.0));
        assert_eq!(set.node_slopes_deg(), vec![21.0, 25.0]);
        let src = WindSource::new(set);
        let mut s = src.sampler();
        let pt = [-4.5, 0.0, 3.0]; // above both ramps
        for (slope, w) in [(21.0, 1.0), (22.0, 1.25), (23.0, 1.5), (25.0, 2.0)] {
            s.set_conditions(16.0, slope);
            let v = s.mean(pt).velocity;
            assert!(
                (v[2] - 2.0 * w).abs() < 1e-4 && (v[0] + 16.0).abs() < 1e-4,
                "{slope}: {v:?}"
            );
        }
        let e = FieldSet::new(vec![field(21.0, 1.0), field(21.0, 2.0)], "t.toml")
            .err()
            .unwrap();
        assert!(e.message.contains("one field per slope"), "{e}");
    }

    /// Fields at one slope and two jet speeds: linear in the jet speed between them at unit
    /// speed (here the updraft per unit speed goes from 1/8 at 8 m/s to 3/12 at 12 m/s), the
    /// nearest one beyond them; a mix of slopes and speeds is refused.
    #[test]
    fn a_set_at_one_slope_is_linear_in_the_jet_speed_between_its_fields() {
        let field = ramp_field;
        let set = FieldSet::new(vec![field(23.0, 12.0, 3.0), field(23.0, 8.0, 1.0)], "t").unwrap();
        assert_eq!(set.slope_range_deg(), (23.0, 23.0));
        assert_eq!(set.node_slopes_deg(), vec![23.0]);
        assert_eq!(set.bracket_at(23.0, 10.0), (0, 0.5));
        let src = WindSource::new(set);
        let mut s = src.sampler();
        let pt = [-4.5, 0.0, 3.0];
        for (jet, w_per_speed) in [(8.0, 1.0 / 8.0), (10.0, 0.1875), (12.0, 0.25), (14.0, 0.25)] {
            s.set_conditions(jet, 23.0);
            let v = s.mean(pt).velocity;
            assert!(
                (v[2] - jet * w_per_speed).abs() < 1e-4 && (v[0] + jet).abs() < 1e-4,
                "{jet}: {v:?}"
            );
        }
        let e = FieldSet::new(
            vec![
                field(21.0, 8.0, 1.0),
                field(21.0, 10.0, 1.0),
                field(25.0, 8.0, 1.0),
            ],
            "t",
        )
        .err()
        .unwrap();
        assert!(e.message.contains("only when all are at one slope"), "{e}");
        let e = FieldSet::new(vec![field(21.0, 8.0, 1.0), field(21.0, 8.0, 2.0)], "t")
            .err()
            .unwrap();
        assert!(e.message.contains("slope and jet speed"), "{e}");
    }

    #[test]
    fn bad_arrays_and_speeds_are_refused_naming_the_field() {
        let ok = |u: &[f64]| Grid::from_arrays("g", &[0.0, 1.0], &[0.0, 1.0], u, &[0.0; 4]);
        assert!(ok(&[-8.0; 4]).is_ok());
        let e = ok(&[-8.0; 3]).err().unwrap();
        assert!(e.message.contains("shape") && e.file == "g", "{e}");
        let e = ok(&[-8.0, f64::NAN, -8.0, -8.0]).err().unwrap();
        assert!(
            e.message.contains("non-finite") && e.message.contains("x = 1"),
            "{e}"
        );
        let e = Grid::from_arrays("g", &[1.0, 0.0], &[0.0, 1.0], &[0.0; 4], &[0.0; 4])
            .err()
            .unwrap();
        assert!(e.message.contains("ascend"), "{e}");
        let e = Grid::from_arrays("g", &[0.0, 1.0, 3.0], &[0.0, 1.0], &[0.0; 6], &[0.0; 6])
            .err()
            .unwrap();
        assert!(e.message.contains("equally spaced"), "{e}");
        let (geo, p) = crate::repository_config().unwrap();
        let g = ok(&[-8.0; 4]).unwrap();
        let place = Placement::Origin {
            x_origin_m: 0.0,
            z_origin_m: 0.0,
        };
        for u in [0.0, -1.0, f64::NAN, 1e-300, 1e300] {
            let e = GriddedWind::new(&g, u, Some(23.0), place, geo.clone(), p.clone(), None)
                .err()
                .unwrap();
            assert!(e.message.contains("must be > 0"), "{e}");
        }
        let e = GriddedWind::new(&g, 8.0, Some(60.0), place, geo, p, None)
            .err()
            .unwrap();
        assert!(e.message.contains("outside"), "{e}");
    }
}
