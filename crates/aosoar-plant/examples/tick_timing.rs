//! Plant tick timing robust to a noisy host: the fastest of many short rounds (a round that a
//! neighbour's load did not touch), for before/after comparisons of one change. The criterion
//! bench `plant_tick` gives the distribution.
//!
//! `cargo run --release -p aosoar-plant --example tick_timing -- [hover|drift] [rounds] [ticks]`
//!
//! The scenarios (`hover` at the standby, `drift` into the nozzle block) are the criterion
//! bench's, from `benches/common/mod.rs`.

#[path = "../benches/common/mod.rs"]
mod common;

use aosoar_plant::config::PlantConfig;
use aosoar_plant::plant::Plant;
use common::{JET_SPEED_MPS, SLOPE_DEG, scenarios};
use std::hint::black_box;
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scenario = args.first().map_or("hover", String::as_str);
    let number = |i: usize, default: u64| {
        args.get(i).map_or(default, |a| {
            a.parse().expect("rounds and ticks are integers")
        })
    };
    let (rounds, ticks) = (number(1, 30), number(2, 20_000));
    let cfg = Arc::new(PlantConfig::default_config());
    let wind = cfg.builtin_wind().unwrap();
    let (_, init, cmd) = scenarios(&cfg)
        .into_iter()
        .find(|(name, _, _)| *name == scenario)
        .unwrap_or_else(|| panic!("unknown scenario {scenario:?}: hover or drift"));
    let mut plant = Plant::new(cfg.clone(), &wind, init, JET_SPEED_MPS, SLOPE_DEG, 1).unwrap();
    let mut best = f64::INFINITY;
    let mut all = Vec::new();
    for r in 0..rounds {
        plant.reset(init, JET_SPEED_MPS, SLOPE_DEG, r).unwrap();
        let start = std::time::Instant::now();
        for i in 0..ticks {
            // Open loop the aircraft drifts off; restart it every 2 s of flight.
            if (i > 0 && i % 1000 == 0) || plant.ended().is_some() {
                plant.reset(init, JET_SPEED_MPS, SLOPE_DEG, i).unwrap();
            }
            black_box(plant.step(black_box(&cmd)));
        }
        let per_tick = start.elapsed().as_secs_f64() / ticks as f64;
        best = best.min(per_tick);
        all.push(per_tick);
    }
    all.sort_by(f64::total_cmp);
    println!(
        "plant tick ({scenario}): fastest round {:.0} ns, median {:.0} ns ({} rounds of {} ticks) -> {:.0}x real time",
        best * 1e9,
        all[all.len() / 2] * 1e9,
        rounds,
        ticks,
        cfg.dt_s() / best
    );
}
