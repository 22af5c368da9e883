//! The cut's directed edges as closed loops, and the loops' areas and
//! nesting (exact orientation signs).

use super::{cmp_uv, same_direction};
use crate::geometry::predicates::orient2d;

/// Splits the directed edges (sorted by origin, every point with as many in as
/// out) into closed loops. At a point with several outgoing edges, the loop
/// takes the first one clockwise from the edge it came by, so that loops that
/// touch at a point are separated wherever the region (on the left) is.
pub(super) fn trace_loops(points: &[[f64; 2]], edges: &[(u32, u32)]) -> Vec<Vec<u32>> {
    let np = points.len();
    let mut start = vec![0usize; np + 1];
    for &(p, _) in edges {
        start[p as usize + 1] += 1;
    }
    for k in 0..np {
        start[k + 1] += start[k];
    }
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    for e0 in 0..edges.len() {
        if used[e0] {
            continue;
        }
        let mut l = Vec::new();
        let mut e = e0;
        loop {
            used[e] = true;
            l.push(edges[e].0);
            let (p, v) = edges[e];
            let range = start[v as usize]..start[v as usize + 1];
            let mut next = if range.len() == 1 {
                range.start
            } else {
                first_clockwise(points, p, v, edges, range.clone())
            };
            if next == e0 {
                break;
            }
            if used[next] {
                // Only for inconsistent input: any edge still free.
                match range.clone().find(|&x| !used[x]) {
                    Some(x) => next = x,
                    None => break,
                }
            }
            e = next;
        }
        loops.push(l);
    }
    loops
}

/// Of the edges in `range` (all leaving `v`), the one reached first turning
/// clockwise from the direction back to `p`.
fn first_clockwise(
    points: &[[f64; 2]],
    p: u32,
    v: u32,
    edges: &[(u32, u32)],
    range: std::ops::Range<usize>,
) -> usize {
    let (pp, pv) = (points[p as usize], points[v as usize]);
    // 0: clockwise of the back direction, up to and including opposite to it;
    // 1: counter-clockwise of it; 2: along it (a full turn).
    let half = |w: [f64; 2]| {
        let o = orient2d(pv, pp, w);
        if o < 0.0 {
            0
        } else if o > 0.0 {
            1
        } else if same_direction(pv, pp, w) {
            2
        } else {
            0
        }
    };
    let mut best = range.start;
    let mut best_w = points[edges[best].1 as usize];
    let mut best_h = half(best_w);
    for x in range.skip(1) {
        let w = points[edges[x].1 as usize];
        let h = half(w);
        // `w` comes first when it is in an earlier half, or in the same half
        // and counter-clockwise of the best so far (a smaller clockwise turn).
        let earlier = h < best_h || (h == best_h && h < 2 && orient2d(pv, best_w, w) > 0.0);
        if earlier {
            best = x;
            best_w = w;
            best_h = h;
        }
    }
    best
}

/// Twice the signed area of a loop. Where rounding could flip its sign (a
/// sliver loop), the sign is taken exactly from the turn at the loop's
/// lowest-leftmost point instead, and only the sign is meaningful.
pub(super) fn twice_area(points: &[[f64; 2]], l: &[u32]) -> f64 {
    let o = points[l[0] as usize];
    let (mut s, mut size) = (0.0, 0.0);
    for k in 1..l.len().saturating_sub(1) {
        let (p, q) = (points[l[k] as usize], points[l[k + 1] as usize]);
        let (x, y) = ((p[0] - o[0]) * (q[1] - o[1]), (p[1] - o[1]) * (q[0] - o[0]));
        s += x - y;
        size += x.abs() + y.abs();
    }
    if s.abs() > 1e-9 * size {
        return s;
    }
    let n = l.len();
    let m = (0..n)
        .min_by(|&x, &y| cmp_uv(points[l[x] as usize], points[l[y] as usize]))
        .unwrap_or(0);
    let at = |k: usize| points[l[k % n] as usize];
    orient2d(at(m + n - 1), at(m), at(m + 1))
}

/// Whether the loop `hole` lies inside the loop `outer` (judged at its first
/// point not on `outer`).
pub(super) fn contains(points: &[[f64; 2]], outer: &[u32], hole: &[u32]) -> bool {
    for &h in hole {
        if let Some(w) = winding(points, outer, points[h as usize]) {
            return w != 0;
        }
    }
    false
}

/// The winding number of `l` around `p`, or None when `p` is on `l`.
fn winding(points: &[[f64; 2]], l: &[u32], p: [f64; 2]) -> Option<i32> {
    let mut w = 0;
    for k in 0..l.len() {
        let a = points[l[k] as usize];
        let b = points[l[(k + 1) % l.len()] as usize];
        let o = orient2d(a, b, p);
        if o == 0.0 && within(a, b, p) {
            return None;
        }
        if a[1] <= p[1] {
            if b[1] > p[1] && o > 0.0 {
                w += 1;
            }
        } else if b[1] <= p[1] && o < 0.0 {
            w -= 1;
        }
    }
    Some(w)
}

/// For `p` collinear with `a`, `b`: whether it lies on the closed segment.
pub(super) fn within(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    (0..2).all(|k| a[k].min(b[k]) <= p[k] && p[k] <= a[k].max(b[k]))
}
