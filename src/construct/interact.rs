//! The interaction stage: the model's relations become geometry, fault by
//! fault in construction order (docs/language.md, the NURBS paper's section 3.2).
//!
//! When fault Y is built, first each `Y abuts X` trims Y at X's zone (the
//! side of X holding the smaller share of Y's area is dropped), then each
//! `Y cuts X` splits every current part of X into the part on Y's hanging
//! wall and the part on its footwall, both ending on Y's faces, the
//! hanging-wall one displaced by the slip projected onto Y:
//!
//! - `large`: the hanging-wall part is X moved as Y's block, then cut;
//!   X is built past the bounds by the sum of the slips of its cuts (the
//!   bounds clip comes after this stage), so no gap opens at the model's edge.
//! - `small`: X is dragged across Y's zone ([`cut::drag`]), the drag
//!   reaching max(2 t_Y, 2 |slip|) beyond Y's faces, then Y's zone is cut out.
//! - Where Y ends inside a part of X (the cut would run along Y's tangent
//!   continuation), X is not split: it is dragged with the slip tapering to
//!   zero at Y's edge, Y's zone is cut out of it where Y exists (a notch,
//!   [`notch::cut_out`]), and a warning says so (large falls back to small).
//! - The slip is the cutting fault's, projected once onto its mean normal,
//!   and applied as one field tapering to zero at its tip lines
//!   (`kinematics`, `geometry::field`): every older fault it does not cut
//!   moves with the block too, so junctions between older faults stay
//!   sealed; every face a cut or abut makes keeps its border points with its
//!   part (`seal`).
//!
//! Each fault's parts depend only on its own relations and the fields of the
//! younger faults (every other fault is read through its mid-surface), so
//! the faults are built in
//! parallel, and the parts of one in parallel within a cut; each result
//! depends only on its inputs, so the bytes are the same for any thread
//! count.

use rayon::prelude::*;

use crate::check::{Checked, Resolved};
use crate::diag::{codes, Diagnostic};
use crate::geometry::cut::{self, Piece, Side, Zone};
use crate::geometry::field::{Field, Motion, Reach};
use crate::geometry::foot::Projector;
use crate::geometry::junction::{distances, Bounds, Displacement, Junction, TracePiece};
use crate::geometry::mesh::TriMesh;
use crate::geometry::notch;
use crate::geometry::nurbs::Surface;
use crate::geometry::refine;
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::trace;
use crate::geometry::vec3::{add, sub};
use crate::model::CutMode;
use crate::model::{FaultId, Model, PerFault, RelationId};

use super::along;
use super::bodies::FaultGeometry;
use super::kinematics::{self, Keyed};
use super::network::{Measurement, Seal};
use super::seal::{self, Joint};

/// One fault as the stage receives it, in construction order.
pub struct Source<'a> {
    pub id: FaultId,
    pub surface: &'a Surface,
    /// The mid-surface samples the body was built from.
    pub grid: &'a SurfaceGrid,
    pub thickness: f64,
    /// Some relation changes it (it is cut, or abuts).
    pub touched: bool,
}

/// A part of a fault: the side it lies on of each fault that cut it, in
/// construction order, its mesh, and the junctions its cuts and abuts made
/// (moved with it since).
#[derive(Clone, Debug, Default)]
pub struct Portion {
    pub sides: Vec<(FaultId, Side)>,
    pub mesh: TriMesh,
    pub joints: Vec<Joint>,
}

/// What the stage returns: the parts of each fault (in construction order),
/// the measurements of each cut and the seal of each cut and abut (by
/// relation index), the trace of each abut (by relation index, as
/// [`Measurement::trace`]) and warnings.
pub struct Interacted {
    pub parts: Vec<Vec<Portion>>,
    pub measured: Vec<(RelationId, Measurement)>,
    pub seals: Vec<(RelationId, Seal)>,
    pub abut_traces: Vec<(RelationId, Vec<[[f64; 3]; 2]>)>,
    pub warnings: Vec<Diagnostic>,
}

/// A cut to apply: relation index, mode and the cutting fault's field with
/// the applied slip (projected onto the cutting fault).
struct CutJob<'a> {
    relation: usize,
    mode: CutMode,
    field: Field<'a>,
    /// Whether a fault that ends on X (abuts it, or X cuts it) is moved by
    /// Y too: a small cut then refines the parts of X it drags, so that
    /// their faces follow the drag as closely as that fault's junction on
    /// them, whose points Y moves with the drag.
    refine: bool,
}

/// Every part moved by a younger fault's field that does not cut them
/// (`motion`: a step across it, or the drag), its junctions alike; a part
/// with vertices on both sides of the fault (they cross without a relation)
/// is dragged, not torn.
fn moved_by(own: Vec<Portion>, field: &Field, motion: Motion) -> Vec<Portion> {
    let mut boxes: Vec<Option<Bounds>> = own.iter().map(extent).collect();
    moved_within(own, &mut boxes, field, motion)
}

