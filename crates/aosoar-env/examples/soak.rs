//! The soak: many random decisions across the built-in tasks, and many generated configurations,
//! counting what must never happen — panics, non-finite outputs, hangs — and the resident memory's
//! growth. What `make soak` runs; its last result is in docs/reliability.md.
//!
//! `cargo run --release -p aosoar-env --example soak -- [--decisions N] [--configs N]
//! [--decision-period-s S] [--envs N] [--threads N] [--seed N]`
//!
//! Decisions: a batch of `--envs` envs per task (next-step autoreset), its share of `--decisions`
//! random actions, delta or absolute, a tenth of them far outside the action's range (the batch
//! clips them to the search region). Configurations: each perturbs 1-3 numbers of the built-in
//! `aircraft.toml`, `controller.toml` and `simulation.toml` (times a factor between 1/4 and 4,
//! or negated, zeroed, or made huge), is loaded as a folder is, and when it loads, flies four
//! decisions of the default task from the standby. The tunnel and the wind are not perturbed
//! (each wind model takes seconds to build). A watchdog aborts the run (exit code 2) when nothing
//! progresses for 60 s: a hang.

use aosoar_env::batch::{ActionMode, Batch, StepBuffers};
use aosoar_env::context::Context;
use aosoar_env::task::{BUILT_IN, Task};
use aosoar_plant::config::PlantConfig;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

#[path = "../tests/common/perturb.rs"]
mod perturb;
use perturb::{Outcome, PERTURBED, Perturbation, fly_config, perturb};

struct Args {
    decisions: u64,
    configs: u64,
    decision_period_s: f64,
    envs: usize,
    threads: usize,
    seed: u64,
}

fn args() -> Args {
    let mut a = Args {
        decisions: 1_000_000,
        configs: 10_000,
        decision_period_s: 0.5,
        envs: 8,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        seed: 1,
    };
    let v: Vec<String> = std::env::args().skip(1).collect();
    for pair in v.chunks(2) {
        let value = pair.get(1).map(String::as_str).unwrap_or("");
        let bad = || -> ! {
            eprintln!("soak: {} {value:?}: not a number", pair[0]);
            std::process::exit(64)
        };
        match pair[0].as_str() {
            "--decisions" => a.decisions = value.parse::<f64>().unwrap_or_else(|_| bad()) as u64,
            "--configs" => a.configs = value.parse::<f64>().unwrap_or_else(|_| bad()) as u64,
            "--decision-period-s" => a.decision_period_s = value.parse().unwrap_or_else(|_| bad()),
            "--envs" => a.envs = value.parse().unwrap_or_else(|_| bad()),
            "--threads" => a.threads = value.parse().unwrap_or_else(|_| bad()),
            "--seed" => a.seed = value.parse().unwrap_or_else(|_| bad()),
            other => {
                eprintln!(
                    "soak: unknown option {other} (--decisions, --configs, --decision-period-s, \
                     --envs, --threads, --seed)"
                );
                std::process::exit(64)
            }
        }
    }
    a
}

/// Resident memory, MiB (Linux; 0 elsewhere).
fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map_or(0.0, |pages| pages * 4096.0 / (1024.0 * 1024.0))
}

/// Seconds since the start at the last progress, read by the watchdog.
static PROGRESS_MS: AtomicU64 = AtomicU64::new(0);

fn progressed(start: Instant) {
    PROGRESS_MS.store(start.elapsed().as_millis() as u64, Ordering::Relaxed);
}

fn watchdog(start: Instant) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_secs(5));
            let idle = start.elapsed().as_millis() as u64 - PROGRESS_MS.load(Ordering::Relaxed);
            if idle > 60_000 {
                eprintln!("soak: HANG: no progress for {} s", idle / 1000);
                std::process::exit(2);
            }
        }
    });
}

#[derive(Default)]
struct Counts {
    decisions: u64,
    episodes_ended: u64,
    errors: u64,
    panics: u64,
    non_finite: u64,
    slowest_step_s: f64,
}

