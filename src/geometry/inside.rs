//! Point queries against a closed mesh, through its [`Bvh`]: whether a point
//! lies inside (ray parity with exact predicates) and how far it is from the
//! surface. The overlap measure asks these for points of one part against
//! another.

use super::aabb::Aabb;
use super::bvh::{Bvh, NodeStack};
use super::mesh::TriMesh;
use super::predicates::orient3d;
pub use super::triangle::closest_on_triangle;
use super::vec3::{dist, dot, scale};

type P = [f64; 3];

/// Ray directions tried in turn: irrational-looking, none along an axis or a
/// diagonal, so that grid-aligned meshes do not put edges on the ray.
const DIRECTIONS: [P; 4] = [
    [0.573_478_2, 0.302_791_6, 0.761_232_7],
    [-0.412_633_9, 0.817_204_3, -0.402_517_1],
    [0.736_109_4, -0.533_071_8, -0.417_384_5],
    [-0.251_904_1, -0.616_853_2, 0.745_612_9],
];

/// Whether the segment `p..q` crosses triangle `t`: `Some(crosses)`, or
/// `None` if the segment touches an edge, a corner or the plane of `t`
/// (undecided; the caller takes another ray). Exact.
fn crosses(p: P, q: P, t: [P; 3]) -> Option<bool> {
    let sp = orient3d(t[0], t[1], t[2], p);
    let sq = orient3d(t[0], t[1], t[2], q);
    if sp == 0.0 && sq == 0.0 {
        // The segment lies in the triangle's plane: take another ray.
        return None;
    }
    if sp != 0.0 && sq != 0.0 && (sp > 0.0) == (sq > 0.0) {
        return Some(false);
    }
    // The line through p and q meets the plane once; inside the triangle iff
    // it passes every edge on the same side.
    let e = [0, 1, 2].map(|i| orient3d(p, q, t[i], t[(i + 1) % 3]));
    let (pos, neg) = (e.iter().any(|&x| x > 0.0), e.iter().any(|&x| x < 0.0));
    if pos && neg {
        return Some(false);
    }
    if e.contains(&0.0) || sp == 0.0 || sq == 0.0 {
        // Through an edge or a corner, or an end on the triangle itself.
        return None;
    }
    Some(true)
}

/// Whether the closed segment `p..q` may meet the box (slab test, widened by
/// `pad` so rounding never drops a box the segment touches).
fn segment_meets_box(p: P, q: P, b: &Aabb, pad: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (lo, hi) = (b.min[k] - pad, b.max[k] + pad);
        let d = q[k] - p[k];
        if d == 0.0 {
            if p[k] < lo || p[k] > hi {
                return false;
            }
            continue;
        }
        let (mut a, mut z) = ((lo - p[k]) / d, (hi - p[k]) / d);
        if a > z {
            std::mem::swap(&mut a, &mut z);
        }
        t0 = t0.max(a);
        t1 = t1.min(z);
        if t0 > t1 {
            return false;
        }
    }
    true
}

fn corners(mesh: &TriMesh, t: u32) -> [P; 3] {
    mesh.triangles[t as usize].map(|v| mesh.positions[v as usize])
}

/// Parity of the crossings of `p..q` with the mesh, `None` if undecided.
fn parity(mesh: &TriMesh, bvh: &Bvh, p: P, q: P, pad: f64) -> Option<bool> {
    let mut odd = false;
    let mut stack = NodeStack::of(bvh);
    while let Some(i) = stack.pop() {
        let n = &bvh.nodes[i as usize];
        if !segment_meets_box(p, q, &n.bbox, pad) {
            continue;
        }
        if n.is_leaf() {
            let leaf = &bvh.order[n.first as usize..(n.first + n.count) as usize];
            for &t in leaf {
                odd ^= crosses(p, q, corners(mesh, t))?;
            }
        } else {
            stack.push(n.first + 1);
            stack.push(n.first);
        }
    }
    Some(odd)
}

