//! Fly a held setpoint and print a trace: `cargo run --release -p aosoar-flight --example hold --
//! <jet m/s> <slope deg> <dx from edge> <dz above edge> <seconds> [turbulence 0/1]`.

use aosoar_autopilot::ControllerConfig;
use aosoar_flight::{CostGains, Flight, Schedule, Setup};
use aosoar_plant::config::PlantConfig;
use std::sync::Arc;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (jet, slope, dx, dz, secs) = (a[0], a[1], a[2], a[3], a[4]);
    let turb = a.get(5).copied().unwrap_or(1.0) > 0.5;
    let plant = Arc::new(match std::env::var_os("AOSOAR_CONFIG_DIR") {
        Some(d) => PlantConfig::load(
            &aosoar_plant::ConfigPaths::from_dir(std::path::Path::new(&d)).unwrap(),
        )
        .unwrap(),
        None => PlantConfig::default_config(),
    });
    let wind = plant.builtin_wind().unwrap();
    let (x_top, z_top) = plant.tunnel.ramp_top_edge(slope);
    let start = if slope == 0.0 {
        [dx, 0.0, dz]
    } else {
        [x_top + dx, 0.0, z_top + dz]
    };
    let setup = Setup {
        plant: plant.clone(),
        controller: ControllerConfig::default_config(),
        wind,
        jet_speed_mps: Schedule::constant(jet),
        slope_deg: Schedule::constant(slope),
        cost_gains: CostGains::default(),
        turbulence: turb,
    };
    let mut f = Flight::new(setup, start, 1).unwrap();
    let every: u64 = std::env::var("EVERY")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let mut k = 0u64;
    let end = f
        .run(secs, |f| {
            k += 1;
            if k.is_multiple_of(every) {
                let s = f.sample();
                println!(
                    "t {:6.1} x {:+.3} y {:+.3} z {:+.3} | roll {:+5.1} pitch {:+5.1} yaw {:+5.1} | thr {:5.1} % | V {:5.2} | elev {:+5.1} ail {:+5.1} rud {:+5.1}",
                    s.time_s, s.position_m[0] - start[0], s.position_m[1], s.position_m[2] - start[2],
                    s.euler_rad[0].to_degrees(), s.euler_rad[1].to_degrees(), s.euler_rad[2].to_degrees(),
                    s.throttle_pct, s.airspeed_mps, s.surfaces_rad[0].to_degrees(),
                    (0.5 * (s.surfaces_rad[1] - s.surfaces_rad[2])).to_degrees(), s.surfaces_rad[3].to_degrees()
                );
                if std::env::var_os("AOSOAR_DEBUG").is_some() {
                    let e = f.autopilot().estimate();
                    let d = f.autopilot().diagnostics();
                    println!(
                        "    est dz {:+.4} dx {:+.4} v {:+.3?} bias {:+.4?} a_ref {:+.3?} pitch_ref {:.3} thr_ref {:.1} sat {}",
                        e.position_t.z - s.position_m[2], e.position_t.x - s.position_m[0],
                        e.velocity_t.as_slice(), e.accel_bias_t.as_slice(), d.reference.accel_reference_t, d.reference.pitch_rad.to_degrees(), d.reference.thrust, d.reference.thrust_saturated_low
                    );
                }
            }
        })
        .unwrap();
    println!(
        "end: {end:?}; mean throttle {:.2} %",
        f.total().mean().throttle_pct
    );
    if std::env::var_os("AOSOAR_DEBUG").is_some() {
        let st = f.plant().state();
        let w = f.plant().wind_at_aircraft();
        let v_air_t = st.velocity_t - w.mean_t - w.gust_t;
        let v_air_b = st
            .attitude_nb
            .inverse_transform_vector(&nalgebra::Vector3::new(v_air_t.x, -v_air_t.y, -v_air_t.z));
        let (_, alpha, beta) = aosoar_plant::aero::alpha_beta(&v_air_b);
        println!(
            "pos {:?} mean wind {:?} flow angle {:.3} deg",
            st.position_t,
            w.mean_t,
            w.mean_t.z.atan2(-w.mean_t.x).to_degrees()
        );
        println!(
            "alpha {:.3} deg beta {:.3} deg, v_air_b {:?}, actuators {:?}",
            alpha.to_degrees(),
            beta.to_degrees(),
            v_air_b,
            f.plant().actuators()
        );
        let t = aosoar_plant::trim::glide(&plant, v_air_b.norm()).unwrap();
        println!(
            "glide trim at that airspeed: alpha {:.3} pitch {:.3} elev {:.3} gamma {:.3}",
            t.alpha_rad.to_degrees(),
            t.pitch_rad.to_degrees(),
            t.elevator_rad.to_degrees(),
            t.gamma_rad.to_degrees()
        );
    }
}
