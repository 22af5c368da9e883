//! The interaction stage on whole models: cuts and abuts become parts that
//! end on the younger fault's faces, displaced by the slip, checked against
//! closed forms (figure 4's faults are planes) and on every example.

mod common;
use common::built;

use faultline::construct::{network::Part, Built};
use faultline::geometry::cut::{self, Feet, Zone};
use faultline::geometry::foot::Projector;

fn example(name: &str) -> String {
    std::fs::read_to_string(common::example(name)).unwrap()
}

fn parts<'a>(b: &'a Built, fault: &str) -> Vec<&'a Part> {
    b.network
        .parts
        .iter()
        .filter(|p| b.network.fault_name(p.fault) == fault)
        .collect()
}

/// A plane through `p0` with unit normal `n`.
struct Plane {
    p0: [f64; 3],
    n: [f64; 3],
}

impl Plane {
    /// Through three points, normal oriented with non-negative z.
    fn through(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Plane {
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let mut n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let s = if n[2] < 0.0 { -1.0 } else { 1.0 };
        n = n.map(|c| c * s / l);
        Plane { p0: a, n }
    }

    fn distance(&self, p: [f64; 3]) -> f64 {
        (0..3).map(|k| (p[k] - self.p0[k]) * self.n[k]).sum()
    }

    fn moved(&self, by: [f64; 3]) -> Plane {
        Plane {
            p0: [self.p0[0] + by[0], self.p0[1] + by[1], self.p0[2] + by[2]],
            n: self.n,
        }
    }
}

/// figure4.fault's planes, from its control nets.
fn y_small() -> Plane {
    Plane::through(
        [143.7, -20.0, -20.0],
        [143.7, 220.0, -20.0],
        [56.3, -20.0, 220.0],
    )
}
fn y_large() -> Plane {
    Plane::through(
        [343.7, -20.0, -20.0],
        [343.7, 220.0, -20.0],
        [256.3, -20.0, 220.0],
    )
}
fn x_plane(x0: f64) -> Plane {
    Plane::through(
        [x0, -20.0, 10.7],
        [x0 + 100.0, -20.0, 10.7],
        [x0, 220.0, 149.3],
    )
}

fn measured(b: &Built, younger: &str) -> faultline::construct::network::Measurement {
    b.network
        .relations
        .iter()
        .find(|r| b.network.fault_name(r.younger) == younger)
        .and_then(|r| r.measured().cloned())
        .unwrap_or_else(|| panic!("no measurement for {younger}"))
}

#[test]
fn figure_4_splits_both_older_faults_into_named_sides() {
    let b = built(&example("figure4.fault"));
    let names: Vec<&str> = b.network.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "x_small[y_small:fw]",
            "x_small[y_small:hw]",
            "y_small",
            "x_large[y_large:fw]",
            "x_large[y_large:hw]",
            "y_large"
        ]
    );
    assert!(b.warnings.is_empty(), "{:#?}", b.warnings);
}

#[test]
fn cut_parts_end_on_the_younger_faults_faces_and_never_enter_its_zone() {
    // On-To-Surface and no overlap, against the exact planes: every vertex
    // of a cut part lies outside the younger zone (|d| >= t/2), and the
    // border reaches the face (some vertex at |d| = t/2).
    let b = built(&example("figure4.fault"));
    let tol = 1e-6;
    for (x, y) in [("x_small", y_small()), ("x_large", y_large())] {
        for part in parts(&b, x) {
            let d: Vec<f64> = part.mesh.positions.iter().map(|&p| y.distance(p)).collect();
            let hw = part.name.ends_with(":hw]");
            for &d in &d {
                if hw {
                    assert!(d >= 1.0 - tol, "{}: a vertex {d} from the plane", part.name);
                } else {
                    assert!(
                        d <= -1.0 + tol,
                        "{}: a vertex {d} from the plane",
                        part.name
                    );
                }
            }
            let on_face = d.iter().filter(|d| (d.abs() - 1.0).abs() <= tol).count();
            assert!(
                on_face >= 4,
                "{}: {on_face} border vertices on the face",
                part.name
            );
        }
    }
    // The build's own number (the same Projector placed the border); the
    // emitted borders are measured independently in tests/measure.rs.
    // (`x_large after y_small` is not a cut.)
    let cuts: Vec<_> = b
        .network
        .relations
        .iter()
        .filter_map(|r| r.measured())
        .collect();
    assert_eq!(cuts.len(), 2);
    for m in cuts {
        assert!(m.on_surface_deviation <= 1e-3, "{m:?}");
    }
}

