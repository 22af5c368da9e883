//! The interaction stage: the model's relations become geometry, fault by
//! fault in construction order (docs/language.md, the NURBS paper's section 3.2).
//!
//! When fault Y is built, first each `Y abuts X` trims Y at X's zone (the
//! side of X holding the smaller share of Y's area is dropped), then each
//! `Y cuts X` splits every current part of X into the part on Y's hanging
//! wall and the part on its footwall, both ending on Y's faces, the
//! hanging-wall one displaced by the slip projected onto Y:
//!
//! - `large`: the hanging-wall part is X moved rigidly by the slip, then cut;
//!   X is built past the bounds by the sum of the slips of its cuts (the
//!   bounds clip comes after this stage), so no gap opens at the model's edge.
//! - `small`: X is dragged across Y's zone ([`cut::drag`]), the drag
//!   reaching max(2 t_Y, 2 |slip|) beyond Y's faces, then Y's zone is cut out.
//! - Where Y ends inside a part of X (the cut would run along Y's tangent
//!   continuation), X is not split: it is dragged with the slip tapering to
//!   zero at Y's edge, and a warning says so (large falls back to small).
//!
//! Each fault's parts depend only on its own relations (the other fault of
//! each is read through its mid-surface), so the faults are built in
//! parallel, and the parts of one in parallel within a cut; each result
//! depends only on its inputs, so the bytes are the same for any thread
//! count.

use rayon::prelude::*;

use crate::check::{Checked, Resolved};
use crate::diag::{codes, Diagnostic};
use crate::geometry::cut::{self, Piece, Side, Zone};
use crate::geometry::foot::Projector;
use crate::geometry::junction::{distances, Displacement, Junction};
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::trace;
use crate::geometry::vec3::{add, norm, unit};
use crate::model::CutMode;
use crate::model::{FaultId, Model, PerFault, RelationId};

use super::bodies::FaultGeometry;
use super::network::Measurement;

/// One fault as the stage receives it, in construction order.
pub struct Source<'a> {
    pub id: FaultId,
    pub surface: &'a Surface,
    /// The mid-surface samples the body was built from.
    pub grid: &'a SurfaceGrid,
    pub thickness: f64,
    /// The body (clipped to the bounds grown by the slips that move it).
    pub mesh: &'a TriMesh,
}

/// A part of a fault: the side it lies on of each fault that cut it, in
/// construction order, and its mesh.
#[derive(Clone, Debug)]
pub struct Portion {
    pub sides: Vec<(FaultId, Side)>,
    pub mesh: TriMesh,
}

/// What the stage returns: the parts of each fault (in construction order),
/// the measurements of each cut (by relation index), the trace of each abut
/// (by relation index, as [`Measurement::trace`]) and warnings.
pub struct Interacted {
    pub parts: Vec<Vec<Portion>>,
    pub measured: Vec<(RelationId, Measurement)>,
    pub abut_traces: Vec<(RelationId, Vec<[[f64; 3]; 2]>)>,
    pub warnings: Vec<Diagnostic>,
}

/// A cut to apply: relation index, mode and slip.
struct CutJob {
    relation: usize,
    mode: CutMode,
    slip: [f64; 3],
}

/// What the stage reads of each fault, in construction order: a body the
/// interactions leave as it is gets an empty mesh (it goes to the output as
/// it is).
pub(super) fn sources<'a>(
    checked: &Checked,
    geometry: &'a [FaultGeometry],
    surfaces: &'a [Surface],
    meshes: &'a [TriMesh],
    touched: &PerFault<bool>,
) -> Vec<Source<'a>> {
    static EMPTY: TriMesh = TriMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    geometry
        .iter()
        .zip(surfaces)
        .zip(meshes)
        .map(|((g, surface), mesh)| Source {
            id: g.id,
            surface,
            grid: &g.grid,
            thickness: checked.model().fault(g.id).thickness,
            mesh: if touched[g.id] { mesh } else { &EMPTY },
        })
        .collect()
}

