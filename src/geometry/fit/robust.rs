//! Robust reweighting of a fit: a lone spike in a mesh (one vertex far off
//! the rest) or a mistyped pick pulls a least-squares surface towards it.
//! Iteratively reweighted least squares with Tukey's biweight on the
//! residuals ignores such points: a point's weight falls smoothly from 1 at
//! the surface to 0 at the cutoff, and beyond it the point is not fitted at
//! all (an outlier, reported). The picks' own weights are kept: the robust
//! weight multiplies them.
//!
//! Residuals are judged left out: each scaled by its leverage (the hat
//! matrix's diagonal, [`left_out`]), since a net with a control point per
//! sample follows a lone spike most of the way to it.
//!
//! The cutoff is twice the largest residual a clean fit may show (the limit
//! W0801 reports beyond), scaled up where the residuals are wider than the
//! given sigma (their robust scale, from the median absolute residual). A
//! point between the two is kept and reported by W0801; beyond, it is no
//! observation of this surface. The reweighting runs only when some point
//! lies beyond the cutoff, so a fit without outliers is the least-squares
//! fit, bit for bit.

/// At least this many sigma before the largest of a fit's residuals is
/// reported (W0801), for a handful of points; see [`expected_largest`].
pub const RESIDUAL_SIGMAS: f64 = 3.0;

/// How many sigma the largest of `n` residuals may reach before W0801: at
/// least [`RESIDUAL_SIGMAS`], growing like the expected largest of `n`
/// normal deviates, `sqrt(2 ln n)`, plus one sigma (3.1 at 10 points, 4 at
/// 100, 5 at 3,000, 5.8 at 100,000). The fit's rms is about sigma by the
/// FITPACK rule, so a fixed 3 sigma would flag every dense TSurf.
pub fn expected_largest(n: usize) -> f64 {
    let expected = (2.0 * (n.max(1) as f64).ln()).sqrt();
    (expected + 1.0).max(RESIDUAL_SIGMAS)
}

/// The robust cutoff over the largest residual a clean fit may show.
pub const CUTOFF_OVER_LIMIT: f64 = 2.0;

/// Most rounds of reweighting (each a whole fit); they stop earlier once
/// the weights settle.
pub const ROUNDS: usize = 8;

/// Most outliers, as a share of the points: more, and the misfit is the
/// surface's, not a few bad points' (see `robust_attempt`).
pub const MOST_OUTLIERS: f64 = 0.02;

/// How many of `n` points may be outliers: [`MOST_OUTLIERS`] of them, and
/// at least one, so that a lone mistyped pick among a few dozen is told too.
pub fn most_outliers(n: usize) -> usize {
    ((MOST_OUTLIERS * n as f64).floor() as usize).max(1)
}

/// Least `1 - h` a leverage `h` counts for (a leverage of 0.9999): the
/// surface through a point it alone decides is no evidence either way.
const LEAST_FREEDOM: f64 = 1e-4;

/// The residual `r` of a point of leverage `h` as it would be with the
/// point left out of the fit, `r / (1 - h)` (exact for penalised least
/// squares), and the factor its spread grows by, `1 / sqrt(1 - h)`. Where
/// the net has a control point per sample, a spike pulls the surface most
/// of the way to itself and its own residual stays small, but its leverage
/// is near 1: left out, it is as far off as it was given.
pub fn left_out(r: f64, h: f64) -> (f64, f64) {
    let free = (1.0 - h).max(LEAST_FREEDOM);
    (r / free, 1.0 / free.sqrt())
}

/// Weights that moved by less than this since the last round have settled.
const SETTLED: f64 = 1e-3;

/// How outliers are told from the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robust {
    /// A mesh's vertices are nodes of a piecewise-linear surface, not
    /// normal picks: at its kinks they lie off any smooth surface by part of
    /// an edge. A residual within this fraction of the mean sample spacing
    /// is no outlier (0 for picks).
    pub spacing_fraction: f64,
}

impl Robust {
    /// Picks: residuals judged by sigma alone.
    pub const PICKS: Robust = Robust {
        spacing_fraction: 0.0,
    };
}

