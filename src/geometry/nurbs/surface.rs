//! The rational tensor-product surface: validated construction and pointwise
//! evaluation.

use super::basis::{
    basis_and_first, basis_and_first_inline, basis_funs, ders_basis_funs, find_span, Basis,
    BasisDerivs,
};
use super::error::{Direction, NurbsError};
use super::{MAX_DEGREE, MAX_ORDER};
use crate::geometry::vec3::{cross, dot, norm};

/// A derivative smaller than this fraction of the surface's typical derivative
/// (model size / domain width) is treated as zero when forming the normal.
/// Collapsed rows (poles) give derivatives at rounding level, about 1e-16 of
/// that scale; 1e-10 leaves six orders of margin, and a genuine surface does
/// not have tangents that short except within 1e-10 of a pole, where the
/// fallback normal is as good.
pub const DEGENERATE_DERIVATIVE: f64 = 1e-10;

/// `|S_u x S_v| <= PARALLEL_TANGENTS * |S_u| |S_v|` (the sine of the angle
/// between the tangents) counts as parallel tangents: no tangent plane. At
/// 1e-12 the computed cross product would carry less than ~4 significant
/// digits of direction, so it is not trusted.
pub const PARALLEL_TANGENTS: f64 = 1e-12;

/// Fallback normal steps, as fractions of each domain width, tried in order
/// (see [`Surface::normal`]). The first is small enough that the normal is the
/// limit normal to ~1e-6 rad on a smooth surface and large enough that
/// derivatives there are well above [`DEGENERATE_DERIVATIVE`].
pub const NORMAL_FALLBACK_STEPS: [f64; 3] = [1e-6, 1e-4, 1e-2];

/// Returned by [`Surface::normal`] where no tangent plane exists anywhere near
/// the parameter (the surface collapsed to a curve or a point).
pub const FALLBACK_NORMAL: [f64; 3] = [0.0, 0.0, 1.0];

/// Position and partial derivatives of a surface up to order 2.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceDerivatives {
    pub point: [f64; 3],
    pub du: [f64; 3],
    pub dv: [f64; 3],
    pub duu: [f64; 3],
    pub duv: [f64; 3],
    pub dvv: [f64; 3],
}

/// A rational tensor-product B-spline surface on clamped knot vectors.
///
/// Invariants (checked by the constructors, so evaluation never fails):
/// degrees in `1..=MAX_DEGREE` and below the control point counts, knot
/// vectors of length `count + degree + 1`, finite, non-decreasing, clamped
/// (end knots of multiplicity exactly `degree + 1`, non-empty domain),
/// interior multiplicity at most `degree`, weights positive and finite,
/// homogeneous coordinates finite.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    pub(super) degree_u: usize,
    pub(super) degree_v: usize,
    pub(super) knots_u: Vec<f64>,
    pub(super) knots_v: Vec<f64>,
    pub(super) nu: usize,
    pub(super) nv: usize,
    /// Homogeneous control points `(w x, w y, w z, w)`, row-major `i * nv + j`.
    pub(super) ctrl: Vec<[f64; 4]>,
    /// Diagonal of the control net's bounding box: the scale of relative
    /// tolerances.
    pub(super) size: f64,
}

