//! Clipping bodies to the model's box: one 160 x 80 body (~51k triangles) cut
//! on two sides, and 1,000 small 40 x 30 bodies on a 10 x 10 x 10 lattice, the
//! outer layers of which the box cuts (42% of them, some on two or three sides),
//! both copying every body (`clip_to_box`) and in place (`clip_in_place`).

use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use faultline::geometry::clip::{clip_in_place, clip_to_box};
use faultline::geometry::mesh::TriMesh;

/// A fault-like body: two wavy sheets `thickness` apart sampled `nu x nv` over
/// `[x0, x0 + w] x [y0, y0 + d]`, closed by vertical side strips.
fn body(origin: [f64; 3], w: f64, d: f64, thickness: f64, nu: usize, nv: usize) -> TriMesh {
    let (nx, ny) = (nu - 1, nv - 1);
    let mid = |x: f64, y: f64| {
        origin[2] + 0.3 * (x - origin[0]) + 0.08 * w * (x / w * 5.0).sin() * (y / d * 3.0).cos()
    };
    let at = |i: usize, j: usize, top: bool| {
        let x = origin[0] + w * i as f64 / nx as f64;
        let y = origin[1] + d * j as f64 / ny as f64;
        let h = if top { 0.5 } else { -0.5 } * thickness;
        [x, y, mid(x, y) + h]
    };
    let mut m = TriMesh::default();
    let push = |m: &mut TriMesh, p: [f64; 3], n: [f64; 3]| {
        m.positions.push(p);
        m.normals.push(n);
        m.positions.len() as u32 - 1
    };
    for top in [true, false] {
        let base = m.positions.len() as u32;
        for j in 0..=ny {
            for i in 0..=nx {
                let n = [0.0, 0.0, if top { 1.0 } else { -1.0 }];
                push(&mut m, at(i, j, top), n);
            }
        }
        let id = |i: usize, j: usize| base + (j * (nx + 1) + i) as u32;
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, e) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if top {
                    m.triangles.extend([[a, b, c], [a, c, e]]);
                } else {
                    m.triangles.extend([[a, c, b], [a, e, c]]);
                }
            }
        }
    }
    let ring: Vec<(usize, usize, [f64; 3])> = (0..nx)
        .map(|s| (s, 0, [0.0, -1.0, 0.0]))
        .chain((0..ny).map(|s| (nx, s, [1.0, 0.0, 0.0])))
        .chain((0..nx).map(|s| (nx - s, ny, [0.0, 1.0, 0.0])))
        .chain((0..ny).map(|s| (0, ny - s, [-1.0, 0.0, 0.0])))
        .collect();
    for k in 0..ring.len() {
        let (i0, j0, n) = ring[k];
        let (i1, j1, _) = ring[(k + 1) % ring.len()];
        let b0 = push(&mut m, at(i0, j0, false), n);
        let b1 = push(&mut m, at(i1, j1, false), n);
        let t1 = push(&mut m, at(i1, j1, true), n);
        let t0 = push(&mut m, at(i0, j0, true), n);
        m.triangles.extend([[b0, b1, t1], [b0, t1, t0]]);
    }
    m
}

fn bench_clip(c: &mut Criterion) {
    let mut g = c.benchmark_group("clip");

    let big = body([0.0, 0.0, 100.0], 400.0, 320.0, 12.0, 160, 80);
    let (lo, hi) = ([-1e4, 40.0, -1e4], [300.0, 1e4, 1e4]);
    g.throughput(Throughput::Elements(big.triangles.len() as u64));
    g.bench_function("body_160x80_two_sides", |b| {
        b.iter(|| clip_to_box(black_box(&big), lo, hi, true).expect("closed"))
    });

    let mut small = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..10 {
                let o = [25.0 * i as f64, 25.0 * j as f64, 25.0 * k as f64 + 5.0];
                small.push(body(o, 20.0, 20.0, 2.0, 40, 30));
            }
        }
    }
    let triangles: usize = small.iter().map(|m| m.triangles.len()).sum();
    let (lo, hi) = ([10.0; 3], [240.0; 3]);
    g.throughput(Throughput::Elements(triangles as u64));
    g.sample_size(20);
    // A copy of every body, clipped or not.
    g.bench_function("1000_bodies_40x30", |b| {
        b.iter(|| {
            small
                .iter()
                .map(|m| clip_to_box(black_box(m), lo, hi, true).expect("closed"))
                .map(|m| m.triangles.len())
                .sum::<usize>()
        })
    });
    // The bodies inside stay as they are.
    g.bench_function("1000_bodies_40x30_in_place", |b| {
        b.iter_batched(
            || small.clone(),
            |mut bodies| {
                for m in &mut bodies {
                    clip_in_place(m, lo, hi, true).expect("closed");
                }
                bodies
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench_clip);
criterion_main!(benches);
