//! Lowering a fault given by interpretation data (`points`, `sticks`,
//! `tsurf`): read the data (already loaded into [`Sources`]), fit a control
//! net to it, and lower to an ordinary [`Net::Control`], so that everything
//! after the front end sees a control net. The fit's residuals and the input
//! files' SHA-256 go into [`Inputs`], which [`crate::Checked`] carries for
//! the manifest.

use super::lower::Cx;
use super::{Grid, Net};
use crate::diag::{codes, Diagnostic, Span};
use crate::geometry::fit::{self, Extent, FitError, FitOptions, Sample, MAX_NET_SIDE};
use crate::input::{self, DataError, PointSet};
use crate::syntax::ast::{self, DataBody, DataFormat};

/// Pick uncertainty when a fault gives no `sigma`: one model unit (a metre
/// in most models), finer than any seismic pick.
pub const DEFAULT_SIGMA: f64 = 1.0;

pub use crate::geometry::fit::robust::RESIDUAL_SIGMAS;

/// How many sigma the largest of `n` residuals may reach before W0801
/// ([`fit::robust::expected_largest`]: 3.1 at 10 points, 4 at 100, 5 at
/// 3,000, 5.8 at 100,000). Twice as far, a point is an outlier that the
/// fit ignores (W0803).
pub fn residual_sigmas(n: usize) -> f64 {
    fit::robust::expected_largest(n)
}

/// A mesh vertex (TSurf) is reported (W0801) beyond this fraction of the
/// mesh's own sample spacing from the fit (and beyond [`residual_sigmas`]).
/// A mesh's vertices are not independent picks with a normal error: they are
/// the nodes of a piecewise-linear surface, and at its kinks (a bend sharper
/// than its edges can draw, a ragged edge) they depart from any smooth
/// surface by a part of an edge length. The SCEC CFM meshes at 500 m lie up
/// to 112 m off (a fifth of their spacing) at every net density and sigma
/// tried; a vertex a third of an edge off is no bend the mesh can draw.
pub const MESH_SPACING_FRACTION: f64 = 1.0 / 3.0;

/// A mesh fit whose rms exceeds this many sigma is reported (W0801): the
/// smoothing rule keeps the rms at sigma wherever the net can follow the
/// data (within `sqrt(2 / n)` of it), so a larger rms is a net too coarse
/// for the mesh (or a sigma too small for it).
pub const MESH_RMS_SIGMAS: f64 = 1.5;

/// Why a fit is reported (W0801).
#[derive(Clone, Debug, PartialEq)]
pub enum Misfit {
    /// The largest residual is beyond `limit`, by the `rule` named.
    Largest { limit: f64, rule: String },
    /// A mesh's rms is beyond `limit` ([`MESH_RMS_SIGMAS`] sigma).
    Rms { limit: f64 },
}

/// What W0801 says of a fit of `n` points at `sigma`, if anything. Picks
/// (points, sticks): the largest residual beyond the expected largest of
/// `n` normal residuals ([`residual_sigmas`]). A mesh (`mesh`, a TSurf of
/// mean sample `spacing`): the rms beyond [`MESH_RMS_SIGMAS`] sigma, or the
/// largest residual beyond both [`residual_sigmas`] and
/// [`MESH_SPACING_FRACTION`] of the spacing.
pub fn misfit(
    mesh: bool,
    residuals: &fit::Residuals,
    n: usize,
    sigma: f64,
    spacing: f64,
) -> Option<Misfit> {
    let sigmas = residual_sigmas(n);
    if mesh && residuals.rms > MESH_RMS_SIGMAS * sigma {
        return Some(Misfit::Rms {
            limit: MESH_RMS_SIGMAS * sigma,
        });
    }
    let by_sigma = sigmas * sigma;
    let (limit, rule) = if mesh && MESH_SPACING_FRACTION * spacing > by_sigma {
        (
            MESH_SPACING_FRACTION * spacing,
            format!("a third of the mesh's spacing {spacing:.1}"),
        )
    } else {
        (by_sigma, format!("{sigmas:.1} sigma"))
    };
    (residuals.largest > limit).then_some(Misfit::Largest { limit, rule })
}

