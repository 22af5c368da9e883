//! Lowering one `fault` block: its net, degree, knots and zone properties.

use std::collections::BTreeMap;

use super::lower::Cx;
use super::{Fault, Frame, Grid, Net, Rgb, DEFAULT_DEGREE, MAX_COORDINATE};
use crate::diag::{codes, Diagnostic, Span};
use crate::syntax::ast::{self, Direction, FaultPropKind as K};

/// Highest degree the geometry core evaluates (The NURBS Book's algorithms
/// work for any degree; beyond 7 surfaces only oscillate).
pub const MAX_DEGREE: u64 = 7;

/// The properties of a block, at most one of each, in a form easy to check.
#[derive(Default)]
struct Props<'a> {
    label: Option<&'a ast::StrLit>,
    degree: Option<&'a ast::Pair>,
    thickness: Option<&'a ast::Number>,
    slip: Option<&'a ast::Point3>,
    color: Option<&'a ast::StrLit>,
    resolution: Option<&'a ast::Pair>,
    spacing: Option<(&'a ast::Spacing, Span)>,
    control: Option<&'a ast::Net>,
    through: Option<&'a ast::Net>,
    knots_u: Option<&'a ast::Knots>,
    knots_v: Option<&'a ast::Knots>,
    data: Option<&'a ast::Data>,
    fit: Option<&'a ast::Pair>,
    sigma: Option<&'a ast::Number>,
    select: Option<&'a ast::StrLit>,
    extent: Option<&'a ast::Extent>,
}

/// Lowers a fault block. Invalid values are reported and defaulted.
pub(super) fn lower_fault(cx: &mut Cx, block: &ast::FaultBlock, frame: &Frame) -> Fault {
    let props = collect(cx, block);
    let thickness = props.thickness.map_or(0.0, |n| thickness(cx, n));
    let color = props.color.and_then(|s| color(cx, s));
    let counts = props.resolution.map(|p| cx.resolution(p));
    let own_spacing = props.spacing.map(|(s, at)| (cx.spacing(s, frame), at));
    let top = frame.bounds.map(|b| b.max[2]);
    let (net, degree) = net(cx, block, &props, top);
    let (resolution, spacing) = samples(cx, block, frame, &net, counts, own_spacing);
    // A name from the data (a TSurf HEADER name, `select`) is often no
    // identifier (`ETRA-PMFZ-MULT-...`): without a `label` it becomes one.
    let from_data = cx
        .inputs
        .fits
        .iter()
        .rev()
        .find(|f| f.fault == block.name.name)
        .and_then(|f| f.object.clone());
    Fault {
        name: block.name.name.clone(),
        label: props.label.map(|s| s.value.clone()).or(from_data),
        degree,
        thickness,
        slip: props.slip.map(|p| cx.point(p)),
        color,
        resolution,
        spacing,
        net,
    }
}

/// The fault's counts: its own `resolution u x v`, else from its own
/// spacing, else from the model's spacing, else the model's counts. A
/// value already reported falls back to the model's.
fn samples(
    cx: &mut Cx,
    block: &ast::FaultBlock,
    frame: &Frame,
    net: &Net,
    counts: Option<Option<(u32, u32)>>,
    own_spacing: Option<(Option<f64>, Span)>,
) -> ((u32, u32), Option<super::SampleSpacing>) {
    let spacing = match (counts, own_spacing) {
        (Some(Some(r)), _) => return (r, None),
        (_, Some((Some(s), at))) => Some((s, at, true)),
        _ => frame
            .spacing
            .zip(cx.model_spacing)
            .map(|(s, at)| (s, at, false)),
    };
    let Some((s, at, own)) = spacing else {
        return (frame.resolution, None);
    };
    let before = cx.diags.len();
    let (r, sampling) = cx.spaced(&block.name.name, net.grid(), s, at, frame.units.symbol());
    // The model's spacing too fine: one error for all faults, naming the
    // fault that needs the coarsest spacing (so its help fits them all).
    if !own && cx.diags.len() > before {
        let finest = super::spacing::finest(sampling.lengths);
        match cx.model_spacing_error {
            Some((_, worst)) if worst >= finest => cx.diags.truncate(before),
            Some((k, _)) => {
                let d = cx.diags.swap_remove(before);
                cx.diags[k] = d;
                cx.model_spacing_error = Some((k, finest));
            }
            None => cx.model_spacing_error = Some((before, finest)),
        }
    }
    (r, Some(sampling))
}

