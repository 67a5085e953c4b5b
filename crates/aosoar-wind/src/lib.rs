//! AOSoar wind model: the mean wind of the TU Delft Open Jet Facility's jet over the soaring ramp,
//! gridded (CFD) fields, and Dryden turbulence. Tunnel frame (see `aosoar-config`): x upstream,
//! z up, y left; in the jet u < 0. See `docs/wind.md` for the model and its validation.
//!
//! * `freestream`: 2-D free-streamline potential solve (nozzle, ramp, free jet boundaries).
//! * `viscous`: mixing layers, ramp boundary layer, separated region, turbulence-intensity map.
//! * `field`: the regular grid every solution is resampled on; bilinear lookup.
//! * `cache`: lazily solved fields per slope bin, shared across threads.
//! * `source`: the [`WindField`] interface every mean field implements, and its shared handle.
//! * `gridded`: gridded fields (a CSV like the shared CFD, or arrays), placed in the tunnel, and
//!   sets of them at several slopes.
//! * `spec`: a task's `wind` (the model, or gridded fields), read from TOML and loaded.
//! * `turbulence`: Dryden gusts (MIL-F-8785C), linear and rotary.

pub mod banded;
pub mod cache;
pub mod field;
pub mod fit;
pub mod freestream;
pub mod gridded;
pub mod params;
pub mod source;
pub mod spec;
pub mod turbulence;
pub mod viscous;

pub use fit::{CompareBox, Comparison, FieldErrors, FitParameter};
pub use gridded::{FieldSet, Grid, GriddedWind, Placement, WindError};
pub use params::{FieldParams, LayerParams, SolverParams, TurbulenceParams, WindParams};
pub use source::{WindField, WindSource};
pub use spec::{FieldSpec, PlacementSpec, WindSpec};
pub use turbulence::{Dryden, Gust, span_average_factor};

use aosoar_config::{ConfigError, TunnelGeometry};
use cache::SlopeCache;
use field::{Field, Local};
use std::sync::Arc;

/// Mean wind at a point.
#[derive(Clone, Copy, Debug, Default)]
pub struct WindSample {
    /// m/s, tunnel frame.
    pub velocity: [f64; 3],
    /// `gradient[i][j] = d velocity_i / d x_j`, 1/s.
    pub gradient: [[f64; 3]; 3],
}

/// The built-in physical model: one 2-D solve per slope bin, cached.
pub struct BuiltinWind {
    cache: SlopeCache,
}

impl BuiltinWind {
    pub fn new(geometry: TunnelGeometry, params: WindParams) -> Result<Self, ConfigError> {
        geometry.validate()?;
        params.validate()?;
        Ok(Self {
            cache: SlopeCache::new(geometry, params),
        })
    }

    /// The field (unit jet speed) of the slope bin at or below `slope_deg`.
    pub fn field(&self, slope_deg: f64) -> Arc<Field> {
        let (k, _) = self.bracket(slope_deg);
        self.cache.get(k)
    }

    /// The field at `slope_deg`, the two bins around it blended (unit jet speed).
    pub fn field_at(&self, slope_deg: f64) -> Arc<Field> {
        let (k, w) = self.bracket(slope_deg);
        let a = self.cache.get(k);
        if w == 0.0 {
            return a;
        }
        let b = self.cache.get(k + 1);
        if a.same_grid(&b) {
            Arc::new(Field::blend(&a, &b, w))
        } else {
            a
        }
    }
}

impl WindField for BuiltinWind {
    fn geometry(&self) -> &TunnelGeometry {
        self.cache.geometry()
    }

    fn params(&self) -> &WindParams {
        self.cache.params()
    }

    fn bracket(&self, slope_deg: f64) -> (i64, f64) {
        let (lo, hi) = aosoar_config::SLOPE_RANGE_DEG;
        let s = if slope_deg.is_finite() {
            slope_deg.clamp(lo, hi)
        } else {
            lo
        };
        let f = s / self.cache.params().solver.slope_bin_deg;
        let k = f.floor();
        (k as i64, f - k)
    }