/// What the model's data gave: every input file read, and every fit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Sorted by path, each once.
    pub files: Vec<InputHash>,
    /// Sorted by fault name.
    pub fits: Vec<FitReport>,
}

/// An input file and the SHA-256 of its bytes (lower-case hex).
#[derive(Clone, Debug, PartialEq)]
pub struct InputHash {
    pub path: String,
    pub sha256: String,
}

/// How one fault's surface was fitted to its data.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    pub fault: String,
    /// The data statement's keyword (`points`, `tsurf`, `trace`, ...).
    pub source: &'static str,
    /// The data file as written, or `None` for inline points.
    pub file: Option<String>,
    /// The object's name in the file (TSurf HEADER name, or `select`).
    pub object: Option<String>,
    pub points: usize,
    /// The control net chosen (`fit`, or from the data's density).
    pub net: (usize, usize),
    pub degree: (usize, usize),
    /// The pick uncertainty fitted to (`None` for strokes, interpolated).
    pub sigma: Option<f64>,
    /// `extent hull`'s margin around the data's outline, as used (the
    /// default is one sample spacing); `None`: the whole parameter rectangle.
    pub margin: Option<f64>,
    /// The first parameters: `plane` (projected onto the best-fit plane) or
    /// `depth` (along strike and by elevation, where the plane's folded).
    pub parameters: &'static str,
    pub smoothing: f64,
    pub rms: f64,
    pub largest: f64,
    /// Where the largest residual is: the data point.
    pub largest_at: [f64; 3],
    /// Its 1-based line in the data file (`None` for inline points).
    pub largest_line: Option<usize>,
    /// The points the fit ignored as outliers, if any.
    pub outliers: Option<OutlierReport>,
}

/// The outliers of a fit: how many, and the farthest of them.
#[derive(Clone, Debug, PartialEq)]
pub struct OutlierReport {
    pub count: usize,
    /// Distance of the farthest from the fitted surface.
    pub largest: f64,
    pub largest_at: [f64; 3],
    /// Its 1-based line in the data file (`None` for inline points).
    pub largest_line: Option<usize>,
}

/// One fit of a fault's data: what to fit, and once made, the result
/// (see `Cx::fit_ahead`, which makes them in parallel).
pub(super) struct FitJob {
    /// The data statement's keyword: which fault asked.
    key: Span,
    samples: Vec<Sample>,
    options: FitOptions,
    result: Option<Result<fit::Fitted, FitError>>,
}

impl FitJob {
    /// The job with its fit made.
    pub(super) fn done(self) -> FitJob {
        let result = Some(fit::fit(&self.samples, &self.options));
        FitJob { result, ..self }
    }
}

/// The fit of `samples` with `options`: made ahead for this data statement
/// if it was (and of these very points and options), else now.
fn fit_of(
    cx: &mut Cx,
    key: Span,
    samples: &[Sample],
    options: &FitOptions,
) -> Result<fit::Fitted, FitError> {
    let ahead = cx.fitted_ahead.iter().position(|j| {
        j.key == key && j.result.is_some() && j.options == *options && j.samples == samples
    });
    if let Some(k) = ahead {
        if let Some(result) = cx.fitted_ahead.swap_remove(k).result {
            return result;
        }
    }
    fit::fit(samples, options)
}

/// The statements of a fault block that shape its fit.
pub(super) struct FitProps<'a> {
    pub data: &'a ast::Data,
    pub fit: Option<&'a ast::Pair>,
    pub sigma: Option<&'a ast::Number>,
    pub select: Option<&'a ast::StrLit>,
    pub extent: Option<&'a ast::Extent>,
    pub degree: Option<&'a ast::Pair>,
    /// The top of the model's bounds (where a map trace lies).
    pub top: Option<f64>,
}

/// Where a data point came from, to locate diagnostics about it.
enum Origin<'a> {
    Inline(&'a [ast::NetPoint]),
    File {
        path: &'a ast::StrLit,
        lines: Vec<usize>,
    },
}

