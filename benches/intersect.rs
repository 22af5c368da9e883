//! Intersection queries on default-resolution bodies: two 160 x 80 bodies
//! (~51k triangles each) that cross, two that are apart (the gap query: a
//! steep body above a flat one, and the worst case of parallel copies), and
//! the BVH build of one body. Bodies are built once, outside the timed loops;
//! the crossing and gap queries include building both trees.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use faultline::geometry::body::body;
use faultline::geometry::bvh::Bvh;
use faultline::geometry::intersect::{meshes_meet, Meeting};
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::sampled::SurfaceGrid;

/// A wavy sheet ~400 x 300 units at UTM-like coordinates, sampled 160 x 80:
/// `steep` stands it up (striking along x), `shift` moves it along its normal.
fn grid(steep: bool, shift: f64) -> SurfaceGrid {
    grid_at((160, 80), steep, shift)
}

fn grid_at((nu, nv): (usize, usize), steep: bool, shift: f64) -> SurfaceGrid {
    let mut positions = Vec::with_capacity(nu * nv);
    let mut normals = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (s, t) = (
                400.0 * i as f64 / (nu - 1) as f64,
                300.0 * j as f64 / (nv - 1) as f64,
            );
            let h = 8.0 * (s / 60.0).sin() * (t / 45.0).cos();
            let (dhs, dht) = (
                8.0 / 60.0 * (s / 60.0).cos() * (t / 45.0).cos(),
                -8.0 / 45.0 * (s / 60.0).sin() * (t / 45.0).sin(),
            );
            let (p, n) = if steep {
                // x = s, z = t - 150 (vertical extent), y = h + shift.
                ([s, 150.0 + h + shift, t - 150.0], [-dhs, 1.0, -dht])
            } else {
                ([s, t, h + shift], [-dhs, -dht, 1.0])
            };
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            positions.push([412_000.0 + p[0], 2_512_000.0 + p[1], 200.0 + p[2]]);
            normals.push(n.map(|x| x / l));
        }
    }
    SurfaceGrid {
        nu,
        nv,
        positions,
        normals,
    }
}

fn fault(steep: bool, shift: f64) -> TriMesh {
    body(&grid(steep, shift), 5.0)
        .expect("valid bench body")
        .mesh
}

fn bench_intersect(c: &mut Criterion) {
    let flat = fault(false, 0.0);
    let steep = fault(true, 0.0);
    let above = fault(false, 40.0);
    // The steep body lifted clear of the flat one: its lower rim is closest.
    let lifted = {
        let mut m = fault(true, 0.0);
        m.positions.iter_mut().for_each(|p| p[2] += 190.0);
        m
    };
    assert!(matches!(
        meshes_meet(&flat, &Bvh::new(&flat), &steep, &Bvh::new(&steep), None),
        Meeting::Intersect { .. }
    ));
    assert!(matches!(
        meshes_meet(&flat, &Bvh::new(&flat), &above, &Bvh::new(&above), None),
        Meeting::Apart { gap, .. } if gap > 10.0
    ));
    let (bf, bs, ba) = (Bvh::new(&flat), Bvh::new(&steep), Bvh::new(&above));
    let bl = Bvh::new(&lifted);
    assert!(matches!(
        meshes_meet(&flat, &bf, &lifted, &bl, None),
        Meeting::Apart { gap, .. } if gap > 10.0
    ));

    let mut g = c.benchmark_group("intersect");
    g.sample_size(30);
    g.bench_function("bvh_build_160x80", |b| {
        b.iter(|| black_box(Bvh::new(black_box(&flat))))
    });
    // The size of a generated network's fault.
    let small = body(&grid_at((40, 30), false, 0.0), 5.0)
        .expect("valid bench body")
        .mesh;
    g.bench_function("bvh_build_40x30", |b| {
        b.iter(|| black_box(Bvh::new(black_box(&small))))
    });
    g.bench_function("crossing_160x80_pair", |b| {
        b.iter(|| black_box(meshes_meet(&flat, &bf, &steep, &bs, None)))
    });
    g.bench_function("crossing_160x80_pair_with_build", |b| {
        b.iter(|| {
            let (x, y) = (Bvh::new(&flat), Bvh::new(&steep));
            black_box(meshes_meet(&flat, &x, &steep, &y, None))
        })
    });
    g.bench_function("apart_160x80_gap_rim", |b| {
        b.iter(|| black_box(meshes_meet(&flat, &bf, &lifted, &bl, None)))
    });
    // Worst case: parallel copies 40 apart, nearly equidistant everywhere.
    g.bench_function("apart_160x80_gap_parallel", |b| {
        b.iter(|| black_box(meshes_meet(&flat, &bf, &above, &ba, None)))
    });
    g.finish();
}

criterion_group!(benches, bench_intersect);
criterion_main!(benches);