    fn node(&self, k: i64) -> Arc<Field> {
        self.cache.get(k)
    }

    fn slope_range_deg(&self) -> (f64, f64) {
        aosoar_config::SLOPE_RANGE_DEG
    }

    /// Solve every slope bin that slopes in `lo_deg..=hi_deg` sample (the bins at or below and
    /// above each), on all cores (~0.1 s a bin).
    fn presolve(&self, lo_deg: f64, hi_deg: f64) {
        let (k0, _) = self.bracket(lo_deg.min(hi_deg));
        let (k1, _) = self.bracket(lo_deg.max(hi_deg));
        let bins: Vec<i64> = (k0..=k1 + 1).collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(bins.len());
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    while let Some(&k) =
                        bins.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
                    {
                        self.cache.get(k);
                    }
                });
            }
        });
    }

    fn describe(&self) -> String {
        "the built-in wind model".into()
    }
}

/// Spanwise mixing layers from the nozzle's side edges (y = +-w/2), applied at sampling time:
/// the factor `0.5 (1 + erf(sigma (w/2 - |y|) / s))`, s the run from the nozzle exit plus a
/// virtual origin (see `viscous.rs`).
#[derive(Clone, Copy, Debug)]
struct SideLayers {
    half_width: f64,
    sigma: f64,
    s0: f64,
    ti_mixing: f64,
}

impl SideLayers {
    /// Factor, d factor/dx, d factor/dy.
    #[inline]
    fn factor(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let n = self.half_width - y.abs();
        let s = (-x).max(0.0) + self.s0;
        // Outside |t| <= 4 the factor is 0 or 1 to 1e-8: decide without dividing.
        let sn = self.sigma * n;
        if sn > 4.0 * s {
            return (1.0, 0.0, 0.0);
        }
        if sn < -4.0 * s || sn.is_nan() {
            return (0.0, 0.0, 0.0);
        }
        let t = sn / s;
        let (f, g) = viscous::half_erf_table(t);
        let dsdx = if x < 0.0 { -1.0 } else { 0.0 };
        let dfdx = g * (-t / s) * dsdx;
        let dfdy = g * self.sigma / s * -y.signum();
        (f, dfdx, dfdy)
    }
}

/// Per-flight sampler: holds the current fields, no lock on the hot path.
#[derive(Clone)]
pub struct WindSampler {
    source: WindSource,
    bin: Option<i64>,
    fa: Arc<Field>,
    fb: Arc<Field>,
    weight_b: f64,
    /// Whether `fb` holds the bin above `fa` yet (it is fetched once the slope leaves the bin).
    fb_is_upper: bool,
    shared_grid: bool,
    /// The two bins blended at `weight_b`, built once the slope holds still (second call of
    /// `set_conditions` with the same slope), so steady flight samples one field.
    blended: Option<Arc<Field>>,
    jet_speed: f64,
    side: SideLayers,
}

impl WindSource {
    pub fn sampler(&self) -> WindSampler {
        let (p, geo) = (self.field().params(), self.field().geometry());
        let sigma = p.layers.mixing_sigma;
        let delta = viscous::bl_thickness(
            p.layers.nozzle_bl_run_m.max(0.01),
            p.layers.bl_reference_speed_mps,
            p.layers.kinematic_viscosity_m2ps,
        );
        let side = SideLayers {
            half_width: 0.5 * geo.nozzle_width_m,
            sigma,
            s0: sigma * delta / 1.81,
            ti_mixing: p.turbulence.ti_mixing,
        };
        // Still air until the first `set_conditions` fetches the field's nodes.
        let placeholder = Arc::new(Field::from_nodes(
            (0.0, 0.0, 1.0, 1.0, 2, 2),
            &[[0.0; 2]; 4],
            &[0.0; 4],
            vec![0.0; 2],
            0.0,
        ));
        WindSampler {
            source: self.clone(),
            bin: None,
            fa: placeholder.clone(),
            fb: placeholder,
            weight_b: 0.0,
            fb_is_upper: false,
            shared_grid: false,
            blended: None,
            jet_speed: 0.0,
            side,
        }
    }
}

