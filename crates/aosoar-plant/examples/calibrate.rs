//! Reproduces the fitted numbers of `configs/aircraft.toml` and prints the figures they give.
//!
//! `cargo run --release -p aosoar-plant --example calibrate [CONFIG_DIR]` (a configuration
//! folder, a copy of `configs/`, to fit an aircraft of your own; default the built-in one)
//!
//! Fits, one number each, in this order (each a 1-D bisection on the full model):
//! - `aero.cd0` (`chain` model): the reference JSBSim model's 0.028 is the whole aircraft's
//!   parasitic drag, its stopped propeller's included; the `chain` propulsion adds the stopped
//!   propeller's drag (blade elements), so the airframe keeps 0.028 less that
//!   (`JSBSIM_CD0`);
//! - `aero.induced_k`: minimum sink at 9.1 m/s (paper, Sec. III-C), with `aero.cd0`;
//! - the `chain` propulsion model (the default):
//!   - `propulsion.motor.friction_torque_nm`: the idle rotor starts windmilling at 9.8 m/s
//!     (paper, Sec. III-C: the sink rate rises sharply there): the stopped propeller's
//!     aerodynamic torque in the 9.8 m/s glide;
//!   - `propulsion.motor.kv_rpm_per_v`: 38 % throttle holds position in the bare 8.5 m/s jet
//!     (paper, Sec. IV-A);
//!   - `propulsion.windmilling_drag_factor`: the band's height, as `curve.cd_windmill` below;
//! - the `curve` model:
//!   - `propulsion.curve.max_rev_per_s`: the same 38 %;
//!   - `propulsion.curve.cd_windmill`: the zero-throttle equilibrium `PROBE_AHEAD_OF_EDGE_M`
//!     ahead of the ramp's top edge lies `TARGET_HEIGHT_ABOVE_EDGE_M` above the edge's height at
//!     8.5 m/s and 23.2 deg (paper, Sec. V: the MAV soared just above the top edge). Straight
//!     above the edge the band turns vertical into the crest's shear layer, so the probe is set
//!     a little ahead.

use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::{SearchWindow, band_thickness, soaring_equilibria};
use aosoar_plant::propulsion::{Propulsion, PropulsionModel};
use aosoar_plant::trim::{GlidePolar, glide, powered};
use aosoar_wind::WindSource;

const TARGET_HEIGHT_ABOVE_EDGE_M: f64 = 0.5;
/// The reference JSBSim model's parasitic drag coefficient of the whole aircraft.
const JSBSIM_CD0: f64 = 0.028;
const PROBE_AHEAD_OF_EDGE_M: f64 = 0.5;

/// Bisection for a sign change of `f` on [lo, hi]; a NaN counts as positive (e.g. "no trim":
/// more of the fitted quantity is needed).
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let positive = |v: f64| v.is_nan() || v > 0.0;
    let flo = positive(f(lo));
    assert_ne!(flo, positive(f(hi)), "no sign change on [{lo}, {hi}]");
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if positive(f(mid)) == flo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn min_sink_speed(cfg: &PlantConfig) -> f64 {
    GlidePolar::new(cfg, 7.0, 9.7, 0.01).minimum_sink().0
}

fn edge_equilibrium_height(cfg: &PlantConfig, wind: &WindSource, jet: f64, slope: f64) -> f64 {
    let polar = GlidePolar::new(cfg, 6.0, 16.0, 0.01);
    let mut s = wind.sampler();
    s.set_conditions(jet, slope);
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(slope);
    let window = SearchWindow {
        behind_m: -PROBE_AHEAD_OF_EDGE_M,
        ahead_m: PROBE_AHEAD_OF_EDGE_M,
        ..Default::default()
    };
    let eq = soaring_equilibria(&polar, &s, &cfg.tunnel, slope, &window);
    eq.iter()
        .filter(|e| e.stable && (e.x_m - x_top - PROBE_AHEAD_OF_EDGE_M).abs() < 1e-9)
        .map(|e| e.z_m - z_top)
        .fold(f64::NAN, f64::min)
}

