//! Lowering: AST -> checked [`Model`], collecting every diagnostic on the way.
//!
//! Lowering never stops at the first problem. An invalid value is reported and
//! replaced by its default, so that later checks (relations, the precedence
//! graph) still run and the user sees all errors at once. A model that comes
//! with errors is for checking only; nothing is ever built from it.

use std::collections::BTreeMap;

use super::fault::lower_fault;
use super::{
    Aabb, CutMode, FaultId, Frame, Model, Profile, ProfileKind, Relation, RelationKind, SourceMap,
    Units, EXAGGERATION_RANGE, MAX_COORDINATE, MAX_TOTAL_SAMPLES, RESOLUTION_RANGE,
};
use crate::diag::{codes, Diagnostic, Span};
use crate::syntax::ast;

/// The checked model and where its parts were written.
#[derive(Clone, Debug, PartialEq)]
pub struct Lowered {
    pub model: Model,
    pub spans: SourceMap,
}

/// Lowers a parsed file. The model is complete enough to check its graph even
/// when the diagnostics hold errors.
pub fn lower(file: &ast::File) -> (Lowered, Vec<Diagnostic>) {
    let (lowered, _, diags) = lower_with(file, crate::input::Sources::default());
    (lowered, diags)
}

/// Like [`lower`], with the input files the model names already read (see
/// [`crate::input::Sources`]); also returns what the data fits gave.
pub fn lower_with(
    file: &ast::File,
    sources: crate::input::Sources,
) -> (Lowered, super::Inputs, Vec<Diagnostic>) {
    let mut cx = Cx {
        sources,
        ..Cx::default()
    };
    let frame = cx.frame(file);
    let faults = cx.faults(file, &frame);
    let names: BTreeMap<&str, FaultId> = faults
        .iter()
        .enumerate()
        .map(|(i, (f, _))| (f.name.as_str(), FaultId(i as u32)))
        .collect();
    let relations = cx.relations(file, &names, &faults);
    let bounds = frame.bounds.or_else(|| net_bounds(&faults));
    let profiles = cx.profiles(file, bounds);
    let excavations = super::excavation::lower_excavations(&mut cx, file, bounds);
    cx.sample_cap(file, &faults);
    let spans = SourceMap {
        faults: faults.iter().map(|(_, s)| *s).collect(),
        relations: relations.iter().map(|(_, s)| *s).collect(),
        profiles: profiles.iter().map(|(_, s)| *s).collect(),
        origin: origin_span(file),
        excavations: excavations.iter().map(|(_, s)| *s).collect(),
    };
    let model = Model {
        frame,
        faults: faults.into_iter().map(|(f, _)| f).collect(),
        relations: relations.into_iter().map(|(r, _)| r).collect(),
        profiles: profiles.into_iter().map(|(p, _)| p).collect(),
        excavations: excavations.into_iter().map(|(e, _)| e).collect(),
    };
    let mut inputs = std::mem::take(&mut cx.inputs);
    inputs.files.sort_by(|a, b| a.path.cmp(&b.path));
    inputs.fits.sort_by(|a, b| a.fault.cmp(&b.fault));
    (Lowered { model, spans }, inputs, cx.diags)
}

/// [`SourceMap::origin`]: the first `model` block's `origin` statement, else
/// its `bounds`, else its keyword.
fn origin_span(file: &ast::File) -> Option<Span> {
    let block = file.items.iter().find_map(|i| match i {
        ast::Item::Model(m) => Some(m),
        _ => None,
    })?;
    let find = |origin: bool| {
        block.props.iter().find_map(|p| match p.kind {
            ast::ModelPropKind::Origin(_) if origin => Some(p.span),
            ast::ModelPropKind::Bounds(..) if !origin => Some(p.span),
            _ => None,
        })
    };
    Some(find(true).or(find(false)).unwrap_or(block.keyword))
}

/// The bounding box of every net point: the default clip box, and what profiles
/// are compared with when the model gives no bounds.
fn net_bounds(faults: &[(super::Fault, Span)]) -> Option<Aabb> {
    Aabb::around(
        faults
            .iter()
            .flat_map(|(f, _)| f.net.grid().points.iter().copied()),
    )
}

