//! Fault bodies (eq. 2 of the NURBS paper) and the mesh analysis they are
//! judged by, one property per test. Grids come from formulas (whose exact
//! answers are the oracles) and from real NURBS surfaces sampled by
//! `Surface::grid`, the way the build stage makes them.

use std::f64::consts::PI;

use faultline::geometry::body::{body, Body, BodyError, Sheet, MAX_COORDINATE};
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::nurbs::Surface;
use faultline::geometry::sampled::SurfaceGrid;

mod common;
use common::vec3::{cross, dot, sub};
use proptest::prelude::*;

// ---------------------------------------------------------------- helpers

/// Samples `f` on [0,1]^2 at nu x nv; unit normals S_u x S_v by central
/// differences.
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

/// (b - a) x (c - a) of triangle `t` of `m`.
fn tri_cross(m: &TriMesh, t: &[u32; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|v| m.positions[v as usize]);
    cross(sub(b, a), sub(c, a))
}

/// SplitMix64: a tiny deterministic generator, so failures reproduce.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

const UTM: [f64; 3] = [412_345.5, 2_512_345.25, 130.0];

/// A random smooth height field over a 200 x 150 rectangle at `origin`.
fn random_height(seed: u64, origin: [f64; 3], nu: usize, nv: usize) -> SurfaceGrid {
    let mut r = Rng(seed);
    let waves: Vec<[f64; 4]> = (0..4)
        .map(|_| {
            [
                8.0 * r.unit(),
                1.0 + 2.0 * r.unit(),
                1.0 + 2.0 * r.unit(),
                2.0 * PI * r.unit(),
            ]
        })
        .collect();
    grid(nu, nv, move |u, v| {
        let z: f64 = waves
            .iter()
            .map(|w| w[0] * (w[1] * u * PI + w[3]).sin() * (w[2] * v * PI).cos())
            .sum();
        [origin[0] + 200.0 * u, origin[1] + 150.0 * v, origin[2] + z]
    })
}

/// Half a cylinder of `radius` around the z axis, 20 high; its normals
/// S_u x S_v point away from the axis.
fn cylinder(radius: f64) -> SurfaceGrid {
    grid(40, 5, move |u, v| {
        [radius * (PI * u).cos(), radius * (PI * u).sin(), 20.0 * v]
    })
}

/// Surfaces from formulas (name, grid).
fn formula_zoo() -> Vec<(String, SurfaceGrid)> {
    let mut z: Vec<(String, SurfaceGrid)> = vec![
        (
            "plane".into(),
            grid(5, 4, |u, v| [100.0 * u, 60.0 * v, 0.0]),
        ),
        (
            "steep".into(),
            grid(12, 9, |u, v| [100.0 * u, 8.0 * v, 300.0 * v]),
        ),
        (
            "vertical".into(),
            grid(9, 7, |u, v| [UTM[0] + 150.0 * u, UTM[1], 80.0 * v]),
        ),
        (
            "bent".into(),
            grid(20, 15, |u, v| {
                [100.0 * u, 100.0 * v, 20.0 * (PI * u).sin() * v]
            }),
        ),
        ("half-cylinder".into(), cylinder(40.0)),
        (
            "overturned".into(),
            grid(10, 25, |u, v| {
                [120.0 * u, 30.0 * (1.2 * PI * v).sin(), 100.0 * v]
            }),
        ),
        (
            "reversed-params".into(),
            grid(8, 8, |u, v| [60.0 * v, 60.0 * u, 5.0 * u * v]),
        ),
        (
            "minimal".into(),
            grid(2, 2, |u, v| [10.0 * u, 7.0 * v, u * v]),
        ),
    ];
    for seed in 0..12 {
        let origin = if seed % 2 == 0 { [0.0; 3] } else { UTM };
        z.push((
            format!("random-{seed}"),
            random_height(seed, origin, 17 + seed as usize, 11),
        ));
    }
    z
}

/// A random rational NURBS fault surface: a `cu x cv` net over ~300 x 200
/// with gentle relief, dipping `dip` degrees, at `origin`, sampled nu x nv.
#[allow(clippy::too_many_arguments)]
fn random_nurbs(
    seed: u64,
    origin: [f64; 3],
    (pu, pv): (usize, usize),
    (cu, cv): (usize, usize),
    (nu, nv): (usize, usize),
    dip: f64,
) -> SurfaceGrid {
    let mut r = Rng(seed);
    let (sin, cos) = dip.to_radians().sin_cos();
    let mut pts = Vec::new();
    let mut weights = Vec::new();
    for i in 0..cu {
        for j in 0..cv {
            let x = 300.0 * i as f64 / (cu - 1) as f64 + r.range(-5.0, 5.0);
            let d = 200.0 * j as f64 / (cv - 1) as f64 + r.range(-5.0, 5.0);
            let relief = r.range(-15.0, 15.0);
            // Down-dip distance d and relief rotated into (y, z).
            let (y, z) = (d * cos - relief * sin, -d * sin - relief * cos);
            pts.push([origin[0] + x, origin[1] + y, origin[2] + z]);
            weights.push(r.range(0.5, 2.0));
        }
    }
    let s = Surface::clamped_uniform(pu, pv, cu, cv, pts, weights).expect("valid random net");
    s.grid(nu, nv, true)
}

