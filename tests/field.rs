//! A displacement field decided per part from its box (`Field::over`)
//! against the per-vertex formula (`Field::displace`): a part the box test
//! leaves alone is not moved by the formula either, bit for bit, and a part
//! it translates is moved by exactly the slip at every vertex. Parts are
//! laid out all around a bent fault with two tip lines: beside its tips, on
//! its footwall, on its hanging wall near and far, and inside its taper
//! band (where the box test must leave the decision to every vertex).

use faultline::geometry::body;
use faultline::geometry::cut::Zone;
use faultline::geometry::field::{tip_edges, Field, Motion, Reach};
use faultline::geometry::foot::Projector;
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::nurbs::Surface;
use faultline::geometry::vec3::add;

/// A steep fault bent by 4 m, along y from -50 to 150 (its tip lines inside
/// the bounds) and through the bounds' whole depth (z from -20 to 120).
fn bent() -> Surface {
    let mut pts = Vec::new();
    for (x, y) in [(50.0, -50.0), (54.0, 50.0), (50.0, 150.0)] {
        for z in [-20.0, 120.0] {
            pts.push([x + 0.1 * z, y, z]);
        }
    }
    Surface::clamped_uniform(2, 1, 3, 2, pts, vec![1.0; 6]).unwrap()
}

/// A flat slab 8 m square and 1 m thick centred at `c`.
fn slab(c: [f64; 3]) -> TriMesh {
    let s = Surface::clamped_uniform(
        1,
        1,
        2,
        2,
        vec![
            [c[0] - 4.0, c[1] - 4.0, c[2]],
            [c[0] - 4.0, c[1] + 4.0, c[2]],
            [c[0] + 4.0, c[1] - 4.0, c[2]],
            [c[0] + 4.0, c[1] + 4.0, c[2]],
        ],
        vec![1.0; 4],
    )
    .unwrap();
    body::body(&s.grid(9, 9, true), 1.0).unwrap().mesh
}

fn bounding_box(m: &TriMesh) -> ([f64; 3], [f64; 3]) {
    m.bounding_box().unwrap()
}

#[test]
fn a_part_decided_from_its_box_moves_as_every_vertex_would() {
    let y = bent();
    let grid = y.grid(61, 41, true);
    let proj = Projector::new(&y, &grid);
    let zone = Zone {
        proj: &proj,
        half: 0.5,
        snap: 1e-6,
    };
    let bounds = ([0.0, -100.0, 0.0], [300.0, 200.0, 100.0]);
    let tips = tip_edges(&grid, Some(bounds));
    assert_eq!(
        tips,
        [true, true, false, false],
        "the tips are the ends along y"
    );
    let slip = [0.0, 0.0, -2.0];
    let field = Field::new(zone, &grid, slip, 4.0, 15.0, tips, Vec::new());
    let mut seen = [0usize; 3];
    for motion in [Motion::Step, Motion::Drag, Motion::Block] {
        for x in [10.0, 40.0, 47.0, 62.0, 75.0, 120.0, 280.0] {
            for y in [-140.0, -60.0, -45.0, -30.0, 0.0, 50.0, 130.0, 160.0, 250.0] {
                let part = slab([x, y, 50.0]);
                let mut each = part.clone();
                field.displace(&mut each, motion);
                let at = format!("slab at ({x}, {y}) under {motion:?}");
                match field.over(bounding_box(&part), motion) {
                    Reach::None => {
                        seen[0] += 1;
                        assert_eq!(each.positions, part.positions, "{at} moved");
                        assert_eq!(each.normals, part.normals, "{at} turned");
                    }
                    Reach::Whole => {
                        seen[1] += 1;
                        let moved: Vec<[f64; 3]> =
                            part.positions.iter().map(|&p| add(p, slip)).collect();
                        assert_eq!(each.positions, moved, "{at} not moved by the slip");
                        assert_eq!(each.normals, part.normals, "{at} turned");
                    }
                    Reach::Mixed => seen[2] += 1,
                }
            }
        }
    }
    // Every kind of decision is made somewhere, so the test can fail.
    assert!(
        seen.iter().all(|&n| n > 0),
        "decisions (none, whole, mixed): {seen:?}"
    );
}

