//! Least-squares B-spline surface fitting to unordered points: what turns
//! scattered picks, fault sticks and triangulated surfaces into a control net.
//!
//! 1. The points are put in a canonical order (by coordinate bits), so the
//!    result does not depend on the order they arrived in.
//! 2. Parameters come from projecting onto the best-fit plane, its axes along
//!    strike (u, horizontal) and up dip (v), so rows of the net run along
//!    strike as in a hand-made net.
//! 3. The control net minimises the weighted squared distances plus a
//!    thin-plate penalty. The penalty weight follows the FITPACK rule: the
//!    largest smoothing whose weighted squared residuals `sum w r^2 / sigma^2`
//!    stay at about the number of points. Noise is then smoothed away, and
//!    where the data have gaps the penalty keeps the system regular and the
//!    surface from oscillating.
//! 4. Each point's parameter moves to its closest point on the fitted surface
//!    (Newton), and the net is fitted again; a few rounds.
//! 5. If some point lies far beyond what the residuals of a clean fit reach
//!    (a spike), the fit is reweighted until such points carry no weight
//!    ([`robust`]); they are reported as outliers.

mod facing;
pub mod outline;
pub mod robust;
pub mod sweep;
mod system;

use nalgebra::{Matrix3, SymmetricEigen};

use super::nurbs::{clamped_uniform_knots, NurbsError, Surface};
use super::vec3::{cross, dot, scale, sub, unit};
use outline::Outline;
pub use robust::{Outliers, Robust};
use system::{rows, weighted_residual, System};

/// Smallest and largest per-point weight (the NURBS paper's range).
pub const WEIGHT_RANGE: (f64, f64) = (0.1, 10.0);

/// Most control points along one direction of a fitted net, and in all:
/// enough for a 55 km fault at a control point per 500 m sample, small
/// enough that the smoothing search stays around a second.
pub const MAX_NET_SIDE: usize = 192;
pub const MAX_NET_POINTS: usize = 8192;

/// Most data points one fit takes (a dense TSurf of a large fault has ~1e5).
pub const MAX_POINTS: usize = 2_000_000;

/// Rounds of parameter correction after the first fit.
const CORRECTIONS: usize = 4;

/// The second-largest spread of the points below this fraction of the
/// largest: they lie on a line and span no surface.
const COLLINEAR: f64 = 1e-6;

/// One observation: a point with its weight (importance, 0.1 to 10) and
/// optionally its own uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub point: [f64; 3],
    pub weight: f64,
    pub sigma: Option<f64>,
}

impl Sample {
    pub fn at(point: [f64; 3]) -> Sample {
        Sample {
            point,
            weight: 1.0,
            sigma: None,
        }
    }
}

/// What to fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Control net size `nu x nv`; `None`: from the data's extent and density.
    pub size: Option<(usize, usize)>,
    /// Degree in u and v (lowered to `size - 1` where the net is small).
    pub degree: (usize, usize),
    /// Pick uncertainty in model units, for points without their own.
    pub sigma: f64,
    /// The fault's "up": v runs up dip, u along strike.
    pub up: [f64; 3],
    /// Where the surface ends.
    pub extent: Extent,
    /// How outliers are told and ignored (`None`: plain least squares,
    /// every point kept).
    pub robust: Option<Robust>,
}

/// Where a fitted surface ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extent {
    /// The whole rectangle around the data's projections onto the fit's
    /// plane (its corners may lie far from any data).
    Full,
    /// The data's convex hull in the plane grown by `margin` model units
    /// (`None`: one mean sample spacing); see [`outline`].
    Hull { margin: Option<f64> },
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            size: None,
            degree: (3, 3),
            sigma: 1.0,
            up: [0.0, 0.0, 1.0],
            extent: Extent::Full,
            robust: Some(Robust::PICKS),
        }
    }
}

/// How far the data lie from the fitted surface (the points kept: not the
/// outliers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residuals {
    pub rms: f64,
    pub largest: f64,
    /// Index (in the caller's order) of the point with the largest residual.
    pub at: usize,
}

/// A fitted surface and what was chosen for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    pub surface: Surface,
    pub size: (usize, usize),
    pub degree: (usize, usize),
    /// The penalty weight used, relative to the data (0: none).
    pub smoothing: f64,
    pub residuals: Residuals,
    /// The surface turns over somewhere (an overhang the plane projection
    /// cannot parameterise): its normal points against the plane's.
    pub folds: bool,
    /// Final parameters of each point, in the caller's order.
    pub params: Vec<[f64; 2]>,
    /// The margin around the data's hull (`None`: [`Extent::Full`]).
    pub margin: Option<f64>,
    /// The data's mean sample spacing (their hull's area over their count,
    /// square-rooted): a mesh's own resolution, what W0801 judges a mesh's
    /// residuals against.
    pub spacing: f64,
    /// The parameterisation the surface was fitted on.
    pub parameters: Parameters,
    /// With [`Extent::Hull`]: `surface` sampled on a `size` grid (row `i`
    /// along strike, `i * nv + j`) over the data's grown outline, for an
    /// interpolated surface that ends there.
    pub trimmed: Option<Vec<[f64; 3]>>,
    /// The points ignored as outliers by the robust reweighting, if any.
    pub outliers: Option<Outliers>,
}

