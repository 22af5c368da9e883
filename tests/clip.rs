//! Properties of `geometry::clip::clip_to_box` on generated meshes: boxes,
//! tilted and terraced slabs, a sphere and a torus, clipped by many boxes,
//! including boxes whose faces pass exactly through vertices and along faces.

use std::collections::HashMap;
use std::f64::consts::PI;

use faultline::geometry::clip::{clip_in_place, clip_to_box, BoxFace, ClipError};
use faultline::geometry::mesh::TriMesh;

mod common;
use common::vec3::{cross, dot, sub};
use common::xorshift::Rng;

// ---------------------------------------------------------------------------
// Generators.

fn lerp(lo: f64, hi: f64, i: usize, n: usize) -> f64 {
    if i == n {
        hi
    } else {
        lo + (hi - lo) * i as f64 / n as f64
    }
}

fn push(m: &mut TriMesh, p: [f64; 3], n: [f64; 3]) -> u32 {
    m.positions.push(p);
    m.normals.push(n);
    m.positions.len() as u32 - 1
}

/// Two triangles for the quad `a b c d` (counter-clockwise), split along
/// either diagonal.
fn quad(m: &mut TriMesh, [a, b, c, d]: [u32; 4], flip: bool) {
    if flip {
        m.triangles.push([a, b, d]);
        m.triangles.push([b, c, d]);
    } else {
        m.triangles.push([a, b, c]);
        m.triangles.push([a, c, d]);
    }
}

/// The box `[lo, hi]` with `n[k]` cells along axis `k`; each face has its own
/// vertices (sharp edges, like body rims), diagonals alternate.
fn box_mesh(lo: [f64; 3], hi: [f64; 3], n: [usize; 3]) -> TriMesh {
    let mut m = TriMesh::default();
    for a in 0..3 {
        for max in [false, true] {
            let (a1, a2) = ((a + 1) % 3, (a + 2) % 3);
            let (u, v) = if max { (a1, a2) } else { (a2, a1) };
            let mut normal = [0.0; 3];
            normal[a] = if max { 1.0 } else { -1.0 };
            let (nu, nv) = (n[u], n[v]);
            let base = m.positions.len() as u32;
            for j in 0..=nv {
                for i in 0..=nu {
                    let mut p = [0.0; 3];
                    p[a] = if max { hi[a] } else { lo[a] };
                    p[u] = lerp(lo[u], hi[u], i, nu);
                    p[v] = lerp(lo[v], hi[v], j, nv);
                    push(&mut m, p, normal);
                }
            }
            let id = |i: usize, j: usize| base + (j * (nu + 1) + i) as u32;
            for j in 0..nv {
                for i in 0..nu {
                    let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                    quad(&mut m, q, (i + j) % 2 == 1);
                }
            }
        }
    }
    m
}

/// A body between two height fields over `[x0, x1] x [y0, y1]` (`top > bottom`
/// everywhere), sampled `nx x ny`, closed by vertical side strips. Sheets and
/// strips have their own vertices.
fn slab(
    x: [f64; 2],
    y: [f64; 2],
    nx: usize,
    ny: usize,
    top: &dyn Fn(f64, f64) -> f64,
    bottom: &dyn Fn(f64, f64) -> f64,
) -> TriMesh {
    let mut m = TriMesh::default();
    let xy = |i: usize, j: usize| (lerp(x[0], x[1], i, nx), lerp(y[0], y[1], j, ny));
    let at = |i: usize, j: usize, upper: bool| {
        let (px, py) = xy(i, j);
        [px, py, if upper { top(px, py) } else { bottom(px, py) }]
    };
    for upper in [true, false] {
        let base = m.positions.len() as u32;
        let normal = [0.0, 0.0, if upper { 1.0 } else { -1.0 }];
        for j in 0..=ny {
            for i in 0..=nx {
                push(&mut m, at(i, j, upper), normal);
            }
        }
        let id = |i: usize, j: usize| base + (j * (nx + 1) + i) as u32;
        for j in 0..ny {
            for i in 0..nx {
                let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                let q = if upper { q } else { [q[3], q[2], q[1], q[0]] };
                quad(&mut m, q, (i + j) % 2 == 1);
            }
        }
    }
    // Side strips, counter-clockwise seen from outside: each step goes from
    // boundary sample `s` to `s + 1`.
    let mut side = |cells: usize, at_s: &dyn Fn(usize) -> (usize, usize), normal: [f64; 3]| {
        for s in 0..cells {
            let (i0, j0) = at_s(s);
            let (i1, j1) = at_s(s + 1);
            let b0 = push(&mut m, at(i0, j0, false), normal);
            let b1 = push(&mut m, at(i1, j1, false), normal);
            let t1 = push(&mut m, at(i1, j1, true), normal);
            let t0 = push(&mut m, at(i0, j0, true), normal);
            quad(&mut m, [b0, b1, t1, t0], s % 2 == 1);
        }
    };
    side(nx, &|s| (s, 0), [0.0, -1.0, 0.0]);
    side(ny, &|s| (nx, s), [1.0, 0.0, 0.0]);
    side(nx, &|s| (nx - s, ny), [0.0, 1.0, 0.0]);
    side(ny, &|s| (0, ny - s), [-1.0, 0.0, 0.0]);
    m
}