/// Runs every relation of the model on `sources` (in construction order).
/// `snap` is how close to a face a vertex is moved onto it; the bounds limit
/// the measured traces.
///
/// A relation changes only the parts of one fault (the older one of a cut,
/// the younger one of an abut), and reads the other only through its
/// mid-surface and thickness. So each fault's parts are built on their own,
/// in parallel: its abuts, then the cuts by its younger faults in
/// construction order, which is the order the model asks for.
pub fn interact(
    checked: &Checked,
    sources: Vec<Source<'_>>,
    snap: f64,
) -> Result<Interacted, Vec<Diagnostic>> {
    let (model, spans, plan) = (checked.model(), checked.spans(), &checked.plan);
    let bounds = model.frame.bounds.map(|b| (b.min, b.max));
    let rank = &plan.rank;
    let projectors: Vec<Projector> = sources
        .par_iter()
        .map(|s| Projector::new(s.surface, s.grid))
        .collect();
    let zone = |r: usize| Zone {
        proj: &projectors[r],
        half: sources[r].thickness / 2.0,
        snap,
    };
    // Diagnostics in the order of the relations' faults in construction
    // order: (younger, abut before cut, older).
    type Keyed = ((usize, u8, usize), Diagnostic);
    // One fault's parts, measurements, abut traces, warnings and errors.
    type Built = (
        Vec<Portion>,
        Vec<(RelationId, Measurement)>,
        Vec<(RelationId, Vec<[[f64; 3]; 2]>)>,
        Vec<Keyed>,
        Vec<Keyed>,
    );
    let built: Vec<Built> = sources
        .par_iter()
        .enumerate()
        .map(|(x, src)| {
            let (mut warnings, mut errors, mut measured) = (Vec::new(), Vec::new(), Vec::new());
            let mut traces = Vec::new();
            let mut own = vec![Portion {
                sides: Vec::new(),
                mesh: TriMesh::clone(src.mesh),
            }];
            let by_rank = |mut v: Vec<(usize, usize)>| {
                v.sort_unstable();
                v
            };
            let abuts = by_rank(
                plan.relations
                    .iter()
                    .enumerate()
                    .filter(
                        |(_, r)| matches!(r, Resolved::Abut { younger, .. } if *younger == src.id),
                    )
                    .map(|(k, r)| (rank[r.older()], k))
                    .collect(),
            );
            for (o, k) in abuts {
                match abut(&own, &zone(o), src.thickness > 0.0) {
                    Ok(trimmed) => {
                        own = trimmed;
                        traces.push((RelationId(k as u32), abut_trace(src.grid, &zone(o), bounds)));
                    }
                    Err(e) => errors.push(((x, 0, o), cut_failed(model, spans, k, &e))),
                }
            }
            let cuts = by_rank(
                plan.relations
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| r.older() == src.id)
                    .map(|(k, r)| (rank[r.younger()], k))
                    .collect(),
            );
            for (y, k) in cuts {
                let Resolved::Cut { mode, slip, .. } = plan.relations[k] else {
                    continue;
                };
                let job = CutJob {
                    relation: k,
                    mode,
                    slip,
                };
                let spacing = projectors[x].margin();
                match cut_fault(&own, src, &zone(y), sources[y].id, &job, bounds, spacing) {
                    Ok(done) => {
                        if done.slit {
                            warnings.push(((y, 1, x), slit_warning(model, spans, &job)));
                        }
                        own = done.portions;
                        measured.push((RelationId(k as u32), done.measurement));
                    }
                    Err(e) => errors.push(((y, 1, x), cut_failed(model, spans, k, &e))),
                }
            }
            (own, measured, traces, warnings, errors)
        })
        .collect();
    let mut parts = Vec::with_capacity(built.len());
    let (mut measured, mut warnings, mut errors) = (Vec::new(), Vec::new(), Vec::new());
    let mut abut_traces = Vec::new();
    for (own, m, t, w, e) in built {
        parts.push(own);
        measured.extend(m);
        abut_traces.extend(t);
        warnings.extend(w);
        errors.extend(e);
    }
    let unkey = |mut v: Vec<Keyed>| {
        v.sort_by_key(|d| d.0);
        v.into_iter().map(|d| d.1).collect::<Vec<_>>()
    };
    if !errors.is_empty() {
        return Err(unkey(errors));
    }
    measured.sort_by_key(|m| m.0);
    abut_traces.sort_by_key(|t| t.0);
    Ok(Interacted {
        parts,
        measured,
        abut_traces,
        warnings: unkey(warnings),
    })
}