/// Why points cannot be fitted.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    TooFewPoints {
        count: usize,
        needed: usize,
    },
    TooManyPoints {
        count: usize,
    },
    NonFinite {
        index: usize,
    },
    BadWeight {
        index: usize,
        weight: f64,
    },
    BadSigma {
        index: usize,
        sigma: f64,
    },
    /// An `extent hull` margin not > 0 and finite.
    BadMargin {
        margin: f64,
    },
    /// Every point on one line (or all the same point).
    Collinear,
    NetTooLarge {
        size: (usize, usize),
    },
    /// The system stayed singular (cannot happen with a positive penalty
    /// short of rounding trouble; reported, not unwrapped).
    Singular,
    Nurbs(NurbsError),
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::TooFewPoints { count, needed } => {
                write!(f, "{count} points, a surface needs at least {needed}")
            }
            FitError::TooManyPoints { count } => {
                write!(
                    f,
                    "{count} points, more than the {MAX_POINTS} one fit takes"
                )
            }
            FitError::NonFinite { index } => write!(f, "point {index} is not finite"),
            FitError::BadWeight { index, weight } => write!(
                f,
                "point {index} has weight {weight}, outside {} to {}",
                WEIGHT_RANGE.0, WEIGHT_RANGE.1
            ),
            FitError::BadSigma { index, sigma } => {
                write!(f, "point {index} has sigma {sigma}, not > 0")
            }
            FitError::BadMargin { margin } => {
                write!(f, "a hull margin of {margin}, not > 0")
            }
            FitError::Collinear => f.write_str("the points lie on a line"),
            FitError::NetTooLarge { size } => write!(
                f,
                "a {} x {} net is beyond {MAX_NET_SIDE} per side or {MAX_NET_POINTS} in all",
                size.0, size.1
            ),
            FitError::Singular => f.write_str("the fitting system is singular"),
            FitError::Nurbs(e) => write!(f, "{e}"),
        }
    }
}

/// How the points were given their first parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameters {
    /// Projected onto the best-fit plane: along strike and up dip.
    Plane,
    /// Along strike and by elevation: the fallback for a fault that
    /// overhangs its best-fit plane (a listric fault, or one whose dip
    /// changes along strike) but not the vertical, where the plane's
    /// projection folds.
    Depth,
    /// Projected onto the plane that the data's local normals all face
    /// (see [`facing`]): the fallback for a fault that wraps round along
    /// strike, past a right angle from its best-fit plane, where both the
    /// plane's projection and the depth fallback fold.
    Facing,
}

impl Parameters {
    pub fn name(self) -> &'static str {
        match self {
            Parameters::Plane => "plane",
            Parameters::Depth => "depth",
            Parameters::Facing => "facing",
        }
    }
}

/// A plane whose normal is within this cosine of the vertical is too flat
/// for the depth parameterisation (elevation hardly varies over it).
const DEPTH_FLATTEST: f64 = 0.9;

/// The points of one fit, in canonical order, relative to their centroid.
struct Data<'a> {
    rel: &'a [[f64; 3]],
    omega: &'a [f64],
    /// Each point's uncertainty.
    sigma: &'a [f64],
    /// The points' effective count (robust weights summed): the FITPACK
    /// rule's target.
    count: f64,
}

/// How a fit tells outliers: the rule and the data's mean sample spacing.
type Rule<'a> = Option<(&'a Robust, f64)>;

/// A fit on one parameterisation, before it is moved back to world
/// coordinates.
struct Attempt {
    net: Vec<[f64; 3]>,
    smoothing: f64,
    params: Vec<[f64; 2]>,
    residuals: Residuals,
    folds: bool,
    /// The robust weights and cutoffs of the last reweighting, if any ran.
    robust: Option<(Vec<f64>, Vec<f64>)>,
}

