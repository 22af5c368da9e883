//! The penalised least-squares system of a surface fit: normal equations in
//! band storage, a thin-plate (second-difference) penalty on the control net,
//! and the choice of its weight by the FITPACK rule.
//!
//! Unknowns are the control points, numbered along the net's shorter side
//! first (`i * nv + j` when `nv <= nu`). A data point touches `(p + 1) (q +
//! 1)` of them, all within `p nv + q` of each other, so the normal matrix is
//! banded; a band Cholesky costs `N b^2`
//! instead of the `N^3 / 3` of a dense one (nalgebra has no band solver), which
//! is what lets the smoothing search solve the system thirty times.

use crate::geometry::nurbs::basis::{basis_funs, find_span, Basis};

/// Where a data point sits in the net: its first control row and column and
/// the tensor-product basis values there.
pub(super) struct Row {
    pub r0: usize,
    pub c0: usize,
    pub bu: Basis,
    pub bv: Basis,
}

/// Basis rows of every data point at its parameters.
pub(super) fn rows(params: &[[f64; 2]], deg: (usize, usize), knots: [&[f64]; 2]) -> Vec<Row> {
    params
        .iter()
        .map(|&[u, v]| {
            let (su, sv) = (find_span(knots[0], deg.0, u), find_span(knots[1], deg.1, v));
            let mut row = Row {
                r0: su - deg.0,
                c0: sv - deg.1,
                bu: [0.0; crate::geometry::nurbs::MAX_ORDER],
                bv: [0.0; crate::geometry::nurbs::MAX_ORDER],
            };
            basis_funs(su, u, deg.0, knots[0], &mut row.bu);
            basis_funs(sv, v, deg.1, knots[1], &mut row.bv);
            row
        })
        .collect()
}

/// A symmetric matrix in lower band storage: `band[k * (b + 1) + d]` is the
/// entry `(k, k - d)`.
#[derive(Clone)]
pub(super) struct Band {
    n: usize,
    b: usize,
    band: Vec<f64>,
}

impl Band {
    fn new(n: usize, b: usize) -> Band {
        Band {
            n,
            b,
            band: vec![0.0; n * (b + 1)],
        }
    }

    /// Adds `value` to `(r, c)` and `(c, r)` (stored once, `r >= c`).
    fn add(&mut self, r: usize, c: usize, value: f64) {
        let (r, c) = if r >= c { (r, c) } else { (c, r) };
        self.band[r * (self.b + 1) + (r - c)] += value;
    }

    fn get(&self, r: usize, c: usize) -> f64 {
        self.band[r * (self.b + 1) + (r - c)]
    }

    fn trace(&self) -> f64 {
        (0..self.n).map(|k| self.get(k, k)).sum()
    }

    /// `self + s * other` (same shape).
    fn plus(&self, s: f64, other: &Band) -> Band {
        let mut out = self.clone();
        for (a, b) in out.band.iter_mut().zip(&other.band) {
            *a += s * b;
        }
        out
    }

    /// Cholesky factor `L` (same storage), or `None` if the matrix is not
    /// positive definite to working precision. Row `r`'s entries left of the
    /// diagonal lie contiguous (column `r - 1` first), so each inner product
    /// is one pass over two slices.
    fn cholesky(mut self) -> Option<Band> {
        let (n, b) = (self.n, self.b);
        let w = b + 1;
        for k in 0..n {
            let lo = k.saturating_sub(b);
            let row = &self.band[k * w + 1..k * w + 1 + (k - lo)];
            let d = self.band[k * w] - dot(row, row);
            if d.is_nan() || d <= 0.0 || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            self.band[k * w] = d;
            for r in k + 1..(k + b + 1).min(n) {
                // Columns m = k - 1 - t shared by rows r and k.
                let len = (k - lo).min(b - (r - k));
                let (head, tail) = self.band.split_at_mut(r * w);
                let at = r - k;
                let s = tail[at]
                    - dot(
                        &tail[at + 1..at + 1 + len],
                        &head[k * w + 1..k * w + 1 + len],
                    );
                tail[at] = s / d;
            }
        }
        Some(self)
    }

    /// Solves `L L^T x = rhs` in place with this Cholesky factor.
    fn solve(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        for k in 0..n {
            let lo = k.saturating_sub(b);
            let mut s = x[k];
            for (m, xm) in x.iter().enumerate().take(k).skip(lo) {
                s -= self.get(k, m) * xm;
            }
            x[k] = s / self.get(k, k);
        }
        for k in (0..n).rev() {
            let mut s = x[k];
            let hi = (k + b + 1).min(n);
            for (r, xr) in x.iter().enumerate().take(hi).skip(k + 1) {
                s -= self.get(r, k) * xr;
            }
            x[k] = s / self.get(k, k);
        }
    }
}