/// The lowering context: the diagnostics collected so far.
#[derive(Default)]
pub(super) struct Cx {
    pub(super) diags: Vec<Diagnostic>,
    /// Input files named by the model, read beforehand.
    pub(super) sources: crate::input::Sources,
    /// Hashes and fits of the data, for [`crate::Checked`].
    pub(super) inputs: super::Inputs,
    /// The model's `resolution 250 m;` statement, when it has one.
    pub(super) model_spacing: Option<Span>,
    /// The one error for faults too long for the model's spacing: its
    /// index in `diags` and the finest spacing its help gives.
    pub(super) model_spacing_error: Option<(usize, f64)>,
    /// While faults are rehearsed (see [`Cx::fit_ahead`]): the fits their
    /// data ask for, in declaration order, instead of fitting them.
    pub(super) rehearsal: Option<Vec<super::data::FitJob>>,
    /// The fits made ahead, in parallel, that the faults' lowering takes.
    pub(super) fitted_ahead: Vec<super::data::FitJob>,
}

impl Cx {
    pub(super) fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// A finite number, or 0 after an error.
    pub(super) fn number(&mut self, n: &ast::Number) -> f64 {
        if n.value.is_finite() {
            n.value
        } else {
            self.push(
                Diagnostic::error(codes::NOT_FINITE, "number is not finite")
                    .primary(
                        n.span,
                        format!("`{}` does not fit in a 64-bit float", n.text),
                    )
                    .with_note(format!(
                        "numbers must lie within ±{MAX_COORDINATE:e} to be useful as coordinates"
                    )),
            );
            0.0
        }
    }

    /// A finite coordinate of at most [`MAX_COORDINATE`] in magnitude.
    pub(super) fn coordinate(&mut self, n: &ast::Number) -> f64 {
        let v = self.number(n);
        if v.abs() > MAX_COORDINATE {
            self.push(
                Diagnostic::error(codes::NUMBER_RANGE, "coordinate out of range")
                    .primary(
                        n.span,
                        format!("`{}` is beyond ±{MAX_COORDINATE:e}", n.text),
                    )
                    .with_help("coordinates are model units; world coordinates up to 1e9 work"),
            );
            return 0.0;
        }
        v
    }

    pub(super) fn point(&mut self, p: &ast::Point3) -> [f64; 3] {
        [
            self.coordinate(&p.x),
            self.coordinate(&p.y),
            self.coordinate(&p.z),
        ]
    }

    /// A whole number in `range`, or `None` after an error with `code`.
    pub(super) fn whole(
        &mut self,
        n: &ast::Number,
        range: std::ops::RangeInclusive<u64>,
        code: &'static str,
        what: &str,
    ) -> Option<u64> {
        let v = self.number(n);
        let ok = v.fract() == 0.0 && v >= *range.start() as f64 && v <= *range.end() as f64;
        if ok {
            return Some(v as u64);
        }
        self.push(
            Diagnostic::error(code, format!("{what} out of range"))
                .primary(
                    n.span,
                    format!(
                        "{what} must be a whole number from {} to {}",
                        range.start(),
                        range.end()
                    ),
                )
                .with_note(format!("found `{}`", n.text)),
        );
        None
    }

    /// `u x v` whole numbers in the resolution range. One error per pair,
    /// naming both values when both are out of range.
    pub(super) fn resolution(&mut self, pair: &ast::Pair) -> Option<(u32, u32)> {
        let fits = |v: f64| {
            v.fract() == 0.0
                && v >= *RESOLUTION_RANGE.start() as f64
                && v <= *RESOLUTION_RANGE.end() as f64
        };
        let (u, v) = (self.number(&pair.u), self.number(&pair.v));
        let bad: Vec<(&ast::Number, &str)> = [(&pair.u, u, "u"), (&pair.v, v, "v")]
            .into_iter()
            .filter(|&(_, value, _)| !fits(value))
            .map(|(n, _, dir)| (n, dir))
            .collect();
        let Some(&(first, _)) = bad.first() else {
            return Some((u as u32, v as u32));
        };
        let rule = format!(
            "resolution must be a whole number from {} to {}",
            RESOLUTION_RANGE.start(),
            RESOLUTION_RANGE.end()
        );
        let found: Vec<String> = bad
            .iter()
            .map(|(n, dir)| format!("`{}` in {dir}", n.text))
            .collect();
        let mut d = Diagnostic::error(codes::RESOLUTION_RANGE, "resolution out of range")
            .primary(first.span, rule)
            .with_note(format!("found {}", found.join(" and ")));
        if let Some(&(second, _)) = bad.get(1) {
            d = d.secondary(second.span, "out of range too");
        }
        self.push(d);
        None
    }

