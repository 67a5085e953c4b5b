//! Sampling cost of the mean wind (with gradient), of the turbulence intensity, and of one Dryden
//! step; prints the solve time of one slope bin. Run:
//! `cargo bench -p aosoar-wind --bench wind`.

use aosoar_wind::{BuiltinWind, Dryden, WindSource, repository_config};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let (g, p) = repository_config().unwrap();
    let b = Arc::new(BuiltinWind::new(g, p.clone()).unwrap());
    let t = std::time::Instant::now();
    let f = b.field(23.2);
    println!(
        "solve + resample of one slope bin: {:.3} s (measured inside: {:.3} s)",
        t.elapsed().as_secs_f64(),
        f.solve_time_s
    );
    let mut s = WindSource::from_arc(b).sampler();
    s.set_conditions(8.5, 23.1); // between two bins, slope just changed: two lookups per sample
    let mut k = 0u32;
    c.bench_function(
        "WindSampler::mean (blend of two bins, with gradient)",
        |bn| {
            bn.iter(|| {
                k = k.wrapping_add(1);
                let x = -3.0 + (k % 1000) as f64 * 0.003;
                black_box(s.mean(black_box([x, 0.2, 1.7])))
            })
        },
    );
    let mut s1 = s.clone();
    s1.set_conditions(8.5, 23.25); // on a bin: one lookup
    c.bench_function("WindSampler::mean (on a bin, with gradient)", |bn| {
        bn.iter(|| {
            k = k.wrapping_add(1);
            let x = -3.0 + (k % 1000) as f64 * 0.003;
            black_box(s1.mean(black_box([x, 0.2, 1.7])))
        })
    });
    let mut s3 = s.clone();
    s3.set_conditions(8.5, 23.1); // the same slope again: the two bins are blended once
    c.bench_function(
        "WindSampler::mean (held slope between bins, with gradient)",
        |bn| {
            bn.iter(|| {
                k = k.wrapping_add(1);
                let x = -3.0 + (k % 1000) as f64 * 0.003;
                black_box(s3.mean(black_box([x, 0.2, 1.7])))
            })
        },
    );
    c.bench_function("WindSampler::turbulence_intensity", |bn| {
        bn.iter(|| black_box(s.turbulence_intensity(black_box([-2.0, 0.2, 1.7]))))
    });
    let mut d = Dryden::new(1, &p.turbulence, 0.002, 1.1);
    c.bench_function("Dryden::step", |bn| {
        bn.iter(|| black_box(d.step(black_box(9.0), black_box(0.1))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
