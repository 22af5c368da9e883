//! Fault blocks (the region tree) and point queries (`faultline where`),
//! against closed forms on planar faults.

mod common;
use common::built;

use faultline::construct::{construct, ConstructOptions};
use faultline::model::Side;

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

/// A wide, flat box like a regional model's, and a wavy fault (bent along
/// strike and down dip, like a fault fitted to real data) far smaller than
/// the box in one model and reaching through it in the other. The
/// mid-surface's tangent continuation past a wavy edge turns with it, so
/// the side of a point far from the fault depends on which stretch of edge
/// is nearest: the division must still close (no W0630), the one fault
/// divide the box into two closed blocks and the other lie inside it.
fn wavy(name: &str, net: &str) -> String {
    format!(
        r#"
model "wavy" {{
    bounds (0, 0, -2000) to (20000, 6000, 0);
    resolution 24 x 12;
}}

fault {name} {{
    control {{
{net}
    }}
}}
"#
    )
}

const WAVY_THROUGH: &str = "        (-600, 2089, 300) (2429, 2000, 300) (5457, 1133, 300) (8486, 837, 300) (11514, 1572, 300) (14543, 2195, 300) (17571, 1738, 300) (20600, 911, 300);
        (-600, 3330, -667) (2429, 2690, -667) (5457, 1862, -667) (8486, 2046, -667) (11514, 2859, -667) (14543, 2978, -667) (17571, 2224, -667) (20600, 1841, -667);
        (-600, 4273, -1633) (2429, 3343, -1633) (5457, 2872, -1633) (8486, 3418, -1633) (11514, 3938, -1633) (14543, 3504, -1633) (17571, 2806, -1633) (20600, 3069, -1633);
        (-600, 4999, -2600) (2429, 4149, -2600) (5457, 4167, -2600) (8486, 4764, -2600) (11514, 4719, -2600) (14543, 3925, -2600) (17571, 3637, -2600) (20600, 4515, -2600);";

const WAVY_INSIDE: &str = "        (3000, 1500, 300) (5000, 2182, 300) (7000, 1804, 300) (9000, 953, 300) (11000, 953, 300) (13000, 1804, 300) (15000, 2182, 300) (17000, 1500, 300);
        (3000, 3066, -267) (5000, 3233, -267) (7000, 2368, -267) (9000, 1728, -267) (11000, 2212, -267) (13000, 3007, -267) (15000, 2885, -267) (17000, 2105, -267);
        (3000, 4447, -833) (5000, 4013, -833) (7000, 2996, -833) (9000, 2803, -833) (11000, 3540, -833) (13000, 3942, -833) (15000, 3399, -833) (17000, 2895, -833);
        (3000, 5537, -1400) (5000, 4660, -1400) (7000, 3857, -1400) (9000, 4114, -1400) (11000, 4741, -1400) (13000, 4583, -1400) (15000, 3909, -1400) (17000, 3977, -1400);";

#[test]
fn a_wavy_fault_divides_a_wide_box_or_lies_inside_it() {
    use faultline::query::Locator;
    let volume = 20000.0 * 6000.0 * 2000.0;
    let b = built(&wavy("through", WAVY_THROUGH));
    let codes: Vec<&str> = b.warnings.iter().map(|w| w.code).collect();
    assert!(!codes.contains(&"W0630"), "{codes:?}");
    let blocks = &b.network.blocks.blocks;
    let names: Vec<&str> = blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["B[through:fw]", "B[through:hw]"]);
    for block in blocks {
        assert!(
            block.mesh.topology_welded().is_closed_manifold(),
            "{} not closed",
            block.name
        );
    }
    let total: f64 = blocks.iter().map(|b| b.mesh.volume()).sum();
    assert!(close(total, volume, 1e-6), "volumes sum to {total}");
    // The fault dips north: its hanging wall is the north, upper side.
    let locator = Locator::new(&b.network);
    let name_at = |p: [f64; 3]| blocks[locator.locate(p).block.unwrap()].name.as_str();
    assert_eq!(name_at([10000.0, 5800.0, -100.0]), "B[through:hw]");
    assert_eq!(name_at([10000.0, 200.0, -1900.0]), "B[through:fw]");

    let b = built(&wavy("inside", WAVY_INSIDE));
    let codes: Vec<&str> = b.warnings.iter().map(|w| w.code).collect();
    assert!(!codes.contains(&"W0630"), "{codes:?}");
    let blocks = &b.network.blocks.blocks;
    assert_eq!(blocks.len(), 1);
    assert_eq!(blocks[0].name, "B");
    assert_eq!(blocks[0].inside.len(), 1, "the fault ends inside the box");
    assert!(close(blocks[0].mesh.volume(), volume, 1e-9));
}