/// Sorts the statements into [`Props`], reporting repeats.
fn collect<'a>(cx: &mut Cx, block: &'a ast::FaultBlock) -> Props<'a> {
    let mut seen = BTreeMap::new();
    let mut p = Props::default();
    for prop in &block.props {
        let key = match &prop.kind {
            K::Label(_) => "label",
            K::Degree(_) => "degree",
            K::Thickness(_) => "thickness",
            K::Slip(_) => "slip",
            K::Color(_) => "color",
            K::Resolution(_) | K::Spacing(_) => "resolution",
            K::Control(_) => "control",
            K::Through(_) => "through",
            K::Knots(k) if k.direction == Direction::U => "knots u",
            K::Knots(_) => "knots v",
            // One data source per fault, whichever format.
            K::Data(_) => "data",
            K::Fit(_) => "fit",
            K::Sigma(_) => "sigma",
            K::Select(_) => "select",
            K::Extent(_) => "extent",
        };
        if !cx.first_time(&mut seen, key, prop.span) {
            continue;
        }
        match &prop.kind {
            K::Label(s) => p.label = Some(s),
            K::Degree(d) => p.degree = Some(d),
            K::Thickness(n) => p.thickness = Some(n),
            K::Slip(s) => p.slip = Some(s),
            K::Color(c) => p.color = Some(c),
            K::Resolution(r) => p.resolution = Some(r),
            K::Spacing(r) => p.spacing = Some((r, prop.span)),
            K::Control(n) => p.control = Some(n),
            K::Through(n) => p.through = Some(n),
            K::Knots(k) if k.direction == Direction::U => p.knots_u = Some(k),
            K::Knots(k) => p.knots_v = Some(k),
            K::Data(d) => p.data = Some(d),
            K::Fit(f) => p.fit = Some(f),
            K::Sigma(n) => p.sigma = Some(n),
            K::Select(s) => p.select = Some(s),
            K::Extent(e) => p.extent = Some(e),
        }
    }
    p
}

fn thickness(cx: &mut Cx, n: &ast::Number) -> f64 {
    let v = cx.number(n);
    if v < 0.0 {
        cx.push(
            Diagnostic::error(codes::NEGATIVE_THICKNESS, "thickness is negative")
                .primary(n.span, format!("`{}` is below 0", n.text))
                .with_help("the fault-zone width is >= 0; use 0 for a bare surface"),
        );
        return 0.0;
    }
    if v > MAX_COORDINATE {
        cx.push(
            Diagnostic::error(codes::NUMBER_RANGE, "thickness out of range")
                .primary(n.span, format!("`{}` is beyond {MAX_COORDINATE:e}", n.text)),
        );
        return 0.0;
    }
    v
}

pub(super) fn color(cx: &mut Cx, s: &ast::StrLit) -> Option<Rgb> {
    let c = Rgb::parse(&s.value);
    if c.is_none() {
        cx.push(
            Diagnostic::error(
                codes::INVALID_COLOR,
                format!("invalid colour \"{}\"", s.value),
            )
            .primary(s.span, "expected `#rrggbb` or `#rgb`")
            .with_help("write it in hex, e.g. \"#d62728\""),
        );
    }
    c
}