/// The box of a part's mesh and of its junctions' points.
fn extent(p: &Portion) -> Option<Bounds> {
    let points = p.joints.iter().flat_map(|j| &j.points);
    p.mesh.positions.iter().chain(points).fold(None, |b, &q| {
        Some(b.map_or((q, q), |(lo, hi): Bounds| {
            (
                [0, 1, 2].map(|k| lo[k].min(q[k])),
                [0, 1, 2].map(|k| hi[k].max(q[k])),
            )
        }))
    })
}

/// [`moved_by`] with each part's [`extent`] known and kept up to date: a
/// part the field does not reach, or moves by the whole slip, is decided
/// from its box ([`Field::over`]), without a walk per vertex, so the many
/// fields that only carry a part along (or pass it by) cost little.
fn moved_within(
    own: Vec<Portion>,
    boxes: &mut [Option<Bounds>],
    field: &Field,
    motion: Motion,
) -> Vec<Portion> {
    let reach: Vec<Reach> = boxes
        .iter()
        .map(|b| b.map_or(Reach::None, |b| field.over(b, motion)))
        .collect();
    if reach.iter().all(|&r| r == Reach::None) {
        return own;
    }
    let slip = field.slip;
    let moved: Vec<Portion> = own
        .into_par_iter()
        .zip(reach.par_iter())
        .map(|(mut p, &r)| match r {
            Reach::None => p,
            Reach::Whole => {
                // The bits the field gives each point there: p + slip.
                p.mesh = cut::translate(&p.mesh, slip);
                p.joints = seal::translated(&p.joints, slip);
                p
            }
            Reach::Mixed => {
                let motion = if motion == Motion::Step && field.straddles(&p.mesh) {
                    Motion::Drag
                } else {
                    motion
                };
                let before = p.mesh.clone();
                kinematics::displace(field, &mut p.mesh, motion);
                if folded(&before, &p.mesh) {
                    // A field too steep for this part (a large slip over a
                    // short taper, or a drag across a thin part) would turn
                    // triangles over: the part stays where it was, and a
                    // junction that opens for it is reported (W0706).
                    p.mesh = before;
                    return p;
                }
                p.joints = seal::moved(&p.joints, field, motion);
                p
            }
        })
        .collect();
    for ((b, r), p) in boxes.iter_mut().zip(reach).zip(&moved) {
        match r {
            Reach::None => {}
            // Rounding is monotone: the box moves with its points exactly.
            Reach::Whole => *b = b.map(|(lo, hi)| (add(lo, slip), add(hi, slip))),
            Reach::Mixed => *b = extent(p),
        }
    }
    moved
}

/// Whether every part clips to the bounds as the construction later clips
/// it (a fold shows there: the clip's cap does not close).
fn clips(parts: &[Portion], bounds: Option<([f64; 3], [f64; 3])>, closed: bool) -> bool {
    let Some((lo, hi)) = bounds else {
        return true;
    };
    parts.iter().all(|p| {
        let mut copy = p.mesh.clone();
        crate::geometry::clip::clip_in_place(&mut copy, lo, hi, closed).is_ok()
    })
}

/// Whether a move turned a triangle of `before` over (its normal against
/// the old one) or collapsed it.
fn folded(before: &TriMesh, after: &TriMesh) -> bool {
    before
        .triangle_cross_products()
        .zip(after.triangle_cross_products())
        .any(|(a, b)| {
            let (la, lb) = (
                crate::geometry::vec3::norm(a),
                crate::geometry::vec3::norm(b),
            );
            la > 0.0 && (lb <= 1e-12 * la || crate::geometry::vec3::dot(a, b) <= 0.0)
        })
}

/// What the stage reads of each fault, in construction order.
pub(super) fn sources<'a>(
    checked: &Checked,
    geometry: &'a [FaultGeometry],
    surfaces: &'a [Surface],
    touched: &PerFault<bool>,
) -> Vec<Source<'a>> {
    geometry
        .iter()
        .zip(surfaces)
        .map(|(g, surface)| Source {
            id: g.id,
            surface,
            grid: &g.grid,
            thickness: checked.model().fault(g.id).thickness,
            touched: touched[g.id],
        })
        .collect()
}

