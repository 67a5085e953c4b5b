//! One 500 Hz tick of the plant: wind with turbulence, aerodynamics, RK4, geometry check,
//! sensors, in the scenarios of `common/mod.rs` (hover at the standby; open-loop drift into the
//! nozzle block). Prints the real-time factor.
//!
//! `cargo bench -p aosoar-plant --bench plant_tick`; for before/after comparisons on a noisy
//! host, `cargo run --release -p aosoar-plant --example tick_timing` (fastest of many rounds).

mod common;

use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::Plant;
use common::{JET_SPEED_MPS, SLOPE_DEG, scenarios};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let cfg = Arc::new(PlantConfig::default_config());
    let wind = cfg.builtin_wind().unwrap();
    for (name, init, cmd) in scenarios(&cfg) {
        let mut plant = Plant::new(cfg.clone(), &wind, init, JET_SPEED_MPS, SLOPE_DEG, 1).unwrap();
        let mut ticks = 0u64;
        c.bench_function(
            &format!("plant tick, {name} (turbulence, aero, RK4, geometry, sensors)"),
            |b| {
                b.iter(|| {
                    // Open loop the aircraft drifts off; restart it every 2 s of flight.
                    ticks += 1;
                    if ticks.is_multiple_of(1000) || plant.ended().is_some() {
                        plant.reset(init, JET_SPEED_MPS, SLOPE_DEG, ticks).unwrap();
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
                plant.reset(init, JET_SPEED_MPS, SLOPE_DEG, i).unwrap();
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