/// cos and sin of `2 pi k / n`, exact at quarter turns.
fn cs(k: usize, n: usize) -> (f64, f64) {
    let k = k % n;
    if (4 * k) % n == 0 {
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][4 * k / n];
    }
    let t = 2.0 * PI * k as f64 / n as f64;
    (t.cos(), t.sin())
}

/// A UV sphere with `nlat` latitude steps from pole to pole and `nlon`
/// longitudes; smooth normals.
fn sphere(c: [f64; 3], r: f64, nlat: usize, nlon: usize) -> TriMesh {
    let mut m = TriMesh::default();
    let south = push(&mut m, [c[0], c[1], c[2] - r], [0.0, 0.0, -1.0]);
    let mut rings = Vec::new();
    for j in 1..nlat {
        // Latitude -pi/2 + pi j / nlat.
        let (cl, sl) = cs(3 * nlat + 2 * j, 4 * nlat);
        let mut ring = Vec::new();
        for i in 0..nlon {
            let (cp, sp) = cs(i, nlon);
            let n = [cl * cp, cl * sp, sl];
            ring.push(push(
                &mut m,
                [c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]],
                n,
            ));
        }
        rings.push(ring);
    }
    let north = push(&mut m, [c[0], c[1], c[2] + r], [0.0, 0.0, 1.0]);
    for i in 0..nlon {
        let i1 = (i + 1) % nlon;
        m.triangles.push([south, rings[0][i1], rings[0][i]]);
        for j in 0..nlat - 2 {
            let q = [rings[j][i], rings[j][i1], rings[j + 1][i1], rings[j + 1][i]];
            quad(&mut m, q, (i + j) % 2 == 1);
        }
        let top = &rings[nlat - 2];
        m.triangles.push([top[i], top[i1], north]);
    }
    m
}

/// A torus around the z axis: major radius `big`, tube radius `small`.
fn torus(big: f64, small: f64, nmajor: usize, nminor: usize) -> TriMesh {
    let mut m = TriMesh::default();
    for i in 0..nmajor {
        let (cp, sp) = cs(i, nmajor);
        for j in 0..nminor {
            let (ct, st) = cs(j, nminor);
            let rr = big + small * ct;
            push(
                &mut m,
                [rr * cp, rr * sp, small * st],
                [ct * cp, ct * sp, st],
            );
        }
    }
    let id = |i: usize, j: usize| ((i % nmajor) * nminor + j % nminor) as u32;
    for i in 0..nmajor {
        for j in 0..nminor {
            let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            quad(&mut m, q, (i + j) % 2 == 1);
        }
    }
    m
}

/// The mesh with coordinates permuted cyclically `k` times (a rotation).
fn rotate(m: &TriMesh, k: usize) -> TriMesh {
    let r = |p: [f64; 3]| [p[(3 - k) % 3], p[(4 - k) % 3], p[(5 - k) % 3]];
    TriMesh {
        positions: m.positions.iter().map(|&p| r(p)).collect(),
        normals: m.normals.iter().map(|&p| r(p)).collect(),
        triangles: m.triangles.clone(),
    }
}

fn rotate_point(p: [f64; 3], k: usize) -> [f64; 3] {
    [p[(3 - k) % 3], p[(4 - k) % 3], p[(5 - k) % 3]]
}

// ---------------------------------------------------------------------------
// Measures and checks.

fn key(p: [f64; 3]) -> [u64; 3] {
    p.map(|x| (x + 0.0).to_bits())
}

/// Vertex ids after welding equal positions.
fn weld(m: &TriMesh) -> Vec<u32> {
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    m.positions
        .iter()
        .map(|&p| {
            let n = ids.len() as u32;
            *ids.entry(key(p)).or_insert(n)
        })
        .collect()
}