/// Fits a B-spline surface to `samples` (see the module docs).
pub fn fit(samples: &[Sample], options: &FitOptions) -> Result<Fitted, FitError> {
    validate(samples, options)?;
    // Canonical order: by coordinate bits, then weight and sigma.
    let mut order: Vec<usize> = (0..samples.len()).collect();
    order.sort_by(|&a, &b| key(&samples[a]).cmp(&key(&samples[b])));
    let sorted: Vec<Sample> = order.iter().map(|&k| samples[k]).collect();
    let centroid = centroid(&sorted);
    let rel: Vec<[f64; 3]> = sorted.iter().map(|s| sub(s.point, centroid)).collect();
    let frame = PlaneFrame::new(&rel, options.up)?;
    let ab = frame.coords(&rel);
    let outline = Outline::of(&ab).ok_or(FitError::Collinear)?;
    let area = outline.area();
    let sample_spacing = spacing(area, rel.len());
    let margin = match options.extent {
        Extent::Full => None,
        Extent::Hull { margin } => Some(margin.unwrap_or(sample_spacing)),
    };
    let extent = rectangle(&ab).1;
    let size = match options.size {
        Some(s) => s,
        None => default_size(extent, area, rel.len(), options.degree),
    };
    if size.0 > MAX_NET_SIDE || size.1 > MAX_NET_SIDE || size.0 * size.1 > MAX_NET_POINTS {
        return Err(FitError::NetTooLarge { size });
    }
    if size.0 < 2 || size.1 < 2 {
        return Err(FitError::NetTooLarge { size });
    }
    let degree = (
        options.degree.0.min(size.0 - 1),
        options.degree.1.min(size.1 - 1),
    );
    let omega: Vec<f64> = sorted
        .iter()
        .map(|s| s.weight / s.sigma.unwrap_or(options.sigma).powi(2))
        .collect();
    let sigmas: Vec<f64> = sorted
        .iter()
        .map(|s| s.sigma.unwrap_or(options.sigma))
        .collect();
    let data = Data {
        rel: &rel,
        omega: &omega,
        sigma: &sigmas,
        count: rel.len() as f64,
    };
    let rule = options.robust.as_ref().map(|r| (r, sample_spacing));
    let attempt = |first: Vec<[f64; 2]>, normal: [f64; 3]| {
        robust_attempt(&data, first, size, degree, normal, rule)
    };
    let mut chosen = attempt(rectangle(&ab).0, frame.normal)?;
    let mut parameters = Parameters::Plane;
    if chosen.folds && frame.normal[2].abs() < DEPTH_FLATTEST {
        let depth: Vec<[f64; 2]> = rel.iter().map(|p| [dot(*p, frame.u), p[2]]).collect();
        let across = unit(cross(frame.u, [0.0, 0.0, 1.0])).ok_or(FitError::Collinear)?;
        let second = attempt(rectangle(&depth).0, across)?;
        if !second.folds {
            chosen = second;
            parameters = Parameters::Depth;
        }
    }
    // The plane's extent along strike and up dip, for `trim`.
    let mut span = extent;
    if chosen.folds {
        if let Some((normal, cosine)) = facing::facing(&rel, frame.normal, sample_spacing) {
            if cosine > facing::LEAST_COSINE {
                let tilted = PlaneFrame::facing(normal, options.up, frame.v)?;
                let ab = tilted.coords(&rel);
                let (first, ext) = rectangle(&ab);
                let third = attempt(first, tilted.normal)?;
                if !third.folds {
                    chosen = third;
                    parameters = Parameters::Facing;
                    span = ext;
                }
            }
        }
    }
    let Attempt {
        net,
        smoothing,
        params,
        residuals,
        folds,
        robust,
    } = chosen;
    let world: Vec<[f64; 3]> = net.iter().map(|p| super::vec3::add(*p, centroid)).collect();
    let surface = Surface::clamped_uniform(
        degree.0,
        degree.1,
        size.0,
        size.1,
        world,
        vec![1.0; net.len()],
    )
    .map_err(FitError::Nurbs)?;
    let trimmed = match margin {
        Some(m) => {
            let height = match parameters {
                Parameters::Plane | Parameters::Facing => span[1],
                Parameters::Depth => {
                    let z = rel.iter().map(|p| p[2]);
                    z.clone().fold(f64::NEG_INFINITY, f64::max) - z.fold(f64::INFINITY, f64::min)
                }
            };
            // The outline is the kept points': an outlier is no data.
            let kept: Vec<[f64; 2]> = match &robust {
                Some((w, _)) => params
                    .iter()
                    .zip(w)
                    .filter(|(_, &w)| w > 0.0)
                    .map(|(p, _)| *p)
                    .collect(),
                None => params.clone(),
            };
            Some(trim(&surface, &kept, [span[0], height], m, size)?)
        }
        None => None,
    };
    let outliers = robust
        .as_ref()
        .and_then(|(w, cutoffs)| outliers(&surface, &rel, &params, w, cutoffs, centroid))
        .map(|o| Outliers {
            at: order[o.at],
            ..o
        });
    let mut caller_params = vec![[0.0; 2]; params.len()];
    for (k, &orig) in order.iter().enumerate() {
        caller_params[orig] = params[k];
    }
    Ok(Fitted {
        surface,
        size,
        degree,
        smoothing,
        residuals: Residuals {
            at: order[residuals.at],
            ..residuals
        },
        folds,
        params: caller_params,
        margin,
        spacing: sample_spacing,
        parameters,
        trimmed,
        outliers,
    })
}

