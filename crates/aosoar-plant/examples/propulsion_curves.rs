//! The propulsion's curves, as CSV on standard output: the propeller's coefficients against the
//! advance ratio, and the steady thrust, rotor speed and shaft torque against the throttle
//! command at several airspeeds, for both ESC drive modes (and the `curve` model beside them).
//!
//! `cargo run --release -p aosoar-plant --example propulsion_curves [CONFIG_DIR] > curves.csv`

use aosoar_plant::config::PlantConfig;
use aosoar_plant::propulsion::{EscDrive, Propulsion, PropulsionModel};

fn config() -> PlantConfig {
    match std::env::args().nth(1) {
        Some(dir) => {
            PlantConfig::load_folder(std::path::Path::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
        }
        None => PlantConfig::default_config(),
    }
}

fn main() {
    let cfg = config();
    let rho = cfg.simulation.air_density_kgm3;
    let p = &cfg.aircraft.propulsion;
    println!("kind,model,drive,airspeed_mps,x,thrust_n,torque_nm,rev_per_s,motor_throttle_pct");
    let mut chain = p.clone();
    chain.model = PropulsionModel::Chain;
    if let Propulsion::Chain(r) = Propulsion::new(&chain, rho) {
        for i in 0..=150 {
            let j = i as f64 * 0.01;
            let (ct, cq) = r.propeller.coefficients(j, rho, p.diameter_m);
            println!("coefficients,chain,,,{j:.3},{ct:.6},{cq:.6},,");
        }
    }
    let mut models = Vec::new();
    for drive in [EscDrive::Freewheeling, EscDrive::Braking] {
        let mut c = chain.clone();
        c.esc.drive = drive;
        models.push(("chain", format!("{drive:?}").to_lowercase(), c));
    }
    let mut curve = p.clone();
    curve.model = PropulsionModel::Curve;
    models.push(("curve", String::new(), curve));
    for (name, drive, params) in &models {
        let prop = Propulsion::new(params, rho);
        for v in [0.0, 8.5, 10.0, 11.0] {
            for i in 0..=200 {
                let throttle = i as f64 * 0.005;
                let n = prop.steady_rev_per_s(throttle, v);
                let (t, q) = prop.thrust_torque(throttle, n, v);
                println!(
                    "steady,{name},{drive},{v},{:.2},{t:.5},{q:.6},{n:.3},{:.3}",
                    100.0 * throttle,
                    100.0 * prop.motor_throttle(throttle)
                );
            }
        }
    }
}