/// The net (exactly one of control and through), its degree and knots.
fn net(cx: &mut Cx, block: &ast::FaultBlock, p: &Props, top: Option<f64>) -> (Net, (usize, usize)) {
    if let Some(data) = p.data {
        return fitted(cx, block, p, data, top);
    }
    fit_props_without_data(cx, p);
    let chosen = match (p.control, p.through) {
        (Some(c), Some(t)) => {
            let (first, second) = if c.span.start < t.span.start {
                (c, t)
            } else {
                (t, c)
            };
            cx.push(
                Diagnostic::error(
                    codes::BOTH_NETS,
                    format!(
                        "fault `{}` has both `control` and `through`",
                        block.name.name
                    ),
                )
                .primary(second.keyword, "second net here")
                .secondary(first.keyword, "first net here")
                .with_help("give the control net or the observed points, not both"),
            );
            Some((c, true))
        }
        (Some(c), None) => Some((c, true)),
        (None, Some(t)) => Some((t, false)),
        (None, None) => None,
    };
    let Some((net, is_control)) = chosen else {
        cx.push(
            Diagnostic::error(codes::NO_NET, format!("fault `{}` has no surface", block.name.name))
                .primary(block.name.span, "neither `control` nor `through` is given")
                .with_help("add `control { ... }` (a NURBS control net) or `through { ... }` (observed points)"),
        );
        return (Net::Through { grid: empty_grid() }, (1, 1));
    };
    let grid = grid(cx, net);
    let lowered_from = cx.diags.len();
    let degree = (
        degree(cx, p.degree, Direction::U, grid.rows, net),
        degree(cx, p.degree, Direction::V, grid.cols, net),
    );
    silence_lowered(cx, lowered_from, &block.name.name, degree);
    if is_control {
        let knots_u = p.knots_u.and_then(|k| knots(cx, k, degree.0, grid.rows));
        let knots_v = p.knots_v.and_then(|k| knots(cx, k, degree.1, grid.cols));
        (
            Net::Control {
                grid,
                knots_u,
                knots_v,
            },
            degree,
        )
    } else {
        for k in [p.knots_u, p.knots_v].into_iter().flatten() {
            cx.push(
                Diagnostic::error(codes::MISPLACED_PROPERTY, "`knots` with `through`")
                    .primary(
                        k.direction_span,
                        "knots are computed from the observed points",
                    )
                    .with_help("remove `knots`, or give a `control` net instead of `through`"),
            );
        }
        coincident(cx, net, &grid);
        (Net::Through { grid }, degree)
    }
}

/// A fault given by data: fitted (see [`super::data`]); a net beside the
/// data, or knots, are errors.
fn fitted(
    cx: &mut Cx,
    block: &ast::FaultBlock,
    p: &Props,
    data: &ast::Data,
    top: Option<f64>,
) -> (Net, (usize, usize)) {
    if let Some(net) = p.control.or(p.through) {
        cx.push(
            Diagnostic::error(
                codes::BOTH_NETS,
                format!(
                    "fault `{}` has both a net and `{}` data",
                    block.name.name,
                    data.format.keyword()
                ),
            )
            .primary(net.keyword, "a net here")
            .secondary(data.keyword, "data here")
            .with_help("give the control net, the observed grid or the data to fit, one of them"),
        );
    }
    for k in [p.knots_u, p.knots_v].into_iter().flatten() {
        cx.push(
            Diagnostic::error(codes::MISPLACED_PROPERTY, "`knots` with fitted data")
                .primary(
                    k.direction_span,
                    "knots of a fitted net are clamped uniform",
                )
                .with_help("remove `knots`"),
        );
    }
    let props = super::data::FitProps {
        data,
        fit: p.fit,
        sigma: p.sigma,
        select: p.select,
        extent: p.extent,
        degree: p.degree,
        top,
    };
    super::data::fitted(cx, &block.name.name, &props)
}

/// `fit`, `sigma`, `select` and `extent` only shape a fit to data.
fn fit_props_without_data(cx: &mut Cx, p: &Props) {
    let spans = [
        p.fit.map(|x| (x.span, "fit")),
        p.sigma.map(|x| (x.span, "sigma")),
        p.select.map(|x| (x.span, "select")),
        p.extent.map(|x| (x.keyword, "extent")),
    ];
    for (span, key) in spans.into_iter().flatten() {
        cx.push(
            Diagnostic::error(codes::MISPLACED_PROPERTY, format!("`{key}` without data"))
                .primary(span, "only a fault fitted to data takes this")
                .with_help("add `points`, `sticks` or `tsurf`, or remove it"),
        );
    }
}