impl Band {
    /// The entries of the inverse within the band, from this Cholesky
    /// factor (Takahashi's recurrence: `Z = L^-T L^-1`, row by row from the
    /// last, each entry from the factor's column and entries of `Z` already
    /// found, all within the band). It costs about what the factorisation
    /// does, where the whole inverse would cost `N^2 b`.
    fn band_inverse(&self) -> Band {
        let (n, b) = (self.n, self.b);
        let mut z = Band::new(n, b);
        let zget = |z: &Band, r: usize, c: usize| z.get(r.max(c), r.min(c));
        for i in (0..n).rev() {
            let hi = (i + b).min(n - 1);
            let lii = self.get(i, i);
            for j in (i..=hi).rev() {
                let mut s = 0.0;
                for k in i + 1..=hi {
                    s += self.get(k, i) * zget(&z, k, j);
                }
                let v = if j == i {
                    (1.0 / lii - s) / lii
                } else {
                    -s / lii
                };
                z.band[j * (b + 1) + (j - i)] = v;
            }
        }
        z
    }
}

/// How control point `(i, j)` of a `nu x nv` net is numbered among the
/// unknowns: along the shorter side first, so the band is `p * min + q`
/// wide, not `p * nv + q` (the cost of a factorisation grows with the square
/// of the band: a net twice as long up dip as along strike factors four
/// times faster this way).
#[derive(Clone, Copy, Debug)]
struct Numbering {
    nu: usize,
    nv: usize,
    /// Columns first (`j * nu + i`): `nu < nv`.
    by_column: bool,
}

impl Numbering {
    fn new((nu, nv): (usize, usize)) -> Numbering {
        Numbering {
            nu,
            nv,
            by_column: nu < nv,
        }
    }

    fn id(&self, i: usize, j: usize) -> usize {
        if self.by_column {
            j * self.nu + i
        } else {
            i * self.nv + j
        }
    }

    /// Half-bandwidth of the normal matrix with the thin-plate penalty (whose
    /// stencils reach two control points in each direction).
    fn band(&self, deg: (usize, usize)) -> usize {
        let (p, q) = (deg.0.max(2), deg.1.max(2));
        if self.by_column {
            q * self.nu + p
        } else {
            p * self.nv + q
        }
    }
}

/// `a . b` in four interleaved sums (which the compiler keeps in vector
/// registers), always added in the same order: the same bits every run.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// The data part of the normal equations, `B^T W B` and `B^T W P`, with
/// coordinates relative to the data's centroid.
pub(super) struct System {
    numbering: Numbering,
    pub normal: Band,
    pub rhs: [Vec<f64>; 3],
    penalty: Band,
}

impl System {
    /// Accumulates the normal equations of the data points (relative
    /// coordinates `points`, weights `omega`) on a `nu x nv` net.
    pub fn new(
        size: (usize, usize),
        deg: (usize, usize),
        knots: [&[f64]; 2],
        rows: &[Row],
        points: &[[f64; 3]],
        omega: &[f64],
    ) -> System {
        let (nu, nv) = size;
        let numbering = Numbering::new(size);
        let b = numbering.band(deg);
        let mut normal = Band::new(nu * nv, b);
        let mut rhs = [vec![0.0; nu * nv], vec![0.0; nu * nv], vec![0.0; nu * nv]];
        let mut idx = Vec::with_capacity(64);
        for ((row, p), &w) in rows.iter().zip(points).zip(omega) {
            idx.clear();
            for a in 0..=deg.0 {
                for c in 0..=deg.1 {
                    idx.push((numbering.id(row.r0 + a, row.c0 + c), row.bu[a] * row.bv[c]));
                }
            }
            for (x, &(k, bk)) in idx.iter().enumerate() {
                for &(m, bm) in &idx[..=x] {
                    normal.add(k, m, w * bk * bm);
                }
                for (axis, r) in rhs.iter_mut().enumerate() {
                    r[k] += w * bk * p[axis];
                }
            }
        }
        let gu = greville(knots[0], deg.0, nu);
        let gv = greville(knots[1], deg.1, nv);
        let penalty = thin_plate(&gu, &gv, numbering, b);
        System {
            numbering,
            normal,
            rhs,
            penalty,
        }
    }

