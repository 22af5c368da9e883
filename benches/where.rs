//! Point queries (`faultline where`): 10^6 points spread over the bounds of
//! the powerhouse example (67 faults, 157 parts, its fault blocks), each
//! answered with its block, the nearest fault and distance, and its zone.
//! The build and the search structures are made once, outside the timing.
//! Short runs: `cargo bench --bench where -- --warm-up-time 1 --measurement-time 3`.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use faultline::query::Locator;

fn powerhouse() -> faultline::construct::network::Network {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/powerhouse.fault"
    ))
    .expect("the example");
    let (checked, _) = faultline::check(&src);
    let checked = checked.expect("the example checks");
    faultline::construct::construct(&checked, &Default::default())
        .expect("the example builds")
        .network
}

/// `n` points of a low-discrepancy (R3) sequence over the bounds: the same
/// points every run.
fn points(net: &faultline::construct::network::Network, n: usize) -> Vec<[f64; 3]> {
    let (lo, hi) = net.info.bounds;
    let g: f64 = 1.220_744_084_605_759_5; // the plastic number's cube-root kin
    let a = [1.0 / g, 1.0 / (g * g), 1.0 / (g * g * g)];
    (0..n)
        .map(|i| {
            let t = i as f64 + 0.5;
            [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * (t * a[k]).fract())
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let net = powerhouse();
    let started = std::time::Instant::now();
    let locator = Locator::new(&net);
    eprintln!(
        "powerhouse: {} blocks, {} parts; search structures in {:.3} s",
        net.blocks.blocks.len(),
        net.parts.len(),
        started.elapsed().as_secs_f64()
    );
    let mut group = c.benchmark_group("where");
    group.sample_size(10);
    for n in [10_000usize, 1_000_000] {
        let at = points(&net, n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("powerhouse {n} points"), |b| {
            b.iter(|| black_box(locator.locate_all(black_box(&at))))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
