//! Hold each setpoint of a grid over each built-in task's search region for 30 s from the
//! task's start, at the ends of the task's conditions (jet speed x slope), and print the ones
//! whose flight ends: whether the region holds setpoints the closed loop cannot hold without
//! hitting the tunnel (docs/reliability.md; the `hold` test flies the same grid).
//!
//! `cargo run --release -p aosoar-env --example hold_grid -- [NX] [NZ] [CONFIG_DIR]` (grid 6 x 5
//! by default: x and z each from the region's one end to the other, the heights raised to its
//! clearance floor as an absolute action is; a configuration folder as the env's `config`).
use aosoar_env::context::Context;
use aosoar_env::task::BUILT_IN;

#[path = "../tests/common/hold.rs"]
mod hold;

fn main() {
    let ctx = Context::get(std::env::args().nth(3).map(Into::into)).unwrap();
    let nx: usize = std::env::args().nth(1).map_or(6, |s| s.parse().unwrap());
    let nz: usize = std::env::args().nth(2).map_or(5, |s| s.parse().unwrap());
    let (mut flown, mut ended) = (0, 0);
    for (name, _) in BUILT_IN {
        match hold::hold_grid(&ctx, name, nx, nz) {
            Ok((n, lines)) => {
                flown += n;
                ended += lines.len();
                for l in lines {
                    println!("{l}");
                }
            }
            Err(e) => println!("{name}: skipped ({e})"),
        }
    }
    println!("{ended} of {flown} flights ended");
}