/// Y trimmed at X's zone: each portion's two sides, the side with the
/// smaller total area dropped (and what lies inside the zone).
fn abut(own: &[Portion], x: &Zone, closed: bool) -> Result<Vec<Portion>, cut::CutError> {
    let mut sides: [Vec<Portion>; 2] = [Vec::new(), Vec::new()];
    let mut area = [0.0; 2];
    for p in own {
        let (hw, fw) = cut::sides(&p.mesh, &p.mesh, x, closed)?;
        for (k, piece) in [hw, fw].into_iter().enumerate() {
            if piece.mesh.triangles.is_empty() {
                continue;
            }
            area[k] += piece.mesh.area();
            sides[k].push(Portion {
                sides: p.sides.clone(),
                mesh: piece.mesh,
            });
        }
    }
    let [hw, fw] = sides;
    Ok(if area[0] >= area[1] { hw } else { fw })
}

/// Where Y's mid-surface (sampled as `g`) meets X's proper, inside the
/// bounds: the abut's intersection line, as loose segments.
fn abut_trace(
    g: &SurfaceGrid,
    x: &Zone,
    bounds: Option<([f64; 3], [f64; 3])>,
) -> Vec<[[f64; 3]; 2]> {
    let d = distances(g.nu, g.nv, &g.positions, x, &[0.0]);
    Junction { y: x, bounds }
        .level_trace((g.nu, g.nv), &g.positions, &d, 0.0)
        .into_iter()
        .filter(|t| t.on_y)
        .map(|t| t.segment)
        .collect()
}

/// The result of cutting every part of one fault.
struct CutDone {
    portions: Vec<Portion>,
    measurement: Measurement,
    /// Y ends inside X: not split, dragged with a taper.
    slit: bool,
}

fn cut_fault(
    portions: &[Portion],
    older: &Source,
    y: &Zone,
    yid: FaultId,
    job: &CutJob,
    bounds: Option<([f64; 3], [f64; 3])>,
    // The older fault's sample spacing.
    x_spacing: f64,
) -> Result<CutDone, cut::CutError> {
    let closed = older.thickness > 0.0;
    let reach = (2.0 * 2.0 * y.half).max(2.0 * norm(job.slip));
    let g = older.grid;
    // X's mid-surface against Y's: the trace, whether Y divides X inside the
    // bounds (every trace point has its foot on Y proper), Y's mean normal
    // where they meet. The distances also serve the offset measurement, at
    // Y's hanging-wall face (large) or past the drag's reach by a sample
    // spacing, so that both samples on either side of the trace moved
    // rigidly (small).
    let measured_at = match job.mode {
        CutMode::Large => y.half,
        CutMode::Small => y.half + reach + x_spacing,
    };
    let junction = Junction { y, bounds };
    let d = distances(g.nu, g.nv, &g.positions, y, &[0.0, measured_at]);
    let trace = junction.level_trace((g.nu, g.nv), &g.positions, &d, 0.0);
    // Crossing only Y's continuation past its edge: they do not meet (W0702
    // says so); X is left as it is. Crossing Y and its continuation: Y ends
    // inside X, a slit.
    let beyond = trace.iter().any(|t| !t.on_y);
    let meets = trace.iter().any(|t| t.on_y);
    let apart = beyond && !meets;
    let slit = beyond && meets;
    let normal = trace
        .iter()
        .filter(|t| t.on_y)
        .fold([0.0; 3], |acc, t| add(acc, t.normal));
    let normal = unit(normal).unwrap_or(y.proj.mean_normal());
    let slip = Zone::project_slip(job.slip, normal);

    let mut pieces: Vec<(&Portion, Side, Piece)> = Vec::new();
    let mut deviation: f64 = 0.0;
    if !slit && !apart {
        // The parts of X are cut in parallel, collected in order.
        let cut: Vec<Result<(Piece, Piece), cut::CutError>> = portions
            .par_iter()
            .map(|p| match job.mode {
                CutMode::Large => {
                    let moved = cut::translate(&p.mesh, slip);
                    cut::sides(&moved, &p.mesh, y, closed)
                }
                CutMode::Small => {
                    let mut m = p.mesh.clone();
                    cut::drag(&mut m, y, slip, reach, None);
                    cut::sides(&m, &m, y, closed)
                }
            })
            .collect();
        for (p, c) in portions.iter().zip(cut) {
            let (hw, fw) = c?;
            for (side, pc) in [(Side::Hanging, hw), (Side::Foot, fw)] {
                // Measured from scratch, not with the feet the cut used.
                for &(b, _) in &pc.border {
                    deviation = deviation.max((y.proj.foot(b).distance - y.level(side)).abs());
                }
                if !pc.mesh.triangles.is_empty() {
                    pieces.push((p, side, pc));
                }
            }
        }
    }
    let mode = if slit { CutMode::Small } else { job.mode };
    let portions = if apart {
        portions.to_vec()
    } else if slit {
        dragged_along_slit(portions, y, slip, reach)
    } else {
        pieces
            .into_iter()
            .map(|(p, side, pc)| {
                let mut sides = p.sides.clone();
                sides.push((yid, side));
                Portion {
                    sides,
                    mesh: pc.mesh,
                }
            })
            .collect()
    };
    let length = trace::length(&trace.iter().map(|t| t.segment).collect::<Vec<_>>());
    let (offset, expected) = if slit || apart {
        (None, None)
    } else {
        let moved = match mode {
            CutMode::Large => Displacement::Rigid { slip },
            CutMode::Small => Displacement::Drag { slip, reach },
        };
        junction.offset(g, &d, moved, measured_at)
    };
    let measurement = Measurement {
        mode,
        projected_slip: slip,
        intersection_length: length + 0.0,
        on_surface_deviation: deviation,
        offset,
        expected_offset: expected,
        trace: trace.iter().filter(|t| t.on_y).map(|t| t.segment).collect(),
    };
    Ok(CutDone {
        portions,
        measurement,
        slit,
    })
}