#[test]
fn beside_a_tip_line_the_field_moves_nothing_and_inside_it_the_whole_slip() {
    let y = bent();
    let grid = y.grid(61, 41, true);
    let proj = Projector::new(&y, &grid);
    let zone = Zone {
        proj: &proj,
        half: 0.5,
        snap: 1e-6,
    };
    let tips = tip_edges(&grid, Some(([0.0, -100.0, 0.0], [300.0, 200.0, 100.0])));
    let field = Field::new(zone, &grid, [0.0, 0.0, -2.0], 4.0, 15.0, tips, Vec::new());
    // Far past the tip at y = 150 on the hanging wall (west: the fault
    // dips west): nothing moves.
    let beside = slab([10.0, 250.0, 50.0]);
    assert_eq!(field.over(bounding_box(&beside), Motion::Step), Reach::None);
    // On the hanging wall, mid-fault, far from both tips' bands: the slip.
    let inside = slab([10.0, 50.0, 50.0]);
    assert_eq!(
        field.over(bounding_box(&inside), Motion::Step),
        Reach::Whole
    );
    // On the footwall (east): nothing.
    let east = slab([120.0, 50.0, 50.0]);
    assert_eq!(field.over(bounding_box(&east), Motion::Step), Reach::None);
}

/// How far a foot lies inside each edge of the domain (u0, u1, v0, v1),
/// negative past one, as the taper measures it: the parameter's distance
/// in lengths plus the point's offset beyond the edge along its tangent.
fn inside_edges(proj: &Projector, f: &faultline::geometry::foot::Foot) -> [f64; 4] {
    let ((u0, u1), (v0, v1)) = proj.domain();
    let (lu, lv) = proj.lengths();
    let [bu, bv] = f.beyond;
    [
        (f.u - u0) * lu + bu,
        (u1 - f.u) * lu - bu,
        (f.v - v0) * lv + bv,
        (v1 - f.v) * lv - bv,
    ]
}

/// A fault bent hard along y (a 30 m bulge over 200 m) and twisted along
/// its dip, its edges curved.
fn strongly_bent() -> Surface {
    let mut pts = Vec::new();
    for (x, y) in [(50.0, -50.0), (80.0, 50.0), (50.0, 150.0)] {
        for (k, z) in [-20.0, 50.0, 120.0].into_iter().enumerate() {
            pts.push([
                x + 0.1 * z + 5.0 * k as f64 * (y / 100.0),
                y + 3.0 * k as f64,
                z,
            ]);
        }
    }
    Surface::clamped_uniform(2, 2, 3, 3, pts, vec![1.0; 9]).unwrap()
}

/// `surely_beyond` (which lets the taper skip a point's exact foot past a
/// tip line) is never wrong: wherever it says a point lies past an edge,
/// the exact foot puts it past that edge (at or below 0); and it is not
/// idle: most points well past an edge of a gently bent fault are decided
/// by it. Points on a lattice all around both faults, walked to as a run
/// of nearby points is.
#[test]
fn surely_beyond_an_edge_is_past_it_by_the_exact_foot() {
    for (name, y, gentle) in [
        ("bent", bent(), true),
        ("strongly bent", strongly_bent(), false),
    ] {
        let grid = y.grid(61, 41, true);
        let proj = Projector::new(&y, &grid);
        let ((u0, u1), (v0, v1)) = proj.domain();
        let mut hint = (0, 0);
        let (mut sure, mut far) = (0usize, 0usize);
        for x in (-100..=250).step_by(10) {
            for yy in (-200..=300).step_by(10) {
                for z in (-120..=220).step_by(20) {
                    let p = [x as f64, yy as f64, z as f64];
                    proj.side_hint(p, &mut hint);
                    for e in 0..4 {
                        let mut edges = [false; 4];
                        edges[e] = true;
                        let said = proj.surely_beyond(p, hint, edges);
                        let f = proj.foot_near(p, &mut hint.clone());
                        let inside = inside_edges(&proj, &f)[e];
                        assert!(
                            !said || inside <= 0.0,
                            "{name}: {p:?} said past edge {e}, but the foot is {inside} m inside it \
                             (u {} in {u0}..{u1}, v {} in {v0}..{v1})",
                            f.u,
                            f.v
                        );
                        if inside < -20.0 {
                            far += 1;
                            sure += usize::from(said);
                        }
                    }
                }
            }
        }
        assert!(far > 1000, "{name}: {far} points well past an edge");
        if gentle {
            assert!(
                sure * 10 >= far * 9,
                "{name}: only {sure} of {far} points 20 m past an edge decided"
            );
        }
    }
}