/// The exact rational quarter cylinder of radius `r`, 30 high; normals point
/// away from the axis.
fn nurbs_quarter_cylinder(r: f64, nu: usize) -> SurfaceGrid {
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[r, 0.0], [r, r], [0.0, r]];
    let mut pts = Vec::new();
    let mut weights = Vec::new();
    for (i, a) in arc.iter().enumerate() {
        for z in [0.0, 30.0] {
            pts.push([a[0], a[1], z]);
            weights.push(if i == 1 { w } else { 1.0 });
        }
    }
    let s = Surface::clamped_uniform(2, 1, 3, 2, pts, weights).expect("valid cylinder");
    s.grid(nu, 6, true)
}

/// A fault tip: control row 0 collapses to one point, so the first row of
/// samples coincides (a pole) and its cells are triangles.
fn nurbs_fault_tip(origin: [f64; 3]) -> SurfaceGrid {
    let mut pts = Vec::new();
    for i in 0..3 {
        for j in 0..4 {
            let r = i as f64 * 40.0;
            let z = 3.0 * (i * j) as f64;
            pts.push([
                origin[0] + r,
                origin[1] + r * (j as f64 - 1.5) * 0.5,
                origin[2] + z,
            ]);
        }
    }
    let s = Surface::clamped_uniform(2, 3, 3, 4, pts, vec![1.0; 12]).expect("valid tip");
    s.grid(17, 13, true)
}

/// Real NURBS surfaces, sampled by the evaluator (name, grid).
fn nurbs_zoo() -> Vec<(String, SurfaceGrid)> {
    let mut z = vec![
        (
            "nurbs-quarter-cylinder".to_string(),
            nurbs_quarter_cylinder(50.0, 24),
        ),
        (
            "nurbs-bicubic-utm".into(),
            random_nurbs(1, UTM, (3, 3), (8, 8), (40, 30), 60.0),
        ),
        (
            "nurbs-vertical".into(),
            random_nurbs(2, [0.0; 3], (3, 2), (6, 5), (33, 21), 90.0),
        ),
        (
            "nurbs-bilinear-2x2".into(),
            random_nurbs(3, UTM, (1, 1), (2, 2), (2, 2), 30.0),
        ),
        ("nurbs-fault-tip".into(), nurbs_fault_tip(UTM)),
    ];
    for seed in 10..22 {
        let origin = if seed % 2 == 0 { [0.0; 3] } else { UTM };
        let p = 1 + (seed as usize % 3);
        let samples = (3 + 3 * (seed as usize % 7), 2 + 5 * (seed as usize % 4));
        let dip = 10.0 * (seed % 9) as f64;
        let g = random_nurbs(seed, origin, (p, 3), (p + 3, 5), samples, dip);
        z.push((format!("nurbs-random-{seed}"), g));
    }
    z
}

/// Every surface the closed-body properties are checked on, without folds
/// at thickness <= 3.
fn zoo() -> Vec<(String, SurfaceGrid)> {
    let mut z = formula_zoo();
    z.extend(nurbs_zoo());
    z
}

fn flipped(g: &SurfaceGrid) -> SurfaceGrid {
    let mut g = g.clone();
    g.normals.iter_mut().for_each(|n| *n = n.map(|x| -x));
    g
}

/// Both normal orientations of every zoo surface (name, grid).
fn both_orientations() -> Vec<(String, SurfaceGrid)> {
    zoo()
        .into_iter()
        .flat_map(|(name, g)| {
            let f = flipped(&g);
            [(name.clone(), g), (format!("{name} (flipped)"), f)]
        })
        .collect()
}

fn built(g: &SurfaceGrid, t: f64) -> Body {
    body(g, t).expect("valid grid")
}

/// Rim edges of one sheet of a grid.
fn rim_edges(g: &SurfaceGrid) -> usize {
    2 * (g.nu - 1) + 2 * (g.nv - 1)
}

// ------------------------------------------------------- closed bodies

#[test]
fn every_body_is_a_closed_consistently_oriented_manifold() {
    for (name, g) in both_orientations() {
        for t in [0.5, 3.0] {
            let topo = built(&g, t).mesh.topology_welded();
            assert!(topo.is_closed_manifold(), "{name}, t = {t}: {topo:?}");
            assert_eq!(topo.euler_characteristic(), 2, "{name}: sphere-like");
        }
    }
}

#[test]
fn rim_vertices_are_copies_so_by_index_the_pieces_are_separate() {
    for (name, g) in formula_zoo() {
        let topo = built(&g, 1.0).mesh.topology();
        // Each sheet has its rim; each of the four strips its two rims and
        // two ends.
        assert_eq!(topo.boundary_edges, 4 * rim_edges(&g) + 8, "{name}");
        assert!(topo.is_oriented_manifold(), "{name}: {topo:?}");
    }
}

#[test]
fn every_body_has_positive_volume_whichever_way_the_normals_point() {
    for (name, g) in zoo() {
        let (a, b) = (built(&g, 2.0), built(&flipped(&g), 2.0));
        let (va, vb) = (a.stats.volume.unwrap(), b.stats.volume.unwrap());
        assert!(va > 0.0, "{name}: {va}");
        assert!(vb > 0.0, "{name} flipped: {vb}");
        // The same solid, the sheets swapping roles (and the same split of
        // every quad, which depends on positions only).
        assert!((va - vb).abs() <= 1e-12 * va, "{name}: {va} vs {vb}");
    }
}

