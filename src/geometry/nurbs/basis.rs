//! B-spline basis functions on a clamped knot vector.
//!
//! All routines write into fixed-size stack buffers of [`MAX_ORDER`] entries
//! so that evaluation never allocates. Preconditions (guaranteed for the knot
//! vectors of a constructed [`Surface`](super::Surface)): `1 <= degree <=
//! MAX_DEGREE`, `knots.len() >= 2 * (degree + 1)`, non-decreasing, with a
//! non-empty domain `knots[degree] < knots[knots.len() - degree - 1]`. A
//! violated precondition may panic on a slice index; it never reads out of
//! bounds.

use super::MAX_ORDER;

/// Basis values `N[r]` for `r in 0..=degree` (entries past `degree` are 0).
pub type Basis = [f64; MAX_ORDER];

/// Basis values and derivatives: `ders[k][r]` is the k-th derivative of
/// `N_{span-degree+r, degree}`, for `k in 0..=2`.
pub type BasisDerivs = [[f64; MAX_ORDER]; 3];

/// Knot span index `i` with `knots[i] <= u < knots[i + 1]` (The NURBS Book,
/// A2.1, binary search).
///
/// At the right end of the domain, `u >= knots[n + 1]`, the last non-empty
/// span `n` is returned, so that `u = u_max` evaluates the last control point
/// instead of falling off the end. Parameters outside the domain are treated
/// as the nearest end. A NaN parameter returns some valid span (the result of
/// evaluating there is NaN); it never loops or panics.
pub fn find_span(knots: &[f64], degree: usize, u: f64) -> usize {
    let n = knots.len() - degree - 2;
    if u >= knots[n + 1] {
        return n;
    }
    if u <= knots[degree] {
        return degree;
    }
    let (mut low, mut high) = (degree, n + 1);
    let mut mid = (low + high) / 2;
    while u < knots[mid] || u >= knots[mid + 1] {
        if u < knots[mid] {
            high = mid;
        } else {
            low = mid;
        }
        mid = (low + high) / 2;
    }
    mid
}

/// The `degree + 1` non-vanishing basis functions at `u` in `span`
/// (The NURBS Book, A2.2, the triangular Cox-de Boor scheme that never
/// divides by a zero-length knot interval).
pub fn basis_funs(span: usize, u: f64, degree: usize, knots: &[f64], out: &mut Basis) {
    let mut left = [0.0; MAX_ORDER];
    let mut right = [0.0; MAX_ORDER];
    *out = [0.0; MAX_ORDER];
    out[0] = 1.0;
    for j in 1..=degree {
        raise(j, span, u, knots, &mut left, &mut right, out);
    }
}

/// One level of A2.2: the degree `j - 1` values in `n` become those of
/// degree `j` (the knot distances `left[j]`, `right[j]` filled in first).
#[inline(always)]
fn raise(
    j: usize,
    span: usize,
    u: f64,
    knots: &[f64],
    left: &mut Basis,
    right: &mut Basis,
    n: &mut Basis,
) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    let mut saved = 0.0;
    for r in 0..j {
        let temp = n[r] / (right[r + 1] + left[j - r]);
        n[r] = saved + right[r + 1] * temp;
        saved = left[j - r] * temp;
    }
    n[j] = saved;
}

/// Basis values `n` and first derivatives `d` at `u` in `span`: the `n = 1`
/// case of [`ders_basis_funs`] without its tables (the hot path of foot-point
/// searches and normal grids). Entries past `degree` are not written.
///
/// Bit-identical to [`ders_basis_funs`]: the values by the operations of
/// [`basis_funs`]; for the derivatives, A2.3 with n = 1 reduces to
/// `p (1/den[r-1] N[r-1] + (-1/den[r]) N[r])` over the degree `p - 1` values
/// `N` and the last level's knot differences `den`, with the first term
/// absent (the sum starting at +0.0) for `r = 0` and the second for `r = p`.
/// Here `-1/x = -(1/x)` and `a + -(b) = a - b` exactly, and each reciprocal
/// is computed once instead of twice.
pub fn basis_and_first(
    span: usize,
    u: f64,
    degree: usize,
    knots: &[f64],
    n: &mut Basis,
    d: &mut Basis,
) {
    basis_and_first_inline(span, u, degree, knots, n, d)
}