/// [`attempt`], then, with a robust `rule`, reweighted while some point
/// lies beyond its cutoff (see [`robust`]). Outliers are few: where more
/// than [`robust::MOST_OUTLIERS`] of the points lie beyond, the misfit is
/// the surface's (a parameterisation that folds, a net too coarse), not the
/// data's, and the fit is kept. A reweighted fit that folds where the
/// first did not is no improvement either.
fn robust_attempt(
    data: &Data,
    first: Vec<[f64; 2]>,
    size: (usize, usize),
    degree: (usize, usize),
    normal: [f64; 3],
    rule: Rule,
) -> Result<Attempt, FitError> {
    let mut current = attempt(data, first, size, degree, normal)?;
    let Some((rule, spacing)) = rule else {
        return Ok(current);
    };
    let folded = current.folds;
    let mut omega = data.omega.to_vec();
    for _ in 0..robust::ROUNDS {
        let surface = relative_surface(size, degree, &current.net)?;
        let r = distances(&surface, data.rel, &current.params);
        let h = leverages(data.rel, &omega, &current, size, degree)?;
        let (w, cutoffs) = robust::weights(rule, &r, &h, data.sigma, spacing);
        let beyond = w.iter().filter(|&&x| x == 0.0).count();
        if beyond > robust::most_outliers(w.len()) {
            break;
        }
        match &current.robust {
            None if beyond == 0 => return Ok(current),
            Some((old, _)) if robust::settled(old, &w) => break,
            _ => {}
        }
        let count: f64 = w.iter().sum();
        if count < 3.0 {
            break;
        }
        omega = data.omega.iter().zip(&w).map(|(o, w)| o * w).collect();
        let reweighted = Data {
            omega: &omega,
            count,
            ..*data
        };
        let params = current.params.clone();
        let mut next = attempt(&reweighted, params, size, degree, normal)?;
        if next.folds && !folded {
            break;
        }
        let surface = relative_surface(size, degree, &next.net)?;
        let (residuals, _) = assess(&surface, data.rel, &next.params, normal, Some(&w));
        next.residuals = residuals;
        next.robust = Some((w, cutoffs));
        current = next;
    }
    Ok(current)
}

/// Each point's leverage in the fit `at` (weights `omega`): its system
/// rebuilt at the final parameters and smoothing (see
/// [`System::leverages`]).
fn leverages(
    rel: &[[f64; 3]],
    omega: &[f64],
    at: &Attempt,
    size: (usize, usize),
    degree: (usize, usize),
) -> Result<Vec<f64>, FitError> {
    let knots = [
        clamped_uniform_knots(size.0, degree.0),
        clamped_uniform_knots(size.1, degree.1),
    ];
    let basis = rows(&at.params, degree, [&knots[0], &knots[1]]);
    let sys = System::new(size, degree, [&knots[0], &knots[1]], &basis, rel, omega);
    sys.leverages(at.smoothing * sys.penalty_scale(), degree, &basis, omega)
        .ok_or(FitError::Singular)
}

/// Each point's distance from `surface` at its parameter.
fn distances(surface: &Surface, rel: &[[f64; 3]], params: &[[f64; 2]]) -> Vec<f64> {
    rel.iter()
        .zip(params)
        .map(|(p, uv)| super::vec3::dist(surface.point(uv[0], uv[1]), *p))
        .collect()
}

/// The points of robust weight 0 (indices in the sorted order), with the
/// largest residual among them; `None` if there are none. `surface` is in
/// world coordinates, `rel` relative to `centroid`.
fn outliers(
    surface: &Surface,
    rel: &[[f64; 3]],
    params: &[[f64; 2]],
    weights: &[f64],
    cutoffs: &[f64],
    centroid: [f64; 3],
) -> Option<Outliers> {
    let mut found: Option<Outliers> = None;
    for (k, ((p, uv), &w)) in rel.iter().zip(params).zip(weights).enumerate() {
        if w > 0.0 {
            continue;
        }
        let world = super::vec3::add(*p, centroid);
        let d = super::vec3::dist(surface.point(uv[0], uv[1]), world);
        let o = found.get_or_insert(Outliers {
            count: 0,
            largest: d,
            at: k,
            cutoff: cutoffs[k],
        });
        o.count += 1;
        if d > o.largest {
            (o.largest, o.at, o.cutoff) = (d, k, cutoffs[k]);
        }
    }
    found
}

