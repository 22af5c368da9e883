//! Excavations in the checked model: caverns (`excavation NAME { box ..; }`)
//! and tunnels (`tunnel NAME { axis {..} section ..; }`), each lowered to an
//! axis and a cross-section (docs/engineering.md).
//!
//! A box is the tunnel of a two-point axis through its centre along its
//! azimuth, with a rectangular section: so every excavation is swept and
//! reported the same way downstream.

use std::collections::BTreeMap;

use super::lower::Cx;
use super::{Aabb, Rgb};
use crate::diag::{codes, Diagnostic, Span};
use crate::geometry::excavation::{check_axis, AxisError, Outline, MAX_AXIS_POINTS};
use crate::syntax::ast;

/// What the engineer calls it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ExcavationKind {
    /// A box-shaped chamber (`excavation`).
    Cavern,
    Tunnel,
}

impl ExcavationKind {
    pub fn word(self) -> &'static str {
        match self {
            ExcavationKind::Cavern => "cavern",
            ExcavationKind::Tunnel => "tunnel",
        }
    }
}

/// A checked excavation.
#[derive(Clone, Debug, PartialEq)]
pub struct Excavation {
    pub name: String,
    pub label: Option<String>,
    pub kind: ExcavationKind,
    pub color: Option<Rgb>,
    /// The axis through the centre of the section, at least two points, no
    /// point repeating the one before.
    pub axis: Vec<[f64; 3]>,
    pub outline: Outline,
}

/// Every excavation and tunnel of `file`, duplicates and broken ones dropped
/// after an error, sorted by name, with the span of its name.
pub(super) fn lower_excavations(
    cx: &mut Cx,
    file: &ast::File,
    bounds: Option<Aabb>,
) -> Vec<(Excavation, Span)> {
    let mut by_name: BTreeMap<&str, (Excavation, Span)> = BTreeMap::new();
    let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
    for item in &file.items {
        let ast::Item::Excavation(block) = item else {
            continue;
        };
        let name = block.name.name.as_str();
        if let Some(&first) = seen.get(name) {
            cx.push(
                Diagnostic::error(
                    codes::DUPLICATE_EXCAVATION,
                    format!("excavation `{name}` is declared twice"),
                )
                .primary(block.name.span, "declared again here")
                .secondary(first, "first declared here")
                .with_help("rename one of them; excavation and tunnel names are unique"),
            );
            continue;
        }
        seen.insert(name, block.name.span);
        if let Some(e) = lower_one(cx, block) {
            outside_warning(cx, block, &e, bounds);
            by_name.insert(name, (e, block.name.span));
        }
    }
    by_name.into_values().collect()
}

