//! Hold a grid of absolute setpoints over a built-in task's search region for 30 s from the
//! task's start, at the ends of its conditions (jet speed x slope): the flights that end say
//! where the region holds setpoints the closed loop cannot hold without hitting the tunnel.
//! Shared by the `hold_grid` example and the `hold` test.

use aosoar_env::context::Context;
use aosoar_env::episode::{ActionMode, Episode, EpisodeOptions};
use aosoar_env::task::Condition;

/// How long each setpoint is held, s.
pub const HOLD_S: f64 = 30.0;

/// A flight of the grid that ended, as one line.
pub type Ended = String;

/// The number of flights of a task's grid and the ones that ended, or why it was not flown.
pub type GridResult = Result<(usize, Vec<Ended>), String>;

fn ends(c: &Condition) -> Vec<f64> {
    let (lo, hi) = c.range();
    if lo == hi { vec![lo] } else { vec![lo, hi] }
}

/// Fly the `nx` x `nz` grid (x and z each from the region's one end to the other, the heights
/// raised to its clearance floor as an absolute action is) of the task `name`: the number of
/// flights and the ones that ended. `Err` when the task cannot be made here (e.g. a CFD field
/// that is not on this machine).
pub fn hold_grid(ctx: &Context, name: &str, nx: usize, nz: usize) -> GridResult {
    assert!(nx >= 2 && nz >= 2, "a grid needs 2 points a side");
    let (task, wind) = ctx
        .make_task(name, None, None, None)
        .map_err(|e| e.to_string())?;
    let r = &task.search_region;
    let steps = (HOLD_S / task.decision_period_s).ceil() as usize;
    let (mut flown, mut ended) = (0, Vec::new());
    for jet in ends(&task.conditions.jet_speed_mps) {
        for slope in ends(&task.conditions.slope_deg) {
            let opts = EpisodeOptions {
                jet_speed_mps: Some(Condition::Constant(jet)),
                slope_deg: Some(Condition::Constant(slope)),
                ..Default::default()
            };
            // One start (its standby search) per condition; each setpoint flies from it.
            let mut e = Episode::with_options(
                &task,
                ctx.config.clone(),
                ctx.controller,
                wind.clone(),
                1,
                true,
                &opts,
            )
            .map_err(|err| format!("{name} jet {jet} slope {slope}: no start: {err}"))?;
            let start = e.snapshot();
            for i in 0..nx {
                for k in 0..nz {
                    let fx = i as f64 / (nx - 1) as f64;
                    let fz = k as f64 / (nz - 1) as f64;
                    let a = r.x_from_edge_m[0] + (r.x_from_edge_m[1] - r.x_from_edge_m[0]) * fx;
                    let b = r.z_above_edge_m[0] + (r.z_above_edge_m[1] - r.z_above_edge_m[0]) * fz;
                    e.restore(&start)
                        .map_err(|err| format!("{name}: restore: {err}"))?;
                    flown += 1;
                    for _ in 0..steps {
                        let d = e
                            .step_action(a, b, ActionMode::Absolute)
                            .map_err(|err| format!("{name}: {err}"))?;
                        if let Some(end) = d.end {
                            let sp = e.flight().setpoint();
                            ended.push(format!(
                                "{name:12} jet {jet:4.1} slope {slope:4.1} a {a:5.2} b {b:5.2} \
                                 (setpoint x {:.2} z {:.2}): {} at {:.1} s",
                                sp[0],
                                sp[2],
                                end.reason(),
                                d.time_s
                            ));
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
    Ok((flown, ended))
}
