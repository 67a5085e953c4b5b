//! Fixed workload for instruction counting of `wls_alloc` (noise-free, unlike wall-clock timing
//! on a shared host). One scenario per run, each solved warm-started along a smooth trajectory as
//! in the 500 Hz loop:
//!
//! - `outer`: the outer loop's 3 x 3 problem (the bench's standby point, free);
//! - `saturated`: the same with thrust saturated at its lower bound;
//! - `inner`: a 3 x 4 inner-loop problem (roll, pitch, yaw acceleration against elevator, left
//!   and right aileron, rudder at 12 m/s; Wv = I, Wu = I, gamma = 1e6; increments of at most
//!   0.35 rad clipped to the 25 deg throws), with demands that now and then saturate a surface;
//! - `published`: the published 4 x 6 case (as in the bench), cold (6 iterations), scaled a
//!   little differently at every call.
//!
//! ```text
//! cargo build --release -p aosoar-autopilot --example wls_count
//! valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/wls_count inner
//! callgrind_annotate --inclusive=yes cg.out | grep wls_alloc
//! ```
//!
//! Prints the number of calls, the mean iterations and a checksum of the solutions' bits (to
//! check that a change to the solver leaves its results bit-identical).

use aosoar_autopilot::allocation::{WlsProblem, WlsSettings, wls_alloc};
use std::hint::black_box;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{THRUST_MAX_CMD, outer, published};

/// Ticks per scenario (two periods of the 256-tick demand).
const TICKS: usize = 512;

fn demand(k: usize, scale: f64, down_offset: f64) -> [f64; 3] {
    let t = (k % 256) as f64 * std::f64::consts::TAU / 256.0;
    [
        scale * t.sin(),
        0.5 * scale * (2.0 * t).cos(),
        down_offset + 0.3 * scale * (3.0 * t).sin(),
    ]
}

struct Tally {
    calls: usize,
    iterations: usize,
    saturated: usize,
    checksum: u64,
}

impl Tally {
    fn add(&mut self, s: &aosoar_autopilot::allocation::WlsSolution) {
        assert!(s.converged);
        self.calls += 1;
        self.iterations += s.iterations;
        for (x, sat) in s.u().iter().zip(s.saturation()) {
            self.checksum = self.checksum.rotate_left(7) ^ x.to_bits();
            self.checksum = self.checksum.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            if *sat != aosoar_autopilot::allocation::Saturation::Free {
                self.saturated += 1;
            }
        }
        self.checksum ^= s.cost.to_bits();
    }
}

fn run_outer(scale: f64, down_offset: f64, t: &mut Tally) {
    let settings = WlsSettings::default();
    let o = outer(0.05, -0.2, 0.3, 0.38 * THRUST_MAX_CMD);
    let (wv, wu) = ([1.0; 3], [1.0, 100.0, 1.0]);
    let mut prev = [0.0; 3];
    for k in 0..TICKS {
        let v = demand(k, scale, down_offset);
        let p = WlsProblem {
            g: &o.g,
            n_v: 3,
            n_u: 3,
            v: &v,
            u_min: &o.u_min,
            u_max: &o.u_max,
            wv: &wv,
            wu: &wu,
            u_pref: &o.u_pref,
            u_init: if k == 0 { None } else { Some(&prev) },
        };
        let s = wls_alloc(black_box(&p), &settings).unwrap();
        prev.copy_from_slice(s.u());
        t.add(&s);
    }
}

fn run_inner(t: &mut Tally) {
    let settings = WlsSettings::default();
    // Effectiveness A + B V^2 at 12 m/s (configs/controller.toml).
    let v2 = 12.0f64 * 12.0;
    let roll = 2.72 + 0.561 * v2;
    let pitch = -1.21 - 0.508 * v2;
    let yaw = -0.026 - 0.1443 * v2;
    #[rustfmt::skip]
    let g = [
        0.0,   0.5 * roll, -0.5 * roll, 0.0,
        pitch, 0.0,        0.0,         0.0,
        0.0,   0.0,        0.0,         yaw,
    ];
    let limit = 25f64.to_radians();
    let max_step = 0.35;
    let (wv, wu) = ([1.0; 3], [1.0; 4]);
    let mut act = [0.0f64; 4];
    let mut warm = [0.0f64; 4];
    for k in 0..TICKS {
        let s = (k % 256) as f64 * std::f64::consts::TAU / 256.0;
        // Angular-acceleration error, rad/s^2: mostly modest, with a yaw demand beyond what
        // the rudder can give around one phase (the rudder saturates).
        let v = [
            20.0 * s.sin(),
            12.0 * (2.0 * s).cos(),
            4.0 * (3.0 * s).sin()
                + if (100..140).contains(&(k % 256)) {
                    40.0
                } else {
                    0.0
                },
        ];
        let mut u_min = [0.0; 4];
        let mut u_max = [0.0; 4];
        let mut u_pref = [0.0; 4];
        for i in 0..4 {
            u_pref[i] = -act[i];
            u_min[i] = (-limit - act[i]).max(-max_step);
            u_max[i] = (limit - act[i]).min(max_step);
        }
        let p = WlsProblem {
            g: &g,
            n_v: 3,
            n_u: 4,
            v: &v,
            u_min: &u_min,
            u_max: &u_max,
            wv: &wv,
            wu: &wu,
            u_pref: &u_pref,
            u_init: Some(&warm),
        };
        let sol = wls_alloc(black_box(&p), &settings).unwrap();
        warm.copy_from_slice(sol.u());
        // The servos follow the command with the 0.1-per-tick first-order filter.
        for (a, du) in act.iter_mut().zip(sol.u()) {
            let cmd = (*a + du).clamp(-limit, limit);
            *a += 0.1 * (cmd - *a);
        }
        t.add(&sol);
    }
}

fn run_published(t: &mut Tally) {
    let settings = WlsSettings::default();
    let c = published();
    for k in 0..TICKS {
        let f = 1.0 + 0.001 * (k % 64) as f64;
        let v = [c.v[0] * f, c.v[1], c.v[2] * f, c.v[3]];
        let p = WlsProblem {
            g: &c.g,
            n_v: 4,
            n_u: 6,
            v: &v,
            u_min: &c.du_min,
            u_max: &c.du_max,
            wv: &c.wv,
            wu: &c.wu,
            u_pref: &c.du_min,
            u_init: None,
        };
        t.add(&wls_alloc(black_box(&p), &settings).unwrap());
    }
}

fn main() {
    let scenario = std::env::args().nth(1).unwrap_or_else(|| "outer".into());
    let mut t = Tally {
        calls: 0,
        iterations: 0,
        saturated: 0,
        checksum: 0,
    };
    match scenario.as_str() {
        "outer" => run_outer(1.0, 0.0, &mut t),
        "saturated" => run_outer(0.5, 8.0, &mut t),
        "inner" => run_inner(&mut t),
        "published" => run_published(&mut t),
        other => panic!("unknown scenario {other:?} (outer, saturated, inner, published)"),
    }
    println!(
        "{scenario}: {} calls, mean iterations {:.3}, saturated inputs per call {:.3}, checksum {:016x}",
        t.calls,
        t.iterations as f64 / t.calls as f64,
        t.saturated as f64 / t.calls as f64,
        t.checksum
    );
}