/// Runs every relation of the model on `sources` (in construction order),
/// whose bodies are `bodies`: clipped to the bounds grown by the slips that
/// move them if touched, else to the bounds. Each body is taken, not copied:
/// it becomes the fault's first part (an untouched one goes to the output as
/// it is). `snap` is how close to a face a vertex is moved onto it; the
/// bounds limit the measured traces.
///
/// A relation changes only the parts of one fault (the older one of a cut,
/// the younger one of an abut), and reads the other only through its
/// mid-surface and thickness. So each fault's parts are built on their own,
/// in parallel: its abuts, then the cuts by its younger faults in
/// construction order, which is the order the model asks for.
pub fn interact(
    checked: &Checked,
    sources: Vec<Source<'_>>,
    bodies: Vec<TriMesh>,
    snap: f64,
) -> Result<Interacted, Vec<Diagnostic>> {
    let (model, spans, plan) = (checked.model(), checked.spans(), &checked.plan);
    let bounds = model.frame.bounds.map(|b| (b.min, b.max));
    let rank = &plan.rank;
    let projectors: Vec<Projector> = sources
        .par_iter()
        .map(|s| Projector::new(s.surface, s.grid))
        .collect();
    let zones: Vec<Zone> = (0..sources.len())
        .map(|r| Zone {
            proj: &projectors[r],
            half: sources[r].thickness / 2.0,
            snap,
        })
        .collect();
    let zone = |r: usize| zones[r];
    // Each cut's slip, projected once onto its younger fault.
    let (slips, slip_warnings) = kinematics::block_slips(checked, &projectors);
    // Each younger fault's field, and where each abut meets its older fault.
    let grids: Vec<&SurfaceGrid> = sources.iter().map(|s| s.grid).collect();
    let kin = kinematics::fields(checked, &zones, &grids, &slips, bounds);
    // One fault's parts, measurements, abut traces, warnings and errors
    // (diagnostics in
    // the order of the relations' faults in construction order: (younger,
    // abut before cut, older)).
    type Built = (
        Vec<Portion>,
        Vec<(RelationId, Measurement)>,
        Vec<(RelationId, Vec<[[f64; 3]; 2]>)>,
        Vec<Keyed>,
        Vec<Keyed>,
    );
    // `fields`: whether the younger faults that do not cut X move it.
    let build = |x: usize, src: &Source, body: TriMesh, fields: bool| -> Built {
        let (mut warnings, mut errors, mut measured) = (Vec::new(), Vec::new(), Vec::new());
        let mut traces = Vec::new();
        let mut own = vec![Portion {
            sides: Vec::new(),
            mesh: body,
            joints: Vec::new(),
        }];
        if !src.touched {
            // Goes to the output as it is.
            return (own, measured, traces, warnings, errors);
        }
        // The faults that end on X (abut it, or X cuts them), by rank.
        let ending: Vec<usize> = plan
            .relations
            .iter()
            .filter_map(|r| match *r {
                Resolved::Abut { younger, older } if older == src.id => Some(rank[younger]),
                Resolved::Cut { younger, older, .. } if younger == src.id => Some(rank[older]),
                _ => None,
            })
            .collect();
        let mut abuts: Vec<(usize, usize)> = plan
            .relations
            .iter()
            .enumerate()
            .filter(|(_, r)| matches!(r, Resolved::Abut { younger, .. } if *younger == src.id))
            .map(|(k, r)| (rank[r.older()], k))
            .collect();
        abuts.sort_unstable();
        for (o, k) in abuts {
            // X as placed now: moved by the fields of the faults built
            // between X and Y, where Y meets it.
            let against = Against {
                zone: zone(o),
                fault: sources[o].id,
                relation: k,
                placed: kin.placement(k),
                shift: kin.shifts[k],
            };
            match abut(&own, &against, src.thickness > 0.0) {
                Ok(trimmed) => {
                    own = trimmed;
                    let trace = abut_trace(src.grid, &against, bounds);
                    traces.push((RelationId(k as u32), trace));
                }
                Err(e) => errors.push(((x, 0, o), cut_failed(model, spans, k, &e))),
            }
        }
        // Every younger fault that moves X, in construction order: its
        // cut, or its field alone. The parts' boxes are kept between the
        // fields that do not cut X (a cut makes new parts).
        let mut boxes: Option<Vec<Option<Bounds>>> = None;
        for (y, cut) in kin.moves(x) {
            let Some(mover) = &kin.movers[y] else {
                continue;
            };
            let Some(k) = cut else {
                if fields {
                    let boxes = boxes.get_or_insert_with(|| own.iter().map(extent).collect());
                    own = moved_within(own, boxes, &mover.field, mover.uncut);
                }
                continue;
            };
            boxes = None;
            let (Resolved::Cut { mode, .. }, Some(slip)) = (&plan.relations[k], slips[k]) else {
                continue;
            };
            let job = CutJob {
                relation: k,
                mode: *mode,
                field: mover.field.with_slip(slip),
                refine: ending
                    .iter()
                    .any(|&w| kin.moves(w).iter().any(|m| m.0 == y)),
            };
            let spacing = projectors[x].margin();
            match cut_fault(&own, src, sources[y].id, &job, bounds, spacing) {
                Ok(done) => {
                    if let Some(notched) = done.slit {
                        let w = slit_warning(model, spans, &job, notched);
                        warnings.push(((y, 1, x), w));
                    }
                    own = done.portions;
                    measured.push((RelationId(k as u32), done.measurement));
                }
                Err(e) => errors.push(((y, 1, x), cut_failed(model, spans, k, &e))),
            }
        }
        (own, measured, traces, warnings, errors)
    };
    let built: Vec<Built> = sources
        .par_iter()
        .zip(bodies)
        .enumerate()
        .map(|(x, (src, body))| {
            // Only a fault some uncut field reaches needs the clip tried
            // here (the bounds clip comes after this stage for every part),
            // and only its body is kept for a second try.
            let uncut = src.touched
                && kin
                    .moves(x)
                    .into_iter()
                    .any(|(y, cut)| cut.is_none() && kin.movers[y].is_some());
            if !uncut {
                return build(x, src, body, true);
            }
            let b = build(x, src, body.clone(), true);
            if b.4.is_empty() && !clips(&b.0, bounds, src.thickness > 0.0) {
                // The fields of the faults that do not cut X folded a part
                // of it past repair (the bounds clip cannot close it): X is
                // built without them, and the junctions that open for it
                // are reported (W0706).
                return build(x, src, body, false);
            }
            b
        })
        .collect();
    let mut parts = Vec::with_capacity(built.len());
    let (mut measured, mut warnings, mut errors) = (Vec::new(), slip_warnings, Vec::new());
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
    let (seals, opened) = seal::measure(&seal::Network {
        checked,
        parts: &parts,
        projectors: &projectors,
        slips: &slips,
        bounds,
    });
    warnings.extend(opened);
    abut_traces.sort_by_key(|t| t.0);
    Ok(Interacted {
        parts,
        measured,
        seals,
        abut_traces,
        warnings: unkey(warnings),
    })
}

