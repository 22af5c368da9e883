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
pub mod interact;
pub mod network;
pub mod output;
pub mod surface;

use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::check::Resolved;
use crate::diag::{codes, point, round, Diagnostic, Span};
use crate::geometry::body::{self, Body, Fold, Sheet};
use crate::geometry::clip;
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::section::{ProfileSpec, SectionPlane};
use crate::model::{Aabb, FaultId, ProfileKind, Rgb};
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

    /// A stage timed by the caller (stages that run side by side).
    pub fn push(&mut self, stage: &'static str, took: Duration) {
        self.stages.push((stage, took));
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
    /// The mid-surface samples the body was built from.
    grid: crate::geometry::sampled::SurfaceGrid,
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
                        grid,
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

    // Bodies are first clipped to the bounds grown by how far the cuts can
    // move each fault's parts (so that a displaced part still fills the
    // bounds), and to the bounds themselves after the interactions; a body
    // the interactions leave as it is, to the bounds at once.
    let margins = interaction_margins(checked);
    let touched = touched(checked);
    if let Some(bounds) = model.frame.bounds {
        let clipped: Vec<Result<(), Diagnostic>> = timings.record("clip", || {
            geometry
                .par_iter_mut()
                .map(|g| {
                    let fault = &model.faults[g.id.index()];
                    let (min, max) = if touched[g.id.index()] {
                        grown(&g.body.mesh, &bounds, margins[g.id.index()])
                    } else {
                        (bounds.min, bounds.max)
                    };
                    clip::clip_in_place(&mut g.body.mesh, min, max, fault.thickness > 0.0).map_err(
                        |e| {
                            Diagnostic::error(
                                codes::SURFACE_FAILED,
                                format!(
                                    "the body of fault `{}` cannot be clipped to the bounds",
                                    fault.name
                                ),
                            )
                            .primary(spans.faults[g.id.index()], e.to_string())
                        },
                    )
                })
                .collect()
        });
        errors.extend(clipped.into_iter().filter_map(Result::err));
        if !errors.is_empty() {
            return Err(errors);
        }
    }

    let snap = 0.1 * model.frame.tolerance;
    let bounds = model.frame.bounds.map(|b| (b.min, b.max));
    let surfaces: Vec<&Surface> = ok.iter().map(|(_, s)| s).collect();
    let meshes: Vec<TriMesh> = geometry
        .iter_mut()
        .map(|g| std::mem::take(&mut g.body.mesh))
        .collect();
    // A body the interactions leave as it is goes to the output as it is
    // (clipped to the bounds above); the interaction stage gets an empty mesh
    // for it.
    let empty = TriMesh::default();
    // The consistency checks and the interactions read the same bodies and
    // write nothing the other reads: they run side by side, so that each
    // fills the other's idle threads.
    let ((consistency, consistency_time), (interacted, interact_time)) = rayon::join(
        || {
            let start = Instant::now();
            // On the bodies as the bounds clip them (before any interaction),
            // each made when the checks first need it.
            let exact = |i: usize| {
                let (mesh, g): (&TriMesh, &FaultGeometry) = (&meshes[i], &geometry[i]);
                match model.frame.bounds {
                    Some(b) if touched[g.id.index()] => {
                        let closed = model.faults[g.id.index()].thickness > 0.0;
                        clip::clip_borrowed(mesh, b.min, b.max, closed)
                            .unwrap_or(std::borrow::Cow::Borrowed(mesh))
                    }
                    // Not touched by the interactions: clipped to the bounds above.
                    _ => std::borrow::Cow::Borrowed(mesh),
                }
            };
            let bodies: Vec<(FaultId, &TriMesh)> = geometry
                .iter()
                .zip(&meshes)
                .map(|(g, m)| (g.id, m))
                .collect();
            (consistency::check(checked, &bodies, exact), start.elapsed())
        },
        || {
            let start = Instant::now();
            let sources = geometry
                .iter()
                .zip(&surfaces)
                .zip(&meshes)
                .map(|((g, s), mesh)| interact::Source {
                    id: g.id,
                    surface: s,
                    grid: &g.grid,
                    thickness: model.faults[g.id.index()].thickness,
                    mesh: if touched[g.id.index()] { mesh } else { &empty },
                })
                .collect();
            let out = interact::interact(checked, sources, snap, bounds);
            (out, start.elapsed())
        },
    );
    timings.push("consistency", consistency_time);
    timings.push("interact", interact_time);
    let interacted = interacted?;
    let mut bodies = Vec::with_capacity(geometry.len());
    let mut parts = interacted.parts;
    for ((portions, mesh), g) in parts.iter_mut().zip(meshes).zip(&geometry) {
        if !touched[g.id.index()] {
            *portions = vec![interact::Portion {
                sides: Vec::new(),
                mesh,
            }];
        }
    }
    if let Some(b) = model.frame.bounds {
        let clipped: Vec<Result<(), Diagnostic>> = timings.record("clip to bounds", || {
            parts
                .par_iter_mut()
                .zip(&geometry)
                .map(|(portions, g)| {
                    let fault = &model.faults[g.id.index()];
                    for p in portions.iter_mut() {
                        clip::clip_in_place(&mut p.mesh, b.min, b.max, fault.thickness > 0.0)
                            .map_err(|e| {
                                Diagnostic::error(
                                    codes::SURFACE_FAILED,
                                    format!(
                                        "a part of fault `{}` cannot be clipped to the bounds",
                                        fault.name
                                    ),
                                )
                                .primary(spans.faults[g.id.index()], e.to_string())
                            })?;
                    }
                    portions.retain(|p| !p.mesh.triangles.is_empty());
                    Ok(())
                })
                .collect()
        });
        errors.extend(clipped.into_iter().filter_map(Result::err));
        if !errors.is_empty() {
            return Err(errors);
        }
    }
    for (g, portions) in geometry.into_iter().zip(parts) {
        bodies.push((g, portions));
    }
    let mut built = timings.record("assemble", || assemble(checked, bodies));
    built.warnings.extend(consistency);
    built.warnings.extend(interacted.warnings);
    for (k, m) in interacted.measured {
        let rel = &model.relations[k];
        let (y, x) = (
            &model.faults[rel.younger.index()].name,
            &model.faults[rel.older.index()].name,
        );
        if let Some(r) = built
            .relations
            .iter_mut()
            .find(|r| &r.younger == y && &r.older == x)
        {
            r.measured = Some(m);
        }
    }
    Ok(built)
}

