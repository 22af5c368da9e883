//! Plane sections of meshes built by hand: boxes, an annulus, slabs over
//! height fields, open sheets; planes through vertices, edges and faces, and
//! random planes against analytical areas.

mod common;

use common::generate::Rng;
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::predicates::orient2d;
use faultline::geometry::section::{ring_area, section_mesh, Section, SectionPlane, Shape};

// ---- meshes -----------------------------------------------------------------------

/// Adds a quad a-b-c-d (counter-clockwise seen from outside) with its own four
/// vertices, so that the faces of a body share edges only by position.
fn quad(mesh: &mut TriMesh, q: [[f64; 3]; 4]) {
    let base = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&q);
    mesh.normals.extend([[0.0, 0.0, 1.0]; 4]);
    mesh.triangles.push([base, base + 1, base + 2]);
    mesh.triangles.push([base, base + 2, base + 3]);
}

/// An axis-aligned box with each face split into n x n quads, every face with
/// its own vertices (the rims duplicated, bit-identical).
fn box_mesh(lo: [f64; 3], hi: [f64; 3], n: usize) -> TriMesh {
    let mut mesh = TriMesh::default();
    for axis in 0..3 {
        for side in [false, true] {
            let (u, v) = if side {
                ((axis + 1) % 3, (axis + 2) % 3)
            } else {
                ((axis + 2) % 3, (axis + 1) % 3)
            };
            let at = |a: usize, b: usize| {
                let mut p = [0.0; 3];
                p[axis] = if side { hi[axis] } else { lo[axis] };
                p[u] = lo[u] + (hi[u] - lo[u]) * a as f64 / n as f64;
                p[v] = lo[v] + (hi[v] - lo[v]) * b as f64 / n as f64;
                p
            };
            for a in 0..n {
                for b in 0..n {
                    quad(
                        &mut mesh,
                        [at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)],
                    );
                }
            }
        }
    }
    mesh
}

/// A prism between two counter-clockwise polygons with as many vertices, the
/// inner one a hole: a torus-like annulus body from z0 to z1.
fn annulus(outer: &[[f64; 2]], inner: &[[f64; 2]], z0: f64, z1: f64) -> TriMesh {
    let n = outer.len();
    let mut mesh = TriMesh::default();
    let p = |q: [f64; 2], z: f64| [q[0], q[1], z];
    for i in 0..n {
        let j = (i + 1) % n;
        let (o0, o1, i0, i1) = (outer[i], outer[j], inner[i], inner[j]);
        quad(&mut mesh, [p(o0, z1), p(o1, z1), p(i1, z1), p(i0, z1)]);
        quad(&mut mesh, [p(i0, z0), p(i1, z0), p(o1, z0), p(o0, z0)]);
        quad(&mut mesh, [p(o0, z0), p(o1, z0), p(o1, z1), p(o0, z1)]);
        quad(&mut mesh, [p(i1, z0), p(i0, z0), p(i0, z1), p(i1, z1)]);
    }
    mesh
}

fn circle(r: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn polygon_area(p: &[[f64; 2]]) -> f64 {
    ring_area(p)
}

/// A slab of vertical thickness 2h over the height field f on the rectangle
/// [x0, x1] x [y0, y1], on an nx x ny grid: top f + h, bottom f - h, vertical
/// walls, each wall with its own vertices.
fn slab(
    f: &dyn Fn(f64, f64) -> f64,
    h: f64,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    (nx, ny): (usize, usize),
) -> TriMesh {
    let x = |i: usize| x0 + (x1 - x0) * i as f64 / nx as f64;
    let y = |j: usize| y0 + (y1 - y0) * j as f64 / ny as f64;
    let top = |i: usize, j: usize| [x(i), y(j), f(x(i), y(j)) + h];
    let bot = |i: usize, j: usize| [x(i), y(j), f(x(i), y(j)) - h];
    let mut mesh = TriMesh::default();
    for i in 0..nx {
        for j in 0..ny {
            quad(
                &mut mesh,
                [top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1)],
            );
            quad(
                &mut mesh,
                [bot(i, j), bot(i, j + 1), bot(i + 1, j + 1), bot(i + 1, j)],
            );
        }
    }
    // The boundary counter-clockwise seen from above.
    let mut rim = Vec::new();
    rim.extend((0..nx).map(|i| (i, 0)));
    rim.extend((0..ny).map(|j| (nx, j)));
    rim.extend((1..=nx).rev().map(|i| (i, ny)));
    rim.extend((1..=ny).rev().map(|j| (0, j)));
    for k in 0..rim.len() {
        let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
        quad(
            &mut mesh,
            [bot(a.0, a.1), bot(b.0, b.1), top(b.0, b.1), top(a.0, a.1)],
        );
    }
    mesh
}

