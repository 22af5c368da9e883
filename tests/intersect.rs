//! Intersection and gap queries: exact triangle tests against an independent
//! integer separating-axis reference, distances against sampling refined by
//! projected gradient, the BVH pair query against brute force, and whole
//! meshes (boxes, tilted slabs) with known answers.

use faultline::geometry::aabb::Aabb;
use faultline::geometry::bvh::{triangle_box, Bvh};
use faultline::geometry::intersect::{
    first_contact, first_contact_deferring, meshes_meet, Meeting,
};
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::triangle::{triangle_distance, triangles_intersect};

mod common;
use common::vec3::{add, dist, dot, scale, sub, unit, P};
use common::xorshift::Rng;

fn mesh(positions: Vec<P>, triangles: Vec<[u32; 3]>) -> TriMesh {
    let normals = vec![[0.0, 0.0, 1.0]; positions.len()];
    TriMesh {
        positions,
        normals,
        triangles,
    }
}

/// A closed box, outward counter-clockwise.
fn cuboid(lo: P, hi: P) -> TriMesh {
    let c = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let tris = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    mesh((0..8).map(c).collect(), tris)
}

fn meet(a: &TriMesh, b: &TriMesh, within: Option<Aabb>) -> Meeting {
    meshes_meet(a, &Bvh::new(a), b, &Bvh::new(b), within)
}

#[test]
fn crossing_boxes_meet() {
    let a = cuboid([0.0, 0.0, 0.0], [4.0, 1.0, 1.0]);
    let b = cuboid([1.5, -2.0, -0.5], [2.5, 3.0, 0.5]);
    match meet(&a, &b, None) {
        Meeting::Intersect { segments, point } => {
            assert!(segments > 0);
            // The representative point is in both (closed) boxes.
            let (lo, hi) = ([1.5, 0.0, 0.0], [2.5, 1.0, 0.5]);
            assert!(
                (0..3).all(|k| point[k] >= lo[k] - 1e-12 && point[k] <= hi[k] + 1e-12),
                "{point:?}"
            );
        }
        m => panic!("expected a crossing, got {m:?}"),
    }
}

#[test]
fn boxes_apart_give_the_exact_gap() {
    for origin in [[0.0, 0.0, 0.0], [412_000.0, 2_512_000.0, -300.0]] {
        let a = cuboid(origin, add(origin, [1.0, 1.0, 1.0]));
        for (axis, gap) in [(0, 0.75), (1, 2.5), (2, 0.125)] {
            let mut lo = add(origin, [0.25, 0.25, 0.25]);
            lo[axis] = origin[axis] + 1.0 + gap;
            let hi = add(lo, [0.5, 0.5, 0.5]);
            let b = cuboid(lo, hi);
            match meet(&a, &b, None) {
                Meeting::Apart {
                    gap: g,
                    a: pa,
                    b: pb,
                } => {
                    assert_eq!(g, gap, "axis {axis} at {origin:?}");
                    assert_eq!(pa[axis], origin[axis] + 1.0);
                    assert_eq!(pb[axis], lo[axis]);
                    assert_eq!(dist(pa, pb), gap);
                }
                m => panic!("expected apart, got {m:?}"),
            }
            // Symmetric.
            match meet(&b, &a, None) {
                Meeting::Apart { gap: g, .. } => assert_eq!(g, gap),
                m => panic!("expected apart, got {m:?}"),
            }
        }
    }
}

