//! Fits the autopilot's control effectiveness from the plant the way the paper fitted its flight
//! data (Sec. II-A): input steps and the angular accelerations they cause, at several airspeeds,
//! then a least-squares fit of `A + B V^2` per axis. Also the outer loop's lift and thrust
//! effectiveness from angle-of-attack and throttle steps. Prints the values for
//! `configs/controller.toml`.
//!
//! `cargo run --release -p aosoar-flight --example fit_effectiveness [CONFIG_DIR]`
//!
//! With a configuration folder (a copy of `configs/` with an aircraft of your own) it fits that
//! aircraft: refit these after changing the airframe, its mass or inertia, its aerodynamics or its
//! propeller, or the autopilot flies with the effectiveness of the paper's aircraft.
//!
//! Each step is flown in the bare jet (ramp flat, slope 0) at the jet's centre, trimmed for level
//! flight at the jet speed, turbulence off; the response is read off the plant's true angular
//! rate over the first 20 ms after the step (before the rates themselves change the moments).

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::{Plant, hover_start};
use aosoar_plant::trim::powered;
use aosoar_wind::WindSource;
use nalgebra::{UnitQuaternion, Vector3};
use std::sync::Arc;

const START: [f64; 3] = [-1.0, 0.0, 1.4];
const STEP_RAD: f64 = 0.035; // 2 deg

/// (d omega_dot / d deflection) for one surface at airspeed v: regression over the response.
fn surface_step(cfg: &Arc<PlantConfig>, wind: &WindSource, v: f64, which: usize) -> f64 {
    let t = powered(cfg, v, 0.0).expect("level trim");
    let init = hover_start(
        Vector3::from(START),
        t.pitch_rad,
        t.elevator_rad,
        t.throttle,
    );
    let mut p = Plant::new(cfg.clone(), wind, init, v, 0.0, 0).unwrap();
    p.set_turbulence(false);
    let base = Surfaces {
        elevator: t.elevator_rad,
        ..Default::default()
    };
    let mut cmd = ActuatorCommand {
        surfaces: base,
        throttle: t.throttle,
    };
    // Two ticks before the step give the baseline angular acceleration (the trim balances only
    // the longitudinal axes: the propeller's torque still rolls the aircraft).
    p.step(&cmd);
    let axis = match which {
        0 => 1,
        1 => 0,
        _ => 2,
    };
    let deflection = |s: &Surfaces| match which {
        0 => s.elevator,
        1 => 0.5 * (s.aileron_left - s.aileron_right),
        _ => s.rudder,
    };
    match which {
        0 => cmd.surfaces.elevator += STEP_RAD,
        1 => {
            cmd.surfaces.aileron_left += STEP_RAD;
            cmd.surfaces.aileron_right -= STEP_RAD;
        }
        _ => cmd.surfaces.rudder += STEP_RAD,
    }
    let w_before = p.state().omega_b[axis];
    p.step(&ActuatorCommand {
        surfaces: base,
        throttle: t.throttle,
    });
    let omega_dot0 = (p.state().omega_b[axis] - w_before) / p.dt_s();
    let d0 = deflection(&p.actuators().surfaces);
    let mut prev = p.state().omega_b[axis];
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for _ in 0..10 {
        p.step(&cmd);
        let w = p.state().omega_b[axis];
        let wdot = (w - prev) / p.dt_s() - omega_dot0;
        prev = w;
        let dd = deflection(&p.actuators().surfaces) - d0;
        sxy += dd * wdot;
        sxx += dd * dd;
    }
    sxy / sxx
}

/// d(specific force along the lift direction)/d(alpha) at airspeed v, m/s^2 per rad.
fn lift_step(cfg: &Arc<PlantConfig>, wind: &WindSource, v: f64) -> f64 {
    let t = powered(cfg, v, 0.0).expect("level trim");
    let specific_up = |dalpha: f64| {
        let mut init = hover_start(
            Vector3::from(START),
            t.pitch_rad + dalpha,
            t.elevator_rad,
            t.throttle,
        );
        init.body.attitude_nb = UnitQuaternion::from_euler_angles(0.0, t.pitch_rad + dalpha, 0.0);
        let mut p = Plant::new(cfg.clone(), wind, init, v, 0.0, 0).unwrap();
        p.set_turbulence(false);
        // The accelerometer's reading (noise-free: the specific force itself) after one tick.
        p.step(&ActuatorCommand {
            surfaces: Surfaces {
                elevator: t.elevator_rad,
                ..Default::default()
            },
            throttle: t.throttle,
        });
        let s = p.state();
        let f_n = s.attitude_nb * (p.readings().accel_mps2 - Vector3::zeros());
        -f_n.z
    };
    (specific_up(0.01) - specific_up(-0.01)) / 0.02
}

/// d(specific force along body x)/d(throttle units) at the bare-jet trim (9600 units = full).
fn thrust_step(cfg: &Arc<PlantConfig>, v: f64) -> f64 {
    let rho = cfg.simulation.air_density_kgm3;
    let t = powered(cfg, v, 0.0).expect("level trim");
    let a = &cfg.aircraft;
    let propulsion = aosoar_plant::propulsion::Propulsion::new(&a.propulsion, rho);
    let v_axial = v * t.alpha_rad.cos();
    // Steady thrust: the rotor at the speed it settles at for each throttle.
    let f = |throttle: f64| {
        let n = propulsion.steady_rev_per_s(throttle, v_axial);
        propulsion.thrust_torque(throttle, n, v_axial).0
    };
    (f(t.throttle + 0.01) - f(t.throttle - 0.01)) / 0.02 / a.mass.mass_kg / 9600.0
}

fn fit_quadratic(vs: &[f64], ys: &[f64]) -> (f64, f64) {
    // Least squares of y = A + B v^2.
    let n = vs.len() as f64;
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for (v, y) in vs.iter().zip(ys) {
        let x = v * v;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    ((sy - b * sx) / n, b)
}

fn main() {
    let cfg = Arc::new(match std::env::args().nth(1) {
        Some(dir) => {
            PlantConfig::load_folder(std::path::Path::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
        }
        None => PlantConfig::default_config(),
    });
    let wind = cfg.builtin_wind().unwrap();
    let vs = [8.0, 9.0, 10.0, 11.0, 12.0, 13.0];
    for (name, which) in [("pitch_eff", 0), ("roll_eff", 1), ("yaw_eff", 2)] {
        let ys: Vec<f64> = vs
            .iter()
            .map(|&v| surface_step(&cfg, &wind, v, which))
            .collect();
        let (a, b) = fit_quadratic(&vs, &ys);
        println!(
            "{name} = [{a:.4}, {b:.5}]   # samples {:?}",
            ys.iter()
                .map(|y| (y * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
    let lift: Vec<f64> = vs
        .iter()
        .map(|&v| lift_step(&cfg, &wind, v) / (v * v))
        .collect();
    println!(
        "lift_accel_per_rad_per_v2 = {:.4}   # samples {:?}",
        lift.iter().sum::<f64>() / lift.len() as f64,
        lift
    );
    println!(
        "thrust_accel_per_unit = {:.6}   # at the 8.5 m/s bare-jet trim",
        thrust_step(&cfg, 8.5)
    );
}
