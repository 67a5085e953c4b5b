//! One full 500 Hz tick, plant plus autopilot, hovering at the standby region over the ramp with
//! turbulence. Prints the real-time factor. Then the same tick at 21.3 deg in the built-in model
//! and in the shared CFD field of that slope (skipped without `../shared`), in one run, so that the
//! cost of a gridded field's lookup is a ratio on one machine state.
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

/// The closed-loop tick at 21.3 deg in the model and in the shared CFD field, interleaved.
fn bench_gridded(c: &mut Criterion) {
    let plant = Arc::new(PlantConfig::default_config());
    let path = aosoar_config::cfd_dir().join("2d_ojf_213_8.5.csv");
    if !path.is_file() {
        println!("SKIPPED the gridded tick: {} not found", path.display());
        return;
    }
    let model = plant.builtin_model().unwrap();
    let grid = aosoar_wind::Grid::from_csv(&path).unwrap();
    let field = aosoar_wind::GriddedWind::new(
        &grid,
        8.5,
        Some(21.3),
        aosoar_wind::Placement::TopEdge,
        plant.tunnel.clone(),
        plant.wind.clone(),
        Some(&model),
    )
    .unwrap();
    let (x_top, z_top) = plant.tunnel.ramp_top_edge(21.3);
    let start = [x_top + 1.2, 0.0, z_top + 1.3];
    let setup = |wind| Setup {
        plant: plant.clone(),
        controller: ControllerConfig::default_config(),
        wind,
        jet_speed_mps: Schedule::constant(8.5),
        slope_deg: Schedule::constant(21.3),
        cost_gains: CostGains::default(),
        turbulence: true,
    };
    let mut g = c.benchmark_group("closed-loop tick at 21.3 deg");
    for (name, wind) in [
        (
            "built-in model",
            aosoar_wind::WindSource::from_arc(model.clone()),
        ),
        ("CFD field", aosoar_wind::WindSource::new(field)),
    ] {
        let setup = setup(wind);
        let mut flight = Flight::new(setup.clone(), start, 1).unwrap();
        let mut seed = 1;
        g.bench_function(name, |b| {
            b.iter(|| {
                if flight.ended().is_some() {
                    seed += 1;
                    flight = Flight::new(setup.clone(), start, seed).unwrap();
                }
                black_box(flight.tick().unwrap());
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, bench_gridded);
criterion_main!(benches);
