//! The build stage: the checked model turned into geometry, fault by fault in
//! construction order, and handed to the back ends as a [`Network`].
//!
//! Stages: each fault's surface, its sampled grid and body, the body clipped to
//! the model's bounds (still closed: the cuts are capped). Each fault is
//! independent here (interactions come with the cut stage), so faults are
//! built in parallel with rayon; results are collected in
//! construction order, and every number depends only on the fault's own data,
//! so the bytes are the same for any thread count.

mod consistency;
pub mod network;
pub mod output;
pub mod surface;

use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::diag::{codes, Diagnostic, Span};
use crate::geometry::body::{self, Body, Fold, Sheet};
use crate::geometry::clip;
use crate::geometry::nurbs::Surface;
use crate::geometry::section::{ProfileSpec, SectionPlane};
use crate::model::{Aabb, FaultId, ProfileKind, RelationKind, Rgb};
use crate::syntax::ast::CutMode;
use crate::Checked;
use network::{ModelInfo, Network, Part, RelationRecord};

/// Wall-clock time per stage, for `build --timings`.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub stages: Vec<(&'static str, Duration)>,
}

impl Timings {
    /// Runs `f`, recording its wall-clock time under `stage`.
    pub fn record<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.stages.push((stage, start.elapsed()));
        out
    }
}

/// A built network with the warnings the geometry raised.
#[derive(Debug)]
pub struct Built {
    pub network: Network,
    /// The sections to draw, sorted by name.
    pub profiles: Vec<ProfileSpec>,
    /// The relations, sorted by (younger, older).
    pub relations: Vec<RelationRecord>,
    pub warnings: Vec<Diagnostic>,
}

/// One fault's geometry before assembly.
struct FaultGeometry {
    id: FaultId,
    /// The body as built, its mesh clipped to the bounds once the clip stage
    /// has run (its `stats` and `folds` stay those of the whole body).
    body: Body,
    /// Where each fold is, in model coordinates (taken before clipping).
    fold_centres: Vec<Option<[f64; 3]>>,
}