/// An open sheet z = f(x, y) on a grid.
fn sheet(
    f: &dyn Fn(f64, f64) -> f64,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    (nx, ny): (usize, usize),
) -> TriMesh {
    let mut mesh = TriMesh::default();
    for i in 0..=nx {
        for j in 0..=ny {
            let x = x0 + (x1 - x0) * i as f64 / nx as f64;
            let y = y0 + (y1 - y0) * j as f64 / ny as f64;
            mesh.positions.push([x, y, f(x, y)]);
            mesh.normals.push([0.0, 0.0, 1.0]);
        }
    }
    let id = |i: usize, j: usize| (i * (ny + 1) + j) as u32;
    for i in 0..nx {
        for j in 0..ny {
            mesh.triangles
                .push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            mesh.triangles
                .push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    mesh
}

// ---- checks -----------------------------------------------------------------------

/// Rings closed (no polylines), outers counter-clockwise, holes clockwise, no
/// point twice in a ring (so no repeated points, spikes or duplicate segments).
fn check_rings(s: &Section) {
    assert!(s.polylines.is_empty(), "open chains: {:?}", s.polylines);
    for p in &s.polygons {
        assert!(ring_area(&p.outer) > 0.0, "outer ring not CCW: {p:?}");
        for h in &p.holes {
            assert!(ring_area(h) < 0.0, "hole not CW: {h:?}");
        }
        for r in std::iter::once(&p.outer).chain(&p.holes) {
            assert!(r.len() >= 3);
            let mut pts: Vec<_> = r.iter().map(|p| p.map(f64::to_bits)).collect();
            pts.sort();
            let n = pts.len();
            pts.dedup();
            assert_eq!(pts.len(), n, "a ring visits a point twice: {r:?}");
        }
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

// ---- boxes ------------------------------------------------------------------------

#[test]
fn box_plan_section_is_one_rectangle_of_exact_area() {
    let m = box_mesh([0.0, 0.0, 0.0], [10.0, 20.0, 5.0], 1);
    let s = section_mesh(&m, &SectionPlane::Elevation(2.5), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert!(s.polygons[0].holes.is_empty());
    assert_eq!(s.area(), 200.0);
    for p in &s.polygons[0].outer {
        assert!(p[0] == 0.0 || p[0] == 10.0 || p[1] == 0.0 || p[1] == 20.0);
    }
}

#[test]
fn box_vertical_section_is_clipped_to_the_line() {
    let m = box_mesh([0.0, 0.0, 0.0], [10.0, 20.0, 5.0], 1);
    // The whole box: distance 5..15 along the line, z 0..5.
    let s = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [-5.0, 10.0],
            to: [15.0, 10.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 50.0);
    let us: Vec<f64> = s.polygons[0].outer.iter().map(|p| p[0]).collect();
    assert!(us.iter().all(|&u| (5.0..=15.0).contains(&u)));
    // A line that ends inside the box: only 0..3 is drawn.
    let s = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [5.0, 10.0],
            to: [8.0, 10.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 15.0);
    // Reversed: seen from the other side, the same area, still counter-clockwise.
    let s = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [8.0, 10.0],
            to: [5.0, 10.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.area(), 15.0);
    // A line that misses the box, and one entirely inside it.
    let miss = SectionPlane::Vertical {
        from: [20.0, 0.0],
        to: [30.0, 40.0],
    };
    assert!(section_mesh(&m, &miss, Shape::Body).is_empty());
    let inside = SectionPlane::Vertical {
        from: [1.0, 1.0],
        to: [4.0, 5.0],
    };
    let s = section_mesh(&m, &inside, Shape::Body);
    check_rings(&s);
    assert!(close(s.area(), 5.0 * 5.0, 1e-12));
}

#[test]
fn planes_through_vertices_edges_and_faces() {
    // Faces split 4 x 4: vertices at z = 0, 1.25, 2.5, ...
    let m = box_mesh([0.0, 0.0, 0.0], [10.0, 20.0, 5.0], 4);
    for z in [1.25, 2.5, 3.75] {
        let s = section_mesh(&m, &SectionPlane::Elevation(z), Shape::Body);
        check_rings(&s);
        assert_eq!(s.polygons.len(), 1, "z = {z}");
        assert_eq!(s.area(), 200.0, "z = {z}");
    }
    // Through the top face: the limit from below, the whole rectangle; through
    // the bottom face: nothing; outside: nothing.
    let s = section_mesh(&m, &SectionPlane::Elevation(5.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 200.0);
    for z in [0.0, -1.0, 6.0] {
        assert!(section_mesh(&m, &SectionPlane::Elevation(z), Shape::Body).is_empty());
    }
    // Vertical planes through faces: the face on the line's right is the
    // limit's; the one on its left gives nothing.
    let right_face = SectionPlane::Vertical {
        from: [10.0, -5.0],
        to: [10.0, 25.0],
    };
    let s = section_mesh(&m, &right_face, Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 100.0);
    let left_face = SectionPlane::Vertical {
        from: [0.0, -5.0],
        to: [0.0, 25.0],
    };
    assert!(section_mesh(&m, &left_face, Shape::Body).is_empty());
    // Through grid lines of the faces and the vertical edges at both corners,
    // the top face's diagonals, on a line whose points are not exact in f64.
    for (from, to) in [
        ([5.0, -1.0], [5.0, 30.0]),
        ([0.0, 0.0], [10.0, 20.0]),
        ([-1.0, -2.0], [11.0, 22.0]),
        ([10.0, 0.0], [0.0, 20.0]),
    ] {
        let plane = SectionPlane::Vertical { from, to };
        let s = section_mesh(&m, &plane, Shape::Body);
        check_rings(&s);
        assert_eq!(s.polygons.len(), 1, "{from:?} {to:?}");
        let inside = if from[0] == 5.0 {
            20.0
        } else {
            (10.0f64).hypot(20.0)
        };
        assert!(
            close(s.area(), inside * 5.0, 1e-12),
            "{from:?} {to:?}: {} vs {}",
            s.area(),
            inside * 5.0
        );
    }
}

#[test]
fn triangles_in_the_plane_and_touching_vertices_leave_no_gaps() {
    // Two boxes stacked: the plane through the shared face cuts the lower
    // one's top face and the upper one's bottom face at once.
    let mut m = box_mesh([0.0, 0.0, 0.0], [4.0, 4.0, 2.0], 2);
    let upper = box_mesh([1.0, 1.0, 2.0], [3.0, 3.0, 4.0], 2);
    let base = m.positions.len() as u32;
    m.positions.extend(upper.positions);
    m.normals.extend(upper.normals);
    m.triangles
        .extend(upper.triangles.iter().map(|t| t.map(|i| i + base)));
    let s = section_mesh(&m, &SectionPlane::Elevation(2.0), Shape::Body);
    check_rings(&s);
    // The lower box's top face (from below) and the upper box's bottom
    // (perturbed to just below: not cut).
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 16.0);
    // An octahedron whose equator vertices lie on the plane, and whose apex
    // touches a plane from below.
    let oct = octahedron(3.0);
    let s = section_mesh(&oct, &SectionPlane::Elevation(0.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.area(), 18.0);
    assert_eq!(s.polygons[0].outer.len(), 4);
    let top = section_mesh(&oct, &SectionPlane::Elevation(3.0), Shape::Body);
    assert!(top.is_empty(), "{top:?}");
    let s = section_mesh(&oct, &SectionPlane::Elevation(1.5), Shape::Body);
    check_rings(&s);
    assert_eq!(s.area(), 4.5);
    // Vertical planes through the octahedron's vertices.
    let s = section_mesh(
        &oct,
        &SectionPlane::Vertical {
            from: [-5.0, 0.0],
            to: [5.0, 0.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.area(), 18.0);
}

/// A regular octahedron of radius r about the origin, outward.
fn octahedron(r: f64) -> TriMesh {
    let v = [
        [r, 0.0, 0.0],
        [0.0, r, 0.0],
        [-r, 0.0, 0.0],
        [0.0, -r, 0.0],
        [0.0, 0.0, r],
        [0.0, 0.0, -r],
    ];
    let mut triangles = Vec::new();
    for i in 0..4u32 {
        let j = (i + 1) % 4;
        triangles.push([i, j, 4]);
        triangles.push([j, i, 5]);
    }
    TriMesh {
        positions: v.to_vec(),
        normals: v.to_vec(),
        triangles,
    }
}

// ---- holes ----------------------------------------------------------------------------

#[test]
fn annulus_gives_a_polygon_with_a_hole() {
    let outer = circle(10.0, 32);
    let inner = circle(4.0, 32);
    let m = annulus(&outer, &inner, 0.0, 2.0);
    let s = section_mesh(&m, &SectionPlane::Elevation(1.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.polygons[0].holes.len(), 1);
    let want = polygon_area(&outer) - polygon_area(&inner);
    assert!(close(s.area(), want, 1e-12), "{} vs {want}", s.area());
    // Through the middle: two separate rectangles.
    let s = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [-20.0, 0.0],
            to: [20.0, 0.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.polygons.len(), 2);
    assert!(s.polygons.iter().all(|p| p.holes.is_empty()));
    assert!(close(s.area(), 2.0 * 6.0 * 2.0, 1e-12));
    // Clipped inside the hole on one end: one rectangle, cut short.
    let s = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [-12.0, 0.0],
            to: [-7.0, 0.0],
        },
        Shape::Body,
    );
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert!(close(s.area(), 3.0 * 2.0, 1e-12));
}

#[test]
fn clipping_through_a_hole_opens_it() {
    // A tunnel: the annulus turned so that its axis runs along y, 0..2.
    let mut m = annulus(&circle(10.0, 32), &circle(4.0, 32), 0.0, 2.0);
    for p in &mut m.positions {
        *p = [p[0], p[2], p[1]];
    }
    let full = polygon_area(&circle(10.0, 32)) - polygon_area(&circle(4.0, 32));
    let plane = |x0: f64, x1: f64| SectionPlane::Vertical {
        from: [x0, 1.0],
        to: [x1, 1.0],
    };
    let s = section_mesh(&m, &plane(-20.0, 20.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert_eq!(s.polygons[0].holes.len(), 1);
    assert!(close(s.area(), full, 1e-12));
    // Ending at the axis: a C, no hole; the 32-gon is symmetric about x = 0.
    let s = section_mesh(&m, &plane(-20.0, 0.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 1);
    assert!(s.polygons[0].holes.is_empty());
    assert!(
        close(s.area(), full / 2.0, 1e-12),
        "{} vs {}",
        s.area(),
        full / 2.0
    );
    // Both ends inside the hole: two pieces, top and bottom.
    let s = section_mesh(&m, &plane(-2.0, 2.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 2);
    // From the other side, and ending exactly on vertices of the 32-gon (x = +-10, +-4).
    for (x0, x1) in [
        (20.0, 0.0),
        (-10.0, 10.0),
        (-4.0, 4.0),
        (4.0, -4.0),
        (-10.0, 0.0),
    ] {
        let s = section_mesh(&m, &plane(x0, x1), Shape::Body);
        check_rings(&s);
        let want = if x0.abs() == 4.0_f64 {
            // The strip |x| <= 4: the outer 32-gon clipped, less the whole inner one.
            let strip = clip_convex(&circle(10.0, 32), 1.0, 0.0, 4.0);
            let strip = clip_convex(&strip, -1.0, 0.0, 4.0);
            ring_area(&strip) - polygon_area(&circle(4.0, 32))
        } else if x0 == 20.0 || x0 == -10.0 && x1 == 0.0 {
            full / 2.0
        } else {
            full
        };
        assert!(
            close(s.area(), want, 1e-12),
            "{x0} {x1}: {} vs {want}",
            s.area()
        );
    }
}

#[test]
fn nested_islands_and_inverted_meshes() {
    // An annulus with a box standing in its hole: the box is a polygon of its own.
    let mut m = annulus(&circle(10.0, 24), &circle(6.0, 24), 0.0, 2.0);
    let b = box_mesh([-2.0, -2.0, 0.0], [2.0, 2.0, 2.0], 1);
    let base = m.positions.len() as u32;
    m.positions.extend(b.positions);
    m.normals.extend(b.normals);
    m.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + base)));
    let s = section_mesh(&m, &SectionPlane::Elevation(1.0), Shape::Body);
    check_rings(&s);
    assert_eq!(s.polygons.len(), 2);
    let holes: usize = s.polygons.iter().map(|p| p.holes.len()).sum();
    assert_eq!(holes, 1);
    let want = polygon_area(&circle(10.0, 24)) - polygon_area(&circle(6.0, 24)) + 16.0;
    assert!(close(s.area(), want, 1e-12));
    // Triangles turned inside out: the same rings, still CCW outers / CW holes.
    let mut inv = m.clone();
    for t in &mut inv.triangles {
        t.swap(1, 2);
    }
    let si = section_mesh(&inv, &SectionPlane::Elevation(1.0), Shape::Body);
    check_rings(&si);
    assert!(close(si.area(), want, 1e-12));
}

// ---- random planes --------------------------------------------------------------------

fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    rng.range(lo, hi)
}

/// Length of the part of segment a-b inside the rectangle (Liang-Barsky).
fn clipped_length(a: [f64; 2], b: [f64; 2], (x0, x1, y0, y1): (f64, f64, f64, f64)) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d[0], a[0] - x0),
        (d[0], x1 - a[0]),
        (-d[1], a[1] - y0),
        (d[1], y1 - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return 0.0;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t1 - t0).max(0.0) * d[0].hypot(d[1])
}

/// A convex polygon clipped to a x + b y <= c (Sutherland-Hodgman).
fn clip_convex(poly: &[[f64; 2]], a: f64, b: f64, c: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let f = |p: [f64; 2]| a * p[0] + b * p[1] - c;
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0) != (fq < 0.0) && fp != fq {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

#[test]
fn random_vertical_planes_through_curved_slabs_match_analytic_areas() {
    let rect = (0.0, 100.0, 0.0, 60.0);
    let h = 1.5;
    let f = |x: f64, y: f64| 20.0 + 8.0 * (x / 17.0).sin() * (y / 11.0).cos() + 0.1 * x;
    let m = slab(&f, h, rect, (24, 15));
    let mut rng = Rng::new(7);
    for round in 0..300 {
        let (from, to) = if round % 3 == 0 {
            // Through grid vertices exactly.
            let g = |rng: &mut Rng, n: usize, lo: f64, hi: f64| {
                lo + (hi - lo) * rng.below(n + 1) as f64 / n as f64
            };
            (
                [g(&mut rng, 24, 0.0, 100.0), g(&mut rng, 15, 0.0, 60.0)],
                [g(&mut rng, 24, 0.0, 100.0), g(&mut rng, 15, 0.0, 60.0)],
            )
        } else {
            (
                [
                    uniform(&mut rng, -30.0, 130.0),
                    uniform(&mut rng, -30.0, 90.0),
                ],
                [
                    uniform(&mut rng, -30.0, 130.0),
                    uniform(&mut rng, -30.0, 90.0),
                ],
            )
        };
        if from == to {
            continue;
        }
        let plane = SectionPlane::Vertical { from, to };
        let s = section_mesh(&m, &plane, Shape::Body);
        check_rings(&s);
        let mut want = 2.0 * h * clipped_length(from, to, rect);
        // A line along a wall: the limit from its left, the wall or nothing.
        let left = [from[1] - to[1], to[0] - from[0]];
        for (on_wall, inward) in [
            (from[0] == 0.0 && to[0] == 0.0, left[0] > 0.0),
            (from[0] == 100.0 && to[0] == 100.0, left[0] < 0.0),
            (from[1] == 0.0 && to[1] == 0.0, left[1] > 0.0),
            (from[1] == 60.0 && to[1] == 60.0, left[1] < 0.0),
        ] {
            if on_wall && !inward {
                want = 0.0;
            }
        }
        assert!(
            close(s.area(), want, 1e-9),
            "round {round}: {from:?} -> {to:?}: {} vs {want}",
            s.area()
        );
        // Deterministic.
        assert_eq!(s, section_mesh(&m, &plane, Shape::Body));
    }
}

#[test]
fn random_horizontal_planes_through_tilted_slabs_match_analytic_areas() {
    let rect = (0.0, 100.0, 0.0, 60.0);
    let mut rng = Rng::new(11);
    for round in 0..40 {
        let (a, b, c) = (
            uniform(&mut rng, -0.6, 0.6),
            uniform(&mut rng, -0.6, 0.6),
            uniform(&mut rng, 10.0, 30.0),
        );
        let h = uniform(&mut rng, 0.5, 4.0);
        let f = move |x: f64, y: f64| a * x + b * y + c;
        let m = slab(&f, h, rect, (10, 6));
        for k in 0..10 {
            let z = if k % 2 == 0 {
                // The z of a vertex of the mesh: exactly through it.
                m.positions[rng.below(m.positions.len())][2]
            } else {
                uniform(&mut rng, c - 80.0, c + 80.0)
            };
            let s = section_mesh(&m, &SectionPlane::Elevation(z), Shape::Body);
            check_rings(&s);
            // {(x, y) in rect : z - h <= a x + b y + c <= z + h}
            let r = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]];
            let r = clip_convex(&r, a, b, z + h - c);
            let r = clip_convex(&r, -a, -b, -(z - h - c));
            let want = if r.len() >= 3 { ring_area(&r) } else { 0.0 };
            assert!(
                (s.area() - want).abs() <= 1e-9 * 6000.0,
                "round {round}.{k}: z {z}: {} vs {want}",
                s.area()
            );
        }
    }
}

#[test]
fn random_horizontal_planes_through_curved_slabs_give_closed_rings() {
    let rect = (0.0, 100.0, 0.0, 60.0);
    let f = |x: f64, y: f64| 8.0 * (x / 13.0).sin() * (y / 9.0).cos();
    let m = slab(&f, 1.0, rect, (30, 20));
    let mut rng = Rng::new(3);
    for k in 0..100 {
        let z = if k % 2 == 0 {
            m.positions[rng.below(m.positions.len())][2]
        } else {
            uniform(&mut rng, -10.0, 10.0)
        };
        let s = section_mesh(&m, &SectionPlane::Elevation(z), Shape::Body);
        check_rings(&s);
        let a = s.area();
        assert!((0.0..=6000.0 + 1e-6).contains(&a), "z {z}: {a}");
    }
}

// ---- open surfaces ------------------------------------------------------------------

#[test]
fn open_surfaces_give_polylines() {
    let rect = (0.0, 100.0, 0.0, 60.0);
    let tilted = sheet(&|x, y| 0.2 * x + 0.1 * y, rect, (10, 6));
    // A plan cut across it: one open trace from edge to edge.
    let s = section_mesh(&tilted, &SectionPlane::Elevation(10.0), Shape::Surface);
    assert!(s.polygons.is_empty());
    assert_eq!(s.polylines.len(), 1);
    let l = &s.polylines[0];
    assert!(!l.closed);
    for p in &l.points {
        assert!(close(0.2 * p[0] + 0.1 * p[1], 10.0, 1e-12), "{p:?}");
    }
    // From y = 0 (x = 50) to x = 20 (y = 60): the length of that line.
    assert!(close(l.length(), 30.0f64.hypot(60.0), 1e-12));
    // A vertical cut, clipped at the line's end.
    let s = section_mesh(
        &tilted,
        &SectionPlane::Vertical {
            from: [-10.0, 30.0],
            to: [50.0, 30.0],
        },
        Shape::Surface,
    );
    assert_eq!(s.polylines.len(), 1);
    let l = &s.polylines[0];
    let us: Vec<f64> = l.points.iter().map(|p| p[0]).collect();
    let (umin, umax) = (
        us.iter().copied().fold(f64::INFINITY, f64::min),
        us.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    assert_eq!((umin, umax), (10.0, 60.0));
    for p in &l.points {
        // z = 0.2 x + 3 with x = u - 10.
        assert!(close(p[1], 0.2 * (p[0] - 10.0) + 3.0, 1e-12), "{p:?}");
    }
    // A dome cut near its top: one closed trace.
    let dome = sheet(
        &|x, y| 10.0 - ((x - 50.0).powi(2) + (y - 30.0).powi(2)) / 100.0,
        rect,
        (20, 12),
    );
    let s = section_mesh(&dome, &SectionPlane::Elevation(6.0), Shape::Surface);
    assert_eq!(s.polylines.len(), 1);
    assert!(s.polylines[0].closed);
    // A plane through vertices of the sheet (z = 0.2 x + 0.1 y = 4 at (20, 0), (10, 20), (0, 40)).
    let s = section_mesh(&tilted, &SectionPlane::Elevation(4.0), Shape::Surface);
    assert_eq!(s.polylines.len(), 1);
    let l = &s.polylines[0];
    let mut pts: Vec<_> = l.points.iter().map(|p| p.map(f64::to_bits)).collect();
    let n = pts.len();
    pts.sort();
    pts.dedup();
    assert_eq!(pts.len(), n, "a trace visits a point twice: {l:?}");
}

// ---- predicates and determinism -------------------------------------------------------

#[test]
fn orientation_is_exact() {
    // Points on a line that floating point evaluation gets wrong.
    let a = [0.5, 0.5];
    let b = [12.0, 12.0];
    let mut rng = Rng::new(5);
    for _ in 0..1000 {
        let t = uniform(&mut rng, 0.0, 1.0);
        let x = 0.5 + t;
        let c = [x, x];
        assert_eq!(orient2d(a, b, c), 0.0);
        let above = [x, f64::from_bits(x.to_bits() + 1)];
        assert!(orient2d(a, b, above) > 0.0);
        let below = [x, f64::from_bits(x.to_bits() - 1)];
        assert!(orient2d(a, b, below) < 0.0);
    }
}

#[test]
fn sections_are_deterministic_and_do_not_depend_on_vertex_rotation() {
    let m = annulus(&circle(10.0, 20), &circle(5.0, 20), 0.0, 3.0);
    let plane = SectionPlane::Vertical {
        from: [-11.0, -3.0],
        to: [12.0, 4.0],
    };
    let a = section_mesh(&m, &plane, Shape::Body);
    assert_eq!(a, section_mesh(&m, &plane, Shape::Body));
    let mut r = m.clone();
    for t in &mut r.triangles {
        t.rotate_left(1);
    }
    let b = section_mesh(&r, &plane, Shape::Body);
    check_rings(&b);
    assert_eq!(a.area(), b.area());
    assert_eq!(a.polygons.len(), b.polygons.len());
    // Degenerate input never panics.
    let mut bad = m.clone();
    bad.triangles.push([0, 0, 1]);
    bad.triangles.push([0, 1, 10_000]);
    bad.positions.push([f64::NAN, 0.0, 0.0]);
    let _ = section_mesh(&bad, &plane, Shape::Body);
    let _ = section_mesh(
        &m,
        &SectionPlane::Vertical {
            from: [1.0, 1.0],
            to: [1.0, 1.0],
        },
        Shape::Body,
    );
    let _ = section_mesh(&m, &SectionPlane::Elevation(f64::NAN), Shape::Body);
}
