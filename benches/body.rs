//! Fault-body construction from an already sampled mid-surface: one body of
//! a 160 x 80 grid (the default fault resolution), and a network-sized batch
//! of 1,000 bodies at 40 x 30. The grids are sampled once, outside the timed
//! loop, so this measures offsetting, strips, fold detection and statistics,
//! and the allocation (and, for the batch, the first touch) of the meshes:
//! all 1,000 bodies are kept, as a build keeps them for its outputs.

use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use faultline::geometry::body::body;
use faultline::geometry::nurbs::Surface;
use faultline::geometry::sampled::SurfaceGrid;

/// A wavy bicubic 8 x 8 rational net ~400 units across at UTM-like
/// coordinates; `k` varies the shape.
fn surface(k: usize) -> Surface {
    let n = 8;
    let mut pts = Vec::new();
    let mut w = Vec::new();
    let phase = k as f64 * 0.37;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (50.0 * i as f64, 40.0 * j as f64);
            let z = 200.0 + 30.0 * (x / 90.0 + phase).sin() * (y / 70.0).cos();
            pts.push([412_000.0 + x, 2_512_000.0 + y, z]);
            w.push(1.25 + 0.75 * ((i * 7 + j * 3 + k) as f64).sin());
        }
    }
    Surface::clamped_uniform(3, 3, n, n, pts, w).expect("valid bench surface")
}

fn bench_body(c: &mut Criterion) {
    let big = surface(0).grid(160, 80, true);
    let small: Vec<SurfaceGrid> = (0..1000).map(|k| surface(k).grid(40, 30, true)).collect();

    let mut g = c.benchmark_group("body");
    g.throughput(Throughput::Elements((160 * 80) as u64));
    g.bench_function("160x80", |b| {
        b.iter(|| black_box(body(black_box(&big), 5.0)))
    });
    g.throughput(Throughput::Elements(1000));
    g.sample_size(20);
    g.bench_function("1000x_40x30", |b| {
        b.iter_batched_ref(
            Vec::new,
            |out: &mut Vec<_>| {
                for grid in &small {
                    out.push(body(black_box(grid), 5.0));
                }
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench_body);
criterion_main!(benches);