#[test]
fn sheet_normals_point_away_from_the_mid_surface() {
    for (name, g) in both_orientations() {
        let b = built(&g, 2.0);
        let n = g.positions.len();
        for k in 0..2 * n {
            let away = sub(b.mesh.positions[k], g.positions[k % n]);
            assert!(dot(away, b.mesh.normals[k]) > 0.0, "{name}: vertex {k}");
        }
    }
}

/// Triangles whose winding normal disagrees with one of its vertex normals.
fn disagreeing(m: &TriMesh) -> usize {
    m.triangles
        .iter()
        .filter(|t| {
            let g = tri_cross(m, t);
            t.iter().any(|&v| dot(g, m.normals[v as usize]) <= 0.0)
        })
        .count()
}

#[test]
fn every_triangle_faces_the_way_its_vertex_normals_point() {
    for (name, g) in both_orientations() {
        let b = built(&g, 3.0);
        assert_eq!(disagreeing(&b.mesh), 0, "{name}");
        let unit = |n: &[f64; 3]| (dot(*n, *n) - 1.0).abs() < 1e-12;
        assert!(b.mesh.normals.iter().all(unit), "{name}");
        assert_eq!(b.mesh.normals.len(), b.mesh.positions.len());
    }
}

#[test]
fn planar_rectangle_gives_an_exact_box() {
    let (w, h, t) = (120.0, 45.0, 2.5);
    for origin in [[0.0; 3], [401_234.0, 2_498_765.0, 85.0]] {
        let g = grid(7, 4, |u, v| {
            [origin[0] + w * u, origin[1] + h * v, origin[2]]
        });
        for g in [g.clone(), flipped(&g)] {
            let s = built(&g, t).stats;
            let volume = s.volume.unwrap();
            assert!((volume - w * h * t).abs() <= 1e-9 * w * h * t, "{volume}");
            let area = 2.0 * w * h + 2.0 * t * (w + h);
            assert!((s.area - area).abs() <= 1e-9 * area, "{}", s.area);
            let lo = [origin[0], origin[1], origin[2] - t / 2.0];
            let hi = [origin[0] + w, origin[1] + h, origin[2] + t / 2.0];
            assert_eq!(s.bbox, (lo, hi));
        }
    }
}

/// The volume a body of thickness `t` should have to first order: over each
/// mid-surface triangle of area A and unit normal f, t A times the mean of
/// n . f over its corners' normals n (the segments p +- (t/2) n, linearly
/// interpolated, measured across the triangle). The O(t^3) remainder is
/// (t^3 / 12) \int K dA for a smooth offset shell.
fn first_order_volume(g: &SurfaceGrid, t: f64) -> f64 {
    let open = built(g, 0.0).mesh;
    open.triangles
        .iter()
        .map(|tri| {
            let c = tri_cross(&open, tri);
            let twice_area = dot(c, c).sqrt();
            let f = c.map(|x| x / twice_area);
            let agree = tri
                .iter()
                .map(|&v| dot(open.normals[v as usize], f))
                .sum::<f64>()
                / 3.0;
            t * twice_area / 2.0 * agree
        })
        .sum()
}

#[test]
fn body_volume_is_thickness_times_area_to_first_order() {
    // On a single twisted cell the split of the rim quads, an O(t^2) effect,
    // is as large as the tolerance: leave those out.
    for (name, g) in zoo().into_iter().filter(|(_, g)| g.nu > 2 && g.nv > 2) {
        let t = 0.5;
        let v = built(&g, t).stats.volume.unwrap();
        let expected = first_order_volume(&g, t);
        let rel = (v - expected).abs() / expected;
        assert!(rel < 1e-3, "{name}: volume {v} vs {expected} ({rel})");
    }
}

#[test]
fn gently_curved_body_volume_is_mid_area_times_thickness() {
    // Where the sampling resolves the surface (every corner normal within 4
    // degrees of its triangle's), the first-order volume is the mid-surface
    // area times t, to 1 - cos 4deg.
    let mut checked = 0;
    let fine = (0..6).map(|seed| {
        let origin = if seed % 2 == 0 { [0.0; 3] } else { UTM };
        (
            format!("random-{seed} at 61 x 46"),
            random_height(seed, origin, 61, 46),
        )
    });
    for (name, g) in zoo()
        .into_iter()
        .chain(fine)
        .filter(|(_, g)| resolved(g, 4.0))
    {
        let t = 0.5;
        let mid = built(&g, 0.0).stats.area;
        let v = built(&g, t).stats.volume.unwrap();
        let rel = (v - mid * t).abs() / (mid * t);
        assert!(rel < 2.5e-3, "{name}: volume {v} vs {} ({rel})", mid * t);
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} surfaces are resolved");
}

/// Every corner normal of the mid-surface within `degrees` of its triangle's.
fn resolved(g: &SurfaceGrid, degrees: f64) -> bool {
    let open = built(g, 0.0).mesh;
    open.triangles.iter().all(|tri| {
        let c = tri_cross(&open, tri);
        let f = c.map(|x| x / dot(c, c).sqrt());
        tri.iter()
            .all(|&v| dot(open.normals[v as usize], f) >= degrees.to_radians().cos())
    })
}