/// The rule: closed sets, so bodies that share (part of) a face meet.
#[test]
fn boxes_touching_at_a_face_meet() {
    let a = cuboid([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    let b = cuboid([1.0, 0.0, 0.0], [2.0, 1.0, 1.0]);
    let c = cuboid([1.0, 0.5, 0.25], [2.0, 0.75, 3.0]);
    let d = cuboid([1.0, 1.0, 1.0], [2.0, 2.0, 2.0]); // one corner only
    for other in [&b, &c, &d] {
        match meet(&a, other, None) {
            Meeting::Intersect { point, .. } => assert!(point[0] == 1.0, "{point:?}"),
            m => panic!("touching boxes must meet, got {m:?}"),
        }
    }
    let e = cuboid([1.0 + 1e-12, 0.0, 0.0], [2.0, 1.0, 1.0]);
    assert!(matches!(meet(&a, &e, None), Meeting::Apart { gap, .. } if gap > 0.0 && gap < 2e-12));
}

// ---------------------------------------------------------------- reference

type I = [i128; 3];

fn isub(a: I, b: I) -> I {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn icross(a: I, b: I) -> I {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn idot(a: I, b: I) -> i128 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Separating axis test in exact integers for non-degenerate triangles: the
/// 17 axes (two normals, nine edge-edge crosses, six in-plane edge normals)
/// decide closed triangles, coplanar ones included.
fn sat_intersect(a: [I; 3], b: [I; 3]) -> bool {
    let ea = [0, 1, 2].map(|k| isub(a[(k + 1) % 3], a[k]));
    let eb = [0, 1, 2].map(|k| isub(b[(k + 1) % 3], b[k]));
    let (na, nb) = (icross(ea[0], ea[1]), icross(eb[0], eb[1]));
    let mut axes = vec![na, nb];
    for &x in &ea {
        for &y in &eb {
            axes.push(icross(x, y));
        }
        axes.push(icross(na, x));
    }
    for &y in &eb {
        axes.push(icross(nb, y));
    }
    !axes.iter().any(|&ax| {
        let pa = a.map(|p| idot(p, ax));
        let pb = b.map(|p| idot(p, ax));
        let (amin, amax) = (*pa.iter().min().unwrap(), *pa.iter().max().unwrap());
        let (bmin, bmax) = (*pb.iter().min().unwrap(), *pb.iter().max().unwrap());
        amax < bmin || bmax < amin
    })
}

fn random_int_triangle(rng: &mut Rng, r: i64) -> [I; 3] {
    loop {
        let t = [0; 3].map(|_| [0; 3].map(|_| rng.int(-r, r) as i128));
        let n = icross(isub(t[1], t[0]), isub(t[2], t[0]));
        if n != [0, 0, 0] {
            return t;
        }
    }
}

fn to_f(t: [I; 3], origin: P, unit: f64) -> [P; 3] {
    t.map(|p| [0, 1, 2].map(|k| origin[k] + p[k] as f64 * unit))
}

#[test]
fn triangle_test_matches_exact_reference() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut hits, mut coplanar) = (0, 0);
    // Small integer coordinates: many touching, coplanar and collinear cases.
    for n in 0..6000 {
        let r = if n % 2 == 0 { 2 } else { 5 };
        let (mut ia, mut ib) = (
            random_int_triangle(&mut rng, r),
            random_int_triangle(&mut rng, r),
        );
        if n % 4 == 1 {
            // Both in the plane z = x - 2y.
            for p in ia.iter_mut().chain(ib.iter_mut()) {
                p[2] = p[0] - 2 * p[1];
            }
            if [ia, ib]
                .iter()
                .any(|t| icross(isub(t[1], t[0]), isub(t[2], t[0])) == [0, 0, 0])
            {
                continue;
            }
        }
        let want = sat_intersect(ia, ib);
        hits += want as usize;
        let na = icross(isub(ia[1], ia[0]), isub(ia[2], ia[0]));
        coplanar += (0..3).all(|k| idot(na, isub(ib[k], ia[0])) == 0) as usize;
        // Exact at world coordinates and at a dyadic scale too.
        for (origin, u) in [([0.0; 3], 1.0), ([412_000.0, 2_512_000.0, -800.0], 0.125)] {
            let (a, b) = (to_f(ia, origin, u), to_f(ib, origin, u));
            assert_eq!(triangles_intersect(a, b), want, "{ia:?} {ib:?}");
            assert_eq!(triangles_intersect(b, a), want, "symmetry {ia:?} {ib:?}");
            let (ar, br) = ([a[1], a[2], a[0]], [b[2], b[1], b[0]]);
            assert_eq!(triangles_intersect(ar, br), want, "vertex order");
        }
    }
    assert!(hits > 600 && hits < 5400, "{hits} hits: a weak test");
    assert!(coplanar > 50, "only {coplanar} coplanar pairs");
}

/// Triangles in one axis plane (the caps of clipped bodies in a face of the
/// bounds) take a 2-D path; it must agree with the reference too, in each of
/// the three axis planes, at world coordinates, degenerate triangles included
/// (against their edges).
#[test]
fn triangles_in_one_axis_plane_match_the_reference() {
    let mut rng = Rng(0xC0FF_EE00_1234_5678);
    let mut hits = 0;
    for n in 0..3000 {
        let ax = n % 3;
        let r = if n % 2 == 0 { 2 } else { 6 };
        let (mut ia, mut ib) = (
            random_int_triangle(&mut rng, r),
            random_int_triangle(&mut rng, r),
        );
        for p in ia.iter_mut().chain(ib.iter_mut()) {
            p[ax] = 3;
        }
        let flat = |t: &[I; 3]| icross(isub(t[1], t[0]), isub(t[2], t[0])) == [0, 0, 0];
        if flat(&ia) || flat(&ib) {
            continue;
        }
        let want = sat_intersect(ia, ib);
        hits += want as usize;
        for (origin, u) in [([0.0; 3], 1.0), ([412_000.0, 2_512_000.0, -800.0], 0.125)] {
            let (a, b) = (to_f(ia, origin, u), to_f(ib, origin, u));
            assert_eq!(triangles_intersect(a, b), want, "{ia:?} {ib:?}");
            assert_eq!(triangles_intersect(b, a), want, "symmetry {ia:?} {ib:?}");
        }
    }
    assert!(hits > 300 && hits < 2700, "{hits} hits: a weak test");
    // A segment lying inside a triangle of its plane, and one beside it.
    let t = [[0.0, 0.0, 5.0], [4.0, 0.0, 5.0], [0.0, 4.0, 5.0]];
    let inside = [[1.0, 1.0, 5.0], [1.5, 1.0, 5.0], [2.0, 1.0, 5.0]];
    let beside = [[3.0, 3.0, 5.0], [3.5, 3.0, 5.0], [4.0, 3.0, 5.0]];
    assert!(triangles_intersect(inside, t));
    assert!(!triangles_intersect(beside, t));
}

/// A triangle in an axis plane against one on one side of it, touching it
/// at a corner, an edge or not at all (a cap against a clipped body's rim):
/// the 2-D path agrees with the reference.
#[test]
fn triangles_touching_an_axis_plane_match_the_reference() {
    let mut rng = Rng(0x5E_ED0F_CAB5);
    let (mut hits, mut touching) = (0, 0);
    for n in 0..6000 {
        let ax = n % 3;
        let r = if n % 2 == 0 { 2 } else { 5 };
        let (mut ia, mut ib) = (
            random_int_triangle(&mut rng, r),
            random_int_triangle(&mut rng, r),
        );
        for p in ia.iter_mut() {
            p[ax] = 0;
        }
        // `b` above the plane, some of its corners on it.
        let side = if n % 4 < 2 { 1 } else { -1 };
        for p in ib.iter_mut() {
            p[ax] = if rng.below(2) == 0 {
                0
            } else {
                side * rng.int(1, r) as i128
            };
        }
        let flat = |t: &[I; 3]| icross(isub(t[1], t[0]), isub(t[2], t[0])) == [0, 0, 0];
        if flat(&ia) || flat(&ib) {
            continue;
        }
        let on = ib.iter().filter(|p| p[ax] == 0).count();
        touching += (on > 0) as usize;
        let want = sat_intersect(ia, ib);
        hits += want as usize;
        for (origin, u) in [([0.0; 3], 1.0), ([412_000.0, 2_512_000.0, -800.0], 0.125)] {
            let (a, b) = (to_f(ia, origin, u), to_f(ib, origin, u));
            assert_eq!(triangles_intersect(a, b), want, "{ia:?} {ib:?}");
            assert_eq!(triangles_intersect(b, a), want, "symmetry {ia:?} {ib:?}");
        }
    }
    assert!(
        hits > 500 && touching > 4000,
        "{hits} hits, {touching} touching: a weak test"
    );
}

/// Deferring some pairs in one traversal gives what two traversals give.
#[test]
fn deferring_is_two_passes_in_one() {
    let mut rng = Rng(99);
    let mut found = 0;
    for (na, nb, size) in [(300, 300, 1.0), (50, 400, 2.0), (400, 400, 0.3)] {
        let (a, b) = (soup(&mut rng, na, size), soup(&mut rng, nb, size));
        let (ba, bb) = (Bvh::new(&a), Bvh::new(&b));
        for m in [2, 3, 7] {
            let later = |i: u32, j: u32| (i + 2 * j) % m != 0;
            let two = first_contact(&a, &ba, &b, &bb, later)
                .or_else(|| first_contact(&a, &ba, &b, &bb, |i, j| !later(i, j)));
            assert_eq!(first_contact_deferring(&a, &ba, &b, &bb, later), two);
            found += two.is_some() as usize;
        }
    }
    assert!(found >= 6, "only {found} contacts: a weak test");
}

#[test]
fn first_contact_agrees_with_meshes_meet() {
    let a = cuboid([0.0, 0.0, 0.0], [4.0, 1.0, 1.0]);
    let cases = [
        cuboid([1.5, -2.0, -0.5], [2.5, 3.0, 0.5]),
        cuboid([4.0, 0.0, 0.0], [5.0, 1.0, 1.0]),
        cuboid([5.0, 0.0, 0.0], [6.0, 1.0, 1.0]),
    ];
    for b in &cases {
        let (ba, bb) = (Bvh::new(&a), Bvh::new(b));
        let got = first_contact(&a, &ba, b, &bb, |_, _| false);
        match meshes_meet(&a, &ba, b, &bb, None) {
            Meeting::Intersect { .. } => {
                let (i, j, p) = got.expect("they meet");
                let t =
                    |m: &TriMesh, k: u32| m.triangles[k as usize].map(|v| m.positions[v as usize]);
                assert!(triangles_intersect(t(&a, i), t(b, j)));
                // The point lies in both closed boxes.
                for m in [&a, b] {
                    let bx = Aabb::of_points(&m.positions);
                    assert!((0..3).all(|k| bx.min[k] - 1e-9 <= p[k] && p[k] <= bx.max[k] + 1e-9));
                }
                // The same answer every time, and nothing when every pair is skipped.
                assert_eq!(first_contact(&a, &ba, b, &bb, |_, _| false), got);
                assert_eq!(first_contact(&a, &ba, b, &bb, |_, _| true), None);
            }
            Meeting::Apart { .. } => assert_eq!(got, None),
        }
    }
}

#[test]
fn closest_pair_with_slack_is_within_the_slack() {
    let mut rng = Rng(4242);
    for slack in [0.0, 0.01, 0.3] {
        let a = soup(&mut rng, 300, 1.0);
        let mut b = soup(&mut rng, 200, 1.0);
        b.positions.iter_mut().for_each(|p| p[2] += 12.0);
        let (ba, bb) = (Bvh::new(&a), Bvh::new(&b));
        let exact = ba.closest_pair(&a, &bb, &b, None).unwrap().distance;
        for relative in [0.0, 0.05] {
            let c = ba
                .closest_pair_within(&a, &bb, &b, None, slack, relative)
                .unwrap();
            let bound = slack.max(relative * c.distance);
            assert!(c.distance >= exact && c.distance <= exact + bound + 1e-12);
            assert!((dist(c.on_a, c.on_b) - c.distance).abs() < 1e-9);
        }
    }
}

#[test]
fn degenerate_triangles_are_their_segments() {
    let seg = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let t = [[1.0, -1.0, -1.0], [1.0, 1.0, -1.0], [1.0, 0.0, 1.0]];
    assert!(triangles_intersect(seg, t));
    let t2 = [[3.0, -1.0, -1.0], [3.0, 1.0, -1.0], [3.0, 0.0, 1.0]];
    assert!(!triangles_intersect(seg, t2));
    let point = [[1.0, 0.0, 0.0]; 3];
    assert!(triangles_intersect(point, seg));
    assert!(triangles_intersect(point, t));
    assert!(!triangles_intersect([[1.0, 0.0, 1e-300]; 3], seg));
    let (d, _, _) = triangle_distance(seg, t2);
    assert_eq!(d, 1.0);
}

// ---------------------------------------------------------------- distance

/// Projection onto the probability simplex.
fn project_simplex(v: [f64; 3]) -> [f64; 3] {
    let mut u = v;
    u.sort_by(|a, b| b.total_cmp(a));
    let (mut css, mut theta) = (0.0, 0.0);
    for (k, &x) in u.iter().enumerate() {
        css += x;
        let t = (css - 1.0) / (k + 1) as f64;
        if x - t > 0.0 {
            theta = t;
        }
    }
    v.map(|x| (x - theta).max(0.0))
}

fn combo(t: &[P; 3], w: [f64; 3]) -> P {
    add(add(scale(t[0], w[0]), scale(t[1], w[1])), scale(t[2], w[2]))
}

/// Reference distance: the best of a dense barycentric sampling, refined by
/// accelerated projected gradient on |A alpha - B beta|^2 (convex).
fn reference_distance(a: &[P; 3], b: &[P; 3]) -> f64 {
    let n = 12;
    let samples: Vec<[f64; 3]> = (0..=n)
        .flat_map(|i| (0..=n - i).map(move |j| [i, j, n - i - j].map(|x| x as f64 / n as f64)))
        .collect();
    let (mut best, mut wa, mut wb) = (f64::INFINITY, samples[0], samples[0]);
    for &x in &samples {
        let p = combo(a, x);
        for &y in &samples {
            let d = dist(p, combo(b, y));
            if d < best {
                (best, wa, wb) = (d, x, y);
            }
        }
    }
    let lip = 2.0 * (a.iter().chain(b).map(|p| dot(*p, *p)).sum::<f64>());
    let (mut ya, mut yb, mut t) = (wa, wb, 1.0f64);
    for _ in 0..4000 {
        let r = sub(combo(a, ya), combo(b, yb));
        let ga = a.map(|p| 2.0 * dot(p, r));
        let gb = b.map(|p| -2.0 * dot(p, r));
        let na = project_simplex([0, 1, 2].map(|k| ya[k] - ga[k] / lip));
        let nb = project_simplex([0, 1, 2].map(|k| yb[k] - gb[k] / lip));
        let t1 = (1.0 + (1.0 + 4.0 * t * t).sqrt()) / 2.0;
        let m = (t - 1.0) / t1;
        ya = [0, 1, 2].map(|k| (na[k] + m * (na[k] - wa[k])).max(0.0));
        yb = [0, 1, 2].map(|k| (nb[k] + m * (nb[k] - wb[k])).max(0.0));
        let (sa, sb) = (ya.iter().sum::<f64>(), yb.iter().sum::<f64>());
        ya = ya.map(|x| x / sa);
        yb = yb.map(|x| x / sb);
        (wa, wb, t) = (na, nb, t1);
        best = best.min(dist(combo(a, wa), combo(b, wb)));
    }
    best
}

/// Barycentric residual: how far `p` is from the closed triangle, roughly.
fn on_triangle(p: P, t: &[P; 3]) -> bool {
    reference_distance(&[p, p, p], t) < 1e-9
}

#[test]
fn triangle_distance_matches_sampling() {
    let mut rng = Rng(12345);
    let mut apart = 0;
    for n in 0..150 {
        let spread = if n % 3 == 0 { 0.6 } else { 1.5 };
        let mut tri = |off: f64| [0; 3].map(|_| [0; 3].map(|_| off + spread * rng.unit()));
        let (a, b) = (tri(0.0), tri(0.3));
        let (d, pa, pb) = triangle_distance(a, b);
        let meets = triangles_intersect(a, b);
        assert_eq!(d == 0.0, meets, "0 iff they meet: {a:?} {b:?}");
        assert_eq!(triangle_distance(b, a).0, d, "symmetric");
        let r = reference_distance(&a, &b);
        assert!(d <= r + 1e-12, "above a sampled distance: {d} > {r}");
        assert!(
            (d - r).abs() <= 1e-6,
            "{d} vs reference {r} for {a:?} {b:?}"
        );
        assert!((dist(pa, pb) - d).abs() <= 1e-12);
        if n < 40 {
            assert!(on_triangle(pa, &a) && on_triangle(pb, &b));
        }
        apart += !meets as usize;
    }
    assert!(apart > 30 && apart < 140, "{apart} apart");
}

// ---------------------------------------------------------------- bvh

fn soup(rng: &mut Rng, n: usize, size: f64) -> TriMesh {
    let mut pos = Vec::new();
    for _ in 0..n {
        let c = [0; 3].map(|_| 10.0 * rng.unit());
        for _ in 0..3 {
            pos.push(add(c, [0; 3].map(|_| size * (rng.unit() - 0.5))));
        }
    }
    let tris = (0..n as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    mesh(pos, tris)
}

#[test]
fn bvh_pairs_are_the_brute_force_box_pairs() {
    let mut rng = Rng(777);
    for (na, nb, size) in [(1, 1, 1.0), (7, 300, 1.5), (500, 400, 1.0), (64, 65, 4.0)] {
        let (a, b) = (soup(&mut rng, na, size), soup(&mut rng, nb, size));
        let (ba, bb) = (Bvh::new(&a), Bvh::new(&b));
        let mut got = Vec::new();
        ba.overlapping_pairs(&a, &bb, &b, |i, j| got.push((i, j)));
        let boxes = |m: &TriMesh| -> Vec<Aabb> {
            m.triangles
                .iter()
                .map(|t| Aabb::of_points(&t.map(|v| m.positions[v as usize])))
                .collect()
        };
        let (xa, xb) = (boxes(&a), boxes(&b));
        let mut want = Vec::new();
        for (i, x) in xa.iter().enumerate() {
            for (j, y) in xb.iter().enumerate() {
                if x.overlaps(y) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        let n = got.len();
        got.sort_unstable();
        got.dedup();
        assert_eq!(got.len(), n, "a pair visited twice");
        assert_eq!(got, want, "{na} x {nb}");
        // Restricted to a box: exactly the pairs whose triangle boxes meet it.
        let w = Aabb {
            min: [2.0, 3.0, 0.0],
            max: [6.0, 5.5, 7.0],
        };
        let mut got_w = Vec::new();
        ba.overlapping_pairs_within(&a, &bb, &b, Some(w), |i, j| got_w.push((i, j)));
        got_w.sort_unstable();
        let want_w: Vec<_> = want
            .iter()
            .copied()
            .filter(|&(i, j)| xa[i as usize].overlaps(&w) && xb[j as usize].overlaps(&w))
            .collect();
        assert_eq!(got_w, want_w);
        // The closest pair agrees with brute force over triangle distances.
        let c = ba.closest_pair(&a, &bb, &b, None).unwrap();
        let brute = (0..na)
            .flat_map(|i| (0..nb).map(move |j| (i, j)))
            .map(|(i, j)| {
                let t = |m: &TriMesh, k: usize| m.triangles[k].map(|v| m.positions[v as usize]);
                triangle_distance(t(&a, i), t(&b, j)).0
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(c.distance, brute);
        // Deterministic structure.
        assert_eq!(Bvh::new(&a), ba);
        assert!(ba.root().unwrap().overlaps(&Aabb::of_points(&a.positions)));
    }
    let empty = TriMesh::default();
    let be = Bvh::new(&empty);
    assert!(be.root().is_none());
    let one = soup(&mut rng, 3, 1.0);
    Bvh::new(&one).overlapping_pairs(&one, &be, &empty, |_, _| {
        panic!("no pairs with an empty tree")
    });
    assert_eq!(
        meet(&one, &empty, None),
        Meeting::Apart {
            gap: f64::INFINITY,
            a: [f64::INFINITY; 3],
            b: [f64::INFINITY; 3]
        }
    );
}

// ---------------------------------------------------------------- slabs

/// A closed slab: the planar sheet `origin + s u + t v` (s, t in [0, 1],
/// `n x m` cells) offset by `+-thickness / 2` along the unit normal, closed by
/// four side strips. Outward counter-clockwise when u x v is along the normal.
fn slab(origin: P, u: P, v: P, n: usize, m: usize, thickness: f64) -> TriMesh {
    let nrm = {
        let c = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        unit(c)
    };
    let h = thickness / 2.0;
    let mut pos = Vec::new();
    for side in [h, -h] {
        for i in 0..=n {
            for j in 0..=m {
                let p = add(
                    origin,
                    add(scale(u, i as f64 / n as f64), scale(v, j as f64 / m as f64)),
                );
                pos.push(add(p, scale(nrm, side)));
            }
        }
    }
    let id = |s: usize, i: usize, j: usize| (s * (n + 1) * (m + 1) + i * (m + 1) + j) as u32;
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (
                id(0, i, j),
                id(0, i + 1, j),
                id(0, i + 1, j + 1),
                id(0, i, j + 1),
            );
            tris.extend([[a, b, c], [a, c, d]]);
            let (a, b, c, d) = (
                id(1, i, j),
                id(1, i + 1, j),
                id(1, i + 1, j + 1),
                id(1, i, j + 1),
            );
            tris.extend([[a, c, b], [a, d, c]]);
        }
    }
    // The rim, walked once around (counter-clockwise seen along the normal).
    let mut rim = Vec::new();
    rim.extend((0..n).map(|i| (i, 0)));
    rim.extend((0..m).map(|j| (n, j)));
    rim.extend((1..=n).rev().map(|i| (i, m)));
    rim.extend((1..=m).rev().map(|j| (0, j)));
    for k in 0..rim.len() {
        let (p, q) = (rim[k], rim[(k + 1) % rim.len()]);
        let (up, uq) = (id(0, p.0, p.1), id(0, q.0, q.1));
        let (dp, dq) = (id(1, p.0, p.1), id(1, q.0, q.1));
        tris.extend([[up, dp, dq], [up, dq, uq]]);
    }
    mesh(pos, tris)
}

#[test]
fn slab_builder_is_closed() {
    let s = slab([0.0; 3], [3.0, 0.0, 0.5], [0.0, 2.0, 0.25], 5, 4, 0.5);
    assert!(s.topology().is_closed_manifold(), "{:?}", s.topology());
    // Volume of a parallelepiped of base |u x v| and height 0.5.
    let base = dot([-1.0, -0.75, 6.0], [-1.0, -0.75, 6.0]).sqrt();
    assert!((s.volume() - 0.5 * base).abs() < 1e-9, "{}", s.volume());
}

#[test]
fn tilted_slabs_cross_at_their_line() {
    let origin = [412_000.0, 2_512_000.0, 150.0];
    // Slab A: mid-plane through `origin` dipping along x.
    let (ua, va) = ([400.0, 0.0, 80.0], [0.0, 300.0, 0.0]);
    let oa = sub(origin, [200.0, 150.0, 40.0]);
    let na = unit([-80.0, 0.0, 400.0]);
    // Slab B: steep, striking along x, mid-plane through `origin` as well.
    let (ub, vb) = ([300.0, 0.0, 0.0], [0.0, 60.0, 250.0]);
    let ob = sub(origin, [150.0, 30.0, 125.0]);
    let nb = unit([0.0, -250.0 * 300.0, 60.0 * 300.0]);
    let (ta, tb) = (6.0, 10.0);
    let a = slab(oa, ua, va, 40, 30, ta);
    let b = slab(ob, ub, vb, 30, 12, tb);
    let (ba, bb) = (Bvh::new(&a), Bvh::new(&b));
    let line_dir = unit([
        na[1] * nb[2] - na[2] * nb[1],
        na[2] * nb[0] - na[0] * nb[2],
        na[0] * nb[1] - na[1] * nb[0],
    ]);
    let m = meshes_meet(&a, &ba, &b, &bb, None);
    let Meeting::Intersect { segments, point } = m else {
        panic!("slabs must cross: {m:?}")
    };
    assert!(segments > 100, "{segments}");
    // The point lies in both closed slabs (so next to the crossing line).
    let rel = sub(point, origin);
    assert!(dot(rel, na).abs() <= ta / 2.0 + 1e-6, "{rel:?}");
    assert!(dot(rel, nb).abs() <= tb / 2.0 + 1e-6, "{rel:?}");
    // Boxes around points of the line meet; a box away from it does not,
    // and its gap is positive.
    for s in [-100.0, 0.0, 80.0] {
        let c = add(origin, scale(line_dir, s));
        let w = Aabb {
            min: sub(c, [20.0; 3]),
            max: add(c, [20.0; 3]),
        };
        assert!(matches!(
            meshes_meet(&a, &ba, &b, &bb, Some(w)),
            Meeting::Intersect { .. }
        ));
    }
    // A box holding parts of both slabs, 40 away from the line on the side
    // where they part at an acute angle, does not contain the crossing.
    let cross = |x: P, y: P| {
        [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ]
    };
    let da = cross(line_dir, na);
    let mut db = cross(line_dir, nb);
    if dot(da, db) < 0.0 {
        db = scale(db, -1.0);
    }
    let (p, q) = (add(origin, scale(da, 40.0)), add(origin, scale(db, 40.0)));
    let w = Aabb::of_points(&[p, q]);
    let w = Aabb {
        min: sub(w.min, [3.0; 3]),
        max: add(w.max, [3.0; 3]),
    };
    match meshes_meet(&a, &ba, &b, &bb, Some(w)) {
        Meeting::Apart { gap, .. } => {
            assert!(gap > 0.0 && gap < dist(p, q), "{gap}")
        }
        m => panic!("expected apart in {w:?}, got {m:?}"),
    }
    // Determinism: the same answer again, from rebuilt trees, and with the
    // triangles listed in reverse order (the point is traversal independent).
    assert_eq!(meshes_meet(&a, &Bvh::new(&a), &b, &Bvh::new(&b), None), m);
    let mut ra = a.clone();
    ra.triangles.reverse();
    assert_eq!(meet(&ra, &b, None), m);
    match meet(&b, &a, None) {
        Meeting::Intersect { segments: s2, .. } => assert_eq!(s2, segments),
        m => panic!("{m:?}"),
    }
}

#[test]
fn parallel_slabs_apart_by_their_offset() {
    let origin = [412_000.0, 2_512_000.0, 150.0];
    let (u, v) = ([400.0, 0.0, 80.0], [0.0, 300.0, 30.0]);
    let c = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let n = unit(c);
    let a = slab(origin, u, v, 20, 15, 4.0);
    // Offset 20 along the normal; thicknesses 4 and 6 leave a gap of 15, and
    // shifted in-plane so that the rims do not line up.
    let ob = add(add(origin, scale(n, 20.0)), scale(u, 0.3));
    let b = slab(ob, u, v, 17, 11, 6.0);
    match meet(&a, &b, None) {
        Meeting::Apart { gap, a: pa, b: pb } => {
            assert!((gap - 15.0).abs() < 1e-8, "{gap}");
            assert!((dot(sub(pb, pa), n) - 15.0).abs() < 1e-8);
        }
        m => panic!("expected apart, got {m:?}"),
    }
}

/// The plain median split (centres compared as floats) that [`Bvh::new`]
/// must reproduce node for node: the traversal order, and so which contact
/// or closest pair the consistency warnings print, follows the tree.
fn reference_tree(m: &TriMesh) -> (Vec<(u32, u32)>, Vec<u32>) {
    #[derive(Clone, Copy)]
    struct Item {
        c: P,
        t: u32,
    }
    fn build(nodes: &mut Vec<(u32, u32)>, node: usize, lo: usize, items: &mut [Item]) {
        if items.len() <= faultline::geometry::bvh::LEAF_SIZE {
            nodes[node] = (lo as u32, items.len() as u32);
            return;
        }
        let (mut clo, mut chi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for it in items.iter() {
            for k in 0..3 {
                clo[k] = clo[k].min(it.c[k]);
                chi[k] = chi[k].max(it.c[k]);
            }
        }
        let e = [0, 1, 2].map(|k| chi[k] - clo[k]);
        let axis = if e[0] >= e[1] && e[0] >= e[2] {
            0
        } else if e[1] >= e[2] {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |x, y| {
            x.c[axis].total_cmp(&y.c[axis]).then(x.t.cmp(&y.t))
        });
        let first = nodes.len();
        nodes.push((0, 0));
        nodes.push((0, 0));
        nodes[node] = (first as u32, 0);
        let (left, right) = items.split_at_mut(mid);
        build(nodes, first, lo, left);
        build(nodes, first + 1, lo + mid, right);
    }
    let mut items: Vec<Item> = (0..m.triangles.len() as u32)
        .map(|t| {
            let b = Aabb::of_points(&m.triangles[t as usize].map(|v| m.positions[v as usize]));
            Item {
                c: [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k])),
                t,
            }
        })
        .collect();
    let mut nodes = vec![(0, 0)];
    build(&mut nodes, 0, 0, &mut items);
    (nodes, items.iter().map(|i| i.t).collect())
}

#[test]
fn bvh_is_the_plain_median_split() {
    let mut rng = Rng(4242);
    let mut meshes = vec![
        soup(&mut rng, 1, 1.0),
        soup(&mut rng, 5, 1.0),
        soup(&mut rng, 3000, 0.5),
        // Many equal centres and coordinates: ties everywhere.
        slab([0.0; 3], [40.0, 0.0, 0.0], [0.0, 0.0, 30.0], 40, 30, 1.0),
        slab(
            [412_000.0, 2_512_000.0, -50.0],
            [300.0, 80.0, 0.0],
            [10.0, -40.0, 200.0],
            57,
            33,
            2.5,
        ),
    ];
    // Rounded soup: coinciding centres, and a signed zero.
    let mut r = soup(&mut rng, 2000, 2.0);
    for p in &mut r.positions {
        *p = p.map(|x| (x - 5.0).round());
    }
    meshes.push(r);
    for m in &meshes {
        let b = Bvh::new(m);
        let (nodes, order) = reference_tree(m);
        assert_eq!(b.order, order);
        let got: Vec<(u32, u32)> = b.nodes.iter().map(|n| (n.first, n.count)).collect();
        assert_eq!(got, nodes);
    }
}

/// The closest-pair search with box bounds alone, as it was before slabs
/// and triangle frames: the pruning they add must not change any answer
/// (the W0702 numbers follow it), with or without slack.
fn reference_closest(
    ta: &Bvh,
    a: &TriMesh,
    tb: &Bvh,
    b: &TriMesh,
    slack: f64,
    relative: f64,
) -> Option<faultline::geometry::bvh::Closest> {
    use faultline::geometry::bvh::Closest;
    let tri = |m: &TriMesh, t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
    let leaf = |t: &Bvh, n: &faultline::geometry::bvh::Node| {
        t.order[n.first as usize..(n.first + n.count) as usize].to_vec()
    };
    let half_area = |b: &Aabb| {
        let e = [0, 1, 2].map(|k| b.max[k] - b.min[k]);
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    };
    let (mut best, mut best2): (Option<Closest>, f64) = (None, f64::INFINITY);
    let mut stack = vec![(0u32, 0u32, ta.nodes[0].bbox.distance2(&tb.nodes[0].bbox))];
    while let Some((i, j, lb)) = stack.pop() {
        if lb > best2 {
            continue;
        }
        let (na, nb) = (&ta.nodes[i as usize], &tb.nodes[j as usize]);
        let split_a = match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => {
                for x in leaf(ta, na) {
                    for y in leaf(tb, nb) {
                        if triangle_box(a, x).distance2(&triangle_box(b, y)) > best2 {
                            continue;
                        }
                        let (d, p, q) = triangle_distance(tri(a, x), tri(b, y));
                        if best.is_none_or(|c| d < c.distance) {
                            best2 = (d - slack.max(relative * d)).max(0.0).powi(2);
                            best = Some(Closest {
                                distance: d,
                                tri_a: x,
                                tri_b: y,
                                on_a: p,
                                on_b: q,
                            });
                        }
                    }
                }
                continue;
            }
            (false, true) => true,
            (true, false) => false,
            (false, false) => half_area(&na.bbox) >= half_area(&nb.bbox),
        };
        let kids = if split_a {
            [(na.first, j), (na.first + 1, j)]
        } else {
            [(i, nb.first), (i, nb.first + 1)]
        };
        let bound = |(x, y): (u32, u32)| {
            ta.nodes[x as usize]
                .bbox
                .distance2(&tb.nodes[y as usize].bbox)
        };
        let (l0, l1) = (bound(kids[0]), bound(kids[1]));
        if l1 < l0 {
            stack.push((kids[0].0, kids[0].1, l0));
            stack.push((kids[1].0, kids[1].1, l1));
        } else {
            stack.push((kids[1].0, kids[1].1, l1));
            stack.push((kids[0].0, kids[0].1, l0));
        }
    }
    best
}

#[test]
fn closest_pair_pruning_changes_no_answer() {
    let origin = [412_000.0, 2_512_000.0, 150.0];
    let (u, v) = ([400.0, 0.0, 80.0], [0.0, 300.0, 30.0]);
    let mut rng = Rng(2024);
    let mut cases = vec![
        // Nearly parallel sheets, and one standing on the other's side.
        (
            slab(origin, u, v, 20, 15, 4.0),
            slab(
                add(origin, [30.0, 20.0, 40.0]),
                [400.0, 10.0, 85.0],
                v,
                18,
                14,
                6.0,
            ),
        ),
        (
            slab(origin, u, v, 20, 15, 4.0),
            slab(
                add(origin, [100.0, 50.0, 60.0]),
                [0.0, 200.0, 0.0],
                [0.0, 0.0, 150.0],
                9,
                7,
                2.0,
            ),
        ),
    ];
    for _ in 0..3 {
        cases.push((soup(&mut rng, 300, 1.0), {
            let mut s = soup(&mut rng, 300, 1.0);
            for p in &mut s.positions {
                p[2] += 12.0;
            }
            s
        }));
    }
    for (a, b) in &cases {
        let (ta, tb) = (Bvh::new(a), Bvh::new(b));
        for (slack, relative) in [(0.0, 0.0), (1e-3, 0.0), (0.0, 5e-2), (0.5, 5e-2)] {
            assert_eq!(
                ta.closest_pair_within(a, &tb, b, None, slack, relative),
                reference_closest(&ta, a, &tb, b, slack, relative),
                "slack {slack}, relative {relative}"
            );
        }
    }
}