/// Observed points that repeat their neighbour along a row or column leave
/// interpolation without a parameter: report the first such pair.
fn coincident(cx: &mut Cx, net: &ast::Net, grid: &Grid) {
    if grid.rows * grid.cols != grid.points.len()
        || net.rows.iter().any(|r| r.points.len() != grid.cols)
    {
        return;
    }
    let at = |i: usize, j: usize| grid.points[i * grid.cols + j];
    let span = |i: usize, j: usize| net.rows[i].points[j].span;
    for i in 0..grid.rows {
        for j in 0..grid.cols {
            let next = [(i, j + 1), (i + 1, j)].into_iter();
            for (k, l) in next.filter(|&(k, l)| k < grid.rows && l < grid.cols) {
                if at(i, j) == at(k, l) {
                    cx.push(
                        Diagnostic::error(codes::COINCIDENT_POINTS, "two neighbouring observed points coincide")
                            .primary(span(k, l), "this point")
                            .secondary(span(i, j), "repeats this one")
                            .with_help("remove the repeated pick or move it; the surface cannot pass through one place twice"),
                    );
                    return;
                }
            }
        }
    }
}

fn empty_grid() -> Grid {
    Grid {
        rows: 0,
        cols: 0,
        points: Vec::new(),
        weights: Vec::new(),
    }
}

/// The rectangular grid of a net: ragged rows and bad weights are errors.
fn grid(cx: &mut Cx, net: &ast::Net) -> Grid {
    let rows = net.rows.len();
    let cols = net.rows.first().map_or(0, |r| r.points.len());
    let mut g = Grid {
        rows,
        cols,
        points: Vec::with_capacity(rows * cols),
        weights: Vec::with_capacity(rows * cols),
    };
    for (i, row) in net.rows.iter().enumerate() {
        if row.points.len() != cols {
            cx.push(
                Diagnostic::error(codes::RAGGED_NET, "rows of the net have different lengths")
                    .primary(
                        row.span,
                        format!("row {} has {} points", i + 1, row.points.len()),
                    )
                    .secondary(net.rows[0].span, format!("row 1 has {cols} points"))
                    .with_help("every row of a net needs the same number of points"),
            );
        }
        for j in 0..cols {
            let (point, weight) = match row.points.get(j) {
                Some(np) => (
                    cx.point(&np.point),
                    np.weight.as_ref().map(|w| weight(cx, w)),
                ),
                None => ([0.0; 3], None),
            };
            g.points.push(point);
            g.weights.push(weight);
        }
    }
    g
}

fn weight(cx: &mut Cx, w: &ast::Number) -> f64 {
    let v = cx.number(w);
    if v > 0.0 && v <= MAX_COORDINATE {
        return v;
    }
    if w.value.is_finite() {
        cx.push(
            Diagnostic::error(codes::WEIGHT_RANGE, "weight must be positive")
                .primary(w.span, format!("`{}` is not > 0", w.text))
                .with_note("weights pull the surface toward a point; 0.1 to 10 is the usual range"),
        );
    }
    1.0
}

/// The degree in one direction: as given (an error if the net is too small), or
/// the default lowered to fit the net (with a note).
/// N0401 is printed on every command until the degree is written: its help
/// gives the exact line that keeps the lowered degree and silences it.
fn silence_lowered(cx: &mut Cx, from: usize, fault: &str, (u, v): (usize, usize)) {
    for d in &mut cx.diags[from..] {
        if d.code == codes::DEGREE_LOWERED {
            d.help = Some(format!(
                "to keep this degree and silence this note, write `degree {u} x {v};` in fault `{fault}`"
            ));
        }
    }
}

