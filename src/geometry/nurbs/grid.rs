//! Fast evaluation on a regular parameter grid, filling a [`SurfaceGrid`].
//!
//! Basis functions are computed once per u sample and once per v sample. For
//! each u sample the control net is contracted in u into one row of `nv`
//! homogeneous points (and its u derivative); each v sample then needs only
//! `degree_v + 1` terms of that row. Output rows are computed in parallel, but
//! every value is produced by the same operations in the same order whatever
//! the split, so the result is bit-identical for any number of threads, and
//! equal to [`Surface::point`] / [`Surface::normal`] at the same parameters.

use rayon::prelude::*;

use super::basis::{basis_funs, ders_basis_funs, find_span, Basis};
use super::surface::{axpy, cross, dot3, project, rational_first, tangents_give_normal, Surface};
use super::MAX_ORDER;
use crate::geometry::sampled::SurfaceGrid;

/// Rows handed to one rayon task at least: a row costs ~1 µs for a bicubic
/// net at 80 samples, so smaller tasks would be dominated by scheduling.
const MIN_ROWS_PER_TASK: usize = 4;

/// `n` parameters evenly spaced on `[lo, hi]`, endpoints exact (`lo` alone
/// when `n == 1`). The grid sampler uses exactly these values.
pub fn sample_parameters(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n)
        .map(|i| match i {
            0 => lo,
            _ if i + 1 == n => hi,
            _ => lo + (hi - lo) * (i as f64 / (n - 1) as f64),
        })
        .collect()
}

/// The basis of one sample: first control index and values (and first
/// derivatives when normals are wanted).
#[derive(Clone, Copy)]
struct Sample {
    first: usize,
    n: Basis,
    d: Basis,
}

fn samples(knots: &[f64], degree: usize, params: &[f64], derivs: bool) -> Vec<Sample> {
    params
        .iter()
        .map(|&t| {
            let span = find_span(knots, degree, t);
            let mut s = Sample {
                first: span - degree,
                n: [0.0; MAX_ORDER],
                d: [0.0; MAX_ORDER],
            };
            if derivs {
                let mut ders = [[0.0; MAX_ORDER]; 3];
                ders_basis_funs(span, t, degree, 1, knots, &mut ders);
                s.n = ders[0];
                s.d = ders[1];
            } else {
                basis_funs(span, t, degree, knots, &mut s.n);
            }
            s
        })
        .collect()
}

/// `sum_l b[l] * row[first + l]` for `l < Q`: the v contraction, unrolled for
/// each order `Q = degree_v + 1`. Same operation order as [`Surface::point`].
#[inline(always)]
fn combine<const Q: usize>(row: &[[f64; 4]], first: usize, b: &Basis) -> [f64; 4] {
    let pts: &[[f64; 4]; Q] = match row[first..].first_chunk::<Q>() {
        Some(p) => p,
        None => return [f64::NAN; 4],
    };
    let mut acc = [0.0; 4];
    for l in 0..Q {
        axpy(&mut acc, b[l], &pts[l]);
    }
    acc
}

impl Surface {
    /// Samples the surface at `nu x nv` parameters spaced evenly over the
    /// domain, endpoints included ([`sample_parameters`]), u-major. Normals
    /// (as [`Surface::normal`], with its fallback) are filled when
    /// `with_normals`, else left empty. Runs on the current rayon pool.
    pub fn grid(&self, nu: usize, nv: usize, with_normals: bool) -> SurfaceGrid {
        let (u0, u1) = self.domain_u();
        let (v0, v1) = self.domain_v();
        let us = sample_parameters(nu, u0, u1);
        let vs = sample_parameters(nv, v0, v1);
        let su = samples(&self.knots_u, self.degree_u, &us, with_normals);
        let sv = samples(&self.knots_v, self.degree_v, &vs, with_normals);
        let mut positions = vec![[0.0; 3]; nu * nv];
        let mut normals = vec![[0.0; 3]; if with_normals { nu * nv } else { 0 }];
        if nu > 0 && nv > 0 {
            match self.degree_v + 1 {
                2 => self.fill::<2>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                3 => self.fill::<3>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                4 => self.fill::<4>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                5 => self.fill::<5>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                6 => self.fill::<6>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                7 => self.fill::<7>(&su, &sv, &us, &vs, &mut positions, &mut normals),
                _ => self.fill::<8>(&su, &sv, &us, &vs, &mut positions, &mut normals),
            }
        }
        SurfaceGrid {
            nu,
            nv,
            positions,
            normals,
        }
    }