impl Surface {
    /// Builds a surface from Cartesian control points and weights, both
    /// row-major (`i * nv + j`, `nu` rows along u of `nv` points along v).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        degree_u: usize,
        degree_v: usize,
        knots_u: Vec<f64>,
        knots_v: Vec<f64>,
        nu: usize,
        nv: usize,
        points: Vec<[f64; 3]>,
        weights: Vec<f64>,
    ) -> Result<Surface, NurbsError> {
        check_degree(Direction::U, degree_u, nu)?;
        check_degree(Direction::V, degree_v, nv)?;
        check_knots(Direction::U, &knots_u, degree_u, nu)?;
        check_knots(Direction::V, &knots_v, degree_v, nv)?;
        let ctrl = homogeneous(nu * nv, &points, &weights)?;
        let size = bbox_diagonal(&points);
        Ok(Surface {
            degree_u,
            degree_v,
            knots_u,
            knots_v,
            nu,
            nv,
            ctrl,
            size,
        })
    }

    /// Like [`Surface::new`] with the default knots: clamped uniform on [0, 1].
    pub fn clamped_uniform(
        degree_u: usize,
        degree_v: usize,
        nu: usize,
        nv: usize,
        points: Vec<[f64; 3]>,
        weights: Vec<f64>,
    ) -> Result<Surface, NurbsError> {
        check_degree(Direction::U, degree_u, nu)?;
        check_degree(Direction::V, degree_v, nv)?;
        let ku = clamped_uniform_knots(nu, degree_u);
        let kv = clamped_uniform_knots(nv, degree_v);
        Surface::new(degree_u, degree_v, ku, kv, nu, nv, points, weights)
    }

    pub fn degree_u(&self) -> usize {
        self.degree_u
    }
    pub fn degree_v(&self) -> usize {
        self.degree_v
    }
    pub fn knots_u(&self) -> &[f64] {
        &self.knots_u
    }
    pub fn knots_v(&self) -> &[f64] {
        &self.knots_v
    }
    /// Number of control rows (u direction).
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// Number of control points per row (v direction).
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Diagonal of the control net's bounding box (model size of the surface).
    pub fn size(&self) -> f64 {
        self.size
    }
    /// Homogeneous control points `(w x, w y, w z, w)`, row-major.
    pub fn homogeneous_points(&self) -> &[[f64; 4]] {
        &self.ctrl
    }
    /// Parameter domain `(u_min, u_max)`.
    pub fn domain_u(&self) -> (f64, f64) {
        domain(&self.knots_u, self.degree_u)
    }
    /// Parameter domain `(v_min, v_max)`.
    pub fn domain_v(&self) -> (f64, f64) {
        domain(&self.knots_v, self.degree_v)
    }

    /// Cartesian control point `(i, j)`, or `None` outside the net.
    pub fn control_point(&self, i: usize, j: usize) -> Option<[f64; 3]> {
        (i < self.nu && j < self.nv).then(|| project(self.ctrl[i * self.nv + j]))
    }

    /// Weight of control point `(i, j)`, or `None` outside the net.
    pub fn weight(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.nu && j < self.nv).then(|| self.ctrl[i * self.nv + j][3])
    }

    /// Sets the weight of control point `(i, j)`, keeping its Cartesian
    /// position. A weight above 1 pulls the surface toward the point; an
    /// interpolated surface then no longer passes exactly through its data.
    pub fn set_weight(&mut self, i: usize, j: usize, weight: f64) -> Result<(), NurbsError> {
        let (nu, nv) = (self.nu, self.nv);
        if i >= nu || j >= nv {
            return Err(NurbsError::IndexOutOfRange { i, j, nu, nv });
        }
        let index = i * nv + j;
        let p = project(self.ctrl[index]);
        self.ctrl[index] = weighted(index, p, weight)?;
        Ok(())
    }

    /// Point `S(u, v)` (The NURBS Book, A4.3: contract the homogeneous net in
    /// u, then in v, then project). Parameters outside the domain are clamped
    /// to it.
    pub fn point(&self, u: f64, v: f64) -> [f64; 3] {
        let (u, v) = self.clamp_params(u, v);
        let (su, sv) = (self.span_u(u), self.span_v(v));
        let mut bu = [0.0; MAX_ORDER];
        let mut bv = [0.0; MAX_ORDER];
        basis_funs(su, u, self.degree_u, &self.knots_u, &mut bu);
        basis_funs(sv, v, self.degree_v, &self.knots_v, &mut bv);
        let (r0, c0) = (su - self.degree_u, sv - self.degree_v);
        let mut acc = [0.0; 4];
        for (l, &b) in bv.iter().take(self.degree_v + 1).enumerate() {
            let t = self.contract_u(r0, &bu, c0 + l);
            axpy(&mut acc, b, &t);
        }
        project(acc)
    }

    /// Unit normal `S_u x S_v / |S_u x S_v|`.
    ///
    /// Where that vanishes (a pole: a control row or column collapsed to one
    /// point; or parallel tangents), the normal is taken at a nearby
    /// parameter: both u and v are moved toward the domain centre by each of
    /// [`NORMAL_FALLBACK_STEPS`] (fractions of the domain widths) in turn, and
    /// the first regular normal is used. That is the limit of the normal as
    /// the degenerate point is approached from inside, to about the step size.
    /// If every step fails the surface has no tangent plane near `(u, v)` and
    /// [`FALLBACK_NORMAL`] (+z) is returned, so that outputs stay finite.
    pub fn normal(&self, u: f64, v: f64) -> [f64; 3] {
        let (_, su, sv) = self.first_derivatives(u, v);
        self.unit_cross(&su, &sv)
            .unwrap_or_else(|| self.fallback_normal(u, v))
    }

    /// Position and first derivatives `(S, S_u, S_v)` (A3.6 with d = 1 for the
    /// homogeneous derivatives, then the first-order case of A4.4).
    ///
    /// The hot call of foot-point searches, so it uses [`basis_and_first`]
    /// and contracts each control point once for both `A` and `A_u`
    /// (unrolled for bicubic surfaces). Every accumulator still sums the same
    /// terms in the same order as the general A2.3/A3.6 path
    /// ([`ders_basis_funs`], [`Surface::contract_u`] per basis row), so the
    /// bits are those of that path (tested for every degree).
    pub fn first_derivatives(&self, u: f64, v: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let (u, v) = self.clamp_params(u, v);
        let (p, q) = (self.degree_u, self.degree_v);
        let (su, sv) = (self.span_u(u), self.span_v(v));
        let (mut nu, mut du) = ([0.0; MAX_ORDER], [0.0; MAX_ORDER]);
        let (mut nv, mut dv) = ([0.0; MAX_ORDER], [0.0; MAX_ORDER]);
        let (r0, c0) = (su - p, sv - q);
        let (a, au, av) = if (p, q) == (3, 3) {
            // Constant degrees: the basis loops unroll too.
            basis_and_first_inline(su, u, 3, &self.knots_u, &mut nu, &mut du);
            basis_and_first_inline(sv, v, 3, &self.knots_v, &mut nv, &mut dv);
            self.contract_first_fixed::<4, 4>(r0, c0, [&nu, &du, &nv, &dv])
        } else {
            basis_and_first(su, u, p, &self.knots_u, &mut nu, &mut du);
            basis_and_first(sv, v, q, &self.knots_v, &mut nv, &mut dv);
            self.contract_first(r0, c0, [&nu, &du, &nv, &dv])
        };
        rational_first(&a, &au, &av)
    }

    /// `(A, A_u, A_v)` at the window starting at control point `(r0, c0)`
    /// from the basis values and derivatives `[N_u, N_u', N_v, N_v']`: per
    /// column `l`, `t = sum_k N_u[k] P[r0+k][c0+l]` and `t_u` likewise with
    /// `N_u'` (as [`Surface::contract_u`]), then `A += N_v[l] t`,
    /// `A_u += N_v[l] t_u`, `A_v += N_v'[l] t`.
    #[inline(always)]
    fn contract_first(
        &self,
        r0: usize,
        c0: usize,
        b: [&Basis; 4],
    ) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let [nu, du, nv, dv] = b;
        let (p, q) = (self.degree_u, self.degree_v);
        let (mut a, mut au, mut av) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for l in 0..=q {
            let (mut t, mut tu) = ([0.0; 4], [0.0; 4]);
            for k in 0..=p {
                let x = &self.ctrl[(r0 + k) * self.nv + c0 + l];
                axpy(&mut t, nu[k], x);
                axpy(&mut tu, du[k], x);
            }
            axpy(&mut a, nv[l], &t);
            axpy(&mut au, nv[l], &tu);
            axpy(&mut av, dv[l], &t);
        }
        (a, au, av)
    }

    /// [`Surface::contract_first`] for orders `P = degree_u + 1` and
    /// `Q = degree_v + 1` known at compile time (fully unrolled, one bounds
    /// check per control row).
    #[inline(always)]
    fn contract_first_fixed<const P: usize, const Q: usize>(
        &self,
        r0: usize,
        c0: usize,
        b: [&Basis; 4],
    ) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let [nu, du, nv, dv] = b;
        let rows: [&[[f64; 4]; Q]; P] = std::array::from_fn(|k| {
            let start = (r0 + k) * self.nv + c0;
            self.ctrl[start..]
                .first_chunk::<Q>()
                .expect("the basis window lies inside the control net")
        });
        let (mut a, mut au, mut av) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for l in 0..Q {
            let (mut t, mut tu) = ([0.0; 4], [0.0; 4]);
            for k in 0..P {
                let x = &rows[k][l];
                axpy(&mut t, nu[k], x);
                axpy(&mut tu, du[k], x);
            }
            axpy(&mut a, nv[l], &t);
            axpy(&mut au, nv[l], &tu);
            axpy(&mut av, dv[l], &t);
        }
        (a, au, av)
    }

    /// Position and all partial derivatives up to order 2: The NURBS Book
    /// A3.6 for the derivatives of the homogeneous surface `A(u,v), w(u,v)`,
    /// then A4.4 (Leibniz rule) for those of the rational surface `A / w`.
    pub fn derivatives(&self, u: f64, v: f64) -> SurfaceDerivatives {
        let h = self.homogeneous_derivatives::<2>(u, v);
        let s = rational_derivatives::<2>(&h);
        SurfaceDerivatives {
            point: s[0][0],
            du: s[1][0],
            dv: s[0][1],
            duu: s[2][0],
            duv: s[1][1],
            dvv: s[0][2],
        }
    }

    /// The position and the first partial derivatives `[S, S_u, S_v]` with
    /// the same bits as [`Surface::derivatives`] gives them (the same
    /// operations, stopped before the second order: about half the work).
    /// [`Surface::first_derivatives`] is quicker still, but rounds
    /// differently.
    pub fn first_partials(&self, u: f64, v: f64) -> [[f64; 3]; 3] {
        let h = self.homogeneous_derivatives::<1>(u, v);
        let s = rational_derivatives::<1>(&h);
        [s[0][0], s[1][0], s[0][1]]
    }

    /// A3.6 with d = `D` (1 or 2): `skl[k][l]` is the derivative of order k
    /// in u and l in v of the homogeneous surface, for `k + l <= D` (zero
    /// beyond). Each entry is computed by the same operations for any `D`.
    fn homogeneous_derivatives<const D: usize>(&self, u: f64, v: f64) -> [[[f64; 4]; 3]; 3] {
        let (u, v) = self.clamp_params(u, v);
        let (p, q) = (self.degree_u, self.degree_v);
        let (su, sv) = (self.span_u(u), self.span_v(v));
        let mut nu: BasisDerivs = [[0.0; MAX_ORDER]; 3];
        let mut nv: BasisDerivs = [[0.0; MAX_ORDER]; 3];
        ders_basis_funs(su, u, p, D, &self.knots_u, &mut nu);
        ders_basis_funs(sv, v, q, D, &self.knots_v, &mut nv);
        let (r0, c0) = (su - p, sv - q);
        let mut skl = [[[0.0; 4]; 3]; 3];
        for k in 0..=D {
            let mut temp = [[0.0; 4]; MAX_ORDER];
            for (s, t) in temp.iter_mut().enumerate().take(q + 1) {
                *t = self.contract_u(r0, &nu[k], c0 + s);
            }
            for l in 0..=(D - k) {
                for (s, t) in temp.iter().enumerate().take(q + 1) {
                    axpy(&mut skl[k][l], nv[l][s], t);
                }
            }
        }
        skl
    }

    /// `sum_k basis[k] * P^w[r0 + k][j]`: one column of the net contracted in
    /// u. The grid sampler uses the same function, so grid and pointwise
    /// values come from the same operations.
    #[inline(always)]
    pub(super) fn contract_u(&self, r0: usize, basis: &Basis, j: usize) -> [f64; 4] {
        let mut acc = [0.0; 4];
        for (k, &b) in basis.iter().take(self.degree_u + 1).enumerate() {
            axpy(&mut acc, b, &self.ctrl[(r0 + k) * self.nv + j]);
        }
        acc
    }

    pub(super) fn span_u(&self, u: f64) -> usize {
        find_span(&self.knots_u, self.degree_u, u)
    }
    pub(super) fn span_v(&self, v: f64) -> usize {
        find_span(&self.knots_v, self.degree_v, v)
    }

    /// `(u, v)` clamped to the domain (NaN stays NaN: evaluation then gives
    /// NaN, without panicking).
    fn clamp_params(&self, u: f64, v: f64) -> (f64, f64) {
        let (u0, u1) = self.domain_u();
        let (v0, v1) = self.domain_v();
        (u.clamp(u0, u1), v.clamp(v0, v1))
    }

    /// The unit normal from the tangents, or `None` where they are too short
    /// or too parallel to define one (see [`DEGENERATE_DERIVATIVE`],
    /// [`PARALLEL_TANGENTS`]).
    #[inline]
    pub(super) fn unit_cross(&self, su: &[f64; 3], sv: &[f64; 3]) -> Option<[f64; 3]> {
        let n = cross(*su, *sv);
        let ln2 = dot(n, n);
        if !tangents_give_normal(self.derivative_floors(), dot(*su, *su), dot(*sv, *sv), ln2) {
            return None;
        }
        let inv = 1.0 / ln2.sqrt();
        Some([n[0] * inv, n[1] * inv, n[2] * inv])
    }

    /// Squared smallest lengths of S_u and S_v that count as non-degenerate
    /// ([`DEGENERATE_DERIVATIVE`] relative to the net's size per unit of
    /// parameter). The grid sampler computes them once per row.
    pub(super) fn derivative_floors(&self) -> (f64, f64) {
        let (u0, u1) = self.domain_u();
        let (v0, v1) = self.domain_v();
        let tu = DEGENERATE_DERIVATIVE * self.size / (u1 - u0);
        let tv = DEGENERATE_DERIVATIVE * self.size / (v1 - v0);
        (tu * tu, tv * tv)
    }

    /// The documented fallback of [`Surface::normal`].
    pub(super) fn fallback_normal(&self, u: f64, v: f64) -> [f64; 3] {
        let (u0, u1) = self.domain_u();
        let (v0, v1) = self.domain_v();
        let inward = |x: f64, a: f64, b: f64, step: f64| {
            let x = x.clamp(a, b);
            let dir = if x < 0.5 * (a + b) { 1.0 } else { -1.0 };
            x + dir * step * (b - a)
        };
        for step in NORMAL_FALLBACK_STEPS {
            let (uu, vv) = (inward(u, u0, u1, step), inward(v, v0, v1, step));
            let (_, su, sv) = self.first_derivatives(uu, vv);
            if let Some(n) = self.unit_cross(&su, &sv) {
                return n;
            }
        }
        FALLBACK_NORMAL
    }
}