/// The older fault of an abut as the younger meets it.
struct Against<'a, 'k> {
    zone: Zone<'a>,
    fault: FaultId,
    relation: usize,
    /// Where X was when Y formed (see [`kinematics::Placement`]).
    placed: kinematics::Placement<'k, 'a>,
    /// X's displacement at the middle of the junction
    /// ([`kinematics::abut_shift`]): the rigid fallback of [`abut`].
    shift: [f64; 3],
}

/// The frame Y is cut in when it abuts X: X's own, reached from the model's
/// through the fields that moved X point by point (`Walked`), or by one
/// shift, X's displacement at the middle of the junction (`Rigid`, exact for
/// a rigid move).
#[derive(Clone, Copy)]
enum Frame<'p, 'k, 'a> {
    Walked(&'p kinematics::Placement<'k, 'a>),
    Rigid([f64; 3]),
}

impl Frame<'_, '_, '_> {
    /// The farthest any point is carried between the two frames.
    fn carries(&self) -> f64 {
        match self {
            Frame::Walked(placed) => placed.largest_move(),
            Frame::Rigid(shift) => crate::geometry::vec3::norm(*shift),
        }
    }

    /// `points` (where Y is) in X's frame.
    fn back(&self, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
        match self {
            Frame::Walked(placed) => placed.back(points),
            Frame::Rigid(shift) => points.iter().map(|&p| sub(p, *shift)).collect(),
        }
    }

    /// `mesh` (in X's frame) moved as X was, normals with it.
    fn forward(&self, mesh: &mut TriMesh) {
        match self {
            Frame::Walked(placed) => placed.forward(mesh),
            Frame::Rigid(shift) => *mesh = cut::translate(mesh, *shift),
        }
    }

    /// `points` (in X's frame) moved as X was.
    fn forward_points(&self, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
        match self {
            Frame::Walked(placed) => placed.forward_points(points),
            Frame::Rigid(shift) => points.iter().map(|&p| add(p, *shift)).collect(),
        }
    }
}

/// Positions by their bits: the points of Y in X's frame, and where each
/// was (what a cut keeps of them goes back there exactly).
type Walked = crate::geometry::FastMap<[u64; 3], [f64; 3]>;

/// Where a point lies for a cut at X's zone made in X's frame: clear of the
/// zone on its hanging wall (+1) or footwall (-1) however the frame carries
/// it, or near enough that the cut may reach it (0).
///
/// A point carried by at most `carried` changes its signed distance from X
/// by at most about twice that (X's tangent continuation past its edges
/// included, as [`crate::geometry::field`] and the cut's own classification
/// assume), and the quick distance is within its error bound and a sample
/// spacing of the exact one: a point farther from the zone than those and
/// the snap is not cut, moved or snapped by the cut, and is kept whole on
/// the side it is on in either frame.
fn clearance(zone: &Zone, points: &[[f64; 3]], carried: f64) -> Vec<i8> {
    let proj = zone.proj;
    let spare = zone.half + zone.snap + 2.0 * carried + proj.margin();
    let mut hint = (0, 0);
    points
        .iter()
        .map(|&p| {
            let quick = proj.side_hint(p, &mut hint);
            let clear = quick.abs() - proj.hint_error(quick) - spare;
            if clear > 0.0 {
                quick.signum() as i8
            } else {
                0
            }
        })
        .collect()
}