#[test]
fn large_displacement_moves_the_hanging_wall_rigidly_by_the_projected_slip() {
    // Vector-Link: the hanging-wall part lies on the older plane moved by
    // the slip projected onto the younger plane; the footwall part on the
    // older plane itself; and the measured offset equals the expected one.
    let b = built(&example("figure4.fault"));
    let m = measured(&b, "y_large");
    assert_eq!(m.mode, faultline::model::CutMode::Large);
    let y = y_large();
    let s = [8.5546, 0.0, -23.4908];
    let sn: f64 = (0..3).map(|k| s[k] * y.n[k]).sum();
    let sp = [s[0] - sn * y.n[0], s[1] - sn * y.n[1], s[2] - sn * y.n[2]];
    for k in 0..3 {
        assert!(
            (m.projected_slip[k] - sp[k]).abs() <= 1e-9,
            "{:?} vs {sp:?}",
            m.projected_slip
        );
    }
    let x = x_plane(205.0);
    for part in parts(&b, "x_large") {
        let plane = if part.name.ends_with(":hw]") {
            x.moved(sp)
        } else {
            x.moved([0.0; 3])
        };
        for &p in &part.mesh.positions {
            // Sheets at ±t/2 = ±0.75, or the cap on the younger face in
            // between; never farther from the (moved) mid-plane.
            let d = plane.distance(p);
            assert!(
                d.abs() <= 0.75 + 1e-6,
                "{}: {p:?} is {d} off its plane",
                part.name
            );
        }
    }
    // Both computed by the build from its grids; tests/measure.rs measures
    // the offset on the emitted parts and compares it with both.
    let (offset, expected) = (m.offset.unwrap(), m.expected_offset.unwrap());
    assert!(
        (offset - expected).abs() <= 1e-3,
        "offset {offset}, expected {expected}"
    );
    assert!(
        expected > 20.0,
        "the slip is mostly across the trace: {expected}"
    );
}

#[test]
fn small_displacement_drags_the_older_fault_and_is_rigid_beyond_the_reach() {
    let b = built(&example("figure4.fault"));
    let m = measured(&b, "y_small");
    assert_eq!(m.mode, faultline::model::CutMode::Small);
    let y = y_small();
    let sp = m.projected_slip;
    let slip_len = (sp[0] * sp[0] + sp[1] * sp[1] + sp[2] * sp[2]).sqrt();
    let reach = (2.0f64 * 2.0).max(2.0 * 3.0);
    let x = x_plane(-20.0);
    // A vertex made on an edge (by the bounds clip) interpolates its ends: it
    // is rigid only if the whole edge is, a grid cell's diagonal (6.7 m)
    // beyond the reach.
    let rigid = 1.0 + reach + 7.0;
    for part in parts(&b, "x_small") {
        for &p in &part.mesh.positions {
            let d = y.distance(p);
            if d > rigid {
                let dd = x.moved(sp).distance(p);
                assert!(
                    dd.abs() <= 0.75 + 1e-6,
                    "{p:?} beyond the reach is {dd} off"
                );
            } else if d < -rigid {
                let dd = x.distance(p);
                assert!(dd.abs() <= 0.75 + 1e-6, "{p:?} on the footwall is {dd} off");
            } else {
                // Inside the drag: between the two planes.
                let (moved, fixed) = (x.moved(sp).distance(p), x.distance(p));
                assert!(
                    between_the_planes(fixed, moved, 0.75 + 1e-6),
                    "{p:?} outside the drag: {fixed} from the older plane, {moved} from it moved"
                );
            }
        }
    }
    // Both computed by the build from its grids; tests/measure.rs measures
    // the offset on the emitted parts and compares it with both.
    let (offset, expected) = (m.offset.unwrap(), m.expected_offset.unwrap());
    assert!(
        (offset - expected).abs() <= 1e-3,
        "offset {offset}, expected {expected}"
    );
    assert!(expected <= slip_len + 1e-9);
}

