//! One 500 Hz tick of the plant: wind with turbulence, aerodynamics, RK4, geometry check,
//! sensors, in two scenarios (8.5 m/s, 23.2 deg). Prints the real-time factor.
//!
//! * `hover`: trimmed at the standby position (1.2 m ahead of the ramp's top edge, 20 % throttle,
//!   where the tasks start): the typical tick.
//! * `drift`: the bare-jet trim put 0.6 m over the ramp, which flies open loop into the nozzle
//!   block within ~1.6 s: the worst case for the geometry check, whose exact queries then run
//!   often, close to a surface.
//!
//! `cargo bench -p aosoar-plant --bench plant_tick`; for before/after comparisons on a noisy
//! host, `cargo run --release -p aosoar-plant --example tick_timing` (fastest of many rounds).

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::standby_position;
use aosoar_plant::plant::{InitialState, Plant, hover_start, trimmed_hover};
use aosoar_plant::trim::powered;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;
use std::sync::Arc;

fn scenarios(cfg: &PlantConfig) -> Vec<(&'static str, InitialState, ActuatorCommand)> {
    let wind = cfg.builtin_wind().unwrap();
    let mut s = wind.sampler();
    s.set_conditions(8.5, 23.2);
    let (x, z) = standby_position(cfg, &s, 23.2, 1.2, 0.2).expect("a standby position");
    let (hover, hover_cmd) = trimmed_hover(cfg, &s, Vector3::new(x, 0.0, z)).unwrap();
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(23.2);
    let t = powered(cfg, 8.5, 0.0).unwrap();
    let drift = hover_start(
        Vector3::new(x_top + 0.5, 0.0, z_top + 0.6),
        t.pitch_rad,
        t.elevator_rad,
        t.throttle,
    );
    let drift_cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: t.throttle,
    };
    vec![("hover", hover, hover_cmd), ("drift", drift, drift_cmd)]
}

fn bench(c: &mut Criterion) {
    let cfg = Arc::new(PlantConfig::default_config());
    let wind = cfg.builtin_wind().unwrap();
    for (name, init, cmd) in scenarios(&cfg) {
        let mut plant = Plant::new(cfg.clone(), &wind, init, 8.5, 23.2, 1).unwrap();
        let mut ticks = 0u64;
        c.bench_function(
            &format!("plant tick, {name} (turbulence, aero, RK4, geometry, sensors)"),
            |b| {
                b.iter(|| {
                    // Open loop the aircraft drifts off; restart it every 2 s of flight.
                    ticks += 1;
                    if ticks.is_multiple_of(1000) || plant.ended().is_some() {
                        plant.reset(init, 8.5, 23.2, ticks).unwrap();
                    }
                    black_box(plant.step(black_box(&cmd)));
                })
            },
        );
        // Real-time factor from a plain timing loop (criterion prints the per-tick statistics).
        let n: u64 = 200_000;
        let start = std::time::Instant::now();
        for i in 0..n {
            if i.is_multiple_of(1000) || plant.ended().is_some() {
                plant.reset(init, 8.5, 23.2, i).unwrap();
            }
            black_box(plant.step(&cmd));
        }
        let per_tick = start.elapsed().as_secs_f64() / n as f64;
        println!(
            "plant tick, {name}: {:.0} ns -> {:.0}x real time (tick {} ms)",
            per_tick * 1e9,
            cfg.dt_s() / per_tick,
            cfg.dt_s() * 1e3
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
