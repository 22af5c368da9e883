//! Junction records and how well they stay sealed.
//!
//! Every face a cut or an abut makes is a junction: its border points lie on
//! a face of the fault the part ends on. A part keeps those points
//! ([`Joint`]) through the rest of the construction: every later move of
//! the part moves them alike, and a later cut keeps, with each piece, those
//! on its side. At the end each relation's points are measured against the
//! final parts of the fault they end on ([`measure`]): the largest
//! nearest-point distance is the junction's gap (the points lie on that
//! fault's face, which is its body's surface, so a sealed junction measures
//! the mesh's sag). A gap that a later fault V opened, by moving one side and
//! not the other, gives W0706 with the relation that would seal it.

use rayon::prelude::*;

use crate::check::{Checked, Resolved};
use crate::diag::{codes, point, round, Diagnostic};
use crate::geometry::bvh::Bvh;
use crate::geometry::cut::{Side, Zone};
use crate::geometry::field::{Field, Motion};
use crate::geometry::foot::{Foot, Projector};
use crate::geometry::junction::Bounds;
use crate::geometry::mesh::TriMesh;
use crate::geometry::vec3::{add, norm};
use crate::model::{FaultId, RelationId};

use super::interact::Portion;
use super::kinematics::{Keyed, SLIP_NORMAL_SHARE};
use super::network::Seal;

/// The border a cut or an abut left on a part.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The relation (model index) that made it.
    pub relation: usize,
    /// The fault whose face it lies on.
    pub on: FaultId,
    /// How many sides the part had when it was made: the later ones are the
    /// cuts that have moved it since.
    pub since: usize,
    pub points: Vec<[f64; 3]>,
}

impl Joint {
    /// The joint of a cut's border, `None` if the cut left none.
    pub fn of_border(
        relation: usize,
        on: FaultId,
        since: usize,
        border: &[([f64; 3], Foot)],
    ) -> Option<Joint> {
        (!border.is_empty()).then(|| Joint {
            relation,
            on,
            since,
            points: border.iter().map(|b| b.0).collect(),
        })
    }
}

/// `joints` moved rigidly by `by` (a field that carries a whole part along).
pub fn translated(joints: &[Joint], by: [f64; 3]) -> Vec<Joint> {
    joints
        .iter()
        .map(|j| Joint {
            points: j.points.iter().map(|&p| add(p, by)).collect(),
            ..j.clone()
        })
        .collect()
}

/// `joints` moved as [`Field::displace`] moves a mesh.
pub fn moved(joints: &[Joint], field: &Field, motion: Motion) -> Vec<Joint> {
    joints
        .iter()
        .map(|j| Joint {
            points: field.displace_points(&j.points, motion),
            ..j.clone()
        })
        .collect()
}

/// The points of `joints` beyond the zone's face on `side` (within the
/// snap distance): what stays with the piece a cut leaves there.
pub fn kept(joints: &[Joint], zone: &Zone, side: Side) -> Vec<Joint> {
    let level = zone.level(side);
    let mut hint = (0, 0);
    joints
        .iter()
        .filter_map(|j| {
            let points: Vec<[f64; 3]> = j
                .points
                .iter()
                .copied()
                .filter(|&p| {
                    let d = zone.proj.foot_near(p, &mut hint).distance;
                    match side {
                        Side::Hanging => d >= level - zone.snap,
                        Side::Foot => d <= level + zone.snap,
                    }
                })
                .collect();
            (!points.is_empty()).then(|| Joint {
                points,
                ..j.clone()
            })
        })
        .collect()
}

/// Whether `p` lies in the closed box (everywhere without one).
fn within(bounds: Option<Bounds>, p: [f64; 3]) -> bool {
    bounds.is_none_or(|(lo, hi)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]))
}

/// One joint as measured: its largest gap and where.
struct Measured {
    /// Index of the fault holding the joint, in construction order.
    holder: usize,
    portion: usize,
    joint: usize,
    gap: f64,
    at: [f64; 3],
    points: usize,
}

