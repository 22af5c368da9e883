//! Fault blocks (the region tree) and point queries (`faultline where`),
//! against closed forms on planar faults.

mod common;
use common::faultline;

use faultline::construct::{construct, Built, ConstructOptions};
use faultline::model::Side;

fn built(src: &str) -> Built {
    let (checked, diags) = faultline::check(src);
    let checked = checked.unwrap_or_else(|| panic!("model has errors: {diags:#?}"));
    construct(&checked, &ConstructOptions::default())
        .unwrap_or_else(|d| panic!("build failed: {d:#?}"))
}

/// A 100 m cube divided by a vertical fault at x = 40 (thickness 2, its
/// hanging wall east) and a vertical fault along y = 20 + 0.4 x (bare),
/// both running past the bounds.
const TWO_PLANES: &str = r#"
model "two planes" {
    bounds (0, 0, 0) to (100, 100, 100);
    resolution 8 x 8;
}

fault east {
    degree 1 x 1;
    thickness 2;
    control {
        (40, -10, -10) (40, 110, -10);
        (40, -10, 110) (40, 110, 110);
    }
}

fault oblique {
    degree 1 x 1;
    control {
        (-10, 16, -10) (110, 64, -10);
        (-10, 16, 110) (110, 64, 110);
    }
}

oblique cuts east;
"#;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn two_planes_divide_the_box_into_four_blocks_of_the_closed_form_volumes() {
    let b = built(TWO_PLANES);
    let blocks = &b.network.blocks;
    assert!(blocks.complete);
    let names: Vec<&str> = blocks.blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names.len(), 4, "{names:?}");
    let total: f64 = blocks.blocks.iter().map(|b| b.mesh.volume()).sum();
    assert!(close(total, 1e6, 1e-9), "volumes sum to {total}");
    // South of y = 20 + 0.4 x: west of x = 40 the integral of 20 + 0.4 x
    // over 0..40 times the height; east of it over 40..100.
    let south_west = 100.0 * (20.0 * 40.0 + 0.2 * 40.0 * 40.0);
    let south_east = 100.0 * (20.0 * 60.0 + 0.2 * (100.0f64.powi(2) - 40.0f64.powi(2)));
    let expected = [
        south_west,
        south_east,
        40.0 * 100.0 * 100.0 - south_west,
        60.0 * 100.0 * 100.0 - south_east,
    ];
    for block in &blocks.blocks {
        assert!(
            block.mesh.topology_welded().is_closed_manifold(),
            "{} not closed",
            block.name
        );
        let (lo, hi) = block.mesh.bounding_box().unwrap();
        let (west, east) = (hi[0] <= 40.0 + 1e-9, lo[0] >= 40.0 - 1e-9);
        assert!(west || east, "{} straddles x = 40", block.name);
        let side_east = block.sides.iter().find(|s| b.network.fault_name(s.0) == "east");
        assert_eq!(
            side_east.map(|s| s.1),
            Some(if east { Side::Hanging } else { Side::Foot }),
            "{}",
            block.name
        );
        let v = block.mesh.volume();
        assert!(
            expected.iter().any(|&e| close(v, e, 1e-9)),
            "{}: volume {v} is none of {expected:?}",
            block.name
        );
    }
    assert!(names.contains(&"B[east:hw,oblique:hw]"), "{names:?}");
}

/// A fault that ends inside the box does not divide it: it lies inside the
/// one block.
#[test]
fn a_fault_that_ends_inside_the_box_divides_nothing() {
    let src = r#"
model "short" {
    bounds (0, 0, 0) to (100, 100, 100);
    resolution 8 x 8;
}

fault short {
    degree 1 x 1;
    control {
        (50, 20, 20) (50, 80, 20);
        (50, 20, 80) (50, 80, 80);
    }
}
"#;
    let b = built(src);
    let blocks = &b.network.blocks;
    assert_eq!(blocks.blocks.len(), 1);
    assert_eq!(blocks.blocks[0].name, "B");
    assert_eq!(blocks.blocks[0].inside.len(), 1);
    assert!(close(blocks.blocks[0].mesh.volume(), 1e6, 1e-12));
}