/// Not split: every part dragged, the slip tapering to zero at Y's edge
/// over twice the reach (at least 4 |slip|), so that the taper's gradient
/// times the slip stays below about a half and the drag cannot fold X, even
/// where Y's curvature spreads its feet.
fn dragged_along_slit(portions: &[Portion], y: &Zone, slip: [f64; 3], reach: f64) -> Vec<Portion> {
    portions
        .iter()
        .map(|p| {
            let mut m = p.mesh.clone();
            cut::drag(&mut m, y, slip, reach, Some(2.0 * reach));
            Portion {
                sides: p.sides.clone(),
                mesh: m,
            }
        })
        .collect()
}

fn cut_failed(
    model: &Model,
    spans: &crate::model::SourceMap,
    k: usize,
    e: &cut::CutError,
) -> Diagnostic {
    let r = &model.relations[k];
    Diagnostic::error(
        codes::CUT_FAILED,
        format!(
            "`{} {} {}` cannot be built",
            model.faults[r.younger.index()].name,
            r.kind.verb(),
            model.faults[r.older.index()].name
        ),
    )
    .primary(spans.relations[k], e.to_string())
}

fn slit_warning(model: &Model, spans: &crate::model::SourceMap, job: &CutJob) -> Diagnostic {
    let r = &model.relations[job.relation];
    let (y, x) = (
        &model.faults[r.younger.index()].name,
        &model.faults[r.older.index()].name,
    );
    let mut d = Diagnostic::warning(
        codes::CUT_ENDS_INSIDE,
        format!("`{y}` ends inside `{x}`: `{x}` is dragged along a slit, not split"),
    )
    .primary(spans.relations[job.relation], "this cut")
    .with_note(format!(
        "`{y}` does not divide `{x}` within the bounds; the slip tapers to zero at `{y}`'s edge and `{x}` keeps one part"
    ));
    if job.mode == CutMode::Large {
        d = d.with_note(
            "large displacement needs two separate parts, so this cut falls back to small",
        );
    }
    d.with_help(format!("extend `{y}` across `{x}`, or make it abut `{x}`"))
}