/// After welding: no degenerate triangle, and every undirected edge used by
/// exactly two triangles, once in each direction.
fn check_closed(m: &TriMesh) -> Result<(), String> {
    let w = weld(m);
    let mut count: HashMap<(u32, u32), u32> = HashMap::new();
    for (k, t) in m.triangles.iter().enumerate() {
        let [a, b, c] = t.map(|i| w[i as usize]);
        if a == b || b == c || c == a {
            return Err(format!("triangle {k} {t:?} is degenerate after welding"));
        }
        for e in [(a, b), (b, c), (c, a)] {
            *count.entry(e).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &count {
        let back = count.get(&(b, a)).copied().unwrap_or(0);
        if n != 1 || back != 1 {
            let (pa, pb) = (m.positions[first(&w, a)], m.positions[first(&w, b)]);
            return Err(format!(
                "edge {pa:?} -> {pb:?} used {n} times, the other way {back} times"
            ));
        }
    }
    Ok(())
}

/// No sliver: no triangle narrower than 1e-9 of its longest edge (a cut
/// within rounding of a vertex makes one; exactly zero area is only the
/// extreme case). Not asked of every clip: a plane that passes within
/// rounding of where two edges meet can leave a genuine sliver, but planes
/// through vertices or along faces must not.
fn check_no_slivers(m: &TriMesh) -> Result<(), String> {
    for (k, t) in m.triangles.iter().enumerate() {
        let [p, q, r] = t.map(|i| m.positions[i as usize]);
        let n = cross(sub(q, p), sub(r, p));
        let twice_area = dot(n, n).sqrt();
        let longest = [sub(q, p), sub(r, q), sub(p, r)]
            .iter()
            .map(|e| dot(*e, *e))
            .fold(0.0, f64::max);
        if twice_area <= 1e-9 * longest {
            return Err(format!(
                "triangle {k} {t:?} is a sliver (twice its area {twice_area:e}, longest edge squared {longest:e}): {p:?} {q:?} {r:?}"
            ));
        }
    }
    Ok(())
}

#[test]
fn the_sliver_check_rejects_a_thin_triangle_of_nonzero_area() {
    // A 10 m triangle 1e-12 m high: its area is not zero, so the old check
    // (exactly zero area) let it through.
    let m = TriMesh {
        positions: vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, 1e-12, 0.0]],
        normals: vec![[0.0, 0.0, 1.0]; 3],
        triangles: vec![[0, 1, 2]],
    };
    let [p, q, r] = [0, 1, 2].map(|i| m.positions[i]);
    assert_ne!(
        cross(sub(q, p), sub(r, p)),
        [0.0; 3],
        "the old check passes"
    );
    assert!(check_no_slivers(&m).is_err());
    let fat = TriMesh {
        positions: vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, 1e-6, 0.0]],
        ..m
    };
    assert!(
        check_no_slivers(&fat).is_ok(),
        "1e-7 of its length is thin, not a sliver"
    );
}

fn first(w: &[u32], id: u32) -> usize {
    w.iter().position(|&x| x == id).unwrap()
}

/// Signed volume, relative to `o`.
fn volume_about(m: &TriMesh, o: [f64; 3]) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [p, q, r] = t.map(|i| sub(m.positions[i as usize], o));
            dot(p, cross(q, r))
        })
        .sum::<f64>()
        / 6.0
}

fn volume(m: &TriMesh) -> f64 {
    volume_about(m, [0.0; 3])
}

fn area(m: &TriMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [p, q, r] = t.map(|i| m.positions[i as usize]);
            let n = cross(sub(q, p), sub(r, p));
            0.5 * dot(n, n).sqrt()
        })
        .sum()
}

fn check_inside(m: &TriMesh, lo: [f64; 3], hi: [f64; 3]) -> Result<(), String> {
    for (k, p) in m.positions.iter().enumerate() {
        if (0..3).any(|a| !(lo[a] <= p[a] && p[a] <= hi[a])) {
            return Err(format!("vertex {k} {p:?} outside {lo:?}..{hi:?}"));
        }
    }
    Ok(())
}

fn check_normals(m: &TriMesh) -> Result<(), String> {
    if m.normals.len() != m.positions.len() {
        return Err("one normal per position".into());
    }
    for n in &m.normals {
        if (dot(*n, *n).sqrt() - 1.0).abs() > 1e-9 {
            return Err(format!("normal {n:?} is not unit"));
        }
    }
    Ok(())
}

/// Positions and normals as bits, and the triangles.
type Bits = (Vec<[u64; 3]>, Vec<[u64; 3]>, Vec<[u32; 3]>);

fn bits(m: &TriMesh) -> Bits {
    (
        m.positions.iter().map(|p| p.map(f64::to_bits)).collect(),
        m.normals.iter().map(|p| p.map(f64::to_bits)).collect(),
        m.triangles.clone(),
    )
}

fn clip(m: &TriMesh, lo: [f64; 3], hi: [f64; 3], closed: bool) -> TriMesh {
    clip_to_box(m, lo, hi, closed).unwrap_or_else(|e| panic!("clip to {lo:?}..{hi:?}: {e}"))
}

/// Clips a closed mesh and checks the result: closed, inside, unit normals,
/// positive volume (or empty), deterministic.
fn clip_closed(m: &TriMesh, lo: [f64; 3], hi: [f64; 3]) -> TriMesh {
    let r = clip(m, lo, hi, true);
    let ctx = |e: String| panic!("clip to {lo:?}..{hi:?}: {e}");
    check_closed(&r).unwrap_or_else(ctx);
    check_inside(&r, lo, hi).unwrap_or_else(ctx);
    check_normals(&r).unwrap_or_else(ctx);
    // Not inside out (a body cut to a sliver may round to a tiny negative).
    let full = volume(m);
    assert!(
        volume(&r) >= -1e-12 * full,
        "clip to {lo:?}..{hi:?}: volume {} is negative",
        volume(&r)
    );
    r
}

/// [`clip_closed`], and no slivers either.
fn clip_exact(m: &TriMesh, lo: [f64; 3], hi: [f64; 3]) -> TriMesh {
    let r = clip_closed(m, lo, hi);
    check_no_slivers(&r).unwrap_or_else(|e| panic!("clip to {lo:?}..{hi:?}: {e}"));
    r
}

