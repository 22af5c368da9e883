//! Fast evaluation on a regular parameter grid, filling a [`SurfaceGrid`].
//!
//! Basis functions are computed once per u sample and once per v sample. For
//! each u sample the control net is contracted in u into one row of `nv`
//! homogeneous points (and its u derivative); each v sample then needs only
//! `degree_v + 1` terms of that row. With normals, v samples are processed
//! [`LANES`] at a time in structure-of-arrays form (vectorised across
//! samples, each lane doing the pointwise operations). Output rows are
//! computed in parallel, but every value is produced by the same operations
//! in the same order whatever the split, so the result is bit-identical for any number of threads, and
//! equal to [`Surface::point`] / [`Surface::normal`] at the same parameters.
//! On x86-64 CPUs with AVX2 the normal rows run through a copy of the lane
//! kernel written with AVX2 intrinsics (chosen at run time, without FMA:
//! every lane still performs the same correctly rounded operations, so the
//! bits are those of the portable kernel on any machine; tested).

use rayon::prelude::*;

use super::basis::{basis_and_first, basis_funs, find_span, Basis};
use super::surface::{axpy, project, rational_first, tangents_give_normal, Surface};
use super::MAX_ORDER;
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::vec3::{cross, dot};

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
                basis_and_first(span, t, degree, knots, &mut s.n, &mut s.d);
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
        self.grid_with(nu, nv, with_normals, Kernel::detect())
    }

    /// [`Surface::grid`] with the portable kernel only, whatever the CPU:
    /// for tests and benchmarks that compare the kernels.
    pub fn grid_portable(&self, nu: usize, nv: usize, with_normals: bool) -> SurfaceGrid {
        self.grid_with(nu, nv, with_normals, Kernel::Portable)
    }

    fn grid_with(&self, nu: usize, nv: usize, with_normals: bool, kernel: Kernel) -> SurfaceGrid {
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
                2 => self.fill::<2>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                3 => self.fill::<3>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                4 => self.fill::<4>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                5 => self.fill::<5>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                6 => self.fill::<6>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                7 => self.fill::<7>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
                _ => self.fill::<8>(&su, &sv, &us, &vs, kernel, &mut positions, &mut normals),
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
    #[allow(clippy::too_many_arguments)]
    fn fill<const Q: usize>(
        &self,
        su: &[Sample],
        sv: &[Sample],
        us: &[f64],
        vs: &[f64],
        kernel: Kernel,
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
            let chunks = v_chunks(sv, Q);
            let floors = self.derivative_floors();
            let scratch = || RowScratch {
                row: vec![[0.0; 4]; self.nv],
                drow: vec![[0.0; 4]; self.nv],
                rowb: vec![[[0.0; 2]; 4]; self.nv],
                drowb: vec![[[0.0; 2]; 4]; self.nv],
                hom: vec![[[Lanes::default(); 4]; 3]; chunks.chunks.len()],
            };
            positions
                .par_chunks_mut(nv)
                .zip(normals.par_chunks_mut(nv))
                .zip(su.par_iter().zip(us.par_iter()))
                .with_min_len(MIN_ROWS_PER_TASK)
                .for_each_init(scratch, |w, ((pos, nrm), (s, &u))| {
                    self.contract_row(s, true, &mut w.row, &mut w.drow);
                    if finite_rows(&w.row, &w.drow) {
                        #[cfg(target_arch = "x86_64")]
                        if kernel == Kernel::Avx2 {
                            // SAFETY: `Kernel::Avx2` is only chosen after
                            // `is_x86_feature_detected!("avx2")`.
                            unsafe {
                                avx2::row_with_normals(self, floors, w, &chunks, u, vs, pos, nrm)
                            };
                            return;
                        }
                        self.row_with_normals(floors, w, &chunks, u, vs, pos, nrm);
                    } else {
                        self.row_with_normals_scalar::<Q>(w, sv, u, vs, pos, nrm);
                    }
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
    /// product; the fallback of [`Surface::normal`] where it is degenerate),
    /// [`LANES`] samples at a time in structure-of-arrays form so that every
    /// step runs on vectors of samples: first the v contraction of every
    /// chunk of the row, then per chunk the division by w, the tangents,
    /// their cross product and its normalisation (short dependency chains
    /// that overlap from one chunk to the next), then the output in the
    /// caller's layout. Each lane performs exactly the operations of
    /// [`Surface::first_derivatives`] and [`Surface::unit_cross`] in their
    /// order (see [`VChunk`] for the zero-weight padding), so the bits agree
    /// with the pointwise normal.
    #[allow(clippy::too_many_arguments)]
    fn row_with_normals(
        &self,
        floors: (f64, f64),
        w: &mut RowScratch,
        chunks: &VChunks,
        u: f64,
        vs: &[f64],
        pos: &mut [[f64; 3]],
        nrm: &mut [[f64; 3]],
    ) {
        for (b, r) in w.rowb.iter_mut().zip(&w.row) {
            *b = r.map(|x| [x, x]);
        }
        for (b, r) in w.drowb.iter_mut().zip(&w.drow) {
            *b = r.map(|x| [x, x]);
        }
        let (row, drow) = (&w.rowb[..], &w.drowb[..]);
        for (c, h) in chunks.chunks.iter().zip(w.hom.iter_mut()) {
            let weights = &chunks.weights[c.weights..c.weights + 2 * c.len];
            let (wn, wd) = weights.split_at(c.len);
            let (row, drow) = (
                &row[c.start..c.start + c.len],
                &drow[c.start..c.start + c.len],
            );
            contract_v(row, drow, wn, wd, h);
        }
        let pos = pos.chunks_mut(LANES);
        let nrm = nrm.chunks_mut(LANES);
        for (((h, pos), nrm), vs) in w.hom.iter().zip(pos).zip(nrm).zip(vs.chunks(LANES)) {
            let (p, n, good) = lanes_normal(floors, h);
            for (k, (pos, nrm)) in pos.iter_mut().zip(nrm.iter_mut()).enumerate() {
                *pos = [p[0].0[k], p[1].0[k], p[2].0[k]];
                *nrm = [n[0].0[k], n[1].0[k], n[2].0[k]];
            }
            if good != ALL_GOOD {
                for (k, (nrm, &v)) in nrm.iter_mut().zip(vs).enumerate() {
                    if good & (1 << k) == 0 {
                        *nrm = self.fallback_normal(u, v);
                    }
                }
            }
        }
    }

    /// One output row with unit normals, one sample at a time: the same
    /// operations per sample as [`Surface::row_with_normals`] without the
    /// padding, for rows whose contracted values are not all finite.
    fn row_with_normals_scalar<const Q: usize>(
        &self,
        w: &RowScratch,
        sv: &[Sample],
        u: f64,
        vs: &[f64],
        pos: &mut [[f64; 3]],
        nrm: &mut [[f64; 3]],
    ) {
        for (j, t) in sv.iter().enumerate() {
            let a = combine::<Q>(&w.row, t.first, &t.n);
            let au = combine::<Q>(&w.drow, t.first, &t.n);
            let av = combine::<Q>(&w.row, t.first, &t.d);
            let (p, du, dv) = rational_first(&a, &au, &av);
            pos[j] = p;
            nrm[j] = self
                .unit_cross(&du, &dv)
                .unwrap_or_else(|| self.fallback_normal(u, vs[j]));
        }
    }
}

/// Which copy of the normal kernel runs.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Kernel {
    fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Kernel::Avx2;
        }
        Kernel::Portable
    }
}