/// The fitted control net of a fault, or (after an error) an empty net that
/// is never built.
pub(super) fn fitted(cx: &mut Cx, fault: &str, p: &FitProps) -> (Net, (usize, usize)) {
    match &p.data.body {
        DataBody::Trace(t) => return super::sketch::traced(cx, p, t),
        DataBody::Strokes(net) => return super::sketch::sketched(cx, fault, p, net),
        DataBody::Inline(_) | DataBody::File(_) => {}
    }
    let failed = || {
        let grid = Grid {
            rows: 0,
            cols: 0,
            points: Vec::new(),
            weights: Vec::new(),
        };
        (Net::Through { grid }, (1, 1))
    };
    let sigma = p.sigma.map_or(Some(DEFAULT_SIGMA), |n| sigma(cx, n));
    let size = p.fit.and_then(|pair| net_size(cx, pair));
    let extent = extent(cx, p.extent);
    let degree = p.degree.map(|d| (degree(cx, &d.u), degree(cx, &d.v)));
    let Some((samples, origin, object)) = samples(cx, p) else {
        return failed();
    };
    let (Some(sigma), Some(degree), Some(extent)) = (
        sigma,
        degree.unwrap_or((Some(3), Some(3))).zip_both(),
        extent,
    ) else {
        return failed();
    };
    if p.fit.is_some() && size.is_none() {
        return failed();
    }
    let mesh = p.data.format == DataFormat::Tsurf;
    let robust = fit::Robust {
        spacing_fraction: if mesh { MESH_SPACING_FRACTION } else { 0.0 },
    };
    let options = FitOptions {
        size,
        degree,
        sigma,
        up: [0.0, 0.0, 1.0],
        extent,
        robust: Some(robust),
    };
    if let Some(jobs) = cx.rehearsal.as_mut() {
        jobs.push(FitJob {
            key: p.data.keyword,
            samples,
            options,
            result: None,
        });
        return failed();
    }
    let fitted = match fit_of(cx, p.data.keyword, &samples, &options) {
        Ok(f) => f,
        Err(e) => {
            cx.push(fit_error(&e, p.data, &origin));
            return failed();
        }
    };
    let worst = fitted.residuals.at;
    if let Some(o) = &fitted.outliers {
        cx.push(
            Diagnostic::warning(
                codes::FIT_OUTLIERS,
                format!(
                    "fault `{fault}` ignores {} of its {} data points as outliers; the farthest lies {:.3} off the surface",
                    o.count,
                    samples.len(),
                    o.largest
                ),
            )
            .primary(locate(p.data, &origin, o.at), where_is(&origin, o.at))
            .with_note(format!(
                "a point beyond {:.3} of the surface fitted without it (twice the largest residual a clean fit of these points shows) is no observation of this surface: the robust fit gives it no weight",
                o.cutoff
            ))
            .with_help("check the pick, or remove it from the data"),
        );
    }
    match misfit(mesh, &fitted.residuals, samples.len(), sigma, fitted.spacing) {
        Some(Misfit::Largest { limit, rule }) => cx.push(
            Diagnostic::warning(
                codes::FIT_RESIDUAL,
                format!(
                    "fault `{fault}` passes {:.3} from one of its data points, more than {rule} ({limit:.3}) for {} points",
                    fitted.residuals.largest,
                    samples.len()
                ),
            )
            .primary(locate(p.data, &origin, worst), where_is(&origin, worst))
            .with_help("a finer `fit` net or a larger `sigma`; or check the pick"),
        ),
        Some(Misfit::Rms { limit }) => cx.push(
            Diagnostic::warning(
                codes::FIT_RESIDUAL,
                format!(
                    "fault `{fault}` lies {:.3} rms from its mesh's vertices, more than {MESH_RMS_SIGMAS} sigma ({limit:.3})",
                    fitted.residuals.rms,
                ),
            )
            .primary(p.data.keyword, "fitted from these data")
            .with_note("the net is too coarse to follow the mesh at this sigma (the smoothing rule keeps the rms at about sigma where the net can)")
            .with_help("a finer `fit` net (or none: one from the data's density) or a larger `sigma`"),
        ),
        None => {}
    }
    if fitted.folds {
        cx.push(
            Diagnostic::warning(codes::FIT_FOLDS, format!("the surface fitted to fault `{fault}` folds over"))
                .primary(p.data.keyword, "fitted from these data")
                .with_note("the data overhang their best-fit plane and the vertical (an overturned fault, or one that wraps round along strike): neither the projection onto that plane nor strike and elevation parameterise them")
                .with_help("split the fault, or give a `control` net"),
        );
    }
    let (nu, nv) = fitted.size;
    let mut points = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            points.push(fitted.surface.control_point(i, j).unwrap_or([0.0; 3]));
        }
    }
    let file = match &p.data.body {
        DataBody::File(s) => Some(s.value.clone()),
        _ => None,
    };
    let largest_line = match &origin {
        Origin::File { lines, .. } => lines.get(worst).copied(),
        Origin::Inline(_) => None,
    };
    cx.inputs.fits.push(FitReport {
        fault: fault.to_string(),
        source: p.data.format.keyword(),
        file,
        object,
        points: samples.len(),
        net: fitted.size,
        degree: fitted.degree,
        sigma: Some(sigma),
        margin: fitted.margin,
        parameters: fitted.parameters.name(),
        smoothing: fitted.smoothing,
        rms: fitted.residuals.rms,
        largest: fitted.residuals.largest,
        largest_at: samples[worst].point,
        largest_line,
        outliers: fitted.outliers.map(|o| OutlierReport {
            count: o.count,
            largest: o.largest,
            largest_at: samples[o.at].point,
            largest_line: match &origin {
                Origin::File { lines, .. } => lines.get(o.at).copied(),
                Origin::Inline(_) => None,
            },
        }),
    });
    // `extent hull`: the fitted surface sampled over the data's outline,
    // which the construction interpolates like observed points.
    if let Some(trimmed) = fitted.trimmed {
        let grid = Grid {
            rows: nu,
            cols: nv,
            weights: vec![None; trimmed.len()],
            points: trimmed,
        };
        return (Net::Through { grid }, fitted.degree);
    }
    let grid = Grid {
        rows: nu,
        cols: nv,
        weights: vec![None; points.len()],
        points,
    };
    let net = Net::Control {
        grid,
        knots_u: None,
        knots_v: None,
    };
    (net, fitted.degree)
}

