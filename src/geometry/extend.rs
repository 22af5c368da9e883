//! A NURBS surface extended along the tangent continuation of one of its
//! edges, until it meets another surface: `Y abuts X extend;` for a fault
//! digitised a little short of the one it ends on (docs/language.md).
//!
//! The extension is exact B-spline algebra, not a resampling: at the edge
//! the clamped end knot drops to multiplicity `p` and a new end knot of
//! multiplicity `p + 1` follows, with `p` new control points per line of
//! the net, evenly spaced on the straight line from its edge point. Between
//! the old and the new end knot every line is then a Bézier segment of
//! collinear, evenly spaced points, so the added strip is ruled and
//! straight along the extension, and the surface before the old end is
//! unchanged (the basis functions there do not see the new knots). The
//! direction of each line is the net's last leg (`P_end - P_prev`), the
//! edge tangent of a clamped B-spline.
//!
//! Each line is extended by its own length: the distance along its
//! direction from its edge point to the target's sampled mid-surface, plus a
//! margin, across the shortest gap: no line runs farther than the nearer
//! half of the edge's lines do (see [`across_the_gap`]). The surface's edge is an affine combination of the lines' new
//! end points (the basis functions sum to one, with or without weights), so
//! against a planar target the extended edge lies exactly on the plane
//! through those end points.

use super::nurbs::{NurbsError, Surface};
use super::sampled::SurfaceGrid;
use super::vec3::{add, cross, dot, scale, sub, unit};

/// Which edge of a surface: the first or last row (u) or column (v) of
/// its control net.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Edge {
    UStart,
    UEnd,
    VStart,
    VEnd,
}

impl Edge {
    pub const ALL: [Edge; 4] = [Edge::UStart, Edge::UEnd, Edge::VStart, Edge::VEnd];

    /// Whether the edge ends the u direction (a row of the net).
    pub fn along_u(self) -> bool {
        matches!(self, Edge::UStart | Edge::UEnd)
    }

    fn at_end(self) -> bool {
        matches!(self, Edge::UEnd | Edge::VEnd)
    }
}

/// How far each line of the net runs from an edge to the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    pub edge: Edge,
    /// Per line crossing the edge: the distance from its edge point along
    /// its direction to the target; 0 where the surface already crosses it.
    pub lengths: Vec<f64>,
    /// Lines that meet the target (ahead of the edge or already behind it).
    pub hits: usize,
}

impl Reach {
    /// The largest distance a line travels to the target.
    pub fn largest(&self) -> f64 {
        self.lengths.iter().copied().fold(0.0, f64::max)
    }
}

/// The control points of the line crossing `edge` at index `k` (a row for
/// a v edge, a column for a u edge), from the edge inward.
fn line(s: &Surface, edge: Edge, k: usize) -> Vec<[f64; 3]> {
    let (nu, nv) = (s.nu(), s.nv());
    let at = |i: usize, j: usize| s.control_point(i, j).unwrap_or([0.0; 3]);
    match edge {
        Edge::UStart => (0..nu).map(|i| at(i, k)).collect(),
        Edge::UEnd => (0..nu).rev().map(|i| at(i, k)).collect(),
        Edge::VStart => (0..nv).map(|j| at(k, j)).collect(),
        Edge::VEnd => (0..nv).rev().map(|j| at(k, j)).collect(),
    }
}

fn lines(s: &Surface, edge: Edge) -> usize {
    if edge.along_u() {
        s.nv()
    } else {
        s.nu()
    }
}

/// The edge point of a line and its outward unit direction (the first leg
/// of non-zero length), with the line's polygon length.
fn ray(points: &[[f64; 3]]) -> Option<([f64; 3], [f64; 3], f64)> {
    let origin = *points.first()?;
    let dir = points[1..].iter().find_map(|&p| unit(sub(origin, p)))?;
    let length = points
        .windows(2)
        .map(|w| super::vec3::dist(w[0], w[1]))
        .sum();
    Some((origin, dir, length))
}

