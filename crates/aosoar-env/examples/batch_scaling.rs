//! Thread scaling of the batch, against the machine's own ceiling, in one run:
//! `cargo run --release -p aosoar-flight --example batch_scaling -- [num_envs] [steps]`.
//!
//! Decisions per second of (a) one episode stepped alone, (b) the batch on 1 thread, (c) the
//! batch on 2 threads, (d) two OS threads each stepping its own episodes with no batch (no joins
//! between decisions): (c)/(b) is the vector env's scaling, (d)/(a) the machine's ceiling for
//! this work. The four are measured in turn, `rounds` times (third argument, default 5), and the
//! medians of the ratios printed: on a shared machine one measurement moves by +-30 %.

use aosoar_autopilot::ControllerConfig;
use aosoar_env::batch::{ActionMode, Batch, StepBuffers};
use aosoar_env::episode::Episode;
use aosoar_env::task::Task;
use aosoar_plant::config::PlantConfig;
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("usize"))
        .collect();
    let n = args.first().copied().unwrap_or(4);
    let steps = args.get(1).copied().unwrap_or(20);
    let rounds = args.get(2).copied().unwrap_or(5);
    let plant = Arc::new(PlantConfig::default_config());
    let wind = plant.builtin_wind().expect("wind");
    let mut task = Task::load("no_ramp").expect("task");
    task.horizon_s = 1e6;
    let c = ControllerConfig::default_config();
    let episode =
        |seed| Episode::new(&task, plant.clone(), c, wind.clone(), seed, true).expect("episode");
    let fly = |e: &mut Episode, k: usize| {
        let sp = e.flight().setpoint();
        for _ in 0..k {
            e.step(sp[0], sp[2]).expect("step");
        }
    };

    let rate = |f: &mut dyn FnMut(), decisions: usize| {
        let t0 = Instant::now();
        f();
        decisions as f64 / t0.elapsed().as_secs_f64()
    };
    let batch_rate = |threads| {
        let mut b = Batch::new(
            task.clone(),
            plant.clone(),
            c,
            wind.clone(),
            true,
            ActionMode::Delta,
            n,
            threads,
        );
        let mut out = StepBuffers::new(n);
        b.reset(0, &mut out.obs).expect("reset");
        let actions = vec![0.0; 2 * n];
        let mut step = || b.step(&actions, out.step_out()).expect("step");
        step();
        rate(
            &mut || {
                for _ in 0..steps {
                    step();
                }
            },
            n * steps,
        )
    };
    let per_thread = n.div_ceil(2);
    let (mut scaling, mut ceiling) = (vec![], vec![]);
    for round in 0..rounds {
        let mut alone = episode(0);
        fly(&mut alone, 1);
        let r_alone = rate(&mut || fly(&mut alone, n * steps), n * steps);
        let r1 = batch_rate(1);
        let r2 = batch_rate(2);
        let mut pairs: Vec<Vec<Episode>> = (0..2)
            .map(|t| {
                (0..per_thread)
                    .map(|i| episode((t * per_thread + i) as u64))
                    .collect()
            })
            .collect();
        let r_two = rate(
            &mut || {
                std::thread::scope(|s| {
                    for eps in pairs.iter_mut() {
                        s.spawn(|| {
                            for e in eps.iter_mut() {
                                fly(e, steps);
                            }
                        });
                    }
                })
            },
            2 * per_thread * steps,
        );
        println!(
            "round {round}: alone {r_alone:6.1}, batch of {n} on 1 thread {r1:6.1}, on 2 threads \
             {r2:6.1} ({:.2}x), 2 free threads {r_two:6.1} ({:.2}x) decisions/s",
            r2 / r1,
            r_two / r_alone
        );
        scaling.push(r2 / r1);
        ceiling.push(r_two / r_alone);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "median over {rounds} rounds: batch 2 threads / 1 thread {:.2}x; 2 free threads / one alone {:.2}x",
        median(&mut scaling),
        median(&mut ceiling)
    );
}