/// The samples of `surface` (fitted over the whole rectangle) on a `size`
/// grid over the data's outline: the convex hull of the points' final
/// parameters (scaled to model units by `scale`), grown up and down dip by
/// `margin` within the rectangle, from the first point along strike to the
/// last (see [`outline`]).
fn trim(
    surface: &Surface,
    params: &[[f64; 2]],
    scale: [f64; 2],
    margin: f64,
    size: (usize, usize),
) -> Result<Vec<[f64; 3]>, FitError> {
    let scaled: Vec<[f64; 2]> = params
        .iter()
        .map(|p| [p[0] * scale[0], p[1] * scale[1]])
        .collect();
    let outline = Outline::of(&scaled).ok_or(FitError::Collinear)?;
    let mut out = Vec::with_capacity(size.0 * size.1);
    for i in 0..size.0 {
        for j in 0..size.1 {
            let s = i as f64 / (size.0 - 1) as f64;
            let t = j as f64 / (size.1 - 1) as f64;
            let [a, b] = outline.at(s, t, margin, scale[1]);
            let (u, v) = (
                (a / scale[0]).clamp(0.0, 1.0),
                (b / scale[1]).clamp(0.0, 1.0),
            );
            out.push(surface.point(u, v));
        }
    }
    Ok(out)
}

/// The fit from first parameters `params`: the net, then rounds of
/// parameter correction; folds judged against `normal`.
fn attempt(
    data: &Data,
    mut params: Vec<[f64; 2]>,
    size: (usize, usize),
    degree: (usize, usize),
    normal: [f64; 3],
) -> Result<Attempt, FitError> {
    let (rel, omega) = (data.rel, data.omega);
    let knots = [
        clamped_uniform_knots(size.0, degree.0),
        clamped_uniform_knots(size.1, degree.1),
    ];
    let mut net = Vec::new();
    let mut smoothing: f64 = 0.0;
    for round in 0..=CORRECTIONS {
        let basis = rows(&params, degree, [&knots[0], &knots[1]]);
        let sys = System::new(size, degree, [&knots[0], &knots[1]], &basis, rel, omega);
        // FITPACK's rule: s = n, the expected chi-square of n residuals of
        // the given sigma (its spread is +- sqrt(2 n)).
        let target = data.count;
        let residual =
            |ctrl: &[[f64; 3]]| weighted_residual(size.1, degree, ctrl, &basis, rel, omega);
        // The smoothing is searched on the first parameters and again on
        // the final ones, near the first; the rounds between keep it (it
        // barely moves while the parameters settle).
        if round == 0 || round == CORRECTIONS {
            let around = (round > 0 && smoothing > 0.0).then(|| smoothing.log10());
            let (mu, ctrl) = choose_smoothing(&sys, target, residual, around)?;
            smoothing = mu;
            net = ctrl;
        } else {
            net = sys
                .solve(smoothing * sys.penalty_scale())
                .ok_or(FitError::Singular)?;
        }
        if round < CORRECTIONS {
            let surface = relative_surface(size, degree, &net)?;
            correct(&surface, rel, &mut params);
        }
    }
    let surface = relative_surface(size, degree, &net)?;
    let (residuals, folds) = assess(&surface, rel, &params, normal, None);
    Ok(Attempt {
        net,
        smoothing,
        params,
        residuals,
        folds,
        robust: None,
    })
}

fn validate(samples: &[Sample], options: &FitOptions) -> Result<(), FitError> {
    if samples.len() > MAX_POINTS {
        return Err(FitError::TooManyPoints {
            count: samples.len(),
        });
    }
    if samples.len() < 3 {
        return Err(FitError::TooFewPoints {
            count: samples.len(),
            needed: 3,
        });
    }
    for (index, s) in samples.iter().enumerate() {
        if !s.point.iter().all(|c| c.is_finite()) {
            return Err(FitError::NonFinite { index });
        }
        if !(WEIGHT_RANGE.0..=WEIGHT_RANGE.1).contains(&s.weight) {
            return Err(FitError::BadWeight {
                index,
                weight: s.weight,
            });
        }
        let sigma = s.sigma.unwrap_or(options.sigma);
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(FitError::BadSigma { index, sigma });
        }
    }
    if let Extent::Hull {
        margin: Some(margin),
    } = options.extent
    {
        if !(margin > 0.0 && margin.is_finite()) {
            return Err(FitError::BadMargin { margin });
        }
    }
    Ok(())
}