/// A coordinate for a box face along `axis`: random around the mesh's extent,
/// or exactly a vertex's, or exactly the extent's.
fn coordinate(rng: &mut Rng, m: &TriMesh, axis: usize) -> f64 {
    let (lo, hi) = m
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p[axis]), h.max(p[axis]))
        });
    match rng.below(5) {
        0 | 1 => m.positions[rng.below(m.positions.len())][axis],
        2 => {
            if rng.below(2) == 0 {
                lo
            } else {
                hi
            }
        }
        _ => {
            let pad = 0.2 * (hi - lo);
            rng.range(lo - pad, hi + pad)
        }
    }
}

fn random_box(rng: &mut Rng, m: &TriMesh) -> ([f64; 3], [f64; 3]) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..3 {
        let (p, q) = (coordinate(rng, m, a), coordinate(rng, m, a));
        lo[a] = p.min(q);
        hi[a] = p.max(q);
    }
    (lo, hi)
}

const BIG: f64 = 1e6;

/// Random rounds per mesh are multiplied by `CLIP_TEST_ROUNDS` (default 1)
/// for a longer soak.
fn rounds(n: usize) -> usize {
    let k = std::env::var("CLIP_TEST_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    n * k
}

/// The two halves of space on either side of `axis = c`, as boxes.
fn halves(axis: usize, c: f64) -> [([f64; 3], [f64; 3]); 2] {
    let mut below_hi = [BIG; 3];
    below_hi[axis] = c;
    let mut above_lo = [-BIG; 3];
    above_lo[axis] = c;
    [([-BIG; 3], below_hi), (above_lo, [BIG; 3])]
}

fn close(a: f64, b: f64, rel: f64, scale: f64) -> bool {
    (a - b).abs() <= rel * scale
}

// ---------------------------------------------------------------------------
// Meshes to test on.

fn tilted_slab(s: f64, z0: f64, h: f64) -> TriMesh {
    slab(
        [0.0, 10.0],
        [-2.0, 3.0],
        13,
        7,
        &move |x, _| s * x + z0 + 0.5 * h,
        &move |x, _| s * x + z0 - 0.5 * h,
    )
}

/// A wavy slab whose bottom has a flat terrace exactly at z = 0 (with the body
/// above it) and whose top has one exactly at z = 2 (with the body below).
fn terraced_slab() -> TriMesh {
    slab(
        [-4.0, 4.0],
        [-3.0, 3.0],
        16,
        12,
        &|x, y| (1.6 + 0.8 * (x * 0.9).sin() * (y * 0.7).cos()).max(2.0),
        &|x, y| (0.6 * (x * 0.8).cos() + 0.5 * (y * 1.1).sin() - 0.2).min(0.0),
    )
}

fn closed_meshes() -> Vec<(&'static str, TriMesh)> {
    vec![
        ("box", box_mesh([0.0, 0.0, 0.0], [4.0, 2.0, 1.0], [4, 2, 2])),
        (
            "fine box",
            box_mesh([-1.5, 0.25, 2.0], [1.0, 3.0, 2.5], [5, 6, 3]),
        ),
        ("tilted slab", tilted_slab(0.3, 1.0, 0.8)),
        ("steep slab", rotate(&tilted_slab(-1.7, 0.5, 0.6), 1)),
        ("terraced slab", terraced_slab()),
        ("sphere", sphere([0.5, -0.25, 1.0], 2.0, 12, 16)),
        ("torus", torus(3.0, 1.0, 24, 12)),
        ("lying torus", rotate(&torus(2.0, 0.75, 20, 10), 2)),
    ]
}

// ---------------------------------------------------------------------------
// The generators themselves are closed bodies.

#[test]
fn generated_bodies_are_closed_with_the_right_volume() {
    for (name, m) in closed_meshes() {
        check_closed(&m).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(volume(&m) > 0.0, "{name} is inside out");
    }
    let b = box_mesh([0.0, 0.0, 0.0], [4.0, 2.0, 1.0], [4, 2, 2]);
    assert_eq!(volume(&b), 8.0);
    let s = tilted_slab(0.3, 1.0, 0.8);
    assert!(close(volume(&s), 10.0 * 5.0 * 0.8, 1e-12, 40.0));
}

// ---------------------------------------------------------------------------
// Trivial cases.

#[test]
fn a_mesh_inside_the_box_comes_back_unchanged() {
    for (name, m) in closed_meshes() {
        let lo = m.positions.iter().fold([f64::INFINITY; 3], |l, p| {
            [l[0].min(p[0]), l[1].min(p[1]), l[2].min(p[2])]
        });
        let hi = m.positions.iter().fold([f64::NEG_INFINITY; 3], |h, p| {
            [h[0].max(p[0]), h[1].max(p[1]), h[2].max(p[2])]
        });
        // Touching the box on all six faces, and well inside it.
        for pad in [0.0, 1.0] {
            let (l, h) = (lo.map(|x| x - pad), hi.map(|x| x + pad));
            for closed in [true, false] {
                let r = clip(&m, l, h, closed);
                assert_eq!(bits(&r), bits(&m), "{name} pad {pad}");
            }
        }
    }
}

#[test]
fn a_mesh_outside_the_box_comes_back_empty() {
    let m = box_mesh([0.0, 0.0, 0.0], [4.0, 2.0, 1.0], [4, 2, 2]);
    // Disjoint, and touching from outside along a face, an edge, a corner.
    let boxes = [
        ([5.0, 0.0, 0.0], [6.0, 2.0, 1.0]),
        ([4.0, 0.0, 0.0], [6.0, 2.0, 1.0]),
        ([-3.0, -1.0, -1.0], [0.0, 3.0, 2.0]),
        ([4.0, 2.0, -1.0], [5.0, 3.0, 2.0]),
        ([4.0, 2.0, 1.0], [5.0, 3.0, 2.0]),
        ([1.0, 0.5, 1.0], [2.0, 1.5, 1.0]),
    ];
    for (lo, hi) in boxes {
        for closed in [true, false] {
            assert_eq!(
                clip(&m, lo, hi, closed),
                TriMesh::default(),
                "{lo:?}..{hi:?}"
            );
        }
    }
}

#[test]
fn invalid_boxes_and_open_bodies_are_errors() {
    let m = box_mesh([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [1, 1, 1]);
    assert!(matches!(
        clip_to_box(&m, [0.0, 1.0, 0.0], [1.0, 0.5, 1.0], true),
        Err(ClipError::InvalidBox { axis: 1, .. })
    ));
    assert!(matches!(
        clip_to_box(&m, [0.0, 0.0, f64::NAN], [1.0, 1.0, 1.0], true),
        Err(ClipError::InvalidBox { axis: 2, .. })
    ));
    // A box with its top face removed is open: cutting it as a body fails,
    // as a surface it is fine.
    let mut open = m.clone();
    let top: Vec<usize> = (0..open.triangles.len())
        .filter(|&k| {
            open.triangles[k]
                .iter()
                .all(|&i| open.positions[i as usize][2] == 1.0)
        })
        .collect();
    assert_eq!(top.len(), 2);
    for k in top.into_iter().rev() {
        open.triangles.remove(k);
    }
    let err = clip_to_box(&open, [0.5, -1.0, -1.0], [2.0, 2.0, 2.0], true).unwrap_err();
    assert!(
        matches!(
            err,
            ClipError::OpenCut {
                face: BoxFace {
                    axis: 0,
                    max: false
                },
                ..
            }
        ),
        "{err:?}"
    );
    let r = clip(&open, [0.5, -1.0, -1.0], [2.0, 2.0, 2.0], false);
    assert!(close(area(&r), 4.0 - 1.5, 1e-12, 1.0), "area {}", area(&r));
}

// ---------------------------------------------------------------------------
// Closedness and exact containment under many boxes.

#[test]
fn clipped_bodies_are_closed_and_inside_the_box() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (name, m) in closed_meshes() {
        for k in 0..rounds(120) {
            let (lo, hi) = random_box(&mut rng, &m);
            let r = std::panic::catch_unwind(|| clip_closed(&m, lo, hi));
            assert!(r.is_ok(), "{name}, box {k}");
        }
    }
}

#[test]
fn planes_through_rings_of_vertices_pinches_and_annuli() {
    // Planes that pass exactly through rings of vertices: the torus cut at its
    // equator (an annulus with both rings on the plane), tangent to its top
    // ring, through its inner equator point (a figure-eight cut that pinches
    // at a vertex), and the sphere through its equator and its poles.
    let t = torus(3.0, 1.0, 24, 12);
    let s = sphere([0.0, 0.0, 0.0], 2.0, 12, 16);
    let b = BIG;
    // Name, mesh, box, and the fraction of the volume kept (NaN: not known).
    type Case<'a> = (&'a str, &'a TriMesh, [f64; 3], [f64; 3], f64);
    let cases: Vec<Case> = vec![
        ("torus z <= 0", &t, [-b; 3], [b, b, 0.0], 0.5),
        ("torus z >= 0", &t, [-b, -b, 0.0], [b; 3], 0.5),
        ("torus z <= 1", &t, [-b; 3], [b, b, 1.0], 1.0),
        ("torus z >= 1", &t, [-b, -b, 1.0], [b; 3], 0.0),
        ("torus x <= 2", &t, [-b; 3], [2.0, b, b], f64::NAN),
        ("torus x >= 2", &t, [2.0, -b, -b], [b; 3], f64::NAN),
        (
            "torus y in [-2, 2]",
            &t,
            [-b, -2.0, -b],
            [b, 2.0, b],
            f64::NAN,
        ),
        ("torus x >= 4", &t, [4.0, -b, -b], [b; 3], f64::NAN),
        ("sphere z <= 0", &s, [-b; 3], [b, b, 0.0], 0.5),
        ("sphere z >= 0", &s, [-b, -b, 0.0], [b; 3], 0.5),
        ("sphere x <= 0", &s, [-b; 3], [0.0, b, b], 0.5),
        ("sphere z <= 2", &s, [-b; 3], [b, b, 2.0], 1.0),
        ("sphere z >= 2", &s, [-b, -b, 2.0], [b; 3], 0.0),
    ];
    for (name, m, lo, hi, fraction) in cases {
        let r = std::panic::catch_unwind(|| clip_exact(m, lo, hi));
        let r = r.unwrap_or_else(|_| panic!("{name}"));
        if !fraction.is_nan() {
            let (v, full) = (volume(&r), volume(m));
            assert!(
                close(v, fraction * full, 1e-12, full),
                "{name}: {v} of {full}"
            );
        }
    }
}

#[test]
fn terraces_lying_in_a_face_plane() {
    // The terraced slab's bottom has a flat part exactly at z = 0 with the
    // body above it, its top one at z = 2 with the body below. Cut at those
    // heights, the flat parts lie in the cutting plane on either side of it.
    let m = terraced_slab();
    let full = volume(&m);
    for c in [0.0, 2.0] {
        let [(l1, h1), (l2, h2)] = halves(2, c);
        let below = clip_exact(&m, l1, h1);
        let above = clip_exact(&m, l2, h2);
        let (v1, v2) = (volume(&below), volume(&above));
        assert!(v1 > 0.0 && v2 > 0.0, "z = {c}: {v1}, {v2}");
        assert!(close(v1 + v2, full, 1e-12, full), "z = {c}: {v1} + {v2}");
        // Nothing of either part lies beyond the plane.
        assert!(below.positions.iter().all(|p| p[2] <= c));
        assert!(above.positions.iter().all(|p| p[2] >= c));
    }
}

#[test]
fn regressions_found_by_soaking() {
    // A bottom sheet that touches z = 0 along an edge from below on both
    // sides: the cap must not take that edge as a diagonal.
    let t = terraced_slab();
    clip_exact(
        &t,
        [-2.1724023310884872, 1.0450580420088444, -0.7989768654768519],
        [-0.1396913246383784, 1.7252538099889287, 0.0],
    );
    // An annulus cap whose outer ring's chords touch the inner ring exactly
    // (up to rounding): no sliver left to clip last.
    let r = torus(3.0, 1.0, 24, 12);
    clip_exact(
        &r,
        [-3.380740392011739, -4.0, 0.0],
        [4.270231428468229, 4.0, 1.010403439202887],
    );
}

#[test]
fn clip_in_place_keeps_an_inside_mesh_and_replaces_a_cut_one() {
    let m = torus(3.0, 1.0, 24, 12);
    let mut inside = m.clone();
    let buffer = inside.positions.as_ptr();
    clip_in_place(&mut inside, [-5.0; 3], [5.0; 3], true).unwrap();
    assert_eq!(inside.positions.as_ptr(), buffer, "not copied");
    assert_eq!(bits(&inside), bits(&m));
    let (lo, hi) = ([-5.0, -1.5, -5.0], [2.5, 5.0, 0.25]);
    let mut cut = m.clone();
    clip_in_place(&mut cut, lo, hi, true).unwrap();
    assert_eq!(bits(&cut), bits(&clip(&m, lo, hi, true)));
    let mut bad = m.clone();
    assert!(clip_in_place(&mut bad, [1.0; 3], [0.0; 3], true).is_err());
    assert_eq!(bits(&bad), bits(&m), "unchanged on error");
}

// ---------------------------------------------------------------------------
// Volumes.

#[test]
fn box_in_box_volume_is_the_overlap() {
    let mut rng = Rng(7);
    let meshes = [
        ([0.0, 0.0, 0.0], [4.0, 2.0, 1.0], [4, 2, 2]),
        ([-1.5, 0.25, 2.0], [1.0, 3.0, 2.5], [5, 6, 3]),
        ([-3.0, -3.0, -3.0], [3.0, 3.0, 3.0], [1, 1, 1]),
    ];
    for (alo, ahi, n) in meshes {
        let m = box_mesh(alo, ahi, n);
        for _ in 0..rounds(150) {
            let (lo, hi) = random_box(&mut rng, &m);
            let r = clip_closed(&m, lo, hi);
            let expected: f64 = (0..3)
                .map(|a| (ahi[a].min(hi[a]) - alo[a].max(lo[a])).max(0.0))
                .product();
            let v = volume_about(&r, alo);
            assert!(
                close(v, expected, 1e-12, volume(&m)),
                "{alo:?}..{ahi:?} in {lo:?}..{hi:?}: {v} != {expected}"
            );
        }
    }
}

#[test]
fn boxes_on_the_grid_cut_exactly_without_slivers() {
    // Every box whose faces lie on the mesh's grid planes (or outside it):
    // cuts along faces and through rows of vertices only.
    let (alo, ahi) = ([0.0, 0.0, 0.0], [4.0, 2.0, 1.0]);
    let m = box_mesh(alo, ahi, [4, 2, 2]);
    let xs = [-1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let ys = [-1.0, 0.0, 1.0, 2.0, 3.0];
    let zs = [-1.0, 0.0, 0.5, 1.0, 2.0];
    let mut cuts = 0;
    for (i, j) in (0..xs.len()).flat_map(|i| (i + 1..xs.len()).map(move |j| (i, j))) {
        for (k, l) in (0..ys.len()).flat_map(|k| (k + 1..ys.len()).map(move |l| (k, l))) {
            for (p, q) in [(0, 2), (1, 2), (2, 3), (1, 3), (0, 4), (2, 4)] {
                let (lo, hi) = ([xs[i], ys[k], zs[p]], [xs[j], ys[l], zs[q]]);
                let r = clip_exact(&m, lo, hi);
                let expected: f64 = (0..3)
                    .map(|a| (ahi[a].min(hi[a]) - alo[a].max(lo[a])).max(0.0))
                    .product();
                assert_eq!(volume(&r), expected, "{lo:?}..{hi:?}");
                cuts += usize::from(r != m && !r.triangles.is_empty());
            }
        }
    }
    assert!(cuts > 500, "{cuts} boxes cut the mesh");
}

/// `∫ length([w - h/2, w + h/2] ∩ [z0, z1]) dx` for `w = s x + c` over `[x0, x1]`:
/// the integrand is piecewise linear, so the trapezoid rule between its kinks
/// is exact.
fn slab_section(s: f64, c: f64, h: f64, [x0, x1]: [f64; 2], [z0, z1]: [f64; 2]) -> f64 {
    if x1 <= x0 || z1 <= z0 {
        return 0.0;
    }
    let len = |x: f64| {
        let w = s * x + c;
        ((w + 0.5 * h).min(z1) - (w - 0.5 * h).max(z0)).max(0.0)
    };
    let mut xs = vec![x0, x1];
    for z in [z0, z1] {
        for d in [-0.5 * h, 0.5 * h] {
            let x = (z - c - d) / s;
            if x > x0 && x < x1 {
                xs.push(x);
            }
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.windows(2)
        .map(|w| 0.5 * (w[1] - w[0]) * (len(w[0]) + len(w[1])))
        .sum()
}

#[test]
fn tilted_slab_in_box_volume_matches_the_integral() {
    let mut rng = Rng(11);
    for (s, z0, h) in [(0.3, 1.0, 0.8), (-1.2, 0.0, 1.5), (2.5, -3.0, 0.25)] {
        let base = tilted_slab(s, z0, h);
        for turn in 0..3 {
            let m = rotate(&base, turn);
            for _ in 0..rounds(80) {
                let (lo, hi) = random_box(&mut rng, &m);
                let r = clip_closed(&m, lo, hi);
                // Back in the slab's own frame.
                let (l, u) = (rotate_point(lo, 3 - turn), rotate_point(hi, 3 - turn));
                let (l, u) = (
                    [l[0].min(u[0]), l[1].min(u[1]), l[2].min(u[2])],
                    [l[0].max(u[0]), l[1].max(u[1]), l[2].max(u[2])],
                );
                let width = (3.0f64.min(u[1]) - (-2.0f64).max(l[1])).max(0.0);
                let expected =
                    width * slab_section(s, z0, h, [l[0].max(0.0), u[0].min(10.0)], [l[2], u[2]]);
                let v = volume_about(&r, rotate_point([5.0, 0.5, z0], turn));
                let full = volume(&m);
                assert!(
                    close(v, expected, 1e-9, full),
                    "slab {s} {z0} {h} turn {turn} in {lo:?}..{hi:?}: {v} != {expected}"
                );
            }
        }
    }
}

#[test]
fn sphere_volume_decreases_as_the_box_shrinks() {
    let m = sphere([0.5, -0.25, 1.0], 2.0, 12, 16);
    let full = volume(&m);
    let mut rng = Rng(3);
    for _ in 0..rounds(40) {
        let (mut lo, mut hi) = ([-2.0, -3.0, -1.5], [3.0, 2.5, 3.5]);
        let mut last = full;
        for _ in 0..12 {
            // Move one face inwards, sometimes onto a vertex.
            let a = rng.below(3);
            let c = if rng.below(3) == 0 {
                m.positions[rng.below(m.positions.len())][a]
            } else {
                rng.range(lo[a], hi[a])
            };
            if rng.below(2) == 0 {
                lo[a] = lo[a].max(c.min(hi[a]));
            } else {
                hi[a] = hi[a].min(c.max(lo[a]));
            }
            let v = volume(&clip_closed(&m, lo, hi));
            assert!(v <= last + 1e-12 * full, "{v} > {last} in {lo:?}..{hi:?}");
            let b: f64 = (0..3).map(|k| hi[k] - lo[k]).product();
            assert!(v <= b + 1e-12 * full);
            last = v;
        }
    }
}

#[test]
fn volume_is_conserved_when_a_plane_splits_the_body() {
    let mut rng = Rng(5);
    for (name, m) in closed_meshes() {
        let full = volume(&m);
        for _ in 0..rounds(60) {
            let a = rng.below(3);
            let c = coordinate(&mut rng, &m, a);
            let [(l1, h1), (l2, h2)] = halves(a, c);
            let v1 = volume(&clip_closed(&m, l1, h1));
            let v2 = volume(&clip_closed(&m, l2, h2));
            assert!(
                close(v1 + v2, full, 1e-9, full),
                "{name} split at axis {a} = {c}: {v1} + {v2} != {full}"
            );
        }
        // Eight octants around a vertex.
        for _ in 0..6 {
            let p = m.positions[rng.below(m.positions.len())];
            let mut total = 0.0;
            for o in 0..8 {
                let (mut lo, mut hi) = ([-BIG; 3], [BIG; 3]);
                for k in 0..3 {
                    if o >> k & 1 == 0 {
                        hi[k] = p[k];
                    } else {
                        lo[k] = p[k];
                    }
                }
                total += volume(&clip_closed(&m, lo, hi));
            }
            assert!(
                close(total, full, 1e-9, full),
                "{name} octants at {p:?}: {total}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Open surfaces.

fn open_sheets() -> Vec<(&'static str, TriMesh)> {
    let t = terraced_slab();
    // The terraced slab's top sheet: triangles of the first sheet.
    let top_tris = 16 * 12 * 2;
    let top = TriMesh {
        triangles: t.triangles[..top_tris].to_vec(),
        ..t.clone()
    };
    let bottom = TriMesh {
        triangles: t.triangles[top_tris..2 * top_tris].to_vec(),
        ..t
    };
    let slab = tilted_slab(0.7, 0.0, 1.0);
    let slab_top = TriMesh {
        triangles: slab.triangles[..13 * 7 * 2].to_vec(),
        ..slab
    };
    vec![
        ("terraced top", top),
        ("terraced bottom", bottom),
        ("tilted sheet", rotate(&slab_top, 1)),
    ]
}

#[test]
fn open_surfaces_are_trimmed_and_area_is_conserved() {
    let mut rng = Rng(13);
    for (name, m) in open_sheets() {
        let full = area(&m);
        for _ in 0..rounds(80) {
            let (lo, hi) = random_box(&mut rng, &m);
            let r = clip(&m, lo, hi, false);
            check_inside(&r, lo, hi).unwrap_or_else(|e| panic!("{name}: {e}"));
            check_normals(&r).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(area(&r) <= full * (1.0 + 1e-12));
        }
        for _ in 0..rounds(60) {
            let a = rng.below(3);
            let c = coordinate(&mut rng, &m, a);
            let [(l1, h1), (l2, h2)] = halves(a, c);
            let (a1, a2) = (
                area(&clip(&m, l1, h1, false)),
                area(&clip(&m, l2, h2, false)),
            );
            assert!(
                close(a1 + a2, full, 1e-9, full),
                "{name} split at axis {a} = {c}: {a1} + {a2} != {full}"
            );
        }
    }
    // The terraces themselves: exactly in the plane, counted on the lower side.
    let (_, top) = &open_sheets()[0];
    let [(l1, h1), (l2, h2)] = halves(2, 2.0);
    let (a1, a2) = (
        area(&clip(top, l1, h1, false)),
        area(&clip(top, l2, h2, false)),
    );
    assert!(a1 > 0.0 && a2 > 0.0);
    assert!(close(a1 + a2, area(top), 1e-12, area(top)));
}

// ---------------------------------------------------------------------------
// Determinism.

#[test]
fn clipping_is_deterministic() {
    let mut rng = Rng(17);
    for (name, m) in closed_meshes() {
        for _ in 0..10 {
            let (lo, hi) = random_box(&mut rng, &m);
            let (a, b) = (clip(&m, lo, hi, true), clip(&m, lo, hi, true));
            assert_eq!(bits(&a), bits(&b), "{name} in {lo:?}..{hi:?}");
            let (a, b) = (clip(&m, lo, hi, false), clip(&m, lo, hi, false));
            assert_eq!(bits(&a), bits(&b), "{name} open in {lo:?}..{hi:?}");
        }
    }
}

#[test]
fn cut_points_on_shared_edges_are_bit_identical_and_caps_are_sharp() {
    // Clip a box whose faces have their own vertices: after welding, the
    // result is closed (checked), and every position that appears twice has
    // bit-identical copies; cap vertices carry the plane's normal.
    let m = box_mesh([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [3, 3, 3]);
    let (lo, hi) = ([0.2, -1.0, -1.0], [2.0, 0.7, 0.45]);
    let r = clip_closed(&m, lo, hi);
    let mut by_value: HashMap<[u64; 3], [u64; 3]> = HashMap::new();
    for p in &r.positions {
        let raw = p.map(f64::to_bits);
        assert_eq!(*by_value.entry(key(*p)).or_insert(raw), raw);
    }
    let cap_normal = [-1.0, 0.0, 0.0];
    let caps = r
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| r.positions[i as usize][0] == 0.2))
        .count();
    assert!(caps > 0);
    for t in &r.triangles {
        if t.iter().all(|&i| r.positions[i as usize][0] == 0.2) {
            for &i in t {
                assert_eq!(r.normals[i as usize], cap_normal);
            }
        }
    }
}
