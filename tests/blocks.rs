//! Fault blocks (the region tree) and point queries (`faultline where`),
//! against closed forms on planar faults.

mod common;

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
        let side_east = block
            .sides
            .iter()
            .find(|s| b.network.fault_name(s.0) == "east");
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

/// Points on both sides of each face of the zone of `east` (x = 39 and
/// x = 41), inside it, and on both sides of the bare `oblique`: the block
/// each lies in, the nearest fault and the distance in closed form, the
/// zone; and each point lies inside the closed solid of the block named.
#[test]
fn point_queries_on_both_sides_of_each_face_and_inside_a_zone() {
    use faultline::geometry::{bvh::Bvh, inside::contains};
    use faultline::query::Locator;
    let b = built(TWO_PLANES);
    let net = &b.network;
    let locator = Locator::new(net);
    let block_of = |p: [f64; 3]| {
        let a = locator.locate(p);
        let block = &net.blocks.blocks[a.block.expect("inside the bounds")];
        let bvh = Bvh::new(&block.mesh);
        assert!(
            contains(&block.mesh, &bvh, p),
            "{p:?} is not inside {}",
            block.name
        );
        (block, a)
    };
    let side = |block: &faultline::construct::blocks::Block, fault: &str| {
        block
            .sides
            .iter()
            .find(|s| net.fault_name(s.0) == fault)
            .map(|s| s.1)
    };
    let fault_of = |part: usize| net.fault_name(net.parts[part].fault);
    // Across the zone of `east`, at y = 80 (north of `oblique`).
    let cases = [
        (38.5, Some(Side::Foot), false, 0.5),
        (39.5, Some(Side::Foot), true, 0.0),
        (40.5, Some(Side::Hanging), true, 0.0),
        (41.5, Some(Side::Hanging), false, 0.5),
    ];
    for (x, expected, in_zone, distance) in cases {
        let (block, a) = block_of([x, 80.0, 50.0]);
        assert_eq!(side(block, "east"), expected, "x = {x}: {}", block.name);
        let (part, d) = a.nearest.unwrap();
        assert_eq!(fault_of(part), "east", "x = {x}");
        assert!((d - distance).abs() < 1e-9, "x = {x}: distance {d}");
        assert_eq!(a.zone.is_some(), in_zone, "x = {x}");
        if let Some(z) = a.zone {
            assert_eq!(fault_of(z), "east");
        }
    }
    // Across `oblique` at x = 70, where it runs through y = 48; the
    // distance to the plane is 1 / sqrt(1 + 0.4^2).
    let (south, a) = block_of([70.0, 47.0, 50.0]);
    let (north, c) = block_of([70.0, 49.0, 50.0]);
    assert_ne!(side(south, "oblique"), side(north, "oblique"));
    assert_eq!(side(south, "east"), Some(Side::Hanging));
    assert_eq!(side(north, "east"), Some(Side::Hanging));
    let plane = 1.0 / 1.16f64.sqrt();
    for answer in [a, c] {
        let (part, d) = answer.nearest.unwrap();
        assert_eq!(fault_of(part), "oblique");
        assert!((d - plane).abs() < 1e-9, "distance {d}, expected {plane}");
        assert_eq!(answer.zone, None, "a bare fault has no zone");
    }
    // The hanging wall of a vertical fault lies east (or, along x, north).
    assert_eq!(side(north, "oblique"), Some(Side::Foot));
    // Outside the bounds: no block, still a nearest fault: `oblique`'s
    // edge on the bounds, at (100, 60).
    let out = locator.locate([150.0, 80.0, 50.0]);
    assert_eq!(out.block, None);
    let (part, d) = out.nearest.unwrap();
    assert_eq!(fault_of(part), "oblique");
    assert!((d - 2900f64.sqrt()).abs() < 1e-9, "distance {d}");
    // A batch answers as one query at a time does.
    let points: Vec<[f64; 3]> = (0..500)
        .map(|i| {
            let t = i as f64;
            [(t * 7.3) % 100.0, (t * 3.1) % 100.0, (t * 1.7) % 100.0]
        })
        .collect();
    let one_by_one: Vec<_> = points.iter().map(|&p| locator.locate(p)).collect();
    assert_eq!(locator.locate_all(&points), one_by_one);
}