/// Default knots: clamped uniform on [0, 1] (`degree + 1` zeros, evenly
/// spaced interior knots, `degree + 1` ones).
pub fn clamped_uniform_knots(count: usize, degree: usize) -> Vec<f64> {
    let spans = count.saturating_sub(degree).max(1);
    let mut knots = vec![0.0; degree + 1];
    knots.extend((1..spans).map(|i| i as f64 / spans as f64));
    knots.resize(knots.len() + degree + 1, 1.0);
    knots
}

fn domain(knots: &[f64], degree: usize) -> (f64, f64) {
    (knots[degree], knots[knots.len() - degree - 1])
}

fn check_degree(direction: Direction, degree: usize, count: usize) -> Result<(), NurbsError> {
    if !(1..=MAX_DEGREE).contains(&degree) {
        return Err(NurbsError::DegreeOutOfRange { direction, degree });
    }
    if count < 2 {
        return Err(NurbsError::TooFewPoints { direction, count });
    }
    if degree >= count {
        return Err(NurbsError::DegreeTooHigh {
            direction,
            degree,
            count,
        });
    }
    Ok(())
}

/// Checks length, finiteness, order, clamping and multiplicities.
fn check_knots(
    direction: Direction,
    knots: &[f64],
    degree: usize,
    count: usize,
) -> Result<(), NurbsError> {
    let expected = count + degree + 1;
    if knots.len() != expected {
        return Err(NurbsError::KnotCount {
            direction,
            expected,
            found: knots.len(),
        });
    }
    if let Some(index) = knots.iter().position(|k| !k.is_finite()) {
        return Err(NurbsError::NonFiniteKnot { direction, index });
    }
    if let Some(index) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
        return Err(NurbsError::DecreasingKnots { direction, index });
    }
    let (first, last) = (knots[0], knots[expected - 1]);
    let clamped = knots[..=degree].iter().all(|&k| k == first)
        && knots[count..].iter().all(|&k| k == last)
        && knots[degree + 1] > first
        && knots[count - 1] < last;
    if !clamped {
        return Err(NurbsError::NotClamped { direction });
    }
    check_interior_multiplicity(direction, &knots[degree + 1..count], degree)
}