    /// Reports a property given twice; true the first time.
    pub(super) fn first_time(
        &mut self,
        seen: &mut BTreeMap<&'static str, Span>,
        key: &'static str,
        span: Span,
    ) -> bool {
        if let Some(&first) = seen.get(key) {
            self.push(
                Diagnostic::error(codes::DUPLICATE_PROPERTY, format!("`{key}` is given twice"))
                    .primary(span, "given again here")
                    .secondary(first, "first given here")
                    .with_help(format!("remove one of the `{key}` statements")),
            );
            return false;
        }
        seen.insert(key, span);
        true
    }

    /// The frame from the (first) `model` block, defaults elsewhere.
    fn frame(&mut self, file: &ast::File) -> Frame {
        let mut blocks = file.items.iter().filter_map(|i| match i {
            ast::Item::Model(m) => Some(m),
            _ => None,
        });
        let Some(first) = blocks.next() else {
            return Frame::default();
        };
        for extra in blocks {
            self.push(
                Diagnostic::error(codes::DUPLICATE_MODEL, "more than one `model` item")
                    .primary(extra.keyword, "second `model` here")
                    .secondary(first.keyword, "first `model` here")
                    .with_help("merge the two blocks into one"),
            );
        }
        self.model_block(first)
    }

    fn model_block(&mut self, block: &ast::ModelBlock) -> Frame {
        let mut frame = Frame {
            name: block.name.as_ref().map(|s| s.value.clone()),
            ..Frame::default()
        };
        let mut seen = BTreeMap::new();
        // Checked once the units are known, wherever `units` is written.
        let mut spacing = None;
        for prop in &block.props {
            use ast::ModelPropKind as K;
            let key = match &prop.kind {
                K::Units(_) => "units",
                K::Crs(_) => "crs",
                K::Bounds(..) => "bounds",
                K::Resolution(_) | K::Spacing(_) => "resolution",
                K::Tolerance(_) => "tolerance",
                K::Origin(_) => "origin",
            };
            if !self.first_time(&mut seen, key, prop.span) {
                continue;
            }
            match &prop.kind {
                K::Units(id) => frame.units = self.units(id),
                K::Crs(s) => frame.crs = Some(s.value.clone()),
                K::Bounds(a, b) => frame.bounds = self.bounds(a, b, prop.span),
                K::Resolution(p) => {
                    if let Some(r) = self.resolution(p) {
                        frame.resolution = r;
                    }
                }
                K::Spacing(s) => {
                    self.model_spacing = Some(prop.span);
                    spacing = Some(s);
                }
                K::Tolerance(n) => frame.tolerance = self.tolerance(n, frame.tolerance),
                K::Origin(p) => frame.origin = Some(self.point(p)),
            }
        }
        frame.spacing = spacing.and_then(|s| self.spacing(s, &frame));
        frame
    }

    fn units(&mut self, id: &ast::Ident) -> Units {
        match id.name.as_str() {
            "m" => Units::Metres,
            "ft" => Units::Feet,
            other => {
                let help = match other {
                    "metre" | "metres" | "meter" | "meters" => "write `m`",
                    "feet" | "foot" => "write `ft`",
                    _ => "write `m` or `ft`",
                };
                self.push(
                    Diagnostic::error(codes::UNKNOWN_UNITS, format!("unknown units `{other}`"))
                        .primary(id.span, "expected `m` or `ft`")
                        .with_help(help),
                );
                Units::Metres
            }
        }
    }

    fn bounds(&mut self, a: &ast::Point3, b: &ast::Point3, span: Span) -> Option<Aabb> {
        let (min, max) = (self.point(a), self.point(b));
        let axes: Vec<&str> = ["x", "y", "z"]
            .into_iter()
            .enumerate()
            .filter(|&(k, _)| min[k] >= max[k])
            .map(|(_, n)| n)
            .collect();
        if axes.is_empty() {
            return Some(Aabb { min, max });
        }
        self.push(
            Diagnostic::error(codes::EMPTY_BOUNDS, "bounds are empty")
                .primary(span, format!("min is not below max in {}", axes.join(", ")))
                .secondary(a.span, "min corner")
                .secondary(b.span, "max corner")
                .with_help("write the min corner first: `bounds (xmin, ymin, zmin) to (xmax, ymax, zmax);`"),
        );
        None
    }