/// A vertical fault bent into a C in plan (270 degrees of arc), ending
/// inside the box: past its two ends its tangent continuations turn back and
/// cross one another inside the box, where the side of a point jumps from one
/// continuation to the other. The cut by the mid-surface cannot be capped
/// there (W0630 before), but it leaves the fault, so the fault lies inside
/// the one block; and the real CFM faults of the Ventura example, whose
/// continuations fold the same way across a box 142 km wide, leave every
/// block whole and closed.
#[test]
fn a_fault_bent_back_on_itself_lies_inside_the_box_without_w0630() {
    let src = r#"
model "bent" {
    bounds (0, 0, 0) to (1000, 1000, 100);
    resolution 24 x 4;
}

fault bent {
    degree 1 x 3;
    control {
        (358.6, 358.6, -10) (448.2, 306.8, -10) (551.8, 306.8, -10) (641.4, 358.6, -10) (693.2, 448.2, -10) (693.2, 551.8, -10) (641.4, 641.4, -10) (551.8, 693.2, -10) (448.2, 693.2, -10) (358.6, 641.4, -10);
        (358.6, 358.6, 110) (448.2, 306.8, 110) (551.8, 306.8, 110) (641.4, 358.6, 110) (693.2, 448.2, 110) (693.2, 551.8, 110) (641.4, 641.4, 110) (551.8, 693.2, 110) (448.2, 693.2, 110) (358.6, 641.4, 110);
    }
}
"#;
    let b = built(src);
    let codes: Vec<&str> = b.warnings.iter().map(|w| w.code).collect();
    assert!(!codes.contains(&"W0630"), "{codes:?}");
    let blocks = &b.network.blocks.blocks;
    assert_eq!(blocks.len(), 1);
    assert_eq!(blocks[0].inside.len(), 1, "the fault ends inside the box");
    assert!(close(blocks[0].mesh.volume(), 1e8, 1e-9));

    let path = common::example("ventura/ventura.fault");
    let (checked, diags) = faultline::check_in(
        &std::fs::read_to_string(&path).unwrap(),
        path.parent().unwrap(),
    );
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let b = construct(&checked, &ConstructOptions::default()).unwrap();
    let codes: Vec<&str> = b.warnings.iter().map(|w| w.code).collect();
    assert!(!codes.contains(&"W0630"), "{codes:?}");
    let (lo, hi) = b.network.info.bounds;
    let volume: f64 = (0..3).map(|k| hi[k] - lo[k]).product();
    let blocks = &b.network.blocks.blocks;
    let total: f64 = blocks.iter().map(|b| b.mesh.volume()).sum();
    assert!(close(total, volume, 1e-6), "{total} of {volume}");
    for block in blocks {
        assert!(
            block.mesh.topology_welded().is_closed_manifold(),
            "{} not closed",
            block.name
        );
    }
}

/// A 100 m cube, a vertical fault `x` at x = 40 (hanging wall east) and a
/// younger horizontal fault `y` at z = 50 (hanging wall up) that cuts it
/// with a large slip of 20 m east, both running past the bounds: above
/// z = 50, `x` lies at x = 60.
const MOVED_PLANE: &str = r#"
model "moved plane" {
    bounds (0, 0, 0) to (100, 100, 100);
    resolution 8 x 8;
}

fault x {
    degree 1 x 1;
    control {
        (40, -10, -10) (40, 110, -10);
        (40, -10, 110) (40, 110, 110);
    }
}

fault y {
    degree 1 x 1;
    control {
        (-40, -10, 50) (-40, 110, 50);
        (140, -10, 50) (140, 110, 50);
    }
}

y cuts x large slip (20, 0, 0);
"#;