/// Quads per side of a block of the target grid: a ray is tested against a
/// block's box before its triangles.
const BLOCK: usize = 8;

/// The target's quads in blocks of [`BLOCK`] x [`BLOCK`], each with its box.
struct Target<'a> {
    grid: &'a SurfaceGrid,
    /// (first quad row, first quad column, box min, box max).
    blocks: Vec<(usize, usize, [f64; 3], [f64; 3])>,
}

impl<'a> Target<'a> {
    fn new(grid: &'a SurfaceGrid) -> Target<'a> {
        let mut blocks = Vec::new();
        let (nu, nv) = (grid.nu, grid.nv);
        for i0 in (0..nu.saturating_sub(1)).step_by(BLOCK) {
            for j0 in (0..nv.saturating_sub(1)).step_by(BLOCK) {
                let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
                for i in i0..=(i0 + BLOCK).min(nu - 1) {
                    for j in j0..=(j0 + BLOCK).min(nv - 1) {
                        let p = grid.positions[grid.index(i, j)];
                        for k in 0..3 {
                            lo[k] = lo[k].min(p[k]);
                            hi[k] = hi[k].max(p[k]);
                        }
                    }
                }
                blocks.push((i0, j0, lo, hi));
            }
        }
        Target { grid, blocks }
    }

    /// The parameter `t` in `(lo, hi]` nearest to 0 where the ray meets a
    /// triangle of the target (Möller-Trumbore).
    fn cast(&self, origin: [f64; 3], dir: [f64; 3], lo: f64, hi: f64) -> Option<f64> {
        let g = self.grid;
        let mut best: Option<f64> = None;
        for &(i0, j0, bmin, bmax) in &self.blocks {
            if !slab(origin, dir, lo, hi, bmin, bmax) {
                continue;
            }
            for i in i0 + 1..=(i0 + BLOCK).min(g.nu - 1) {
                for j in j0 + 1..=(j0 + BLOCK).min(g.nv - 1) {
                    let p = |a: usize, b: usize| g.positions[g.index(a, b)];
                    let quad = [p(i - 1, j - 1), p(i, j - 1), p(i, j), p(i - 1, j)];
                    for tri in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
                        if let Some(t) = hit(tri, origin, dir) {
                            if t > lo && t <= hi && best.is_none_or(|b| t.abs() < b.abs()) {
                                best = Some(t);
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// Whether the segment `origin + t dir`, t in `[lo, hi]`, meets the box
/// (grown by a relative slack, so a hit on a face is not lost).
fn slab(origin: [f64; 3], dir: [f64; 3], lo: f64, hi: f64, bmin: [f64; 3], bmax: [f64; 3]) -> bool {
    let (mut t0, mut t1) = (lo, hi);
    for k in 0..3 {
        let pad = 1e-9 * (1.0 + bmax[k].abs().max(bmin[k].abs()));
        let (a, b) = (bmin[k] - pad, bmax[k] + pad);
        if dir[k].abs() < 1e-300 {
            if origin[k] < a || origin[k] > b {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((a - origin[k]) / dir[k], (b - origin[k]) / dir[k]);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Where the line `origin + t dir` crosses triangle `tri` (edges included).
fn hit(tri: [[f64; 3]; 3], origin: [f64; 3], dir: [f64; 3]) -> Option<f64> {
    let e1 = sub(tri[1], tri[0]);
    let e2 = sub(tri[2], tri[0]);
    let p = cross(dir, e2);
    let det = dot(e1, p);
    if det.abs() <= 1e-12 * super::vec3::norm(e1) * super::vec3::norm(e2) {
        return None;
    }
    let s = sub(origin, tri[0]);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(dir, q) / det;
    const SLACK: f64 = 1e-9;
    if u < -SLACK || v < -SLACK || u + v > 1.0 + SLACK {
        return None;
    }
    Some(dot(e2, q) / det)
}

/// How far each line of `s` runs to `target` from each edge, within
/// `limit`; the edge most lines meet the target from (ties: the shortest
/// largest run, then edge order). `None` when no line meets it. A point
/// beyond `inside` (when given) is not a meeting: a fault extended out of
/// the model's bounds does not reach.
pub fn reach(
    s: &Surface,
    target: &SurfaceGrid,
    limit: f64,
    inside: Option<&super::aabb::Aabb>,
) -> Option<Reach> {
    let within =
        |p: [f64; 3]| inside.is_none_or(|b| (0..3).all(|k| p[k] >= b.min[k] && p[k] <= b.max[k]));
    let target = Target::new(target);
    let mut best: Option<Reach> = None;
    for edge in Edge::ALL {
        let mut lengths: Vec<Option<f64>> = Vec::new();
        for k in 0..lines(s, edge) {
            let points = line(s, edge, k);
            let found = ray(&points).and_then(|(o, d, _)| {
                // Already across the target: a leg of the line's own
                // polygon crosses it (not the straight way back from the
                // edge, which a curved line leaves).
                if crosses(&target, &points) {
                    return Some(0.0);
                }
                target
                    .cast(o, d, 0.0, limit)
                    .filter(|&t| within(add(o, scale(d, t))))
            });
            lengths.push(found);
        }
        let hits = lengths.iter().flatten().count();
        if hits == 0 {
            continue;
        }
        let reach = Reach {
            edge,
            lengths: fill_gaps(&across_the_gap(&lengths)),
            hits,
        };
        let better = match &best {
            None => true,
            Some(b) => hits > b.hits || (hits == b.hits && reach.largest() < b.largest()),
        };
        if better {
            best = Some(reach);
        }
    }
    best
}

/// The runs of the lines of one edge, across the shortest gap: the part of
/// the edge nearest the target (the nearer half of the lines that run on to
/// meet it) runs on to it line by line, and a line that would run farther
/// than that half's longest run stops there, a free tip beside the target.
/// A fault digitised short of the one it ends on is extended across the gap
/// where it is nearest, not by the kilometres its corner lines run along
/// the target (past its end, or at a grazing angle) before they meet it.
/// Lines already across (at 0: their control polygon crosses, which does
/// not always mean the surface does inside the bounds) do not count; misses
/// stay misses.
fn across_the_gap(lengths: &[Option<f64>]) -> Vec<Option<f64>> {
    let mut runs: Vec<f64> = lengths
        .iter()
        .flatten()
        .copied()
        .filter(|&l| l > 0.0)
        .collect();
    if runs.is_empty() {
        return lengths.to_vec();
    }
    runs.sort_by(f64::total_cmp);
    let cap = runs[runs.len() / 2];
    lengths.iter().map(|l| l.map(|l| l.min(cap))).collect()
}

/// Whether a leg of the polygon `points` (from the edge point inward)
/// crosses the target, the edge point itself included.
fn crosses(target: &Target, points: &[[f64; 3]]) -> bool {
    points.windows(2).any(|w| {
        let d = sub(w[1], w[0]);
        let length = super::vec3::norm(d);
        let from = -1e-9 * (1.0 + length);
        unit(d).is_some_and(|u| target.cast(w[0], u, from, length).is_some())
    })
}

/// A line that misses the target (it runs past its edge) takes the length
/// of the nearest line that meets it, the lower index on a tie, so that the
/// extended edge stays straight where the target ends.
fn fill_gaps(lengths: &[Option<f64>]) -> Vec<f64> {
    (0..lengths.len())
        .map(|k| {
            (0..lengths.len())
                .filter_map(|j| lengths[j].map(|l| (k.abs_diff(j), j, l)))
                .min_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)))
                .map_or(0.0, |(_, _, l)| l)
        })
        .collect()
}

/// `s` extended at `edge`: line `k` of the net is continued straight by
/// `lengths[k]` (0 leaves it ending where it did, as a degenerate strip).
/// The parameter domain grows by the original domain times the largest
/// length over the longest line's length, at most doubling it, so the
/// extension is sampled about as densely as the surface.
pub fn extend(s: &Surface, edge: Edge, lengths: &[f64]) -> Result<Surface, NurbsError> {
    let (p, q) = (s.degree_u(), s.degree_v());
    let degree = if edge.along_u() { p } else { q };
    let count = lines(s, edge);
    let mut ends = Vec::with_capacity(count);
    let mut longest: f64 = 0.0;
    for k in 0..count {
        let pts = line(s, edge, k);
        let (origin, dir, own) = ray(&pts).unwrap_or((pts[0], [0.0; 3], 0.0));
        longest = longest.max(own);
        let added = lengths.get(k).copied().unwrap_or(0.0).max(0.0);
        ends.push((origin, scale(dir, added)));
    }
    let (k0, k1) = if edge.along_u() {
        s.domain_u()
    } else {
        s.domain_v()
    };
    let largest = lengths.iter().copied().fold(0.0, f64::max);
    let grow = if longest > 0.0 {
        (largest / longest).min(1.0)
    } else {
        1.0
    };
    let e = (k1 - k0) * grow.max(1e-6);
    let knots = if edge.along_u() {
        s.knots_u()
    } else {
        s.knots_v()
    };
    let knots: Vec<f64> = if edge.at_end() {
        let mut k = knots[..knots.len() - 1].to_vec();
        k.extend(std::iter::repeat_n(k1 + e, degree + 1));
        k
    } else {
        let mut k: Vec<f64> = std::iter::repeat_n(k0 - e, degree + 1).collect();
        k.extend_from_slice(&knots[1..]);
        k
    };
    let (nu, nv) = (s.nu(), s.nv());
    let (nu2, nv2) = if edge.along_u() {
        (nu + degree, nv)
    } else {
        (nu, nv + degree)
    };
    let mut points = Vec::with_capacity(nu2 * nv2);
    let mut weights = Vec::with_capacity(nu2 * nv2);
    // The new point `m` (1..=degree) of line `k`, and its weight.
    let added = |k: usize, m: usize| {
        let (origin, step) = ends[k];
        add(origin, scale(step, m as f64 / degree as f64))
    };
    let edge_weight = |k: usize| match edge {
        Edge::UStart => s.weight(0, k),
        Edge::UEnd => s.weight(nu - 1, k),
        Edge::VStart => s.weight(k, 0),
        Edge::VEnd => s.weight(k, nv - 1),
    };
    for i in 0..nu2 {
        for j in 0..nv2 {
            let (pt, w) = match edge {
                Edge::UStart if i < degree => (added(j, degree - i), edge_weight(j)),
                Edge::UStart => (
                    s.control_point(i - degree, j).unwrap_or_default(),
                    s.weight(i - degree, j),
                ),
                Edge::UEnd if i >= nu => (added(j, i - nu + 1), edge_weight(j)),
                Edge::VStart if j < degree => (added(i, degree - j), edge_weight(i)),
                Edge::VStart => (
                    s.control_point(i, j - degree).unwrap_or_default(),
                    s.weight(i, j - degree),
                ),
                Edge::VEnd if j >= nv => (added(i, j - nv + 1), edge_weight(i)),
                Edge::UEnd | Edge::VEnd => {
                    (s.control_point(i, j).unwrap_or_default(), s.weight(i, j))
                }
            };
            points.push(pt);
            weights.push(w.unwrap_or(1.0));
        }
    }
    let (ku, kv) = if edge.along_u() {
        (knots, s.knots_v().to_vec())
    } else {
        (s.knots_u().to_vec(), knots)
    };
    Surface::new(p, q, ku, kv, nu2, nv2, points, weights)
}
