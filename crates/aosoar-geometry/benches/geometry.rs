//! Cost of the per-tick contact check on a typical trajectory (the CG 0.3 m above the ramp's
//! top edge, drifting a few cm/s with small oscillations; see `tests/support`), of the exact
//! rapier/parry query behind it, and of moving the ramp.
//!
//! `CARGO_TARGET_DIR=/work/target-geom cargo bench -p aosoar-geometry --bench geometry`

#[path = "../tests/support/mod.rs"]
mod support;

use aosoar_geometry::World;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const SLOPE_DEG: f64 = 23.2;

fn geometry(c: &mut Criterion) {
    let g = support::ojf();
    // 60 s of flight at 500 Hz.
    let trajectory = support::typical_trajectory(&g, SLOPE_DEG, 30_000);
    let mut world = World::new(&g, &support::aircraft(), SLOPE_DEG).unwrap();

    // How often the cache gives way on this trajectory (one pass, printed for the record).
    for (p, r) in &trajectory {
        assert!(world.check(*p, *r).is_none());
    }
    let stats = world.stats();
    let (d_min, d_max) = trajectory
        .iter()
        .map(|(p, r)| world.clearance(*p, *r).0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    eprintln!(
        "typical trajectory: {} exact queries in {} checks; clearance {d_min:.3}..{d_max:.3} m",
        stats.exact_queries, stats.calls
    );

    // The whole 60 s trajectory per iteration: criterion reports the amortised time per tick.
    let mut group = c.benchmark_group("typical trajectory");
    group.throughput(Throughput::Elements(trajectory.len() as u64));
    group.bench_function("check (cached), per tick", |b| {
        b.iter(|| {
            for (p, r) in &trajectory {
                black_box(world.check(*p, *r));
            }
        })
    });
    group.finish();

    c.bench_function("clearance (exact query)", |b| {
        let mut i = 0;
        b.iter(|| {
            let (p, r) = &trajectory[i];
            i = (i + 97) % trajectory.len();
            black_box(world.clearance(black_box(*p), black_box(*r)))
        })
    });

    c.bench_function("check (cache reset every call)", |b| {
        let mut i = 0;
        b.iter(|| {
            let (p, r) = &trajectory[i];
            i = (i + 97) % trajectory.len();
            world.reset_cache();
            black_box(world.check(black_box(*p), black_box(*r)))
        })
    });

    c.bench_function("set_slope (changed)", |b| {
        let mut up = false;
        b.iter(|| {
            up = !up;
            let slope = if up { SLOPE_DEG + 0.1 } else { SLOPE_DEG };
            world.set_slope(black_box(slope)).unwrap()
        })
    });
}

criterion_group!(benches, geometry);
criterion_main!(benches);