/// The points to take to X's frame: every one near X's zone, and every
/// corner of a cell (a triangle, or a grid's quad) whose corners are not
/// all clear on one side (an edge of it may cross the zone, and the cut
/// places its crossing from both ends).
fn to_walk<'c>(clear: &[i8], cells: impl Iterator<Item = &'c [u32]>) -> Vec<bool> {
    let mut walk: Vec<bool> = clear.iter().map(|&c| c == 0).collect();
    for cell in cells {
        let first = clear[cell[0] as usize];
        if first == 0 || cell.iter().any(|&i| clear[i as usize] != first) {
            for &i in cell {
                walk[i as usize] = true;
            }
        }
    }
    walk
}

/// `points` in X's frame where `walk` says so (the others stay: no cut
/// reaches them), each remembered with where it was.
fn walked_back(
    frame: Frame,
    points: &[[f64; 3]],
    walk: &[bool],
    walked: &mut Walked,
) -> Vec<[f64; 3]> {
    // Each position once: its copies (a body's rim vertices, a cut's
    // border) go to the same bits ([`kinematics::rejoin`]).
    let mut first: crate::geometry::FastMap<[u64; 3], usize> = Default::default();
    let mut picked: Vec<[f64; 3]> = Vec::new();
    let slot: Vec<Option<usize>> = points
        .iter()
        .zip(walk)
        .map(|(&p, &w)| {
            w.then(|| {
                *first.entry(kinematics::key(p)).or_insert_with(|| {
                    picked.push(p);
                    picked.len() - 1
                })
            })
        })
        .collect();
    let back = frame.back(&picked);
    let out: Vec<[f64; 3]> = points
        .iter()
        .zip(slot)
        .map(|(&p, s)| s.map_or(p, |k| back[k]))
        .collect();
    for (b, &p) in out.iter().zip(points) {
        walked.insert(b.map(f64::to_bits), p);
    }
    out
}

/// `mesh` from X's frame back where Y is: the points of Y as they were,
/// the new ones (on X's face) moved as X was.
fn placed(frame: Frame, mut mesh: TriMesh, walked: &Walked) -> TriMesh {
    let new: Vec<usize> = (0..mesh.positions.len())
        .filter(|&i| !walked.contains_key(&mesh.positions[i].map(f64::to_bits)))
        .collect();
    let mut moved = TriMesh {
        positions: new.iter().map(|&i| mesh.positions[i]).collect(),
        normals: new.iter().map(|&i| mesh.normals[i]).collect(),
        triangles: Vec::new(),
    };
    frame.forward(&mut moved);
    for p in mesh.positions.iter_mut() {
        if let Some(&q) = walked.get(&p.map(f64::to_bits)) {
            *p = q;
        }
    }
    for (k, &i) in new.iter().enumerate() {
        mesh.positions[i] = moved.positions[k];
        mesh.normals[i] = moved.normals[k];
    }
    mesh
}

/// Joint points from X's frame, as [`placed`] moves vertices.
fn placed_joints(frame: Frame, joints: Vec<Joint>, walked: &Walked) -> Vec<Joint> {
    joints
        .into_iter()
        .map(|j| {
            let forward = frame.forward_points(&j.points);
            let points = j
                .points
                .iter()
                .zip(forward)
                .map(|(b, f)| walked.get(&b.map(f64::to_bits)).copied().unwrap_or(f))
                .collect();
            Joint { points, ..j }
        })
        .collect()
}

/// Y trimmed at X's zone as X is placed: each portion's two sides, the side
/// with the smaller total area dropped (and what lies inside the zone).
/// Cut in X's frame (Y walked back through the fields that moved X, then
/// the cut walked forward again), so the abut face lies on X as placed
/// along the whole junction; an unmoved X is cut in place.
///
/// Where the walk back tears Y (a point of Y near the face of a step that
/// moved X has no point of X's frame that the step moves onto it), the cut
/// in X's frame cannot close: Y is then cut with X moved rigidly by its
/// displacement at the middle of the junction, and the seal measure reports
/// the junction if it opens (W0706).
fn abut(own: &[Portion], x: &Against, closed: bool) -> Result<Vec<Portion>, cut::CutError> {
    if x.placed.unmoved() {
        return abut_in_place(own, x, closed);
    }
    abut_in(own, x, Frame::Walked(&x.placed), closed)
        .or_else(|_| abut_in(own, x, Frame::Rigid(x.shift), closed))
}

