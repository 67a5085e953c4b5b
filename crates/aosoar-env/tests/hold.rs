//! Every setpoint of a task's search region can be held without hitting the tunnel: a 6 x 5 grid
//! of absolute setpoints over each built-in task's region, each held for 30 s from the task's
//! start at the ends of its conditions (630 flights), and none ends. What the guidance does to
//! make this so (the descent bound, the airspeed floor and the fence ahead, `controller.toml`)
//! is in docs/control.md; the grid's last result in docs/reliability.md.
//!
//! `cargo test --release -p aosoar-env --test hold -- --nocapture`

#[path = "common/hold.rs"]
mod hold;

use aosoar_env::context::Context;
use aosoar_env::task::BUILT_IN;
use rayon::prelude::*;

#[test]
fn every_setpoint_of_every_search_region_is_held_for_30_s_without_a_crash() {
    let ctx = Context::get(None).unwrap();
    // One task a thread (rayon's pool, as the batch uses).
    let results: Vec<(&str, hold::GridResult)> = BUILT_IN
        .par_iter()
        .map(|(n, _)| (*n, hold::hold_grid(&ctx, n, 6, 5)))
        .collect();
    let (mut flown, mut ended) = (0, Vec::new());
    for (name, r) in results {
        match r {
            Ok((n, lines)) => {
                println!("{name}: {n} flights, {} ended", lines.len());
                flown += n;
                ended.extend(lines);
            }
            // Only a task whose CFD field is not on this machine may be missing.
            Err(e) if name == "cfd_21" && e.contains("no file") => {
                println!("{name}: skipped ({e})")
            }
            Err(e) => panic!("{name}: {e}"),
        }
    }
    assert!(flown >= 500, "only {flown} flights");
    assert!(
        ended.is_empty(),
        "{} of {flown} flights ended:\n{}",
        ended.len(),
        ended.join("\n")
    );
}