fn check_interior_multiplicity(
    direction: Direction,
    interior: &[f64],
    degree: usize,
) -> Result<(), NurbsError> {
    let mut start = 0;
    while start < interior.len() {
        let end = start
            + interior[start..]
                .iter()
                .take_while(|&&k| k == interior[start])
                .count();
        if end - start > degree {
            let (index, multiplicity) = (start + degree + 1, end - start);
            return Err(NurbsError::KnotMultiplicity {
                direction,
                index,
                multiplicity,
            });
        }
        start = end;
    }
    Ok(())
}

fn homogeneous(
    n: usize,
    points: &[[f64; 3]],
    weights: &[f64],
) -> Result<Vec<[f64; 4]>, NurbsError> {
    if points.len() != n {
        return Err(NurbsError::CountMismatch {
            what: "control points",
            expected: n,
            found: points.len(),
        });
    }
    if weights.len() != n {
        return Err(NurbsError::CountMismatch {
            what: "weights",
            expected: n,
            found: weights.len(),
        });
    }
    points
        .iter()
        .zip(weights)
        .enumerate()
        .map(|(i, (p, &w))| weighted(i, *p, w))
        .collect()
}

/// `(w x, w y, w z, w)`, rejecting bad weights and non-finite results.
fn weighted(index: usize, p: [f64; 3], weight: f64) -> Result<[f64; 4], NurbsError> {
    if !(weight.is_finite() && weight > 0.0) {
        return Err(NurbsError::InvalidWeight { index, weight });
    }
    let h = [p[0] * weight, p[1] * weight, p[2] * weight, weight];
    if p.iter().chain(&h).all(|c| c.is_finite()) {
        Ok(h)
    } else {
        Err(NurbsError::NonFiniteCoordinate { index })
    }
}

