//! One full 500 Hz tick, plant plus autopilot, hovering at the standby region over the ramp with
//! turbulence. Prints the real-time factor.
//!
//! `cargo bench -p aosoar-flight --bench closed_loop_tick`

use aosoar_autopilot::ControllerConfig;
use aosoar_flight::{CostGains, Flight, Schedule, Setup};
use aosoar_plant::config::PlantConfig;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let plant = Arc::new(PlantConfig::default_config());
    let wind = plant.builtin_wind().unwrap();
    let (x_top, z_top) = plant.tunnel.ramp_top_edge(23.2);
    let setup = Setup {
        plant: plant.clone(),
        controller: ControllerConfig::default_config(),
        wind,
        jet_speed_mps: Schedule::constant(8.5),
        slope_deg: Schedule::constant(23.2),
        cost_gains: CostGains::default(),
        turbulence: true,
    };
    let start = [x_top + 0.8, 0.0, z_top + 0.9];
    let mut flight = Flight::new(setup.clone(), start, 1).unwrap();
    let mut seed = 1;
    c.bench_function("closed-loop tick (plant + INDI/WLS autopilot)", |b| {
        b.iter(|| {
            if flight.ended().is_some() {
                seed += 1;
                flight = Flight::new(setup.clone(), start, seed).unwrap();
            }
            black_box(flight.tick().unwrap());
        })
    });
    let n = 100_000;
    let mut flight = Flight::new(setup.clone(), start, 99).unwrap();
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        if flight.tick().unwrap().is_some() {
            flight = Flight::new(setup.clone(), start, 100).unwrap();
        }
    }
    let per_tick = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "closed-loop tick: {:.0} ns -> {:.0}x real time",
        per_tick * 1e9,
        plant.dt_s() / per_tick
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
