//! The fixed-pitch propeller over its whole operating range, driven, freewheeling and braked:
//! thrust and torque against rotor speed and axial airspeed from a blade-element estimate.
//!
//! Blade-element momentum theory (Glauert; McCormick, "Aerodynamics, Aeronautics and Flight
//! Mechanics", ch. 6): at each radius the blade's section sees the axial inflow `V_a` and the
//! rotation `Omega r`; its lift and drag (a cambered thin section, blended into a flat plate past
//! stall) balance the momentum flux `4 pi r rho F V_a (V_a - V)` of the annulus, F Prandtl's tip
//! loss. Swirl is neglected (low-pitch propeller). Where the windmilling rotor would extract more
//! than simple momentum theory allows (`V_a < V/2`, the turbulent wake state) the inflow is held
//! at `V/2`.
//!
//! Without Reynolds-number effects thrust and torque scale with the square of the blade's speed:
//! they are tabulated once per geometry in the four-quadrant form (Carlton, "Marine Propellers
//! and Propulsion", ch. 6), `C_T* = T / (1/2 rho (V^2 + (0.7 pi n D)^2) pi D^2/4)` and
//! `C_Q* = Q / (... D)` against the advance angle `beta = atan(V / (0.7 pi n D))`, which spans the
//! static rotor (0) to the stopped one (90 deg) without the singularity of `J = V/(nD)`.

use serde::Deserialize;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

/// `[propulsion.propeller]` of `configs/aircraft.toml`: the blade and its section.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeParams {
    pub blades: u32,
    /// Geometric pitch (the "4" of 8.5x4 in), m: the section's twist is atan(pitch / 2 pi r).
    pub pitch_m: f64,
    pub hub_radius_fraction: f64,
    /// Chord over tip radius at stations of r / R (linear between them).
    pub stations_r_over_radius: Vec<f64>,
    pub chord_over_radius: Vec<f64>,
    pub lift_slope_per_rad: f64,
    pub zero_lift_alpha_deg: f64,
    pub cd_min: f64,
    /// Profile drag rise `cd_min + k (alpha - alpha_0)^2` while attached, k per rad^2.
    pub cd_rise_per_rad2: f64,
    pub stall_alpha_deg: f64,
    /// The flat plate's normal-force coefficient past stall.
    pub flat_plate_cn: f64,
}

/// Points of the advance-angle table, 0..=90 deg.
const TABLE_LEN: usize = 361;
/// Blade elements from hub to tip.
const ELEMENTS: usize = 40;

/// Lift and drag coefficients of the blade's section at angle of attack `alpha` (rad).
fn section(p: &BladeParams, alpha: f64) -> (f64, f64) {
    let a0 = p.zero_lift_alpha_deg.to_radians();
    let cl_att = p.lift_slope_per_rad * (alpha - a0);
    let cd_att = p.cd_min + p.cd_rise_per_rad2 * (alpha - a0) * (alpha - a0);
    let (s, c) = alpha.sin_cos();
    let cl_fp = p.flat_plate_cn * s * c;
    let cd_fp = p.cd_min + p.flat_plate_cn * s * s;
    // Stall blend (Beard & McLain, eq. 4.10) on the angle from zero lift, both signs.
    let m = 40.0;
    let stall = p.stall_alpha_deg.to_radians();
    let x = m * ((alpha - a0).abs() - stall);
    let sigma = 1.0 / (1.0 + (-x).exp());
    (
        (1.0 - sigma) * cl_att + sigma * cl_fp,
        (1.0 - sigma) * cd_att + sigma * cd_fp,
    )
}

fn chord(p: &BladeParams, r_over_radius: f64) -> f64 {
    let (s, c) = (&p.stations_r_over_radius, &p.chord_over_radius);
    if r_over_radius <= s[0] {
        return c[0];
    }
    for k in 1..s.len() {
        if r_over_radius <= s[k] {
            let f = (r_over_radius - s[k - 1]) / (s[k] - s[k - 1]);
            return c[k - 1] + f * (c[k] - c[k - 1]);
        }
    }
    c[c.len() - 1]
}

