//! Global surface interpolation through a grid of points (The NURBS Book,
//! A9.4): the DSL's `through { }` block.

use nalgebra::DMatrix;

use super::basis::{basis_funs, find_span};
use super::error::{Direction, NurbsError};
use super::{Surface, MAX_DEGREE, MAX_ORDER};

/// Consecutive averaged parameters closer than this (on the normalised domain
/// [0, 1]) mean data points that coincide along every line to 1e-12 of its
/// length: the collocation matrix would be singular or nearly so (condition
/// ~1/gap), so it is reported as [`NurbsError::CoincidentPoints`] instead.
pub const MIN_PARAMETER_GAP: f64 = 1e-12;

/// The result of [`interpolate`]: the surface and what was chosen for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Interpolated {
    /// Passes through every data point (until weights are changed).
    pub surface: Surface,
    /// Degree used in u: the requested one, lowered to `rows - 1` if needed.
    pub degree_u: usize,
    /// Degree used in v: the requested one, lowered to `cols - 1` if needed.
    pub degree_v: usize,
    /// Parameter of each data row (averaged chord length, eq. 9.5/9.6).
    pub params_u: Vec<f64>,
    /// Parameter of each data column.
    pub params_v: Vec<f64>,
}

impl Interpolated {
    /// Sets the weight of every control point from `weights` (row-major like
    /// the data, `rows * cols` values; the DSL's `w` on a through point, 1 by
    /// default). The control points keep their positions, so a weight above 1
    /// pulls the surface toward its control point and it no longer passes
    /// exactly through the data there.
    pub fn apply_weights(&mut self, weights: &[f64]) -> Result<(), NurbsError> {
        let (nu, nv) = (self.surface.nu(), self.surface.nv());
        if weights.len() != nu * nv {
            return Err(NurbsError::CountMismatch {
                what: "weights",
                expected: nu * nv,
                found: weights.len(),
            });
        }
        let mut surface = self.surface.clone();
        for (index, &w) in weights.iter().enumerate() {
            surface.set_weight(index / nv, index % nv, w)?;
        }
        self.surface = surface;
        Ok(())
    }
}

/// Interpolates a `rows x cols` grid of points (row-major `k * cols + l`; rows
/// run along u, points in a row along v) by a non-rational surface of degree
/// `degree_u x degree_v` (each lowered to the number of points minus one where
/// the grid is too small), A9.4: parameters by averaged chord length,
/// knots by averaging (eq. 9.8), then curve interpolation in u for every
/// column and in v for every row of the result, each direction with one LU
/// factorisation reused for all right-hand sides.
pub fn interpolate(
    points: &[[f64; 3]],
    rows: usize,
    cols: usize,
    degree_u: usize,
    degree_v: usize,
) -> Result<Interpolated, NurbsError> {
    check_input(points, rows, cols, degree_u, degree_v)?;
    let (p, q) = (degree_u.min(rows - 1), degree_v.min(cols - 1));
    let params_u = chord_params(Direction::U, rows, cols, |k, l| points[k * cols + l])?;
    let params_v = chord_params(Direction::V, cols, rows, |k, l| points[l * cols + k])?;
    let knots_u = averaged_knots(&params_u, p);
    let knots_v = averaged_knots(&params_v, q);
    // In u: one system of size `rows`, a right-hand side per column and coordinate.
    let rhs_u = DMatrix::from_fn(rows, 3 * cols, |k, c| points[k * cols + c / 3][c % 3]);
    let r = solve(Direction::U, &params_u, &knots_u, p, rhs_u)?;
    // In v: one system of size `cols`, a right-hand side per row of `r`.
    let rhs_v = DMatrix::from_fn(cols, 3 * rows, |l, c| r[(c / 3, 3 * l + c % 3)]);
    let ctrl = solve(Direction::V, &params_v, &knots_v, q, rhs_v)?;
    let net: Vec<[f64; 3]> = (0..rows * cols)
        .map(|idx| {
            let (i, j) = (idx / cols, idx % cols);
            [ctrl[(j, 3 * i)], ctrl[(j, 3 * i + 1)], ctrl[(j, 3 * i + 2)]]
        })
        .collect();
    let weights = vec![1.0; rows * cols];
    let surface = Surface::new(p, q, knots_u, knots_v, rows, cols, net, weights)?;
    Ok(Interpolated {
        surface,
        degree_u: p,
        degree_v: q,
        params_u,
        params_v,
    })
}

