//! The parser: pest does the recognising, this module turns pairs into the AST.
//!
//! The file is parsed one top-level item at a time (rule `next_item`). When an
//! item fails, its error is described in words (see [`super::errors`]) and parsing
//! resumes at the next line that starts an item, so that one run reports every
//! broken item, once each. Each pest call sees only the rest of the file and
//! stops after one item, so the work stays linear in the input size.

use pest::iterators::{Pair, Pairs};
use pest::Parser as _;

use super::ast::*;
use super::errors;
use super::fast;
use super::lexer::{self, Tok, TokKind};
use crate::diag::{self, codes, Diagnostic, Span};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/faultline.pest"]
struct FaultParser;

/// Parses a whole `.fault` source into its AST, or returns every syntax error.
///
/// Errors are E0101 (syntax) and E0102 (bad escape in a string), sorted by
/// position. The parser never panics, whatever the input.
pub fn parse(source: &str) -> Result<File, Vec<Diagnostic>> {
    parse_with(source, true)
}

/// [`parse`] with pest alone: what the fast path is checked against.
#[cfg(test)]
pub(super) fn parse_pest_only(source: &str) -> Result<File, Vec<Diagnostic>> {
    parse_with(source, false)
}

/// `fast`: try [`fast::next_item`] on each item before pest.
fn parse_with(source: &str, fast: bool) -> Result<File, Vec<Diagnostic>> {
    // The token view is for error messages and resynchronising only: made at
    // the first error, never on a file that parses.
    let mut toks: Option<Vec<Tok>> = None;
    let mut cx = Cx {
        off: 0,
        diags: Vec::new(),
    };
    let mut items = Vec::new();
    let mut pos = 0;
    while pos <= source.len() {
        if fast {
            match fast::next_item(source, pos) {
                fast::Next::Item(item, end) => {
                    items.push(item);
                    pos = end;
                    continue;
                }
                fast::Next::End => break,
                fast::Next::Unsure => {}
            }
        }
        let rest = source.get(pos..).unwrap_or("");
        match FaultParser::parse(Rule::next_item, rest) {
            Ok(pairs) => {
                cx.off = pos;
                match cx.next_item(pairs) {
                    Ok(Some((item, end))) if end > pos => {
                        items.push(item);
                        pos = end;
                    }
                    Ok(_) => break,
                    Err(bug) => {
                        cx.diags.push(bug.into_diagnostic());
                        break;
                    }
                }
            }
            Err(err) => {
                let at = pos + error_offset(&err);
                let toks = toks.get_or_insert_with(|| lexer::tokenize(source));
                cx.diags
                    .push(errors::describe(source, toks, pos, at, &positives(&err)));
                match errors::resync(source, toks, pos, at) {
                    Some(next) => pos = next,
                    None => break,
                }
            }
        }
    }
    if cx.diags.is_empty() {
        Ok(File {
            items,
            comments: comments(source),
        })
    } else {
        diag::sort(&mut cx.diags);
        Err(cx.diags)
    }
}

fn error_offset(err: &pest::error::Error<Rule>) -> usize {
    match err.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    }
}

fn positives(err: &pest::error::Error<Rule>) -> Vec<Rule> {
    match &err.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => positives.clone(),
        pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
    }
}

/// Every comment the lexer sees, in source order.
fn comments(source: &str) -> Vec<Comment> {
    lexer::Tokens::new(source)
        .filter(|t| t.is_comment())
        .map(|t| Comment {
            span: t.span,
            text: t.text(source).to_string(),
            kind: if t.kind == TokKind::LineComment {
                CommentKind::Line
            } else {
                CommentKind::Block
            },
        })
        .collect()
}

/// A pair that does not have the shape the grammar promises: a bug in this
/// module, reported as a diagnostic rather than a panic.
#[derive(Debug)]
pub(super) struct Bug {
    span: Span,
    what: &'static str,
}

impl Bug {
    fn into_diagnostic(self) -> Diagnostic {
        Diagnostic::error(
            codes::SYNTAX,
            format!("internal parser error: {}", self.what),
        )
        .primary(self.span, "while reading this")
        .with_note("this is a bug in faultline, please report it")
    }
}

type R<T> = Result<T, Bug>;

/// The conversion context: the offset of the current pest input in the file, and
/// the diagnostics found while converting (bad escapes).
struct Cx {
    off: usize,
    diags: Vec<Diagnostic>,
}