    /// The scale that makes a penalty weight `mu` comparable with the data:
    /// `mu = 1` weighs the penalty like the data on the diagonal.
    pub fn penalty_scale(&self) -> f64 {
        let t = self.penalty.trace();
        if t > 0.0 {
            self.normal.trace() / t
        } else {
            0.0
        }
    }

    /// Control points (relative, in the net's order `i * nv + j`) for the
    /// penalty weight `lambda`, or `None` where the system is singular.
    pub fn solve(&self, lambda: f64) -> Option<Vec<[f64; 3]>> {
        let factor = self.normal.plus(lambda, &self.penalty).cholesky()?;
        let Numbering { nu, nv, .. } = self.numbering;
        let mut out = vec![[0.0; 3]; nu * nv];
        for (axis, r) in self.rhs.iter().enumerate() {
            let mut x = r.clone();
            factor.solve(&mut x);
            for i in 0..nu {
                for j in 0..nv {
                    out[i * nv + j][axis] = x[self.numbering.id(i, j)];
                }
            }
        }
        Some(out)
    }
}

impl System {
    /// Each data point's leverage at penalty weight `lambda`: the diagonal
    /// of the hat matrix, `omega_k b_k^T (B^T W B + lambda P)^-1 b_k`, how
    /// much of its own residual the fit takes up (0: none, towards 1: the
    /// surface passes through it). A point the net is flexible enough to
    /// follow shows a small residual whatever its error; its residual over
    /// `sqrt(1 - h)` is what it would show left out. `None` where the system
    /// is singular.
    pub fn leverages(
        &self,
        lambda: f64,
        deg: (usize, usize),
        rows: &[Row],
        omega: &[f64],
    ) -> Option<Vec<f64>> {
        let factor = self.normal.plus(lambda, &self.penalty).cholesky()?;
        let z = factor.band_inverse();
        let mut idx = Vec::with_capacity(64);
        let out = rows
            .iter()
            .zip(omega)
            .map(|(row, &w)| {
                idx.clear();
                for a in 0..=deg.0 {
                    for c in 0..=deg.1 {
                        idx.push((
                            self.numbering.id(row.r0 + a, row.c0 + c),
                            row.bu[a] * row.bv[c],
                        ));
                    }
                }
                let mut h = 0.0;
                for &(k, bk) in &idx {
                    for &(m, bm) in &idx {
                        h += bk * bm * z.get(k.max(m), k.min(m));
                    }
                }
                (w * h).clamp(0.0, 1.0)
            })
            .collect();
        Some(out)
    }
}

/// Weighted sum of squared residuals `sum omega_k |S(u_k, v_k) - P_k|^2` of a
/// relative control net.
pub(super) fn weighted_residual(
    nv: usize,
    deg: (usize, usize),
    ctrl: &[[f64; 3]],
    rows: &[Row],
    points: &[[f64; 3]],
    omega: &[f64],
) -> f64 {
    let mut total = 0.0;
    for ((row, p), &w) in rows.iter().zip(points).zip(omega) {
        let mut s = [0.0; 3];
        for a in 0..=deg.0 {
            for c in 0..=deg.1 {
                let b = row.bu[a] * row.bv[c];
                let q = ctrl[(row.r0 + a) * nv + row.c0 + c];
                for k in 0..3 {
                    s[k] += b * q[k];
                }
            }
        }
        total += w * ((s[0] - p[0]).powi(2) + (s[1] - p[1]).powi(2) + (s[2] - p[2]).powi(2));
    }
    total
}

/// Greville abscissae of a knot vector: where a B-spline curve with these
/// parameters as control values is the identity, `u -> u`.
pub(super) fn greville(knots: &[f64], degree: usize, count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
        .collect()
}

