//! Whole builds, source text to .glb bytes in memory: the examples;
//! generated networks of 100 and 1,000 faults at 40 x 30 without relations
//! (bodies only); and with relations (cuts, abuts: the interaction stage and
//! the consistency checks) of 100, 1,000 and 5,000 faults at 40 x 30 and of
//! 100 and 1,000 faults at 160 x 80 (5,000 at 160 x 80 would need about
//! 30 GB). The generator keeps the density constant, so the cost should grow
//! about linearly with the number of faults. Last, the dense network of
//! 1,000 faults at 40 x 30 (`gen_network 1000 40x30 11 --dense`: faults 30 m
//! apart, each crossing a dozen others, 2.5 relations per fault), where the
//! consistency checks and the interactions do the most work per fault
//! (target: under 3 s), and the same at 100 faults (its growth).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};

#[path = "support/generate.rs"]
mod generate;

fn build_glb(src: &str) -> usize {
    let (checked, _) = faultline::check(src);
    let checked = checked.expect("model checks");
    let built =
        faultline::construct::construct(&checked, &Default::default()).expect("model builds");
    faultline::emit::gltf::glb(&built.network)
        .expect("glb")
        .len()
}

/// Whether `src` builds; else the first error's message.
fn builds(src: &str) -> Result<(), String> {
    let (checked, _) = faultline::check(src);
    let checked = checked.ok_or("the model has errors")?;
    faultline::construct::construct(&checked, &Default::default())
        .map(|_| ())
        .map_err(|d| d.first().map_or(String::new(), |d| d.message.clone()))
}

fn bench_examples(c: &mut Criterion) {
    let mut g = c.benchmark_group("build_example");
    for name in ["minimal", "figure4", "paper-network", "powerhouse"] {
        let path = format!("{}/examples/{name}.fault", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(path).expect("example");
        g.bench_with_input(BenchmarkId::from_parameter(name), &src, |b, s| {
            b.iter(|| black_box(build_glb(s)))
        });
    }
    g.finish();
}

fn bench_generated(c: &mut Criterion) {
    let mut g = c.benchmark_group("build_generated_40x30");
    g.sample_size(10);
    for faults in [100, 1_000] {
        let src = generate::network(&generate::NetworkSpec {
            faults,
            resolution: (40, 30),
            seed: 11,
            relations: false,
        });
        g.bench_with_input(BenchmarkId::from_parameter(faults), &src, |b, s| {
            b.iter(|| black_box(build_glb(s)))
        });
    }
    g.finish();
}

fn bench_interactions(c: &mut Criterion) {
    let mut g = c.benchmark_group("build_with_relations");
    g.sample_size(10);
    for (faults, resolution) in [
        (100, (40, 30)),
        (1_000, (40, 30)),
        (5_000, (40, 30)),
        (100, (160, 80)),
        (1_000, (160, 80)),
    ] {
        let src = generate::network(&generate::NetworkSpec {
            faults,
            resolution,
            seed: 11,
            relations: true,
        });
        let id = format!("{faults}@{}x{}", resolution.0, resolution.1);
        // A network the build cannot make is a bug to look at, not a
        // number to leave out of the table: fail loudly.
        if let Err(e) = builds(&src) {
            panic!("build_with_relations/{id}: the generated network does not build: {e}");
        }
        g.bench_with_input(BenchmarkId::from_parameter(id), &src, |b, s| {
            b.iter(|| black_box(build_glb(s)))
        });
    }
    g.finish();
}

fn bench_dense(c: &mut Criterion) {
    let mut g = c.benchmark_group("build_dense");
    g.sample_size(10);
    // 100 faults as well as 1,000: the ratio of the two is the growth
    // exponent (the uncut fields make it more than linear), and 100 is
    // quick enough to run before a change to the interactions.
    for faults in [100, 1_000] {
        let src = generate::dense_network(&generate::NetworkSpec {
            faults,
            resolution: (40, 30),
            seed: 11,
            relations: true,
        });
        if let Err(e) = builds(&src) {
            panic!("build_dense/{faults}: the generated network does not build: {e}");
        }
        g.bench_with_input(BenchmarkId::from_parameter(faults), &src, |b, s| {
            b.iter(|| black_box(build_glb(s)))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_examples,
    bench_generated,
    bench_interactions,
    bench_dense
);
criterion_main!(benches);