/// [`basis_and_first`], always inlined: with a constant `degree` its loops
/// unroll.
#[inline(always)]
pub(super) fn basis_and_first_inline(
    span: usize,
    u: f64,
    degree: usize,
    knots: &[f64],
    n: &mut Basis,
    d: &mut Basis,
) {
    let p = degree;
    let mut left = [0.0; MAX_ORDER];
    let mut right = [0.0; MAX_ORDER];
    n[0] = 1.0;
    for j in 1..p {
        raise(j, span, u, knots, &mut left, &mut right, n);
    }
    // The last level, j = p: `n` holds the degree p - 1 values.
    left[p] = u - knots[span + 1 - p];
    right[p] = knots[span + p] - u;
    let scale = p as f64;
    let mut saved = 0.0;
    let mut rising = 0.0;
    for r in 0..p {
        let den = right[r + 1] + left[p - r];
        let lower = n[r];
        let temp = lower / den;
        n[r] = saved + right[r + 1] * temp;
        saved = left[p - r] * temp;
        let falling = (1.0 / den) * lower;
        d[r] = (rising - falling) * scale;
        rising = falling;
    }
    n[p] = saved;
    d[p] = rising * scale;
}

/// Basis functions and their derivatives up to order `n <= 2` at `u` in
/// `span` (The NURBS Book, A2.3). Derivatives of order above `degree` are 0.
///
/// The order-0 row is computed by the same sequence of operations as
/// [`basis_funs`], so both give bit-identical values.
pub fn ders_basis_funs(
    span: usize,
    u: f64,
    degree: usize,
    n: usize,
    knots: &[f64],
    ders: &mut BasisDerivs,
) {
    let p = degree;
    let ndu = ndu_table(span, u, p, knots);
    *ders = [[0.0; MAX_ORDER]; 3];
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let n = n.min(p).min(2);
    for r in 0..=p {
        derivs_of_one(&ndu, p, n, r, ders);
    }
    let mut factor = p as f64;
    for (k, row) in ders.iter_mut().enumerate().take(n + 1).skip(1) {
        for d in row.iter_mut().take(p + 1) {
            *d *= factor;
        }
        factor *= (p - k) as f64;
    }
}

/// The table of A2.3: basis functions of all degrees up to `p` above the
/// diagonal, knot differences below it.
fn ndu_table(span: usize, u: f64, p: usize, knots: &[f64]) -> [[f64; MAX_ORDER]; MAX_ORDER] {
    let mut ndu = [[0.0; MAX_ORDER]; MAX_ORDER];
    let mut left = [0.0; MAX_ORDER];
    let mut right = [0.0; MAX_ORDER];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    ndu
}

/// Derivatives `1..=n` of basis function `r` (the inner loop of A2.3, with
/// the two alternating rows of coefficients `a`). Not yet scaled by
/// `p!/(p-k)!`.
fn derivs_of_one(
    ndu: &[[f64; MAX_ORDER]; MAX_ORDER],
    p: usize,
    n: usize,
    r: usize,
    ders: &mut BasisDerivs,
) {
    let mut a = [[0.0; MAX_ORDER]; 2];
    let (mut s1, mut s2) = (0, 1);
    a[0][0] = 1.0;
    let ri = r as isize;
    for k in 1..=n {
        let mut d = 0.0;
        let rk = ri - k as isize;
        let pk = p - k;
        if rk >= 0 {
            a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
            d = a[s2][0] * ndu[rk as usize][pk];
        }
        let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
        let j2 = if ri - 1 <= pk as isize { k - 1 } else { p - r };
        for j in j1..=j2 {
            let idx = (rk + j as isize) as usize;
            a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
            d += a[s2][j] * ndu[idx][pk];
        }
        if r <= pk {
            a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
            d += a[s2][k] * ndu[r][pk];
        }
        ders[k][r] = d;
        std::mem::swap(&mut s1, &mut s2);
    }
}