/// Thrust and torque (per unit density) of the rotor of radius `radius_m` at axial speed `v`
/// and rotation `omega` (rad/s), by blade-element momentum theory.
fn bem(p: &BladeParams, radius_m: f64, v: f64, omega: f64) -> (f64, f64) {
    let b = p.blades as f64;
    let r0 = p.hub_radius_fraction * radius_m;
    let dr = (radius_m - r0) / ELEMENTS as f64;
    let (mut thrust, mut torque) = (0.0, 0.0);
    for k in 0..ELEMENTS {
        let r = r0 + (k as f64 + 0.5) * dr;
        let c = chord(p, r / radius_m) * radius_m;
        let theta = (p.pitch_m / (2.0 * PI * r)).atan();
        let wr = omega * r;
        // Blade and momentum thrust per unit span and density at axial inflow va.
        let loads = |va: f64| {
            let phi = va.atan2(wr);
            let w2 = va * va + wr * wr;
            let (cl, cd) = section(p, theta - phi);
            let (sp, cp) = phi.sin_cos();
            let q = 0.5 * b * w2 * c;
            let f_tip = {
                let f = 0.5 * b * (radius_m - r) / (r * sp.abs().max(1e-3));
                (2.0 / PI) * (-f).exp().clamp(0.0, 1.0).acos()
            };
            let blade_t = q * (cl * cp - cd * sp);
            let blade_q = q * (cl * sp + cd * cp) * r;
            let momentum_t = 4.0 * PI * r * f_tip.max(1e-3) * va * (va - v);
            (blade_t - momentum_t, blade_t, blade_q)
        };
        // The residual falls with the inflow: more inflow, less angle of attack, more momentum.
        let (mut lo, mut hi) = (0.5 * v, v + wr + 1.0);
        let va = if loads(lo).0 <= 0.0 {
            lo
        } else {
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if loads(mid).0 > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let (_, t, q) = loads(va);
        thrust += t * dr;
        torque += q * dr;
    }
    (thrust, torque)
}

/// The four-quadrant coefficients `C_T*(beta)`, `C_Q*(beta)` on `TABLE_LEN` points 0..=90 deg.
fn tabulate(p: &BladeParams, diameter_m: f64) -> (Vec<f64>, Vec<f64>) {
    let radius = 0.5 * diameter_m;
    let area = PI * radius * radius;
    let (mut ct, mut cq) = (Vec::with_capacity(TABLE_LEN), Vec::with_capacity(TABLE_LEN));
    for i in 0..TABLE_LEN {
        let beta = 0.5 * PI * i as f64 / (TABLE_LEN - 1) as f64;
        // Unit resultant speed at 0.7 R: V = sin beta, 0.7 Omega R = cos beta.
        let (v, u07) = beta.sin_cos();
        let omega = u07 / (0.7 * radius);
        let (t, q) = bem(p, radius, v, omega);
        ct.push(t / (0.5 * area));
        cq.push(q / (0.5 * area * diameter_m));
    }
    (ct, cq)
}

/// Tables already made, by geometry: trims build an aircraft per residual.
type Tables = Vec<(BladeParams, f64, Arc<(Vec<f64>, Vec<f64>)>)>;
static TABLES: Mutex<Tables> = Mutex::new(Vec::new());

fn tables(p: &BladeParams, diameter_m: f64) -> Arc<(Vec<f64>, Vec<f64>)> {
    let mut cache = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, _, t)) = cache.iter().find(|(q, d, _)| q == p && *d == diameter_m) {
        return t.clone();
    }
    let t = Arc::new(tabulate(p, diameter_m));
    cache.push((p.clone(), diameter_m, t.clone()));
    if cache.len() > 64 {
        cache.remove(0);
    }
    t
}

/// The propeller of one aircraft in air of one density.
#[derive(Debug, Clone)]
pub struct Propeller {
    table: Arc<(Vec<f64>, Vec<f64>)>,
    /// The turning rotor's drag (negative thrust) over what the blade elements give.
    windmilling_drag_factor: f64,
    /// 0.7 pi D: the section speed at 0.7 R per rev/s, m.
    u07_per_rev: f64,
    /// 1/2 rho pi D^2 / 4 and the same times D.
    thrust_scale: f64,
    torque_scale: f64,
}

impl Propeller {
    pub fn new(p: &BladeParams, diameter_m: f64, windmilling_drag_factor: f64, rho: f64) -> Self {
        let area = PI * diameter_m * diameter_m / 4.0;
        Self {
            table: tables(p, diameter_m),
            windmilling_drag_factor,
            u07_per_rev: 0.7 * PI * diameter_m,
            thrust_scale: 0.5 * rho * area,
            torque_scale: 0.5 * rho * area * diameter_m,
        }
    }

