//! The wind model against a gridded field in the soaring box, and the model parameters a fit may
//! change: the physical ones (the hall pressure the ramp's blockage raises in front of the nozzle,
//! the nozzle's boundary layer, the mixing layers' growth, the separated region), never a
//! correction map. The optimiser is the caller's (`aosoar fit-wind` uses SciPy); this module
//! gives it the errors of one parameter vector.

use crate::gridded::{Grid, GriddedWind, Placement, WindError};
use crate::params::WindParams;
use crate::{BuiltinWind, WindSource};
use aosoar_config::{ConfigError, TunnelGeometry};
use std::sync::Arc;

/// Where the model is compared with a field: relative to the ramp's top edge at the field's
/// slope, in the jet's core as the field itself defines it (its speed at least
/// `min_speed_ratio` of the jet speed). The default is the validation box of docs/wind.md.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareBox {
    /// Ahead (+, upstream) of the top edge, m.
    pub x_from_edge_m: [f64; 2],
    /// Above the top edge, m.
    pub z_above_edge_m: [f64; 2],
    pub min_speed_ratio: f64,
}

impl Default for CompareBox {
    fn default() -> Self {
        Self {
            x_from_edge_m: [-1.0, 1.5],
            z_above_edge_m: [0.3, 1.5],
            min_speed_ratio: 0.8,
        }
    }
}

/// Mean absolute errors of the model against a field over a box's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldErrors {
    /// Flow angle atan2(w, -u), deg.
    pub angle_mae_deg: f64,
    /// Speed, as a fraction of the field's speed at each point.
    pub speed_mae: f64,
    pub points: usize,
}

/// A field's nodes inside a [`CompareBox`], in the tunnel frame, with the field's wind there at
/// the jet speed compared at.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub slope_deg: f64,
    pub jet_speed_mps: f64,
    /// Tunnel frame, m.
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// The field's (u, w), m/s.
    pub field: Vec<[f64; 2]>,
}

impl Comparison {
    /// The nodes of `grid` (made at `field_jet_speed_mps`, `slope_deg`; placed by `placement`)
    /// inside `cbox`, compared at the field's own jet speed.
    pub fn new(
        grid: &Grid,
        field_jet_speed_mps: f64,
        slope_deg: f64,
        placement: Placement,
        geometry: &TunnelGeometry,
        params: &WindParams,
        cbox: &CompareBox,
    ) -> Result<Self, WindError> {
        let placed = GriddedWind::new(
            grid,
            field_jet_speed_mps,
            Some(slope_deg),
            placement,
            geometry.clone(),
            params.clone(),
            None,
        )?;
        let (xo, zo) = placed.origin_m();
        let (xt, zt) = geometry.ramp_top_edge(slope_deg);
        let mut c = Self {
            slope_deg,
            jet_speed_mps: field_jet_speed_mps,
            x: vec![],
            z: vec![],
            field: vec![],
        };
        let eps = 1e-9;
        for iz in 0..grid.nz {
            for ix in 0..grid.nx {
                let v = grid.velocity[iz * grid.nx + ix];
                let (x, z) = (
                    grid.x0 + ix as f64 * grid.dx - xo,
                    grid.z0 + iz as f64 * grid.dz - zo,
                );
                let (dx, dz) = (x - xt, z - zt);
                let inside = dx >= cbox.x_from_edge_m[0] - eps
                    && dx <= cbox.x_from_edge_m[1] + eps
                    && dz >= cbox.z_above_edge_m[0] - eps
                    && dz <= cbox.z_above_edge_m[1] + eps;
                if inside && v[0].hypot(v[1]) >= cbox.min_speed_ratio * field_jet_speed_mps {
                    c.x.push(x);
                    c.z.push(z);
                    c.field.push(v);
                }
            }
        }
        if c.x.is_empty() {
            return Err(WindError::new(
                &grid.name,
                format!(
                    "no node of the field is inside the comparison box ({:?} m ahead of and {:?} m \
                     above the top edge, speed >= {} of the jet's)",
                    cbox.x_from_edge_m, cbox.z_above_edge_m, cbox.min_speed_ratio
                ),
            ));
        }
        Ok(c)
    }

