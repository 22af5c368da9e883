//! The final validity check (overlaps of parts of different faults) over the
//! built parts of the powerhouse and paper-network examples, and of a
//! generated network of 1,000 faults with relations; the build itself is
//! not timed.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use faultline::construct::network::Network;
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::overlap::overlapping_parts;

#[path = "support/generate.rs"]
mod generate;

/// The built network; prints how long the build took, to set the check's
/// cost against (the issue asks for at most about a fifth).
fn network(label: &str, src: &str) -> Network {
    let start = std::time::Instant::now();
    let (checked, _) = faultline::check(src);
    let checked = checked.expect("model checks");
    let net = faultline::construct::construct(
        &checked,
        &faultline::construct::ConstructOptions::default(),
    )
    .expect("model builds")
    .network;
    eprintln!("{label}: built in {:.3} s", start.elapsed().as_secs_f64());
    net
}

fn solid_parts(net: &Network) -> Vec<(usize, &TriMesh)> {
    net.parts
        .iter()
        .filter(|p| p.thickness > 0.0)
        .map(|p| {
            (
                net.order.iter().position(|f| *f == p.fault).unwrap_or(0),
                &p.mesh,
            )
        })
        .collect()
}

fn bench_check(c: &mut Criterion) {
    let mut g = c.benchmark_group("overlap_check");
    g.sample_size(10);
    for name in ["paper-network", "powerhouse"] {
        let path = format!("{}/examples/{name}.fault", env!("CARGO_MANIFEST_DIR"));
        let net = network(name, &std::fs::read_to_string(path).expect("example"));
        let parts = solid_parts(&net);
        g.bench_with_input(BenchmarkId::from_parameter(name), &parts, |b, p| {
            b.iter(|| black_box(overlapping_parts(p, net.info.tolerance).overlaps.len()))
        });
    }
    let src = generate::network(&generate::NetworkSpec {
        faults: 1000,
        resolution: (40, 30),
        seed: 11,
        relations: true,
    });
    let net = network("generated-1000", &src);
    let parts = solid_parts(&net);
    g.bench_with_input(
        BenchmarkId::from_parameter("generated-1000"),
        &parts,
        |b, p| b.iter(|| black_box(overlapping_parts(p, net.info.tolerance).overlaps.len())),
    );
    g.finish();
}

criterion_group!(benches, bench_check);
criterion_main!(benches);
