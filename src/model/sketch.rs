//! Lowering a fault drawn rather than picked: a map trace swept down its dip
//! (`trace`), or strokes on sections through which an implicit HRBF surface
//! passes (`strokes`). Both become an ordinary `through` grid, so everything
//! after the front end sees an observed-points net.

use super::data::{degree, net_size, FitProps, FitReport};
use super::lower::Cx;
use super::{Grid, Net};
use crate::diag::{codes, Diagnostic, Span};
use crate::geometry::fit::{closest, sweep};
use crate::geometry::hrbf::{self, HrbfError};
use crate::geometry::nurbs::interpolate;
use crate::geometry::vec3::dist;
use crate::syntax::ast::{self, TracePoint};

/// Sample grid of a sketched surface without `fit`: fine enough for strokes
/// on a handful of sections, small enough for the interpolation after it.
pub const DEFAULT_STROKE_GRID: (usize, usize) = (16, 16);

/// An empty net, never built (after an error).
fn failed() -> (Net, (usize, usize)) {
    let grid = Grid {
        rows: 0,
        cols: 0,
        points: Vec::new(),
        weights: Vec::new(),
    };
    (Net::Through { grid }, (1, 1))
}

/// `fit`, `sigma` or `select` where they mean nothing.
fn refuse(cx: &mut Cx, what: &str, span: Option<Span>, kw: &str, why: &str) {
    if let Some(span) = span {
        cx.push(
            Diagnostic::error(codes::MISPLACED_PROPERTY, format!("`{what}` with `{kw}`"))
                .primary(span, why.to_string())
                .with_help(format!("remove `{what}`")),
        );
    }
}

/// A map trace swept down its dip to `to`: a row per trace vertex, each the
/// vertex at the bottom and at the top, interpolated (degree 1 up dip, so a
/// straight trace gives its plane exactly).
pub(super) fn traced(cx: &mut Cx, p: &FitProps, trace: &ast::Trace) -> (Net, (usize, usize)) {
    let kw = "trace";
    refuse(
        cx,
        "fit",
        p.fit.map(|f| f.span),
        kw,
        "the grid is the trace's vertices",
    );
    refuse(
        cx,
        "sigma",
        p.sigma.map(|s| s.span),
        kw,
        "a trace is honoured exactly",
    );
    refuse(
        cx,
        "select",
        p.select.map(|s| s.span),
        kw,
        "there is no file to select from",
    );
    refuse(
        cx,
        "extent",
        p.extent.map(|e| e.keyword),
        kw,
        "a trace ends at its first and last vertex",
    );
    let dip = angle(
        cx,
        &trace.dip,
        0.0,
        90.0,
        "dip",
        "degrees from horizontal, above 0 and at most 90",
    );
    let dipdir = angle(
        cx,
        &trace.dipdir,
        0.0,
        360.0,
        "dipdir",
        "degrees clockwise from north, 0 to 360",
    );
    let to = cx.coordinate(&trace.to);
    let mut points = Vec::with_capacity(trace.points.len());
    for tp in &trace.points {
        let point = match tp {
            TracePoint::At(p3) => cx.point(p3),
            TracePoint::Map(p2) => {
                let (x, y) = (cx.coordinate(&p2.x), cx.coordinate(&p2.y));
                let Some(top) = p.top else {
                    cx.push(
                        Diagnostic::error(
                            codes::DATA_VALUE,
                            "a map trace point without an elevation",
                        )
                        .primary(p2.span, "at the top of the bounds, but the model has none")
                        .with_help("give the model `bounds`, or the point as `(x, y, z)`"),
                    );
                    return failed();
                };
                [x, y, top]
            }
        };
        if point[2] <= to {
            cx.push(
                Diagnostic::error(
                    codes::DATA_VALUE,
                    "a trace point is not above the elevation it is swept to",
                )
                .primary(tp.span(), format!("at elevation {}", point[2]))
                .secondary(trace.to.span, "swept down to here")
                .with_help("`to` is the elevation of the fault's lower edge, below the trace"),
            );
            return failed();
        }
        if points
            .last()
            .is_some_and(|q: &[f64; 3]| q[0] == point[0] && q[1] == point[1])
        {
            cx.push(
                Diagnostic::error(
                    codes::DATA_VALUE,
                    "a trace point repeats the one before it on the map",
                )
                .primary(tp.span(), "the same (x, y) as the point before")
                .with_help("remove the repeated vertex"),
            );
            return failed();
        }
        points.push(point);
    }
    if points.len() < 2 {
        cx.push(
            Diagnostic::error(
                codes::DATA_TOO_FEW,
                format!("a trace of {} points", points.len()),
            )
            .primary(trace.set, "a trace needs two points at least"),
        );
        return failed();
    }
    let (Some(dip), Some(dipdir)) = (dip, dipdir) else {
        return failed();
    };
    let along = match p.degree {
        Some(d) => match degree(cx, &d.u) {
            Some(u) => u,
            None => return failed(),
        },
        None => 3,
    };
    let rows = points.len();
    let grid = Grid {
        rows,
        cols: 2,
        points: sweep::sweep(&points, dip, dipdir, to),
        weights: vec![None; 2 * rows],
    };
    (Net::Through { grid }, (along.min(rows - 1), 1))
}

/// An angle in `lo..=hi` (exclusive of `lo` for a dip), or `None` after an
/// error.
fn angle(cx: &mut Cx, n: &ast::Number, lo: f64, hi: f64, what: &str, rule: &str) -> Option<f64> {
    let v = cx.number(n);
    let ok = if what == "dip" {
        v > lo && v <= hi
    } else {
        (lo..=hi).contains(&v)
    };
    if ok {
        return Some(v);
    }
    cx.push(
        Diagnostic::error(codes::DATA_VALUE, format!("{what} out of range"))
            .primary(n.span, format!("`{}`: {what} is in {rule}", n.text)),
    );
    None
}

