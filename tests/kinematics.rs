//! Block kinematics and sealed junctions, on planar faults against closed
//! forms (plane equations written here, not the build's own measures): one
//! displacement per cutting fault, W0703 relative to the slip, W0705 for two
//! slips of one fault, a junction that moves with the block and stays sealed
//! (also where the younger fault does not cut one of the two), the slip's
//! taper to zero at a tip line (a move that folds nothing and keeps the
//! volume), an abut against a fault as its earlier cuts displaced it, and a
//! slit cut out of the fault it ends in.

mod common;
use common::{built, part_named as part};

use faultline::construct::network::Part;
use faultline::construct::Built;

fn codes(b: &Built) -> Vec<&'static str> {
    b.warnings.iter().map(|d| d.code).collect()
}

/// The range of one coordinate over a part's vertices.
fn range(p: &Part, axis: usize) -> (f64, f64) {
    p.mesh
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q[axis]), hi.max(q[axis]))
        })
}

const MODEL: &str = "model { bounds (0, 0, 0) to (100, 100, 100); resolution 20 x 20; }\n";

/// A horizontal zone at `z`, 2 thick, over x in `x0..x1`.
fn flat(name: &str, z: f64, x0: f64, x1: f64) -> String {
    format!(
        "fault {name} {{ degree 1 x 1; thickness 2; control {{ ({x0}, -20, {z}) ({x0}, 120, {z}); ({x1}, -20, {z}) ({x1}, 120, {z}); }} }}\n"
    )
}

/// A vertical north-south zone at `x` (normal east: its hanging wall is
/// east), 2 thick, from z = `z0` up.
fn north_south(name: &str, x: f64, z0: f64, slip: &str) -> String {
    format!(
        "fault {name} {{ degree 1 x 1; thickness 2; {slip} control {{ ({x}, -20, {z0}) ({x}, 120, {z0}); ({x}, -20, 120) ({x}, 120, 120); }} }}\n"
    )
}

/// A vertical east-west zone at `y` (normal north), 2 thick.
fn east_west(name: &str, y: f64, slip: &str) -> String {
    format!(
        "fault {name} {{ degree 1 x 1; thickness 2; {slip} control {{ (-20, {y}, -20) (-20, {y}, 120); (120, {y}, -20) (120, {y}, 120); }} }}\n"
    )
}

#[test]
fn every_cut_of_one_fault_applies_the_same_block_displacement() {
    // `y` is a vertical wall bent in plan at x = 50 (two panels of equal
    // area, normals (-1, 7, 0)/sqrt 50 and (1, 7, 0)/sqrt 50): its
    // area-weighted mean normal is (0, 1, 0), in which the slip (5, 0, -8)
    // lies. `a` meets only the west panel, `b` only the east one; both move
    // by the slip itself, not each by its projection on its own panel.
    let src = format!(
        "{MODEL}{}{}fault y {{ degree 1 x 1; thickness 2; slip (5, 0, -8); control {{ (-20, 40, -20) (-20, 40, 120); (50, 50, -20) (50, 50, 120); (120, 40, -20) (120, 40, 120); }} }}\ny cuts a large;\ny cuts b large;\n",
        flat("a", 60.0, -20.0, 40.0),
        flat("b", 30.0, 60.0, 120.0),
    );
    let b = built(&src);
    for r in &b.network.relations {
        let m = r.measured().expect("a cut is measured");
        let s = m.projected_slip;
        assert!(
            (s[0] - 5.0).abs() < 1e-9 && s[1].abs() < 1e-9 && (s[2] + 8.0).abs() < 1e-9,
            "{}: {s:?}",
            b.network.fault_name(r.older)
        );
    }
    assert!(!codes(&b).contains(&"W0703"), "{:#?}", b.warnings);
}

#[test]
fn slip_off_the_fault_is_judged_relative_to_the_slip() {
    // `w` is the plane x = 50 (normal east). 0.013 m of a 10 m slip normal
    // to it is picking noise (0.13 %): no warning; 0.5 m (5 %) is a slip
    // drawn off the fault.
    for (slip, warns) in [("(0.013, 0, -10)", false), ("(0.5, 0, -10)", true)] {
        let src = format!(
            "{MODEL}{}{}w cuts x;\n",
            flat("x", 50.0, -20.0, 120.0),
            north_south("w", 50.0, -20.0, &format!("slip {slip};"))
        );
        let b = built(&src);
        assert_eq!(
            codes(&b).contains(&"W0703"),
            warns,
            "{slip}: {:#?}",
            b.warnings
        );
        // The applied slip is the projection either way.
        let m = b.network.relations[0].measured().unwrap();
        assert!(m.projected_slip[0].abs() < 1e-9, "{:?}", m.projected_slip);
    }
}

