//! Hermite radial basis function (HRBF) interpolation: the implicit surface
//! of the sketch-based seed paper, through points with normals (strokes drawn
//! on sections), and its sampling onto a regular grid over the data's
//! best-fit plane, so that a sketched fault becomes an ordinary `through` net.
//!
//! The interpolant (Macêdo, Gois and Velho 2011), with the kernel
//! `phi(v) = |v|^3` and a linear polynomial:
//!
//! ```text
//! f(x) = sum_j alpha_j phi(x - x_j) - beta_j . grad phi(x - x_j) + a . x + b
//! ```
//!
//! with `f(x_i) = 0` and `grad f(x_i) = n_i` at every point, and the side
//! conditions `sum alpha_j = 0`, `sum alpha_j x_j + beta_j = 0`. The system
//! is symmetric, `4 N + 4` square, solved densely (LU): the point count is
//! capped by [`MAX_POINTS`]. A plane's points with its normal are reproduced
//! exactly (the polynomial alone interpolates them).

use nalgebra::{DMatrix, DVector};

use super::fit::PlaneFrame;
use super::vec3::{add, cross, dot, norm, scale, sub, unit};

/// Most stroke points one surface takes: the dense solve of `4 N + 4`
/// unknowns stays under a second.
pub const MAX_POINTS: usize = 400;

/// Why strokes give no surface.
#[derive(Clone, Debug, PartialEq)]
pub enum HrbfError {
    /// Fewer than two strokes, or a stroke of one point (its index).
    TooFew {
        stroke: Option<usize>,
    },
    TooMany {
        count: usize,
    },
    /// Every point on one line: no plane to sample over.
    Collinear,
    /// Two consecutive points of a stroke coincide (stroke, point).
    Repeated {
        stroke: usize,
        point: usize,
    },
    Singular,
    /// The implicit surface does not cross the sampling line at a grid node
    /// (it turns away from the best-fit plane there).
    NoCrossing {
        node: (usize, usize),
    },
}

impl std::fmt::Display for HrbfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HrbfError::TooFew { stroke: None } => f.write_str("a surface needs two strokes"),
            HrbfError::TooFew { stroke: Some(s) } => {
                write!(f, "stroke {} has one point, a stroke needs two", s + 1)
            }
            HrbfError::TooMany { count } => write!(
                f,
                "{count} stroke points, more than the {MAX_POINTS} one surface takes"
            ),
            HrbfError::Collinear => f.write_str("the strokes lie on one line"),
            HrbfError::Repeated { stroke, point } => write!(
                f,
                "point {} of stroke {} repeats the one before it",
                point + 1,
                stroke + 1
            ),
            HrbfError::Singular => f.write_str("the HRBF system is singular"),
            HrbfError::NoCrossing { node } => write!(
                f,
                "the stroke surface does not cross its best-fit plane's normal at sample ({}, {})",
                node.0, node.1
            ),
        }
    }
}

/// A solved HRBF, in coordinates centred and scaled to about unit size (for
/// the conditioning of the solve).
#[derive(Clone, Debug)]
pub struct Hrbf {
    origin: [f64; 3],
    scale: f64,
    centres: Vec<[f64; 3]>,
    alpha: Vec<f64>,
    beta: Vec<[f64; 3]>,
    linear: [f64; 3],
    constant: f64,
}

/// `grad phi(v) = 3 |v| v`.
fn grad_phi(v: [f64; 3]) -> [f64; 3] {
    scale(v, 3.0 * norm(v))
}

/// `H phi(v) = 3 (|v| I + v v^T / |v|)`, zero at 0.
fn hess_phi(v: [f64; 3]) -> [[f64; 3]; 3] {
    let r = norm(v);
    let mut h = [[0.0; 3]; 3];
    if r == 0.0 {
        return h;
    }
    for (k, row) in h.iter_mut().enumerate() {
        for (l, e) in row.iter_mut().enumerate() {
            *e = 3.0 * (if k == l { r } else { 0.0 } + v[k] * v[l] / r);
        }
    }
    h
}