impl WindSampler {
    /// Set the jet speed (m/s) and the ramp slope (deg). Cheap unless the slope enters a bin not
    /// solved yet (then one or two solves, ~0.05-0.3 s each), or is set to the same value between
    /// bins twice in a row (then the two bins are blended once, ~1 ms, so that `mean` reads one
    /// field). The nodes are the field's ([`WindField::bracket`]): slope bins of the model, or the
    /// fields of a gridded set.
    pub fn set_conditions(&mut self, jet_speed_mps: f64, slope_deg: f64) {
        self.jet_speed = if jet_speed_mps.is_finite() {
            jet_speed_mps
        } else {
            0.0
        };
        {
            let src = self.source.field();
            let (k, w) = src.bracket_at(slope_deg, self.jet_speed);
            if self.bin != Some(k) {
                self.fa = src.node(k);
                self.fb = self.fa.clone(); // the upper node is fetched only when needed
                self.fb_is_upper = false;
                self.shared_grid = true;
                self.bin = Some(k);
                self.blended = None;
            }
            if w > 0.0 && !self.fb_is_upper {
                self.fb = src.node(k + 1);
                self.fb_is_upper = true;
                self.shared_grid = self.fa.same_grid(&self.fb);
            }
            if w == self.weight_b {
                // Slope held: blend the two bins once (2.4 MB, ~1.5 ms).
                if self.blended.is_none() && w != 0.0 && self.shared_grid {
                    self.blended = Some(Arc::new(Field::blend(&self.fa, &self.fb, w)));
                }
            } else {
                self.blended = None;
            }
            self.weight_b = w;
        }
    }

    /// Whether the two slope bins are blended into one field (the slope was set twice in a row
    /// to the same value between bins): with [`WindSampler::restore`], the sampler's whole state
    /// beside its conditions (the two ways of sampling agree only to rounding).
    pub fn is_blended(&self) -> bool {
        self.blended.is_some()
    }

    /// Put a sampler into the state of one whose last conditions were (`jet_speed_mps`,
    /// `slope_deg`) and whose bins were `blended` or not: the sampling is then bit for bit the
    /// same.
    pub fn restore(&mut self, jet_speed_mps: f64, slope_deg: f64, blended: bool) {
        self.bin = None;
        self.weight_b = 0.0;
        self.set_conditions(jet_speed_mps, slope_deg);
        if blended {
            self.set_conditions(jet_speed_mps, slope_deg);
        } else {
            self.blended = None;
        }
    }

    /// Current jet speed, m/s.
    pub fn jet_speed(&self) -> f64 {
        self.jet_speed
    }

    #[inline]
    fn local(&self, x: f64, z: f64) -> Local {
        if let Some(f) = &self.blended {
            return Local::from_lanes(&f.lanes(x, z));
        }
        if self.weight_b == 0.0 {
            return Local::from_lanes(&self.fa.lanes(x, z));
        }
        let wb = self.weight_b as f32;
        if self.shared_grid {
            let mut o = [0f32; 8];
            match self.fa.locate(x, z) {
                Some(c) => {
                    self.fa.accumulate(c, 1.0 - wb, &mut o);
                    self.fb.accumulate(c, wb, &mut o);
                }
                None => {
                    // Outside the grid: each node's own value there (still air, or a gridded
                    // field's fallback).
                    let (a, b) = (self.fa.lanes(x, z), self.fb.lanes(x, z));
                    for n in 0..8 {
                        o[n] = a[n] + wb * (b[n] - a[n]);
                    }
                }
            }
            return Local::from_lanes(&o);
        }
        let (a, b) = (self.fa.lanes(x, z), self.fb.lanes(x, z));
        let mut o = [0f32; 8];
        for n in 0..8 {
            o[n] = a[n] + wb * (b[n] - a[n]);
        }
        Local::from_lanes(&o)
    }