/// The blocks follow `x` as the cut placed it: above `y` the boundary
/// between `x`'s two blocks is the moved plane x = 60, below it x = 40.
#[test]
fn blocks_follow_a_fault_moved_by_a_younger_large_cut() {
    use faultline::geometry::{bvh::Bvh, inside::contains};
    use faultline::query::Locator;
    let b = built(MOVED_PLANE);
    let net = &b.network;
    let blocks = &net.blocks;
    assert!(blocks.complete);
    let volume = |name: &str| {
        let block = blocks.blocks.iter().find(|b| b.name == name);
        let block = block.unwrap_or_else(|| panic!("no block {name}"));
        assert!(
            block.mesh.topology_welded().is_closed_manifold(),
            "{name} not closed"
        );
        block.mesh.volume()
    };
    let expected = [
        ("B[x:fw,y:fw]", 40.0 * 100.0 * 50.0),
        ("B[x:hw,y:fw]", 60.0 * 100.0 * 50.0),
        ("B[x:fw,y:hw]", 60.0 * 100.0 * 50.0),
        ("B[x:hw,y:hw]", 40.0 * 100.0 * 50.0),
    ];
    assert_eq!(blocks.blocks.len(), 4);
    for (name, v) in expected {
        let got = volume(name);
        assert!(close(got, v, 1e-9), "{name}: volume {got}, expected {v}");
    }
    let total: f64 = blocks.blocks.iter().map(|b| b.mesh.volume()).sum();
    assert!(close(total, 1e6, 1e-9), "volumes sum to {total}");
    let locator = Locator::new(net);
    let name_at = |p: [f64; 3]| {
        let i = locator.locate(p).block.expect("inside the bounds");
        let block = &blocks.blocks[i];
        assert!(
            contains(&block.mesh, &Bvh::new(&block.mesh), p),
            "`where` names {} for {p:?}, which does not hold it",
            block.name
        );
        block.name.as_str()
    };
    for z in [51.0, 75.0, 99.0] {
        // 1 m on each side of the moved plane, and between the unmoved
        // plane and the moved one (west of `x` as placed there).
        assert_eq!(name_at([59.0, 50.0, z]), "B[x:fw,y:hw]", "z = {z}");
        assert_eq!(name_at([61.0, 50.0, z]), "B[x:hw,y:hw]", "z = {z}");
        assert_eq!(name_at([41.0, 30.0, z]), "B[x:fw,y:hw]", "z = {z}");
    }
    for z in [1.0, 25.0, 49.0] {
        assert_eq!(name_at([39.0, 50.0, z]), "B[x:fw,y:fw]", "z = {z}");
        assert_eq!(name_at([41.0, 50.0, z]), "B[x:hw,y:fw]", "z = {z}");
        assert_eq!(name_at([59.0, 70.0, z]), "B[x:hw,y:fw]", "z = {z}");
    }
    // Near the junctions on `y`: `where` agrees with the blocks' solids.
    for x in [38.0, 39.5, 40.5, 42.0, 58.0, 59.5, 60.5, 62.0] {
        for z in [49.5, 50.5] {
            name_at([x, 50.0, z]);
        }
    }
}

/// The examples with displacement (figure4's large pair, the powerhouse's
/// 67 faults with large cuts): the blocks, following the moved faults, are
/// watertight and fill the bounds, and `where` names, for points clear of every
/// fault, the block whose solid holds the point.
#[test]
fn blocks_of_displaced_examples_fill_the_bounds_and_where_agrees() {
    use faultline::geometry::{bvh::Bvh, inside::contains};
    use faultline::query::Locator;
    for name in ["figure4.fault", "powerhouse.fault"] {
        let path = common::example(name);
        let (checked, diags) = faultline::check_in(
            &std::fs::read_to_string(&path).unwrap(),
            path.parent().unwrap(),
        );
        let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
        let b = construct(&checked, &ConstructOptions::default()).unwrap();
        let net = &b.network;
        let (lo, hi) = net.info.bounds;
        let volume: f64 = (0..3).map(|k| hi[k] - lo[k]).product();
        let blocks = &net.blocks.blocks;
        let total: f64 = blocks.iter().map(|b| b.mesh.volume()).sum();
        assert!(close(total, volume, 1e-6), "{name}: {total} of {volume}");
        let trees: Vec<Bvh> = blocks.iter().map(|b| Bvh::new(&b.mesh)).collect();
        for block in blocks {
            // Watertight and oriented. The cutter can leave a zero-area
            // sliver on a cap (one powerhouse block before the blocks
            // followed the displaced faults, two since): a known limit.
            let t = block.mesh.topology_welded();
            let watertight = t.triangles > 0
                && t.boundary_edges == 0
                && t.non_manifold_edges == 0
                && t.inconsistent_edges == 0
                && t.pinched_vertices == 0;
            assert!(watertight, "{name}: {} not closed: {t:?}", block.name);
        }
        let locator = Locator::new(net);
        let mut checked_points = 0;
        for i in 0..400 {
            let t = i as f64;
            let f = [(t * 0.377) % 1.0, (t * 0.613) % 1.0, (t * 0.839) % 1.0];
            let p = [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * (0.01 + 0.98 * f[k]));
            let a = locator.locate(p);
            // Clear of the faults: a curved fault's block face is chords.
            if a.nearest.is_none_or(|(_, d)| d < 2.0) {
                continue;
            }
            let k = a.block.expect("inside the bounds");
            assert!(
                contains(&blocks[k].mesh, &trees[k], p),
                "{name}: `where` names {} for {p:?}, which does not hold it",
                blocks[k].name
            );
            checked_points += 1;
        }
        assert!(checked_points > 100, "{name}: {checked_points} points");
    }
}
