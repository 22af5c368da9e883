//! Fault bodies (eq. 2 of the NURBS paper) and the mesh analysis they are
//! judged by. Grids are built by hand from formulas: the NURBS evaluator lives
//! elsewhere, and a formula's exact answer is a better oracle anyway.

use std::f64::consts::PI;

use faultline::geometry::body::{body, Body, BodyError, Sheet};
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::sampled::SurfaceGrid;

/// Samples `f` on [0,1]^2 at nu x nv; normals S_u x S_v by central differences.
fn grid(nu: usize, nv: usize, f: impl Fn(f64, f64) -> [f64; 3]) -> SurfaceGrid {
    let h = 1e-6;
    let mut g = SurfaceGrid {
        nu,
        nv,
        ..Default::default()
    };
    for i in 0..nu {
        for j in 0..nv {
            let (u, v) = (i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64);
            let d = |a: [f64; 3], b: [f64; 3]| [0, 1, 2].map(|k| (a[k] - b[k]) / (2.0 * h));
            let su = d(f(u + h, v), f(u - h, v));
            let sv = d(f(u, v + h), f(u, v - h));
            let n = cross(su, sv);
            let len = dot(n, n).sqrt();
            g.positions.push(f(u, v));
            g.normals.push(n.map(|x| x / len));
        }
    }
    g
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A tiny deterministic generator (no dependency, same numbers everywhere).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random smooth height field over a 200 x 150 rectangle at `origin`.
fn random_height(seed: u64, origin: [f64; 3], nu: usize, nv: usize) -> SurfaceGrid {
    let mut r = Lcg(seed);
    let waves: Vec<[f64; 4]> = (0..4)
        .map(|_| [8.0 * r.next(), 1.0 + 2.0 * r.next(), 1.0 + 2.0 * r.next(), 2.0 * PI * r.next()])
        .collect();
    grid(nu, nv, move |u, v| {
        let z: f64 = waves
            .iter()
            .map(|w| w[0] * (w[1] * u * PI + w[3]).sin() * (w[2] * v * PI).cos())
            .sum();
        [origin[0] + 200.0 * u, origin[1] + 150.0 * v, origin[2] + z]
    })
}

/// The surfaces every closed-body property is checked on (name, grid).
fn zoo() -> Vec<(String, SurfaceGrid)> {
    let mut z: Vec<(String, SurfaceGrid)> = vec![
        ("plane".into(), grid(5, 4, |u, v| [100.0 * u, 60.0 * v, 0.0])),
        ("steep".into(), grid(12, 9, |u, v| [100.0 * u, 8.0 * v, 300.0 * v])),
        ("bent".into(), grid(20, 15, |u, v| [100.0 * u, 100.0 * v, 20.0 * (PI * u).sin() * v])),
        ("half-cylinder".into(), grid(30, 6, |u, v| {
            [40.0 * (PI * u).cos(), 40.0 * (PI * u).sin(), 50.0 * v]
        })),
        ("overturned".into(), grid(10, 25, |u, v| {
            [120.0 * u, 30.0 * (1.2 * PI * v).sin(), 100.0 * v]
        })),
        ("reversed-params".into(), grid(8, 8, |u, v| [60.0 * v, 60.0 * u, 5.0 * u * v])),
    ];
    for seed in 0..12 {
        let origin = if seed % 2 == 0 { [0.0; 3] } else { [412_345.5, 2_512_345.25, 130.0] };
        z.push((format!("random-{seed}"), random_height(seed, origin, 17 + seed as usize, 11)));
    }
    z
}

fn flipped(g: &SurfaceGrid) -> SurfaceGrid {
    let mut g = g.clone();
    g.normals.iter_mut().for_each(|n| *n = n.map(|x| -x));
    g
}

fn built(g: &SurfaceGrid, t: f64) -> Body {
    body(g, t).expect("valid grid")
}

#[test]
fn every_body_is_a_closed_consistently_oriented_manifold() {
    for (name, g) in zoo() {
        for g in [g.clone(), flipped(&g)] {
            let topo = built(&g, 3.0).mesh.topology_welded();
            assert!(topo.is_closed_manifold(), "{name}: {topo:?}");
            assert_eq!(topo.euler_characteristic(), 2, "{name}: sphere-like");
        }
    }
}

#[test]
fn every_body_has_positive_volume_whichever_way_the_normals_point() {
    for (name, g) in zoo() {
        let (a, b) = (built(&g, 2.0), built(&flipped(&g), 2.0));
        assert!(a.stats.volume > 0.0, "{name}: {}", a.stats.volume);
        assert!(b.stats.volume > 0.0, "{name} flipped: {}", b.stats.volume);
        // Only the strips' (non-planar) quads may split differently.
        let rel = (a.stats.volume - b.stats.volume).abs() / a.stats.volume;
        assert!(rel < 1e-4, "{name}: {rel}");
    }
}

/// Each triangle's winding normal agrees with all three of its vertex normals:
/// outward, and the rim strips carry their own normals.
fn normals_agree(m: &TriMesh) -> usize {
    m.triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|v| m.positions[v as usize]);
            let g = cross([0, 1, 2].map(|k| b[k] - a[k]), [0, 1, 2].map(|k| c[k] - a[k]));
            t.iter().any(|&v| dot(g, m.normals[v as usize]) <= 0.0)
        })
        .count()
}