#[test]
fn half_cylinder_volume_is_the_exact_shell() {
    // Between radii R - t/2 and R + t/2 over half a turn, 20 high; the
    // polygonal cross-section loses a relative (pi / 39)^2 / 6 or so.
    let (r, t): (f64, f64) = (40.0, 4.0);
    let exact = 0.5 * PI * ((r + t / 2.0).powi(2) - (r - t / 2.0).powi(2)) * 20.0;
    let v = built(&cylinder(r), t).stats.volume.unwrap();
    let rel = (v - exact).abs() / exact;
    assert!(rel < 2e-3, "{v} vs {exact} ({rel})");
}

// ------------------------------------------------------------- stats

/// Volume by the divergence theorem with the field (0, 0, z - z0): each
/// triangle contributes its mean height times its signed xy-projected area.
/// A different formula from the body's, exact for any closed mesh.
fn z_flux_volume(m: &TriMesh) -> f64 {
    let z0 = m.positions[0][2];
    m.triangles
        .iter()
        .map(|t| {
            let z = t
                .iter()
                .map(|&v| m.positions[v as usize][2] - z0)
                .sum::<f64>()
                / 3.0;
            z * tri_cross(m, t)[2] / 2.0
        })
        .sum()
}

#[test]
fn stats_match_independent_computation() {
    for (name, g) in formula_zoo().into_iter().chain(nurbs_zoo()) {
        let b = built(&g, 1.0);
        let (nu, nv) = (g.nu, g.nv);
        if name != "nurbs-fault-tip" {
            assert_eq!(
                b.stats.triangles,
                4 * (nu - 1) * (nv - 1) + 2 * rim_edges(&g),
                "{name}"
            );
        }
        assert_eq!(
            b.stats.vertices,
            2 * nu * nv + 2 * (2 * nu + 2 * nv),
            "{name}"
        );
        assert_eq!(b.stats.triangles, b.mesh.triangles.len());
        assert_eq!(b.stats.vertices, b.mesh.positions.len());
        let area: f64 = b
            .mesh
            .triangles
            .iter()
            .map(|t| dot(tri_cross(&b.mesh, t), tri_cross(&b.mesh, t)).sqrt() / 2.0)
            .sum();
        assert!(
            (b.stats.area - area).abs() < 1e-9 * area,
            "{name}: {} vs {area}",
            b.stats.area
        );
        let volume = b.stats.volume.unwrap();
        let other = z_flux_volume(&b.mesh);
        // Absolute: a vertical surface has a large area but ~no z extent.
        let scale = area * 1.0;
        assert!(
            (volume - other).abs() < 1e-9 * scale,
            "{name}: {volume} vs {other}"
        );
        let (ma, mv) = b.mesh.area_and_volume();
        assert!((ma - b.stats.area).abs() < 1e-12 * area && (mv - volume).abs() < 1e-12 * scale);
        for k in 0..3 {
            let xs = b.mesh.positions.iter().map(|p| p[k]);
            assert_eq!(
                b.stats.bbox.0[k],
                xs.clone().fold(f64::INFINITY, f64::min),
                "{name}"
            );
            assert_eq!(
                b.stats.bbox.1[k],
                xs.fold(f64::NEG_INFINITY, f64::max),
                "{name}"
            );
        }
    }
}

#[test]
fn volume_is_precise_at_world_coordinates() {
    // Measured from the origin, the products of 2.5e6-sized coordinates
    // would leave errors of order 1e3 here.
    let (w, h, t) = (200.0, 150.0, 1.0);
    let local = built(&random_height(7, [0.0; 3], 17, 11), t)
        .stats
        .volume
        .unwrap();
    let far = [405_000.0, 2_512_000.0, 0.0];
    let world = built(&random_height(7, far, 17, 11), t);
    let (stats, (_, mesh)) = (world.stats.volume.unwrap(), world.mesh.area_and_volume());
    for v in [stats, mesh] {
        assert!((local - v).abs() < 1e-7 * w * h * t, "{local} vs {v}");
    }
}

// ------------------------------------------------------------- folds

#[test]
fn tight_cylinder_folds_over() {
    let b = built(&cylinder(1.0), 3.0);
    // The normals point away from the axis, so the lower sheet is inside.
    assert_eq!(b.folds.len(), 1, "{:?}", b.folds);
    let f = &b.folds[0];
    assert_eq!(f.sheet, Sheet::Lower);
    assert_eq!(f.count, 2 * 39 * 4, "every inner triangle inverts");
    assert_eq!((f.u_range, f.v_range), ([0, 39], [0, 4]));
}

#[test]
fn with_flipped_normals_the_fold_is_on_the_upper_sheet() {
    let b = built(&flipped(&cylinder(1.0)), 3.0);
    assert_eq!(b.folds.len(), 1, "{:?}", b.folds);
    assert_eq!(b.folds[0].sheet, Sheet::Upper);
    assert_eq!(b.folds[0].count, 2 * 39 * 4);
}

#[test]
fn folding_starts_where_half_the_thickness_exceeds_the_radius() {
    for r in [2.0, 10.0, 35.0] {
        let below = built(&cylinder(r), 2.0 * r * 0.95);
        assert!(below.folds.is_empty(), "r = {r}: {:?}", below.folds);
        let above = built(&cylinder(r), 2.0 * r * 1.05);
        assert!(!above.folds.is_empty(), "r = {r}");
        assert!(above.folds.iter().all(|f| f.sheet == Sheet::Lower));
    }
    // The same on the exact NURBS cylinder.
    let g = nurbs_quarter_cylinder(5.0, 24);
    assert!(built(&g, 9.5).folds.is_empty());
    let folds = built(&g, 10.5).folds;
    assert_eq!(folds.len(), 1);
    assert_eq!((folds[0].sheet, folds[0].count), (Sheet::Lower, 2 * 23 * 5));
}