/// Whether a point `fixed` from a plane and `moved` from the same plane
/// displaced (along its normal by `fixed - moved`) lies in the slab between
/// the two, grown by `half` on both sides.
fn between_the_planes(fixed: f64, moved: f64, half: f64) -> bool {
    let shift = fixed - moved;
    fixed >= shift.min(0.0) - half && fixed <= shift.max(0.0) + half
}

#[test]
fn the_drag_envelope_check_is_two_sided() {
    // Planes 3 m apart, a body 1.5 m thick. 10 m below both: the old check
    // (`moved.min(fixed) <= half`) let it through.
    let (fixed, moved): (f64, f64) = (-10.0, -13.0);
    assert!(moved.min(fixed) <= 0.75, "the old check passes");
    assert!(!between_the_planes(fixed, moved, 0.75));
    assert!(!between_the_planes(13.8, 10.8, 0.75), "above both");
    assert!(between_the_planes(1.5, -1.5, 0.75), "between");
    assert!(
        between_the_planes(-0.7, -3.7, 0.75),
        "on the fixed plane's sheet"
    );
}

#[test]
fn with_zero_slip_the_parts_and_the_zone_share_conserve_the_older_volume() {
    let src = example("figure4.fault");
    let zero = src
        .replace("small slip (1.0265, 0, -2.8189)", "small slip (0, 0, 0)")
        .replace("large slip (8.5546, 0, -23.4908)", "large slip (0, 0, 0)");
    let uncut = src
        .replace("y_small cuts x_small small slip (1.0265, 0, -2.8189);", "")
        .replace("y_large cuts x_large large slip (8.5546, 0, -23.4908);", "");
    assert!(!uncut.contains("cuts"));
    assert_ne!(zero, src);
    let (b, whole) = (built(&zero), built(&uncut));
    let (checked, _) = faultline::check(&uncut);
    let model = checked.as_ref().unwrap().model();
    for (x, y) in [("x_small", "y_small"), ("x_large", "y_large")] {
        let v_parts: f64 = parts(&b, x).iter().map(|p| p.mesh.volume()).sum();
        let x_body = &parts(&whole, x)[0].mesh;
        let fault = model.faults.iter().find(|f| f.name == y).unwrap();
        let surface = faultline::construct::surface::surface(fault).unwrap();
        let grid = surface.grid(
            fault.resolution.0 as usize,
            fault.resolution.1 as usize,
            true,
        );
        let proj = Projector::new(&surface, &grid);
        let zone = Zone {
            proj: &proj,
            half: fault.thickness / 2.0,
            snap: 1e-4,
        };
        let v_zone = cut::inside(x_body, &zone, true, &Feet::default())
            .unwrap()
            .volume();
        let v_whole = x_body.volume();
        assert!(
            (v_parts + v_zone - v_whole).abs() <= 1e-6 * v_whole,
            "{x}: parts {v_parts} + zone {v_zone} != {v_whole}"
        );
    }
}

#[test]
fn every_cut_of_every_example_ends_on_its_face() {
    for path in common::fault_files("examples") {
        let b = built(&std::fs::read_to_string(&path).unwrap());
        for r in &b.network.relations {
            if let Some(m) = r.measured() {
                assert!(
                    m.on_surface_deviation <= b.network.info.tolerance,
                    "{}: {} cuts {}: deviation {}",
                    path.display(),
                    b.network.fault_name(r.younger),
                    b.network.fault_name(r.older),
                    m.on_surface_deviation
                );
            }
        }
    }
}