/// Strokes on sections: the HRBF surface through them (normals from each
/// stroke's tangent and its section), sampled on a `fit` grid (default
/// [`DEFAULT_STROKE_GRID`]) and interpolated.
pub(super) fn sketched(
    cx: &mut Cx,
    fault: &str,
    p: &FitProps,
    net: &ast::Net,
) -> (Net, (usize, usize)) {
    let kw = "strokes";
    refuse(
        cx,
        "sigma",
        p.sigma.map(|s| s.span),
        kw,
        "the strokes are honoured exactly",
    );
    refuse(
        cx,
        "select",
        p.select.map(|s| s.span),
        kw,
        "there is no file to select from",
    );
    refuse(
        cx,
        "extent",
        p.extent.map(|e| e.keyword),
        kw,
        "the surface is sampled over the strokes' own extent",
    );
    let size = match p.fit {
        Some(pair) => net_size(cx, pair),
        None => Some(DEFAULT_STROKE_GRID),
    };
    let degree = p.degree.map(|d| (degree(cx, &d.u), degree(cx, &d.v)));
    let mut strokes = Vec::with_capacity(net.rows.len());
    for row in &net.rows {
        let mut stroke = Vec::with_capacity(row.points.len());
        for np in &row.points {
            if let Some(w) = &np.weight {
                cx.push(
                    Diagnostic::error(codes::MISPLACED_PROPERTY, "a weight on a stroke point")
                        .primary(w.span, "strokes are interpolated: every point is honoured")
                        .with_help("remove `w ...`"),
                );
            }
            stroke.push(cx.point(&np.point));
        }
        strokes.push(stroke);
    }
    let (Some((rows, cols)), Some((du, dv))) = (size, degree.unwrap_or((Some(3), Some(3))).both())
    else {
        return failed();
    };
    let sampled = match hrbf::sample_strokes(&strokes, rows, cols) {
        Ok(s) => s,
        Err(e) => {
            cx.push(stroke_error(&e, net));
            return failed();
        }
    };
    let degree = (du.min(rows - 1), dv.min(cols - 1));
    let all: Vec<[f64; 3]> = strokes.iter().flatten().copied().collect();
    let (rms, largest, at) = residuals(&sampled, degree, &all);
    cx.inputs.fits.push(FitReport {
        fault: fault.to_string(),
        source: kw,
        file: None,
        object: None,
        points: all.len(),
        net: (rows, cols),
        degree,
        sigma: None,
        margin: None,
        parameters: "plane",
        smoothing: 0.0,
        rms,
        largest,
        largest_at: all[at],
        largest_line: None,
        outliers: None,
    });
    let grid = Grid {
        rows,
        cols,
        weights: vec![None; sampled.points.len()],
        points: sampled.points,
    };
    (Net::Through { grid }, degree)
}

trait Both {
    fn both(self) -> Option<(usize, usize)>;
}

impl Both for (Option<usize>, Option<usize>) {
    fn both(self) -> Option<(usize, usize)> {
        Some((self.0?, self.1?))
    }
}

/// How far the stroke points lie from the surface interpolating the samples
/// (rms, largest, index of the largest): what the sampling lost.
fn residuals(s: &hrbf::Sampled, degree: (usize, usize), points: &[[f64; 3]]) -> (f64, f64, usize) {
    let Ok(fit) = interpolate(&s.points, s.rows, s.cols, degree.0, degree.1) else {
        return (0.0, 0.0, 0);
    };
    let surface = fit.surface;
    let (mut sum, mut worst) = (0.0, (0.0, 0));
    for (k, p) in points.iter().enumerate() {
        let mut best = f64::INFINITY;
        for a in 0..=2 {
            for b in 0..=2 {
                let uv = closest(&surface, *p, [a as f64 / 2.0, b as f64 / 2.0]);
                best = best.min(dist(surface.point(uv[0], uv[1]), *p));
            }
        }
        sum += best * best;
        if best > worst.0 {
            worst = (best, k);
        }
    }
    ((sum / points.len().max(1) as f64).sqrt(), worst.0, worst.1)
}

/// An HRBF error, located at the stroke or point it concerns.
fn stroke_error(e: &HrbfError, net: &ast::Net) -> Diagnostic {
    let (code, span, help) = match e {
        HrbfError::TooFew { stroke: None } => (codes::DATA_TOO_FEW, net.keyword, "draw the fault on two sections at least"),
        HrbfError::TooFew { stroke: Some(s) } => (
            codes::DATA_TOO_FEW,
            net.rows.get(*s).map_or(net.keyword, |r| r.span),
            "a stroke is a polyline of two points or more",
        ),
        HrbfError::TooMany { .. } => (codes::DATA_TOO_LARGE, net.keyword, "thin the strokes (a point every few hundred metres is plenty)"),
        HrbfError::Collinear => (codes::DATA_COLLINEAR, net.keyword, "draw strokes on sections that are apart"),
        HrbfError::Repeated { stroke, point } => (
            codes::DATA_VALUE,
            net.rows
                .get(*stroke)
                .and_then(|r| r.points.get(*point))
                .map_or(net.keyword, |p| p.span),
            "remove the repeated point",
        ),
        HrbfError::Singular | HrbfError::NoCrossing { .. } => (
            codes::FIT_FAILED,
            net.keyword,
            "strokes that turn back on themselves cannot be sampled over one plane; split the fault",
        ),
    };
    Diagnostic::error(
        code,
        format!("cannot build a surface through the strokes: {e}"),
    )
    .primary(span, "drawn here")
    .with_help(help)
}