#[test]
fn gentle_surfaces_do_not_fold() {
    assert!(built(&cylinder(50.0), 3.0).folds.is_empty());
    for (name, g) in both_orientations() {
        assert!(built(&g, 3.0).folds.is_empty(), "{name}");
    }
}

#[test]
fn fold_is_localised_to_the_tight_bend() {
    // A flat sheet with one sharp crease of radius 1 in the middle (x = 0 at
    // sample 20), concave upward.
    let g = grid(41, 4, |u, v| {
        let x = 40.0 * u - 20.0;
        [x, 10.0 * v, (x * x + 1.0).sqrt()]
    });
    let b = built(&g, 6.0);
    assert_eq!(b.folds.len(), 1, "{:?}", b.folds);
    let f = &b.folds[0];
    assert_eq!(f.sheet, Sheet::Upper);
    assert!(f.u_range[0] > 10 && f.u_range[1] < 30, "{f:?}");
    assert!(f.u_range[0] <= 20 && f.u_range[1] >= 20, "{f:?}");
    assert_eq!(f.v_range, [0, 3]);
    assert!(
        f.count > 0 && f.count <= 2 * 3 * (f.u_range[1] - f.u_range[0]),
        "{f:?}"
    );
    // Thinner than the crease is tight: no fold.
    assert!(built(&g, 1.0).folds.is_empty());
}

#[test]
fn separate_bends_are_separate_folds() {
    // Two creases of radius 1, at x = -10 (sample 15) and x = +10 (45).
    let g = grid(61, 3, |u, v| {
        let x = 40.0 * u - 20.0;
        let crease = |c: f64| ((x - c) * (x - c) + 1.0).sqrt();
        [x, 10.0 * v, crease(-10.0) + crease(10.0)]
    });
    let folds = built(&g, 6.0).folds;
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!(
        folds[0].u_range[1] < 30 && folds[1].u_range[0] > 30,
        "{folds:?}"
    );
}

// ----------------------------------------------------- open surfaces

#[test]
fn zero_thickness_gives_an_open_surface() {
    for (name, g) in both_orientations() {
        let b = built(&g, 0.0);
        let topo = b.mesh.topology_welded();
        assert!(
            topo.is_oriented_manifold() && !topo.is_closed_manifold(),
            "{name}"
        );
        assert_eq!(topo.euler_characteristic(), 1, "{name}: a disk");
        if !name.starts_with("nurbs-fault-tip") {
            assert_eq!(topo.boundary_edges, rim_edges(&g), "{name}");
        }
        assert_eq!(b.stats.volume, None, "{name}: no volume claimed");
        assert!(b.folds.is_empty());
        if !name.starts_with("nurbs-fault-tip") {
            assert_eq!(
                b.mesh.positions, g.positions,
                "{name}: the samples themselves"
            );
        }
        assert_eq!(disagreeing(&b.mesh), 0, "{name}");
        assert!(
            (b.stats.area - b.mesh.area()).abs() <= 1e-12 * b.stats.area,
            "{name}"
        );
    }
}

#[test]
fn planar_zero_thickness_area_is_exact() {
    let b = built(&grid(6, 9, |u, v| [30.0 * u, 70.0 * v, 5.0]), 0.0);
    assert!((b.stats.area - 2100.0).abs() < 1e-9);
    assert_eq!(b.stats.bbox, ([0.0, 0.0, 5.0], [30.0, 70.0, 5.0]));
}

// ------------------------------------------------ triangulation, poles

/// `t` rotated to start at its lowest index, so equal triangles compare equal.
fn canonical(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).unwrap();
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

fn canonical_set(m: &TriMesh) -> Vec<[u32; 3]> {
    let mut v: Vec<_> = m.triangles.iter().map(|&t| canonical(t)).collect();
    v.sort();
    v
}

#[test]
fn quads_split_along_the_shorter_diagonal() {
    // Samples (i, j) at index 2 i + j: a = 0, b = 2, c = 3, d = 1.
    // Sheared cell: diagonal b-d is shorter than a-c.
    let b = built(&grid(2, 2, |u, v| [10.0 * u + 8.0 * v, 10.0 * v, 0.0]), 0.0);
    assert_eq!(canonical_set(&b.mesh), vec![[0, 2, 1], [1, 2, 3]]);
    // Sheared the other way: a-c is shorter.
    let b = built(&grid(2, 2, |u, v| [10.0 * u - 8.0 * v, 10.0 * v, 0.0]), 0.0);
    assert_eq!(canonical_set(&b.mesh), vec![[0, 2, 3], [0, 3, 1]]);
    // Square cells tie: a-c, the diagonal through the lowest index.
    let b = built(&grid(2, 2, |u, v| [10.0 * u, 10.0 * v, 0.0]), 0.0);
    assert_eq!(canonical_set(&b.mesh), vec![[0, 2, 3], [0, 3, 1]]);
}

