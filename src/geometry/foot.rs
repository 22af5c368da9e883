//! Foot points: the closest point of a fault's mid-surface to a point, and the
//! signed distance to it along the fault's oriented normal.
//!
//! A cut asks two questions of the cutting fault Y for many points p: on which
//! side of Y is p (the sign of its distance), and where exactly does an edge
//! cross one of Y's faces. [`Projector`] answers both from Y's exact NURBS
//! surface, using the sampled grid of Y's body only to start from:
//!
//! - [`Projector::foot`] finds the nearest sample (a coarse search over a
//!   sub-grid, then a walk to the best neighbour), then minimises |S(u,v) - p|
//!   by Gauss-Newton steps, clamped
//!   to the domain. It is a pure function of p: the same bits in give the
//!   same bits out, whatever was asked before, which is what lets vertices
//!   that share a position be classified and cut alike.
//! - [`Projector::side_hint`] is the quick version for classification: the
//!   signed distance to the tangent plane at the nearest sample, the walk
//!   starting where the previous query ended. Its error is far below the
//!   sample spacing on faults of gentle curvature, so it decides the side of
//!   any point farther than [`Projector::margin`] from the level asked; the
//!   rest go through [`Projector::foot`].
//!
//! Beyond Y's edge the foot is clamped to the boundary and the distance is
//! taken to the tangent plane there: Y continues as its own tangent plane,
//! and [`Foot::inside`] says the foot is not on the surface proper.
//!
//! Orientation (docs/language.md): the hanging wall is the side the normal points to,
//! the normal oriented with a non-negative z component; for a vertical fault
//! east, then north. A curved fault is oriented once, by its area-weighted
//! mean normal, so that "hanging wall" means one side of the whole fault.

use super::nurbs::{sample_parameters, Surface};
use super::sampled::SurfaceGrid;
use super::vec3::{cross, dist, dist2, dot, sub, unit};

/// The closest point of the mid-surface to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foot {
    pub u: f64,
    pub v: f64,
    pub point: [f64; 3],
    /// Unit normal at the foot, oriented (hanging wall side).
    pub normal: [f64; 3],
    /// Distance from the foot along `normal`: positive on the hanging wall.
    pub distance: f64,
    /// The query point projects onto the surface proper, not onto its
    /// tangent continuation beyond an edge.
    pub inside: bool,
    /// How far the query point lies beyond the foot along the unit tangents
    /// `S_u / |S_u|` and `S_v / |S_v|` (zero to rounding unless the foot is
    /// on an edge): with the parameters, coordinates that continue across
    /// the edges of the surface.
    pub beyond: [f64; 2],
    /// The unit tangents `S_u / |S_u|` and `S_v / |S_v|` at the foot (the
    /// axes of `beyond`, as [`Projector::tangents`] gives them): the tip
    /// tapers' gradient, without evaluating the surface again.
    pub tangents: [[f64; 3]; 2],
}

/// Closest points on one fault's mid-surface.
pub struct Projector<'a> {
    surface: &'a Surface,
    grid: &'a SurfaceGrid,
    pu: Vec<f64>,
    pv: Vec<f64>,
    /// +1 or -1: the orientation that makes normals point to the hanging wall.
    sign: f64,
    /// Largest distance between neighbouring samples.
    spacing: f64,
    /// Sub-grid strides of the coarse search.
    stride: (usize, usize),
    /// Length scale for convergence tests.
    scale: f64,
    /// Area-weighted mean normal, oriented, unit (+z if undefined).
    mean: [f64; 3],
    /// [`Projector::sure`]'s bound on the error of [`Projector::side_hint`]:
    /// absolute, and relative to the distance.
    sure_abs: f64,
    sure_rel: f64,
    lengths: (f64, f64),
}

/// Newton iterations at most; a foot converges in a handful from a sample.
const MAX_NEWTON: usize = 40;