    /// The model's (u, w) at the points, with `params` (a fresh solve: nothing is cached).
    pub fn model_wind(
        &self,
        geometry: &TunnelGeometry,
        params: &WindParams,
    ) -> Result<Vec<[f64; 2]>, ConfigError> {
        let model = Arc::new(BuiltinWind::new(geometry.clone(), params.clone())?);
        let mut s = WindSource::from_arc(model).sampler();
        s.set_conditions(self.jet_speed_mps, self.slope_deg);
        Ok(self
            .x
            .iter()
            .zip(&self.z)
            .map(|(&x, &z)| {
                let v = s.mean([x, 0.0, z]).velocity;
                [v[0], v[2]]
            })
            .collect())
    }

    /// The errors of `model` ((u, w) at the points) against the field.
    pub fn errors(&self, model: &[[f64; 2]]) -> FieldErrors {
        let angle = |v: [f64; 2]| v[1].atan2(-v[0]);
        let (mut ea, mut es) = (0.0, 0.0);
        for (f, m) in self.field.iter().zip(model) {
            let d = (angle(*m) - angle(*f)).to_degrees();
            ea += ((d + 180.0).rem_euclid(360.0) - 180.0).abs();
            let sf = f[0].hypot(f[1]);
            es += (m[0].hypot(m[1]) - sf).abs() / sf;
        }
        let n = self.field.len().max(1) as f64;
        FieldErrors {
            angle_mae_deg: ea / n,
            speed_mae: es / n,
            points: self.field.len(),
        }
    }
}

/// A model parameter a fit may change, with the range the fit keeps it in (physical bounds:
/// the sources in `configs/wind.toml`, widened so that a field far from this tunnel's can
/// still be met).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitParameter {
    HallPressureCoefficient,
    HallPressureDecay,
    NozzleBoundaryLayerRun,
    MixingSigma,
    RecirculationRatio,
}

impl FitParameter {
    pub const ALL: [FitParameter; 5] = [
        FitParameter::HallPressureCoefficient,
        FitParameter::HallPressureDecay,
        FitParameter::NozzleBoundaryLayerRun,
        FitParameter::MixingSigma,
        FitParameter::RecirculationRatio,
    ];

