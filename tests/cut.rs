//! Cutting a body by a fault zone (geometry::cut): each piece closed and on
//! its side, its border on the exact face (On-To-Surface, against closed
//! forms), volume conserved, the drag rigid outside its reach.

use faultline::geometry::body;
use faultline::geometry::cut::{self, Feet, Side, Zone};

use faultline::geometry::foot::Projector;
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::nurbs::Surface;

/// A bilinear patch through four corners (degree 1 x 1).
fn plane(c: [[f64; 3]; 4]) -> Surface {
    Surface::clamped_uniform(1, 1, 2, 2, vec![c[0], c[1], c[2], c[3]], vec![1.0; 4]).unwrap()
}

/// The vertical plane x = 50 over y, z in [-20, 120].
fn wall() -> Surface {
    plane([
        [50.0, -20.0, -20.0],
        [50.0, -20.0, 120.0],
        [50.0, 120.0, -20.0],
        [50.0, 120.0, 120.0],
    ])
}

/// A quarter cylinder of radius r about the z axis, z in [-20, 120]
/// (rational quadratic in u, exact).
fn quarter_cylinder(r: f64) -> Surface {
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[r, 0.0], [r, r], [0.0, r]];
    let mut pts = Vec::new();
    let mut weights = Vec::new();
    for (i, a) in arc.iter().enumerate() {
        for z in [-20.0, 120.0] {
            pts.push([a[0], a[1], z]);
            weights.push(if i == 1 { w } else { 1.0 });
        }
    }
    Surface::clamped_uniform(2, 1, 3, 2, pts, weights).unwrap()
}

/// A gently dipping fault zone across x and y in [10, 100] (inside the
/// angular range of the quarter cylinder's arc, and across the wall).
fn dipping_body(thickness: f64) -> TriMesh {
    let s = plane([
        [10.0, 10.0, 40.0],
        [10.0, 100.0, 40.0],
        [100.0, 10.0, 70.0],
        [100.0, 100.0, 70.0],
    ]);
    body::body(&s.grid(41, 21, true), thickness).unwrap().mesh
}

/// The zone of half thickness `half` about the surface `proj` projects onto.
fn zone<'a>(proj: &'a Projector<'a>, half: f64) -> Zone<'a> {
    Zone {
        proj,
        half,
        snap: 1e-6,
    }
}

fn closed_with_positive_volume(m: &TriMesh, what: &str) {
    assert!(!m.triangles.is_empty(), "{what} is empty");
    let t = m.topology_welded();
    assert!(t.is_closed_manifold(), "{what} is not closed: {t:?}");
    assert!(m.volume() > 0.0, "{what} has volume {}", m.volume());
}

fn signed_distance(proj: &Projector, p: [f64; 3]) -> f64 {
    proj.foot(p).distance
}

#[test]
fn a_plane_zone_splits_a_body_into_two_closed_pieces_on_its_faces() {
    let y = wall();
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = zone(&proj, 1.5);
    let x = dipping_body(2.0);
    let (hw, fw) = cut::sides(&x, &x, &zone, true).unwrap();
    for (side, p) in [(Side::Hanging, hw), (Side::Foot, fw)] {
        closed_with_positive_volume(&p.mesh, side.short());
        assert!(!p.border.is_empty());
        // The vertical plane's oriented normal is +x (east), so the hanging
        // wall is x > 51.5 and the footwall x < 48.5.
        for (b, _) in &p.border {
            let expected = if side == Side::Hanging { 51.5 } else { 48.5 };
            assert!((b[0] - expected).abs() <= 1e-9, "border at {b:?}");
        }
        for q in &p.mesh.positions {
            let d = signed_distance(&proj, *q);
            match side {
                Side::Hanging => assert!(d >= 1.5 - 1e-9, "{q:?} not beyond the face"),
                Side::Foot => assert!(d <= -1.5 + 1e-9, "{q:?} not beyond the face"),
            }
        }
    }
}

#[test]
fn pieces_and_the_zone_conserve_volume() {
    for (name, y) in [("wall", wall()), ("cylinder", quarter_cylinder(60.0))] {
        let grid = y.grid(40, 8, true);
        let proj = Projector::new(&y, &grid);
        let zone = zone(&proj, 1.0);
        let x = dipping_body(3.0);
        let feet = Feet::default();
        let (hw, fw) = cut::sides(&x, &x, &zone, true).unwrap();
        let (hw, fw) = (hw.mesh, fw.mesh);
        let inside = cut::inside(&x, &zone, true, &feet).unwrap();
        closed_with_positive_volume(&inside, "the zone's share");
        let sum = hw.volume() + fw.volume() + inside.volume();
        let whole = x.volume();
        assert!(
            (sum - whole).abs() <= 1e-6 * whole,
            "{name}: {sum} != {whole} (hw {}, fw {}, zone {})",
            hw.volume(),
            fw.volume(),
            inside.volume()
        );
    }
}

