//! Edge flips on a cap's triangles, boundary and seams kept: slivers that ear
//! clipping leaves where the boundary runs nearly straight, and Lawson's
//! flips toward Delaunay on a curved face (exact incircle tests).

use super::dist2;
use crate::geometry::predicates::{incircle, orient2d};
use crate::geometry::FastMap as HashMap;

/// In [`edge_triangles`]: more than two triangles on an edge (never flipped
/// across).
const MANY: u32 = u32::MAX - 1;

/// The triangles on each edge (lower id first): `[t, u32::MAX]` for a border
/// edge, `[t, MANY]` for one with more than two.
fn edge_triangles(tris: &[[u32; 3]]) -> HashMap<(u32, u32), [u32; 2]> {
    let mut edges: HashMap<(u32, u32), [u32; 2]> =
        HashMap::with_capacity_and_hasher(tris.len() * 2, Default::default());
    for (k, t) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let slot = edges.entry((a.min(b), a.max(b))).or_insert([u32::MAX; 2]);
            if slot[0] == u32::MAX {
                slot[0] = k as u32;
            } else if slot[1] == u32::MAX {
                slot[1] = k as u32;
            } else {
                slot[1] = MANY;
            }
        }
    }
    edges
}

/// Lawson's flips toward the constrained Delaunay triangulation of the cap's
/// polygon (boundary and forbidden edges kept), with exact incircle tests:
/// on a curved cutting face where [`super::cdt`] could not triangulate the
/// outline, this shortens the ear-clipped triangles across the curvature.
pub(super) fn delaunay_flips(points: &[[f64; 2]], forbidden: &[(u32, u32)], tris: &mut [[u32; 3]]) {
    let pt = |v: u32| points[v as usize];
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut edges = edge_triangles(tris);
    let mut stack: Vec<(u32, u32)> = edges.keys().copied().collect();
    stack.sort_unstable();
    // Lawson's flips can take O(n^2) steps from an ear-clipped start; this is
    // the fallback when the exact triangulation fails (a cap outline that
    // rounding made touch itself), so it improves and then stops.
    let mut budget = 8 * tris.len() + 64;
    while let Some(e) = stack.pop() {
        if budget == 0 {
            break;
        }
        let Some(&[a, b]) = edges.get(&e) else {
            continue;
        };
        if b == u32::MAX || b == MANY || forbidden.binary_search(&e).is_ok() {
            continue;
        }
        // t1 = (p, q, r) with the edge as p -> q, t2 = (q, p, s).
        let t1 = tris[a as usize];
        let i = (0..3)
            .find(|&i| key(t1[i], t1[(i + 1) % 3]) == e)
            .unwrap_or(0);
        let (p, q, r) = (t1[i], t1[(i + 1) % 3], t1[(i + 2) % 3]);
        let Some(s) = tris[b as usize].iter().copied().find(|&v| v != p && v != q) else {
            continue;
        };
        if s == r || forbidden.binary_search(&key(r, s)).is_ok() || edges.contains_key(&key(r, s)) {
            continue;
        }
        let inside = incircle(pt(p), pt(q), pt(r), pt(s)) > 0.0;
        if !inside || orient2d(pt(p), pt(s), pt(r)) <= 0.0 || orient2d(pt(s), pt(q), pt(r)) <= 0.0 {
            continue;
        }
        budget -= 1;
        tris[a as usize] = [p, s, r];
        tris[b as usize] = [s, q, r];
        edges.remove(&e);
        edges.insert(key(r, s), [a, b]);
        for (x, y, from, to) in [(q, r, a, b), (p, s, b, a)] {
            if let Some(slot) = edges.get_mut(&key(x, y)) {
                for t in slot.iter_mut() {
                    if *t == from {
                        *t = to;
                    }
                }
            }
        }
        stack.extend([key(p, s), key(s, q), key(q, r), key(r, p)]);
    }
}

/// Shape of a triangle in 0..=1 (1 for equilateral): 4√3 area over the sum of
/// its squared sides.
fn shape(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let sum = dist2(a, b) + dist2(b, c) + dist2(c, a);
    if sum > 0.0 {
        2.0 * 3f64.sqrt() * orient2d(a, b, c) / sum
    } else {
        0.0
    }
}

