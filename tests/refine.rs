//! Properties of `geometry::refine`: a closed body refined where a field
//! bends stays closed (welded, and in f32: no T-junction), keeps its volume
//! before it is moved, follows the field more closely once moved, and the
//! refinement stays within its bounds.

use faultline::geometry::mesh::TriMesh;
use faultline::geometry::refine::{
    refine, refined, welded_by_snap, Tolerance, MAX_GROWTH, MIN_SPLITS,
};
use faultline::geometry::weld::f32_report;

/// A flat-shaded box (each face its own four corner copies, its own normal,
/// as a body's rims and caps are): closed only once its copies are welded.
/// `seam` moves the copies of the +x face by that much along (1, 1, 1)
/// (a seam whose copies differ by a rounding).
fn flat_box(lo: [f64; 3], hi: [f64; 3], seam: f64) -> TriMesh {
    let mut m = TriMesh::default();
    // (axis, side): the face at lo or hi of that axis.
    for axis in 0..3 {
        for high in [false, true] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let at = |a: bool, b: bool| {
                let mut p = [0.0; 3];
                p[axis] = if high { hi[axis] } else { lo[axis] };
                p[u] = if a { hi[u] } else { lo[u] };
                p[v] = if b { hi[v] } else { lo[v] };
                if axis == 0 && high {
                    p = p.map(|x| x + seam);
                }
                p
            };
            let mut n = [0.0; 3];
            n[axis] = if high { 1.0 } else { -1.0 };
            let base = m.positions.len() as u32;
            for (a, b) in [(false, false), (true, false), (true, true), (false, true)] {
                m.positions.push(at(a, b));
                m.normals.push(n);
            }
            // (u, v) is right-handed with the axis: counter-clockwise seen
            // from +axis; reversed for the low face.
            if high {
                m.triangles.push([base, base + 1, base + 2]);
                m.triangles.push([base, base + 2, base + 3]);
            } else {
                m.triangles.push([base, base + 2, base + 1]);
                m.triangles.push([base, base + 3, base + 2]);
            }
        }
    }
    m
}

/// A drag-like field: points rise by `slip` across a band of `width`
/// around x = `at` (smoothstep), nothing on the low side.
fn drag(at: f64, width: f64, slip: f64) -> impl Fn(&[[f64; 3]]) -> Vec<[f64; 3]> {
    move |points| {
        points
            .iter()
            .map(|p| {
                let x = ((p[0] - at) / width + 0.5).clamp(0.0, 1.0);
                let s = x * x * x * (x * (x * 6.0 - 15.0) + 10.0);
                [p[0], p[1], p[2] + slip * s]
            })
            .collect()
    }
}

fn tol(deviation: f64) -> Tolerance {
    Tolerance {
        deviation,
        snap: 1e-6,
        coherent: 0.5,
    }
}

