//! Triangle predicates and measures: whether two closed triangles meet
//! (exactly), a point they share, their distance, and the part of a triangle
//! inside a box. The layer under the box tree and the mesh queries.
//!
//! # The rule
//! Triangles are closed sets: two triangles that only touch (at a vertex, along
//! an edge, or overlapping in a common plane) intersect. So two bodies that
//! share part of a face *meet*; they are not apart by a gap of zero.
//!
//! # Exactness
//! [`triangles_intersect`] is exact for the f64 coordinates it is given: every
//! decision is the sign of an orientation determinant ([`orient3d`],
//! [`orient2d_dropping`], adaptive exact arithmetic through `robust`), so coplanar, touching and
//! degenerate (zero-area) triangles are decided correctly, at world
//! coordinates too. Coplanar configurations are decided by 2-D tests in the
//! three coordinate projections: a projection can only merge sets, never
//! separate them, and at least one of the three is one-to-one on the common
//! plane, so "meet in all three projections" is exact, and no plane normal
//! (which would be rounded) is ever computed.
//!
//! [`triangle_distance`] is floating point (closest points of the 6
//! vertex-face and 9 edge-edge feature pairs, computed relative to one vertex
//! so that world coordinates keep their digits), but it is 0 exactly when
//! [`triangles_intersect`] says so, and positive otherwise.

use super::aabb::Aabb;
use super::predicates::{orient2d_dropping, orient3d};
use super::vec3::{add, dist2, dot, scale, sub};

type P = [f64; 3];

/// `r` (collinear with `p`, `q` in projection `ax`) lies within their box.
#[inline]
fn within_2d(p: P, q: P, r: P, ax: usize) -> bool {
    let (i, j) = ((ax + 1) % 3, (ax + 2) % 3);
    [i, j]
        .iter()
        .all(|&k| p[k].min(q[k]) <= r[k] && r[k] <= p[k].max(q[k]))
}

fn opposite(x: f64, y: f64) -> bool {
    (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0)
}

/// Closed segments `pq` and `rs` meet in projection `ax` (degenerate segments
/// included).
fn seg_seg_2d(p: P, q: P, r: P, s: P, ax: usize) -> bool {
    let d1 = orient2d_dropping(r, s, p, ax);
    let d2 = orient2d_dropping(r, s, q, ax);
    let d3 = orient2d_dropping(p, q, r, ax);
    let d4 = orient2d_dropping(p, q, s, ax);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == 0.0 && within_2d(r, s, p, ax))
        || (d2 == 0.0 && within_2d(r, s, q, ax))
        || (d3 == 0.0 && within_2d(p, q, r, ax))
        || (d4 == 0.0 && within_2d(p, q, s, ax))
}

/// Point `p` in the closed triangle `t` in projection `ax`.
fn point_in_tri_2d(p: P, t: [P; 3], ax: usize) -> bool {
    if orient2d_dropping(t[0], t[1], t[2], ax) == 0.0 {
        return (0..3).any(|k| seg_seg_2d(p, p, t[k], t[(k + 1) % 3], ax));
    }
    let d = [0, 1, 2].map(|k| orient2d_dropping(t[k], t[(k + 1) % 3], p, ax));
    !(d.iter().any(|&x| x > 0.0) && d.iter().any(|&x| x < 0.0))
}

/// Closed segment `pq` meets closed triangle `t` in projection `ax`.
fn seg_tri_2d(p: P, q: P, t: [P; 3], ax: usize) -> bool {
    point_in_tri_2d(p, t, ax)
        || point_in_tri_2d(q, t, ax)
        || (0..3).any(|k| seg_seg_2d(p, q, t[k], t[(k + 1) % 3], ax))
}

/// The three points are collinear (or coincide): exact.
fn collinear(t: [P; 3]) -> bool {
    (0..3).all(|ax| orient2d_dropping(t[0], t[1], t[2], ax) == 0.0)
}