fn degree(
    cx: &mut Cx,
    given: Option<&ast::Pair>,
    dir: Direction,
    count: usize,
    net: &ast::Net,
) -> usize {
    let (noun, dir_name) = match dir {
        Direction::U => ("rows", "u"),
        Direction::V => ("points per row", "v"),
    };
    if count < 2 {
        if count == 1 {
            cx.push(
                Diagnostic::error(
                    codes::TOO_FEW_POINTS,
                    format!("a surface needs at least 2 {noun}"),
                )
                .primary(
                    net.span,
                    format!("this net has 1 {}", noun.trim_end_matches('s')),
                )
                .with_help("a net is a grid: at least 2 rows of at least 2 points"),
            );
        }
        return 1;
    }
    let max = count - 1;
    let Some(pair) = given else {
        let d = DEFAULT_DEGREE.min(max);
        if d < DEFAULT_DEGREE {
            cx.push(
                Diagnostic::note(
                    codes::DEGREE_LOWERED,
                    format!("degree in {dir_name} lowered to {d}"),
                )
                .primary(net.keyword, format!("the net has {count} {noun}"))
                .with_note(format!(
                    "the default degree {DEFAULT_DEGREE} needs at least {} {noun}",
                    DEFAULT_DEGREE + 1
                )),
            );
        }
        return d;
    };
    let n = if dir == Direction::U {
        &pair.u
    } else {
        &pair.v
    };
    let Some(d) = cx.whole(n, 1..=MAX_DEGREE, codes::DEGREE_RANGE, "degree") else {
        return DEFAULT_DEGREE.min(max);
    };
    let d = d as usize;
    if d > max {
        cx.push(
            Diagnostic::error(
                codes::TOO_FEW_POINTS,
                format!("too few {noun} for degree {d} in {dir_name}"),
            )
            .primary(
                n.span,
                format!("degree {d} needs at least {} {noun}", d + 1),
            )
            .secondary(net.keyword, format!("the net has {count} {noun}"))
            .with_help(format!("lower the degree to {max} or add {noun}")),
        );
        return max;
    }
    d
}

/// An explicit knot vector: length n + p + 1, non-decreasing, clamped, no
/// interior knot repeated more than p times.
fn knots(cx: &mut Cx, k: &ast::Knots, degree: usize, count: usize) -> Option<Vec<f64>> {
    let values: Vec<f64> = k.values.iter().map(|n| cx.number(n)).collect();
    let span = k
        .values
        .first()
        .zip(k.values.last())
        .map_or(k.direction_span, |(a, b)| a.span.join(b.span));
    let want = count + degree + 1;
    if values.len() != want {
        cx.push(
            Diagnostic::error(codes::KNOT_COUNT, format!("wrong number of knots: {} instead of {want}", values.len()))
                .primary(span, format!("{} knots", values.len()))
                .with_note(format!("{count} control points of degree {degree} need {count} + {degree} + 1 = {want} knots")),
        );
        return None;
    }
    if let Some(i) = (1..values.len()).find(|&i| values[i] < values[i - 1]) {
        cx.push(
            Diagnostic::error(codes::KNOT_ORDER, "knot vector decreases")
                .primary(
                    k.values[i].span,
                    format!("{} is smaller than the knot before it", k.values[i].text),
                )
                .secondary(k.values[i - 1].span, "previous knot"),
        );
        return None;
    }
    clamped(cx, k, &values, degree, span).then_some(values)
}

fn clamped(cx: &mut Cx, k: &ast::Knots, values: &[f64], p: usize, span: Span) -> bool {
    let n = values.len();
    let ends = values[..=p].iter().all(|&x| x == values[0])
        && values[n - p - 1..].iter().all(|&x| x == values[n - 1])
        && values[0] < values[n - 1]
        && values[p + 1..n - p - 1]
            .iter()
            .all(|&x| x > values[0] && x < values[n - 1]);
    if !ends {
        cx.push(
            Diagnostic::error(codes::KNOT_CLAMP, "knot vector is not clamped")
                .primary(span, format!("exactly the first and the last {} knots must be equal, the first below the last", p + 1))
                .with_note("a clamped knot vector makes the surface end on its boundary control points"),
        );
        return false;
    }
    let interior = &values[p + 1..n - p - 1];
    let mut run = 1;
    for i in 1..interior.len() {
        run = if interior[i] == interior[i - 1] {
            run + 1
        } else {
            1
        };
        if run > p {
            cx.push(
                Diagnostic::error(codes::KNOT_CLAMP, "interior knot repeated too often")
                    .primary(
                        k.values[p + 1 + i].span,
                        format!(
                            "knot {} appears more than {p} times",
                            k.values[p + 1 + i].text
                        ),
                    )
                    .with_note(
                        "a knot repeated more than the degree would break the surface apart",
                    ),
            );
            return false;
        }
    }
    true
}