#[test]
fn two_slips_of_one_cutting_fault_are_reported() {
    let src = format!(
        "{MODEL}{}{}{}y cuts a large slip (0, 0, -5);\ny cuts b large slip (0, 0, -8);\n",
        flat("a", 70.0, -20.0, 120.0),
        flat("b", 30.0, -20.0, 120.0),
        east_west("y", 50.0, "")
    );
    let b = built(&src);
    let d = b
        .warnings
        .iter()
        .find(|d| d.code == "W0705")
        .unwrap_or_else(|| panic!("no W0705: {:#?}", b.warnings));
    assert!(
        d.message.contains("`y cuts a`") && d.message.contains("`y cuts b`"),
        "{}",
        d.message
    );
}

/// `x` (z = 50) cut by `z` (x = 40, hanging wall east, 10 m down), both cut
/// by `y` (y = 50, hanging wall north, moved (6, 0, -8)) or only `x` (`y`
/// still younger than `z`).
fn junction_model(y_cuts_z: bool) -> String {
    format!(
        "{MODEL}{}{}{}z cuts x large;\ny cuts x large;\n{}",
        flat("x", 50.0, -20.0, 120.0),
        north_south("z", 40.0, -20.0, "slip (0, 0, -10);"),
        east_west("y", 50.0, "slip (6, 0, -8);"),
        if y_cuts_z {
            "y cuts z large;\n"
        } else {
            "y after z;\n"
        }
    )
}

#[test]
fn a_junction_in_the_hanging_wall_moves_with_the_block_and_stays_sealed() {
    let b = built(&junction_model(true));
    let tol = b.network.info.tolerance;
    // North of `y` everything moved by (6, 0, -8): `z`'s zone spans
    // x = 45..47, and `x`'s parts end on its faces there.
    let z = part(&b, "z[y:hw]");
    let (lo, hi) = range(z, 0);
    assert!(
        (lo - 45.0).abs() < 1e-6 && (hi - 47.0).abs() < 1e-6,
        "{lo} {hi}"
    );
    let west = part(&b, "x[z:fw,y:hw]");
    let east = part(&b, "x[z:hw,y:hw]");
    assert!(
        (range(west, 0).1 - 45.0).abs() <= tol,
        "{:?}",
        range(west, 0)
    );
    assert!(
        (range(east, 0).0 - 47.0).abs() <= tol,
        "{:?}",
        range(east, 0)
    );
    // Their faces on z: the vertices at the junction lie on the moved
    // face planes x = 45 and x = 47, at the moved heights.
    let on = |p: &Part, x: f64| {
        p.mesh
            .positions
            .iter()
            .filter(|q| (q[0] - x).abs() <= tol)
            .count()
    };
    assert!(on(west, 45.0) >= 4 && on(east, 47.0) >= 4);
    assert!(
        (range(west, 2).0 - 41.0).abs() < 1e-6,
        "{:?}",
        range(west, 2)
    );
    assert!(
        (range(east, 2).1 - 33.0).abs() < 1e-6,
        "{:?}",
        range(east, 2)
    );
    // South of `y` nothing moved but `z`'s own cut.
    assert!((range(part(&b, "x[z:fw,y:fw]"), 0).1 - 39.0).abs() <= tol);
    // The build's seal of `z cuts x` agrees, and nothing warns of it.
    let seal =
        b.network.relations.iter().find(|r| {
            b.network.fault_name(r.younger) == "z" && b.network.fault_name(r.older) == "x"
        });
    let seal = seal
        .and_then(|r| r.seal.clone())
        .expect("z cuts x is sealed");
    assert!(seal.gap <= tol, "{seal:?}");
    assert!(seal.points > 0);
    assert!(!codes(&b).contains(&"W0706"), "{:#?}", b.warnings);
}