fn bbox_diagonal(points: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let size = norm(d);
    if size.is_finite() {
        size
    } else {
        0.0
    }
}

/// A4.4 for d = 2: derivatives of `A / w` from those of `(A, w)`.
fn rational_derivatives<const D: usize>(h: &[[[f64; 4]; 3]; 3]) -> [[[f64; 3]; 3]; 3] {
    const BIN: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 2.0, 1.0]];
    let w = |k: usize, l: usize| h[k][l][3];
    let mut s = [[[0.0; 3]; 3]; 3];
    for k in 0..=D {
        for l in 0..=(D - k) {
            let mut v = [h[k][l][0], h[k][l][1], h[k][l][2]];
            for j in 1..=l {
                sub_scaled(&mut v, BIN[l][j] * w(0, j), &s[k][l - j]);
            }
            for i in 1..=k {
                sub_scaled(&mut v, BIN[k][i] * w(i, 0), &s[k - i][l]);
                for j in 1..=l {
                    sub_scaled(&mut v, BIN[k][i] * BIN[l][j] * w(i, j), &s[k - i][l - j]);
                }
            }
            let w0 = w(0, 0);
            s[k][l] = [v[0] / w0, v[1] / w0, v[2] / w0];
        }
    }
    s
}

/// First-order A4.4: `S = A/w`, `S_u = (A_u - w_u S)/w`, `S_v = (A_v - w_v S)/w`.
#[inline(always)]
pub(super) fn rational_first(
    a: &[f64; 4],
    au: &[f64; 4],
    av: &[f64; 4],
) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let inv = 1.0 / a[3];
    let s = [a[0] * inv, a[1] * inv, a[2] * inv];
    let d = |h: &[f64; 4]| {
        [
            (h[0] - h[3] * s[0]) * inv,
            (h[1] - h[3] * s[1]) * inv,
            (h[2] - h[3] * s[2]) * inv,
        ]
    };
    (s, d(au), d(av))
}