/// Per-task buffers of the normal sampler: the net contracted in u and its
/// u derivative.
struct RowScratch {
    row: Vec<[f64; 4]>,
    drow: Vec<[f64; 4]>,
    /// `row` and `drow` with every value doubled, so that the v contraction
    /// reads each as a whole vector.
    rowb: Vec<Pair4>,
    drowb: Vec<Pair4>,
    /// Per chunk of output samples: `[A, A_u, A_v]` contracted in v.
    hom: Vec<[Hom; 3]>,
}

/// A homogeneous point with every coordinate doubled.
type Pair4 = [[f64; 2]; 4];

/// Output samples handled together by the normal sampler: two SSE2 vectors
/// (or one AVX vector) of f64 per quantity.
const LANES: usize = 4;

/// One value per lane, aligned so that loads and stores are whole vectors.
#[derive(Clone, Copy, Default)]
#[repr(C, align(16))]
struct Lanes([f64; LANES]);

/// `LANES` consecutive v samples of one row, whose basis windows are merged
/// into one window of control columns `start..start + len`. A lane whose own
/// window `first..first + Q` starts later or ends earlier gets weight +0.0 on
/// the extra columns. That does not change its sums by a single bit: the
/// accumulator starts at +0.0, and while it is +0.0 adding `+0.0 * x` (which
/// is ±0 for finite `x`) leaves +0.0; after the lane's last genuine term,
/// adding ±0 leaves any non-zero value unchanged and keeps +0.0 as +0.0 (the
/// sum is never -0.0: starting from +0.0, round-to-nearest gives -0.0 only for
/// -0.0 + -0.0). Finite `x` is checked per row ([`finite_rows`]); lanes past
/// the end of the row repeat the last sample and are not written.
#[derive(Clone, Copy)]
struct VChunk {
    start: usize,
    len: usize,
    /// Offset into [`VChunks::weights`] of this chunk's `len` basis values
    /// (one [`Lanes`] per column) followed by its `len` first derivatives.
    weights: usize,
}