/// The statements of one block, first of each kind (a repeat is an error).
#[derive(Default)]
struct Props<'a> {
    label: Option<&'a ast::StrLit>,
    color: Option<&'a ast::StrLit>,
    shape: Option<(&'a ast::ExcavationPropKind, Span)>,
    section: Option<(&'a ast::ShapeLit, Span)>,
}

fn lower_one(cx: &mut Cx, block: &ast::ExcavationBlock) -> Option<Excavation> {
    let mut seen = BTreeMap::new();
    let mut p = Props::default();
    for prop in &block.props {
        use ast::ExcavationPropKind as K;
        let key = match &prop.kind {
            K::Box(_) => "box",
            K::Axis { .. } => "axis",
            K::Section(_) => "section",
            K::Label(_) => "label",
            K::Color(_) => "color",
        };
        if !cx.first_time(&mut seen, key, prop.span) {
            continue;
        }
        match &prop.kind {
            K::Label(l) => p.label = Some(l),
            K::Color(c) => p.color = Some(c),
            K::Section(s) => p.section = Some((s, prop.span)),
            k => p.shape = Some((k, prop.span)),
        }
    }
    let color = p.color.and_then(|c| super::fault::color(cx, c));
    let (axis, outline, kind) = match block.kind {
        ast::ExcavationKeyword::Excavation => {
            let (axis, outline) = cavern(cx, block, p.shape)?;
            (axis, outline, ExcavationKind::Cavern)
        }
        ast::ExcavationKeyword::Tunnel => {
            let outline = tunnel_section(cx, block, p.section);
            let axis = tunnel_axis(cx, block, p.shape);
            (axis?, outline?, ExcavationKind::Tunnel)
        }
    };
    Some(Excavation {
        name: block.name.name.clone(),
        label: p.label.map(|l| l.value.clone()),
        kind,
        color,
        axis,
        outline,
    })
}

fn missing(cx: &mut Cx, block: &ast::ExcavationBlock, what: &str, example: &str) {
    cx.push(
        Diagnostic::error(
            codes::EXCAVATION_INCOMPLETE,
            format!("{} `{}` has no {what}", block.kind.text(), block.name.name),
        )
        .primary(block.name.span, format!("no `{what}` in this block"))
        .with_help(format!("add `{example}`")),
    );
}

/// A box: centre, size (length along the azimuth, width, height), azimuth
/// (degrees clockwise from north, +y) of its length.
fn cavern(
    cx: &mut Cx,
    block: &ast::ExcavationBlock,
    shape: Option<(&ast::ExcavationPropKind, Span)>,
) -> Option<(Vec<[f64; 3]>, Outline)> {
    let Some((ast::ExcavationPropKind::Box(b), _)) = shape else {
        missing(
            cx,
            block,
            "box",
            "box (x, y, z) size (length, width, height) azimuth 35;",
        );
        return None;
    };
    let ast::BoxLit {
        centre,
        size,
        azimuth,
    } = &**b;
    let c = cx.point(centre);
    let dims = [(&size.x, "length"), (&size.y, "width"), (&size.z, "height")];
    let mut ok = true;
    let mut v = [0.0; 3];
    for (k, (n, what)) in dims.into_iter().enumerate() {
        v[k] = cx.coordinate(n);
        ok &= positive(cx, n, v[k], what);
    }
    let az = azimuth.as_ref().map_or(0.0, |a| cx.number(a)).to_radians();
    if !ok {
        return None;
    }
    let half = [az.sin() * v[0] / 2.0, az.cos() * v[0] / 2.0];
    let axis = vec![
        [c[0] - half[0], c[1] - half[1], c[2]],
        [c[0] + half[0], c[1] + half[1], c[2]],
    ];
    Some((
        axis,
        Outline::Rectangle {
            width: v[1],
            height: v[2],
        },
    ))
}

/// A size that is not above zero: a located error.
fn positive(cx: &mut Cx, n: &ast::Number, v: f64, what: &str) -> bool {
    if v > 0.0 {
        return true;
    }
    cx.push(
        Diagnostic::error(
            codes::EXCAVATION_SIZE,
            format!("the {what} of an excavation must be above zero"),
        )
        .primary(n.span, format!("`{}` is not > 0", n.text))
        .with_note("sizes are in model units, as the coordinates"),
    );
    false
}

fn tunnel_section(
    cx: &mut Cx,
    block: &ast::ExcavationBlock,
    section: Option<(&ast::ShapeLit, Span)>,
) -> Option<Outline> {
    let Some((shape, span)) = section else {
        missing(cx, block, "section", "section horseshoe 8 x 9;");
        return None;
    };
    match shape {
        ast::ShapeLit::Circle(d) => {
            let v = cx.coordinate(d);
            positive(cx, d, v, "diameter").then_some(Outline::Circle { diameter: v })
        }
        ast::ShapeLit::Rectangle(p) | ast::ShapeLit::Horseshoe(p) => {
            let (w, h) = (cx.coordinate(&p.u), cx.coordinate(&p.v));
            let ok = positive(cx, &p.u, w, "width") & positive(cx, &p.v, h, "height");
            if !ok {
                return None;
            }
            if matches!(shape, ast::ShapeLit::Rectangle(_)) {
                return Some(Outline::Rectangle {
                    width: w,
                    height: h,
                });
            }
            if h < w / 2.0 {
                cx.push(
                    Diagnostic::error(
                        codes::EXCAVATION_SIZE,
                        "a horseshoe is lower than its roof's half circle",
                    )
                    .primary(span, format!("height {} is below half the width {}", p.v.text, p.u.text))
                    .with_note("the roof of a horseshoe is a half circle as wide as the tunnel, on vertical walls")
                    .with_help("give a height of at least half the width, or `section circle D;`"),
                );
                return None;
            }
            Some(Outline::Horseshoe {
                width: w,
                height: h,
            })
        }
    }
}

fn tunnel_axis(
    cx: &mut Cx,
    block: &ast::ExcavationBlock,
    shape: Option<(&ast::ExcavationPropKind, Span)>,
) -> Option<Vec<[f64; 3]>> {
    let Some((ast::ExcavationPropKind::Axis { points, keyword }, span)) = shape else {
        missing(cx, block, "axis", "axis { (x0, y0, z0) (x1, y1, z1) }");
        return None;
    };
    let axis: Vec<[f64; 3]> = points.iter().map(|p| cx.point(p)).collect();
    let err = match check_axis(&axis) {
        Ok(()) => return Some(axis),
        Err(e) => e,
    };
    let d = match err {
        AxisError::TooFew => Diagnostic::error(
            codes::AXIS_POINTS,
            "a tunnel axis needs at least two points",
        )
        .primary(
            span,
            if points.is_empty() {
                "no point here"
            } else {
                "one point here"
            },
        )
        .secondary(*keyword, "the axis")
        .with_help("give the axis from portal to end: `axis { (x0, y0, z0) (x1, y1, z1) }`"),
        AxisError::Repeated(k) => {
            Diagnostic::error(codes::AXIS_POINTS, "a tunnel axis repeats a point")
                .primary(points[k].span, "the same point as the one before")
                .secondary(points[k - 1].span, "first here")
                .with_help("remove the repeated point")
        }
        AxisError::TooMany => {
            Diagnostic::error(codes::AXIS_POINTS, "a tunnel axis has too many points")
                .primary(span, format!("{} points here", points.len()))
                .with_note(format!(
                    "at most {MAX_AXIS_POINTS} points keep the solid within memory"
                ))
                .with_help("thin the alignment to a point every few metres")
        }
        AxisError::FoldsBack(k) => {
            Diagnostic::error(codes::AXIS_POINTS, "a tunnel axis turns back on itself")
                .primary(
                    points[k].span,
                    "the axis turns by more than 120 degrees here",
                )
                .with_help("split the tunnel in two, or add points to round the bend")
        }
    };
    cx.push(d);
    None
}

/// W0330 when no part of the excavation lies inside the model's bounds.
fn outside_warning(
    cx: &mut Cx,
    block: &ast::ExcavationBlock,
    e: &Excavation,
    bounds: Option<Aabb>,
) {
    let Some(b) = bounds else { return };
    let (w, h) = e.outline.extent();
    let reach = w.hypot(h) / 2.0;
    let Some(mut around) = Aabb::around(e.axis.iter().copied()) else {
        return;
    };
    for k in 0..3 {
        around.min[k] -= reach;
        around.max[k] += reach;
    }
    if around.overlaps(&b) {
        return;
    }
    cx.push(
        Diagnostic::warning(
            codes::EXCAVATION_OUTSIDE,
            format!("{} `{}` lies outside the bounds", block.kind.text(), e.name),
        )
        .primary(block.name.span, "wholly outside the model's bounds")
        .with_note("it meets no fault and is drawn nowhere"),
    );
}