#[test]
fn a_junction_of_a_fault_the_younger_does_not_cut_moves_with_its_block() {
    // `z` (z = 90, over x = 20..80) is older than `x` (x = 40, vertical),
    // which abuts it from below; `y` (z = 70, hanging wall up) cuts `x` only
    // and slides its block 6 m east. `z` lies wholly in `y`'s hanging wall
    // and does not cross `y`: `y`'s field moves it with the block, so `x`'s
    // upper part (x = 45..47) still ends on `z`'s lower face z = 89, now at
    // x = 26..86.
    let src = format!(
        "{MODEL}{}{}fault y {{ degree 1 x 1; thickness 2; slip (6, 0, 0); control {{ (-20, -20, 70) (-20, 120, 70); (120, -20, 70) (120, 120, 70); }} }}\nx abuts z;\ny cuts x large;\n",
        flat("z", 90.0, 20.0, 80.0),
        north_south("x", 40.0, -20.0, ""),
    );
    let b = built(&src);
    let tol = b.network.info.tolerance;
    let z = part(&b, "z");
    let (lo, hi) = range(z, 0);
    assert!(
        (lo - 26.0).abs() < 1e-6 && (hi - 86.0).abs() < 1e-6,
        "z at x = {lo}..{hi}"
    );
    let up = part(&b, "x[y:hw]");
    let (lo, hi) = range(up, 0);
    assert!(
        (lo - 45.0).abs() < 1e-6 && (hi - 47.0).abs() < 1e-6,
        "x at {lo}..{hi}"
    );
    // Its top is z's lower face: every vertex there is on the plane z = 89
    // and inside z's moved outline.
    let top: Vec<&[f64; 3]> = up.mesh.positions.iter().filter(|q| q[2] > 88.5).collect();
    assert!(top.len() >= 4);
    for q in top {
        assert!(
            (q[2] - 89.0).abs() <= tol && q[0] > 26.0 && q[0] < 86.0,
            "{q:?}"
        );
    }
    let seal = b
        .network
        .relations
        .iter()
        .find(|r| b.network.fault_name(r.younger) == "x" && b.network.fault_name(r.older) == "z")
        .and_then(|r| r.seal.clone())
        .expect("x abuts z is sealed");
    assert!(seal.gap <= tol, "{seal:?}");
    assert!(!codes(&b).contains(&"W0706"), "{:#?}", b.warnings);
}

/// `y` (y = 50, hanging wall north, 4 m down) ends inside the bounds at
/// x = 60 and cuts `a` (z = 80, x < 20: all of it past the taper); `z` (z = 30,
/// north of y = 60) is older than `y` and not cut by it.
fn tapered_model() -> String {
    format!(
        "{MODEL}{}fault z {{ degree 1 x 1; thickness 2; control {{ (-20, 60, 30) (-20, 120, 30); (120, 60, 30) (120, 120, 30); }} }}\nfault y {{ degree 1 x 1; thickness 2; slip (0, 0, -4); control {{ (-20, 50, -20) (-20, 50, 120); (60, 50, -20) (60, 50, 120); }} }}\ny cuts a large;\ny after z;\n",
        flat("a", 80.0, -20.0, 20.0),
    )
}

/// The closed form of the taper: `y`'s slip share at x, a quintic
/// smoothstep over the band inside its tip line x = 60: a quarter of `y`'s
/// size (140 m, its height), more than 2 x max(2 t, 2 |slip|) = 16 m.
const BAND: f64 = 35.0;

fn tau(x: f64) -> f64 {
    let e = ((60.0 - x) / BAND).clamp(0.0, 1.0);
    e * e * e * (e * (e * 6.0 - 15.0) + 10.0)
}

#[test]
fn the_slip_tapers_to_zero_at_the_younger_faults_tip_line() {
    // `z` moves by the whole slip (z = 25..27) west of x = 25, not at all
    // from y's tip line x = 60 east, and by slip * tau(x) in between: every
    // vertex of its upper face is on z = 31 - 4 tau(x).
    let b = built(&tapered_model());
    let z = part(&b, "z");
    let mut upper = 0;
    // (The bounds' clip adds vertices on the box's faces between moved
    // ones: those are left out.)
    let clipped = |q: &[f64; 3]| q[1] > 100.0 - 1e-6 || q[0] < 1e-6 || q[0] > 100.0 - 1e-6;
    for q in z.mesh.positions.iter().filter(|q| !clipped(q)) {
        if q[0] <= 60.0 - BAND {
            assert!(
                q[2] >= 25.0 - 1e-9 && q[2] <= 27.0 + 1e-9,
                "interior point not moved by the slip: {q:?}"
            );
        } else if q[0] >= 60.0 {
            assert!(
                q[2] >= 29.0 - 1e-9 && q[2] <= 31.0 + 1e-9,
                "point past the tip moved: {q:?}"
            );
        }
        if q[1] > 60.0 + 1e-6 && q[2] > 30.0 - 4.0 * tau(q[0]) {
            upper += 1;
            let want = 31.0 - 4.0 * tau(q[0]);
            assert!((q[2] - want).abs() < 1e-6, "{q:?}: want z = {want}");
        }
    }
    assert!(upper >= 20, "{upper} upper vertices");
    // The part `y` cuts moved by the whole slip: `a` is all within y's interior.
    let moved = part(&b, "a[y:hw]");
    let (lo, hi) = range(moved, 2);
    assert!(
        (lo - 75.0).abs() < 1e-6 && (hi - 77.0).abs() < 1e-6,
        "{lo} {hi}"
    );
}