/// The v samples of a grid cut into [`VChunk`]s, with their padded basis
/// values and derivatives.
struct VChunks {
    chunks: Vec<VChunk>,
    weights: Vec<Lanes>,
}

fn v_chunks(sv: &[Sample], order: usize) -> VChunks {
    let mut chunks = Vec::with_capacity(sv.len().div_ceil(LANES));
    let mut weights = Vec::new();
    for lanes in sv.chunks(LANES) {
        let start = lanes.iter().map(|t| t.first).min().unwrap_or(0);
        let end = lanes.iter().map(|t| t.first + order).max().unwrap_or(0);
        let len = end - start;
        let at = weights.len();
        weights.resize(at + 2 * len, Lanes::default());
        for k in 0..LANES {
            let t = &lanes[k.min(lanes.len() - 1)];
            for l in 0..order {
                let col = t.first - start + l;
                weights[at + col].0[k] = t.n[l];
                weights[at + len + col].0[k] = t.d[l];
            }
        }
        chunks.push(VChunk {
            start,
            len,
            weights: at,
        });
    }
    VChunks { chunks, weights }
}

/// Whether every contracted value of a row (and of its derivative) is finite,
/// the condition for the zero-weight padding of [`VChunk`].
fn finite_rows(row: &[[f64; 4]], drow: &[[f64; 4]]) -> bool {
    row.iter().chain(drow).flatten().all(|x| x.is_finite())
}

/// Homogeneous values of a chunk of samples, one [`Lanes`] per component.
type Hom = [Lanes; 4];

/// The v contraction of one chunk: per lane `a = sum_l N_l row[l]`,
/// `au = sum_l N_l drow[l]`, `av = sum_l N'_l row[l]` (`out = [a, au, av]`),
/// each summed from +0.0 in increasing `l` as [`combine`] does. One component
/// at a time, so that the accumulators stay in registers.
#[inline(always)]
fn contract_v(row: &[Pair4], drow: &[Pair4], wn: &[Lanes], wd: &[Lanes], out: &mut [Hom; 3]) {
    for c in 0..4 {
        let (mut a, mut au, mut av) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for (((p, pd), n), d) in row.iter().zip(drow).zip(wn).zip(wd) {
            let (x, xd) = (p[c], pd[c]);
            for k in 0..LANES {
                a[k] += n.0[k] * x[k % 2];
                au[k] += n.0[k] * xd[k % 2];
                av[k] += d.0[k] * x[k % 2];
            }
        }
        (out[0][c].0, out[1][c].0, out[2][c].0) = (a, au, av);
    }
}

/// All lanes have a normal.
const ALL_GOOD: u32 = (1 << LANES) - 1;