/// Closed 3-D segments meet (exact, degenerate segments included).
fn seg_seg_3d(p: P, q: P, r: P, s: P) -> bool {
    orient3d(p, q, r, s) == 0.0 && (0..3).all(|ax| seg_seg_2d(p, q, r, s, ax))
}

/// Point `p`, coplanar with `t`, lies in the closed triangle `t` (exact).
fn point_in_tri_coplanar(p: P, t: [P; 3]) -> bool {
    (0..3).all(|ax| point_in_tri_2d(p, t, ax))
}

/// Closed segment `pq` meets closed triangle `t`; `sp`, `sq` are the
/// orientations of `p`, `q` relative to `t`'s plane, `degenerate` whether `t`
/// is collinear.
fn seg_meets_tri(p: P, q: P, sp: f64, sq: f64, t: [P; 3], degenerate: bool) -> bool {
    if degenerate {
        return (0..3).any(|k| seg_seg_3d(p, q, t[k], t[(k + 1) % 3]));
    }
    if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) {
        return false;
    }
    if sp == 0.0 && sq == 0.0 {
        return (0..3).all(|ax| seg_tri_2d(p, q, t, ax));
    }
    // The segment crosses (or ends on) the plane: its line passes through the
    // closed triangle iff the three signed volumes have no opposite signs.
    let v = [0, 1, 2].map(|k| orient3d(p, q, t[k], t[(k + 1) % 3]));
    !(v.iter().any(|&x| x > 0.0) && v.iter().any(|&x| x < 0.0))
}

fn boxes_apart(a: &[P; 3], b: &[P; 3]) -> bool {
    (0..3).any(|k| {
        let (alo, ahi) = (
            a[0][k].min(a[1][k]).min(a[2][k]),
            a[0][k].max(a[1][k]).max(a[2][k]),
        );
        let (blo, bhi) = (
            b[0][k].min(b[1][k]).min(b[2][k]),
            b[0][k].max(b[1][k]).max(b[2][k]),
        );
        ahi < blo || bhi < alo
    })
}

fn all_one_side(o: [f64; 3]) -> bool {
    o.iter().all(|&x| x > 0.0) || o.iter().all(|&x| x < 0.0)
}

/// Whether two closed triangles share a point. Exact (see the module docs);
/// symmetric and independent of vertex order; degenerate triangles are the
/// segments or points they are.
///
/// Two closed non-degenerate triangles meet iff an edge of one meets the
/// other (an extreme point of the convex intersection lies on the boundary of
/// one of them); a degenerate one is the union of its edges.
pub fn triangles_intersect(a: [P; 3], b: [P; 3]) -> bool {
    if boxes_apart(&a, &b) {
        return false;
    }
    if let Some(ax) = common_axis_plane(&a, &b) {
        return tri_tri_2d(a, b, ax);
    }
    if let Some(meets) = touching_axis_plane(&a, &b).or_else(|| touching_axis_plane(&b, &a)) {
        return meets;
    }
    let db = b.map(|p| orient3d(a[0], a[1], a[2], p));
    if all_one_side(db) {
        return false;
    }
    let da = a.map(|p| orient3d(b[0], b[1], b[2], p));
    if all_one_side(da) {
        return false;
    }
    let (adeg, bdeg) = (collinear(a), collinear(b));
    (0..3).any(|k| {
        let m = (k + 1) % 3;
        seg_meets_tri(a[k], a[m], da[k], da[m], b, bdeg)
    }) || (0..3).any(|k| {
        let m = (k + 1) % 3;
        seg_meets_tri(b[k], b[m], db[k], db[m], a, adeg)
    })
}

/// The axis `k` if all six corners have the same coordinate `k` (two caps in
/// one face of a clip box): then the projection dropping `k` is one-to-one
/// on their plane and decides alone, without any 3-D orientation (whose
/// exact arithmetic is slow on exactly coplanar points).
fn common_axis_plane(a: &[P; 3], b: &[P; 3]) -> Option<usize> {
    (0..3).find(|&k| a.iter().chain(b).all(|p| p[k] == a[0][k]))
}