    fn tolerance(&mut self, n: &ast::Number, default: f64) -> f64 {
        let v = self.number(n);
        if v > 0.0 {
            return v;
        }
        if n.value.is_finite() {
            self.push(
                Diagnostic::error(codes::TOLERANCE_RANGE, "tolerance must be positive")
                    .primary(n.span, format!("`{}` is not > 0", n.text))
                    .with_note(
                        "the tolerance is the geometric precision in model units, e.g. 0.001",
                    ),
            );
        }
        default
    }

    /// All faults, duplicates dropped (after an error), sorted by name.
    fn faults(&mut self, file: &ast::File, frame: &Frame) -> Vec<(super::Fault, Span)> {
        self.fit_ahead(file, frame);
        let mut by_name: BTreeMap<&str, (super::Fault, Span)> = BTreeMap::new();
        for item in &file.items {
            let ast::Item::Fault(block) = item else {
                continue;
            };
            if let Some((_, first)) = by_name.get(block.name.name.as_str()) {
                self.push(
                    Diagnostic::error(
                        codes::DUPLICATE_FAULT,
                        format!("fault `{}` is declared twice", block.name.name),
                    )
                    .primary(block.name.span, "declared again here")
                    .secondary(*first, "first declared here")
                    .with_help("rename one of them; fault names are unique"),
                );
                continue;
            }
            let fault = lower_fault(self, block, frame);
            by_name.insert(&block.name.name, (fault, block.name.span));
        }
        by_name.into_values().collect()
    }

    /// Fitting data is most of lowering's time, and each fault's fit is
    /// independent of the others': the faults are lowered once as a
    /// rehearsal that only gathers the fits their data ask for (everything
    /// it reports or records is then dropped), the fits are made in
    /// parallel, and the lowering proper takes each result in declaration
    /// order. A fit is a function of its points and options alone, so the
    /// model and its diagnostics are those of fitting one by one.
    fn fit_ahead(&mut self, file: &ast::File, frame: &Frame) {
        use rayon::prelude::*;
        let kept = (
            self.diags.len(),
            self.inputs.clone(),
            self.model_spacing_error,
        );
        self.rehearsal = Some(Vec::new());
        for item in &file.items {
            if let ast::Item::Fault(block) = item {
                lower_fault(self, block, frame);
            }
        }
        let jobs = self.rehearsal.take().unwrap_or_default();
        self.diags.truncate(kept.0);
        (self.inputs, self.model_spacing_error) = (kept.1, kept.2);
        if jobs.len() < 2 {
            return;
        }
        self.fitted_ahead = jobs.into_par_iter().map(|job| job.done()).collect();
    }

    /// All relations that resolve, sorted by (younger, older).
    fn relations(
        &mut self,
        file: &ast::File,
        names: &BTreeMap<&str, FaultId>,
        faults: &[(super::Fault, Span)],
    ) -> Vec<(Relation, Span)> {
        let mut pairs: BTreeMap<(FaultId, FaultId), Span> = BTreeMap::new();
        let mut out = Vec::new();
        for item in &file.items {
            let ast::Item::Relation(rel) = item else {
                continue;
            };
            let younger = self.resolve(&rel.younger, names, faults);
            let older = self.resolve(&rel.older, names, faults);
            let (Some(younger), Some(older)) = (younger, older) else {
                continue;
            };
            if younger == older {
                self.push(
                    Diagnostic::error(codes::SELF_RELATION, "a fault cannot relate to itself")
                        .primary(rel.span, format!("`{}` on both sides", rel.younger.name))
                        .with_help("a relation names the younger fault first and the older second"),
                );
                continue;
            }
            let key = (younger.min(older), younger.max(older));
            if let Some(&first) = pairs.get(&key) {
                self.push(
                    Diagnostic::error(
                        codes::DUPLICATE_RELATION,
                        format!(
                            "`{}` and `{}` are related twice",
                            rel.younger.name, rel.older.name
                        ),
                    )
                    .primary(rel.span, "second relation here")
                    .secondary(first, "first relation here")
                    .with_help("keep one relation per pair of faults"),
                );
                continue;
            }
            pairs.insert(key, rel.span);
            let kind = self.relation_kind(&rel.kind);
            out.push((
                Relation {
                    younger,
                    older,
                    kind,
                    extend: matches!(rel.kind, ast::RelationKind::AbutsExtend(_)),
                },
                rel.span,
            ));
        }
        out.sort_by_key(|(r, _)| (r.younger, r.older));
        out
    }