#[test]
fn every_triangle_faces_the_way_its_vertex_normals_point() {
    for (name, g) in zoo() {
        for g in [g.clone(), flipped(&g)] {
            let b = built(&g, 3.0);
            assert_eq!(normals_agree(&b.mesh), 0, "{name}");
            assert!(b.mesh.normals.iter().all(|n| (dot(*n, *n) - 1.0).abs() < 1e-12));
        }
    }
}

#[test]
fn gently_curved_body_volume_is_mid_area_times_thickness() {
    for (name, g) in zoo().into_iter().filter(|(n, _)| n != "overturned") {
        let t = 0.5;
        let mid = built(&g, 0.0).stats.area;
        let v = built(&g, t).stats.volume;
        let rel = (v - mid * t).abs() / (mid * t);
        assert!(rel < 0.03, "{name}: volume {v} vs {} ({rel})", mid * t);
    }
}

#[test]
fn planar_rectangle_gives_an_exact_box() {
    let (w, h, t) = (120.0, 45.0, 2.5);
    for origin in [[0.0; 3], [401_234.0, 2_498_765.0, 85.0]] {
        let g = grid(7, 4, |u, v| [origin[0] + w * u, origin[1] + h * v, origin[2]]);
        let s = built(&g, t).stats;
        assert!((s.volume - w * h * t).abs() <= 1e-9 * w * h * t, "{}", s.volume);
        let area = 2.0 * w * h + 2.0 * t * (w + h);
        assert!((s.area - area).abs() <= 1e-9 * area, "{}", s.area);
        let lo = [origin[0], origin[1], origin[2] - t / 2.0];
        let hi = [origin[0] + w, origin[1] + h, origin[2] + t / 2.0];
        assert_eq!(s.bbox, (lo, hi));
    }
}

#[test]
fn stats_match_independent_computation() {
    for (name, g) in zoo() {
        let b = built(&g, 1.0);
        let (nu, nv) = (g.nu, g.nv);
        let rim = 2 * (nu - 1) + 2 * (nv - 1);
        assert_eq!(b.stats.triangles, 4 * (nu - 1) * (nv - 1) + 2 * rim, "{name}");
        assert_eq!(b.stats.vertices, 2 * nu * nv + 2 * (2 * nu + 2 * nv), "{name}");
        assert_eq!(b.stats.triangles, b.mesh.triangles.len());
        assert_eq!(b.stats.vertices, b.mesh.positions.len());
        // Area and bbox recomputed here, without the mesh methods.
        let area: f64 = b
            .mesh
            .triangles
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|v| b.mesh.positions[v as usize]);
                let c = cross([0, 1, 2].map(|k| q[k] - p[k]), [0, 1, 2].map(|k| r[k] - p[k]));
                dot(c, c).sqrt() / 2.0
            })
            .sum();
        assert!((b.stats.area - area).abs() < 1e-9 * area, "{name}");
        for k in 0..3 {
            let xs = b.mesh.positions.iter().map(|p| p[k]);
            assert_eq!(b.stats.bbox.0[k], xs.clone().fold(f64::INFINITY, f64::min));
            assert_eq!(b.stats.bbox.1[k], xs.fold(f64::NEG_INFINITY, f64::max));
        }
    }
}