/// Per lane: the point, the unit normal and (bit `k` of the mask) whether the
/// normal is defined: the operations of [`rational_first`], [`cross`],
/// [`dot`], [`tangents_give_normal`] and [`Surface::unit_cross`] in their
/// order.
#[inline(always)]
fn lanes_normal(floors: (f64, f64), h: &[Hom; 3]) -> ([Lanes; 3], [Lanes; 3], u32) {
    let [a, au, av] = h;
    let mut p = [Lanes::default(); 3];
    let mut n = [Lanes::default(); 3];
    let mut good = 0;
    for k in 0..LANES {
        let inv = 1.0 / a[3].0[k];
        let s = [a[0].0[k] * inv, a[1].0[k] * inv, a[2].0[k] * inv];
        let d = |h: &Hom| {
            [
                (h[0].0[k] - h[3].0[k] * s[0]) * inv,
                (h[1].0[k] - h[3].0[k] * s[1]) * inv,
                (h[2].0[k] - h[3].0[k] * s[2]) * inv,
            ]
        };
        let (du, dv) = (d(au), d(av));
        let c = cross(du, dv);
        let ln2 = dot(c, c);
        good |= u32::from(tangents_give_normal(floors, dot(du, du), dot(dv, dv), ln2)) << k;
        let inv_len = 1.0 / ln2.sqrt();
        for i in 0..3 {
            p[i].0[k] = s[i];
            n[i].0[k] = c[i] * inv_len;
        }
    }
    (p, n, good)
}