#[test]
fn both_sheets_use_the_mid_surface_split() {
    for (name, g) in zoo().into_iter().filter(|(n, _)| n != "nurbs-fault-tip") {
        let b = built(&g, 2.0);
        let n = g.positions.len() as u32;
        let m = canonical_set(&built(&g, 0.0).mesh);
        let sheet = |lo: u32| {
            let mut v: Vec<_> = b
                .mesh
                .triangles
                .iter()
                .filter(|t| t.iter().all(|&x| (lo..lo + n).contains(&x)))
                .map(|t| canonical(t.map(|x| x - lo)))
                .collect();
            v.sort();
            v
        };
        let (upper, lower) = (sheet(0), sheet(n));
        let reversed = |s: &[[u32; 3]]| {
            let mut v: Vec<_> = s.iter().map(|t| canonical([t[0], t[2], t[1]])).collect();
            v.sort();
            v
        };
        assert!(upper == m || upper == reversed(&m), "{name}");
        assert_eq!(lower, reversed(&upper), "{name}");
    }
}

#[test]
fn fault_tip_pole_gives_a_closed_body() {
    for origin in [[0.0; 3], UTM] {
        let g = nurbs_fault_tip(origin);
        // The pole: the first row of samples is one point, to rounding.
        let near = |p: &[f64; 3]| (0..3).all(|k| (p[k] - g.positions[0][k]).abs() < 1e-8);
        assert!(g.positions[..g.nv].iter().all(near));
        for g in [g.clone(), flipped(&g)] {
            let b = built(&g, 2.0);
            // Made exact in both sheets.
            for sheet in [0, g.positions.len()] {
                let pole = &b.mesh.positions[sheet..sheet + g.nv];
                assert!(pole.iter().all(|p| *p == pole[0]), "{pole:?}");
            }
            let topo = b.mesh.topology_welded();
            assert!(topo.is_closed_manifold(), "{topo:?}");
            assert_eq!(topo.euler_characteristic(), 2);
            assert!(b.stats.volume.unwrap() > 0.0);
            assert!(b.folds.is_empty(), "{:?}", b.folds);
            assert_eq!(disagreeing(&b.mesh), 0);
            // The open tip: a disk whose pole cells are triangles.
            let open = built(&g, 0.0);
            assert_eq!(open.stats.triangles, 2 * 16 * 12 - 12);
            let topo = open.mesh.topology_welded();
            assert!(topo.is_oriented_manifold() && topo.euler_characteristic() == 1);
        }
    }
}

// ------------------------------------------------------- determinism

/// Every number of a body, as bits.
fn fingerprint(b: &Body) -> Vec<u64> {
    let m = &b.mesh;
    let mut v: Vec<u64> = m
        .positions
        .iter()
        .chain(&m.normals)
        .flatten()
        .map(|x| x.to_bits())
        .collect();
    v.extend(m.triangles.iter().flatten().map(|&i| i as u64));
    let s = &b.stats;
    v.extend([s.triangles as u64, s.vertices as u64, s.area.to_bits()]);
    v.extend(s.volume.map(f64::to_bits));
    v.extend(s.bbox.0.iter().chain(&s.bbox.1).map(|x| x.to_bits()));
    for f in &b.folds {
        v.extend([f.sheet as u64, f.count as u64]);
        v.extend(f.u_range.iter().chain(&f.v_range).map(|&x| x as u64));
    }
    v
}

#[test]
fn same_grid_gives_the_same_bytes() {
    let mut cases = zoo();
    cases.push(("tight".into(), cylinder(1.0)));
    for (name, g) in cases {
        for t in [0.0, 3.0] {
            let a = fingerprint(&built(&g, t));
            assert_eq!(a, fingerprint(&built(&g.clone(), t)), "{name}");
        }
    }
}

// ------------------------------------------------------------ errors

#[test]
fn degenerate_grids_are_typed_errors() {
    let ok = grid(3, 3, |u, v| [u, v, 0.0]);
    let mut thin = ok.clone();
    thin.nu = 1;
    thin.nv = 9;
    assert_eq!(
        body(&thin, 1.0),
        Err(BodyError::TooFewSamples { nu: 1, nv: 9 })
    );
    let mut short = ok.clone();
    short.normals.pop();
    let mismatch = BodyError::LengthMismatch {
        expected: 9,
        positions: 9,
        normals: 8,
    };
    assert_eq!(body(&short, 1.0), Err(mismatch));
    let mut huge = ok.clone();
    (huge.nu, huge.nv) = (usize::MAX / 2, 3);
    assert!(matches!(
        body(&huge, 1.0),
        Err(BodyError::LengthMismatch { .. })
    ));
    let mut nan = ok.clone();
    nan.positions[4][2] = f64::NAN;
    assert_eq!(body(&nan, 1.0), Err(BodyError::NonFinite { index: 4 }));
    let mut inf = ok.clone();
    inf.normals[5][0] = f64::INFINITY;
    assert_eq!(body(&inf, 0.0), Err(BodyError::NonFinite { index: 5 }));
    let mut zero = ok.clone();
    zero.normals[2] = [0.0; 3];
    assert_eq!(body(&zero, 1.0), Err(BodyError::ZeroNormal { index: 2 }));
    let mut far = ok.clone();
    far.positions[7][0] = 2.0 * MAX_COORDINATE;
    assert_eq!(body(&far, 1.0), Err(BodyError::OutOfRange { index: 7 }));
    assert_eq!(body(&ok, -1.0), Err(BodyError::BadThickness(-1.0)));
    assert!(matches!(
        body(&ok, f64::INFINITY),
        Err(BodyError::BadThickness(_))
    ));
    assert!(matches!(
        body(&ok, f64::NAN),
        Err(BodyError::BadThickness(_))
    ));
    assert!(matches!(body(&ok, 1e200), Err(BodyError::BadThickness(_))));
    assert!(matches!(
        body(&SurfaceGrid::default(), 1.0),
        Err(BodyError::TooFewSamples { .. })
    ));
}