#[test]
fn past_the_zones_edge_a_vertex_near_a_face_moves_onto_it_not_to_the_edge() {
    // Y: the wall x = 50 cut off at y = 20; X crosses it for y in [10, 100],
    // so mostly along its tangent continuation. With a snap of 0.5, X's
    // vertices at x = 50.5 (0.3 from the face x = 50.8) are moved onto the
    // face: along its normal, by 0.3, wherever their foot is. (They were
    // moved to the foot on the edge plus the level, up to 80 m away, which
    // folded the cap.) Every vertex of a piece is one of X's, one of them
    // moved by at most the snap, or a cut point on one of X's edges.
    let y = plane([
        [50.0, -20.0, -20.0],
        [50.0, -20.0, 120.0],
        [50.0, 20.0, -20.0],
        [50.0, 20.0, 120.0],
    ]);
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = Zone {
        proj: &proj,
        half: 0.8,
        snap: 0.5,
    };
    let x = dipping_body(1.0);
    let (hw, fw) = cut::sides(&x, &x, &zone, true).unwrap();
    let near = |q: [f64; 3]| {
        x.positions.iter().any(|p| {
            let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= 0.5 + 1e-9
        })
    };
    let on_edge = |q: [f64; 3]| {
        x.triangles.iter().any(|t| {
            (0..3).any(|k| {
                let (a, b) = (
                    x.positions[t[k] as usize],
                    x.positions[t[(k + 1) % 3] as usize],
                );
                let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let aq = [q[0] - a[0], q[1] - a[1], q[2] - a[2]];
                let l2 = ab.iter().map(|c| c * c).sum::<f64>();
                let t = (0..3).map(|i| ab[i] * aq[i]).sum::<f64>() / l2;
                let off = (0..3)
                    .map(|i| (aq[i] - t * ab[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                (-1e-12..=1.0 + 1e-12).contains(&t) && off <= 1e-9
            })
        })
    };
    let mut snapped = 0;
    for (side, p) in [(Side::Hanging, hw), (Side::Foot, fw)] {
        closed_with_positive_volume(&p.mesh, side.short());
        for &q in &p.mesh.positions {
            if x.positions.contains(&q) || on_edge(q) {
                continue;
            }
            assert!(
                near(q),
                "{}: {q:?} is neither X's nor near it",
                side.short()
            );
            snapped += 1;
        }
    }
    assert!(snapped > 0, "no vertex was snapped: the test tests nothing");
}

#[test]
fn a_cut_by_a_cylinder_ends_exactly_on_its_radius() {
    // On-To-Surface against the closed form: the faces of a zone of half
    // thickness h about a cylinder of radius r are the cylinders r ± h.
    let r = 60.0;
    let y = quarter_cylinder(r);
    let grid = y.grid(40, 8, true);
    let proj = Projector::new(&y, &grid);
    let h = 1.25;
    let zone = Zone {
        proj: &proj,
        half: h,
        snap: 1e-6,
    };
    let x = dipping_body(2.0);
    // The cylinder's normal points outward (its mean is horizontal, to the
    // north-east: east decides); check which radius each side ends on.
    let (hw, fw) = cut::sides(&x, &x, &zone, true).unwrap();
    for (side, p) in [(Side::Hanging, hw), (Side::Foot, fw)] {
        closed_with_positive_volume(&p.mesh, side.short());
        let radii: Vec<f64> = p.border.iter().map(|(b, _)| b[0].hypot(b[1])).collect();
        let target = if side == Side::Hanging { r + h } else { r - h };
        for rho in &radii {
            assert!(
                (rho - target).abs() <= 1e-9 * r,
                "{side:?}: radius {rho}, expected {target}"
            );
        }
    }
}

#[test]
fn zero_thickness_cut_of_an_open_surface_keeps_it_open_on_the_plane() {
    let y = wall();
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = zone(&proj, 0.0);
    let x = dipping_body(0.0);
    let (hw, fw) = cut::sides(&x, &x, &zone, false).unwrap();
    let area = hw.mesh.area() + fw.mesh.area();
    assert!((area - x.area()).abs() <= 1e-9 * x.area());
    for (b, _) in hw.border.iter().chain(&fw.border) {
        assert!((b[0] - 50.0).abs() <= 1e-9);
    }
}

#[test]
fn the_drag_is_rigid_beyond_its_reach_and_smooth_inside() {
    let y = wall();
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = zone(&proj, 1.0);
    let x = dipping_body(1.0);
    let mut m = x.clone();
    let slip = [0.0, 0.0, -3.0];
    let reach = 6.0;
    cut::drag(&mut m, &zone, slip, reach, None);
    for ((p, q), n) in x.positions.iter().zip(&m.positions).zip(&m.normals) {
        let d = p[0] - 50.0;
        let moved = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        if d >= 1.0 + reach {
            assert!(
                (moved[2] + 3.0).abs() <= 1e-12 && moved[0] == 0.0,
                "{p:?} moved {moved:?}"
            );
        } else if d <= -(1.0 + reach) {
            assert_eq!(moved, [0.0; 3], "{p:?} moved");
        } else {
            assert!(moved[2] <= 0.0 && moved[2] >= -3.0, "{p:?} moved {moved:?}");
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() <= 1e-12);
    }
    // The dragged body is still closed (the drag moves vertices only).
    closed_with_positive_volume(&m, "the dragged body");
}

#[test]
fn a_slit_tapers_the_slip_continuously_to_zero_at_the_zones_edge() {
    // Y: the square x = 50, y and z in [30, 70], coarsely sampled (spacing
    // 5.7 m); X: rows of points 5 cm apart along y, on Y's hanging wall
    // beyond the drag and inside it, and on its footwall. A slit moves each
    // point by the slip times a taper of where its foot on Y is: points whose
    // feet are beyond Y's edge stay, those far inside move by the whole slip
    // (on the hanging wall), and nowhere does the motion jump between
    // neighbours (it did when the taper followed the nearest sample, which
    // folded thin parts).
    let y = plane([
        [50.0, 30.0, 30.0],
        [50.0, 30.0, 70.0],
        [50.0, 70.0, 30.0],
        [50.0, 70.0, 70.0],
    ]);
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = zone(&proj, 1.0);
    let (slip, reach, len) = ([0.0, 0.0, -3.0], 6.0, 12.0);
    let mut positions = Vec::new();
    for x in [75.0, 53.0, 50.5, 38.0] {
        for k in 0..=1200 {
            positions.push([x, 20.0 + 0.05 * k as f64, 47.0]);
        }
    }
    let x = TriMesh {
        normals: vec![[1.0, 0.0, 0.0]; positions.len()],
        positions,
        triangles: Vec::new(),
    };
    let mut m = x.clone();
    cut::drag(&mut m, &zone, slip, reach, Some(len));
    let moved: Vec<f64> = x
        .positions
        .iter()
        .zip(&m.positions)
        .map(|(p, q)| {
            assert!(
                q[0] == p[0] && q[1] == p[1],
                "{p:?} moved off the slip's line"
            );
            q[2] - p[2]
        })
        .collect();
    // The steepest the motion may change along y: the smoothstep's largest
    // slope (15/8) over the taper length, times the slip.
    let steepest = 1.875 / len * 3.0;
    for (k, (p, dz)) in x.positions.iter().zip(&moved).enumerate() {
        let (fy, d) = (p[1], p[0] - 50.0);
        if fy <= 30.0 || fy >= 70.0 || d < -(1.0 + reach) {
            assert_eq!(
                *dz, 0.0,
                "{p:?}: its foot is beyond Y's edge or it is on the footwall"
            );
        } else if d > 1.0 + reach && (30.0 + len..=70.0 - len).contains(&fy) {
            assert!(
                (dz + 3.0).abs() <= 1e-12,
                "{p:?} moved {dz}, not the whole slip"
            );
        }
        assert!(*dz <= 0.0 && *dz >= -3.0, "{p:?} moved {dz}");
        if k % 1201 != 0 {
            let jump = (dz - moved[k - 1]).abs();
            assert!(
                jump <= steepest * 0.05 + 1e-9,
                "{p:?}: the motion jumps by {jump} from its neighbour 5 cm away"
            );
        }
    }
}

#[test]
fn slip_is_projected_onto_the_zone() {
    let s = Zone::project_slip([1.0, 2.0, -3.0], [1.0, 0.0, 0.0]);
    assert_eq!(s, [0.0, 2.0, -3.0]);
}

#[test]
fn a_mesh_that_is_not_closed_cannot_be_capped() {
    let y = wall();
    let grid = y.grid(8, 8, true);
    let proj = Projector::new(&y, &grid);
    let zone = zone(&proj, 1.0);
    // A closed body without one triangle that the upper face crosses: the
    // cut has open ends.
    let mut x = dipping_body(2.0);
    let k = x
        .triangles
        .iter()
        .position(|t| {
            let xs = t.map(|v| x.positions[v as usize][0]);
            xs.iter().any(|&c| c < 51.0) && xs.iter().any(|&c| c > 51.0)
        })
        .unwrap();
    x.triangles.remove(k);
    let e = cut::sides(&x, &x, &zone, true).err();
    assert!(
        matches!(
            e,
            Some(cut::CutError(
                faultline::geometry::triangulate::CapError::Open(_)
            ))
        ),
        "{e:?}"
    );
}