trait ZipBoth {
    fn zip_both(self) -> Option<(usize, usize)>;
}

impl ZipBoth for (Option<usize>, Option<usize>) {
    fn zip_both(self) -> Option<(usize, usize)> {
        Some((self.0?, self.1?))
    }
}

fn sigma(cx: &mut Cx, n: &ast::Number) -> Option<f64> {
    let v = cx.number(n);
    if v > 0.0 && v <= super::MAX_COORDINATE {
        return Some(v);
    }
    cx.push(
        Diagnostic::error(codes::DATA_VALUE, "sigma must be positive")
            .primary(n.span, format!("`{}` is not > 0", n.text))
            .with_help("sigma is the pick uncertainty in model units, e.g. `sigma 5;` for 5 m"),
    );
    None
}

/// `extent`: by default the data's hull grown by one sample spacing (a
/// fitted fault ends where its data end); `extent hull` with a margin `> 0`
/// in model units; `extent full`, the whole rectangle. `None` after an error.
fn extent(cx: &mut Cx, e: Option<&ast::Extent>) -> Option<Extent> {
    let Some(e) = e else {
        return Some(Extent::Hull { margin: None });
    };
    let margin = match &e.kind {
        ast::ExtentKind::Full => return Some(Extent::Full),
        ast::ExtentKind::Hull(None) => return Some(Extent::Hull { margin: None }),
        ast::ExtentKind::Hull(Some(n)) => n,
    };
    let v = cx.number(margin);
    if v > 0.0 && v <= super::MAX_COORDINATE {
        return Some(Extent::Hull { margin: Some(v) });
    }
    cx.push(
        Diagnostic::error(codes::DATA_VALUE, "the hull margin must be positive")
            .primary(margin.span, format!("`{}` is not > 0", margin.text))
            .with_note("the margin is how far the fault runs on beyond the outline of its data, in model units")
            .with_help("e.g. `extent hull 500;`, or `extent hull;` for one sample spacing"),
    );
    None
}