/// How far past the bounds bodies are kept for the interactions: the largest
/// slip of any cut plus the largest thickness.
/// The box a body is clipped to before the interactions: the bounds grown
/// by `margin`, except on a side where the body reaches less than `margin`
/// past that. The clip only saves the interactions work (the bounds clip
/// after them is exact), and a body ending just past a face (a fault drawn
/// to the bounds' edge plus the margin) would be cut through its rim into
/// caps of slivers.
fn grown(
    mesh: &crate::geometry::mesh::TriMesh,
    bounds: &Aabb,
    margin: f64,
) -> ([f64; 3], [f64; 3]) {
    let min = bounds.min.map(|c| c - margin);
    let max = bounds.max.map(|c| c + margin);
    let Some((lo, hi)) = mesh.bounding_box() else {
        return (min, max);
    };
    let (mut min, mut max) = (min, max);
    for k in 0..3 {
        if lo[k] >= min[k] - margin {
            min[k] = min[k].min(lo[k]);
        }
        if hi[k] <= max[k] + margin {
            max[k] = max[k].max(hi[k]);
        }
    }
    (min, max)
}

/// Per fault (by index): whether the interactions change its body (it is
/// cut, or it abuts another). The others are clipped to the bounds once,
/// before the consistency checks, which then see the body the output gets.
fn touched(checked: &Checked) -> Vec<bool> {
    let mut touched = vec![false; checked.model().faults.len()];
    for r in &checked.plan.relations {
        match *r {
            Resolved::Cut { older, .. } => touched[older.index()] = true,
            Resolved::Abut { younger, .. } => touched[younger.index()] = true,
            Resolved::After { .. } => {}
        }
    }
    touched
}

/// Per fault (by index): how far its parts can be moved by the cuts of
/// younger faults (each moves a hanging wall by at most its slip, and the
/// moves add up), plus the largest thickness.
fn interaction_margins(checked: &Checked) -> Vec<f64> {
    let model = checked.model();
    let norm = |s: [f64; 3]| (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    let thick = model.faults.iter().map(|f| f.thickness).fold(0.0, f64::max);
    let mut margins = vec![thick; model.faults.len()];
    for r in &checked.plan.relations {
        if let Resolved::Cut { older, slip, .. } = *r {
            margins[older.index()] += norm(slip);
        }
    }
    margins
}

/// The network in construction order, with the warnings about its geometry.
fn assemble(checked: &Checked, geometry: Vec<(FaultGeometry, Vec<interact::Portion>)>) -> Built {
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
