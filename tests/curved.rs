//! A `large` cut along a curved cutting fault (docs/language.md, "What
//! moves"), against closed forms: a vertical planar fault `x`, radial to an
//! exact circular cylinder `y` (a rational quadratic control net, as in
//! tests/nurbs.rs), cut `large` with the slip around the cylinder's axis.
//! A rigid move would take the hanging-wall part off the cylinder by the
//! sagitta (|slip|^2 / 2R, 9 cm here) and the cut would then add a sliver of
//! `y`'s zone to it; carried along `y`, the part turns about the axis: its
//! cut face lies on `y`'s face, it stays radial, closed and of the same
//! volume, and the footwall part does not move.

mod common;
use common::{built, part_named as part};

use faultline::construct::network::Part;
use faultline::construct::Built;

/// The cylinder's axis (vertical, through (C, C)), its radius, `y`'s half
/// thickness and the model tolerance.
const C: f64 = -20.0;
const R: f64 = 90.0;
const HALF: f64 = 1.0;
const TOLERANCE: f64 = 0.001;

/// `y` cuts `x` large with the slip `s` m along the arc at the diagonal
/// (horizontal, around the axis).
fn model(s: f64) -> String {
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let t = s * w;
    // x: the vertical plane through the axis along the diagonal, from 60 to
    // 110 m off the axis, z 30..70 (all inside the bounds).
    let (a, b) = (C + 60.0 * w, C + 110.0 * w);
    format!(
        "model {{ bounds (0, 0, 0) to (100, 100, 100); resolution 20 x 20; tolerance {TOLERANCE}; }}
fault x {{
    degree 1 x 1;
    thickness 2;
    control {{
        ({a}, {a}, 30) ({a}, {a}, 70);
        ({b}, {b}, 30) ({b}, {b}, 70);
    }}
}}
fault y {{
    degree 2 x 1;
    thickness {thick};
    slip ({mt}, {t}, 0);
    control {{
        ({e}, {C}, -20) ({e}, {C}, 120);
        ({e}, {e}, -20) w {w} ({e}, {e}, 120) w {w};
        ({C}, {e}, -20) ({C}, {e}, 120);
    }}
}}
y cuts x large;
",
        thick = 2.0 * HALF,
        mt = -t,
        e = C + R,
    )
}

/// Distance from the cylinder's axis.
fn radius(p: [f64; 3]) -> f64 {
    (p[0] - C).hypot(p[1] - C)
}

/// Angle around the axis, from the x direction.
fn angle(p: [f64; 3]) -> f64 {
    (p[1] - C).atan2(p[0] - C)
}

/// The (slipped, unslipped) builds.
fn builds() -> (Built, Built) {
    (built(&model(4.0)), built(&model(0.0)))
}

/// The face of `y` the hanging-wall part ends on: +1 outside the cylinder,
/// -1 inside (from the unslipped part, which lies wholly on one side).
fn hw_side(still: &Part) -> f64 {
    let r: f64 = still.mesh.positions.iter().map(|&p| radius(p)).sum::<f64>()
        / still.mesh.positions.len() as f64;
    (r - R).signum()
}

#[test]
fn moved_part_ends_on_the_cylinder_face() {
    let (moved, still) = builds();
    let hw = part(&moved, "x[y:hw]");
    let side = hw_side(part(&still, "x[y:hw]"));
    let face = R + side * HALF;
    let mut on_face = 0;
    for &p in &hw.mesh.positions {
        let d = side * (radius(p) - face);
        // Nothing of the part inside y's zone ...
        assert!(d >= -TOLERANCE, "{p:?} is {d} m inside y's zone");
        // ... and its cut face on y's face (measured to the exact cylinder).
        if d < 0.5 {
            assert!(d <= TOLERANCE, "{p:?} is {d} m off y's face");
            on_face += 1;
        }
    }
    assert!(on_face >= 4, "the cut face has {on_face} vertices");
}

#[test]
fn moved_part_turns_about_the_axis_and_keeps_its_volume() {
    let (moved, still) = builds();
    let (hw, hw0) = (part(&moved, "x[y:hw]"), part(&still, "x[y:hw]"));
    assert!(
        hw.mesh.topology_welded().is_closed_manifold(),
        "x[y:hw] is not closed"
    );
    let (area0, v0) = hw0.mesh.area_and_volume();
    let v = hw.mesh.volume();
    // A rigid move and cut would add |slip|^2 / 2R over the cut face (7 m³).
    assert!(
        (v - v0).abs() <= TOLERANCE * area0,
        "volume {v} m³, {v0} m³ unslipped (share allowed {})",
        TOLERANCE * area0
    );
    // The part stays radial: turned by the slip's angle around the axis,
    // every vertex within x's half thickness of the turned mid-plane.
    // (The slip, 4 m along the arc, turns the feet on y's mid-surface by
    // atan(4 / R): moved along the tangent, then brought back onto y.)
    let mid = std::f64::consts::FRAC_PI_4 + 4.0_f64.atan2(R);
    let normal = [-mid.sin(), mid.cos()];
    for &p in &hw.mesh.positions {
        let off = (p[0] - C) * normal[0] + (p[1] - C) * normal[1];
        assert!(
            off.abs() <= 1.0 + TOLERANCE,
            "{p:?} is {off} m off x's turned mid-plane"
        );
    }
    // The cut face moved along y by the slip: the arc length of the turn.
    let mean = |q: &Part| {
        q.mesh.positions.iter().map(|&p| angle(p)).sum::<f64>() / q.mesh.positions.len() as f64
    };
    let arc = (mean(hw) - mean(hw0)) * R;
    assert!((arc.abs() - 4.0).abs() < 0.01, "moved {arc} m along y");
}

#[test]
fn footwall_part_is_untouched() {
    let (moved, still) = builds();
    let (fw, fw0) = (part(&moved, "x[y:fw]"), part(&still, "x[y:fw]"));
    assert_eq!(fw.mesh.positions.len(), fw0.mesh.positions.len());
    for (a, b) in fw.mesh.positions.iter().zip(&fw0.mesh.positions) {
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        assert!(d <= 1e-9, "footwall vertex {a:?} moved {d} m");
    }
    assert!(fw.mesh.topology_welded().is_closed_manifold());
}