#[test]
fn unnormalised_normals_are_accepted_and_made_unit() {
    let g = grid(4, 3, |u, v| [20.0 * u, 10.0 * v, 2.0 * u * v]);
    let mut scaled = g.clone();
    scaled
        .normals
        .iter_mut()
        .for_each(|n| *n = n.map(|x| 1e-3 * x));
    let (a, b) = (built(&g, 1.0), built(&scaled, 1.0));
    let close = |x: &[f64; 3], y: &[f64; 3]| (0..3).all(|k| (x[k] - y[k]).abs() < 1e-12);
    assert!(a
        .mesh
        .positions
        .iter()
        .zip(&b.mesh.positions)
        .all(|(x, y)| close(x, y)));
    assert!(b
        .mesh
        .normals
        .iter()
        .all(|n| (dot(*n, *n) - 1.0).abs() < 1e-12));
}

#[test]
fn thickness_below_coordinate_resolution_is_refused() {
    // At y ~ 2.5e6 one ulp is 4.7e-10: the sheets would not be told apart.
    let g = random_height(3, UTM, 9, 7);
    assert!(matches!(body(&g, 1e-9), Err(BodyError::TooThin { .. })));
    assert!(body(&g, 1e-3).is_ok());
    // Locally, the same thickness is fine.
    let local = random_height(3, [0.0; 3], 9, 7);
    assert!(body(&local, 1e-6).is_ok());
}

#[test]
fn collapsed_surface_is_an_error_not_an_empty_body() {
    let s = Surface::clamped_uniform(1, 1, 2, 2, vec![[1.0, 2.0, 3.0]; 4], vec![1.0; 4])
        .expect("valid");
    let g = s.grid(4, 4, true);
    assert_eq!(body(&g, 1.0), Err(BodyError::ZeroArea));
    assert_eq!(body(&g, 0.0), Err(BodyError::ZeroArea));
}

#[test]
fn errors_say_what_is_wrong() {
    let msg = |e: BodyError| e.to_string();
    assert!(msg(BodyError::TooFewSamples { nu: 1, nv: 5 }).contains("1 x 5"));
    assert!(msg(BodyError::NonFinite { index: 12 }).contains("12"));
    assert!(msg(BodyError::BadThickness(-2.0)).contains("-2"));
    let e = body(&random_height(3, UTM, 9, 7), 1e-9).unwrap_err();
    assert!(msg(e).contains("too thin"));
}

/// Half arbitrary grids ([`garbage_grid`]), half planes with unit normals
/// and a positive thickness, which build: both paths are exercised.
fn arbitrary_grid() -> impl Strategy<Value = (SurfaceGrid, f64)> {
    let plane = (
        2usize..6,
        2usize..6,
        -1.0..1.0f64,
        -1.0..1.0f64,
        0.01..5.0f64,
    )
        .prop_map(|(nu, nv, a, b, t)| {
            let l = (a * a + b * b + 1.0).sqrt();
            let n = [-a / l, -b / l, 1.0 / l];
            let mut positions = Vec::new();
            for i in 0..nu {
                for j in 0..nv {
                    let (x, y) = (10.0 * i as f64, 10.0 * j as f64);
                    positions.push([x, y, a * x + b * y]);
                }
            }
            let g = SurfaceGrid {
                nu,
                nv,
                normals: vec![n; positions.len()],
                positions,
            };
            (g, t)
        });
    prop_oneof![garbage_grid(), plane]
}

/// A grid with arbitrary sizes, lengths and numbers, special values included.
fn garbage_grid() -> impl Strategy<Value = (SurfaceGrid, f64)> {
    let number = prop_oneof![
        4 => -1e3..1e3f64,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
        1 => Just(1e-300),
        1 => Just(4e5),
    ];
    let point = [number.clone(), number.clone(), number.clone()];
    let thickness = prop_oneof![
        3 => 0.0..10.0f64,
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(f64::NAN),
        1 => Just(1e-300),
        1 => Just(1e300),
    ];
    (0usize..5, 0usize..5, 0usize..3, 0usize..3)
        .prop_flat_map(move |(nu, nv, dp, dn)| {
            let len = |d: usize| (nu * nv + d).saturating_sub(1);
            (
                Just((nu, nv)),
                proptest::collection::vec(point.clone(), len(dp)),
                proptest::collection::vec(point.clone(), len(dn)),
                thickness.clone(),
            )
        })
        .prop_map(|((nu, nv), positions, normals, t)| {
            let g = SurfaceGrid {
                nu,
                nv,
                positions,
                normals,
            };
            (g, t)
        })
}