#[test]
fn a_tapered_move_folds_nothing_and_keeps_the_volume() {
    // The field moves `z` down by slip * tau(x): a shear along y's plane
    // (the slip is vertical, the taper varies along x), volume-preserving:
    // z stays one closed part of its volume 100 x 40 x 2.
    let b = built(&tapered_model());
    let z = part(&b, "z");
    assert!(
        z.mesh.topology_welded().is_closed_manifold(),
        "z is not closed"
    );
    let v = z.mesh.volume();
    assert!((v - 8000.0).abs() < 1e-6 * 8000.0, "volume {v}");
    // Nothing folded: every triangle of the upper and lower faces (inside
    // the rims) still faces out, within 60 degrees of up or down.
    let mut faces = 0;
    for t in 0..z.mesh.triangles.len() as u32 {
        let c = z.mesh.corners(t);
        if !c.iter().all(|q| {
            q[1] > 60.0 + 1e-6 && q[1] < 100.0 - 1e-6 && q[0] > 1e-6 && q[0] < 100.0 - 1e-6
        }) {
            continue;
        }
        faces += 1;
        let e1 = [c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]];
        let e2 = [c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let m = [0, 1, 2].map(|k| (c[0][k] + c[1][k] + c[2][k]) / 3.0);
        let up = m[2] > 30.0 - 4.0 * tau(m[0]);
        let nz = if up { n[2] } else { -n[2] };
        assert!(nz > 0.5 * len, "a folded triangle at {c:?}");
    }
    assert!(faces >= 20, "{faces} face triangles");
}

#[test]
fn an_abut_trims_against_the_older_fault_as_displaced() {
    // `x` (z = 50) is cut by `w` (x = 40), its east part moved 10 m down
    // (z = 39..41); `y` (x = 70, from z = 20 up) is built after `w` and
    // abuts `x` east of `w`: it ends on `x`'s displaced upper face z = 41,
    // not on z = 51 where `x` was drawn.
    let src = format!(
        "{MODEL}{}{}{}w cuts x large;\ny abuts x;\n",
        flat("x", 50.0, -20.0, 120.0),
        north_south("w", 40.0, -20.0, "slip (0, 0, -10);"),
        north_south("y", 70.0, 20.0, ""),
    );
    let b = built(&src);
    let y = part(&b, "y");
    let (lo, hi) = range(y, 2);
    assert!((lo - 41.0).abs() <= 1e-6, "y ends at z = {lo}");
    assert!((hi - 100.0).abs() <= 1e-6, "{hi}");
    let end = y
        .mesh
        .positions
        .iter()
        .filter(|q| (q[2] - 41.0).abs() <= 1e-6);
    assert!(end.count() >= 4);
    let seal = b
        .network
        .relations
        .iter()
        .find(|r| b.network.fault_name(r.younger) == "y");
    let seal = seal
        .and_then(|r| r.seal.clone())
        .expect("y abuts x is sealed");
    assert!(seal.gap <= b.network.info.tolerance, "{seal:?}");
}

#[test]
fn a_slit_is_cut_out_of_the_older_fault_where_the_younger_exists() {
    // `w` (x = 50, 2 thick) ends at y = 60 inside `x` (z = 50, 2 thick):
    // `x` keeps one closed part with a notch x = 49..51, z = 49..51,
    // y = 0..60 (from the bounds to `w`'s edge): 2 * 2 * 60 = 240 removed.
    for slip in ["", "slip (0, 0, -1);"] {
        let src = format!(
            "{MODEL}{}fault w {{ degree 1 x 1; thickness 2; {slip} control {{ (50, -20, -20) (50, 60, -20); (50, -20, 120) (50, 60, 120); }} }}\nw cuts x;\n",
            flat("x", 50.0, -20.0, 120.0),
        );
        let b = built(&src);
        assert!(codes(&b).contains(&"W0710"), "{:#?}", b.warnings);
        let x = part(&b, "x");
        // Closed once welded by position (the cut's seams are bit-identical
        // copies, as the body's rims are).
        assert!(
            x.mesh.topology_welded().is_closed_manifold(),
            "{slip}: not closed"
        );
        if slip.is_empty() {
            let removed = 100.0 * 100.0 * 2.0 - x.mesh.volume();
            assert!((removed - 240.0).abs() < 1e-6, "removed {removed}");
        }
        // No triangle of `x` lies inside the notch: its centroids are all
        // outside the box x = 49..51, y < 60, z = 49..51 (up to the drag).
        for t in 0..x.mesh.triangles.len() as u32 {
            let c = x.mesh.corners(t);
            let m = [0, 1, 2].map(|k| (c[0][k] + c[1][k] + c[2][k]) / 3.0);
            let inside = (m[0] - 50.0).abs() < 1.0 - 1e-6 && m[1] < 60.0 - 1e-6 && m[1] > 1e-6;
            assert!(
                !inside || (m[2] - 50.0).abs() > 1.5,
                "{slip}: a triangle at {m:?}"
            );
        }
    }
}

