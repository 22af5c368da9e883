//! The displacement fields of the faults that do not cut what they move
//! (`geometry::field`, `construct::interact`): a generated network in which
//! every cutting fault's field reaches the older faults on its hanging wall,
//! built in memory at two sizes. The generator keeps the density constant,
//! so the ratio of the two times is the growth: about 4 for linear work,
//! 16 if each field walks every older part's vertices again (as it did
//! before the fields decided a part from its box). Coarse grids (20 x 15)
//! keep one build short; the interaction stage is most of it.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};

#[path = "support/generate.rs"]
mod generate;

/// The number of parts built, or of diagnostics when the network cannot be
/// built (every fault's interactions are still run before a cut's error is
/// reported, so the fields' work is the same).
fn construct(src: &str) -> usize {
    let (checked, _) = faultline::check(src);
    let checked = checked.expect("the generated network checks");
    match faultline::construct::construct(&checked, &Default::default()) {
        Ok(built) => built.network.parts.len(),
        Err(d) => d.len(),
    }
}

fn bench_uncut_fields(c: &mut Criterion) {
    let mut g = c.benchmark_group("uncut_fields_20x15");
    g.sample_size(10);
    for faults in [100, 400] {
        let src = generate::network(&generate::NetworkSpec {
            faults,
            resolution: (20, 15),
            seed: 11,
            relations: true,
        });
        g.bench_with_input(BenchmarkId::from_parameter(faults), &src, |b, s| {
            b.iter(|| black_box(construct(s)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_uncut_fields);
criterion_main!(benches);