/// Each task's counts, and the resident memory (MiB) after the first half and at the end.
fn soak_decisions(
    a: &Args,
    ctx: &Arc<Context>,
    start: Instant,
) -> (Vec<(String, Counts)>, f64, f64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(a.seed);
    let tasks: Vec<(Task, aosoar_wind::WindSource)> = BUILT_IN
        .iter()
        .filter_map(
            |(name, _)| match ctx.make_task(name, Some(a.decision_period_s), None, None) {
                Ok(t) => Some(t),
                Err(e) => {
                    println!("  {name}: skipped ({e})");
                    None
                }
            },
        )
        .collect();
    let per_task = a.decisions / tasks.len().max(1) as u64;
    let mut runs: Vec<_> = tasks
        .into_iter()
        .map(|(task, wind)| {
            let mode = if rng.random_bool(0.5) {
                ActionMode::Delta
            } else {
                ActionMode::Absolute
            };
            let mut b = Batch::new(
                task.clone(),
                ctx.config.clone(),
                ctx.controller,
                wind,
                true,
                mode,
                a.envs,
                a.threads,
            );
            let mut buf = StepBuffers::new(a.envs);
            b.reset(rng.random(), &mut buf.obs)
                .expect("a batch of a built-in task resets");
            (task, mode, b, buf, Counts::default())
        })
        .collect();
    let mut rss = vec![];
    // Two halves: the memory after the first (every task's wind loaded, every batch warm) against
    // after the second is the growth that a leak would show.
    for half in 1..=2 {
        for (task, mode, b, buf, c) in &mut runs {
            let mut actions = vec![0.0; 2 * a.envs];
            while c.decisions < per_task * half / 2 {
                for v in &mut actions {
                    *v = if rng.random_bool(0.1) {
                        rng.random_range(-100.0..100.0)
                    } else {
                        rng.random_range(-1.0..1.0)
                    };
                }
                if *mode == ActionMode::Absolute {
                    let r = &task.search_region;
                    for pair in actions.chunks_mut(2) {
                        pair[0] = r.x_from_edge_m[0]
                            + (r.x_from_edge_m[1] - r.x_from_edge_m[0]) * 0.5 * (pair[0] + 1.0);
                        pair[1] = r.z_above_edge_m[0]
                            + (r.z_above_edge_m[1] - r.z_above_edge_m[0]) * 0.5 * (pair[1] + 1.0);
                    }
                }
                let t = Instant::now();
                let stepped = catch_unwind(AssertUnwindSafe(|| b.step(&actions, buf.step_out())));
                c.slowest_step_s = c.slowest_step_s.max(t.elapsed().as_secs_f64());
                match stepped {
                    Ok(Ok(())) => {}
                    Ok(Err(e)) => panic!("a batch step was refused: {e}"),
                    Err(_) => c.panics += 1,
                }
                c.decisions += a.envs as u64;
                c.episodes_ended += buf.terminated.iter().filter(|&&t| t).count() as u64;
                for e in b.errors().into_iter().flatten() {
                    if e.starts_with("panic") {
                        c.panics += 1;
                    } else {
                        c.errors += 1;
                    }
                }
                c.non_finite += buf.obs.iter().filter(|v| !v.is_finite()).count() as u64
                    + buf.reward.iter().filter(|v| !v.is_finite()).count() as u64
                    + buf.info.iter().filter(|v| !v.is_finite()).count() as u64;
                progressed(start);
            }
        }
        rss.push(rss_mib());
    }
    let counts = runs
        .into_iter()
        .map(|(task, _, _, _, c)| (task.name, c))
        .collect();
    (counts, rss[0], rss[1])
}

#[derive(Default)]
struct ConfigCounts {
    made: u64,
    refused_at_load: u64,
    refused_at_start: u64,
    flown: u64,
    ended: u64,
    errors: u64,
    panics: u64,
    non_finite: u64,
    /// Resident memory after the first half of the configurations, MiB.
    rss_half_mib: f64,
}