fn check_input(
    points: &[[f64; 3]],
    rows: usize,
    cols: usize,
    degree_u: usize,
    degree_v: usize,
) -> Result<(), NurbsError> {
    for (direction, degree) in [(Direction::U, degree_u), (Direction::V, degree_v)] {
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(NurbsError::DegreeOutOfRange { direction, degree });
        }
    }
    for (direction, count) in [(Direction::U, rows), (Direction::V, cols)] {
        if count < 2 {
            return Err(NurbsError::TooFewPoints { direction, count });
        }
    }
    let expected = rows.saturating_mul(cols);
    if points.len() != expected {
        return Err(NurbsError::CountMismatch {
            what: "data points",
            expected,
            found: points.len(),
        });
    }
    match points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(index) => Err(NurbsError::NonFiniteCoordinate { index }),
        None => Ok(()),
    }
}

/// Averaged chord-length parameters along a direction with `n` points on
/// each of `lines` lines (eq. 9.5 per line, averaged over lines as in A9.3).
/// A line of zero total length carries no spacing information and is left out
/// of the average; if every line has zero length, or two consecutive
/// parameters coincide, the points coincide: [`NurbsError::CoincidentPoints`].
fn chord_params(
    direction: Direction,
    n: usize,
    lines: usize,
    get: impl Fn(usize, usize) -> [f64; 3],
) -> Result<Vec<f64>, NurbsError> {
    let mut params = vec![0.0; n];
    let mut used = 0usize;
    let mut chords = vec![0.0; n];
    for line in 0..lines {
        for (k, chord) in chords.iter_mut().enumerate().skip(1) {
            *chord = distance(&get(k, line), &get(k - 1, line));
        }
        let total: f64 = chords[1..].iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            continue;
        }
        used += 1;
        let mut cum = 0.0;
        for k in 1..n - 1 {
            cum += chords[k];
            params[k] += cum / total;
        }
    }
    if used == 0 {
        return Err(NurbsError::CoincidentPoints {
            direction,
            index: 0,
        });
    }
    for t in &mut params[1..n - 1] {
        *t /= used as f64;
    }
    params[n - 1] = 1.0;
    match (1..n).find(|&k| params[k] - params[k - 1] <= MIN_PARAMETER_GAP) {
        Some(index) => Err(NurbsError::CoincidentPoints { direction, index }),
        None => Ok(params),
    }
}

/// Knots by averaging (eq. 9.8): `degree + 1` zeros, then the means of
/// `degree` consecutive interior parameters, then `degree + 1` ones.
fn averaged_knots(params: &[f64], degree: usize) -> Vec<f64> {
    let n = params.len();
    let mut knots = vec![0.0; degree + 1];
    for j in 1..n - degree {
        let s: f64 = params[j..j + degree].iter().sum();
        knots.push(s / degree as f64);
    }
    knots.resize(n + degree + 1, 1.0);
    knots
}

/// Solves `N X = rhs` with `N[k][i] = N_{i,p}(params[k])` (one LU, all
/// right-hand sides at once).
fn solve(
    direction: Direction,
    params: &[f64],
    knots: &[f64],
    degree: usize,
    rhs: DMatrix<f64>,
) -> Result<DMatrix<f64>, NurbsError> {
    let n = params.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut basis = [0.0; MAX_ORDER];
    for (k, &t) in params.iter().enumerate() {
        let span = find_span(knots, degree, t);
        basis_funs(span, t, degree, knots, &mut basis);
        for (r, &b) in basis.iter().take(degree + 1).enumerate() {
            a[(k, span - degree + r)] = b;
        }
    }
    let x = a
        .lu()
        .solve(&rhs)
        .ok_or(NurbsError::SingularSystem { direction })?;
    if x.iter().all(|c| c.is_finite()) {
        Ok(x)
    } else {
        Err(NurbsError::SingularSystem { direction })
    }
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}
