//! A wind field read from a CSV with header `x,z,v_x,v_z[,v_mag]` on a regular grid (like the
//! shared OJF CFD files): `v_x` is the speed in the flow direction (towards -x in the tunnel
//! frame), so `u = -v_x`, `w = v_z`; tunnel `x = x_csv - x_offset`, `z = z_csv - z_offset`.
//! Scaled with the jet speed (`v * U / U_csv`), bilinear between nodes; solid cells (all zeros)
//! stay zero. The turbulence intensity follows the field's own speed: `ti_core` where the speed
//! is the column's jet speed, up to `ti_mixing` where it is half of it (`4 r (1 - r)`), and
//! `ti_separated` in the slow air below the jet.

use crate::field::Field;
use crate::params::WindParams;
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

pub struct GriddedWind {
    field: Arc<Field>,
    geometry: TunnelGeometry,
    params: WindParams,
}

impl GriddedWind {
    pub fn from_csv(
        path: &Path,
        reference_jet_speed_mps: f64,
        x_offset_m: f64,
        z_offset_m: f64,
        geometry: TunnelGeometry,
        params: WindParams,
    ) -> Result<Self, WindError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| WindError {
            file: name.clone(),
            line: None,
            message: format!("cannot read the file: {e}"),
        })?;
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
        (x_offset_m, z_offset_m): (f64, f64),
        geometry: TunnelGeometry,
        params: WindParams,
    ) -> Result<Self, WindError> {
        let err = |line: Option<usize>, message: String| WindError {
            file: name.to_string(),
            line,
            message,
        };
        if !(reference_jet_speed_mps.is_finite() && reference_jet_speed_mps > 0.0) {
            return Err(err(
                None,
                format!("reference jet speed {reference_jet_speed_mps} m/s must be > 0"),
            ));
        }
        if !(x_offset_m.is_finite() && z_offset_m.is_finite()) {
            return Err(err(None, "offsets must be finite".into()));
        }
        params
            .validate()
            .map_err(|e| err(None, format!("wind parameters: {e}")))?;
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
            rows.push(v);
        }
        if rows.is_empty() {
            return Err(err(None, "no data rows".into()));
        }
        // Regular grid: distinct x and z values, equally spaced, every pair present once.
        let axis = |k: usize, label: &str| -> Result<(f64, f64, usize), WindError> {
            let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
            if v.len() < 2 {
                return Err(err(
                    None,
                    format!("grid needs at least 2 distinct {label} values"),
                ));
            }
            let d = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
            for (i, x) in v.iter().enumerate() {
                if (x - (v[0] + i as f64 * d)).abs() > 1e-3 * d {
                    return Err(err(
                        None,
                        format!("{label} values are not equally spaced (at {label} = {x})"),
                    ));
                }
            }
            Ok((v[0], d, v.len()))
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
        let mut vel = vec![[f64::NAN; 2]; nx * nz];
        for (i, r) in rows.iter().enumerate() {
            let ix = ((r[0] - x0) / dx).round() as usize;
            let iz = ((r[1] - z0) / dz).round() as usize;
            let k = iz * nx + ix;
            if !vel[k][0].is_nan() {
                return Err(err(
                    Some(i + 2),
                    format!("duplicate grid point x = {}, z = {}", r[0], r[1]),
                ));
            }
            vel[k] = [
                -r[2] / reference_jet_speed_mps,
                r[3] / reference_jet_speed_mps,
            ];
        }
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
        let field = Field::from_nodes(
            (x0 - x_offset_m, z0 - z_offset_m, dx, dz, nx, nz),
            &vel,
            &ti,
            edge,
            t.ti_core,
        );
        Ok(Self {
            field: Arc::new(field),
            geometry,
            params,
        })
    }

    pub fn field(&self) -> Arc<Field> {
        self.field.clone()
    }

    pub fn geometry(&self) -> &TunnelGeometry {
        &self.geometry
    }

    pub fn params(&self) -> &WindParams {
        &self.params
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
        let mut s = WindSource::Gridded(w).sampler();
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
}