fn soak_configs(a: &Args, start: Instant) -> ConfigCounts {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(a.seed ^ 0xC0F1);
    let dir = std::env::temp_dir().join(format!("aosoar-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let builtin = PlantConfig::default_config();
    let wind = builtin.builtin_wind().expect("the built-in wind");
    let mut task = Task::load("default").expect("the default task");
    task.decision_period_s = a.decision_period_s;
    let mut c = ConfigCounts::default();
    for k in 0..a.configs {
        if k == a.configs / 2 {
            c.rss_half_mib = rss_mib();
        }
        c.made += 1;
        let mut texts: Vec<String> = PERTURBED.iter().map(|(_, t)| t.to_string()).collect();
        for _ in 0..rng.random_range(1..=3) {
            let file = rng.random_range(0..texts.len());
            let p = Perturbation {
                spot: rng.random_range(0..10_000),
                kind: rng.random_range(0..10),
                log4_factor: rng.random_range(-1.0..1.0),
            };
            texts[file] = perturb(&texts[file], &p).0;
        }
        let seed = rng.random();
        let actions: Vec<(f64, f64)> = (0..4)
            .map(|_| (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
            .collect();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            fly_config(&dir, &texts, &task, &wind, seed, &actions)
        }));
        match outcome {
            Ok(Outcome::RefusedAtLoad) => c.refused_at_load += 1,
            Ok(Outcome::RefusedAtStart) => c.refused_at_start += 1,
            Ok(Outcome::Error) => c.errors += 1,
            Ok(Outcome::Flown { ended, non_finite }) => {
                c.flown += 1;
                c.ended += u64::from(ended);
                c.non_finite += non_finite as u64;
            }
            Err(_) => c.panics += 1,
        }
        progressed(start);
    }
    let _ = std::fs::remove_dir_all(&dir);
    c
}

fn main() {
    let a = args();
    let start = Instant::now();
    watchdog(start);
    // Panics are counted, not printed one by one.
    std::panic::set_hook(Box::new(|_| {}));
    let ctx = Context::get(None).expect("the built-in configuration");
    println!(
        "soak: {} decisions of {} s across the built-in tasks ({} envs a batch, {} threads), {} \
         generated configurations, seed {}",
        a.decisions, a.decision_period_s, a.envs, a.threads, a.configs, a.seed
    );
    let rss0 = rss_mib();
    let t = Instant::now();
    let (decisions, rss_half, rss_end) = soak_decisions(&a, &ctx, start);
    println!(
        "\ndecisions ({:.0} s; resident memory {rss0:.0} MiB at the start, {rss_half:.0} after \
         the first half, {rss_end:.0} at the end):",
        t.elapsed().as_secs_f64()
    );
    println!(
        "  {:12} {:>10} {:>8} {:>7} {:>7} {:>11} {:>13}",
        "task", "decisions", "ended", "errors", "panics", "non-finite", "slowest step"
    );
    let mut total = Counts::default();
    for (name, c) in &decisions {
        println!(
            "  {name:12} {:>10} {:>8} {:>7} {:>7} {:>11} {:>11.3} s",
            c.decisions, c.episodes_ended, c.errors, c.panics, c.non_finite, c.slowest_step_s
        );
        total.decisions += c.decisions;
        total.panics += c.panics;
        total.non_finite += c.non_finite;
        total.errors += c.errors;
    }
    let t = Instant::now();
    let configs = soak_configs(&a, start);
    let rss_configs = rss_mib();
    println!(
        "\nconfigurations ({:.0} s; resident memory {:.0} MiB after the first half, {rss_configs:.0} \
         at the end): {} made, {} refused when loaded, {} refused at the start, {} flown ({} of \
         them ended), {} errors, {} panics, {} non-finite values",
        t.elapsed().as_secs_f64(),
        configs.rss_half_mib,
        configs.made,
        configs.refused_at_load,
        configs.refused_at_start,
        configs.flown,
        configs.ended,
        configs.errors,
        configs.panics,
        configs.non_finite
    );
    let bad = total.panics + total.non_finite + configs.panics + configs.non_finite;
    println!(
        "\nsoak: {} panics, {} non-finite values, 0 hangs, {} errors; resident memory growth over \
         the second halves {:+.1} MiB (decisions) and {:+.1} MiB (configurations); {:.0} s",
        total.panics + configs.panics,
        total.non_finite + configs.non_finite,
        total.errors + configs.errors,
        rss_end - rss_half,
        rss_configs - configs.rss_half_mib,
        start.elapsed().as_secs_f64()
    );
    std::process::exit(if bad == 0 { 0 } else { 1 });
}
