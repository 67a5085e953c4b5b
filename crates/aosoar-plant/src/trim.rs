//! Steady, wings-level trim of the full model (the same force and moment functions the simulation
//! integrates), solved by Newton's method with a finite-difference Jacobian.
//!
//! Two problems share the solver:
//! - the power-off glide in still air at a given airspeed: unknowns alpha, elevator, pitch; the
//!   sink rate follows (the glide polar);
//! - flight with a given air-relative flight-path angle at a given airspeed (level flight in the
//!   bare jet, or a hover in a rising flow): unknowns alpha, elevator, throttle.
//!
//! An aircraft that holds its position in a locally uniform wind of speed V rising at angle theta
//! flies, relative to the air, at airspeed V on a flight path theta below the horizon: at zero
//! throttle that is possible exactly where the glide polar's sink rate at V equals the updraft
//! V sin(theta) — the "excess updraft = 0" condition of the paper (Sec. V).

use crate::actuators::Actuators;
use crate::aero::Surfaces;
use crate::aircraft::Aircraft;
use crate::config::PlantConfig;
use nalgebra::{Matrix3, Vector3};

/// A trimmed flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    pub airspeed_mps: f64,
    pub alpha_rad: f64,
    pub pitch_rad: f64,
    pub elevator_rad: f64,
    /// Throttle fraction 0..1. A flight path that would need less than zero has no powered trim
    /// (the propeller clamps the throttle at 0, so the solve fails): fly the glide trim there.
    pub throttle: f64,
    /// Air-relative flight-path angle, rad (negative descending).
    pub gamma_rad: f64,
    /// Still-air sink rate, m/s (positive down).
    pub sink_rate_mps: f64,
}

/// Why a trim has no solution.
#[derive(Debug, Clone, PartialEq)]
pub enum TrimError {
    NoConvergence { airspeed_mps: f64 },
    OutOfRange { what: &'static str, value: f64 },
}

impl std::fmt::Display for TrimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrimError::NoConvergence { airspeed_mps } => {
                write!(
                    f,
                    "no trim found at {airspeed_mps} m/s (below stall or beyond control)"
                )
            }
            TrimError::OutOfRange { what, value } => write!(f, "{what} = {value} is out of range"),
        }
    }
}

impl std::error::Error for TrimError {}

/// Residual of the longitudinal equilibrium: body x force, body z force, pitch moment (scaled).
fn residual(
    cfg: &PlantConfig,
    airspeed: f64,
    alpha: f64,
    pitch: f64,
    elevator: f64,
    throttle: f64,
) -> Vector3<f64> {
    let a = &cfg.aircraft;
    let rho = cfg.simulation.air_density_kgm3;
    let v_air_b = Vector3::new(airspeed * alpha.cos(), 0.0, airspeed * alpha.sin());
    let aircraft = Aircraft::new(a, rho);
    let act = Actuators {
        surfaces: Surfaces {
            elevator,
            ..Default::default()
        },
        throttle,
        // Steady flight: the rotor at the speed it settles at.
        rotor_rev_per_s: aircraft.propulsion().steady_rev_per_s(throttle, v_air_b.x),
    };
    let w = aircraft.wrench(&v_air_b, &Vector3::zeros(), &act);
    let weight = a.mass.mass_kg * cfg.simulation.gravity_mps2;
    // Gravity in body axes at this pitch, wings level.
    let gx = -weight * pitch.sin();
    let gz = weight * pitch.cos();
    Vector3::new(
        (w.force.x + gx) / weight,
        (w.force.z + gz) / weight,
        w.moment.y / (weight * a.geometry.mean_chord_m),
    )
}