/// Whether `p` lies inside the closed mesh (`bvh` built from it). A ray that
/// grazes an edge, a corner or a face plane is discarded and the next
/// direction tried; `None` if every direction was, which (the tests being
/// exact) means `p` lies on the surface, or on a face plane along every ray.
pub fn classify(mesh: &TriMesh, bvh: &Bvh, p: P) -> Option<bool> {
    classify_along(mesh, bvh, p, None)
}

/// [`classify`] trying direction `first` (need not be unit) before the
/// fixed ones: a ray across a sheet-like mesh, along its normal, meets far
/// fewer of its tree's boxes than one at a grazing angle.
pub fn classify_along(mesh: &TriMesh, bvh: &Bvh, p: P, first: Option<P>) -> Option<bool> {
    let root = bvh.root()?;
    if !root.overlaps(&Aabb { min: p, max: p }) {
        return Some(false);
    }
    let size = (0..3)
        .map(|k| root.max[k] - root.min[k])
        .fold(0.0, f64::max);
    let far = size * 2.0
        + (0..3)
            .map(|k| (p[k] - root.min[k]).abs())
            .fold(0.0, f64::max);
    let largest = root
        .max
        .iter()
        .chain(&root.min)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let pad = 1e-9 * (size + largest);
    let first = first.and_then(|d| {
        let l = dot(d, d).sqrt();
        (l > 0.0 && l.is_finite()).then(|| scale(d, 1.0 / l))
    });
    first.iter().chain(&DIRECTIONS).find_map(|d| {
        let q = [0, 1, 2].map(|k| p[k] + d[k] * far);
        parity(mesh, bvh, p, q, pad)
    })
}

/// [`classify`], a point on the surface counting as outside.
pub fn contains(mesh: &TriMesh, bvh: &Bvh, p: P) -> bool {
    classify(mesh, bvh, p).unwrap_or(false)
}

/// Distance from `p` to the mesh's surface and the closest point there, by
/// branch and bound over the tree (`None` for an empty tree).
pub fn distance_to_surface(mesh: &TriMesh, bvh: &Bvh, p: P) -> Option<(f64, P)> {
    distance_to_surface_beyond(mesh, bvh, p, f64::NEG_INFINITY)
}

/// [`distance_to_surface`] for a caller that only needs distances beyond
/// `reach` (the deepest point of an overlap so far, a tolerance): the search
/// stops at the first triangle within `reach`, and the distance returned is
/// then one at most `reach` (not the least). Beyond `reach` it is exactly
/// [`distance_to_surface`]'s: the same walk, only cut short.
pub fn distance_to_surface_beyond(mesh: &TriMesh, bvh: &Bvh, p: P, reach: f64) -> Option<(f64, P)> {
    bvh.root()?;
    let point = Aabb { min: p, max: p };
    let mut best = (f64::INFINITY, p);
    let mut stack = NodeStack::of(bvh);
    while let Some(i) = stack.pop() {
        let n = &bvh.nodes[i as usize];
        if n.bbox.distance2(&point) >= best.0 * best.0 {
            continue;
        }
        if n.is_leaf() {
            for &t in &bvh.order[n.first as usize..(n.first + n.count) as usize] {
                let on = closest_on_triangle(p, corners(mesh, t));
                let d = dist(p, on);
                if d < best.0 {
                    best = (d, on);
                }
            }
            if best.0 <= reach {
                break;
            }
        } else {
            let (a, b) = (n.first, n.first + 1);
            let (da, db) = (
                bvh.nodes[a as usize].bbox.distance2(&point),
                bvh.nodes[b as usize].bbox.distance2(&point),
            );
            // Nearer child first (popped first).
            if da <= db {
                stack.push(b);
                stack.push(a);
            } else {
                stack.push(a);
                stack.push(b);
            }
        }
    }
    Some(best)
}
