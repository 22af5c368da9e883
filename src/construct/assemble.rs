//! The assembly stage: each fault's parts named, coloured and put in
//! construction order, the warnings about the bodies (folds, a fault outside
//! the bounds), and the relations as the outputs report them.

use super::bodies::FaultGeometry;
use super::interact::Portion;
use super::network::{Measurement, ModelInfo, Network, Part, RelationRecord};
use super::Built;
use crate::check::{Checked, Resolved};
use crate::diag::{codes, point, round, Diagnostic, Span};
use crate::geometry::body::{Fold, Sheet};
use crate::geometry::section::{ProfileSpec, SectionPlane};
use crate::model::{Aabb, ProfileKind, RelationId, Rgb};

/// The network in construction order, with the warnings about its geometry.
pub(super) fn assemble(checked: &Checked, geometry: Vec<(FaultGeometry, Vec<Portion>)>) -> Built {
    let model = checked.model();
    let spans = &checked.lowered.spans;
    let frame = &model.frame;
    let mut warnings = Vec::new();

    let bounds = frame.bounds.or_else(|| {
        Aabb::around(
            geometry
                .iter()
                .flat_map(|(g, _)| [g.body.stats.bbox.0, g.body.stats.bbox.1]),
        )
    });
    let bounds = bounds.unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    });

    let mut parts = Vec::with_capacity(geometry.len());
    for (rank, (g, portions)) in geometry.into_iter().enumerate() {
        let fault = &model.faults[g.id.index()];
        let span = spans.faults[g.id.index()];
        for (fold, centre) in g.body.folds.iter().zip(&g.fold_centres) {
            warnings.push(fold_warning(
                &fault.name,
                fault.thickness,
                span,
                fold,
                *centre,
            ));
        }
        if frame.bounds.is_some() && portions.is_empty() {
            warnings.push(
                Diagnostic::warning(
                    codes::FAULT_OUTSIDE,
                    format!("fault `{}` lies entirely outside the bounds", fault.name),
                )
                .primary(span, "this fault")
                .with_note(format!(
                    "its extent is {} to {}; the bounds are {} to {}",
                    point(g.body.stats.bbox.0),
                    point(g.body.stats.bbox.1),
                    point(bounds.min),
                    point(bounds.max)
                )),
            );
        }
        let color = fault.color.unwrap_or_else(|| Rgb::palette(rank));
        let mut named: Vec<Part> = portions
            .into_iter()
            .map(|p| {
                let sides: Vec<String> = p
                    .sides
                    .iter()
                    .map(|(y, side)| format!("{}:{}", model.faults[y.index()].name, side.short()))
                    .collect();
                let name = if sides.is_empty() {
                    fault.name.clone()
                } else {
                    format!("{}[{}]", fault.name, sides.join(","))
                };
                Part {
                    name,
                    fault: fault.name.clone(),
                    sides,
                    color: color.unit(),
                    thickness: fault.thickness,
                    mesh: p.mesh,
                }
            })
            .collect();
        named.sort_by(|a, b| a.name.cmp(&b.name));
        parts.extend(named);
    }

    let info = ModelInfo {
        name: frame.name.clone(),
        units: frame.units.symbol().to_string(),
        crs: frame.crs.clone(),
        origin: frame.origin.unwrap_or(bounds.min),
        bounds: (bounds.min, bounds.max),
        tolerance: frame.tolerance,
    };
    let order = checked
        .plan
        .order
        .iter()
        .map(|id| model.faults[id.index()].name.clone())
        .collect();
    let profiles = model
        .profiles
        .iter()
        .map(|p| ProfileSpec {
            name: p.name.clone(),
            kind: match p.kind {
                ProfileKind::Elevation(z) => SectionPlane::Elevation(z),
                ProfileKind::Section { from, to } => SectionPlane::Vertical { from, to },
            },
        })
        .collect();
    let relations = checked
        .plan
        .relations
        .iter()
        .map(|r| relation_record(model, r))
        .collect();
    Built {
        network: Network { info, order, parts },
        profiles,
        relations,
        warnings,
    }
}

/// A relation as the outputs report it (the plan has applied DSL.md's
/// defaults).
fn relation_record(model: &crate::model::Model, r: &Resolved) -> RelationRecord {
    let (mode, slip) = match *r {
        Resolved::Cut { mode, slip, .. } => (Some(mode.keyword()), Some(slip)),
        _ => (None, None),
    };
    let kind = match r {
        Resolved::Cut { .. } => "cuts",
        Resolved::Abut { .. } => "abuts",
        Resolved::After { .. } => "after",
    };
    RelationRecord {
        younger: model.fault(r.younger()).name.clone(),
        older: model.fault(r.older()).name.clone(),
        kind,
        mode,
        slip,
        measured: None,
    }
}

/// W0601: where the offset folds over, in grid samples and in model coordinates.
fn fold_warning(
    name: &str,
    thickness: f64,
    span: Span,
    fold: &Fold,
    centre: Option<[f64; 3]>,
) -> Diagnostic {
    let sheet = match fold.sheet {
        Sheet::Upper => "upper",
        Sheet::Lower => "lower",
    };
    let [i0, i1] = fold.u_range;
    let [j0, j1] = fold.v_range;
    let where_ = centre
        .map(|c| format!(" around {}", point(c)))
        .unwrap_or_default();
    Diagnostic::warning(
        codes::OFFSET_FOLDS,
        format!("the {sheet} face of fault `{name}` folds over{where_}"),
    )
    .primary(span, format!("{} triangles face inward", fold.count))
    .with_note(format!(
        "between samples {i0}..={i1} along u and {j0}..={j1} along v, half the thickness ({}) exceeds the surface's radius of curvature",
        round(thickness / 2.0)
    ))
    .with_help("lower the thickness, smooth the net there, or raise the resolution")
}

/// Joins each cut's measurement to its relation.
pub(super) fn attach_measurements(built: &mut Built, measured: Vec<(RelationId, Measurement)>) {
    for (k, m) in measured {
        built.relations[k.index()].measured = Some(m);
    }
}
