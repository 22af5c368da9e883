//! Crossings of a 2 km tunnel with 1,000 generated faults (independent,
//! 16 x 8 samples, built once): the meetings of the tunnel's solid with every
//! part (traces, areas, axis stretches) and the report's rows. The tunnel
//! runs diagonally across the generated map at mid-depth, so it meets a few
//! dozen faults and its box overlaps most of them.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

#[path = "support/generate.rs"]
mod generate;

fn bench_crossings(c: &mut Criterion) {
    let spec = generate::NetworkSpec {
        faults: 1_000,
        resolution: (16, 8),
        seed: 5,
        relations: false,
    };
    let src = generate::network(&spec)
        + "tunnel T { axis { (50, 50, 100) (1450, 1478.4, 100) } section horseshoe 8 x 9; }\n";
    let (checked, diags) = faultline::check(&src);
    let checked = checked.unwrap_or_else(|| panic!("model checks: {diags:?}"));
    let built = faultline::construct::construct(&checked, &Default::default()).expect("builds");
    let network = &built.network;
    let mut g = c.benchmark_group("crossings");
    g.sample_size(10);
    g.bench_function("tunnel_2km/1000", |b| {
        b.iter(|| {
            let m = faultline::emit::crossings::meetings(network);
            black_box(faultline::emit::crossings::crossings(network, &m).len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench_crossings);
criterion_main!(benches);