fn key(s: &Sample) -> [u64; 5] {
    let bits = |v: f64| {
        // Order-preserving map of f64 bits to u64 (total order).
        let b = v.to_bits();
        if b >> 63 == 1 {
            !b
        } else {
            b | (1 << 63)
        }
    };
    [
        bits(s.point[0]),
        bits(s.point[1]),
        bits(s.point[2]),
        bits(s.weight),
        bits(s.sigma.unwrap_or(0.0)),
    ]
}

fn centroid(samples: &[Sample]) -> [f64; 3] {
    let n = samples.len() as f64;
    let mut c = [0.0; 3];
    for s in samples {
        for (ck, pk) in c.iter_mut().zip(s.point) {
            *ck += pk;
        }
    }
    scale(c, 1.0 / n)
}

/// The best-fit plane through the centroid: `u` along strike (horizontal),
/// `v` up dip, `normal` = u x v.
pub(crate) struct PlaneFrame {
    pub u: [f64; 3],
    pub v: [f64; 3],
    pub normal: [f64; 3],
}

impl PlaneFrame {
    pub(crate) fn new(rel: &[[f64; 3]], up: [f64; 3]) -> Result<PlaneFrame, FitError> {
        let mut cov: Matrix3<f64> = Matrix3::zeros();
        for p in rel {
            for r in 0..3 {
                for c in 0..3 {
                    cov[(r, c)] += p[r] * p[c];
                }
            }
        }
        let eig: SymmetricEigen<f64, nalgebra::U3> = SymmetricEigen::new(cov);
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let (small, mid, large) = (idx[0], idx[1], idx[2]);
        let spread = |k: usize| eig.eigenvalues[k].max(0.0).sqrt();
        if spread(mid).is_nan() || spread(mid) <= COLLINEAR * spread(large) {
            return Err(FitError::Collinear);
        }
        let col = |k: usize| {
            let c = eig.eigenvectors.column(k);
            [c[0], c[1], c[2]]
        };
        let normal = unit(col(small)).ok_or(FitError::Collinear)?;
        let largest = canonical_sign(unit(col(large)).ok_or(FitError::Collinear)?);
        PlaneFrame::facing(normal, up, largest)
    }

    /// The frame of the plane with `normal`: `v` is `up` projected into it,
    /// or `largest` (the data's direction of largest spread) where the plane
    /// is (near) normal to `up`.
    fn facing(normal: [f64; 3], up: [f64; 3], largest: [f64; 3]) -> Result<PlaneFrame, FitError> {
        let up = unit(up).unwrap_or([0.0, 0.0, 1.0]);
        // Up dip: "up" projected into the plane; for a (near) horizontal
        // plane, the direction of largest spread.
        let in_plane = sub(up, scale(normal, dot(up, normal)));
        let v = match unit(in_plane).filter(|_| dot(up, normal).abs() < 0.999_999) {
            Some(v) => v,
            None => largest,
        };
        let u = unit(cross(v, normal)).ok_or(FitError::Collinear)?;
        let normal = cross(u, v);
        Ok(PlaneFrame { u, v, normal })
    }

    /// Each point's coordinates in the plane: along strike, up dip.
    fn coords(&self, rel: &[[f64; 3]]) -> Vec<[f64; 2]> {
        rel.iter()
            .map(|p| [dot(*p, self.u), dot(*p, self.v)])
            .collect()
    }
}