/// Whether `a` and `b` meet, if `a` lies in an axis plane and `b` on one
/// side of it (a cap in a face of the bounds and a triangle of a body clipped
/// to them); `None` otherwise. Then `b` meets the plane in the hull of its
/// corners on it, and the projection dropping that axis decides alone,
/// without a 3-D orientation (exact arithmetic is slow on the exactly
/// coplanar corners).
fn touching_axis_plane(a: &[P; 3], b: &[P; 3]) -> Option<bool> {
    let k = (0..3).find(|&k| a[1][k] == a[0][k] && a[2][k] == a[0][k])?;
    let f = a[0][k];
    if !(b.iter().all(|p| p[k] >= f) || b.iter().all(|p| p[k] <= f)) {
        return None;
    }
    let mut on = [[0.0; 3]; 3];
    let mut n = 0;
    for p in b.iter().filter(|p| p[k] == f) {
        on[n] = *p;
        n += 1;
    }
    Some(match n {
        0 => false,
        1 => point_in_tri_2d(on[0], *a, k),
        2 => seg_tri_2d(on[0], on[1], *a, k),
        _ => tri_tri_2d(*a, *b, k),
    })
}

/// Closed triangles in a common plane meet in projection `ax` iff an edge of
/// one meets an edge of the other or one holds a corner of the other
/// (degenerate triangles included: a segment's edges are the segment).
fn tri_tri_2d(a: [P; 3], b: [P; 3], ax: usize) -> bool {
    if outside_an_edge(&a, &b, ax) || outside_an_edge(&b, &a, ax) {
        return false;
    }
    (0..3).any(|i| (0..3).any(|j| seg_seg_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], ax)))
        || point_in_tri_2d(a[0], b, ax)
        || point_in_tri_2d(b[0], a, ax)
}

/// All of `b` lies strictly outside one edge of the non-degenerate `a` (in
/// projection `ax`): then they are apart. Exact. Disjoint triangles always
/// have such an edge (one or the other way round), so this settles the
/// common case (caps in one face of the bounds, whose long boxes overlap)
/// with a few orientations instead of every edge pair.
fn outside_an_edge(a: &[P; 3], b: &[P; 3], ax: usize) -> bool {
    let o = orient2d_dropping(a[0], a[1], a[2], ax);
    if o == 0.0 {
        return false;
    }
    (0..3).any(|k| {
        b.iter().all(|&p| {
            let s = orient2d_dropping(a[k], a[(k + 1) % 3], p, ax);
            if o > 0.0 {
                s < 0.0
            } else {
                s > 0.0
            }
        })
    })
}

/// Closest points of closed segments `p1q1` and `p2q2` (Ericson, Real-Time
/// Collision Detection 5.1.9; exactly degenerate segments are points).
fn closest_seg_seg(p1: P, q1: P, p2: P, q2: P) -> (P, P) {
    let (d1, d2, r) = (sub(q1, p1), sub(q2, p2), sub(p1, p2));
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let clamp = |x: f64| x.clamp(0.0, 1.0);
    let (s, t);
    if a == 0.0 && e == 0.0 {
        (s, t) = (0.0, 0.0);
    } else if a == 0.0 {
        (s, t) = (0.0, clamp(f / e));
    } else {
        let c = dot(d1, r);
        if e == 0.0 {
            (s, t) = (clamp(-c / a), 0.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                clamp((b * f - c * e) / denom)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                (s, t) = (clamp(-c / a), 0.0);
            } else if t0 > 1.0 {
                (s, t) = (clamp((b - c) / a), 1.0);
            } else {
                (s, t) = (s0, t0);
            }
        }
    }
    (add(p1, scale(d1, s)), add(p2, scale(d2, t)))
}

