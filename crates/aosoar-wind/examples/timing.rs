//! Robust timing of the hot paths (minimum over repeats, so other load on the machine does not
//! inflate it): `cargo run --release -p aosoar-wind --example timing`.
use aosoar_wind::{BuiltinWind, Dryden, WindSource, repository_config};
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

fn min_ns(mut f: impl FnMut(u32) -> f64) -> f64 {
    let n = 200_000;
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..30 {
        let t = Instant::now();
        for k in 0..n {
            sink += f(k);
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    black_box(sink);
    best
}

fn main() {
    let (g, p) = repository_config().unwrap();
    let b = Arc::new(BuiltinWind::new(g, p.clone()).unwrap());
    let mut solve = f64::INFINITY;
    for slope in [21.3, 23.2, 25.2] {
        solve = solve.min(b.field(slope).solve_time_s);
        println!(
            "slope {slope}: solve + resample {:.3} s",
            b.field(slope).solve_time_s
        );
    }
    let _ = solve;
    let src = WindSource::from_arc(b);
    let pos = |k: u32| {
        [
            -3.0 + (k % 1000) as f64 * 0.003,
            0.2,
            1.7 + (k % 7) as f64 * 0.01,
        ]
    };
    let mut s2 = src.sampler();
    s2.set_conditions(8.5, 23.1);
    let mut s1 = src.sampler();
    s1.set_conditions(8.5, 23.25);
    let mut s3 = src.sampler();
    s3.set_conditions(8.5, 23.1);
    let t = Instant::now();
    s3.set_conditions(8.5, 23.1); // held slope: blends the two bins once
    let blend_ms = t.elapsed().as_secs_f64() * 1e3;
    let m3 = min_ns(|k| {
        let m = s3.mean(black_box(pos(k)));
        m.velocity[0] + m.gradient[2][0]
    });
    let pos = |k: u32| {
        [
            -3.0 + (k % 1000) as f64 * 0.003,
            0.2,
            1.7 + (k % 7) as f64 * 0.01,
        ]
    };
    let m2 = min_ns(|k| {
        let m = s2.mean(black_box(pos(k)));
        m.velocity[0] + m.gradient[2][0]
    });
    let m1 = min_ns(|k| {
        let m = s1.mean(black_box(pos(k)));
        m.velocity[0] + m.gradient[2][0]
    });
    let side = min_ns(|k| {
        let mut q = pos(k);
        q[1] = 1.3;
        let m = s2.mean(black_box(q));
        m.velocity[0] + m.gradient[0][1]
    });
    let ti = min_ns(|k| s2.turbulence_intensity(black_box(pos(k))));
    let mut d = Dryden::new(1, &p.turbulence, 0.002, 1.1);
    let dr = min_ns(|k| {
        let g = d.step(black_box(9.0 + (k % 3) as f64 * 1e-4), 0.1);
        g.velocity[0] + g.rotation[2]
    });
    println!("WindSampler::mean, two bins blended, with gradient: {m2:.1} ns");
    println!("WindSampler::mean, on a bin, with gradient:         {m1:.1} ns");
    println!(
        "WindSampler::mean, held slope between bins (blended): {m3:.1} ns (blend {blend_ms:.2} ms once)"
    );
    println!("WindSampler::mean, two bins, in a side mixing layer: {side:.1} ns");
    println!("WindSampler::turbulence_intensity, two bins:         {ti:.1} ns");
    println!("Dryden::step:                                        {dr:.1} ns");
}