/// Cartesian point of a homogeneous one (multiplying by `1/w`: one division
/// instead of three; the extra rounding is one ulp).
#[inline(always)]
pub(super) fn project(h: [f64; 4]) -> [f64; 3] {
    let inv = 1.0 / h[3];
    [h[0] * inv, h[1] * inv, h[2] * inv]
}

#[inline(always)]
pub(super) fn axpy(acc: &mut [f64; 4], b: f64, x: &[f64; 4]) {
    for c in 0..4 {
        acc[c] += b * x[c];
    }
}

fn sub_scaled(v: &mut [f64; 3], b: f64, x: &[f64; 3]) {
    for c in 0..3 {
        v[c] -= b * x[c];
    }
}

/// Whether tangents with squared lengths `lu2`, `lv2` and a cross product of
/// squared length `ln2` give a normal: neither tangent below its floor, and
/// `|S_u x S_v| > PARALLEL_TANGENTS |S_u| |S_v|`, compared squared (all terms
/// are non-negative; NaN fails, so it gives no normal).
#[inline(always)]
pub(super) fn tangents_give_normal(floors: (f64, f64), lu2: f64, lv2: f64, ln2: f64) -> bool {
    let min = PARALLEL_TANGENTS * PARALLEL_TANGENTS * lu2 * lv2;
    !(lu2 <= floors.0 || lv2 <= floors.1)
        && ln2.partial_cmp(&min) == Some(std::cmp::Ordering::Greater)
}