    /// Mean wind at `pos` (tunnel frame, m), scaled with the jet speed; zero inside solids.
    #[inline]
    pub fn mean(&self, pos: [f64; 3]) -> WindSample {
        let l = self.local(pos[0], pos[2]);
        let side = self.side.factor(pos[0], pos[1]);
        self.scaled(&l, side)
    }

    /// `mean` and `turbulence_intensity` at one point from one grid lookup (the plant's tick).
    #[inline]
    pub fn mean_and_intensity(&self, pos: [f64; 3]) -> (WindSample, f64) {
        let l = self.local(pos[0], pos[2]);
        let side = self.side.factor(pos[0], pos[1]);
        (self.scaled(&l, side), self.intensity(&l, side.0))
    }

    #[inline]
    fn scaled(&self, l: &Local, (f, fx, fy): (f64, f64, f64)) -> WindSample {
        let u = self.jet_speed;
        let (vu, vw) = (l.vel[0] * u, l.vel[1] * u);
        WindSample {
            velocity: [f * vu, 0.0, f * vw],
            gradient: [
                [
                    f * l.grad[0][0] * u + fx * vu,
                    fy * vu,
                    f * l.grad[0][1] * u,
                ],
                [0.0; 3],
                [
                    f * l.grad[1][0] * u + fx * vw,
                    fy * vw,
                    f * l.grad[1][1] * u,
                ],
            ],
        }
    }

    /// Turbulence intensity sigma/U at `pos` (U the jet speed).
    pub fn turbulence_intensity(&self, pos: [f64; 3]) -> f64 {
        let l = self.local(pos[0], pos[2]);
        let (f, _, _) = self.side.factor(pos[0], pos[1]);
        self.intensity(&l, f)
    }

    #[inline]
    fn intensity(&self, l: &Local, side_factor: f64) -> f64 {
        let f = side_factor;
        l.ti.max(self.side.ti_mixing * 4.0 * f * (1.0 - f))
    }

    /// Height of the jet's upper edge (the free streamline from the upper lip) at `x`, m.
    pub fn jet_upper_edge_z(&self, x: f64) -> f64 {
        if let Some(f) = &self.blended {
            return f.upper_edge_z(x);
        }
        let a = self.fa.upper_edge_z(x);
        if self.weight_b == 0.0 {
            return a;
        }
        a * (1.0 - self.weight_b) + self.fb.upper_edge_z(x) * self.weight_b
    }
}

/// The built-in `configs/wind.toml` (compiled in: the one copy of the defaults).
pub const BUILTIN_WIND_TOML: &str = include_str!("../../../configs/wind.toml");

