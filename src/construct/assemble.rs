//! The assembly stage: each fault's parts named, coloured and put in
//! construction order, the warnings about the bodies (folds, a fault outside
//! the bounds), and the relations as the outputs report them.

use super::bodies::FaultGeometry;
use super::interact::Portion;
use super::network::{
    part_name, Applied, AppliedRelation, ExcavationInfo, FaultInfo, Measurement, ModelInfo,
    Network, Part, Seal, TraceLine, EXCAVATION_COLOR,
};
use super::Built;
use crate::check::{Checked, Resolved};
use crate::diag::{codes, point, round, Diagnostic, Span};
use crate::geometry::body::{Fold, Sheet};
use crate::geometry::polyline;
use crate::geometry::precision;
use crate::geometry::section::{ProfileSpec, SectionPlane};
use crate::geometry::vec3::add;
use crate::model::{Aabb, PerFault, ProfileKind, RelationId, Rgb, Side};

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
        origin: frame
            .origin
            .unwrap_or_else(|| precision::default_origin((bounds.min, bounds.max))),
        bounds: (bounds.min, bounds.max),
        tolerance: frame.tolerance,
    };
    warnings.extend(precision_warning(checked, &info));
    let profiles = model
        .profiles
        .iter()
        .map(|p| ProfileSpec {
            name: p.name.clone(),
            kind: match p.kind {
                ProfileKind::Elevation(z) => SectionPlane::Elevation(z),
                ProfileKind::Section { from, to } => SectionPlane::Vertical { from, to },
            },
            exaggeration: p.exaggeration,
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
            validity: None,
            excavations: excavations(checked),
            blocks: Default::default(),
        },
        profiles,
        warnings,
        inputs: checked.inputs.clone(),
    }
}

/// W0604: the glb's f32 positions can miss the tolerance; the help names
/// the origin that fixes it, or says that none does.
fn precision_warning(checked: &Checked, info: &ModelInfo) -> Option<Diagnostic> {
    let error = precision::f32_error(info.bounds, info.origin);
    if error <= info.tolerance {
        return None;
    }
    let centre = precision::default_origin(info.bounds);
    let best = precision::f32_error(info.bounds, centre);
    let mut d = Diagnostic::warning(
        codes::GLB_PRECISION,
        format!(
            "the glb's positions can be off by up to {}, more than the tolerance {}",
            error, info.tolerance
        ),
    )
    .with_note(format!(
        "the glb stores positions as 32-bit floats measured from the origin {}; the farthest point of the bounds from it is where they are coarsest (the .ts, .vtk, .obj and .dxf keep full coordinates)",
        point(info.origin)
    ));
    if let Some(span) = checked.spans().origin {
        d = d.primary(span, "the origin is decided here");
    }
    Some(if best <= info.tolerance {
        d.with_help(format!(
            "measure from the bounds' centre: `origin {};` in the model block (error {best})",
            point(centre)
        ))
    } else {
        d.with_help(format!(
            "no origin brings it within the tolerance (at best {best}, from {}): raise the tolerance to {best}, or read the full coordinates from `--format ts,vtk`",
            point(centre)
        ))
    })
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
                label: fault.label.clone(),
                thickness: fault.thickness,
                color: color.unit(),
                sampling: fault.spacing.map(|s| (s.spacing, fault.resolution)),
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
        seal: None,
        lines: Vec::new(),
        extended: None,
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

/// Joins each cut's measurement to its relation, and each cut's and abut's
/// trace, as polylines, to its intersection lines.
pub(super) fn attach_measurements(
    built: &mut Built,
    measured: Vec<(RelationId, Measurement)>,
    abut_traces: Vec<(RelationId, Vec<[[f64; 3]; 2]>)>,
) {
    // Two copies of a crossing differ by rounding; real points are a grid
    // cell apart.
    let eps = 1e-3 * built.network.info.tolerance;
    let undisplaced = |segments: &[[[f64; 3]; 2]]| -> Vec<TraceLine> {
        polyline::chain(segments, eps)
            .into_iter()
            .map(|points| TraceLine { wall: None, points })
            .collect()
    };
    for (k, m) in measured {
        let relation = &mut built.network.relations[k.index()];
        // A cut that split and moved the older fault (a slit has no offset):
        // the footwall trace, then the hanging-wall trace moved with it.
        let moved = m.offset.is_some() && m.projected_slip.iter().any(|&c| c != 0.0);
        relation.lines = if moved {
            let foot = polyline::chain(&m.trace, eps);
            let hanging = foot
                .iter()
                .map(|l| l.iter().map(|&p| add(p, m.projected_slip)).collect());
            let wall = |side| {
                move |points| TraceLine {
                    wall: Some(side),
                    points,
                }
            };
            foot.clone()
                .into_iter()
                .map(wall(Side::Foot))
                .chain(hanging.map(wall(Side::Hanging)))
                .collect()
        } else {
            undisplaced(&m.trace)
        };
        if let Applied::Cuts { measured, .. } = &mut relation.kind {
            *measured = Some(m);
        }
    }
    for (k, trace) in abut_traces {
        built.network.relations[k.index()].lines = undisplaced(&trace);
    }
}

/// Joins each relation's seal to it.
pub(super) fn attach_seals(built: &mut Built, seals: Vec<(RelationId, Seal)>) {
    for (k, s) in seals {
        built.network.relations[k.index()].seal = Some(s);
    }
}

/// The model's excavations swept into solids (their axes were checked when
/// lowered, so none fails here), by name.
fn excavations(checked: &Checked) -> Vec<ExcavationInfo> {
    checked
        .model()
        .excavations
        .iter()
        .filter_map(|e| {
            let solid = crate::geometry::excavation::Solid::new(e.axis.clone(), e.outline).ok()?;
            Some(ExcavationInfo {
                name: e.name.clone(),
                label: e.label.clone(),
                kind: e.kind,
                color: e.color.map_or(EXCAVATION_COLOR, Rgb::unit),
                solid,
            })
        })
        .collect()
}