/// Builds every fault of a checked model. Errors (a surface that cannot be
/// built) come back as diagnostics and nothing is built.
pub fn build(checked: &Checked, timings: &mut Timings) -> Result<Built, Vec<Diagnostic>> {
    let model = checked.model();
    let spans = &checked.lowered.spans;
    let order = &checked.plan.order;

    let surfaces: Vec<Result<Surface, Diagnostic>> = timings.record("surfaces", || {
        order
            .par_iter()
            .map(|&id| {
                let fault = &model.faults[id.index()];
                surface::surface(fault).map_err(|e| {
                    Diagnostic::error(
                        codes::SURFACE_FAILED,
                        format!("the surface of fault `{}` cannot be built", fault.name),
                    )
                    .primary(spans.faults[id.index()], e.to_string())
                    .with_help("check the net for repeated or collinear points")
                })
            })
            .collect()
    });
    let mut errors = Vec::new();
    let mut ok = Vec::with_capacity(surfaces.len());
    for (s, &id) in surfaces.into_iter().zip(order) {
        match s {
            Ok(s) => ok.push((id, s)),
            Err(d) => errors.push(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    let bodies: Vec<Result<FaultGeometry, Diagnostic>> = timings.record("bodies", || {
        ok.par_iter()
            .map(|(id, s)| {
                let fault = &model.faults[id.index()];
                let (nu, nv) = fault.resolution;
                let grid = s.grid(nu as usize, nv as usize, true);
                body::body(&grid, fault.thickness)
                    .map(|body| FaultGeometry {
                        id: *id,
                        fold_centres: body
                            .folds
                            .iter()
                            .map(|f| fold_centre(&body, (grid.nu, grid.nv), f))
                            .collect(),
                        body,
                    })
                    .map_err(|e| {
                        Diagnostic::error(
                            codes::SURFACE_FAILED,
                            format!("the body of fault `{}` cannot be built", fault.name),
                        )
                        .primary(spans.faults[id.index()], e.to_string())
                    })
            })
            .collect()
    });
    let mut geometry = Vec::with_capacity(bodies.len());
    for b in bodies {
        match b {
            Ok(g) => geometry.push(g),
            Err(d) => errors.push(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    if let Some(bounds) = model.frame.bounds {
        let clipped: Vec<Result<(), Diagnostic>> = timings.record("clip", || {
            geometry
                .par_iter_mut()
                .map(|g| {
                    let fault = &model.faults[g.id.index()];
                    clip::clip_in_place(
                        &mut g.body.mesh,
                        bounds.min,
                        bounds.max,
                        fault.thickness > 0.0,
                    )
                    .map_err(|e| {
                        Diagnostic::error(
                            codes::SURFACE_FAILED,
                            format!(
                                "the body of fault `{}` cannot be clipped to the bounds",
                                fault.name
                            ),
                        )
                        .primary(spans.faults[g.id.index()], e.to_string())
                    })
                })
                .collect()
        });
        errors.extend(clipped.into_iter().filter_map(Result::err));
        if !errors.is_empty() {
            return Err(errors);
        }
    }

    let consistency = timings.record("consistency", || consistency::check(checked, &geometry));
    let mut built = timings.record("assemble", || assemble(checked, geometry));
    built.warnings.extend(consistency);
    Ok(built)
}

/// The network in construction order, with the warnings about its geometry.
fn assemble(checked: &Checked, geometry: Vec<FaultGeometry>) -> Built {
    let model = checked.model();
    let spans = &checked.lowered.spans;
    let frame = &model.frame;
    let mut warnings = Vec::new();

    let bounds = frame.bounds.or_else(|| {
        Aabb::around(
            geometry
                .iter()
                .flat_map(|g| [g.body.stats.bbox.0, g.body.stats.bbox.1]),
        )
    });
    let bounds = bounds.unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    });

    let mut parts = Vec::with_capacity(geometry.len());
    for (rank, g) in geometry.into_iter().enumerate() {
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
        if frame.bounds.is_some() && g.body.mesh.triangles.is_empty() {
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
        parts.push(Part {
            name: fault.name.clone(),
            fault: fault.name.clone(),
            color: color.unit(),
            thickness: fault.thickness,
            mesh: g.body.mesh,
        });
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
    let relations = model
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

/// A relation with DSL.md's defaults applied: slip from the relation, else the
/// younger fault, else zero; mode as given, else small when |slip| <= t_Y.
fn relation_record(model: &crate::model::Model, r: &crate::model::Relation) -> RelationRecord {
    let younger = &model.faults[r.younger.index()];
    let older = &model.faults[r.older.index()];
    let (mode, slip) = match &r.kind {
        RelationKind::Cuts { mode, slip } => {
            let slip = slip.or(younger.slip).unwrap_or([0.0; 3]);
            let length = slip.iter().map(|c| c * c).sum::<f64>().sqrt();
            let mode = mode.unwrap_or(if length <= younger.thickness {
                CutMode::Small
            } else {
                CutMode::Large
            });
            let mode = match mode {
                CutMode::Small => "small",
                CutMode::Large => "large",
            };
            (Some(mode), Some(slip))
        }
        _ => (None, None),
    };
    RelationRecord {
        younger: younger.name.clone(),
        older: older.name.clone(),
        kind: r.kind.verb(),
        mode,
        slip,
    }
}

fn point(p: [f64; 3]) -> String {
    format!("({}, {}, {})", round(p[0]), round(p[1]), round(p[2]))
}

/// Rounds for a message: three decimals, no trailing zeros.
fn round(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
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

/// The upper or lower sheet vertex at the middle of a fold's sample range.
/// (The body's mesh starts with the upper sheet's samples, then the lower's.)
fn fold_centre(body: &Body, (nu, nv): (usize, usize), fold: &Fold) -> Option<[f64; 3]> {
    let i = (fold.u_range[0] + fold.u_range[1]) / 2;
    let j = (fold.v_range[0] + fold.v_range[1]) / 2;
    let n = nu * nv;
    let offset = match fold.sheet {
        Sheet::Upper => 0,
        Sheet::Lower => n,
    };
    body.mesh.positions.get(offset + i * nv + j).copied()
}