/// Fixed seed and no failure files: the same cases on every run (a failure
/// prints its shrunk input).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_260_413),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Arbitrary grids and thicknesses give a body or an error, never a panic,
/// and every body is finite and indexes its own vertices. Counted: a
/// strategy that almost never builds a body would check the error path
/// only, so both outcomes must be common.
#[test]
fn arbitrary_input_is_a_body_or_an_error_never_a_panic() {
    use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
    let (bodies, errors) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut runner = proptest::test_runner::TestRunner::new(config(2000));
    runner
        .run(&arbitrary_grid(), |(g, t)| {
            let Ok(b) = body(&g, t) else {
                errors.fetch_add(1, Relaxed);
                return Ok(());
            };
            bodies.fetch_add(1, Relaxed);
            let m = &b.mesh;
            let finite = |p: &[f64; 3]| p.iter().all(|x| x.is_finite());
            prop_assert!(m.positions.iter().all(finite) && m.normals.iter().all(finite));
            prop_assert!(m
                .triangles
                .iter()
                .flatten()
                .all(|&v| (v as usize) < m.positions.len()));
            prop_assert!(b.stats.area.is_finite());
            prop_assert!(b.stats.volume.is_none_or(f64::is_finite));
            Ok(())
        })
        .unwrap();
    let (bodies, errors) = (bodies.into_inner(), errors.into_inner());
    println!("{bodies} bodies, {errors} errors");
    assert!(
        bodies >= 100 && errors >= 100,
        "{bodies} bodies and {errors} errors of 2000 arbitrary inputs"
    );
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn random_smooth_faults_give_closed_outward_bodies(
        seed in 0u64..1_000_000,
        nu in 2usize..30,
        nv in 2usize..30,
        far in any::<bool>(),
        flip in any::<bool>(),
        t in 0.05..3.0f64,
    ) {
        let g = random_height(seed, if far { UTM } else { [0.0; 3] }, nu, nv);
        let g = if flip { flipped(&g) } else { g };
        let b = built(&g, t);
        let topo = b.mesh.topology_welded();
        prop_assert!(topo.is_closed_manifold(), "{:?}", topo);
        prop_assert_eq!(topo.euler_characteristic(), 2);
        prop_assert!(b.folds.is_empty());
        let v = b.stats.volume.unwrap();
        let expected = first_order_volume(&g, t);
        prop_assert!((v - expected).abs() < 2e-3 * expected, "{} vs {}", v, expected);
        // Shading agrees with the facets unless the sampling is too coarse
        // for the surface (a facet spanning a change of slope).
        if resolved(&g, 60.0) {
            prop_assert_eq!(disagreeing(&b.mesh), 0);
        }
    }
}

// ------------------------------------------------------ mesh analysis

/// A tetrahedron, outward wound, vertices 0..4.
fn tetra(offset: [f64; 3]) -> TriMesh {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    TriMesh {
        positions: p
            .iter()
            .map(|q| [0, 1, 2].map(|k| q[k] + offset[k]))
            .collect(),
        normals: vec![[0.0, 0.0, 1.0]; 4],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

#[test]
fn tetrahedron_is_closed_with_volume_one_sixth() {
    let t = tetra([4e5, 2.5e6, 100.0]);
    assert!(t.is_closed_manifold());
    assert_eq!(t.topology().euler_characteristic(), 2);
    assert!((t.volume() - 1.0 / 6.0).abs() < 1e-9);
    let area = 1.5 + 3f64.sqrt() / 2.0;
    assert!((t.area() - area).abs() < 1e-9);
}

#[test]
fn inside_out_tetrahedron_has_negative_volume() {
    let mut t = tetra([0.0; 3]);
    t.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    assert!(t.is_closed_manifold());
    assert!((t.volume() + 1.0 / 6.0).abs() < 1e-12);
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
fn missing_triangle_leaves_a_boundary() {
    let mut t = tetra([0.0; 3]);
    t.triangles.pop();
    let topo = t.topology();
    assert_eq!(topo.boundary_edges, 3);
    assert!(topo.is_oriented_manifold() && !topo.is_closed_manifold());
}

#[test]
fn two_tetrahedra_sharing_a_vertex_are_pinched() {
    // A second tetrahedron mirrored through the origin, sharing vertex 0.
    let mut m = tetra([0.0; 3]);
    let mirrored = tetra([0.0; 3]).positions[1..]
        .iter()
        .map(|p| p.map(|x| -x))
        .collect::<Vec<_>>();
    m.positions.extend(mirrored);
    m.triangles
        .extend([[0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]]);
    let topo = m.topology();
    assert_eq!(topo.pinched_vertices, 1, "{topo:?}");
    assert_eq!(
        topo.boundary_edges + topo.non_manifold_edges + topo.inconsistent_edges,
        0
    );
    assert!(!topo.is_closed_manifold());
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
fn out_of_range_index_is_degenerate_not_a_panic() {
    let mut t = tetra([0.0; 3]);
    t.triangles.push([0, 1, 99]);
    let topo = t.topology();
    assert_eq!(topo.degenerate_triangles, 1);
    assert!((t.volume() - 1.0 / 6.0).abs() < 1e-12);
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
    // -0.0 and 0.0 are the same position.
    let mut t = tetra([0.0; 3]);
    t.positions.push([-0.0, 0.0, 0.0]);
    t.triangles[0] = [4, 2, 1];
    assert!(t.topology_welded().is_closed_manifold());
}