/// What the measurement reads: the faults in construction order.
pub(super) struct Network<'a> {
    pub checked: &'a Checked,
    /// Each fault's final parts (an untouched fault's body as built).
    pub parts: &'a [Vec<Portion>],
    pub projectors: &'a [Projector<'a>],
    pub slips: &'a [Option<[f64; 3]>],
    pub bounds: Option<Bounds>,
}

/// Each relation's seal (the largest gap of its joints inside the bounds
/// from the final parts of the fault they end on) and W0706 for each gap a
/// later fault opened.
pub(super) fn measure(n: &Network) -> (Vec<(RelationId, Seal)>, Vec<Keyed>) {
    let plan = &n.checked.plan;
    let rank = &plan.rank;
    // The joints, grouped by the fault they end on (by rank); within a
    // group in (holder, part, joint) order.
    let mut groups: Vec<Vec<(usize, usize, usize)>> = vec![Vec::new(); n.parts.len()];
    for (x, own) in n.parts.iter().enumerate() {
        for (pi, p) in own.iter().enumerate() {
            for (ji, j) in p.joints.iter().enumerate() {
                groups[rank[j.on]].push((x, pi, ji));
            }
        }
    }
    // One fault's trees at a time per thread: made for the joints ending on
    // it, dropped once they are measured (a tree outweighs its mesh, and
    // every fault a cut or abut ends on would otherwise hold one at once).
    let mut measured: Vec<Measured> = groups
        .par_iter()
        .enumerate()
        .filter(|(_, g)| !g.is_empty())
        .flat_map_iter(|(on, group)| {
            let tree: Vec<(Bvh, &TriMesh)> = n.parts[on]
                .iter()
                .map(|p| (Bvh::new(&p.mesh), &p.mesh))
                .collect();
            let found: Vec<Measured> = group
                .par_iter()
                .filter_map(|&(x, pi, ji)| measure_joint(n, &tree, (x, pi, ji)))
                .collect();
            found
        })
        .collect();
    // Back in (holder, part, joint) order: ties keep the first, as before.
    measured.sort_unstable_by_key(|m| (m.holder, m.portion, m.joint));
    let mut seals: Vec<Option<Seal>> = vec![None; plan.relations.len()];
    for m in &measured {
        let j = &n.parts[m.holder][m.portion].joints[m.joint];
        let s = seals[j.relation].get_or_insert(Seal {
            gap: 0.0,
            at: m.at,
            points: 0,
        });
        s.points += m.points;
        if m.gap > s.gap {
            (s.gap, s.at) = (m.gap, m.at);
        }
    }
    let seals = seals
        .into_iter()
        .enumerate()
        .filter_map(|(k, s)| s.map(|s| (RelationId(k as u32), s)))
        .collect();
    (seals, opened(n, &measured))
}

/// One joint's largest gap from `tree` (the final parts of the fault it
/// ends on), over its points inside the bounds; `None` if none is.
fn measure_joint(
    n: &Network,
    tree: &[(Bvh, &TriMesh)],
    (x, pi, ji): (usize, usize, usize),
) -> Option<Measured> {
    let j = &n.parts[x][pi].joints[ji];
    let mut best: Option<(f64, [f64; 3])> = None;
    let mut count = 0;
    for &p in j.points.iter().filter(|&&p| within(n.bounds, p)) {
        count += 1;
        let gap = tree
            .iter()
            .map(|(b, m)| b.nearest_distance(m, p))
            .fold(f64::INFINITY, f64::min);
        if best.is_none_or(|(g, _)| gap > g) {
            best = Some((gap, p));
        }
    }
    best.map(|(gap, at)| Measured {
        holder: x,
        portion: pi,
        joint: ji,
        gap,
        at,
        points: count,
    })
}

/// Whether the model says `younger cuts older`.
fn cuts(n: &Network, younger: FaultId, older: FaultId) -> bool {
    n.checked.plan.relations.iter().any(
        |r| matches!(*r, Resolved::Cut { younger: y, older: o, .. } if y == younger && o == older),
    )
}