fn config() -> PlantConfig {
    match std::env::args().nth(1) {
        Some(dir) => {
            PlantConfig::load_folder(std::path::Path::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
        }
        None => PlantConfig::default_config(),
    }
}

fn main() {
    let mut cfg = config();
    let wind = cfg.builtin_wind().expect("wind model");

    if cfg.aircraft.propulsion.model == PropulsionModel::Chain {
        // The stopped propeller's drag as a wing-referenced coefficient (independent of the
        // airspeed: no Reynolds-number effects in the blade elements).
        let v = 9.0;
        let q_s =
            0.5 * cfg.simulation.air_density_kgm3 * v * v * cfg.aircraft.geometry.wing_area_m2;
        let prop = Propulsion::new(&cfg.aircraft.propulsion, cfg.simulation.air_density_kgm3);
        let cd_prop = -prop.thrust_torque(0.0, 0.0, v).0 / q_s;
        cfg.aircraft.aero.cd0 = JSBSIM_CD0 - cd_prop;
        println!(
            "aero.cd0 = {:.4}  (the stopped propeller adds {cd_prop:.4})",
            cfg.aircraft.aero.cd0
        );
    }
    // The onset depends (weakly) on the glide's angle of attack, the minimum sink on the onset.
    for _ in 0..2 {
        if cfg.aircraft.propulsion.model == PropulsionModel::Chain {
            fit_onset(&mut cfg);
        }
        fit_induced_k(&mut cfg);
    }
    match cfg.aircraft.propulsion.model {
        PropulsionModel::Chain => fit_chain(&mut cfg, &wind),
        PropulsionModel::Curve => fit_curve(&mut cfg, &wind),
    }

    // Figures of the configuration as it is (not the fit above).
    let cfg = config();
    let polar = GlidePolar::standard(&cfg);
    let (v_ms, s_ms) = polar.minimum_sink();
    println!("\nthe configuration as it is:");
    println!(
        "  minimum sink {s_ms:.3} m/s at {v_ms:.2} m/s; sink at 10.3 m/s {:.3} m/s (+{:.0} %)",
        polar.sink_rate(10.3),
        100.0 * (polar.sink_rate(10.3) / s_ms - 1.0)
    );
    let t = powered(&cfg, 8.5, 0.0).expect("level trim");
    println!(
        "  bare jet 8.5 m/s: throttle {:.1} %, pitch {:.2} deg, elevator {:.2} deg",
        100.0 * t.throttle,
        t.pitch_rad.to_degrees(),
        t.elevator_rad.to_degrees()
    );
    for (jet, slope) in [(8.5, 23.2), (9.8, 23.2), (8.5, 22.1), (8.5, 25.2)] {
        let mut s = wind.sampler();
        s.set_conditions(jet, slope);
        let (x_top, z_top) = cfg.tunnel.ramp_top_edge(slope);
        let eq = soaring_equilibria(&polar, &s, &cfg.tunnel, slope, &SearchWindow::default());
        let stable: Vec<_> = eq
            .iter()
            .filter(|e| {
                e.stable && e.x_m >= x_top - 1.0 && e.x_m <= x_top + 1.5 && e.z_m <= z_top + 1.5
            })
            .collect();
        let h_edge = edge_equilibrium_height(&cfg, &wind, jet, slope);
        let band = band_thickness(
            &polar,
            &s,
            x_top + PROBE_AHEAD_OF_EDGE_M,
            z_top + h_edge,
            0.1,
        );
        let mean_x = stable.iter().map(|e| e.x_m - x_top).sum::<f64>() / stable.len().max(1) as f64;
        println!(
            "  jet {jet:4.1} m/s slope {slope:4.1} deg: {} stable points in the soaring window, \
             {PROBE_AHEAD_OF_EDGE_M} m ahead of the edge at +{h_edge:.3} m (band {:.0} cm), mean x rel. edge {mean_x:+.2} m",
            stable.len(),
            100.0 * band
        );
    }
}

fn fit_induced_k(cfg: &mut PlantConfig) {
    let k = bisect(0.03, 0.4, |k| {
        let mut c = cfg.clone();
        c.aircraft.aero.induced_k = k;
        min_sink_speed(&c) - 9.1
    });
    cfg.aircraft.aero.induced_k = k;
    println!(
        "aero.induced_k = {k:.4}  (min sink at {:.3} m/s)",
        min_sink_speed(cfg)
    );
}

/// Stopped in the 9.8 m/s glide, the airflow's torque on the propeller is what the friction
/// holds: exactly the onset.
fn fit_onset(cfg: &mut PlantConfig) {
    let rho = cfg.simulation.air_density_kgm3;
    let g = glide(cfg, 9.8).expect("glide trim at 9.8 m/s");
    let v_axial = 9.8 * g.alpha_rad.cos();
    let prop = Propulsion::new(&cfg.aircraft.propulsion, rho);
    let friction = -prop.thrust_torque(0.0, 0.0, v_axial).1;
    cfg.aircraft.propulsion.motor.friction_torque_nm = friction;
    println!("propulsion.motor.friction_torque_nm = {friction:.6}");
}

fn fit_chain(cfg: &mut PlantConfig, wind: &WindSource) {
    let kv = bisect(1200.0, 4000.0, |kv| {
        let mut c = cfg.clone();
        c.aircraft.propulsion.motor.kv_rpm_per_v = kv;
        0.38 - powered(&c, 8.5, 0.0).map_or(f64::NAN, |t| t.throttle)
    });
    cfg.aircraft.propulsion.motor.kv_rpm_per_v = kv;
    println!("propulsion.motor.kv_rpm_per_v = {kv:.1}");
    let factor = bisect(1.0, 8.0, |f| {
        let mut c = cfg.clone();
        c.aircraft.propulsion.windmilling_drag_factor = f;
        edge_equilibrium_height(&c, wind, 8.5, 23.2) - TARGET_HEIGHT_ABOVE_EDGE_M
    });
    cfg.aircraft.propulsion.windmilling_drag_factor = factor;
    println!("propulsion.windmilling_drag_factor = {factor:.3}");
}

fn fit_curve(cfg: &mut PlantConfig, wind: &WindSource) {
    let n = bisect(150.0, 400.0, |n| {
        let mut c = cfg.clone();
        c.aircraft.propulsion.curve.max_rev_per_s = n;
        0.38 - powered(&c, 8.5, 0.0).map_or(f64::NAN, |t| t.throttle)
    });
    cfg.aircraft.propulsion.curve.max_rev_per_s = n;
    println!("propulsion.curve.max_rev_per_s = {n:.1}");

    if std::env::var_os("AOSOAR_DEBUG").is_some() {
        for cd in [0.0, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5] {
            let mut c = cfg.clone();
            c.aircraft.propulsion.curve.cd_windmill = cd;
            eprintln!(
                "cd_windmill {cd}: height {:.3}",
                edge_equilibrium_height(&c, wind, 8.5, 23.2)
            );
        }
    }
    // Bracket the low (near-ramp) band: with much more drag it sinks into the ramp and only the
    // jet's upper shear layer (about 2 m up) keeps a zero crossing.
    let cd = bisect(0.2, 0.6, |cd| {
        let mut c = cfg.clone();
        c.aircraft.propulsion.curve.cd_windmill = cd;
        let h = edge_equilibrium_height(&c, wind, 8.5, 23.2);
        // No equilibrium above the edge: the band lies higher than the window (too little drag).
        h - TARGET_HEIGHT_ABOVE_EDGE_M
    });
    println!("propulsion.curve.cd_windmill = {cd:.4}  (fitted; the config holds the value in use)");
}