/// The foot of `p` on the plane of `t` if it falls inside the closed triangle
/// (and `t` has a plane); otherwise an edge is closer and the edge pairs cover it.
fn project_inside(p: P, t: [P; 3]) -> Option<P> {
    let (e0, e1, w) = (sub(t[1], t[0]), sub(t[2], t[0]), sub(p, t[0]));
    let (d00, d01, d11) = (dot(e0, e0), dot(e0, e1), dot(e1, e1));
    let (d20, d21) = (dot(w, e0), dot(w, e1));
    let den = d00 * d11 - d01 * d01;
    if den <= 0.0 || !den.is_finite() {
        return None;
    }
    let v = (d11 * d20 - d01 * d21) / den;
    let u = (d00 * d21 - d01 * d20) / den;
    (v >= 0.0 && u >= 0.0 && v + u <= 1.0).then(|| add(t[0], add(scale(e0, v), scale(e1, u))))
}

/// Points common to two triangles that [`triangles_intersect`] says meet
/// (floating point, so within rounding of both): where edges of each pierce
/// the other, or, for coplanar contacts, the vertices inside the other and
/// the edge-edge contacts. Relative to `a[0]`.
fn contact_points(a: [P; 3], b: [P; 3]) -> Vec<P> {
    let o = a[0];
    let (la, lb) = (a.map(|p| sub(p, o)), b.map(|p| sub(p, o)));
    let mut out = Vec::new();
    for (x, y, lx, ly) in [(a, b, la, lb), (b, a, lb, la)] {
        let ydeg = collinear(y);
        let s = x.map(|p| orient3d(y[0], y[1], y[2], p));
        for k in 0..3 {
            let m = (k + 1) % 3;
            if !seg_meets_tri(x[k], x[m], s[k], s[m], y, ydeg) {
                continue;
            }
            if (s[k] != 0.0 || s[m] != 0.0) && !ydeg {
                let t = s[k] / (s[k] - s[m]);
                out.push(add(lx[k], scale(sub(lx[m], lx[k]), t)));
            } else {
                for (e, le) in [(k, lx[k]), (m, lx[m])] {
                    if !ydeg && point_in_tri_coplanar(x[e], y) {
                        out.push(le);
                    }
                }
                for j in 0..3 {
                    let i = (j + 1) % 3;
                    if seg_seg_3d(x[k], x[m], y[j], y[i]) {
                        let (p, q) = closest_seg_seg(lx[k], lx[m], ly[j], ly[i]);
                        out.push(scale(add(p, q), 0.5));
                    }
                }
            }
        }
    }
    out
}

/// The intersection of two triangles as a segment `(p, q)` (equal points for
/// a single contact point), `None` if they do not meet. For crossing
/// triangles it is their intersection segment (within rounding); for coplanar
/// overlaps, the longest segment between contact points (vertices inside the
/// other triangle and edge crossings), which lies in the overlap.
pub fn intersection_segment(a: [P; 3], b: [P; 3]) -> Option<(P, P)> {
    if !triangles_intersect(a, b) {
        return None;
    }
    let pts = contact_points(a, b);
    let o = a[0];
    let Some(&first) = pts.first() else {
        return Some((o, o));
    };
    let mut best = (-1.0, first, first);
    for (i, &p) in pts.iter().enumerate() {
        for &q in &pts[i..] {
            let d = sub(p, q);
            let d2 = dot(d, d);
            if d2 > best.0 {
                best = (d2, p, q);
            }
        }
    }
    Some((add(o, best.1), add(o, best.2)))
}

/// A point common to two triangles that [`triangles_intersect`] says meet:
/// the midpoint of their [`intersection_segment`] (`a[0]` if they do not meet).
pub fn intersection_point(a: [P; 3], b: [P; 3]) -> P {
    match intersection_segment(a, b) {
        Some((p, q)) => add(p, scale(sub(q, p), 0.5)),
        None => a[0],
    }
}

/// Distance between two closed triangles, with a closest point on each:
/// `(d, on_a, on_b)`. `d` is 0 exactly when [`triangles_intersect`] holds
/// (both points are then [`intersection_point`]), and otherwise positive (at
/// least `f64::MIN_POSITIVE`, should rounding reach 0). Computed relative to
/// `a[0]`; ties between feature pairs go to the first in a fixed order
/// (vertices of the first on the second, vertices of the second on the
/// first, edge pairs), the first being the lexicographically smaller triangle,
/// so that swapping the arguments swaps the points and nothing else.
pub fn triangle_distance(a: [P; 3], b: [P; 3]) -> (f64, P, P) {
    // Exactly symmetric: the same computation whichever comes first.
    let lex = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne());
    if lex == Some(std::cmp::Ordering::Greater) {
        let (d, q, p) = distance_ordered(b, a);
        return (d, p, q);
    }
    distance_ordered(a, b)
}