/// W0706 for each relation and each later fault that opened its junction,
/// at the largest gap it opened.
fn opened(n: &Network, measured: &[Measured]) -> Vec<Keyed> {
    let (model, plan) = (n.checked.model(), &n.checked.plan);
    let rank = &plan.rank;
    let tolerance = model.frame.tolerance;
    // (relation, V, the fault V did not move, the fault it moved) -> gap, at.
    type Opening = (usize, usize, FaultId, FaultId);
    let mut found: std::collections::BTreeMap<Opening, (f64, [f64; 3])> = Default::default();
    let cutters_of = |x: FaultId| -> Vec<(usize, usize)> {
        plan.relations
            .iter()
            .enumerate()
            .filter(|(_, r)| matches!(r, Resolved::Cut { older, .. } if *older == x))
            .map(|(k, r)| (rank[r.younger()], k))
            .collect()
    };
    for m in measured {
        let portion = &n.parts[m.holder][m.portion];
        let j = &portion.joints[m.joint];
        let holder = plan.order[m.holder];
        let younger = rank[plan.relations[j.relation].younger()];
        let mut offer = |v: usize, k: usize, still: FaultId, moved: FaultId| {
            let slip = n.slips[k].map_or(0.0, norm);
            if m.gap > tolerance.max(SLIP_NORMAL_SHARE * slip) {
                let e = found
                    .entry((j.relation, v, still, moved))
                    .or_insert((0.0, m.at));
                if m.gap > e.0 {
                    *e = (m.gap, m.at);
                }
            }
        };
        // V moved the holder's part and not the fault the joint ends on.
        for &(v, side) in &portion.sides[j.since..] {
            if side == Side::Hanging && v != j.on && !cuts(n, v, j.on) {
                if let Some(&(rv, k)) = cutters_of(holder).iter().find(|c| plan.order[c.0] == v) {
                    offer(rv, k, j.on, holder);
                }
            }
        }
        // V moved the fault the joint ends on, where the joint is, and not
        // the holder.
        for (v, k) in cutters_of(j.on) {
            let vid = plan.order[v];
            if v > younger && vid != holder && !cuts(n, vid, holder) {
                let d = n.projectors[v].foot(m.at).distance;
                if d > 0.0 {
                    offer(v, k, holder, j.on);
                }
            }
        }
    }
    found
        .into_iter()
        .map(|((k, v, still, moved), (gap, at))| {
            let key = (v, 2, rank[still]);
            (
                key,
                junction_open(n, k, plan.order[v], still, moved, gap, at),
            )
        })
        .collect()
}

/// W0706: a later fault moved one side of a junction and not the other.
fn junction_open(
    n: &Network,
    k: usize,
    v: FaultId,
    still: FaultId,
    moved: FaultId,
    gap: f64,
    at: [f64; 3],
) -> Diagnostic {
    let (model, spans) = (n.checked.model(), n.checked.spans());
    let name = |id: FaultId| &model.faults[id.index()].name;
    let r = &model.relations[k];
    let (y, x) = (name(r.younger), name(r.older));
    let verb = r.kind.verb();
    // A pair has at most one relation (E0205): one already between V and
    // the fault it left is replaced, not added to.
    let existing = model
        .relations
        .iter()
        .find(|q| (q.younger, q.older) == (v, still) || (q.younger, q.older) == (still, v))
        .map(|q| format!("{} {} {}", name(q.younger), q.kind.verb(), name(q.older)));
    let (v, still, moved) = (name(v), name(still), name(moved));
    let u = model.frame.units.symbol();
    Diagnostic::warning(
        codes::JUNCTION_OPEN,
        format!("the junction of `{y} {verb} {x}` opens: `{v}` moves `{moved}` and not `{still}`"),
    )
    .primary(
        spans.relations[k],
        format!("this junction opens by {} {u}", round(gap)),
    )
    .with_note(format!(
        "at {}, on the hanging wall of `{v}`, the part of `{moved}` moved with `{v}`'s block and `{still}` stayed",
        point(at)
    ))
    .with_help(match existing {
        Some(e) => format!(
            "`{e}` keeps `{still}` out of `{v}`'s block: `{v} cuts {still};` instead would move it too"
        ),
        None => format!("add `{v} cuts {still};` so that `{still}` moves with the block too"),
    })
}