/// Parameters in [0, 1]^2 over the rectangle around points in the plane,
/// and the rectangle's extent along u and v ([`Extent::Full`]).
fn rectangle(ab: &[[f64; 2]]) -> (Vec<[f64; 2]>, [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in ab {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let ext = [hi[0] - lo[0], hi[1] - lo[1]];
    let params = ab
        .iter()
        .map(|p| [(p[0] - lo[0]) / ext[0], (p[1] - lo[1]) / ext[1]])
        .collect();
    (params, ext)
}

/// The mean spacing of `count` points spread over `area`.
pub fn spacing(area: f64, count: usize) -> f64 {
    (area / count.max(1) as f64).sqrt().max(f64::MIN_POSITIVE)
}

/// A direction with its largest component positive: eigenvectors come with
/// an arbitrary sign.
fn canonical_sign(d: [f64; 3]) -> [f64; 3] {
    let mut k = 0;
    for i in 1..3 {
        if d[i].abs() > d[k].abs() {
            k = i;
        }
    }
    if d[k] < 0.0 {
        scale(d, -1.0)
    } else {
        d
    }
}

/// The net size that follows the data's extent and density: a control
/// point per mean point spacing along each direction (the spacing from the
/// area of the data's convex hull in the fit's plane, so a ragged outline
/// does not count its empty corners), within the degree's minimum and
/// [`MAX_NET_SIDE`] / [`MAX_NET_POINTS`]. A 500 m mesh then gets a control
/// point per 500 m, which a cubic surface needs to follow the mesh's bends
/// (at one per two spacings the Ventura meshes came out 100 to 470 m off).
pub fn default_size(
    extent: [f64; 2],
    area: f64,
    count: usize,
    degree: (usize, usize),
) -> (usize, usize) {
    let area = if area > 0.0 {
        area
    } else {
        extent[0] * extent[1]
    };
    let spacing = spacing(area, count);
    let spans = |e: f64| {
        let s = (e / spacing).round();
        if s.is_finite() && s >= 1.0 {
            s.min(MAX_NET_SIDE as f64)
        } else {
            1.0
        }
    };
    let (mut su, mut sv) = (spans(extent[0]), spans(extent[1]));
    // Over the budget: both sides shrink alike, so the net keeps its shape.
    let total = (su + degree.0 as f64) * (sv + degree.1 as f64);
    if total > MAX_NET_POINTS as f64 {
        let f = (MAX_NET_POINTS as f64 / total).sqrt();
        su = (su * f).floor().max(1.0);
        sv = (sv * f).floor().max(1.0);
    }
    let side = |s: f64, p: usize| (s as usize + p).clamp(p + 1, MAX_NET_SIDE);
    let (mut nu, mut nv) = (side(su, degree.0), side(sv, degree.1));
    while nu * nv > MAX_NET_POINTS {
        if nu >= nv {
            nu -= 1;
        } else {
            nv -= 1;
        }
    }
    (nu, nv)
}

/// Bounds of the smoothing search, `log10 mu`.
const LOG_MU: (f64, f64) = (-8.0, 6.0);

/// One trial of the smoothing search: `log10 mu`, `mu`, the net, and its
/// weighted squared residuals.
type Trial = (f64, f64, Vec<[f64; 3]>, f64);

/// The smoothing weight by the FITPACK rule and the net it gives: a root
/// search on `log mu` for weighted squared residuals equal to `target` (they
/// grow with `mu`). With `around` (the `log10 mu` of an earlier search on
/// nearby parameters), the search starts within a decade of it, and widens
/// to the whole range only if the root is not there.
fn choose_smoothing(
    sys: &System,
    target: f64,
    residual: impl Fn(&[[f64; 3]]) -> f64,
    around: Option<f64>,
) -> Result<(f64, Vec<[f64; 3]>), FitError> {
    let scale = sys.penalty_scale();
    let eval = |log_mu: f64| -> Result<Trial, FitError> {
        let mu = 10f64.powf(log_mu);
        let c = sys.solve(mu * scale).ok_or(FitError::Singular)?;
        let f = residual(&c);
        Ok((log_mu, mu, c, f))
    };
    if let Some(c) = around {
        let (a, b) = ((c - 1.0).max(LOG_MU.0), (c + 1.0).min(LOG_MU.1));
        if let (Ok(ea), Ok(eb)) = (eval(a), eval(b)) {
            if ea.3 <= target && eb.3 > target {
                return search(&eval, target, ea, eb);
            }
        }
    }
    // Where data are sparse the weakest penalty may leave the system
    // singular to working precision: start from the first that solves.
    let (mut lo, hi) = LOG_MU;
    let first = loop {
        match eval(lo) {
            Ok(e) => break e,
            Err(_) if lo < hi => lo += 2.0,
            Err(e) => return Err(e),
        }
    };
    if first.3 >= target {
        return Ok((first.1, first.2));
    }
    let last = eval(hi)?;
    if last.3 <= target {
        return Ok((last.1, last.2));
    }
    search(&eval, target, first, last)
}

/// Regula falsi on `ln f` against `log mu` between a trial below the target
/// and one above (the curve is nearly straight, so a handful of solves where
/// bisection took a dozen), Illinois-style: the end that stays twice in a
/// row has its value halved, so both ends move.
fn search(
    eval: &impl Fn(f64) -> Result<Trial, FitError>,
    target: f64,
    below: Trial,
    above: Trial,
) -> Result<(f64, Vec<[f64; 3]>), FitError> {
    let g = |f: f64| (f.max(f64::MIN_POSITIVE) / target).ln();
    let (mut a, mut b) = (below.0, above.0);
    let (mut ga, mut gb) = (g(below.3), g(above.3));
    let mut kept = 0i8;
    let mut best = below;
    for _ in 0..40 {
        let width = b - a;
        let m = (a - ga * width / (gb - ga)).clamp(a + 0.02 * width, b - 0.02 * width);
        let e = eval(m)?;
        let f = e.3;
        // Within half the chi-square spread sqrt(2 n), on either side:
        // FITPACK accepts anything within the whole spread.
        if (f - target).abs() <= 0.5 * (2.0 * target).sqrt() {
            return Ok((e.1, e.2));
        }
        if f <= target {
            a = m;
            ga = g(f);
            if kept < 0 {
                gb *= 0.5;
            }
            kept = -1;
            best = e;
        } else {
            b = m;
            gb = g(f);
            if kept > 0 {
                ga *= 0.5;
            }
            kept = 1;
        }
        if b - a < 1e-3 {
            break;
        }
    }
    Ok((best.1, best.2))
}

fn relative_surface(
    size: (usize, usize),
    degree: (usize, usize),
    net: &[[f64; 3]],
) -> Result<Surface, FitError> {
    Surface::clamped_uniform(
        degree.0,
        degree.1,
        size.0,
        size.1,
        net.to_vec(),
        vec![1.0; net.len()],
    )
    .map_err(FitError::Nurbs)
}

/// Moves each parameter to the closest point of the surface (Gauss-Newton on
/// the squared distance, clamped to the domain).
fn correct(surface: &Surface, rel: &[[f64; 3]], params: &mut [[f64; 2]]) {
    for (p, uv) in rel.iter().zip(params.iter_mut()) {
        *uv = closest(surface, *p, *uv);
    }
}

/// The parameter of the point of `surface` closest to `p`, from `start`.
pub fn closest(surface: &Surface, p: [f64; 3], start: [f64; 2]) -> [f64; 2] {
    let [mut u, mut v] = start;
    for _ in 0..8 {
        let (s, su, sv) = surface.first_derivatives(u, v);
        let r = sub(s, p);
        let (a, b, c) = (dot(su, su), dot(su, sv), dot(sv, sv));
        let (g0, g1) = (dot(su, r), dot(sv, r));
        let det = a * c - b * b;
        if det.is_nan() || det <= 0.0 {
            break;
        }
        let du = (c * g0 - b * g1) / det;
        let dv = (a * g1 - b * g0) / det;
        let (nu, nv) = ((u - du).clamp(0.0, 1.0), (v - dv).clamp(0.0, 1.0));
        let moved = (nu - u).abs() + (nv - v).abs();
        (u, v) = (nu, nv);
        if moved < 1e-12 {
            break;
        }
    }
    [u, v]
}

/// Residuals at the final parameters (in the sorted order) of the points of
/// robust weight above 0 (all, without `weights`), and whether the surface
/// turns over against the plane's normal.
fn assess(
    surface: &Surface,
    rel: &[[f64; 3]],
    params: &[[f64; 2]],
    normal: [f64; 3],
    weights: Option<&[f64]>,
) -> (Residuals, bool) {
    let mut sum = 0.0;
    let mut kept = 0usize;
    let mut worst = (0.0, 0usize);
    for (k, (p, uv)) in rel.iter().zip(params).enumerate() {
        if weights.is_some_and(|w| w[k] <= 0.0) {
            continue;
        }
        kept += 1;
        let d = super::vec3::dist(surface.point(uv[0], uv[1]), *p);
        sum += d * d;
        if d > worst.0 {
            worst = (d, k);
        }
    }
    let n = 24;
    let folds = (0..=n).any(|i| {
        (0..=n).any(|j| {
            dot(
                surface.normal(i as f64 / n as f64, j as f64 / n as f64),
                normal,
            ) <= 0.0
        })
    });
    let residuals = Residuals {
        rms: (sum / kept.max(1) as f64).sqrt(),
        largest: worst.0,
        at: worst.1,
    };
    (residuals, folds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_size_follows_density_and_stays_bounded() {
        // 100 x 50 units, 5,000 points: spacing 1, a control point per 1.
        assert_eq!(default_size([100.0, 50.0], 5000.0, 5000, (3, 3)), (103, 53));
        // Half the rectangle covered (a triangle): the spacing is that of
        // the data, not of the rectangle.
        assert_eq!(default_size([100.0, 50.0], 2500.0, 2500, (3, 3)), (103, 53));
        let (nu, nv) = default_size([1e6, 1e6], 1e12, 1_000_000, (3, 3));
        assert!(nu <= MAX_NET_SIDE && nv <= MAX_NET_SIDE && nu * nv <= MAX_NET_POINTS);
        assert!(nu.abs_diff(nv) <= 1, "{nu} x {nv}: a square stays square");
        assert_eq!(default_size([10.0, 10.0], 100.0, 4, (3, 3)), (5, 5));
        assert_eq!(default_size([10.0, 10.0], 0.0, 1, (3, 3)), (4, 4));
    }
}