impl Hrbf {
    /// The HRBF through `points` with unit `normals` (as many). Points are
    /// taken in a canonical order, so the result does not depend on the
    /// order they come in; a point given twice is used once.
    pub fn interpolate(points: &[[f64; 3]], normals: &[[f64; 3]]) -> Result<Hrbf, HrbfError> {
        if points.len() > MAX_POINTS {
            return Err(HrbfError::TooMany {
                count: points.len(),
            });
        }
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| super::vec3::lex_cmp(points[a], points[b]));
        order.dedup_by(|a, b| points[*a] == points[*b]);
        let (lo, hi) = bbox(points);
        let origin = scale(add(lo, hi), 0.5);
        let size = norm(sub(hi, lo));
        if !(size > 0.0 && size.is_finite()) {
            return Err(HrbfError::Collinear);
        }
        let s = 1.0 / size;
        let centres: Vec<[f64; 3]> = order
            .iter()
            .map(|&k| scale(sub(points[k], origin), s))
            .collect();
        let n = centres.len();
        let dim = 4 * n + 4;
        let mut a = DMatrix::<f64>::zeros(dim, dim);
        let mut rhs = DVector::<f64>::zeros(dim);
        for (i, xi) in centres.iter().enumerate() {
            for (j, xj) in centres.iter().enumerate() {
                let d = sub(*xi, *xj);
                let (g, h) = (grad_phi(d), hess_phi(d));
                a[(4 * i, 4 * j)] = norm(d).powi(3);
                for k in 0..3 {
                    a[(4 * i, 4 * j + 1 + k)] = -g[k];
                    a[(4 * i + 1 + k, 4 * j)] = g[k];
                    for l in 0..3 {
                        a[(4 * i + 1 + k, 4 * j + 1 + l)] = -h[k][l];
                    }
                }
            }
            // The polynomial's columns and the side conditions' rows.
            a[(4 * i, 4 * n)] = 1.0;
            a[(4 * n, 4 * i)] = 1.0;
            for k in 0..3 {
                a[(4 * i, 4 * n + 1 + k)] = xi[k];
                a[(4 * n + 1 + k, 4 * i)] = xi[k];
                a[(4 * i + 1 + k, 4 * n + 1 + k)] = 1.0;
                a[(4 * n + 1 + k, 4 * i + 1 + k)] = 1.0;
                rhs[4 * i + 1 + k] = normals[order[i]][k];
            }
        }
        let x = a.lu().solve(&rhs).ok_or(HrbfError::Singular)?;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(HrbfError::Singular);
        }
        Ok(Hrbf {
            origin,
            scale: s,
            alpha: (0..n).map(|j| x[4 * j]).collect(),
            beta: (0..n)
                .map(|j| [x[4 * j + 1], x[4 * j + 2], x[4 * j + 3]])
                .collect(),
            centres,
            constant: x[4 * n],
            linear: [x[4 * n + 1], x[4 * n + 2], x[4 * n + 3]],
        })
    }

    fn local(&self, p: [f64; 3]) -> [f64; 3] {
        scale(sub(p, self.origin), self.scale)
    }

    /// The implicit function at `p` (zero on the surface; about the signed
    /// distance near the points, in units of the data's size).
    pub fn value(&self, p: [f64; 3]) -> f64 {
        let x = self.local(p);
        let mut f = dot(self.linear, x) + self.constant;
        for ((c, a), b) in self.centres.iter().zip(&self.alpha).zip(&self.beta) {
            let d = sub(x, *c);
            f += a * norm(d).powi(3) - dot(*b, grad_phi(d));
        }
        f
    }

    /// The gradient of [`Hrbf::value`] with respect to model coordinates.
    pub fn gradient(&self, p: [f64; 3]) -> [f64; 3] {
        let x = self.local(p);
        let mut g = self.linear;
        for ((c, a), b) in self.centres.iter().zip(&self.alpha).zip(&self.beta) {
            let d = sub(x, *c);
            let h = hess_phi(d);
            let hb = [dot(h[0], *b), dot(h[1], *b), dot(h[2], *b)];
            g = add(g, sub(scale(grad_phi(d), *a), hb));
        }
        scale(g, self.scale)
    }
}

