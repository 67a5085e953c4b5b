//! One 500 Hz tick of the plant at the standby region over the ramp: wind with turbulence,
//! aerodynamics, RK4, geometry check, sensors. Prints the real-time factor.
//!
//! `cargo bench -p aosoar-plant --bench plant_tick`

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::{Plant, hover_start};
use aosoar_plant::trim::powered;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let cfg = Arc::new(PlantConfig::default_config());
    let wind = cfg.builtin_wind().unwrap();
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(23.2);
    let t = powered(&cfg, 8.5, 0.0).unwrap();
    let init = hover_start(
        Vector3::new(x_top + 0.5, 0.0, z_top + 0.6),
        t.pitch_rad,
        t.elevator_rad,
        t.throttle,
    );
    let cmd = ActuatorCommand {
        surfaces: Surfaces {
            elevator: t.elevator_rad,
            ..Default::default()
        },
        throttle: t.throttle,
    };
    let mut plant = Plant::new(cfg.clone(), &wind, init, 8.5, 23.2, 1).unwrap();
    let mut ticks = 0u64;
    c.bench_function(
        "plant tick (turbulence, aero, RK4, geometry, sensors)",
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
        "plant tick: {:.0} ns -> {:.0}x real time (tick {} ms)",
        per_tick * 1e9,
        cfg.dt_s() / per_tick,
        cfg.dt_s() * 1e3
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