#[test]
fn where_prints_a_row_per_point_and_json_on_request() {
    let dir = std::env::temp_dir().join(format!("faultline-where-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("two.fault"), TWO_PLANES).unwrap();
    let o = common::faultline(&["where", "two.fault", "38.5", "80", "50"], &dir);
    assert_eq!(
        common::code(&o),
        0,
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(
        rows[0],
        "x\ty\tz\tblock\tnearest fault\tpart\tdistance\tzone"
    );
    let cells: Vec<&str> = rows[1].split('\t').collect();
    assert_eq!(cells[4], "east");
    assert_eq!(cells[6], "0.5");
    assert_eq!(cells[7], "-");
    assert!(cells[3].contains("east:fw"), "{}", cells[3]);

    std::fs::write(
        dir.join("picks.csv"),
        "id,x,y,z\nA,39.5,80,50\nB,-20,10,10\n",
    )
    .unwrap();
    let o = common::faultline(
        &[
            "where",
            "two.fault",
            "--points",
            "picks.csv",
            "--message-format",
            "json",
        ],
        &dir,
    );
    assert_eq!(common::code(&o), 0);
    let lines: Vec<serde_json::Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["id"], "A");
    assert_eq!(lines[0]["line"], 2);
    assert_eq!(lines[0]["nearest"]["distance"], 0.0);
    assert!(lines[0]["zone"].as_str().unwrap().starts_with("east"));
    assert_eq!(
        lines[1]["block"],
        serde_json::Value::Null,
        "outside the bounds"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_points_get_located_errors_with_a_code() {
    let dir = std::env::temp_dir().join(format!("faultline-where-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("two.fault"), TWO_PLANES).unwrap();
    // Too few coordinates on the command line: a usage error with its code.
    let o = common::faultline(&["where", "two.fault", "10", "20"], &dir);
    assert_eq!(common::code(&o), 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("E0811") && err.contains("2 coordinates"),
        "{err}"
    );
    // A row with two fields, and one with a word for a number.
    std::fs::write(dir.join("short.xyz"), "# picks\n1 2 3\n4 5\n").unwrap();
    std::fs::write(dir.join("word.csv"), "x,y,z\n1,2,3\n4,five,6\n").unwrap();
    for (file, code, place) in [
        ("short.xyz", "E0811", "short.xyz:3:4"),
        ("word.csv", "E0802", "word.csv:3:3"),
    ] {
        let o = common::faultline(&["where", "two.fault", "--points", file], &dir);
        assert_eq!(common::code(&o), 1, "{file}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(code) && err.contains(place), "{file}: {err}");
        assert!(o.stdout.is_empty(), "no answers after an error");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The cap on the number of blocks stops the division with W0631 and
/// leaves a consistent tree: every block still a closed solid, their
/// volumes summing to the box.
#[test]
fn the_block_cap_stops_the_division_with_a_warning() {
    let (checked, _) = faultline::check(TWO_PLANES);
    let options = ConstructOptions {
        max_blocks: 2,
        ..ConstructOptions::default()
    };
    let b = construct(&checked.unwrap(), &options).unwrap();
    assert!(!b.network.blocks.complete);
    assert!(b.warnings.iter().any(|w| w.code == "W0631"));
    assert_eq!(b.network.blocks.blocks.len(), 2);
    let total: f64 = b
        .network
        .blocks
        .blocks
        .iter()
        .map(|b| b.mesh.volume())
        .sum();
    assert!(close(total, 1e6, 1e-9));
}