#[test]
fn volume_is_precise_at_world_coordinates() {
    let (w, h, t) = (200.0, 150.0, 1.0);
    let local = built(&random_height(7, [0.0; 3], 17, 11), t).stats.volume;
    let world = built(&random_height(7, [405_000.0, 2_512_000.0, 0.0], 17, 11), t).stats.volume;
    assert!((local - world).abs() < 1e-7 * w * h * t, "{local} vs {world}");
}

fn cylinder(radius: f64) -> SurfaceGrid {
    grid(40, 5, move |u, v| [radius * (PI * u).cos(), radius * (PI * u).sin(), 20.0 * v])
}

#[test]
fn tight_cylinder_folds_over() {
    let b = built(&cylinder(1.0), 3.0);
    assert!(!b.folds.is_empty());
    // The normals S_u x S_v point away from the axis, so the lower sheet is inside.
    assert!(b.folds.iter().all(|f| f.sheet == Sheet::Lower), "{:?}", b.folds);
    let count: usize = b.folds.iter().map(|f| f.count).sum();
    assert_eq!(count, 2 * 39 * 4, "every inner triangle inverts");
    assert_eq!(b.folds[0].u_range, [0, 39]);
    assert_eq!(b.folds[0].v_range, [0, 4]);
}

#[test]
fn gentle_cylinder_does_not_fold() {
    assert!(built(&cylinder(50.0), 3.0).folds.is_empty());
    for (name, g) in zoo() {
        assert!(built(&g, 1.0).folds.is_empty(), "{name}");
    }
}

#[test]
fn fold_is_localised_to_the_tight_bend() {
    // A flat sheet with one sharp crease of radius ~ 1 in the middle.
    let g = grid(41, 4, |u, v| {
        let x = 40.0 * u - 20.0;
        [x, 10.0 * v, (x * x + 1.0).sqrt()]
    });
    let b = built(&g, 6.0);
    assert_eq!(b.folds.len(), 1, "{:?}", b.folds);
    let f = &b.folds[0];
    assert_eq!(f.sheet, Sheet::Upper);
    assert!(f.u_range[0] > 10 && f.u_range[1] < 30, "{f:?}");
    assert_eq!(f.v_range, [0, 3]);
}

#[test]
fn zero_thickness_gives_an_open_surface() {
    for (name, g) in zoo() {
        let b = built(&g, 0.0);
        let topo = b.mesh.topology();
        assert_eq!(topo.boundary_edges, 2 * (g.nu - 1) + 2 * (g.nv - 1), "{name}");
        assert!(topo.is_oriented_manifold() && !topo.is_closed_manifold(), "{name}");
        assert_eq!(topo.euler_characteristic(), 1, "{name}: a disk");
        assert_eq!(b.stats.volume, 0.0);
        assert!(b.stats.area > 0.0);
        assert_eq!(b.mesh.positions, g.positions);
        assert_eq!(normals_agree(&b.mesh), 0, "{name}");
    }
}

#[test]
fn planar_zero_thickness_area_is_exact() {
    let b = built(&grid(6, 9, |u, v| [30.0 * u, 70.0 * v, 5.0]), 0.0);
    assert!((b.stats.area - 2100.0).abs() < 1e-9);
}

#[test]
fn quads_split_along_the_shorter_diagonal() {
    // Sheared cells: diagonal b-d is shorter than a-c.
    let b = built(&grid(2, 2, |u, v| [10.0 * u + 8.0 * v, 10.0 * v, 0.0]), 0.0);
    assert_eq!(b.mesh.triangles, vec![[0, 2, 1], [2, 3, 1]]);
    // Square cells tie: a-c, the diagonal through the lowest index.
    let b = built(&grid(2, 2, |u, v| [10.0 * u, 10.0 * v, 0.0]), 0.0);
    assert_eq!(b.mesh.triangles, vec![[0, 2, 3], [0, 3, 1]]);
}