/// The largest distance, over the edges of `mesh`, between where the field
/// moves an edge's midpoint and the midpoint of its moved ends, across the
/// surface: how far the moved mesh cuts the field's corners.
fn worst_corner_cut(mesh: &TriMesh, field: &impl Fn(&[[f64; 3]]) -> Vec<[f64; 3]>) -> f64 {
    let moved = field(&mesh.positions);
    let mut worst: f64 = 0.0;
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e] as usize, t[(e + 1) % 3] as usize);
            let mid = [0, 1, 2].map(|k| (mesh.positions[a][k] + mesh.positions[b][k]) / 2.0);
            let want = field(&[mid])[0];
            let got = [0, 1, 2].map(|k| (moved[a][k] + moved[b][k]) / 2.0);
            // Across the surface: the box's faces are flat, so both ends
            // share the face's normal.
            let n = mesh.normals[a];
            let d = (0..3).map(|k| (want[k] - got[k]) * n[k]).sum::<f64>().abs();
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn a_closed_box_refined_stays_closed_and_keeps_its_volume() {
    let (lo, hi) = ([1000.0, 2000.0, 100.0], [1010.0, 2004.0, 102.0]);
    let body = flat_box(lo, hi, 0.0);
    assert!(body.topology_welded().is_closed_manifold());
    let field = drag(1006.3, 1.0, 3.0);
    let fine = refine(&body, &tol(0.05), &field);
    assert!(
        fine.triangles.len() > 4 * body.triangles.len(),
        "the bend is refined: {} triangles from {}",
        fine.triangles.len(),
        body.triangles.len()
    );
    let topo = fine.topology_welded();
    assert!(topo.is_closed_manifold(), "{topo:?}");
    assert_eq!(topo.euler_characteristic(), 2);
    // No T-junction as a glTF reader sees it: every edge of the f32 welded
    // mesh is shared by exactly two triangles.
    let report = f32_report(&fine, lo);
    assert!(report.is_closed_manifold(), "{report:?}");
    // Splitting flat faces keeps the volume (80 m³).
    let (v0, v1) = (body.volume(), fine.volume());
    assert!(
        (v0 - 80.0).abs() < 1e-9 && (v1 - v0).abs() < 1e-9,
        "{v0} {v1}"
    );
    // Every new vertex lies on the box's surface.
    for p in &fine.positions {
        let on = (0..3).any(|k| p[k] == lo[k] || p[k] == hi[k]);
        let inside = (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
        assert!(on && inside, "{p:?}");
    }
}

#[test]
fn the_moved_refined_mesh_cuts_the_fields_corners_less() {
    let body = flat_box([0.0; 3], [10.0, 4.0, 2.0], 0.0);
    let field = drag(6.3, 3.0, 3.0);
    let coarse = worst_corner_cut(&body, &field);
    let fine = refine(&body, &tol(0.05), &field);
    let refined = worst_corner_cut(&fine, &field);
    assert!(
        coarse > 1.0,
        "the coarse box cuts the drag's corner: {coarse}"
    );
    assert!(
        refined < coarse / 4.0,
        "three levels of splits: {refined} (from {coarse})"
    );
}

#[test]
fn a_seam_whose_copies_differ_within_the_snap_is_split_alike_on_both_sides() {
    // The +x face's corners are 1e-8 off the other faces' copies: one
    // vertex within the snap, not bit-identical.
    let body = flat_box([0.0; 3], [10.0, 4.0, 2.0], 1e-8);
    assert!(!body.topology_welded().is_closed_manifold());
    // Bends across the +x face and the faces that meet it.
    let field = drag(9.0, 1.0, 2.0);
    let t = Tolerance {
        deviation: 0.01,
        snap: 1e-6,
        coherent: 0.5,
    };
    let fine = refine(&body, &t, &field);
    assert!(fine.triangles.len() > body.triangles.len());
    // Welded at the snap (each vertex moved onto its class's first), the
    // refined box is closed: both sides of the seam split its edges at the
    // same points.
    let class = welded_by_snap(&fine.positions, t.snap);
    let mut welded = fine.clone();
    for (p, &c) in welded.positions.iter_mut().zip(&class) {
        *p = fine.positions[c as usize];
    }
    let topo = welded.topology_welded();
    assert!(topo.is_closed_manifold(), "{topo:?}");
}

#[test]
fn a_field_that_moves_every_point_alike_splits_nothing() {
    let body = flat_box([0.0; 3], [10.0, 4.0, 2.0], 0.0);
    let shift = |points: &[[f64; 3]]| -> Vec<[f64; 3]> {
        points
            .iter()
            .map(|p| [p[0] + 1.0, p[1], p[2] - 2.0])
            .collect()
    };
    assert_eq!(refine(&body, &tol(1e-6), shift), body);
}

#[test]
fn a_step_is_refined_within_its_bounds() {
    // A discontinuity cannot be followed: the splits stop at the level cap
    // and the vertex cap, and the body stays closed.
    let body = flat_box([0.0; 3], [10.0, 4.0, 2.0], 0.0);
    let step = |points: &[[f64; 3]]| -> Vec<[f64; 3]> {
        points
            .iter()
            .map(|p| [p[0], p[1], p[2] + if p[0] > 5.3 { 1.0 } else { 0.0 }])
            .collect()
    };
    let fine = refine(&body, &tol(1e-3), step);
    let welded_before = welded_by_snap(&body.positions, 1e-6);
    let distinct = |c: &[u32]| (0..c.len()).filter(|&v| c[v] == v as u32).count();
    let (before, after) = (
        distinct(&welded_before),
        distinct(&welded_by_snap(&fine.positions, 1e-6)),
    );
    assert!(after > before);
    assert!(
        (after - before) as f64
            <= (MAX_GROWTH * body.positions.len() as f64).max(MIN_SPLITS as f64),
        "{after} welded vertices from {before}"
    );
    assert!(fine.topology_welded().is_closed_manifold());
}

/// Whether the move from `before` to `after` (same triangles) turns a
/// triangle over or collapses it, by the sign of its normal.
fn any_turned(before: &TriMesh, after: &TriMesh) -> bool {
    let normal = |m: &TriMesh, t: [u32; 3]| {
        let [a, b, c] = t.map(|v| m.positions[v as usize]);
        let (u, v) = (
            [0, 1, 2].map(|k| b[k] - a[k]),
            [0, 1, 2].map(|k| c[k] - a[k]),
        );
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    before.triangles.iter().any(|&t| {
        let (a, b) = (normal(before, t), normal(after, t));
        (0..3).map(|k| a[k] * b[k]).sum::<f64>() <= 0.0
    })
}

#[test]
fn a_split_the_move_would_turn_over_is_refused_and_the_rest_is_refined() {
    // Two flat triangles in z = 0, facing +z. Near y = 0 the field carries
    // points back over themselves: (-0.8, 0, 1) x^0.152, so an edge's
    // midpoint (x = 0.5) moves by 0.9 of the slip, past the far end's
    // share; the triangle moved stays upright (its +x corner lands at
    // x = 0.2), its halves would not. Near y = 10 it lifts the points by
    // x², a bend whose splits stay upright.
    let mut plane = TriMesh::default();
    for y in [0.0, 10.0] {
        let base = plane.positions.len() as u32;
        for p in [[0.0, y, 0.0], [1.0, y, 0.0], [0.0, y + 1.0, 0.0]] {
            plane.positions.push(p);
            plane.normals.push([0.0, 0.0, 1.0]);
        }
        plane.triangles.push([base, base + 1, base + 2]);
    }
    let field = |points: &[[f64; 3]]| -> Vec<[f64; 3]> {
        points
            .iter()
            .map(|p| {
                let x = p[0].clamp(0.0, 1.0);
                if p[1] < 5.0 {
                    let s = x.powf(0.152);
                    [p[0] - 0.8 * s, p[1], p[2] + s]
                } else {
                    [p[0], p[1], p[2] + x * x]
                }
            })
            .collect()
    };
    let after = TriMesh {
        positions: field(&plane.positions),
        ..plane.clone()
    };
    assert!(!any_turned(&plane, &after), "the move alone folds nothing");
    let (fine, moved) = refined(&plane, after, &tol(0.01), field);
    assert_eq!(fine.triangles, moved.triangles);
    assert!(
        !any_turned(&fine, &moved),
        "no refined triangle is turned over"
    );
    let near = |y0: f64| {
        fine.triangles
            .iter()
            .filter(|t| {
                t.iter()
                    .all(|&v| (fine.positions[v as usize][1] - y0).abs() <= 1.0)
            })
            .count()
    };
    assert_eq!(near(0.0), 1, "the folding triangle is left whole");
    assert!(near(10.0) > 4, "the lifted one is refined: {}", near(10.0));
    // Its split points lie where the field takes them.
    for (p, q) in fine.positions.iter().zip(&moved.positions).skip(6) {
        let want = field(&[*p])[0];
        assert!(
            (0..3).all(|k| (want[k] - q[k]).abs() < 1e-12),
            "{p:?} {q:?}"
        );
    }
}