/// One portion's two sides at X's zone, its junctions kept on each and the
/// new border added (`sides`: where the portion's mesh and junction points
/// were cut, in the frame they were cut in).
fn trimmed(
    p: &Portion,
    x: &Against,
    (mesh, joints): (&TriMesh, &[Joint]),
    closed: bool,
) -> Result<[(TriMesh, Vec<Joint>); 2], cut::CutError> {
    let (hw, fw) = cut::sides(mesh, mesh, &x.zone, closed)?;
    Ok(
        [(Side::Hanging, hw), (Side::Foot, fw)].map(|(side, piece)| {
            if piece.mesh.triangles.is_empty() {
                return (piece.mesh, Vec::new());
            }
            let mut kept = seal::kept(joints, &x.zone, side);
            kept.extend(Joint::of_border(
                x.relation,
                x.fault,
                p.sides.len(),
                &piece.border,
            ));
            (piece.mesh, kept)
        }),
    )
}

/// The side of the trimmed pieces Y keeps: the one with the larger area.
fn larger_side(sides: [Vec<Portion>; 2]) -> Vec<Portion> {
    let area = |s: &[Portion]| s.iter().map(|p| p.mesh.area()).sum::<f64>();
    let [hw, fw] = sides;
    if area(&hw) >= area(&fw) {
        hw
    } else {
        fw
    }
}

/// [`abut`] against an X that has not moved: cut where Y is.
fn abut_in_place(
    own: &[Portion],
    x: &Against,
    closed: bool,
) -> Result<Vec<Portion>, cut::CutError> {
    let mut sides: [Vec<Portion>; 2] = [Vec::new(), Vec::new()];
    for p in own {
        let pieces = trimmed(p, x, (&p.mesh, &p.joints), closed)?;
        for (k, (mesh, joints)) in pieces.into_iter().enumerate() {
            if !mesh.triangles.is_empty() {
                sides[k].push(Portion {
                    sides: p.sides.clone(),
                    mesh,
                    joints,
                });
            }
        }
    }
    Ok(larger_side(sides))
}

/// [`abut`] in X's frame: for each portion, the points the cut can reach
/// ([`clearance`]) taken back to X's frame (the others stay as they are),
/// cut, and the new points moved forward as X was; the points of Y the cut
/// keeps go back where they were, bit for bit.
fn abut_in(
    own: &[Portion],
    x: &Against,
    frame: Frame,
    closed: bool,
) -> Result<Vec<Portion>, cut::CutError> {
    let carried = frame.carries();
    let mut sides: [Vec<Portion>; 2] = [Vec::new(), Vec::new()];
    for p in own {
        let mut walked = Walked::default();
        let clear = clearance(&x.zone, &p.mesh.positions, carried);
        let walk = to_walk(&clear, p.mesh.triangles.iter().map(|t| &t[..]));
        let mesh = TriMesh {
            positions: walked_back(frame, &p.mesh.positions, &walk, &mut walked),
            normals: p.mesh.normals.clone(),
            triangles: p.mesh.triangles.clone(),
        };
        let joints: Vec<Joint> = p
            .joints
            .iter()
            .map(|j| {
                let clear = clearance(&x.zone, &j.points, carried);
                let walk: Vec<bool> = clear.iter().map(|&c| c == 0).collect();
                Joint {
                    points: walked_back(frame, &j.points, &walk, &mut walked),
                    ..j.clone()
                }
            })
            .collect();
        let pieces = trimmed(p, x, (&mesh, &joints), closed)?;
        for (k, (mesh, joints)) in pieces.into_iter().enumerate() {
            if !mesh.triangles.is_empty() {
                sides[k].push(Portion {
                    sides: p.sides.clone(),
                    mesh: placed(frame, mesh, &walked),
                    joints: placed_joints(frame, joints, &walked),
                });
            }
        }
    }
    Ok(larger_side(sides))
}

/// Where Y's mid-surface (sampled as `g`) meets X's proper, inside the
/// bounds: the abut's intersection line, as loose segments.
/// Y's trace on X as X is placed: found in X's frame (Y walked back through
/// the fields that moved X), then walked forward again.
fn abut_trace(
    g: &SurfaceGrid,
    x: &Against,
    bounds: Option<([f64; 3], [f64; 3])>,
) -> Vec<[[f64; 3]; 2]> {
    let back = x.placed.back(&g.positions);
    let d = distances(g.nu, g.nv, &back, &x.zone, &[0.0]);
    let within =
        |p: [f64; 3]| bounds.is_none_or(|(lo, hi)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]));
    let on: Vec<[[f64; 3]; 2]> = Junction {
        y: &x.zone,
        bounds: None,
    }
    .level_trace((g.nu, g.nv), &back, &d, 0.0)
    .into_iter()
    .filter(|t| t.on_y)
    .map(|t| t.segment)
    .collect();
    let ends: Vec<[f64; 3]> = on.iter().flatten().copied().collect();
    let ends = x.placed.forward_points(&ends);
    ends.chunks_exact(2)
        .map(|s| [s[0], s[1]])
        .filter(|s| within(s[0]) && within(s[1]))
        .collect()
}