/// The discrete thin-plate energy of a net, `|f_uu|^2 + 2 |f_uv|^2 +
/// |f_vv|^2` from divided second differences of the control points at their
/// Greville abscissae `(gu, gv)`, each weighted by the area it stands for.
/// Its null space is the nets of surfaces affine in `(u, v)`, so a heavily
/// smoothed fit tends to the best-fit plane with the data's own
/// parameterisation, never to a collapsed or distorted surface.
fn thin_plate(gu: &[f64], gv: &[f64], numbering: Numbering, b: usize) -> Band {
    let (nu, nv) = (gu.len(), gv.len());
    let mut m = Band::new(nu * nv, b);
    let id = |i: usize, j: usize| numbering.id(i, j);
    let cell = |g: &[f64], k: usize| {
        let lo = if k > 0 { g[k] - g[k - 1] } else { 0.0 };
        let hi = if k + 1 < g.len() {
            g[k + 1] - g[k]
        } else {
            0.0
        };
        0.5 * (lo + hi)
    };
    let mut stencil = |terms: &[(usize, f64)], weight: f64| {
        for &(k, a) in terms {
            for &(l, c) in terms {
                if k >= l {
                    m.add(k, l, weight * a * c);
                }
            }
        }
    };
    // Second divided difference on three abscissae, as coefficients.
    let second = |g: &[f64], k: usize| {
        let (h0, h1) = (g[k + 1] - g[k], g[k + 2] - g[k + 1]);
        let s = h0 + h1;
        ([2.0 / (h0 * s), -2.0 / (h0 * h1), 2.0 / (h1 * s)], 0.5 * s)
    };
    for i in 0..nu {
        for j in 0..nv {
            if i + 2 < nu {
                let (c, len) = second(gu, i);
                let t: Vec<(usize, f64)> = (0..3).map(|a| (id(i + a, j), c[a])).collect();
                stencil(&t, len * cell(gv, j));
            }
            if j + 2 < nv {
                let (c, len) = second(gv, j);
                let t: Vec<(usize, f64)> = (0..3).map(|a| (id(i, j + a), c[a])).collect();
                stencil(&t, len * cell(gu, i));
            }
            if i + 1 < nu && j + 1 < nv {
                let (hu, hv) = (gu[i + 1] - gu[i], gv[j + 1] - gv[j]);
                let d = 1.0 / (hu * hv);
                let t = [
                    (id(i, j), d),
                    (id(i + 1, j), -d),
                    (id(i, j + 1), -d),
                    (id(i + 1, j + 1), d),
                ];
                stencil(&t, 2.0 * hu * hv);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_cholesky_solves_a_small_spd_system() {
        // Tridiagonal 2 -1 system: x = (1, 2, 3, 4) gives rhs (0, 0, 0, 5).
        let mut a = Band::new(4, 1);
        for k in 0..4 {
            a.add(k, k, 2.0);
            if k > 0 {
                a.add(k, k - 1, -1.0);
            }
        }
        let l = a.cholesky().expect("positive definite");
        let mut x = vec![0.0, 0.0, 0.0, 5.0];
        l.solve(&mut x);
        for (k, v) in x.iter().enumerate() {
            assert!((v - (k + 1) as f64).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn band_inverse_matches_the_dense_inverse_inside_the_band() {
        // A pentadiagonal SPD matrix: its inverse is dense, and the band
        // entries of it must equal the dense inverse's.
        let n = 7;
        let mut a = Band::new(n, 2);
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        for k in 0..n {
            let entries = [(k, 6.0 + k as f64), (k + 1, -1.5), (k + 2, 0.5)];
            for (r, v) in entries {
                if r < n {
                    a.add(r, k, v);
                    dense[(r, k)] += v;
                    if r != k {
                        dense[(k, r)] += v;
                    }
                }
            }
        }
        let z = a.cholesky().expect("positive definite").band_inverse();
        let inv = dense.try_inverse().expect("invertible");
        for r in 0..n {
            for c in r.saturating_sub(2)..=r {
                assert!((z.get(r, c) - inv[(r, c)]).abs() < 1e-14, "({r}, {c})");
            }
        }
    }

    #[test]
    fn thin_plate_vanishes_on_an_affine_net_and_not_on_a_bend() {
        let ku = crate::geometry::nurbs::clamped_uniform_knots(6, 3);
        let kv = crate::geometry::nurbs::clamped_uniform_knots(5, 3);
        let (gu, gv) = (greville(&ku, 3, 6), greville(&kv, 3, 5));
        let (nu, nv) = (gu.len(), gv.len());
        let numbering = Numbering::new((nu, nv));
        let m = thin_plate(&gu, &gv, numbering, numbering.band((3, 3)));
        let energy = |f: &dyn Fn(f64, f64) -> f64| {
            let mut x = vec![0.0; nu * nv];
            for i in 0..nu {
                for j in 0..nv {
                    x[numbering.id(i, j)] = f(gu[i], gv[j]);
                }
            }
            let mut e = 0.0;
            for r in 0..nu * nv {
                for c in 0..nu * nv {
                    if r.abs_diff(c) <= m.b {
                        e += x[r] * m.get(r.max(c), r.min(c)) * x[c];
                    }
                }
            }
            e
        };
        assert!(energy(&|u, v| 3.0 * u - 2.0 * v + 1.0).abs() < 1e-9);
        assert!(energy(&|u, v| u * v) > 0.1);
        assert!(energy(&|u, _| u * u) > 0.1);
    }
}
