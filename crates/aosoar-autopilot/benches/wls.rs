//! WLS allocation speed: the outer loop's 3 x 3 problem (accelerations against roll, pitch and
//! thrust increments; Wv = I, Wu = diag(1, 100, 1), gamma = 1e6; thrust in [0, 9600]), cold and
//! warm-started along a smoothly varying demand as in the 500 Hz loop, free and with thrust
//! saturated at zero; and the published 4 x 6 inner-loop-sized case.
//!
//! `cargo bench -p aosoar-autopilot --bench wls`; instruction counts (noise-free): the
//! `wls_count` example under `valgrind --tool=callgrind`.

use aosoar_autopilot::allocation::{WlsProblem, WlsSettings, wls_alloc};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

mod common;
use common::{Outer, THRUST_MAX_CMD, outer, published};

const WV: [f64; 3] = [1.0, 1.0, 1.0];
const WU: [f64; 3] = [1.0, 100.0, 1.0];

fn problem<'a>(o: &'a Outer, v: &'a [f64; 3], u_init: Option<&'a [f64]>) -> WlsProblem<'a> {
    WlsProblem {
        g: &o.g,
        n_v: 3,
        n_u: 3,
        v,
        u_min: &o.u_min,
        u_max: &o.u_max,
        wv: &WV,
        wu: &WU,
        u_pref: &o.u_pref,
        u_init,
    }
}

/// A smooth demand sequence (one period of 256 ticks), like the outer loop's acceleration error.
fn demands(scale: f64, down_offset: f64) -> Vec<[f64; 3]> {
    (0..256)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 256.0;
            [
                scale * t.sin(),
                0.5 * scale * (2.0 * t).cos(),
                down_offset + 0.3 * scale * (3.0 * t).sin(),
            ]
        })
        .collect()
}

fn bench_outer(c: &mut Criterion) {
    let settings = WlsSettings::default();
    // Near the standby point: small bank and pitch, 38 % thrust.
    let o = outer(0.05, -0.2, 0.3, 0.38 * THRUST_MAX_CMD);
    for (name, vs) in [
        ("free", demands(1.0, 0.0)),
        // Sink demanded beyond what zero thrust gives: thrust saturates at its lower bound.
        ("thrust_saturated", demands(0.5, 8.0)),
    ] {
        // Mean iterations, printed once for the report.
        let (mut it_cold, mut it_warm) = (0usize, 0usize);
        let mut prev = [0.0; 3];
        for (k, v) in vs.iter().enumerate() {
            let cold = wls_alloc(&problem(&o, v, None), &settings).unwrap();
            let init = if k == 0 { None } else { Some(&prev[..]) };
            let warm = wls_alloc(&problem(&o, v, init), &settings).unwrap();
            assert!(cold.converged && warm.converged);
            it_cold += cold.iterations;
            it_warm += warm.iterations;
            prev.copy_from_slice(warm.u());
        }
        println!(
            "outer_3x3/{name}: mean iterations cold {:.2}, warm {:.2}; last saturation {:?}",
            it_cold as f64 / vs.len() as f64,
            it_warm as f64 / vs.len() as f64,
            wls_alloc(&problem(&o, &vs[0], None), &settings)
                .unwrap()
                .saturation()
        );

        c.bench_function(&format!("wls/outer_3x3/{name}/cold"), |b| {
            let mut k = 0;
            b.iter(|| {
                let v = &vs[k & 255];
                k += 1;
                wls_alloc(black_box(&problem(&o, v, None)), black_box(&settings))
            })
        });
        c.bench_function(&format!("wls/outer_3x3/{name}/warm"), |b| {
            let mut k = 0;
            let mut prev = [0.0; 3];
            b.iter(|| {
                let v = &vs[k & 255];
                k += 1;
                let s = wls_alloc(
                    black_box(&problem(&o, v, Some(&prev))),
                    black_box(&settings),
                )
                .unwrap();
                prev.copy_from_slice(s.u());
                s
            })
        });
    }
}

fn bench_published(c: &mut Criterion) {
    let case = published();
    let settings = WlsSettings::default();
    let p = WlsProblem {
        g: &case.g,
        n_v: 4,
        n_u: 6,
        v: &case.v,
        u_min: &case.du_min,
        u_max: &case.du_max,
        wv: &case.wv,
        wu: &case.wu,
        u_pref: &case.du_min,
        u_init: None,
    };
    let sol = wls_alloc(&p, &settings).unwrap();
    let u0 = sol.u().to_vec();
    println!(
        "published_4x6: cold {} iterations, warm from the optimum {}",
        sol.iterations,
        wls_alloc(
            &WlsProblem {
                u_init: Some(&u0),
                ..p
            },
            &settings
        )
        .unwrap()
        .iterations
    );
    c.bench_function("wls/published_4x6/cold", |b| {
        b.iter(|| wls_alloc(black_box(&p), black_box(&settings)))
    });
    c.bench_function("wls/published_4x6/warm_at_optimum", |b| {
        let pw = WlsProblem {
            u_init: Some(&u0),
            ..p
        };
        b.iter(|| wls_alloc(black_box(&pw), black_box(&settings)))
    });
}

criterion_group!(benches, bench_outer, bench_published);
criterion_main!(benches);