    /// Thrust (N, along body x; negative: drag) and aerodynamic torque (N m, positive resisting
    /// the rotation, negative when the airflow drives the rotor) at rotor speed `rev_per_s` >= 0
    /// and axial airspeed `v_mps` (flow from behind counts as none).
    #[inline]
    pub fn thrust_torque(&self, rev_per_s: f64, v_mps: f64) -> (f64, f64) {
        let v = v_mps.max(0.0);
        let u = rev_per_s.max(0.0) * self.u07_per_rev;
        let q2 = v * v + u * u;
        if q2 == 0.0 {
            return (0.0, 0.0);
        }
        let x = v.atan2(u) * ((TABLE_LEN - 1) as f64 / (0.5 * PI));
        let i = (x as usize).min(TABLE_LEN - 2);
        let f = x - i as f64;
        let (ct, cq) = (&self.table.0, &self.table.1);
        let ct = ct[i] + f * (ct[i + 1] - ct[i]);
        let cq = cq[i] + f * (cq[i + 1] - cq[i]);
        let thrust = self.thrust_scale * q2 * ct;
        // The turning rotor's drag, as the paper's glide polar and flights measure it: the
        // factor's excess grows with the blades' share of the dynamic pressure, cos^2 beta (0 for
        // the stopped rotor, 0.9 freewheeling), a drag on the airframe: the shaft's torque stays
        // the blade elements'.
        let thrust = if thrust < 0.0 {
            thrust * (1.0 + (self.windmilling_drag_factor - 1.0) * u * u / q2)
        } else {
            thrust
        };
        (thrust, self.torque_scale * q2 * cq)
    }

    /// The classical coefficients `C_T = T / (rho n^2 D^4)`, `C_Q = Q / (rho n^2 D^5)` at advance
    /// ratio `j` (for plots and tests).
    pub fn coefficients(&self, j: f64, rho: f64, diameter_m: f64) -> (f64, f64) {
        let n = 10.0;
        let (t, q) = self.thrust_torque(n, j * n * diameter_m);
        (
            t / (rho * n * n * diameter_m.powi(4)),
            q / (rho * n * n * diameter_m.powi(5)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PlantConfig;

    fn prop() -> (Propeller, f64) {
        let c = PlantConfig::default_config();
        let p = &c.aircraft.propulsion;
        (
            Propeller::new(&p.propeller, p.diameter_m, 1.0, 1.225),
            p.diameter_m,
        )
    }

    /// The 8.5x4 in estimate against what small fixed-pitch electric propellers of this class
    /// measure (UIUC propeller database, APC 8x4E-class: C_T ~ 0.08-0.12 static, zero thrust at
    /// J ~ 0.6-0.7, peak efficiency ~ 0.6-0.75 near J ~ 0.5): thrust falls with J to zero, the
    /// torque's zero (freewheeling) lies beyond the thrust's, efficiency below one.
    #[test]
    fn the_blade_element_estimate_has_the_shape_of_measured_small_propellers() {
        let (p, d) = prop();
        let rho = 1.225;
        let (ct0, cq0) = p.coefficients(0.0, rho, d);
        assert!((0.06..0.14).contains(&ct0) && cq0 > 0.0, "{ct0} {cq0}");
        let zero = |f: &dyn Fn(f64) -> f64| {
            (1..400)
                .map(|i| i as f64 * 0.005)
                .find(|&j| f(j) < 0.0)
                .unwrap()
        };
        let j_t = zero(&|j| p.coefficients(j, rho, d).0);
        let j_q = zero(&|j| p.coefficients(j, rho, d).1);
        assert!((0.55..0.8).contains(&j_t), "zero thrust at J = {j_t}");
        assert!(j_q > j_t && j_q < 1.2, "zero torque at J = {j_q}");
        let mut best = 0.0_f64;
        for i in 1..(j_t / 0.01) as usize {
            let j = i as f64 * 0.01;
            let (ct, cq) = p.coefficients(j, rho, d);
            let eta = j * ct / (2.0 * PI * cq);
            assert!(eta < 1.0, "eta {eta} at J {j}");
            best = best.max(eta);
        }
        assert!((0.5..0.85).contains(&best), "peak efficiency {best}");
    }

    /// The stopped rotor drags and turns the windmilling way; the static one pushes; the table
    /// meets both ends without a jump.
    #[test]
    fn the_stopped_rotor_drags_and_is_driven_by_the_airflow() {
        let (p, _) = prop();
        let (t, q) = p.thrust_torque(0.0, 10.0);
        assert!(t < 0.0 && q < 0.0, "{t} {q}");
        let (t, q) = p.thrust_torque(100.0, 0.0);
        assert!(t > 0.0 && q > 0.0);
        let a = p.thrust_torque(1e-6, 10.0);
        assert!((a.0 - p.thrust_torque(0.0, 10.0).0).abs() < 1e-6);
    }
}