/// The result of cutting every part of one fault.
struct CutDone {
    portions: Vec<Portion>,
    measurement: Measurement,
    /// Y ends inside X: not split, dragged with a taper.
    /// Whether Y's zone was cut out of every part.
    slit: Option<bool>,
}

fn cut_fault(
    portions: &[Portion],
    older: &Source,
    yid: FaultId,
    job: &CutJob,
    bounds: Option<([f64; 3], [f64; 3])>,
    // The older fault's sample spacing.
    x_spacing: f64,
) -> Result<CutDone, cut::CutError> {
    let closed = older.thickness > 0.0;
    let field = &job.field;
    let y = &field.zone;
    let reach = field.reach;
    let g = older.grid;
    // X's mid-surface against Y's: the trace, whether Y divides X inside the
    // bounds (every trace point has its foot on Y proper). The distances also serve the offset measurement, at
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
    let slip = field.slip;

    let mut pieces: Vec<(&Portion, Side, Piece, Vec<Joint>)> = Vec::new();
    let mut deviation: f64 = 0.0;
    if !slit && !apart {
        // The parts of X are cut in parallel, collected in order; each
        // part's junctions move with it, and each piece keeps those on its
        // side.
        type Cut = Result<((Piece, Vec<Joint>), (Piece, Vec<Joint>)), cut::CutError>;
        let cut: Vec<Cut> = portions
            .par_iter()
            .map(|p| {
                let (hw_joints, fw_joints, (hw, fw)) = match job.mode {
                    CutMode::Large => {
                        // The whole part moved as Y's hanging wall, then
                        // that side cut from it: its cut face lies on Y.
                        let mut moved = p.mesh.clone();
                        kinematics::displace(field, &mut moved, Motion::Block);
                        let mut joints = seal::moved(&p.joints, field, Motion::Block);
                        // Along a curved Y the block slides along Y's
                        // surface (unless that would fold the part).
                        if let Some(mut carried) = along::carry_mesh(y, &p.mesh, &moved, field.band)
                        {
                            kinematics::rejoin(&p.mesh.positions, &mut carried.positions);
                            if !folded(&moved, &carried) {
                                moved = carried;
                                joints = carried_joints(y, &p.joints, joints, field.band);
                            }
                        }
                        (
                            joints,
                            p.joints.clone(),
                            cut::sides(&moved, &p.mesh, y, closed)?,
                        )
                    }
                    CutMode::Small => {
                        // Refined where the drag bends it if Y moves a fault
                        // ending on X too, so that its faces follow the drag as closely as
                        // the junctions ending on them, whose points move with
                        // the drag exactly (the seal measures them on this
                        // mesh); not where a split would turn a piece over.
                        let mut m = p.mesh.clone();
                        kinematics::displace(field, &mut m, Motion::Drag);
                        if job.refine {
                            m = refine::moved_refined(&p.mesh, m, field, Motion::Drag);
                        }
                        let joints = seal::moved(&p.joints, field, Motion::Drag);
                        (joints.clone(), joints, cut::sides(&m, &m, y, closed)?)
                    }
                };
                let since = p.sides.len() + 1;
                let mut hw_joints = seal::kept(&hw_joints, y, Side::Hanging);
                hw_joints.extend(Joint::of_border(job.relation, yid, since, &hw.border));
                let mut fw_joints = seal::kept(&fw_joints, y, Side::Foot);
                fw_joints.extend(Joint::of_border(job.relation, yid, since, &fw.border));
                Ok(((hw, hw_joints), (fw, fw_joints)))
            })
            .collect();
        for (p, c) in portions.iter().zip(cut) {
            let (hw, fw) = c?;
            for (side, (pc, joints)) in [(Side::Hanging, hw), (Side::Foot, fw)] {
                // Measured from scratch, not with the feet the cut used.
                for &(b, _) in &pc.border {
                    deviation = deviation.max((y.proj.foot(b).distance - y.level(side)).abs());
                }
                if !pc.mesh.triangles.is_empty() {
                    pieces.push((p, side, pc, joints));
                }
            }
        }
    }
    let mode = if slit { CutMode::Small } else { job.mode };
    let mut notched = false;
    let portions = if apart {
        portions.to_vec()
    } else if slit {
        let dragged = moved_by(portions.to_vec(), field, Motion::Drag);
        match slit_edge(&trace, y) {
            Some(edge) => {
                let (parts, all) = cut_out_slit(dragged, y, edge, closed, job.relation, yid)?;
                notched = all;
                parts
            }
            None => dragged,
        }
    } else {
        pieces
            .into_iter()
            .map(|(p, side, pc, joints)| {
                let mut sides = p.sides.clone();
                sides.push((yid, side));
                Portion {
                    sides,
                    mesh: pc.mesh,
                    joints,
                }
            })
            .collect()
    };
    let length = trace::length(&trace.iter().map(|t| t.segment).collect::<Vec<_>>());
    let (offset, expected) = if slit || apart {
        (None, None)
    } else {
        // X's samples as the field moved them, and the field's share of
        // the slip where X's hanging wall is measured (the median over that
        // trace: less than 1 near Y's tip lines).
        let motion = match mode {
            CutMode::Large => Motion::Block,
            CutMode::Small => Motion::Drag,
        };
        let mut shares: Vec<f64> = junction
            .level_trace((g.nu, g.nv), &g.positions, &d, measured_at)
            .iter()
            .filter(|t| t.on_y)
            .map(|t| {
                let mid = [0, 1, 2].map(|k| (t.segment[0][k] + t.segment[1][k]) / 2.0);
                field.weight(mid, Motion::Block)
            })
            .collect();
        shares.sort_by(f64::total_cmp);
        let mut positions = field.displace_points(&g.positions, motion);
        if mode == CutMode::Large {
            positions = along::carry_points(y, &g.positions, &positions, field.band);
        }
        let moved = Displacement::Moved {
            slip,
            share: shares.get(shares.len() / 2).copied().unwrap_or(1.0),
            positions,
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
        slit: slit.then_some(notched),
    })
}