/// The normal rows with AVX2 intrinsics, one 256-bit vector per quantity of
/// a [`VChunk`]: the operations of [`contract_v`] and [`lanes_normal`] lane
/// by lane (no FMA: each product and sum is rounded as there), with the
/// output transposed into the caller's layout by shuffles.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::{Lanes, RowScratch, Surface, VChunks, ALL_GOOD, LANES};
    use crate::geometry::nurbs::PARALLEL_TANGENTS;

    #[inline]
    #[target_feature(enable = "avx2")]
    fn load(l: &Lanes) -> __m256d {
        // SAFETY: `Lanes` holds `LANES` = 4 contiguous f64; unaligned load.
        unsafe { _mm256_loadu_pd(l.0.as_ptr()) }
    }

    /// Writes four points given as x, y, z vectors to `out` (exactly four
    /// `[f64; 3]`, i.e. 12 contiguous f64) as x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn store_points(out: &mut [[f64; 3]], [x, y, z]: [__m256d; 3]) {
        assert_eq!(out.len(), 4);
        let xy = _mm256_unpacklo_pd(x, y); // x0 y0 x2 y2
        let zx = _mm256_shuffle_pd::<0b1010>(z, x); // z0 x1 z2 x3
        let yz = _mm256_unpackhi_pd(y, z); // y1 z1 y3 z3
        let o0 = _mm256_permute2f128_pd::<0x20>(xy, zx);
        let o1 = _mm256_permute2f128_pd::<0x30>(yz, xy);
        let o2 = _mm256_permute2f128_pd::<0x31>(zx, yz);
        let dst = out.as_mut_ptr().cast::<f64>();
        // SAFETY: `out` is 4 `[f64; 3]` = 12 contiguous f64 (checked above).
        unsafe {
            _mm256_storeu_pd(dst, o0);
            _mm256_storeu_pd(dst.add(4), o1);
            _mm256_storeu_pd(dst.add(8), o2);
        }
    }

    /// Lane `k` of each of three vectors.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn lane(v: [__m256d; 3], k: usize) -> [f64; 3] {
        let mut a = [[0.0; LANES]; 3];
        for (a, v) in a.iter_mut().zip(v) {
            // SAFETY: `a` holds 4 f64.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
        }
        [a[0][k], a[1][k], a[2][k]]
    }

    /// [`Surface::row_with_normals`] with AVX2.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn row_with_normals(
        s: &Surface,
        floors: (f64, f64),
        w: &RowScratch,
        chunks: &VChunks,
        u: f64,
        vs: &[f64],
        pos: &mut [[f64; 3]],
        nrm: &mut [[f64; 3]],
    ) {
        let one = _mm256_set1_pd(1.0);
        let (f0, f1) = (_mm256_set1_pd(floors.0), _mm256_set1_pd(floors.1));
        let pt2 = _mm256_set1_pd(PARALLEL_TANGENTS * PARALLEL_TANGENTS);
        for (ci, c) in chunks.chunks.iter().enumerate() {
            let weights = &chunks.weights[c.weights..c.weights + 2 * c.len];
            let (wn, wd) = weights.split_at(c.len);
            let row = &w.row[c.start..c.start + c.len];
            let drow = &w.drow[c.start..c.start + c.len];
            let zero = _mm256_setzero_pd();
            let (mut a, mut au, mut av) = ([zero; 4], [zero; 4], [zero; 4]);
            for (((p, pd), n), d) in row.iter().zip(drow).zip(wn).zip(wd) {
                let (n, d) = (load(n), load(d));
                for i in 0..4 {
                    let (x, xd) = (_mm256_set1_pd(p[i]), _mm256_set1_pd(pd[i]));
                    a[i] = _mm256_add_pd(a[i], _mm256_mul_pd(n, x));
                    au[i] = _mm256_add_pd(au[i], _mm256_mul_pd(n, xd));
                    av[i] = _mm256_add_pd(av[i], _mm256_mul_pd(d, x));
                }
            }
            // rational_first
            let inv = _mm256_div_pd(one, a[3]);
            let pt: [__m256d; 3] = std::array::from_fn(|i| _mm256_mul_pd(a[i], inv));
            let d = |h: &[__m256d; 4]| -> [__m256d; 3] {
                std::array::from_fn(|i| {
                    _mm256_mul_pd(_mm256_sub_pd(h[i], _mm256_mul_pd(h[3], pt[i])), inv)
                })
            };
            let (du, dv) = (d(&au), d(&av));
            // cross, dot
            let cross = [
                _mm256_sub_pd(_mm256_mul_pd(du[1], dv[2]), _mm256_mul_pd(du[2], dv[1])),
                _mm256_sub_pd(_mm256_mul_pd(du[2], dv[0]), _mm256_mul_pd(du[0], dv[2])),
                _mm256_sub_pd(_mm256_mul_pd(du[0], dv[1]), _mm256_mul_pd(du[1], dv[0])),
            ];
            let dot = |x: &[__m256d; 3], y: &[__m256d; 3]| {
                let xy = _mm256_add_pd(_mm256_mul_pd(x[0], y[0]), _mm256_mul_pd(x[1], y[1]));
                _mm256_add_pd(xy, _mm256_mul_pd(x[2], y[2]))
            };
            let (ln2, lu2, lv2) = (dot(&cross, &cross), dot(&du, &du), dot(&dv, &dv));
            // tangents_give_normal: !(lu2 <= f0 || lv2 <= f1) && ln2 > min,
            // ordered comparisons (false for NaN, as in Rust).
            let min = _mm256_mul_pd(_mm256_mul_pd(pt2, lu2), lv2);
            let short = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LE_OQ>(lu2, f0),
                _mm256_cmp_pd::<_CMP_LE_OQ>(lv2, f1),
            );
            let ok = _mm256_andnot_pd(short, _mm256_cmp_pd::<_CMP_GT_OQ>(ln2, min));
            let good = _mm256_movemask_pd(ok) as u32;
            // unit_cross
            let inv_len = _mm256_div_pd(one, _mm256_sqrt_pd(ln2));
            let n: [__m256d; 3] = std::array::from_fn(|i| _mm256_mul_pd(cross[i], inv_len));

            let lo = ci * LANES;
            let m = (vs.len() - lo).min(LANES);
            if m == LANES {
                store_points(&mut pos[lo..lo + LANES], pt);
                store_points(&mut nrm[lo..lo + LANES], n);
            } else {
                for k in 0..m {
                    pos[lo + k] = lane(pt, k);
                    nrm[lo + k] = lane(n, k);
                }
            }
            if good & ALL_GOOD != ALL_GOOD {
                for k in 0..m {
                    if good & (1 << k) == 0 {
                        nrm[lo + k] = s.fallback_normal(u, vs[lo + k]);
                    }
                }
            }
        }
    }
}