/// Ear clipping can leave slivers where the cap's boundary runs nearly
/// straight through several cut points. Each sliver's longest edge, when it is
/// a diagonal shared with another cap triangle, is flipped if both new
/// triangles are properly oriented, better shaped than the worse of the two
/// old ones, and the new diagonal is not forbidden. The boundary never moves,
/// so the cap still closes the body exactly.
pub(super) fn flip_slivers(points: &[[f64; 2]], forbidden: &[(u32, u32)], tris: &mut [[u32; 3]]) {
    const SLIVER: f64 = 1e-3;
    let pt = |v: u32| points[v as usize];
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let sliver = |t: &[u32; 3]| {
        let s = shape(pt(t[0]), pt(t[1]), pt(t[2]));
        (s.is_nan() || s < SLIVER).then_some(s)
    };
    let mut slivers: Vec<(usize, f64)> = tris
        .iter()
        .enumerate()
        .filter_map(|(k, t)| sliver(t).map(|s| (k, s)))
        .collect();
    if slivers.is_empty() {
        return;
    }
    // The triangles on each edge, kept up to date across flips.
    let mut edges = edge_triangles(tris);
    let mut touched = vec![false; tris.len()];
    for pass in 0..8 {
        // A pass visits the slivers in order; a triangle not yet touched in
        // the pass is as it was when the pass began, and so is its shape.
        if pass > 0 {
            slivers.clear();
            slivers.extend(
                tris.iter()
                    .enumerate()
                    .filter_map(|(k, t)| sliver(t).map(|s| (k, s))),
            );
            touched.iter_mut().for_each(|t| *t = false);
        }
        let mut flipped = false;
        for &(k, old_k) in &slivers {
            if touched[k] {
                continue;
            }
            let t = tris[k];
            // The longest edge p -> q of t = (p, q, r).
            let e = (0..3)
                .max_by(|&i, &j| {
                    dist2(pt(t[i]), pt(t[(i + 1) % 3]))
                        .total_cmp(&dist2(pt(t[j]), pt(t[(j + 1) % 3])))
                })
                .unwrap_or(0);
            let (p, q, r) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
            let m = match edges.get(&key(p, q)) {
                Some(&[a, b]) if b != MANY && b != u32::MAX && a == k as u32 => b as usize,
                Some(&[a, b]) if b != MANY && b == k as u32 => a as usize,
                _ => continue,
            };
            if touched[m] {
                continue;
            }
            let u = tris[m];
            let Some(s) = u.iter().copied().find(|&v| v != p && v != q) else {
                continue;
            };
            if s == r || forbidden.binary_search(&key(r, s)).is_ok() {
                continue;
            }
            let (a, b) = ([p, s, r], [s, q, r]);
            let new_shape =
                shape(pt(a[0]), pt(a[1]), pt(a[2])).min(shape(pt(b[0]), pt(b[1]), pt(b[2])));
            let old = old_k.min(shape(pt(u[0]), pt(u[1]), pt(u[2])));
            if new_shape > old
                && orient2d(pt(a[0]), pt(a[1]), pt(a[2])) > 0.0
                && orient2d(pt(b[0]), pt(b[1]), pt(b[2])) > 0.0
            {
                tris[k] = a;
                tris[m] = b;
                touched[k] = true;
                touched[m] = true;
                flipped = true;
                // (p, q) becomes (r, s); (q, r) moves from k to m, (p, s)
                // from m to k.
                edges.remove(&key(p, q));
                let (k, m) = (k as u32, m as u32);
                let slot = edges.entry(key(r, s)).or_insert([u32::MAX; 2]);
                *slot = if slot[0] == u32::MAX {
                    [k, m]
                } else {
                    [slot[0], MANY]
                };
                for (x, y, from, to) in [(q, r, k, m), (p, s, m, k)] {
                    if let Some(slot) = edges.get_mut(&key(x, y)) {
                        for t in slot.iter_mut() {
                            if *t == from {
                                *t = to;
                            }
                        }
                    }
                }
            }
        }
        if !flipped {
            break;
        }
    }
}