#[test]
fn an_abutting_fault_keeps_its_larger_side_and_ends_at_the_older_one() {
    // f2 abuts the vertical wall f1 at x = 50 from the west, reaching 10 m
    // past it: the 10 m beyond are dropped, the rest ends on f1's west face.
    let src = r#"
model "abut" { bounds (0, 0, 0) to (100, 100, 100); resolution 20 x 20; }
fault f1 { degree 1 x 1; thickness 2;
  control { (50, -10, -10) (50, 110, -10); (50, -10, 110) (50, 110, 110); } }
fault f2 { degree 1 x 1; thickness 1;
  control { (0, -10, 20) (0, 110, 20); (60, -10, 80) (60, 110, 80); } }
f2 abuts f1;
"#;
    let b = built(src);
    let f2 = parts(&b, "f2");
    assert_eq!(f2.len(), 1);
    assert_eq!(f2[0].name, "f2");
    let xs: Vec<f64> = f2[0].mesh.positions.iter().map(|p| p[0]).collect();
    let max = xs.iter().copied().fold(f64::MIN, f64::max);
    assert!(
        (max - 49.0).abs() <= 1e-9,
        "f2 ends at x = {max}, expected 49 (f1's west face)"
    );
    assert!(f2[0].mesh.topology_welded().is_closed_manifold());
}

#[test]
fn parts_moved_by_several_cuts_still_fill_the_bounds() {
    // The wall x (y = 50) reaches 200 m above the bounds; y1 and y2 (x = 30
    // and x = 70, hanging walls east) each move it 15 m down. East of y2 it
    // moves 30 m, more than either slip: it must still reach the top of the
    // bounds, so it is built past them by the sum of its cuts' slips.
    let src = r#"
model "two cuts" { bounds (0, 0, 0) to (100, 100, 100); resolution 24 x 40; }
fault x { degree 1 x 1; thickness 1;
  control { (-20, 50, -20) (120, 50, -20); (-20, 50, 300) (120, 50, 300); } }
fault y1 { degree 1 x 1; thickness 1;
  control { (30, -10, -10) (30, 110, -10); (30, -10, 110) (30, 110, 110); } }
fault y2 { degree 1 x 1; thickness 1;
  control { (70, -10, -10) (70, 110, -10); (70, -10, 110) (70, 110, 110); } }
y1 cuts x large slip (0, 0, -15);
y2 cuts x large slip (0, 0, -15);
"#;
    let b = built(src);
    let x = parts(&b, "x");
    let names: Vec<&str> = x.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["x[y1:fw,y2:fw]", "x[y1:hw,y2:fw]", "x[y1:hw,y2:hw]"]
    );
    for p in x {
        let top = p
            .mesh
            .positions
            .iter()
            .map(|q| q[2])
            .fold(f64::MIN, f64::max);
        assert!(
            (top - 100.0).abs() <= 1e-9,
            "{} reaches z = {top}, not the top of the bounds",
            p.name
        );
    }
}

/// Triangles whose turn disagrees with their vertices' normals: the surface
/// folded over there. Needles (width under 1e-6 of their length) are left
/// out: rounding, not the build, decides which way they face.
fn folded(m: &faultline::geometry::mesh::TriMesh) -> usize {
    use common::vec3::{cross, dist, dot, sub};
    m.triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let turn = cross(sub(b, a), sub(c, a));
            let twice_area = dot(turn, turn).sqrt();
            let longest = dist(a, b).max(dist(b, c)).max(dist(c, a));
            if twice_area <= 1e-6 * longest * longest {
                return false;
            }
            let n = t.iter().fold([0.0; 3], |s, &i| {
                let n = m.normals[i as usize];
                [s[0] + n[0], s[1] + n[1], s[2] + n[2]]
            });
            dot(turn, n) < 0.0
        })
        .count()
}

#[test]
fn networks_that_once_failed_build_closed_unfolded_parts() {
    // Cut out of generated 5,000-fault networks; each file's header says
    // what went wrong. An abut along the older fault's tangent continuation
    // (a vertex snapped to the face at its foot on the edge, far away), and
    // a slit whose taper stepped with the cutting fault's samples.
    for name in ["abut-near-edge", "slit-near-abut"] {
        let path = format!(
            "{}/tests/inputs/interact/{name}.fault",
            env!("CARGO_MANIFEST_DIR")
        );
        let b = built(&std::fs::read_to_string(path).unwrap());
        assert!(!b.network.parts.is_empty());
        for p in &b.network.parts {
            let t = p.mesh.topology_welded();
            assert!(
                t.is_closed_manifold(),
                "{name}: {} is not closed: {t:?}",
                p.name
            );
            assert!(p.mesh.volume() > 0.0, "{name}: {} has no volume", p.name);
            assert_eq!(folded(&p.mesh), 0, "{name}: {} folds over", p.name);
        }
    }
}
