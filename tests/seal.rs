//! A junction stays sealed where a later small cut drags both of its sides
//! (issue 12): the face an abut ends on, bent by the drag, is meshed finely
//! enough that the abutting part's border still lies on it, within the
//! model's tolerance. Measured here by brute force on the final meshes
//! (point to triangle, every triangle), not with the crate's box trees or
//! its seal records.

mod common;

use common::measure::closest_on_triangle as closest;
use faultline::construct::{construct, ConstructOptions};
use faultline::diag::codes;
use faultline::geometry::mesh::TriMesh;

/// `x` (the plane y = 50, coarse: 25 m samples) is older; `z` (the plane
/// x = 50, drawn past `x`, fine: 2.5 m samples, so its border on `x`
/// samples the drag) abuts it; `y` (the plane z = y, 2 m thick)
/// cuts both, small, its slip down its dip with 0.7 m across `x`. The drag
/// rises over 2 (1 + 4) m across `y`, far less than one of `x`'s triangles,
/// and it crosses the `z`-`x` junction (the vertical line x = 50, y = 50)
/// at z = 50.
const MODEL: &str = r#"
model { bounds (0, 0, 0) to (100, 100, 100); resolution 4 x 4; tolerance 0.001; }

fault x {
    degree 1 x 1;
    thickness 1;
    control {
        (0, 50, 100) (100, 50, 100);
        (0, 50, 0) (100, 50, 0);
    }
}

fault z {
    degree 1 x 1;
    thickness 1;
    resolution 40 x 40;
    control {
        (50, -10, 100) (50, 60, 100);
        (50, -10, 0) (50, 60, 0);
    }
}

fault y {
    degree 1 x 1;
    thickness 2;
    slip (0, 0.7071, 0.7071);
    control {
        (0, 0, 0) (100, 0, 0);
        (0, 100, 100) (100, 100, 100);
    }
}

z abuts x;
y cuts x small;
y cuts z small;
"#;

/// The distance from `p` to the nearest triangle of any of `meshes`.
fn distance(p: [f64; 3], meshes: &[&TriMesh]) -> f64 {
    let mut best = f64::INFINITY;
    for m in meshes {
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| m.positions[v as usize]);
            let q = closest(p, a, b, c);
            let d = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
            best = best.min(d);
        }
    }
    best
}

#[test]
fn a_small_cuts_drag_across_the_face_an_abut_ends_on_leaves_it_sealed() {
    let (checked, diags) = faultline::check(MODEL);
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let built = construct(&checked, &ConstructOptions::default()).expect("builds");
    let net = &built.network;
    let model = checked.model();
    let id = |name: &str| {
        model
            .faults
            .iter()
            .position(|f| f.name == name)
            .unwrap_or_else(|| panic!("no fault {name}"))
    };
    let of = |name: &str| -> Vec<&TriMesh> {
        net.parts
            .iter()
            .filter(|p| p.fault.index() == id(name))
            .map(|p| &p.mesh)
            .collect()
    };
    let (x, z) = (of("x"), of("z"));
    assert!(x.len() >= 2 && z.len() >= 2, "y cuts both");
    // `z`'s face on `x`: its vertices near `x` (y = 49.5 before the drag)
    // facing it (normals along y; `z`'s sides face along x).
    let border: Vec<[f64; 3]> = z
        .iter()
        .flat_map(|m| m.positions.iter().zip(&m.normals))
        .filter(|(_, n)| n[1].abs() > 0.9)
        .map(|(&p, _)| p)
        .filter(|&p| p[1] > 45.0 && distance(p, &x) < 1.0)
        // Clear of `y`'s zone (2 m thick about z = y), which the cuts took
        // out of both: its faces' corners with `x` are the cuts' caps.
        .filter(|&p| ((p[2] - p[1]) / 2f64.sqrt()).abs() > 1.2)
        .collect();
    assert!(border.len() >= 4, "z ends on x: {border:?}");
    // The drag moved part of that border across `x` (toward +y) by a real
    // share of the slip's 0.7 m: the case exercises the bend.
    let bent = border
        .iter()
        .filter(|p| p[1] > 49.5 + 0.05 && p[1] < 49.5 + 0.65)
        .count();
    assert!(bent >= 2, "the drag bends x where z ends on it: {border:?}");
    // Sealed: every border point lies on `x`'s mesh as built, within the
    // tolerance (a coarse `x` dragged as meshed sags by centimetres here).
    let tolerance = model.frame.tolerance;
    let worst = border
        .iter()
        .map(|&p| (distance(p, &x), p))
        .fold((0.0, [0.0; 3]), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        worst.0 <= tolerance,
        "z's border is {} m off x's mesh at {:?}",
        worst.0,
        worst.1
    );
    // And the construction's own check agrees: no overlap, no opening.
    let junction: Vec<_> = built
        .warnings
        .iter()
        .filter(|d| d.code == codes::PARTS_OVERLAP || d.code == codes::JUNCTION_OPEN)
        .collect();
    assert!(junction.is_empty(), "{junction:#?}");
}