fn distance_ordered(a: [P; 3], b: [P; 3]) -> (f64, P, P) {
    if triangles_intersect(a, b) {
        let p = intersection_point(a, b);
        return (0.0, p, p);
    }
    let o = a[0];
    let (la, lb) = (a.map(|p| sub(p, o)), b.map(|p| sub(p, o)));
    let mut best = (f64::INFINITY, la[0], lb[0]);
    let mut consider = |p: P, q: P| {
        let d = sub(p, q);
        let d2 = dot(d, d);
        if d2 < best.0 {
            best = (d2, p, q);
        }
    };
    for &p in &la {
        if let Some(q) = project_inside(p, lb) {
            consider(p, q);
        }
    }
    for &q in &lb {
        if let Some(p) = project_inside(q, la) {
            consider(p, q);
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            let (p, q) = closest_seg_seg(la[i], la[(i + 1) % 3], lb[j], lb[(j + 1) % 3]);
            consider(p, q);
        }
    }
    let d = best.0.sqrt().max(f64::MIN_POSITIVE);
    (d, add(o, best.1), add(o, best.2))
}

/// The part of triangle `t` inside the closed box `w`, as a fan of triangles
/// (Sutherland-Hodgman against the six faces, clipped coordinates set exactly
/// to the face's value). Degenerate pieces stand for a contact of a point or
/// segment; no pieces if the triangle misses the box. A triangle inside the
/// box is returned as it is.
pub fn part_in_box(t: [P; 3], w: &Aabb) -> Vec<[P; 3]> {
    let tb = Aabb::of_points(&t);
    if (0..3).all(|k| w.min[k] <= tb.min[k] && tb.max[k] <= w.max[k]) {
        return vec![t];
    }
    if !tb.overlaps(w) {
        return Vec::new();
    }
    let mut poly: Vec<P> = t.to_vec();
    let mut next = Vec::with_capacity(9);
    for k in 0..3 {
        for (bound, keep_above) in [(w.min[k], true), (w.max[k], false)] {
            let inside = |p: &P| {
                if keep_above {
                    p[k] >= bound
                } else {
                    p[k] <= bound
                }
            };
            next.clear();
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (ip, iq) = (inside(&p), inside(&q));
                if ip {
                    next.push(p);
                }
                if ip != iq {
                    let s = (bound - p[k]) / (q[k] - p[k]);
                    let mut x = add(p, scale(sub(q, p), s));
                    x[k] = bound;
                    next.push(x);
                }
            }
            std::mem::swap(&mut poly, &mut next);
            if poly.is_empty() {
                return Vec::new();
            }
        }
    }
    match poly.len() {
        1 => vec![[poly[0]; 3]],
        2 => vec![[poly[0], poly[1], poly[1]]],
        n => (1..n - 1)
            .map(|i| [poly[0], poly[i], poly[i + 1]])
            .collect(),
    }
}

/// The point of triangle `t` closest to `p` (Ericson, Real-Time Collision
/// Detection 5.1.5: by the Voronoi region of `p`), computed relative to
/// `t[0]` so that world coordinates keep their digits.
pub fn closest_on_triangle(p: [f64; 3], t: [[f64; 3]; 3]) -> [f64; 3] {
    let (a, b, c) = (t[0], t[1], t[2]);
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        // Degenerate (zero-area) triangle: the nearest of its corners.
        return [a, b, c]
            .into_iter()
            .min_by(|x, y| dist2(p, *x).total_cmp(&dist2(p, *y)))
            .unwrap_or(a);
    }
    let (v, w) = (vb / denom, vc / denom);
    add(a, add(scale(ab, v), scale(ac, w)))
}