pub(super) fn net_size(cx: &mut Cx, pair: &ast::Pair) -> Option<(usize, usize)> {
    let range = 2..=MAX_NET_SIDE as u64;
    let u = cx.whole(&pair.u, range.clone(), codes::DATA_VALUE, "fitted net size");
    let v = cx.whole(&pair.v, range, codes::DATA_VALUE, "fitted net size");
    Some((u? as usize, v? as usize))
}

pub(super) fn degree(cx: &mut Cx, n: &ast::Number) -> Option<usize> {
    cx.whole(
        n,
        1..=super::fault::MAX_DEGREE,
        codes::DEGREE_RANGE,
        "degree",
    )
    .map(|d| d as usize)
}

/// The data points, from inline points or the loaded file.
fn samples<'a>(cx: &mut Cx, p: &FitProps<'a>) -> Option<(Vec<Sample>, Origin<'a>, Option<String>)> {
    match &p.data.body {
        DataBody::Inline(points) => {
            if let Some(s) = p.select {
                cx.push(
                    Diagnostic::error(codes::MISPLACED_PROPERTY, "`select` with inline points")
                        .primary(s.span, "there is no file to select from")
                        .with_help("remove `select`"),
                );
            }
            let mut out = Vec::with_capacity(points.len());
            for np in points {
                let point = cx.point(&np.point);
                let weight = np
                    .weight
                    .as_ref()
                    .map_or(Some(1.0), |w| fit_weight(cx, w))?;
                out.push(Sample {
                    point,
                    weight,
                    sigma: None,
                });
            }
            Some((out, Origin::Inline(points), None))
        }
        // Drawn faults are lowered in `sketch` before any sample is read.
        DataBody::Trace(_) | DataBody::Strokes(_) => None,
        DataBody::File(path) => {
            let set = read(cx, p.data, path, p.select.map(|s| s.value.as_str()))?;
            let object = set.name.clone();
            Some((
                set.samples,
                Origin::File {
                    path,
                    lines: set.lines,
                },
                object,
            ))
        }
    }
}

fn fit_weight(cx: &mut Cx, w: &ast::Number) -> Option<f64> {
    let v = cx.number(w);
    let (lo, hi) = fit::WEIGHT_RANGE;
    if (lo..=hi).contains(&v) {
        return Some(v);
    }
    cx.push(
        Diagnostic::error(codes::DATA_VALUE, "weight of a data point out of range")
            .primary(w.span, format!("`{}` is outside {lo} to {hi}", w.text))
            .with_note("a data point's weight is its importance in the fit, from 0.1 to 10"),
    );
    None
}

