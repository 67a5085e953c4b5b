//! Zero-throttle soaring equilibria: the places where the aircraft can hold its position without
//! power. With zero ground speed the air-relative velocity is minus the local wind, so a power-off
//! trim exists exactly where the glide polar's sink rate at the local wind speed equals the local
//! updraft (see [`crate::trim`]): `excess updraft = w - sink(|v|) = 0` (paper, Sec. V).

use crate::trim::GlidePolar;
use aosoar_config::TunnelGeometry;
use aosoar_wind::WindSampler;

/// Updraft minus the still-air sink rate at the local wind speed, m/s (NaN where the local wind is
/// too slow for any glide, e.g. inside solids or in the separated region).
pub fn excess_updraft(polar: &GlidePolar, wind: &WindSampler, x: f64, y: f64, z: f64) -> f64 {
    let v = wind.mean([x, y, z]).velocity;
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v[2] - polar.sink_rate(speed)
}

/// One zero-throttle equilibrium point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    pub x_m: f64,
    pub z_m: f64,
    /// Local wind speed = the airspeed there, m/s.
    pub airspeed_mps: f64,
    /// Vertically stable: the excess updraft falls with height (too high, it sinks back; too
    /// low, it is lifted).
    pub stable: bool,
}

/// Search settings: the window around the ramp's top edge and the grid steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchWindow {
    pub behind_m: f64,
    pub ahead_m: f64,
    pub above_m: f64,
    pub clearance_m: f64,
    pub dx_m: f64,
    pub dz_m: f64,
}

impl Default for SearchWindow {
    /// 2.5 m either side of the top edge, up to 2.5 m above it, 5 cm clear of the ramp.
    fn default() -> Self {
        Self {
            behind_m: 2.5,
            ahead_m: 2.5,
            above_m: 2.5,
            clearance_m: 0.05,
            dx_m: 0.02,
            dz_m: 0.01,
        }
    }
}

/// All zero crossings of the excess updraft on vertical lines through the window, refined by
/// bisection to 0.1 mm. The wind sampler must already be set to the conditions of interest.
pub fn soaring_equilibria(
    polar: &GlidePolar,
    wind: &WindSampler,
    geometry: &TunnelGeometry,
    slope_deg: f64,
    window: &SearchWindow,
) -> Vec<Equilibrium> {
    let (x_top, z_top) = geometry.ramp_top_edge(slope_deg);
    let f = |x: f64, z: f64| excess_updraft(polar, wind, x, 0.0, z);
    let nx = ((window.behind_m + window.ahead_m) / window.dx_m).round() as usize;
    let mut out = Vec::new();
    for ix in 0..=nx {
        let x = x_top - window.behind_m + ix as f64 * window.dx_m;
        if x >= geometry.ramp_hinge_x_m {
            break;
        }
        let ground = geometry
            .ramp_surface_z(x, slope_deg)
            .unwrap_or(if x < x_top { geometry.floor_z() } else { 0.0 });
        let z0 = ground + window.clearance_m;
        let z1 = z_top + window.above_m;
        let nz = ((z1 - z0) / window.dz_m).ceil().max(1.0) as usize;
        let mut prev = (z0, f(x, z0));
        for iz in 1..=nz {
            let z = z0 + iz as f64 * window.dz_m;
            let e = f(x, z);
            if prev.1.is_finite() && e.is_finite() && (prev.1 > 0.0) != (e > 0.0) {
                let (mut lo, mut hi) = (prev.0, z);
                let sign_lo = prev.1 > 0.0;
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if (f(x, mid) > 0.0) == sign_lo {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-4 {
                        break;
                    }
                }
                let zr = 0.5 * (lo + hi);
                let v = wind.mean([x, 0.0, zr]).velocity;
                out.push(Equilibrium {
                    x_m: x,
                    z_m: zr,
                    airspeed_mps: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                    stable: sign_lo,
                });
            }
            prev = (z, e);
        }
    }
    out
}

/// Thickness (m) of the feasible band through the equilibrium at (`x`, `z_center`): the
/// contiguous height range around it over which |excess updraft| < `tolerance_mps` (paper,
/// Sec. V: 10-20 cm at 0.1 m/s), scanned in 2 mm steps up to 1 m either way.
pub fn band_thickness(
    polar: &GlidePolar,
    wind: &WindSampler,
    x: f64,
    z_center: f64,
    tolerance_mps: f64,
) -> f64 {
    let dz = 0.002;
    let inside = |z: f64| {
        let e = excess_updraft(polar, wind, x, 0.0, z);
        e.is_finite() && e.abs() < tolerance_mps
    };
    let extent = |dir: f64| {
        (1..=500)
            .take_while(|&i| inside(z_center + dir * i as f64 * dz))
            .count()
    };
    if !inside(z_center) {
        return 0.0;
    }
    (1 + extent(1.0) + extent(-1.0)) as f64 * dz
}

/// The air-relative airspeed (m/s) and flight-path angle (rad, negative descending) of an
/// aircraft holding `pos` (tunnel frame, m) with zero ground speed in the local mean wind: the
/// air comes from upstream (-u) and rises (w), so the path angle is atan2(-w, -u). The inputs of
/// the trim that holds it there.
pub fn hover_flight_path(wind: &WindSampler, pos: [f64; 3]) -> (f64, f64) {
    let v = wind.mean(pos).velocity;
    let airspeed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (airspeed, (-v[2]).atan2(-v[0]))
}

/// The standby position of the paper (Sec. IV-A): on the vertical `ahead_m` ahead of the ramp's
/// top edge, the lowest point above the zero-throttle band where holding position needs
/// `throttle` (0..1) — found by bisection on the full model's trim for the local wind.
pub fn standby_position(
    cfg: &crate::config::PlantConfig,
    wind: &WindSampler,
    slope_deg: f64,
    ahead_m: f64,
    throttle: f64,
) -> Option<(f64, f64)> {
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(slope_deg);
    let x = x_top + ahead_m;
    let needed = |z: f64| {
        let (speed, gamma) = hover_flight_path(wind, [x, 0.0, z]);
        crate::trim::powered(cfg, speed, gamma).map(|t| t.throttle)
    };
    // Scan up from the ramp in 5 cm steps to the first trim needing at least `throttle`.
    let ground = cfg
        .tunnel
        .ramp_surface_z(x, slope_deg)
        .unwrap_or(z_top.min(0.0));
    let top = wind.jet_upper_edge_z(x) - 0.3;
    let mut lo = None;
    let mut z = ground + 0.1;
    while z < top {
        match needed(z) {
            Ok(t) if t >= throttle => {
                let (mut a, mut b) = (lo?, z);
                for _ in 0..30 {
                    let m = 0.5 * (a + b);
                    if needed(m).is_ok_and(|t| t >= throttle) {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                return Some((x, 0.5 * (a + b)));
            }
            Ok(_) => lo = Some(z),
            Err(_) => {}
        }
        z += 0.05;
    }
    None
}