#[test]
fn same_grid_gives_the_same_body() {
    for (_, g) in zoo() {
        assert_eq!(built(&g, 2.0), built(&g.clone(), 2.0));
    }
}

#[test]
fn degenerate_grids_are_typed_errors() {
    let ok = grid(3, 3, |u, v| [u, v, 0.0]);
    let mut thin = ok.clone();
    thin.nu = 1;
    thin.nv = 9;
    assert_eq!(body(&thin, 1.0), Err(BodyError::TooFewSamples { nu: 1, nv: 9 }));
    let mut short = ok.clone();
    short.normals.pop();
    assert!(matches!(body(&short, 1.0), Err(BodyError::LengthMismatch { .. })));
    let mut nan = ok.clone();
    nan.positions[4][2] = f64::NAN;
    assert_eq!(body(&nan, 1.0), Err(BodyError::NonFinite { index: 4 }));
    let mut zero = ok.clone();
    zero.normals[2] = [0.0; 3];
    assert_eq!(body(&zero, 1.0), Err(BodyError::ZeroNormal { index: 2 }));
    assert_eq!(body(&ok, -1.0), Err(BodyError::BadThickness(-1.0)));
    assert!(matches!(body(&ok, f64::INFINITY), Err(BodyError::BadThickness(_))));
    assert!(body(&SurfaceGrid::default(), 1.0).is_err());
}

/// A tetrahedron, outward wound, vertices 0..4.
fn tetra(offset: [f64; 3]) -> TriMesh {
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    TriMesh {
        positions: p.iter().map(|q| [0, 1, 2].map(|k| q[k] + offset[k])).collect(),
        normals: vec![[0.0, 0.0, 1.0]; 4],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

#[test]
fn tetrahedron_is_closed_with_volume_one_sixth() {
    let t = tetra([4e5, 2.5e6, 100.0]);
    assert!(t.is_closed_manifold());
    assert!((t.volume() - 1.0 / 6.0).abs() < 1e-9);
}

#[test]
fn flipped_triangle_is_an_inconsistent_orientation() {
    let mut t = tetra([0.0; 3]);
    t.triangles[3] = [1, 3, 2];
    let topo = t.topology();
    assert_eq!(topo.inconsistent_edges, 3);
    assert!(!topo.is_closed_manifold());
}

#[test]
fn two_tetrahedra_sharing_a_vertex_are_pinched() {
    let mut m = tetra([0.0; 3]);
    let other = tetra([-1.0, -1.0, -1.0]);
    // Vertex 3 of `other`, (-1, -1, 0), is replaced by m's vertex 0 ... no:
    // glue other's vertex at (0,0,0)+(-1,-1,-1)+(1,1,1)? Build by hand instead:
    m.positions.extend(other.positions[1..].iter().map(|p| p.map(|x| -x)));
    m.triangles.extend([[0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]]);
    let topo = m.topology();
    assert_eq!(topo.pinched_vertices, 1, "{topo:?}");
    assert_eq!(topo.boundary_edges + topo.non_manifold_edges + topo.inconsistent_edges, 0);
}

#[test]
fn three_triangles_on_one_edge_are_non_manifold() {
    let mut t = tetra([0.0; 3]);
    t.positions.push([1.0, 1.0, -1.0]);
    t.triangles.push([0, 1, 4]);
    assert_eq!(t.topology().non_manifold_edges, 1);
}

#[test]
fn zero_area_triangle_is_degenerate() {
    let mut t = tetra([0.0; 3]);
    t.positions[3] = [0.5, 0.5, 0.0];
    assert_eq!(t.topology().degenerate_triangles, 1);
}

#[test]
fn welding_joins_only_bit_identical_copies() {
    let mut t = tetra([0.0; 3]);
    t.positions.push(t.positions[3]);
    t.triangles[3] = [1, 2, 4];
    assert!(!t.is_closed_manifold());
    assert!(t.topology_welded().is_closed_manifold());
    t.positions[4][2] += 1e-12;
    assert!(!t.topology_welded().is_closed_manifold());
}