/// Reads a data file from the loaded sources, recording its hash.
fn read(
    cx: &mut Cx,
    data: &ast::Data,
    path: &ast::StrLit,
    select: Option<&str>,
) -> Option<PointSet> {
    if cx.sources.base.is_none() {
        cx.push(
            Diagnostic::error(codes::DATA_UNREADABLE, format!("`{}` names a file, but no files are read here", data.format.keyword()))
                .primary(path.span, "this file")
                .with_note("`faultline::check` takes a source text alone; files are found relative to the model file")
                .with_help("run the model from a file (the CLI does), or use `faultline::check_in` with its directory"),
        );
        return None;
    }
    let file = match cx.sources.get(&path.value) {
        Some(Ok(f)) => f.clone(),
        Some(Err(why)) => {
            cx.push(
                Diagnostic::error(
                    codes::DATA_UNREADABLE,
                    format!("cannot read \"{}\"", path.value),
                )
                .primary(path.span, "this file")
                .with_note(why.clone())
                .with_help("paths are relative to the directory of the model file"),
            );
            return None;
        }
        None => {
            cx.push(
                Diagnostic::error(
                    codes::DATA_UNREADABLE,
                    format!("\"{}\" was not loaded", path.value),
                )
                .primary(path.span, "this file"),
            );
            return None;
        }
    };
    if !cx.inputs.files.iter().any(|f| f.path == file.path) {
        cx.inputs.files.push(InputHash {
            path: file.path.clone(),
            sha256: file.sha256.clone(),
        });
    }
    let result = match data.format {
        DataFormat::Points => input::points::read(&file.text, select),
        DataFormat::Sticks => input::sticks::read(&file.text, select),
        DataFormat::Tsurf => input::tsurf::read(&file.text, select),
        // The grammar gives these no file.
        DataFormat::Trace | DataFormat::Strokes => return None,
    };
    match result {
        Ok(set) => Some(set),
        Err(e) => {
            cx.push(data_error(&e, path));
            None
        }
    }
}

/// A reader's error, located in the data file and pointing at the path.
fn data_error(e: &DataError, path: &ast::StrLit) -> Diagnostic {
    let place = if e.line > 0 {
        format!("{}:{}:{}", path.value, e.line, e.column)
    } else {
        path.value.clone()
    };
    let d = Diagnostic::error(e.code, format!("{place}: {}", e.message))
        .primary(path.span, "in this file");
    if e.line > 0 {
        d.with_note(format!("line {}: {}", e.line, truncate(&e.row)))
    } else {
        d
    }
}

fn truncate(row: &str) -> String {
    let t = row.trim_end();
    if t.chars().count() <= 120 {
        return t.to_string();
    }
    let mut s: String = t.chars().take(117).collect();
    s.push_str("...");
    s
}

fn fit_error(e: &FitError, data: &ast::Data, origin: &Origin) -> Diagnostic {
    let (code, help) = match e {
        FitError::TooFewPoints { .. } => (
            codes::DATA_TOO_FEW,
            "a surface needs at least three points not on a line",
        ),
        FitError::TooManyPoints { .. } => (codes::DATA_TOO_LARGE, "thin the data"),
        FitError::NonFinite { .. } => (codes::DATA_NOT_FINITE, "coordinates must be finite"),
        FitError::BadWeight { .. } | FitError::BadSigma { .. } | FitError::BadMargin { .. } => (
            codes::DATA_VALUE,
            "weights are 0.1 to 10, sigma and margins > 0",
        ),
        FitError::Collinear => (
            codes::DATA_COLLINEAR,
            "points on one line (or one stick) span no surface; add picks off the line",
        ),
        FitError::NetTooLarge { .. } | FitError::Singular | FitError::Nurbs(_) => {
            (codes::FIT_FAILED, "give a smaller `fit` net")
        }
    };
    let index = match e {
        FitError::NonFinite { index }
        | FitError::BadWeight { index, .. }
        | FitError::BadSigma { index, .. } => Some(*index),
        _ => None,
    };
    let span = index.map_or(data.keyword, |k| locate(data, origin, k));
    let label = index.map_or_else(
        || "fitted from these data".to_string(),
        |k| where_is(origin, k),
    );
    Diagnostic::error(code, format!("cannot fit a surface: {e}"))
        .primary(span, label)
        .with_help(help)
}

/// The span of data point `k`: its inline point, or the file's path.
fn locate(data: &ast::Data, origin: &Origin, k: usize) -> Span {
    match origin {
        Origin::Inline(points) => points.get(k).map_or(data.keyword, |p| p.point.span),
        Origin::File { path, .. } => path.span,
    }
}

fn where_is(origin: &Origin, k: usize) -> String {
    match origin {
        Origin::Inline(_) => "this point".to_string(),
        Origin::File { path, lines } => match lines.get(k) {
            Some(l) => format!("the point at {}:{l}", path.value),
            None => "a point of this file".to_string(),
        },
    }
}
