//! The assembly stage: each fault's parts named, coloured and put in
//! construction order, the warnings about the bodies (folds, a fault outside
//! the bounds), and the relations as the outputs report them.

use super::bodies::FaultGeometry;
use super::interact::Portion;
use super::network::{
    part_name, Applied, AppliedRelation, FaultInfo, Measurement, ModelInfo, Network, Part,
};
use super::Built;
use crate::check::{Checked, Resolved};
use crate::diag::{codes, point, round, Diagnostic, Span};
use crate::geometry::body::{Fold, Sheet};
use crate::geometry::section::{ProfileSpec, SectionPlane};
use crate::model::{Aabb, PerFault, ProfileKind, RelationId, Rgb};

/// The network in construction order, with the warnings about its geometry.
pub(super) fn assemble(checked: &Checked, geometry: Vec<(FaultGeometry, Vec<Portion>)>) -> Built {
    let model = checked.model();
    let frame = &model.frame;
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
    let faults = fault_infos(checked);
    let mut warnings = Vec::new();
    let mut parts = Vec::with_capacity(geometry.len());
    for (g, portions) in geometry {
        warnings.extend(fault_warnings(checked, &g, portions.is_empty(), &bounds));
        let fault = &faults[g.id];
        let mut named: Vec<Part> = portions
            .into_iter()
            .map(|p| Part {
                name: part_name(&faults, g.id, &p.sides),
                fault: g.id,
                sides: p.sides,
                color: fault.color,
                thickness: fault.thickness,
                mesh: p.mesh,
            })
            .collect();
        named.sort_by(|a, b| a.name.cmp(&b.name));
        parts.extend(named);
    }
    let info = ModelInfo {
        name: frame.name.clone(),
        units: frame.units,
        crs: frame.crs.clone(),
        origin: frame.origin.unwrap_or(bounds.min),
        bounds: (bounds.min, bounds.max),
        tolerance: frame.tolerance,
    };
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
    let relations = checked.plan.relations.iter().map(applied).collect();
    Built {
        network: Network {
            info,
            faults,
            order: checked.plan.order.clone(),
            parts,
            relations,
            blocks: Default::default(),
        },
        profiles,
        warnings,
    }
}

/// Each fault's name, thickness and colour (its own, else the palette's for
/// its rank in construction order).
fn fault_infos(checked: &Checked) -> PerFault<FaultInfo> {
    let model = checked.model();
    model
        .fault_ids()
        .map(|id| {
            let fault = model.fault(id);
            let color = fault
                .color
                .unwrap_or_else(|| Rgb::palette(checked.plan.rank[id]));
            FaultInfo {
                name: fault.name.clone(),
                thickness: fault.thickness,
                color: color.unit(),
            }
        })
        .collect()
}

/// W0601 for each fold of a fault's body, and W0602 if nothing of it is left
/// inside the bounds.
fn fault_warnings(
    checked: &Checked,
    g: &FaultGeometry,
    gone: bool,
    bounds: &Aabb,
) -> Vec<Diagnostic> {
    let model = checked.model();
    let fault = model.fault(g.id);
    let span = checked.spans().faults[g.id.index()];
    let mut warnings: Vec<Diagnostic> = g
        .body
        .folds
        .iter()
        .zip(&g.fold_centres)
        .map(|(fold, centre)| fold_warning(&fault.name, fault.thickness, span, fold, *centre))
        .collect();
    if model.frame.bounds.is_some() && gone {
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
    warnings
}

/// A relation as the outputs report it (the plan has applied the language's
/// defaults); a cut's measurement joins it after the cut stage.
fn applied(r: &Resolved) -> AppliedRelation {
    let kind = match *r {
        Resolved::Cut { mode, slip, .. } => Applied::Cuts {
            mode,
            slip,
            measured: None,
        },
        Resolved::Abut { .. } => Applied::Abuts,
        Resolved::After { .. } => Applied::After,
    };
    AppliedRelation {
        younger: r.younger(),
        older: r.older(),
        kind,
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
        if let Applied::Cuts { measured, .. } = &mut built.network.relations[k.index()].kind {
            *measured = Some(m);
        }
    }
}