/// The junctions of a part (`before` the move, `moved` rigidly as Y's
/// block) carried along Y with it ([`along`]).
fn carried_joints(y: &Zone, before: &[Joint], moved: Vec<Joint>, near: f64) -> Vec<Joint> {
    before
        .iter()
        .zip(moved)
        .map(|(b, m)| Joint {
            points: along::carry_points(y, &b.points, &m.points, near),
            ..m
        })
        .collect()
}

/// The edge of Y that X's trace leaves Y by, if it is one edge (a notch
/// bounded by one end); `None` where it leaves by several (Y's continuation
/// past another edge would be cut out too).
fn slit_edge(trace: &[TracePiece], y: &Zone) -> Option<notch::Edge> {
    let mut edges = trace
        .iter()
        .filter(|t| !t.on_y)
        .flat_map(|t| t.segment)
        .map(|p| y.proj.foot(p))
        .filter(|f| !f.inside)
        .map(|f| notch::Edge::of(&f));
    let first = edges.next()?;
    edges.all(|e| e == first).then_some(first)
}

/// Y's zone cut out of each dragged part where Y exists, the notch's faces
/// kept as the part's junction on Y. A part the notch would not leave a
/// closed surface turned the way its normals point is kept as dragged (the
/// notch's chart unfolds one end plane; a Y curving away from it inside X
/// can fold the cap).
fn cut_out_slit(
    dragged: Vec<Portion>,
    y: &Zone,
    edge: notch::Edge,
    closed: bool,
    relation: usize,
    yid: FaultId,
) -> Result<(Vec<Portion>, bool), cut::CutError> {
    let parts: Vec<(Portion, bool)> = dragged
        .into_par_iter()
        .map(|p| {
            let piece = notch::cut_out(&p.mesh, y, edge, closed)?;
            let closed_ok = !closed || piece.mesh.topology_welded().is_closed_manifold();
            if !closed_ok || !notch::follows_normals(&piece.mesh) {
                return Ok((p, false));
            }
            let mut joints = p.joints;
            let since = p.sides.len();
            joints.extend(Joint::of_border(relation, yid, since, &piece.border));
            Ok((
                Portion {
                    sides: p.sides,
                    mesh: piece.mesh,
                    joints,
                },
                true,
            ))
        })
        .collect::<Result<_, cut::CutError>>()?;
    let all = parts.iter().all(|p| p.1);
    Ok((parts.into_iter().map(|p| p.0).collect(), all))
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

fn slit_warning(
    model: &Model,
    spans: &crate::model::SourceMap,
    job: &CutJob,
    notched: bool,
) -> Diagnostic {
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
    d = d.with_note(if notched {
        format!("`{y}`'s zone is cut out of `{x}` up to `{y}`'s edge (a notch)")
    } else {
        format!(
            "`{y}`'s zone is not cut out of `{x}`: `{x}`'s trace leaves `{y}` by more than one edge, or the notch would not leave a closed surface"
        )
    });
    if job.mode == CutMode::Large {
        d = d.with_note(
            "large displacement needs two separate parts, so this cut falls back to small",
        );
    }
    d.with_help(format!("extend `{y}` across `{x}`, or make it abut `{x}`"))
}