    /// `section.key` in `configs/wind.toml`.
    pub fn key(self) -> &'static str {
        match self {
            Self::HallPressureCoefficient => "solver.hall_pressure_coefficient",
            Self::HallPressureDecay => "solver.hall_pressure_decay_m",
            Self::NozzleBoundaryLayerRun => "layers.nozzle_bl_run_m",
            Self::MixingSigma => "layers.mixing_sigma",
            Self::RecirculationRatio => "layers.recirculation_ratio",
        }
    }

    /// Lower and upper bound.
    pub fn bounds(self) -> (f64, f64) {
        match self {
            // Cp0 = c sin^2(slope): 0 (no blockage) to ~0.8 at 25 deg.
            Self::HallPressureCoefficient => (0.0, 4.0),
            Self::HallPressureDecay => (0.5, 10.0),
            // From a short contraction to a long settling section.
            Self::NozzleBoundaryLayerRun => (0.1, 4.0),
            // Goertler's sigma: 11-13.5 measured; wider for other set-ups.
            Self::MixingSigma => (6.0, 20.0),
            // Reverse flow behind steps and fences: 0-0.3 U.
            Self::RecirculationRatio => (0.0, 0.3),
        }
    }

    pub fn from_key(key: &str) -> Option<Self> {
        let bare = |p: &Self| p.key().split_once('.').map(|(_, k)| k) == Some(key);
        Self::ALL.into_iter().find(|p| p.key() == key || bare(p))
    }

    pub fn get(self, p: &WindParams) -> f64 {
        match self {
            Self::HallPressureCoefficient => p.solver.hall_pressure_coefficient,
            Self::HallPressureDecay => p.solver.hall_pressure_decay_m,
            Self::NozzleBoundaryLayerRun => p.layers.nozzle_bl_run_m,
            Self::MixingSigma => p.layers.mixing_sigma,
            Self::RecirculationRatio => p.layers.recirculation_ratio,
        }
    }

    /// `p` with this parameter set to `value`, which must be inside [`FitParameter::bounds`].
    pub fn set(self, p: &mut WindParams, value: f64) -> Result<(), ConfigError> {
        let (lo, hi) = self.bounds();
        if !(value.is_finite() && (lo..=hi).contains(&value)) {
            return Err(ConfigError::new(
                self.key(),
                format!("{value} is outside the fit's range {lo}..{hi}"),
            ));
        }
        match self {
            Self::HallPressureCoefficient => p.solver.hall_pressure_coefficient = value,
            Self::HallPressureDecay => p.solver.hall_pressure_decay_m = value,
            Self::NozzleBoundaryLayerRun => p.layers.nozzle_bl_run_m = value,
            Self::MixingSigma => p.layers.mixing_sigma = value,
            Self::RecirculationRatio => p.layers.recirculation_ratio = value,
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts() -> (TunnelGeometry, WindParams) {
        crate::repository_config().unwrap()
    }

    /// A field that is the model itself (sampled on a grid, no solid cells, placed by origin)
    /// has no error against it, and a changed parameter makes one.
    #[test]
    fn the_model_against_itself_has_no_error_and_a_changed_parameter_has() {
        let (geo, params) = parts();
        let slope = 23.0;
        let model = Arc::new(BuiltinWind::new(geo.clone(), params.clone()).unwrap());
        let mut s = WindSource::from_arc(model).sampler();
        s.set_conditions(8.5, slope);
        let (xt, zt) = geo.ramp_top_edge(slope);
        let (nx, nz, h) = (61usize, 41usize, 0.05);
        let (x0, z0) = (xt - 1.2, zt + 0.2);
        let mut velocity = vec![];
        for iz in 0..nz {
            for ix in 0..nx {
                let v = s
                    .mean([x0 + ix as f64 * h, 0.0, z0 + iz as f64 * h])
                    .velocity;
                velocity.push([v[0], v[2]]);
            }
        }
        let grid = Grid {
            name: "model".into(),
            x0,
            z0,
            dx: h,
            dz: h,
            nx,
            nz,
            velocity,
        };
        let origin = Placement::Origin {
            x_origin_m: 0.0,
            z_origin_m: 0.0,
        };
        let c = Comparison::new(
            &grid,
            8.5,
            slope,
            origin,
            &geo,
            &params,
            &CompareBox::default(),
        )
        .unwrap();
        assert!(c.x.len() > 500, "{} points", c.x.len());
        let e = c.errors(&c.model_wind(&geo, &params).unwrap());
        assert!(e.angle_mae_deg < 1e-9 && e.speed_mae < 1e-9, "{e:?}");
        let mut changed = params.clone();
        FitParameter::HallPressureCoefficient
            .set(&mut changed, 0.0)
            .unwrap();
        let e = c.errors(&c.model_wind(&geo, &changed).unwrap());
        assert!(e.angle_mae_deg > 0.5, "{e:?}");
    }

    #[test]
    fn parameters_are_found_by_key_and_kept_in_their_bounds() {
        let (_, mut params) = parts();
        for p in FitParameter::ALL {
            assert_eq!(FitParameter::from_key(p.key()), Some(p));
            let (lo, hi) = p.bounds();
            assert!(
                (lo..=hi).contains(&p.get(&params)),
                "{} = {}",
                p.key(),
                p.get(&params)
            );
            p.set(&mut params, hi).unwrap();
            assert_eq!(p.get(&params), hi);
            assert_eq!(p.set(&mut params, hi + 1.0).unwrap_err().key, p.key());
        }
        assert_eq!(
            FitParameter::from_key("mixing_sigma"),
            Some(FitParameter::MixingSigma)
        );
        assert_eq!(FitParameter::from_key("ti_core"), None);
    }
}
