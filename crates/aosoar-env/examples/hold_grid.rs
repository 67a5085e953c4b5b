//! Hold each setpoint of a grid over each built-in task's search region for 30 s from the
//! task's start, at the ends of the task's conditions (jet speed x slope), and print the ones
//! whose flight ends: whether the region holds setpoints the closed loop cannot hold without
//! hitting the tunnel (docs/reliability.md).
//!
//! `cargo run --release -p aosoar-env --example hold_grid -- [NX] [NZ]` (grid 6 x 5 by default:
//! x and z each from the region's one end to the other, the heights raised to its clearance
//! floor as an absolute action is).
use aosoar_env::context::Context;
use aosoar_env::episode::{ActionMode, Episode, EpisodeOptions};
use aosoar_env::task::{BUILT_IN, Condition};

fn ends(c: &Condition) -> Vec<f64> {
    let (lo, hi) = c.range();
    if lo == hi { vec![lo] } else { vec![lo, hi] }
}

fn main() {
    let ctx = Context::get(None).unwrap();
    let nx: usize = std::env::args().nth(1).map_or(6, |s| s.parse().unwrap());
    let nz: usize = std::env::args().nth(2).map_or(5, |s| s.parse().unwrap());
    let (mut flown, mut failed) = (0, 0);
    for (name, _) in BUILT_IN {
        let (task, wind) = match ctx.make_task(name, None, None, None) {
            Ok(t) => t,
            Err(e) => {
                println!("{name}: skipped ({e})");
                continue;
            }
        };
        let r = &task.search_region;
        for jet in ends(&task.conditions.jet_speed_mps) {
            for slope in ends(&task.conditions.slope_deg) {
                let opts = EpisodeOptions {
                    jet_speed_mps: Some(Condition::Constant(jet)),
                    slope_deg: Some(Condition::Constant(slope)),
                    ..Default::default()
                };
                for i in 0..nx {
                    for k in 0..nz {
                        let a = r.x_from_edge_m[0]
                            + (r.x_from_edge_m[1] - r.x_from_edge_m[0]) * i as f64
                                / (nx - 1) as f64;
                        let b = r.z_above_edge_m[0]
                            + (r.z_above_edge_m[1] - r.z_above_edge_m[0]) * k as f64
                                / (nz - 1) as f64;
                        let mut e = match Episode::with_options(
                            &task,
                            ctx.config.clone(),
                            ctx.controller,
                            wind.clone(),
                            1,
                            true,
                            &opts,
                        ) {
                            Ok(e) => e,
                            Err(err) => {
                                println!("{name} jet {jet} slope {slope}: no start: {err}");
                                continue;
                            }
                        };
                        flown += 1;
                        let steps = (30.0 / task.decision_period_s).ceil() as usize;
                        for _ in 0..steps {
                            let d = e.step_action(a, b, ActionMode::Absolute).unwrap();
                            if let Some(end) = d.end {
                                failed += 1;
                                let sp = e.flight().setpoint();
                                println!(
                                    "{name:12} jet {jet:4.1} slope {slope:4.1} a {a:5.2} b {b:5.2} (sp x {:.2} z {:.2}): {} at {:.1} s",
                                    sp[0],
                                    sp[2],
                                    end.reason(),
                                    d.time_s
                                );
                                break;
                            }
                            if d.truncated {
                                break;
                            }
                        }
                    }
                }
            }
        }
    }
    println!("{failed} of {flown} flights ended");
}
