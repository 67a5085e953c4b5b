//! Plant tick timing robust to a noisy host: the fastest of many short rounds (a round that a
//! neighbour's load did not touch), for before/after comparisons of one change. The criterion
//! bench `plant_tick` gives the distribution.
//!
//! `cargo run --release -p aosoar-plant --example tick_timing -- [hover|drift] [rounds] [ticks]`
//!
//! `hover`: trimmed at the standby position (1.2 m ahead of the ramp's top edge, 20 % throttle, as the tasks start),
//! 8.5 m/s, 23.2 deg, turbulence on: where the env spends its time. `drift`: the bare-jet trim
//! put 0.6 m over the ramp, where it flies open loop into the nozzle block within ~1.6 s: the worst
//! case for the geometry check, whose exact queries run often close to a surface.

use aosoar_plant::actuators::ActuatorCommand;
use aosoar_plant::aero::Surfaces;
use aosoar_plant::config::PlantConfig;
use aosoar_plant::equilibria::standby_position;
use aosoar_plant::plant::{InitialState, Plant, hover_start, trimmed_hover};
use aosoar_plant::trim::powered;
use nalgebra::Vector3;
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
    let (init, cmd) = match scenario {
        "hover" => hover(&cfg, &wind),
        "drift" => drift(&cfg),
        other => panic!("unknown scenario {other:?}: hover or drift"),
    };
    let mut plant = Plant::new(cfg.clone(), &wind, init, 8.5, 23.2, 1).unwrap();
    let mut best = f64::INFINITY;
    let mut all = Vec::new();
    for r in 0..rounds {
        plant.reset(init, 8.5, 23.2, r).unwrap();
        let start = std::time::Instant::now();
        for i in 0..ticks {
            // Open loop the aircraft drifts off; restart it every 2 s of flight.
            if (i > 0 && i % 1000 == 0) || plant.ended().is_some() {
                plant.reset(init, 8.5, 23.2, i).unwrap();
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

fn hover(cfg: &PlantConfig, wind: &aosoar_plant::WindSource) -> (InitialState, ActuatorCommand) {
    let mut s = wind.sampler();
    s.set_conditions(8.5, 23.2);
    let (x, z) = standby_position(cfg, &s, 23.2, 1.2, 0.2).expect("a standby position");
    trimmed_hover(cfg, &s, Vector3::new(x, 0.0, z)).expect("a trim at the standby position")
}

fn drift(cfg: &PlantConfig) -> (InitialState, ActuatorCommand) {
    let (x_top, z_top) = cfg.tunnel.ramp_top_edge(23.2);
    let t = powered(cfg, 8.5, 0.0).unwrap();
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
    (init, cmd)
}