fn bbox(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The normals of stroke points: each the cross product of the stroke's
/// tangent there and the direction across its section, signed consistently
/// (all on the side of the strokes' best-fit plane normal).
///
/// A section is the vertical plane through its stroke's horizontal chord
/// (for a vertical stroke, the vertical plane across the strokes' strike).
/// The direction across it is the section's normal where the stroke has no
/// neighbour, and otherwise the direction to the closest points of the
/// neighbouring strokes (ordered along strike): the two agree for a fault
/// striking across its sections, and the second is right for one that does
/// not (the section's normal alone would tilt such a fault towards it).
pub fn stroke_normals(strokes: &[Vec<[f64; 3]>]) -> Result<Vec<[f64; 3]>, HrbfError> {
    if strokes.len() < 2 {
        return Err(HrbfError::TooFew { stroke: None });
    }
    let count: usize = strokes.iter().map(Vec::len).sum();
    if count > MAX_POINTS {
        return Err(HrbfError::TooMany { count });
    }
    for (s, stroke) in strokes.iter().enumerate() {
        if stroke.len() < 2 {
            return Err(HrbfError::TooFew { stroke: Some(s) });
        }
        if let Some(k) = (1..stroke.len()).find(|&k| stroke[k] == stroke[k - 1]) {
            return Err(HrbfError::Repeated {
                stroke: s,
                point: k,
            });
        }
    }
    let all: Vec<[f64; 3]> = strokes.iter().flatten().copied().collect();
    let frame = plane_of(&all)?;
    let strike = unit([frame.u[0], frame.u[1], 0.0]).unwrap_or([1.0, 0.0, 0.0]);
    // Strokes in order along strike, for their neighbours.
    let along = |s: &Vec<[f64; 3]>| {
        let c = scale(
            s.iter().fold([0.0; 3], |a, p| add(a, *p)),
            1.0 / s.len() as f64,
        );
        dot(sub(c, frame.centroid), frame.u)
    };
    let mut order: Vec<usize> = (0..strokes.len()).collect();
    order.sort_by(|&a, &b| {
        along(&strokes[a])
            .total_cmp(&along(&strokes[b]))
            .then(a.cmp(&b))
    });
    let mut rank = vec![0; strokes.len()];
    for (r, &s) in order.iter().enumerate() {
        rank[s] = r;
    }
    let mut normals = Vec::with_capacity(count);
    for (s, stroke) in strokes.iter().enumerate() {
        let chord = sub(stroke[stroke.len() - 1], stroke[0]);
        let horizontal = [chord[0], chord[1], 0.0];
        let mut section = if norm(horizontal) > 1e-9 * norm(chord) {
            unit(cross(horizontal, [0.0, 0.0, 1.0])).unwrap_or(strike)
        } else {
            strike
        };
        if dot(section, strike) < 0.0 {
            section = scale(section, -1.0);
        }
        let before = rank[s].checked_sub(1).map(|r| &strokes[order[r]]);
        let after = order.get(rank[s] + 1).map(|&k| &strokes[k]);
        let m = stroke.len();
        let mut these: Vec<[f64; 3]> = (0..m)
            .map(|k| {
                let q = stroke[k];
                let t = sub(stroke[(k + 1).min(m - 1)], stroke[k.saturating_sub(1)]);
                let to = after.map_or(q, |n| closest_on_polyline(n, q));
                let from = before.map_or(q, |n| closest_on_polyline(n, q));
                let across = unit(sub(to, from))
                    .map(|w| {
                        if dot(w, section) < 0.0 {
                            scale(w, -1.0)
                        } else {
                            w
                        }
                    })
                    .unwrap_or(section);
                unit(cross(t, across))
                    .or_else(|| unit(cross(t, section)))
                    .unwrap_or(frame.normal)
            })
            .collect();
        let mean: f64 = these.iter().map(|n| dot(*n, frame.normal)).sum();
        if mean < 0.0 {
            for n in &mut these {
                *n = scale(*n, -1.0);
            }
        }
        normals.extend(these);
    }
    Ok(normals)
}

/// The point of a polyline closest to `p`.
fn closest_on_polyline(line: &[[f64; 3]], p: [f64; 3]) -> [f64; 3] {
    let mut best = (f64::INFINITY, line[0]);
    for w in line.windows(2) {
        let d = sub(w[1], w[0]);
        let t = (dot(sub(p, w[0]), d) / dot(d, d)).clamp(0.0, 1.0);
        let c = add(w[0], scale(d, t));
        let e = norm(sub(p, c));
        if e < best.0 {
            best = (e, c);
        }
    }
    best.1
}

/// The best-fit plane of points, relative to its centroid: u along strike,
/// v up dip.
fn plane_of(points: &[[f64; 3]]) -> Result<Plane, HrbfError> {
    let n = points.len() as f64;
    let mut c = [0.0; 3];
    for p in points {
        c = add(c, *p);
    }
    let centroid = scale(c, 1.0 / n);
    let rel: Vec<[f64; 3]> = points.iter().map(|p| sub(*p, centroid)).collect();
    let f = PlaneFrame::new(&rel, [0.0, 0.0, 1.0]).map_err(|_| HrbfError::Collinear)?;
    Ok(Plane {
        centroid,
        u: f.u,
        v: f.v,
        normal: f.normal,
    })
}

struct Plane {
    centroid: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    normal: [f64; 3],
}

/// A sketched surface sampled onto a grid: `rows x cols` points, row-major,
/// rows along strike (u), points in a row up dip (v).
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    pub rows: usize,
    pub cols: usize,
    pub points: Vec<[f64; 3]>,
}

