//! Front end throughput: parse, lower, check and order generated networks of
//! 1,000 and 10,000 faults (about 0.8 and 8 MB of source).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

#[path = "support/generate.rs"]
mod generate;

fn bench_check(c: &mut Criterion) {
    let mut g = c.benchmark_group("check_and_order");
    g.sample_size(20);
    for faults in [1_000, 10_000] {
        let src = generate::network(&generate::NetworkSpec {
            faults,
            resolution: (40, 30),
            seed: 7,
            relations: true,
        });
        g.throughput(Throughput::Bytes(src.len() as u64));
        g.bench_with_input(BenchmarkId::from_parameter(faults), &src, |b, src| {
            b.iter(|| {
                let (checked, diags) = faultline::check(black_box(src));
                assert!(checked.is_some(), "{:?}", diags.first());
                black_box(checked.map(|c| c.plan.order.len()))
            })
        });
    }
    g.finish();
}

fn bench_fmt(c: &mut Criterion) {
    let src = generate::network(&generate::NetworkSpec {
        faults: 1_000,
        resolution: (40, 30),
        seed: 7,
        relations: true,
    });
    let mut g = c.benchmark_group("fmt");
    g.throughput(Throughput::Bytes(src.len() as u64));
    g.bench_function("1000", |b| {
        b.iter(|| {
            let file = faultline::syntax::parse(black_box(&src)).expect("parses");
            black_box(faultline::fmt::format(&file, &src).len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench_check, bench_fmt);
criterion_main!(benches);