/// The built-in `configs/tunnel.toml` geometry and `configs/wind.toml` parameters, or, where
/// `$AOSOAR_CONFIG_DIR` is set (the ablation and sensitivity runs of the validation tests,
/// docs/wind.md), that folder's.
pub fn repository_config() -> Result<(TunnelGeometry, WindParams), ConfigError> {
    #[derive(serde::Deserialize)]
    struct TunnelFile {
        geometry: TunnelGeometry,
    }
    let Some(dir) = std::env::var_os("AOSOAR_CONFIG_DIR").map(std::path::PathBuf::from) else {
        let t: TunnelFile =
            aosoar_config::from_toml_str(aosoar_config::BUILTIN_TUNNEL_TOML, "tunnel.toml")?;
        t.geometry
            .validate()
            .map_err(|e| e.in_file("tunnel.toml"))?;
        let p: WindParams = aosoar_config::from_toml_str(BUILTIN_WIND_TOML, "wind.toml")?;
        p.validate().map_err(|e| e.in_file("wind.toml"))?;
        return Ok((t.geometry, p));
    };
    let path = dir.join("tunnel.toml");
    let t: TunnelFile = aosoar_config::load_toml(&path)?;
    t.geometry.validate().map_err(|e| e.in_file(&path))?;
    Ok((t.geometry, WindParams::load(&dir.join("wind.toml"))?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    fn builtin() -> Arc<BuiltinWind> {
        static B: OnceLock<Arc<BuiltinWind>> = OnceLock::new();
        B.get_or_init(|| {
            let (g, p) = repository_config().unwrap();
            Arc::new(BuiltinWind::new(g, p).unwrap())
        })
        .clone()
    }

    fn sampler(speed: f64, slope: f64) -> WindSampler {
        let mut s = WindSource::from_arc(builtin()).sampler();
        s.set_conditions(speed, slope);
        s
    }

    #[test]
    fn zero_inside_solids() {
        let s = sampler(8.5, 23.0);
        let (g, _) = repository_config().unwrap();
        let (xt, zt) = g.ramp_top_edge(23.0);
        for p in [
            [0.5 * xt, 0.0, 0.5 * zt - 0.1], // under the plate
            [1.0, 0.0, -0.3],                // nozzle block below the opening
            [0.3, 0.0, 3.2],                 // nozzle block above it
            [-5.0, 0.0, g.floor_z() - 0.1],  // below the floor
        ] {
            assert_eq!(s.mean(p).velocity, [0.0; 3], "{p:?}");
        }
    }

    #[test]
    fn linear_in_jet_speed_and_jet_flows_downstream() {
        let (a, b) = (sampler(8.0, 23.2), sampler(10.0, 23.2));
        let p = [-1.5, 0.3, 1.8];
        let (va, vb) = (a.mean(p), b.mean(p));
        assert!(va.velocity[0] < -7.0, "{:?}", va.velocity);
        for i in 0..3 {
            assert!((va.velocity[i] * 10.0 / 8.0 - vb.velocity[i]).abs() < 1e-9);
            for j in 0..3 {
                assert!((va.gradient[i][j] * 1.25 - vb.gradient[i][j]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let s = sampler(8.5, 22.6);
        // A point inside a grid cell over the ramp, in the side mixing layer.
        let p = [-1.2137, 1.3011, 1.9713];
        let g = s.mean(p).gradient;
        for j in 0..3 {
            let h = 1e-4;
            let (mut a, mut b) = (p, p);
            a[j] -= h;
            b[j] += h;
            let (va, vb) = (s.mean(a).velocity, s.mean(b).velocity);
            for i in 0..3 {
                let fd = (vb[i] - va[i]) / (2.0 * h);
                // Nodal gradients interpolated vs the exact derivative of the bilinear form:
                // equal to within the curvature over one cell.
                let tol = 0.1 * fd.abs().max(1.0);
                assert!(
                    (fd - g[i][j]).abs() < tol,
                    "d v{i}/d x{j}: fd {fd} vs {}",
                    g[i][j]
                );
            }
        }
    }

    #[test]
    fn side_edges_halve_the_jet() {
        let s = sampler(8.5, 23.2);
        let (g, _) = repository_config().unwrap();
        let y = 0.5 * g.nozzle_width_m;
        let c = s.mean([-2.0, 0.0, 2.0]).velocity[0];
        let e = s.mean([-2.0, y, 2.0]).velocity[0];
        assert!((e / c - 0.5).abs() < 0.01, "{e} / {c}");
        assert!(s.turbulence_intensity([-2.0, y, 2.0]) > 0.1);
        assert!(s.turbulence_intensity([-2.0, 0.0, 2.0]) < 0.01);
    }

    #[test]
    fn held_slope_blend_equals_two_bin_lookup() {
        let mut s = sampler(8.5, 23.1);
        let p = [-1.7, 0.4, 1.9];
        let (a, ta) = (s.mean(p), s.turbulence_intensity(p));
        s.set_conditions(8.5, 23.1);
        assert!(s.blended.is_some());
        let (b, tb) = (s.mean(p), s.turbulence_intensity(p));
        for i in 0..3 {
            assert!((a.velocity[i] - b.velocity[i]).abs() < 1e-5);
            for j in 0..3 {
                assert!((a.gradient[i][j] - b.gradient[i][j]).abs() < 1e-4);
            }
        }
        assert!((ta - tb).abs() < 1e-6);
        s.set_conditions(8.5, 23.15);
        assert!(s.blended.is_none());
    }

    #[test]
    fn slope_interpolation_is_continuous() {
        let p = [-2.0, 0.0, 1.6];
        let a = sampler(8.5, 22.999_999).mean(p).velocity;
        let b = sampler(8.5, 23.0).mean(p).velocity;
        assert!((a[0] - b[0]).abs() < 1e-4 && (a[2] - b[2]).abs() < 1e-4);
    }

    #[test]
    fn upper_edge_rises_over_the_ramp_and_ti_regions() {
        let s = sampler(8.5, 23.2);
        let (g, _) = repository_config().unwrap();
        assert_eq!(s.jet_upper_edge_z(0.3), g.nozzle_height_m);
        let z = s.jet_upper_edge_z(-4.0);
        assert!(z > 2.7 && z < 4.0, "{z}");
        let (xt, zt) = g.ramp_top_edge(23.2);
        // Behind the crest, low: separated; above the jet edge: mixing layer; core: quiet.
        assert!(s.turbulence_intensity([xt - 1.0, 0.0, zt - 0.3]) > 0.1);
        assert!(s.turbulence_intensity([-3.0, 0.0, s.jet_upper_edge_z(-3.0)]) > 0.1);
        assert!(s.turbulence_intensity([-1.0, 0.0, 2.0]) < 0.01);
        // Over the ramp, close to it: between core and mixing.
        let ti = s.turbulence_intensity([0.5 * xt, 0.0, 0.5 * zt + 0.05]);
        assert!(ti > 0.01 && ti < 0.03, "{ti}");
    }

    /// The separated region's reverse flow is strongest near the floor and gone at the crest's
    /// shear layer; the ramp's turbulence does not stop at the top edge.
    #[test]
    fn separated_region_and_turbulence_behind_the_crest() {
        let s = sampler(8.5, 23.2);
        let (g, _) = repository_config().unwrap();
        let (xt, zt) = g.ramp_top_edge(23.2);
        let u = |x: f64, z: f64| s.mean([x, 0.0, z]).velocity[0] / 8.5;
        let floor = u(xt - 1.0, g.floor_z() + 0.05);
        assert!(floor > 0.12 && floor <= 0.15, "near the floor: {floor} U");
        let under = u(xt - 0.5, zt - 0.2);
        assert!(under.abs() < 0.05, "just under the shear layer: {under} U");
        // Across the edge, 0.2 and 0.3 m above it: no step in the intensity.
        for dz in [0.2, 0.3] {
            let ahead = s.turbulence_intensity([xt + 0.05, 0.0, zt + dz]);
            let behind = s.turbulence_intensity([xt - 0.05, 0.0, zt + dz]);
            assert!(
                (behind / ahead - 1.0).abs() < 0.15,
                "{dz} m: {ahead} -> {behind}"
            );
        }
    }

    #[test]
    fn sampler_is_send_and_shares_bins_across_threads() {
        fn send<T: Send + Sync>() {}
        send::<WindSource>();
        send::<BuiltinWind>();
        send::<WindSampler>();
        let src = WindSource::from_arc(builtin());
        let hs: Vec<_> = (0..2)
            .map(|_| {
                let src = src.clone();
                std::thread::spawn(move || {
                    let mut s = src.sampler();
                    s.set_conditions(8.5, 24.1);
                    s.mean([-2.0, 0.0, 2.0]).velocity[0]
                })
            })
            .collect();
        let v: Vec<f64> = hs.into_iter().map(|h| h.join().unwrap()).collect();
        assert_eq!(v[0], v[1]);
        assert!(Arc::ptr_eq(&builtin().field(24.1), &builtin().field(24.1)));
    }
}