/// The HRBF surface through `strokes`, sampled at `rows x cols` nodes over
/// the rectangle the stroke points span on their best-fit plane: each node
/// is where the surface crosses the plane's normal line through it (the
/// crossing nearest the plane).
pub fn sample_strokes(
    strokes: &[Vec<[f64; 3]>],
    rows: usize,
    cols: usize,
) -> Result<Sampled, HrbfError> {
    let normals = stroke_normals(strokes)?;
    let all: Vec<[f64; 3]> = strokes.iter().flatten().copied().collect();
    let hrbf = Hrbf::interpolate(&all, &normals)?;
    let plane = plane_of(&all)?;
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in &all {
        let r = sub(*p, plane.centroid);
        for (k, axis) in [plane.u, plane.v].into_iter().enumerate() {
            lo[k] = lo[k].min(dot(r, axis));
            hi[k] = hi[k].max(dot(r, axis));
        }
    }
    let reach = 0.5 * ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
    let mut points = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            let a = lo[0] + (hi[0] - lo[0]) * i as f64 / (rows - 1) as f64;
            let b = lo[1] + (hi[1] - lo[1]) * j as f64 / (cols - 1) as f64;
            let base = add(plane.centroid, add(scale(plane.u, a), scale(plane.v, b)));
            let t = crossing(&hrbf, base, plane.normal, reach)
                .ok_or(HrbfError::NoCrossing { node: (i, j) })?;
            points.push(add(base, scale(plane.normal, t)));
        }
    }
    Ok(Sampled { rows, cols, points })
}

/// The `t` nearest 0 in `[-reach, reach]` where `f(base + t n)` changes sign:
/// a scan outwards in 64 steps each way, then bisection.
fn crossing(hrbf: &Hrbf, base: [f64; 3], n: [f64; 3], reach: f64) -> Option<f64> {
    let g = |t: f64| hrbf.value(add(base, scale(n, t)));
    let g0 = g(0.0);
    if g0 == 0.0 {
        return Some(0.0);
    }
    let steps = 64;
    let h = reach / steps as f64;
    let (mut prev_pos, mut prev_neg) = ((0.0, g0), (0.0, g0));
    for k in 1..=steps {
        for (prev, t) in [
            (&mut prev_pos, k as f64 * h),
            (&mut prev_neg, -(k as f64) * h),
        ] {
            let gt = g(t);
            if gt == 0.0 {
                return Some(t);
            }
            if (gt > 0.0) != (prev.1 > 0.0) {
                return Some(bisect(&g, prev.0, prev.1, t));
            }
            *prev = (t, gt);
        }
    }
    None
}

fn bisect(g: &impl Fn(f64) -> f64, mut a: f64, ga: f64, mut b: f64) -> f64 {
    let positive = ga > 0.0;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        let gm = g(m);
        if gm == 0.0 {
            return m;
        }
        if (gm > 0.0) == positive {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_of_a_plane_with_its_normal_give_the_plane() {
        let n = unit([0.3, -0.2, 1.0]).unwrap();
        let pts: Vec<[f64; 3]> = (0..12)
            .map(|k| {
                let (x, y) = ((k % 4) as f64 * 10.0, (k / 4) as f64 * 7.0);
                [x, y, -(n[0] * x + n[1] * y) / n[2]]
            })
            .collect();
        let h = Hrbf::interpolate(&pts, &vec![n; pts.len()]).unwrap();
        let off = [5.0, 3.0, -(n[0] * 5.0 + n[1] * 3.0) / n[2]];
        assert!(h.value(off).abs() < 1e-10);
        let g = unit(h.gradient(off)).unwrap();
        assert!(dot(g, n) > 1.0 - 1e-9);
    }
}