impl<'a> Projector<'a> {
    /// `grid` must be `surface` sampled on its full domain (as the body's grid
    /// is), at least 2 x 2 samples.
    pub fn new(surface: &'a Surface, grid: &'a SurfaceGrid) -> Projector<'a> {
        let (u0, u1) = surface.domain_u();
        let (v0, v1) = surface.domain_v();
        let pu = sample_parameters(grid.nu, u0, u1);
        let pv = sample_parameters(grid.nv, v0, v1);
        let mut mean = [0.0; 3];
        let mut spacing: f64 = 0.0;
        // The smallest cosine between neighbouring sample normals.
        let mut cos: f64 = 1.0;
        for i in 0..grid.nu {
            for j in 0..grid.nv {
                let k = grid.index(i, j);
                let p = grid.positions[k];
                if i + 1 < grid.nu {
                    let q = grid.index(i + 1, j);
                    spacing = spacing.max(dist(p, grid.positions[q]));
                    cos = cos.min(dot(grid.normals[k], grid.normals[q]));
                }
                if j + 1 < grid.nv {
                    let q = grid.index(i, j + 1);
                    spacing = spacing.max(dist(p, grid.positions[q]));
                    cos = cos.min(dot(grid.normals[k], grid.normals[q]));
                }
                if i + 1 < grid.nu && j + 1 < grid.nv {
                    let a = sub(grid.positions[grid.index(i + 1, j + 1)], p);
                    let b = sub(
                        grid.positions[grid.index(i, j + 1)],
                        grid.positions[grid.index(i + 1, j)],
                    );
                    let c = cross(a, b);
                    for k in 0..3 {
                        mean[k] += c[k];
                    }
                }
            }
        }
        let sign = orientation(mean);
        let mean =
            unit([mean[0] * sign, mean[1] * sign, mean[2] * sign]).unwrap_or([0.0, 0.0, 1.0]);
        let lengths = lengths(grid, &pu, &pv);
        let cos = cos.clamp(-1.0, 1.0);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let scale = surface.size().max(f64::MIN_POSITIVE);
        Projector {
            // Where the nearest sample is at most a spacing from the foot, and
            // the normals there differ by at most the largest neighbour angle,
            // the tangent plane's distance is off by at most spacing * sin
            // plus |d| * (1 - cos); doubled for safety, plus rounding.
            sure_abs: 2.0 * spacing * sin + 1e-9 * scale,
            sure_rel: 2.0 * (1.0 - cos),
            mean,
            lengths,
            surface,
            grid,
            pu,
            pv,
            sign,
            spacing,
            stride: (grid.nu.div_ceil(8).max(1), grid.nv.div_ceil(8).max(1)),
            scale,
        }
    }

    /// The area-weighted mean unit normal, oriented to the hanging wall.
    pub fn mean_normal(&self) -> [f64; 3] {
        self.mean
    }

    /// +1 when `S_u x S_v` points to the hanging wall, else -1.
    pub fn orientation(&self) -> f64 {
        self.sign
    }

    /// How far `(u, v)` is from the domain's boundary, in lengths along the
    /// surface (see [`Projector::lengths`]).
    pub fn edge_distance(&self, u: f64, v: f64) -> f64 {
        let (u0, u1) = self.surface.domain_u();
        let (v0, v1) = self.surface.domain_v();
        let (lu, lv) = self.lengths;
        ((u - u0).min(u1 - u) * lu).min((v - v0).min(v1 - v) * lv)
    }

    /// The unit tangents `S_u / |S_u|` and `S_v / |S_v|` at `(u, v)` (the
    /// axes of [`Foot::beyond`]). First order only: the tip tapers ask it
    /// for many points.
    pub fn tangents(&self, u: f64, v: f64) -> [[f64; 3]; 2] {
        let [_, du, dv] = self.surface.first_partials(u, v);
        unit_tangents(du, dv)
    }

    /// The domain of the surface: `((u0, u1), (v0, v1))`.
    pub fn domain(&self) -> ((f64, f64), (f64, f64)) {
        (self.surface.domain_u(), self.surface.domain_v())
    }

    /// A sample spacing: the distance within which the quick distance of
    /// [`Projector::side_hint`] is taken as possibly inexact by callers that
    /// want exact distances near a level.
    pub fn margin(&self) -> f64 {
        self.spacing
    }

    /// Whether the quick distance `quick` ([`Projector::side_hint`]) is
    /// certainly on the same side of `level` as the exact one: farther from
    /// it than the hint's error bound (from the sample spacing and the
    /// largest angle between neighbouring normals; zero for a plane).
    pub fn sure(&self, quick: f64, level: f64) -> bool {
        (quick - level).abs() > self.hint_error(quick)
    }

    /// The bound on the error of the quick distance `quick` that
    /// [`Projector::sure`] uses.
    pub fn hint_error(&self, quick: f64) -> f64 {
        self.sure_abs + quick.abs() * self.sure_rel
    }

    /// Mean lengths of the surface per unit of u and of v (from the
    /// samples): chart coordinates `(u * lu, v * lv)` are roughly isometric.
    pub fn lengths(&self) -> (f64, f64) {
        self.lengths
    }

    /// The signed distance from `p` to the tangent plane at its nearest
    /// sample, walking from `hint` (updated to the nearest sample).
    pub fn side_hint(&self, p: [f64; 3], hint: &mut (usize, usize)) -> f64 {
        *hint = self.walk(p, *hint);
        let k = self.grid.index(hint.0, hint.1);
        self.sign * dot(sub(p, self.grid.positions[k]), self.grid.normals[k])
    }

    /// The parameters of sample `(i, j)`.
    pub fn sample_params(&self, (i, j): (usize, usize)) -> (f64, f64) {
        (self.pu[i], self.pv[j])
    }

    /// The foot of `p` (a pure function of `p`).
    pub fn foot(&self, p: [f64; 3]) -> Foot {
        let start = self.walk(p, self.coarse(p));
        self.foot_from(p, (self.pu[start.0], self.pv[start.1]))
    }

    /// The foot of `p`, starting from the sample nearest to it found by a
    /// walk from `hint` (updated). Quicker than [`Projector::foot`] for a
    /// run of nearby points, but it depends on the hint.
    pub fn foot_near(&self, p: [f64; 3], hint: &mut (usize, usize)) -> Foot {
        *hint = self.walk(p, *hint);
        self.foot_from(p, (self.pu[hint.0], self.pv[hint.1]))
    }

    /// The foot of `p` by Newton steps from parameters `(u, v)`.
    pub fn foot_from(&self, p: [f64; 3], (mut u, mut v): (f64, f64)) -> Foot {
        let (u0, u1) = self.surface.domain_u();
        let (v0, v1) = self.surface.domain_v();
        // Steps below 1e-10 of the domain move the foot by far less than any
        // tolerance (the distance error is second order in them); a step that
        // does not shrink means rounding has taken over. Such a last step is
        // not taken, so the derivatives at hand are the foot's.
        let tiny = 1e-10 * ((u1 - u0) + (v1 - v0));
        let mut last = f64::INFINITY;
        let mut at = None;
        for _ in 0..MAX_NEWTON {
            // Gauss-Newton: the residual terms of the Hessian are the
            // distance times the curvature, small where feet are asked for
            // exactly (near the surface), so convergence stays quadratic in
            // practice at half the cost of second derivatives.
            let (s, su, sv) = self.surface.first_derivatives(u, v);
            let r = sub(s, p);
            let g = [dot(r, su), dot(r, sv)];
            let (a, b, c) = (dot(su, su), dot(su, sv), dot(sv, sv));
            let det = a * c - b * b;
            if det.is_nan() || det <= 0.0 || !det.is_finite() {
                at = Some((s, su, sv));
                break;
            }
            let du = -(c * g[0] - b * g[1]) / det;
            let dv = -(a * g[1] - b * g[0]) / det;
            let (nu, nv) = ((u + du).clamp(u0, u1), (v + dv).clamp(v0, v1));
            let moved = (nu - u).abs() + (nv - v).abs();
            if moved <= tiny || (moved < 1e3 * tiny && moved >= 0.5 * last) {
                at = Some((s, su, sv));
                break;
            }
            (u, v) = (nu, nv);
            last = moved;
        }
        let (point, su, sv) = at.unwrap_or_else(|| self.surface.first_derivatives(u, v));
        let n = match unit(cross(su, sv)) {
            Some(n) => n,
            None => self.surface.normal(u, v),
        };
        let n = [n[0] * self.sign, n[1] * self.sign, n[2] * self.sign];
        let r = sub(p, point);
        let distance = dot(r, n);
        let lateral = dist(r, [distance * n[0], distance * n[1], distance * n[2]]);
        let on_edge = u == u0 || u == u1 || v == v0 || v == v1;
        let along = |t: [f64; 3]| unit(t).map_or(0.0, |t| dot(r, t));
        Foot {
            beyond: [along(su), along(sv)],
            tangents: unit_tangents(su, sv),
            u,
            v,
            point,
            normal: n,
            distance,
            inside: !on_edge || lateral <= 1e-9 * self.scale,
        }
    }

    /// The nearest sample of a sub-grid that includes the corners.
    fn coarse(&self, p: [f64; 3]) -> (usize, usize) {
        let g = self.grid;
        let (su, sv) = self.stride;
        let mut best = (f64::INFINITY, (0, 0));
        let mut i = 0;
        loop {
            let mut j = 0;
            loop {
                let d = dist2(p, g.positions[g.index(i, j)]);
                if d < best.0 {
                    best = (d, (i, j));
                }
                if j + 1 == g.nv {
                    break;
                }
                j = (j + sv).min(g.nv - 1);
            }
            if i + 1 == g.nu {
                break;
            }
            i = (i + su).min(g.nu - 1);
        }
        best.1
    }

    /// Walks from `start` to a sample no farther from `p` than its eight
    /// neighbours.
    fn walk(&self, p: [f64; 3], start: (usize, usize)) -> (usize, usize) {
        let g = self.grid;
        let (mut i, mut j) = (start.0.min(g.nu - 1), start.1.min(g.nv - 1));
        let mut best = dist2(p, g.positions[g.index(i, j)]);
        let nv = g.nv as isize;
        // Index offsets of the neighbours, in the order of `NEIGHBOURS`.
        let offsets = NEIGHBOURS.map(|(di, dj)| di * nv + dj);
        loop {
            if i > 0 && j > 0 && i + 1 < g.nu && j + 1 < g.nv {
                // Away from the grid's edges: every neighbour exists.
                let k = g.index(i, j) as isize;
                let mut next = None;
                for (n, o) in offsets.iter().enumerate() {
                    let d = dist2(p, g.positions[(k + o) as usize]);
                    if d < best {
                        best = d;
                        next = Some(n);
                    }
                }
                match next {
                    Some(n) => {
                        let (di, dj) = NEIGHBOURS[n];
                        (i, j) = ((i as isize + di) as usize, (j as isize + dj) as usize);
                        continue;
                    }
                    None => return (i, j),
                }
            }
            let mut next = None;
            for (di, dj) in NEIGHBOURS {
                let (ni, nj) = (i as isize + di, j as isize + dj);
                if ni < 0 || nj < 0 || ni as usize >= g.nu || nj as usize >= g.nv {
                    continue;
                }
                let d = dist2(p, g.positions[g.index(ni as usize, nj as usize)]);
                if d < best {
                    best = d;
                    next = Some((ni as usize, nj as usize));
                }
            }
            match next {
                Some(n) => (i, j) = n,
                None => return (i, j),
            }
        }
    }
}