    fn relation_kind(&mut self, kind: &ast::RelationKind) -> RelationKind {
        match kind {
            ast::RelationKind::Cuts { mode, slip } => RelationKind::Cuts {
                mode: mode.map(|(m, _)| match m {
                    ast::CutMode::Small => CutMode::Small,
                    ast::CutMode::Large => CutMode::Large,
                }),
                slip: slip.as_ref().map(|p| self.point(p)),
            },
            ast::RelationKind::Abuts | ast::RelationKind::AbutsExtend(_) => RelationKind::Abuts,
            ast::RelationKind::After => RelationKind::After,
        }
    }

    /// A fault name used in a relation, with a did-you-mean when unknown.
    fn resolve(
        &mut self,
        id: &ast::Ident,
        names: &BTreeMap<&str, FaultId>,
        faults: &[(super::Fault, Span)],
    ) -> Option<FaultId> {
        if let Some(&f) = names.get(id.name.as_str()) {
            return Some(f);
        }
        let mut d = Diagnostic::error(codes::UNKNOWN_FAULT, format!("unknown fault `{}`", id.name))
            .primary(id.span, "no fault of this name is declared");
        if let Some((name, span)) = closest(&id.name, faults) {
            d = d
                .secondary(span, format!("`{name}` is declared here"))
                .with_help(format!("did you mean `{name}`?"));
        }
        self.push(d);
        None
    }

    /// Profiles, duplicates dropped, sorted by name.
    fn profiles(&mut self, file: &ast::File, bounds: Option<Aabb>) -> Vec<(Profile, Span)> {
        let mut by_name: BTreeMap<&str, (Profile, Span)> = BTreeMap::new();
        for item in &file.items {
            let ast::Item::Profile(block) = item else {
                continue;
            };
            if let Some((_, first)) = by_name.get(block.name.name.as_str()) {
                self.push(
                    Diagnostic::error(
                        codes::DUPLICATE_PROFILE,
                        format!("profile `{}` is declared twice", block.name.name),
                    )
                    .primary(block.name.span, "declared again here")
                    .secondary(*first, "first declared here"),
                );
                continue;
            }
            if let Some(p) = self.profile(block, bounds) {
                by_name.insert(&block.name.name, (p, block.name.span));
            }
        }
        by_name.into_values().collect()
    }

    fn profile(&mut self, block: &ast::ProfileBlock, bounds: Option<Aabb>) -> Option<Profile> {
        let mut seen = BTreeMap::new();
        let mut kind = None;
        let mut first: Option<Span> = None;
        let mut exaggeration: Option<&ast::Number> = None;
        for prop in &block.props {
            let key = match prop.kind {
                ast::ProfilePropKind::Elevation(_) => "elevation",
                ast::ProfilePropKind::Section(..) => "section",
                ast::ProfilePropKind::Exaggeration(_) => "exaggeration",
            };
            if !self.first_time(&mut seen, key, prop.span) {
                continue;
            }
            if let ast::ProfilePropKind::Exaggeration(e) = &prop.kind {
                exaggeration = Some(e);
                continue;
            }
            if let Some(first) = first {
                self.push(
                    Diagnostic::error(
                        codes::PROFILE_KIND,
                        "a profile is either a plan or a section",
                    )
                    .primary(prop.span, "second kind of section here")
                    .secondary(first, "first given here")
                    .with_help("declare a second profile for the other section"),
                );
                continue;
            }
            first = Some(prop.span);
            kind = match &prop.kind {
                ast::ProfilePropKind::Elevation(z) => self.elevation(z, bounds),
                ast::ProfilePropKind::Section(a, b) => self.section(a, b, prop.span, bounds),
                ast::ProfilePropKind::Exaggeration(_) => None,
            };
        }
        if first.is_none() {
            self.push(
                Diagnostic::error(codes::PROFILE_KIND, format!("profile `{}` draws nothing", block.name.name))
                    .primary(block.name.span, "no `elevation` or `section` in this profile")
                    .with_help("add `elevation 135;` for a plan or `section (x0, y0) to (x1, y1);` for a vertical section"),
            );
        }
        let kind = kind?;
        let exaggeration = match exaggeration {
            Some(e) => self.exaggeration(e, &kind)?,
            None => 1.0,
        };
        Some(Profile {
            name: block.name.name.clone(),
            kind,
            exaggeration,
        })
    }