/// The next child of `it` with rule `rule` (skipping punctuation and keywords).
fn take<'i>(it: &mut Pairs<'i, Rule>, rule: Rule, at: Span) -> R<Pair<'i, Rule>> {
    it.find(|p| p.as_rule() == rule).ok_or(Bug {
        span: at,
        what: "a child rule is missing",
    })
}

fn first(p: Pair<'_, Rule>, at: Span) -> R<Pair<'_, Rule>> {
    p.into_inner().next().ok_or(Bug {
        span: at,
        what: "an empty rule",
    })
}

impl Cx {
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        Span::new(self.off + s.start(), self.off + s.end())
    }

    fn bug(&self, p: &Pair<'_, Rule>, what: &'static str) -> Bug {
        Bug {
            span: self.span(p),
            what,
        }
    }

    /// The item of a `next_item` match and the file offset where it ends, or
    /// `None` at the end of the input.
    fn next_item(&mut self, mut pairs: Pairs<'_, Rule>) -> R<Option<(Item, usize)>> {
        let Some(top) = pairs.next() else {
            return Ok(None);
        };
        let Some(item) = top.into_inner().find(|p| p.as_rule() == Rule::item) else {
            return Ok(None);
        };
        let span = self.span(&item);
        let inner = first(item, span)?;
        let parsed = match inner.as_rule() {
            Rule::model_item => Item::Model(self.model(inner)?),
            Rule::fault_item => Item::Fault(self.fault(inner)?),
            Rule::profile_item => Item::Profile(self.profile(inner)?),
            Rule::relation => Item::Relation(self.relation(inner)?),
            Rule::excavation_item => {
                Item::Excavation(self.excavation(inner, ExcavationKeyword::Excavation)?)
            }
            Rule::tunnel_item => {
                Item::Excavation(self.excavation(inner, ExcavationKeyword::Tunnel)?)
            }
            _ => return Err(self.bug(&inner, "unknown item")),
        };
        Ok(Some((parsed, span.end)))
    }

    fn model(&mut self, p: Pair<'_, Rule>) -> R<ModelBlock> {
        let span = self.span(&p);
        let mut keyword = span;
        let mut name = None;
        let mut props = Vec::new();
        for c in p.into_inner() {
            match c.as_rule() {
                Rule::kw_model => keyword = self.span(&c),
                Rule::string => name = Some(self.string(c)),
                Rule::model_prop => props.push(self.model_prop(c)?),
                _ => {}
            }
        }
        Ok(ModelBlock {
            name,
            props,
            keyword,
            span,
        })
    }

    fn model_prop(&mut self, p: Pair<'_, Rule>) -> R<ModelProp> {
        let stmt = first(p, self.off_span())?;
        let span = self.span(&stmt);
        let rule = stmt.as_rule();
        let mut it = stmt.into_inner();
        let kind = match rule {
            Rule::units_stmt => ModelPropKind::Units(self.ident(take(&mut it, Rule::ident, span)?)),
            Rule::crs_stmt => ModelPropKind::Crs(self.string(take(&mut it, Rule::string, span)?)),
            Rule::bounds_stmt => {
                let a = self.point3(take(&mut it, Rule::point3, span)?)?;
                let b = self.point3(take(&mut it, Rule::point3, span)?)?;
                ModelPropKind::Bounds(a, b)
            }
            Rule::resolution_stmt => {
                ModelPropKind::Resolution(self.pair(take(&mut it, Rule::pair, span)?)?)
            }
            Rule::spacing_stmt => {
                ModelPropKind::Spacing(self.spacing(take(&mut it, Rule::spacing, span)?)?)
            }
            Rule::tolerance_stmt => {
                ModelPropKind::Tolerance(self.number(take(&mut it, Rule::number, span)?))
            }
            Rule::origin_stmt => {
                ModelPropKind::Origin(self.point3(take(&mut it, Rule::point3, span)?)?)
            }
            _ => {
                return Err(Bug {
                    span,
                    what: "unknown model property",
                })
            }
        };
        Ok(ModelProp { kind, span })
    }

    /// A placeholder span for bugs found before any pair has a span.
    fn off_span(&self) -> Span {
        Span::new(self.off, self.off)
    }

    fn fault(&mut self, p: Pair<'_, Rule>) -> R<FaultBlock> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let keyword = self.span(&take(&mut it, Rule::kw_fault, span)?);
        let name = self.ident(take(&mut it, Rule::ident, span)?);
        let mut props = Vec::new();
        for c in it.filter(|c| c.as_rule() == Rule::fault_prop) {
            props.push(self.fault_prop(c)?);
        }
        Ok(FaultBlock {
            name,
            props,
            keyword,
            span,
        })
    }

    fn fault_prop(&mut self, p: Pair<'_, Rule>) -> R<FaultProp> {
        let stmt = first(p, self.off_span())?;
        let span = self.span(&stmt);
        let rule = stmt.as_rule();
        let mut it = stmt.into_inner();
        let kind = match rule {
            Rule::label_stmt => {
                FaultPropKind::Label(self.string(take(&mut it, Rule::string, span)?))
            }
            Rule::color_stmt => {
                FaultPropKind::Color(self.string(take(&mut it, Rule::string, span)?))
            }
            Rule::degree_stmt => {
                FaultPropKind::Degree(self.pair(take(&mut it, Rule::pair, span)?)?)
            }
            Rule::resolution_stmt => {
                FaultPropKind::Resolution(self.pair(take(&mut it, Rule::pair, span)?)?)
            }
            Rule::spacing_stmt => {
                FaultPropKind::Spacing(self.spacing(take(&mut it, Rule::spacing, span)?)?)
            }
            Rule::thickness_stmt => {
                FaultPropKind::Thickness(self.number(take(&mut it, Rule::number, span)?))
            }
            Rule::slip_stmt => {
                FaultPropKind::Slip(self.point3(take(&mut it, Rule::point3, span)?)?)
            }
            Rule::control_stmt => FaultPropKind::Control(self.net(span, it)?),
            Rule::through_stmt => FaultPropKind::Through(self.net(span, it)?),
            Rule::knots_stmt => FaultPropKind::Knots(self.knots(span, it)?),
            Rule::points_stmt => FaultPropKind::Data(self.data(DataFormat::Points, span, it)?),
            Rule::sticks_stmt => FaultPropKind::Data(self.data(DataFormat::Sticks, span, it)?),
            Rule::tsurf_stmt => FaultPropKind::Data(self.data(DataFormat::Tsurf, span, it)?),
            Rule::trace_stmt => FaultPropKind::Data(self.trace(span, it)?),
            Rule::strokes_stmt => {
                let net = self.net(span, it)?;
                FaultPropKind::Data(Data {
                    format: DataFormat::Strokes,
                    keyword: net.keyword,
                    span,
                    body: DataBody::Strokes(net),
                })
            }
            Rule::fit_stmt => FaultPropKind::Fit(self.pair(take(&mut it, Rule::pair, span)?)?),
            Rule::sigma_stmt => {
                FaultPropKind::Sigma(self.number(take(&mut it, Rule::number, span)?))
            }
            Rule::select_stmt => {
                FaultPropKind::Select(self.string(take(&mut it, Rule::string, span)?))
            }
            Rule::extent_stmt => FaultPropKind::Extent(self.extent(it, span)?),
            _ => {
                return Err(Bug {
                    span,
                    what: "unknown fault property",
                })
            }
        };
        Ok(FaultProp { kind, span })
    }

    /// `control { rows }` / `through { rows }`; `span` is the whole statement.
    fn net(&mut self, span: Span, mut it: Pairs<'_, Rule>) -> R<Net> {
        let keyword = self.span(&it.next().ok_or(Bug {
            span,
            what: "net keyword",
        })?);
        let body = take(&mut it, Rule::net, span)?;
        let mut rows = Vec::new();
        for row in body.into_inner().filter(|c| c.as_rule() == Rule::net_row) {
            let row_span = self.span(&row);
            let mut points = Vec::new();
            for np in row.into_inner().filter(|c| c.as_rule() == Rule::net_point) {
                points.push(self.net_point(np)?);
            }
            rows.push(NetRow {
                points,
                span: row_span,
            });
        }
        Ok(Net {
            rows,
            keyword,
            span,
        })
    }

    /// `points { ... }` or `<format> "file";`; `span` is the whole statement.
    fn data(&mut self, format: DataFormat, span: Span, mut it: Pairs<'_, Rule>) -> R<Data> {
        let keyword = self.span(&it.next().ok_or(Bug {
            span,
            what: "data keyword",
        })?);
        let next = it.next().ok_or(Bug {
            span,
            what: "data body",
        })?;
        let body = match next.as_rule() {
            Rule::point_set => {
                let mut points = Vec::new();
                for np in next.into_inner().filter(|c| c.as_rule() == Rule::net_point) {
                    points.push(self.net_point(np)?);
                }
                DataBody::Inline(points)
            }
            _ => DataBody::File(self.string(next)),
        };
        Ok(Data {
            format,
            body,
            keyword,
            span,
        })
    }

    /// `trace { points } dip a dipdir b to z;`; `span` is the whole statement.
    fn trace(&mut self, span: Span, mut it: Pairs<'_, Rule>) -> R<Data> {
        let keyword = self.span(&take(&mut it, Rule::kw_trace, span)?);
        let set = take(&mut it, Rule::trace_set, span)?;
        let set_span = self.span(&set);
        let mut points = Vec::new();
        for tp in set
            .into_inner()
            .filter(|c| c.as_rule() == Rule::trace_point)
        {
            let p = first(tp, span)?;
            points.push(match p.as_rule() {
                Rule::point3 => TracePoint::At(self.point3(p)?),
                _ => TracePoint::Map(self.point2(p)?),
            });
        }
        let mut numbers = it.filter(|c| c.as_rule() == Rule::number);
        let mut next = || {
            numbers.next().ok_or(Bug {
                span,
                what: "trace number",
            })
        };
        let (dip, dipdir, to) = (next()?, next()?, next()?);
        let trace = Trace {
            points,
            set: set_span,
            dip: self.number(dip),
            dipdir: self.number(dipdir),
            to: self.number(to),
        };
        Ok(Data {
            format: DataFormat::Trace,
            body: DataBody::Trace(trace),
            keyword,
            span,
        })
    }

    fn net_point(&mut self, p: Pair<'_, Rule>) -> R<NetPoint> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let point = self.point3(take(&mut it, Rule::point3, span)?)?;
        let weight = match it.find(|c| c.as_rule() == Rule::weight) {
            Some(w) => Some(self.number(take(&mut w.into_inner(), Rule::number, span)?)),
            None => None,
        };
        Ok(NetPoint {
            point,
            weight,
            span,
        })
    }

    fn knots(&mut self, span: Span, mut it: Pairs<'_, Rule>) -> R<Knots> {
        let dir = take(&mut it, Rule::knot_dir, span)?;
        let direction = if dir.as_str().starts_with('u') {
            Direction::U
        } else {
            Direction::V
        };
        let direction_span = self.span(&dir);
        let values = it
            .filter(|c| c.as_rule() == Rule::number)
            .map(|c| self.number(c))
            .collect();
        Ok(Knots {
            direction,
            direction_span,
            values,
        })
    }

    fn relation(&mut self, p: Pair<'_, Rule>) -> R<Relation> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let younger = self.ident(take(&mut it, Rule::ident, span)?);
        let tail = it.next().ok_or(Bug {
            span,
            what: "relation verb",
        })?;
        let tail_rule = tail.as_rule();
        let mut parts = tail.into_inner();
        let verb = self.span(&parts.next().ok_or(Bug {
            span,
            what: "relation verb",
        })?);
        let older = self.ident(take(&mut parts, Rule::ident, span)?);
        let kind = match tail_rule {
            Rule::cuts_rel => self.cuts(parts)?,
            Rule::abuts_rel => match parts.find(|c| c.as_rule() == Rule::kw_extend) {
                Some(kw) => RelationKind::AbutsExtend(self.span(&kw)),
                None => RelationKind::Abuts,
            },
            Rule::after_rel => RelationKind::After,
            _ => {
                return Err(Bug {
                    span,
                    what: "unknown relation",
                })
            }
        };
        Ok(Relation {
            younger,
            kind,
            verb,
            older,
            span,
        })
    }

    /// The optional `small`/`large` and `slip (..)` after `Y cuts X`.
    fn cuts(&mut self, parts: Pairs<'_, Rule>) -> R<RelationKind> {
        let mut mode = None;
        let mut slip = None;
        for c in parts {
            let span = self.span(&c);
            match c.as_rule() {
                Rule::cut_mode => {
                    let m = if c.as_str() == "small" {
                        CutMode::Small
                    } else {
                        CutMode::Large
                    };
                    mode = Some((m, span));
                }
                Rule::rel_slip => {
                    slip = Some(self.point3(take(&mut c.into_inner(), Rule::point3, span)?)?)
                }
                _ => {}
            }
        }
        Ok(RelationKind::Cuts { mode, slip })
    }

    /// `excavation NAME { .. }` or `tunnel NAME { .. }`.
    fn excavation(&mut self, p: Pair<'_, Rule>, kind: ExcavationKeyword) -> R<ExcavationBlock> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let kw_rule = match kind {
            ExcavationKeyword::Excavation => Rule::kw_excavation,
            ExcavationKeyword::Tunnel => Rule::kw_tunnel,
        };
        let keyword = self.span(&take(&mut it, kw_rule, span)?);
        let name = self.ident(take(&mut it, Rule::ident, span)?);
        let mut props = Vec::new();
        for c in it.filter(|c| matches!(c.as_rule(), Rule::excavation_prop | Rule::tunnel_prop)) {
            props.push(self.excavation_prop(c)?);
        }
        Ok(ExcavationBlock {
            kind,
            name,
            props,
            keyword,
            span,
        })
    }

    fn excavation_prop(&mut self, p: Pair<'_, Rule>) -> R<ExcavationProp> {
        let stmt = first(p, self.off_span())?;
        let span = self.span(&stmt);
        let rule = stmt.as_rule();
        let mut it = stmt.into_inner();
        let kind = match rule {
            Rule::label_stmt => {
                ExcavationPropKind::Label(self.string(take(&mut it, Rule::string, span)?))
            }
            Rule::color_stmt => {
                ExcavationPropKind::Color(self.string(take(&mut it, Rule::string, span)?))
            }
            Rule::box_stmt => {
                let centre = self.point3(take(&mut it, Rule::point3, span)?)?;
                let size = self.point3(take(&mut it, Rule::point3, span)?)?;
                let azimuth = match it.find(|c| c.as_rule() == Rule::azimuth) {
                    Some(a) => Some(self.number(take(&mut a.into_inner(), Rule::number, span)?)),
                    None => None,
                };
                ExcavationPropKind::Box(Box::new(BoxLit {
                    centre,
                    size,
                    azimuth,
                }))
            }
            Rule::axis_stmt => {
                let keyword = self.span(&take(&mut it, Rule::kw_axis, span)?);
                let body = take(&mut it, Rule::axis_points, span)?;
                let mut points = Vec::new();
                for q in body.into_inner().filter(|c| c.as_rule() == Rule::point3) {
                    points.push(self.point3(q)?);
                }
                ExcavationPropKind::Axis { points, keyword }
            }
            Rule::shape_stmt => {
                let shape = first(take(&mut it, Rule::shape, span)?, span)?;
                let shape_rule = shape.as_rule();
                let mut parts = shape.into_inner();
                ExcavationPropKind::Section(match shape_rule {
                    Rule::circle_shape => {
                        ShapeLit::Circle(self.number(take(&mut parts, Rule::number, span)?))
                    }
                    Rule::horseshoe_shape => {
                        ShapeLit::Horseshoe(self.pair(take(&mut parts, Rule::pair, span)?)?)
                    }
                    _ => ShapeLit::Rectangle(self.pair(take(&mut parts, Rule::pair, span)?)?),
                })
            }
            _ => {
                return Err(Bug {
                    span,
                    what: "unknown excavation property",
                })
            }
        };
        Ok(ExcavationProp { kind, span })
    }

    fn profile(&mut self, p: Pair<'_, Rule>) -> R<ProfileBlock> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let keyword = self.span(&take(&mut it, Rule::kw_profile, span)?);
        let name = self.ident(take(&mut it, Rule::ident, span)?);
        let mut props = Vec::new();
        for c in it.filter(|c| c.as_rule() == Rule::profile_prop) {
            let stmt = first(c, span)?;
            let stmt_span = self.span(&stmt);
            let rule = stmt.as_rule();
            let mut parts = stmt.into_inner();
            let kind = if rule == Rule::elevation_stmt {
                ProfilePropKind::Elevation(self.number(take(&mut parts, Rule::number, span)?))
            } else if rule == Rule::exaggeration_stmt {
                ProfilePropKind::Exaggeration(self.number(take(&mut parts, Rule::number, span)?))
            } else {
                let a = self.point2(take(&mut parts, Rule::point2, span)?)?;
                let b = self.point2(take(&mut parts, Rule::point2, span)?)?;
                ProfilePropKind::Section(a, b)
            };
            props.push(ProfileProp {
                kind,
                span: stmt_span,
            });
        }
        Ok(ProfileBlock {
            name,
            props,
            keyword,
            span,
        })
    }

    fn numbers<const N: usize>(&self, p: Pair<'_, Rule>) -> R<[Number; N]> {
        let span = self.span(&p);
        let nums: Vec<Number> = p
            .into_inner()
            .filter(|c| c.as_rule() == Rule::number)
            .map(|c| self.number(c))
            .collect();
        nums.try_into().map_err(|_| Bug {
            span,
            what: "wrong number of coordinates",
        })
    }

    fn point3(&self, p: Pair<'_, Rule>) -> R<Point3> {
        let span = self.span(&p);
        let [x, y, z] = self.numbers::<3>(p)?;
        Ok(Point3 { x, y, z, span })
    }

    fn point2(&self, p: Pair<'_, Rule>) -> R<Point2> {
        let span = self.span(&p);
        let [x, y] = self.numbers::<2>(p)?;
        Ok(Point2 { x, y, span })
    }

    fn pair(&self, p: Pair<'_, Rule>) -> R<Pair_> {
        let span = self.span(&p);
        let [u, v] = self.numbers::<2>(p)?;
        Ok(Pair_ { u, v, span })
    }

    /// `250 m`: a number and its unit.
    fn spacing(&self, p: Pair<'_, Rule>) -> R<Spacing> {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let value = self.number(take(&mut it, Rule::number, span)?);
        let unit = self.ident(take(&mut it, Rule::length_unit, span)?);
        Ok(Spacing { value, unit, span })
    }

    /// `extent hull NUMBER?;` or `extent full;`, after the keyword.
    fn extent(&self, mut it: Pairs<'_, Rule>, at: Span) -> R<Extent> {
        let keyword = self.span(&take(&mut it, Rule::kw_extent, at)?);
        let kind = it.find(|c| matches!(c.as_rule(), Rule::extent_hull | Rule::kw_full));
        let kind = kind.ok_or(Bug {
            span: at,
            what: "an extent without hull or full",
        })?;
        if kind.as_rule() == Rule::kw_full {
            return Ok(Extent {
                keyword,
                kind: ExtentKind::Full,
                kind_span: self.span(&kind),
            });
        }
        let mut inner = kind.into_inner();
        let kind_span = self.span(&take(&mut inner, Rule::kw_hull, at)?);
        let margin = inner
            .find(|c| c.as_rule() == Rule::number)
            .map(|n| self.number(n));
        Ok(Extent {
            keyword,
            kind: ExtentKind::Hull(margin),
            kind_span,
        })
    }

    fn number(&self, p: Pair<'_, Rule>) -> Number {
        let text = p.as_str().to_string();
        // The grammar only admits valid float syntax; NaN is a defensive fallback
        // that the model stage reports as not finite.
        let value = text.parse::<f64>().unwrap_or(f64::NAN);
        Number {
            value,
            text,
            span: self.span(&p),
        }
    }

    fn ident(&self, p: Pair<'_, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }

    /// Unescapes `\"` and `\\`; any other escape is E0102 on the escape's span.
    fn string(&mut self, p: Pair<'_, Rule>) -> StrLit {
        let span = self.span(&p);
        let raw = p.as_str();
        let body = raw.get(1..raw.len().saturating_sub(1)).unwrap_or("");
        let mut value = String::with_capacity(body.len());
        let mut chars = body.char_indices();
        while let Some((i, c)) = chars.next() {
            if c != '\\' {
                value.push(c);
                continue;
            }
            match chars.next() {
                Some((_, e @ ('"' | '\\'))) => value.push(e),
                Some((j, e)) => {
                    let start = span.start + 1 + i;
                    let end = span.start + 1 + j + e.len_utf8();
                    self.diags.push(bad_escape(Span::new(start, end), e));
                    value.push('\\');
                    value.push(e);
                }
                None => value.push('\\'),
            }
        }
        StrLit { value, span }
    }
}

fn bad_escape(span: Span, e: char) -> Diagnostic {
    Diagnostic::error(
        codes::BAD_ESCAPE,
        format!("unknown escape `\\{}` in a string", e.escape_debug()),
    )
    .primary(span, "unknown escape")
    .with_help("the only escapes are `\\\"` and `\\\\`; write a backslash as `\\\\`")
}

/// `ast::Pair` under another name, because `pest::iterators::Pair` is in scope.
type Pair_ = super::ast::Pair;