/// `S_u / |S_u|` and `S_v / |S_v|`, x and y where a derivative vanishes.
fn unit_tangents(su: [f64; 3], sv: [f64; 3]) -> [[f64; 3]; 2] {
    [
        unit(su).unwrap_or([1.0, 0.0, 0.0]),
        unit(sv).unwrap_or([0.0, 1.0, 0.0]),
    ]
}

const NEIGHBOURS: [(isize, isize); 8] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// +1 or -1 so that `sign * mean` has a non-negative z, or for a vertical
/// mean a positive x (east), then a positive y (north).
pub fn orientation(mean: [f64; 3]) -> f64 {
    let len = (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]).sqrt();
    let eps = 1e-9 * len;
    for k in [2, 0, 1] {
        if mean[k].abs() > eps {
            return if mean[k] > 0.0 { 1.0 } else { -1.0 };
        }
    }
    1.0
}

/// Mean lengths of a sampled surface per unit of u and of v.
fn lengths(g: &SurfaceGrid, pu: &[f64], pv: &[f64]) -> (f64, f64) {
    let (mut lu, mut lv) = (0.0, 0.0);
    for j in 0..g.nv {
        for i in 1..g.nu {
            lu += dist(g.positions[g.index(i - 1, j)], g.positions[g.index(i, j)]);
        }
    }
    for i in 0..g.nu {
        for j in 1..g.nv {
            lv += dist(g.positions[g.index(i, j - 1)], g.positions[g.index(i, j)]);
        }
    }
    let du = pu[pu.len() - 1] - pu[0];
    let dv = pv[pv.len() - 1] - pv[0];
    let fu = (lu / g.nv as f64) / du.max(f64::MIN_POSITIVE);
    let fv = (lv / g.nu as f64) / dv.max(f64::MIN_POSITIVE);
    (fu.max(f64::MIN_POSITIVE), fv.max(f64::MIN_POSITIVE))
}