    /// `exaggeration e;`: within [`EXAGGERATION_RANGE`], on a vertical section.
    fn exaggeration(&mut self, e: &ast::Number, kind: &ProfileKind) -> Option<f64> {
        if matches!(kind, ProfileKind::Elevation(_)) {
            self.push(
                Diagnostic::error(codes::EXAGGERATION, "a plan has no vertical exaggeration")
                    .primary(e.span, "exaggeration on a plan")
                    .with_help(
                        "exaggeration stretches the elevation axis of a `section`; remove it here",
                    ),
            );
            return None;
        }
        if !EXAGGERATION_RANGE.contains(&e.value) {
            self.push(
                Diagnostic::error(codes::EXAGGERATION, "vertical exaggeration out of range")
                    .primary(e.span, format!("{} is not within 0.1 to 50", e.text))
                    .with_help("`exaggeration 2;` draws elevations twice the horizontal scale"),
            );
            return None;
        }
        Some(e.value)
    }

    fn elevation(&mut self, z: &ast::Number, bounds: Option<Aabb>) -> Option<ProfileKind> {
        let v = self.coordinate(z);
        if let Some(b) = bounds {
            if v < b.min[2] || v > b.max[2] {
                self.push(
                    Diagnostic::warning(codes::PROFILE_OUTSIDE, "profile lies outside the bounds")
                        .primary(
                            z.span,
                            format!(
                                "elevation {} is outside {} to {}",
                                z.text, b.min[2], b.max[2]
                            ),
                        )
                        .with_note("its section will be empty"),
                );
            }
        }
        Some(ProfileKind::Elevation(v))
    }

    fn section(
        &mut self,
        a: &ast::Point2,
        b: &ast::Point2,
        span: Span,
        bounds: Option<Aabb>,
    ) -> Option<ProfileKind> {
        let from = [self.coordinate(&a.x), self.coordinate(&a.y)];
        let to = [self.coordinate(&b.x), self.coordinate(&b.y)];
        if from == to {
            self.push(
                Diagnostic::error(codes::ZERO_SECTION, "section line has zero length")
                    .primary(span, "both ends are the same point")
                    .with_help("give two different points: `section (x0, y0) to (x1, y1);`"),
            );
            return None;
        }
        if let Some(bx) = bounds {
            for (end, p) in [(a, from), (b, to)] {
                let inside = (0..2).all(|k| p[k] >= bx.min[k] && p[k] <= bx.max[k]);
                if !inside {
                    self.push(
                        Diagnostic::warning(
                            codes::PROFILE_OUTSIDE,
                            "section line leaves the bounds",
                        )
                        .primary(end.span, "this end is outside the bounds in plan")
                        .with_note("the section is drawn only where it crosses the model"),
                    );
                }
            }
        }
        Some(ProfileKind::Section { from, to })
    }

    /// Reports a model whose samples, summed over faults, exceed the cap.
    fn sample_cap(&mut self, file: &ast::File, faults: &[(super::Fault, Span)]) {
        let total: u64 = faults
            .iter()
            .map(|(f, _)| u64::from(f.resolution.0) * u64::from(f.resolution.1))
            .sum();
        if total <= MAX_TOTAL_SAMPLES {
            return;
        }
        let span = file
            .items
            .iter()
            .find_map(|i| match i {
                ast::Item::Model(m) => Some(m.keyword),
                _ => None,
            })
            .or_else(|| faults.iter().map(|(_, s)| *s).next())
            .unwrap_or_default();
        self.push(
            Diagnostic::error(codes::SAMPLE_CAP, "the model asks for too many samples")
                .primary(span, format!("{total} samples in all faults"))
                .with_note(format!(
                    "at most {MAX_TOTAL_SAMPLES} samples (u x v summed over faults) keep a build within memory"
                ))
                .with_help("lower `resolution` in the model or in the finest faults"),
        );
    }
}

/// The declared fault whose name is closest to `name` (edit distance at most a
/// third of its length), ties broken by name.
/// Edit distance with transpositions, so that a swapped pair of digits
/// (`f340` for `f304`, the commonest slip of the keyboard) counts as one edit.
fn closest<'a>(name: &str, faults: &'a [(super::Fault, Span)]) -> Option<(&'a str, Span)> {
    let limit = (name.chars().count() / 3).max(1);
    faults
        .iter()
        .map(|(f, s)| (strsim::osa_distance(name, &f.name), f.name.as_str(), *s))
        .filter(|(d, _, _)| *d <= limit)
        .min_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)))
        .map(|(_, n, s)| (n, s))
}