fn newton<F: Fn(&Vector3<f64>) -> Vector3<f64>>(f: F, mut x: Vector3<f64>) -> Option<Vector3<f64>> {
    for _ in 0..50 {
        let r = f(&x);
        if r.norm() < 1e-11 {
            return Some(x);
        }
        let mut j = Matrix3::zeros();
        for k in 0..3 {
            let mut xp = x;
            let h = 1e-7 * (1.0 + x[k].abs());
            xp[k] += h;
            j.set_column(k, &((f(&xp) - r) / h));
        }
        let dx = j.lu().solve(&(-r))?;
        // Damped step: trim variables move at most ~6 deg per iteration.
        let scale = (0.1 / dx.amax()).min(1.0);
        x += dx * scale;
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    (f(&x).norm() < 1e-9).then_some(x)
}

/// Attached-flow bound: a trim beyond this angle of attack is past the stall.
fn check_attached(cfg: &PlantConfig, alpha: f64, airspeed: f64) -> Result<(), TrimError> {
    if alpha > cfg.aircraft.aero.stall_alpha_rad || alpha < -cfg.aircraft.aero.stall_alpha_rad {
        Err(TrimError::NoConvergence {
            airspeed_mps: airspeed,
        })
    } else {
        Ok(())
    }
}

/// Power-off glide in still air at `airspeed_mps`.
pub fn glide(cfg: &PlantConfig, airspeed_mps: f64) -> Result<Trim, TrimError> {
    if !(airspeed_mps.is_finite() && airspeed_mps > 0.5 && airspeed_mps < 60.0) {
        return Err(TrimError::OutOfRange {
            what: "airspeed_mps",
            value: airspeed_mps,
        });
    }
    let f = |x: &Vector3<f64>| residual(cfg, airspeed_mps, x[0], x[1], x[2], 0.0);
    let x = newton(f, Vector3::new(0.05, -0.05, 0.0))
        .ok_or(TrimError::NoConvergence { airspeed_mps })?;
    check_attached(cfg, x[0], airspeed_mps)?;
    let gamma = x[1] - x[0];
    Ok(Trim {
        airspeed_mps,
        alpha_rad: x[0],
        pitch_rad: x[1],
        elevator_rad: x[2],
        throttle: 0.0,
        gamma_rad: gamma,
        sink_rate_mps: -airspeed_mps * gamma.sin(),
    })
}

/// Flight at `airspeed_mps` on the air-relative flight path `gamma_rad`, throttle free.
pub fn powered(cfg: &PlantConfig, airspeed_mps: f64, gamma_rad: f64) -> Result<Trim, TrimError> {
    if !(airspeed_mps.is_finite() && airspeed_mps > 0.5 && airspeed_mps < 60.0) {
        return Err(TrimError::OutOfRange {
            what: "airspeed_mps",
            value: airspeed_mps,
        });
    }
    if !(gamma_rad.is_finite() && gamma_rad.abs() < 1.2) {
        return Err(TrimError::OutOfRange {
            what: "gamma_rad",
            value: gamma_rad,
        });
    }
    let f = |x: &Vector3<f64>| residual(cfg, airspeed_mps, x[0], x[0] + gamma_rad, x[1], x[2]);
    // A drive train's thrust is flat in the throttle over its dead band, where Newton's step is
    // undefined: start again higher up when the first start lies there.
    let x = [0.3, 0.5, 0.7]
        .iter()
        .find_map(|&t| newton(f, Vector3::new(0.05, 0.0, t)))
        .ok_or(TrimError::NoConvergence { airspeed_mps })?;
    check_attached(cfg, x[0], airspeed_mps)?;
    Ok(Trim {
        airspeed_mps,
        alpha_rad: x[0],
        pitch_rad: x[0] + gamma_rad,
        elevator_rad: x[1],
        throttle: x[2],
        gamma_rad,
        sink_rate_mps: -airspeed_mps * gamma_rad.sin(),
    })
}

/// The power-off glide polar, tabulated for fast lookup (sink rate against airspeed).
#[derive(Debug, Clone)]
pub struct GlidePolar {
    v0: f64,
    dv: f64,
    sink: Vec<f64>,
}

impl GlidePolar {
    /// Tabulate from `v_min` to `v_max` every `dv` m/s; speeds without a trim hold NaN.
    pub fn new(cfg: &PlantConfig, v_min: f64, v_max: f64, dv: f64) -> Self {
        let n = ((v_max - v_min) / dv).round() as usize + 1;
        let sink = (0..n)
            .map(|i| glide(cfg, v_min + i as f64 * dv).map_or(f64::NAN, |t| t.sink_rate_mps))
            .collect();
        Self {
            v0: v_min,
            dv,
            sink,
        }
    }

    /// The default table: 5 to 25 m/s every 0.02 m/s.
    pub fn standard(cfg: &PlantConfig) -> Self {
        Self::new(cfg, 5.0, 25.0, 0.02)
    }

    /// Sink rate at `airspeed_mps` (linear interpolation; NaN outside the table or below stall).
    pub fn sink_rate(&self, airspeed_mps: f64) -> f64 {
        let s = (airspeed_mps - self.v0) / self.dv;
        if !(s >= 0.0 && s <= (self.sink.len() - 1) as f64) {
            return f64::NAN;
        }
        let i = (s.floor() as usize).min(self.sink.len() - 2);
        let f = s - i as f64;
        self.sink[i] * (1.0 - f) + self.sink[i + 1] * f
    }

    /// Airspeed of minimum sink and that sink rate (parabolic refinement around the table's best).
    pub fn minimum_sink(&self) -> (f64, f64) {
        let (i, _) = self
            .sink
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_finite())
            .fold(
                (0, f64::INFINITY),
                |(bi, bs), (i, &s)| if s < bs { (i, s) } else { (bi, bs) },
            );
        let i = i.clamp(1, self.sink.len() - 2);
        let (a, b, c) = (self.sink[i - 1], self.sink[i], self.sink[i + 1]);
        let denom = a - 2.0 * b + c;
        let off = if denom > 0.0 {
            0.5 * (a - c) / denom
        } else {
            0.0
        };
        let v = self.v0 + (i as f64 + off) * self.dv;
        (v, b - 0.25 * (a - c) * off)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aircraft::total_wrench;

    #[test]
    fn glide_trim_balances_forces_and_moments() {
        let cfg = PlantConfig::default_config();
        let t = glide(&cfg, 9.0).unwrap();
        let r = residual(&cfg, 9.0, t.alpha_rad, t.pitch_rad, t.elevator_rad, 0.0);
        assert!(r.norm() < 1e-9);
        assert!(t.sink_rate_mps > 0.0 && t.gamma_rad < 0.0);
    }

    #[test]
    fn no_glide_below_stall() {
        let cfg = PlantConfig::default_config();
        assert!(glide(&cfg, 3.0).is_err());
    }

    #[test]
    fn energy_balance_of_the_glide() {
        // In a steady glide the weight's power equals the drag's: W * sink = D * V.
        let cfg = PlantConfig::default_config();
        let t = glide(&cfg, 9.5).unwrap();
        let a = &cfg.aircraft;
        let v_air_b = Vector3::new(9.5 * t.alpha_rad.cos(), 0.0, 9.5 * t.alpha_rad.sin());
        let act = Actuators {
            surfaces: Surfaces {
                elevator: t.elevator_rad,
                ..Default::default()
            },
            throttle: 0.0,
            rotor_rev_per_s: Aircraft::new(a, cfg.simulation.air_density_kgm3)
                .propulsion()
                .steady_rev_per_s(0.0, v_air_b.x),
        };
        let w = total_wrench(
            a,
            cfg.simulation.air_density_kgm3,
            &v_air_b,
            &Vector3::zeros(),
            &act,
        );
        let drag = -w.force.dot(&v_air_b.normalize());
        let weight = a.mass.mass_kg * cfg.simulation.gravity_mps2;
        assert!((weight * t.sink_rate_mps - drag * 9.5).abs() < 1e-6 * weight);
    }
}