/// The points a fit ignored as outliers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outliers {
    pub count: usize,
    /// The largest residual among them, and the point's index (in the
    /// caller's order).
    pub largest: f64,
    pub at: usize,
    /// The cutoff beyond which a point was ignored (for the point of the
    /// largest residual; model units).
    pub cutoff: f64,
}

/// The largest residual a clean fit of `n` points may show at sigma
/// `sigma`: [`expected_largest`] sigma, or for a mesh the part of its
/// `spacing` its kinks may lie off (whichever is larger).
pub fn limit(rule: &Robust, n: usize, sigma: f64, spacing: f64) -> f64 {
    (expected_largest(n) * sigma).max(rule.spacing_fraction * spacing)
}

/// The robust scale of residuals `r` of points of uncertainty `sigma`, in
/// sigma: `1.4826` times the median of `r / sigma` (the standard deviation
/// of normal residuals, unmoved by a few gross ones), at least 1 (a fit as
/// close as sigma or closer is judged by sigma).
pub fn scale(r: &[f64], sigma: &[f64]) -> f64 {
    let mut t: Vec<f64> = r.iter().zip(sigma).map(|(r, s)| r / s).collect();
    if t.is_empty() {
        return 1.0;
    }
    t.sort_by(f64::total_cmp);
    let mid = t.len() / 2;
    let median = if t.len() % 2 == 1 {
        t[mid]
    } else {
        0.5 * (t[mid - 1] + t[mid])
    };
    (1.4826 * median).max(1.0)
}

/// Tukey's biweight of a residual `r` against cutoff `c`.
pub fn tukey(r: f64, c: f64) -> f64 {
    if r.is_nan() || r >= c {
        return 0.0;
    }
    let x = r / c;
    (1.0 - x * x).powi(2)
}

/// The robust weights of residuals `r` (model units) of points of
/// leverage `h` and uncertainty `sigma`, and their cutoffs. Each point is
/// judged left out ([`left_out`]): its left-out residual against the
/// cutoff, whose sigma part widens with the left-out residual's spread; the
/// robust scale is that of the residuals so standardised.
pub fn weights(
    rule: &Robust,
    r: &[f64],
    h: &[f64],
    sigma: &[f64],
    spacing: f64,
) -> (Vec<f64>, Vec<f64>) {
    let out: Vec<(f64, f64)> = r.iter().zip(h).map(|(&r, &h)| left_out(r, h)).collect();
    let standard: Vec<f64> = out.iter().map(|(d, spread)| d / spread).collect();
    let s = scale(&standard, sigma);
    let n = r.len();
    let cutoffs: Vec<f64> = sigma
        .iter()
        .zip(&out)
        .map(|(&sg, &(_, spread))| CUTOFF_OVER_LIMIT * limit(rule, n, s * sg * spread, spacing))
        .collect();
    let w = out
        .iter()
        .zip(&cutoffs)
        .map(|(&(d, _), &c)| tukey(d, c))
        .collect();
    (w, cutoffs)
}

/// Whether weights moved by less than [`SETTLED`] and kept their zeros.
pub fn settled(old: &[f64], new: &[f64]) -> bool {
    old.iter()
        .zip(new)
        .all(|(a, b)| (a - b).abs() < SETTLED && (*a == 0.0) == (*b == 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tukey_falls_from_one_to_zero_at_the_cutoff() {
        assert_eq!(tukey(0.0, 2.0), 1.0);
        assert!((tukey(1.0, 2.0) - 0.5625).abs() < 1e-15);
        assert_eq!(tukey(2.0, 2.0), 0.0);
        assert_eq!(tukey(f64::NAN, 2.0), 0.0);
    }

    #[test]
    fn scale_ignores_a_gross_residual_and_never_goes_below_sigma() {
        let mut r = vec![0.6745; 99];
        r.push(1e6);
        assert!((scale(&r, &[1.0; 100]) - 1.0).abs() < 1e-3);
        assert_eq!(scale(&[0.1; 10], &[1.0; 10]), 1.0);
        assert!((scale(&[6.745; 11], &[1.0; 11]) - 10.0).abs() < 1e-3);
    }
}