#[test]
fn an_abut_against_a_fault_dragged_unevenly_along_the_trace_stays_sealed() {
    // `z` (z = 30, y > 60) is moved by `y`'s field by slip * tau(x): 4 m down
    // west of x = 25, not at all east of x = 60 (its upper face is
    // z = 31 - 4 tau(x)). `v` (y = 80, vertical, younger than `y`) abuts `z`
    // from above along x = 0..100, across the whole taper: its end follows
    // z's displaced upper face vertex by vertex, not one shift taken at the
    // middle of the trace.
    let src = format!(
        "{}fault v {{ degree 1 x 1; thickness 2; control {{ (-20, 80, 10) (-20, 80, 120); (120, 80, 10) (120, 80, 120); }} }}\nv abuts z;\nv after y;\n",
        tapered_model()
    );
    let b = built(&src);
    let v = part(&b, "v");
    let inside = |q: &[f64; 3]| q[0] > 1e-6 && q[0] < 100.0 - 1e-6;
    let face = |q: &[f64; 3]| 31.0 - 4.0 * tau(q[0]);
    // Nothing of `v` passes into `z`.
    for q in v.mesh.positions.iter().filter(|q| inside(q)) {
        assert!(q[2] >= face(q) - 1e-6, "{q:?} is below z's displaced face");
    }
    // The end cap (the triangles facing down) lies on that face.
    let (mut ends, mut tapered) = (0, 0);
    for t in 0..v.mesh.triangles.len() as u32 {
        let c = v.mesh.corners(t);
        let e1 = [0, 1, 2].map(|k| c[1][k] - c[0][k]);
        let e2 = [0, 1, 2].map(|k| c[2][k] - c[0][k]);
        let nz = e1[0] * e2[1] - e1[1] * e2[0];
        let len = e1.iter().map(|a| a * a).sum::<f64>().sqrt()
            * e2.iter().map(|a| a * a).sum::<f64>().sqrt();
        if nz > -0.5 * len || !c.iter().all(inside) {
            continue;
        }
        for q in &c {
            let want = face(q);
            assert!(
                (q[2] - want).abs() < 1e-6,
                "{q:?}: the abut face is off z's displaced face z = {want} (triangle {c:?})"
            );
            ends += 1;
            if q[0] > 60.0 - BAND + 1.0 && q[0] < 59.0 {
                tapered += 1;
            }
        }
    }
    assert!(
        ends >= 20 && tapered >= 6,
        "{ends} end corners, {tapered} in the taper"
    );
    let (lo, _) = range(v, 2);
    assert!((lo - 27.0).abs() < 1e-6, "v ends at z = {lo}");
    let seal = b
        .network
        .relations
        .iter()
        .find(|r| b.network.fault_name(r.younger) == "v" && b.network.fault_name(r.older) == "z")
        .and_then(|r| r.seal.clone())
        .expect("v abuts z is sealed");
    // The build measures the seal against z's mesh, whose flat triangles
    // chord the curved displaced face: the gap is at most their sag,
    // h^2 / 8 * max |d^2 z / dx^2| = h^2 / 8 * 4 * 5.774 / BAND^2 (the
    // quintic smoothstep's largest second derivative is 10 / sqrt(3)), with
    // h the largest x-extent of z's triangles in the taper.
    let z = part(&b, "z");
    let h = (0..z.mesh.triangles.len() as u32)
        .map(|t| z.mesh.corners(t))
        .filter(|c| c.iter().any(|q| q[0] > 60.0 - BAND && q[0] < 60.0))
        .map(|c| {
            let xs = c.map(|q| q[0]);
            xs.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x))
                - xs.iter().fold(f64::INFINITY, |a, &x| a.min(x))
        })
        .fold(0.0, f64::max);
    let sag = h * h / 8.0 * 4.0 * (10.0 / 3f64.sqrt()) / (BAND * BAND);
    assert!(seal.gap <= sag + 1e-6, "{seal:?}, z's sag {sag}");
}