    /// Fills all rows in parallel; `normals` is empty when not wanted.
    fn fill<const Q: usize>(
        &self,
        su: &[Sample],
        sv: &[Sample],
        us: &[f64],
        vs: &[f64],
        positions: &mut [[f64; 3]],
        normals: &mut [[f64; 3]],
    ) {
        let nv = vs.len();
        let scratch = || (vec![[0.0; 4]; self.nv], vec![[0.0; 4]; self.nv]);
        if normals.is_empty() {
            positions
                .par_chunks_mut(nv)
                .zip(su.par_iter())
                .with_min_len(MIN_ROWS_PER_TASK)
                .for_each_init(scratch, |(row, _), (out, s)| {
                    self.contract_row(s, false, row, &mut []);
                    for (o, t) in out.iter_mut().zip(sv) {
                        *o = project(combine::<Q>(row, t.first, &t.n));
                    }
                });
        } else {
            let scratch = || RowScratch {
                row: vec![[0.0; 4]; self.nv],
                drow: vec![[0.0; 4]; self.nv],
                len2: vec![0.0; nv],
                good: vec![false; nv],
            };
            positions
                .par_chunks_mut(nv)
                .zip(normals.par_chunks_mut(nv))
                .zip(su.par_iter().zip(us.par_iter()))
                .with_min_len(MIN_ROWS_PER_TASK)
                .for_each_init(scratch, |w, ((pos, nrm), (s, &u))| {
                    self.contract_row(s, true, &mut w.row, &mut w.drow);
                    self.row_with_normals::<Q>(w, sv, u, vs, pos, nrm);
                });
        }
    }

    /// Contracts the net in u at one sample: `row[j] = sum_k N_k P^w[k][j]`,
    /// and `drow[j]` likewise with the derivatives when `derivs`.
    #[inline]
    fn contract_row(&self, s: &Sample, derivs: bool, row: &mut [[f64; 4]], drow: &mut [[f64; 4]]) {
        for (j, r) in row.iter_mut().enumerate() {
            *r = self.contract_u(s.first, &s.n, j);
        }
        if derivs {
            for (j, r) in drow.iter_mut().enumerate() {
                *r = self.contract_u(s.first, &s.d, j);
            }
        }
    }

    /// One output row with unit normals (A4.4 first order, then the cross
    /// product; the fallback of [`Surface::normal`] where it is degenerate).
    /// In three passes so that the square roots and divisions of the
    /// normalisation run over a contiguous array (which vectorises), with the
    /// same operations as [`Surface::unit_cross`], so the bits agree with the
    /// pointwise normal.
    #[inline]
    fn row_with_normals<const Q: usize>(
        &self,
        w: &mut RowScratch,
        sv: &[Sample],
        u: f64,
        vs: &[f64],
        pos: &mut [[f64; 3]],
        nrm: &mut [[f64; 3]],
    ) {
        let floors = self.derivative_floors();
        for (j, t) in sv.iter().enumerate() {
            let a = combine::<Q>(&w.row, t.first, &t.n);
            let au = combine::<Q>(&w.drow, t.first, &t.n);
            let av = combine::<Q>(&w.row, t.first, &t.d);
            let (p, du, dv) = rational_first(&a, &au, &av);
            pos[j] = p;
            let n = cross(&du, &dv);
            let ln2 = dot3(&n, &n);
            nrm[j] = n;
            w.len2[j] = ln2;
            w.good[j] = tangents_give_normal(floors, dot3(&du, &du), dot3(&dv, &dv), ln2);
        }
        for l in w.len2.iter_mut() {
            *l = 1.0 / l.sqrt();
        }
        for (n, &inv) in nrm.iter_mut().zip(&w.len2) {
            *n = [n[0] * inv, n[1] * inv, n[2] * inv];
        }
        for (j, &good) in w.good.iter().enumerate() {
            if !good {
                nrm[j] = self.fallback_normal(u, vs[j]);
            }
        }
    }
}

/// Per-task buffers of the normal sampler: the net contracted in u (and its
/// derivative), then per output sample the squared normal length (turned
/// into its inverse square root) and whether the normal is well defined.
struct RowScratch {
    row: Vec<[f64; 4]>,
    drow: Vec<[f64; 4]>,
    len2: Vec<f64>,
    good: Vec<bool>,
}
