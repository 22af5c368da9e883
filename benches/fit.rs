//! Least-squares surface fitting: 10,000 noisy picks of a listric fault
//! fitted to an 8 x 6 net (the smoothing search and four rounds of
//! parameter correction included), to the net the data's density gives, and
//! to 8 x 6 over the data's hull (`extent hull`);
//! and 100 faults of 1,000 picks each, one after another.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use faultline::geometry::fit::{fit, Extent, FitOptions, Sample};

/// 10,000 points of a listric fault 2.5 km along strike and 3 km deep with
/// Gaussian noise of 2 m (a fixed LCG and Box-Muller).
fn picks() -> Vec<Sample> {
    listric(10_000, 0x2545_F491_4F6C_DD1D)
}

fn listric(count: usize, seed: u64) -> Vec<Sample> {
    let mut x: u64 = seed;
    let mut next = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let (s, t) = (next(), next());
            let depth = 3000.0 * s;
            let noise = (-2.0 * next().ln()).sqrt() * (std::f64::consts::TAU * next()).cos();
            Sample::at([
                0.3 * depth + depth * depth / 6000.0 + 2.0 * noise,
                2500.0 * t,
                -depth,
            ])
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let samples = picks();
    let fixed = FitOptions {
        size: Some((8, 6)),
        sigma: 2.0,
        ..FitOptions::default()
    };
    c.bench_function("fit 10000 points to 8x6", |b| {
        b.iter(|| fit(black_box(&samples), &fixed).expect("fits"))
    });
    let dense = FitOptions {
        sigma: 2.0,
        ..FitOptions::default()
    };
    c.bench_function("fit 10000 points to the density net", |b| {
        b.iter(|| fit(black_box(&samples), &dense).expect("fits"))
    });
    let hull = FitOptions {
        extent: Extent::Hull { margin: None },
        ..fixed
    };
    c.bench_function("fit 10000 points to 8x6 over their hull", |b| {
        b.iter(|| fit(black_box(&samples), &hull).expect("fits"))
    });
}

fn many(c: &mut Criterion) {
    let faults: Vec<Vec<Sample>> = (0..100).map(|k| listric(1000, 17 + k)).collect();
    let options = FitOptions {
        sigma: 2.0,
        ..FitOptions::default()
    };
    c.bench_function("fit 100 faults of 1000 points", |b| {
        b.iter(|| {
            for f in &faults {
                black_box(fit(f, &options).expect("fits"));
            }
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench, many
}
criterion_main!(benches);
