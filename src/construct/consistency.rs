//! Consistency checks: do the relations fit the geometry? Run on the clipped
//! bodies, before any interaction is applied, so what they see is what the
//! geologist drew.
//!
//! - W0701: two bodies cross, but no relation says how they meet (or only
//!   `after`, which asserts no geometric interaction). Found here, as a
//!   [`Crossing`]; the validity stage (`validity.rs`) keeps it only where the
//!   parts as built still meet, so that no warning names a contact an abut
//!   or a cut removed.
//! - W0702: `cuts` or `abuts` between faults whose bodies do not meet inside
//!   the bounds: the gap and where.
//! - W0703 (a slip off the cutting fault) is judged by the interactions,
//!   against the normal that projects the slip (`kinematics.rs`).
//! - W0704 (no geometry: [`crate::check::small_cuts_with_large_slip`]) is
//!   sorted in with these.
//!
//! # Cost
//! One triangle BVH per fault (in parallel). Pairs of faults are found by
//! sort-and-sweep over the bodies' boxes along x, so a network of constant
//! density costs about linearly in its faults. The checks run in groups
//! along that sweep, and a fault's clipped body and tree live only from the
//! first group that reads them to the last, so memory follows the sweep
//! front rather than the network (1,000 faults at 40 x 30: 1.0 -> 0.76 GB
//! for the whole build). A group is bounded by the triangles it holds, not
//! by its faults, and a clipped copy drops its normals, which the checks do
//! not read. Unrelated pairs (and pairs
//! related only by `after`) whose boxes overlap get a crosses-only query that
//! stops at the first contact; `cuts` and `abuts` pairs get the same query
//! and, where they meet and a slip is given, the leaves around the contact
//! (for the cutting fault's normal there). The caps in the faces of the
//! bounds are tried last, in the same traversal: where bodies cross, their
//! sheets meet first, and the caps' long boxes overlap much. Where a
//! relation's faults do not meet, a branch-and-bound closest pair to within
//! the model tolerance or [`GAP_PRECISION`] of the gap; slabs and triangle
//! frames let it skip most pairs that cannot beat the best so far, without
//! changing its answer. Pairs run in parallel (rayon); each pair's answer is
//! computed sequentially in a fixed traversal order and the results are
//! collected in a sorted order, so the warnings are the same bytes for any
//! thread count.
//!
//! What a warning prints (the contact point, the closest pair, the triangles
//! near a contact) follows the trees' traversal order, so the trees are
//! exactly the plain median split ([`Bvh`]), however they are built.
//! Most of the stage is the clip of the bodies to the bounds (before this
//! check) and building the trees; on generated networks, also the W0702
//! searches.

use std::borrow::Cow;
use std::collections::BTreeMap;

use rayon::prelude::*;

use super::bodies::FaultGeometry;
use super::failure::{all_or_errors, AtFault, Failed};
use crate::check::Checked;
use crate::diag::{self, codes, point, round, Diagnostic};
use crate::geometry::aabb::Aabb as Box3;
use crate::geometry::bvh::Bvh;
use crate::geometry::clip;
use crate::geometry::intersect::first_contact_deferring;
use crate::geometry::mesh::TriMesh;
use crate::model::{Aabb, FaultId, Model, PerFault, RelationKind, SourceMap};

/// W0702 reports the gap to within the model tolerance or this fraction of
/// it, whichever is larger (a gap of 80 m to within 4 m): enough to say how
/// far a fault falls short, and it spares the closest-pair search most of
/// the nearly equidistant pairs of nearly parallel faults (at 1e-3 the
/// search took half of a 1,000-fault build).
pub const GAP_PRECISION: f64 = 5e-2;

type P = [f64; 3];

/// One fault's geometry as the checks see it.
struct Fault<'a> {
    id: FaultId,
    mesh: Cow<'a, TriMesh>,
    bvh: Bvh,
    /// Per triangle: a cap lying in a face of the bounds.
    caps: Vec<bool>,
}

impl<'a> Fault<'a> {
    fn new(id: FaultId, mut mesh: Cow<'a, TriMesh>, bounds: Option<&Aabb>) -> Fault<'a> {
        // The checks read positions and triangles only: a clipped copy
        // drops its normals (a third of it) while the group holds it.
        if let Cow::Owned(m) = &mut mesh {
            m.normals = Vec::new();
            m.positions.shrink_to_fit();
            m.triangles.shrink_to_fit();
        }
        let caps = match bounds {
            Some(b) => (0..mesh.triangles.len())
                .map(|t| on_bounds_face(&mesh.corners(t as u32), b))
                .collect(),
            None => vec![false; mesh.triangles.len()],
        };
        let bvh = Bvh::new(&mesh);
        Fault {
            id,
            mesh,
            bvh,
            caps,
        }
    }
}

/// Two faults whose bodies cross without `cuts` or `abuts` (a W0701 to be):
/// `second` is later in construction order.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Crossing {
    pub first: FaultId,
    pub second: FaultId,
    /// The `after` relation between them, if any (its index).
    pub after: Option<usize>,
    /// Where their bodies (before any interaction) meet.
    pub at: P,
}

/// What the consistency checks found: warnings, and the crossings the
/// validity stage confirms on the parts as built.
pub(super) struct Findings {
    pub warnings: Vec<Diagnostic>,
    pub crossings: Vec<Crossing>,
}

/// A pair to check, by index into the faults in construction order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Task {
    /// Two faults whose boxes overlap, with no relation or only `after`
    /// (the relation's index): do they cross?
    Cross {
        first: usize,
        second: usize,
        after: Option<usize>,
    },
    /// A `cuts` or `abuts` relation (its index): do they meet, and the slip.
    Related { relation: usize },
}

impl Task {
    /// The two faults it reads.
    fn faults(&self, model: &Model, rank: &[usize]) -> [usize; 2] {
        match *self {
            Task::Cross { first, second, .. } => [first, second],
            Task::Related { relation } => {
                let r = &model.relations[relation];
                [rank[r.younger.index()], rank[r.older.index()]]
            }
        }
    }
}

/// Faults whose trees are made, used and dropped together are taken in
/// sweep order until their triangles reach this many: a fault's tree lives
/// from the first group of checks that reads it to the last, so a network
/// holds about a sweep front's trees at a time, not all, and a group of
/// fine faults holds no more than one of coarse ones (a count of 256 faults
/// held ~0.9 GB of trees and clipped copies at 160 x 80).
const GROUP_TRIANGLES: usize = 1 << 20;

/// The group of each sweep position: faults in sweep order, a new group
/// once the body triangles held (what a fault's tree, caps and clipped copy
/// grow with) would pass [`GROUP_TRIANGLES`].
fn group_of_positions(sweep: &[usize], triangles: impl Fn(usize) -> usize) -> Vec<usize> {
    let mut group = Vec::with_capacity(sweep.len());
    let (mut g, mut held) = (0, 0);
    for &i in sweep {
        let t = triangles(i).max(1);
        if held > 0 && held + t > GROUP_TRIANGLES {
            g += 1;
            held = 0;
        }
        held += t;
        group.push(g);
    }
    group
}

/// The consistency warnings of a built (clipped) network, sorted by position.
///
/// `bodies` are the faults' bodies in construction order, and `exact(i)` is
/// body `i` as the bounds clip it (what the checks look at), made when the
/// checks first need it and dropped after their last look.
///
/// # Memory
/// The checks are run in groups along x (the sweep that finds the pairs):
/// each fault's clipped body and tree are made for the first group that
/// reads it and dropped after the last. Each check's answer is its own, and
/// the warnings are sorted at the end, so the grouping changes nothing in
/// the output.
pub(super) fn check(
    checked: &Checked,
    geometry: &[FaultGeometry],
    meshes: &[TriMesh],
    touched: &PerFault<bool>,
) -> Result<Findings, Vec<Diagnostic>> {
    let bodies: Vec<(FaultId, &TriMesh)> = geometry
        .iter()
        .zip(meshes)
        .map(|(g, m)| (g.id, m))
        .collect();
    // On the bodies as the bounds clip them (before any interaction), each
    // made when the checks first need it.
    let exact = |i: usize| -> Result<Cow<'_, TriMesh>, Diagnostic> {
        let (id, mesh) = bodies[i];
        match checked.model().frame.bounds {
            Some(b) if touched[id] => {
                let closed = checked.model().fault(id).thickness > 0.0;
                clip::clip_borrowed(mesh, b.min, b.max, closed).at_fault(checked, id, Failed::Clip)
            }
            // Not touched by the interactions: clipped to the bounds already.
            _ => Ok(Cow::Borrowed(mesh)),
        }
    };
    check_bodies(checked, &bodies, exact)
}

/// [`check`] on `bodies` in construction order, `exact(i)` making body `i`
/// as the bounds clip it.
fn check_bodies<'m>(
    checked: &Checked,
    bodies: &[(FaultId, &'m TriMesh)],
    exact: impl Fn(usize) -> Result<Cow<'m, TriMesh>, Diagnostic> + Sync,
) -> Result<Findings, Vec<Diagnostic>> {
    let model = checked.model();
    let spans = &checked.lowered.spans;
    let mut rank = vec![usize::MAX; model.faults.len()];
    for (i, (id, _)) in bodies.iter().enumerate() {
        rank[id.index()] = i;
    }
    // Boxes that hold the clipped bodies: each body's, within the bounds.
    let boxes: Vec<Option<Box3>> = bodies
        .par_iter()
        .map(|(_, mesh)| {
            if mesh.triangles.is_empty() {
                return None;
            }
            let mut b = Box3::of_points(&mesh.positions);
            if let Some(w) = model.frame.bounds {
                for k in 0..3 {
                    b.min[k] = b.min[k].max(w.min[k]);
                    b.max[k] = b.max[k].min(w.max[k]);
                }
            }
            // Grown by far more than the clip's snap (which can move a
            // vertex onto a face just outside the body's own box).
            let pad = 1e-9
                * (1.0
                    + b.min
                        .iter()
                        .chain(&b.max)
                        .fold(0.0f64, |m, x| m.max(x.abs())));
            for k in 0..3 {
                b.min[k] -= pad;
                b.max[k] += pad;
            }
            (0..3).all(|k| b.min[k] <= b.max[k]).then_some(b)
        })
        .collect();
    let tasks = tasks(model, &rank, &boxes);
    // Sweep position of each fault, and the group of each task: that of its
    // later fault.
    let mut sweep: Vec<usize> = (0..bodies.len()).collect();
    sweep.sort_by(|&a, &b| {
        let x = |i: usize| boxes[i].map_or(f64::INFINITY, |b| b.min[0]);
        x(a).total_cmp(&x(b)).then(a.cmp(&b))
    });
    let mut position = vec![0; bodies.len()];
    for (p, &i) in sweep.iter().enumerate() {
        position[i] = p;
    }
    let group_at = group_of_positions(&sweep, |i| bodies[i].1.triangles.len());
    let groups = group_at.last().map_or(1, |g| g + 1);
    let mut by_group: Vec<Vec<Task>> = vec![Vec::new(); groups];
    let mut last = vec![None; bodies.len()];
    for t in &tasks {
        let f = t.faults(model, &rank);
        let g = group_at[position[f[0]].max(position[f[1]])];
        by_group[g].push(*t);
        for i in f {
            last[i] = Some(last[i].map_or(g, |l: usize| l.max(g)));
        }
    }
    let bounds = model.frame.bounds;
    let mut live: Vec<Option<Fault>> = (0..bodies.len()).map(|_| None).collect();
    let mut found: Vec<(Task, Vec<Diagnostic>, Option<Crossing>)> = Vec::with_capacity(tasks.len());
    for (g, group) in by_group.iter().enumerate() {
        let mut needed: Vec<usize> = group
            .iter()
            .flat_map(|t| t.faults(model, &rank))
            .filter(|&i| live[i].is_none())
            .collect();
        needed.sort_unstable();
        needed.dedup();
        let made: Vec<Result<(usize, Fault), Diagnostic>> = needed
            .par_iter()
            .map(|&i| Ok((i, Fault::new(bodies[i].0, exact(i)?, bounds.as_ref()))))
            .collect();
        for (i, f) in all_or_errors(made)? {
            live[i] = Some(f);
        }
        let cx = Cx {
            model,
            spans,
            faults: &live,
            rank: &rank,
        };
        found.par_extend(group.par_iter().map(|t| match *t {
            Task::Cross {
                first,
                second,
                after,
            } => (*t, Vec::new(), cx.cross(first, second, after)),
            Task::Related { relation } => (*t, cx.related(relation), None),
        }));
        for (i, l) in last.iter().enumerate() {
            if *l == Some(g) {
                live[i] = None;
            }
        }
    }
    found.sort_by_key(|(t, _, _)| *t);
    let mut out: Vec<Diagnostic> = Vec::new();
    let mut crossings = Vec::new();
    for (_, d, c) in found {
        out.extend(d);
        crossings.extend(c);
    }
    out.extend(crate::check::small_cuts_with_large_slip(
        model,
        &checked.plan.relations,
        spans,
    ));
    diag::sort(&mut out);
    Ok(Findings {
        warnings: out,
        crossings,
    })
}

/// What every check reads.
struct Cx<'a> {
    model: &'a Model,
    spans: &'a SourceMap,
    /// By index in construction order: the faults the current group reads.
    faults: &'a [Option<Fault<'a>>],
    /// Index in `faults` by `FaultId`.
    rank: &'a [usize],
}

/// Every check to run, sorted: the pairs whose boxes overlap without a
/// `cuts` or `abuts` (their clipped bodies' boxes are compared again when
/// they are made), then every `cuts` and `abuts`.
fn tasks(model: &Model, rank: &[usize], boxes: &[Option<Box3>]) -> Vec<Task> {
    let mut related = BTreeMap::new();
    for (k, r) in model.relations.iter().enumerate() {
        let (a, b) = (rank[r.younger.index()], rank[r.older.index()]);
        related.insert((a.min(b), a.max(b)), k);
    }
    let mut tasks = Vec::new();
    for (first, second) in overlapping_pairs(boxes) {
        let rel = related.get(&(first, second)).copied();
        let after = match rel.map(|k| &model.relations[k].kind) {
            Some(RelationKind::After) | None => rel,
            Some(_) => continue,
        };
        tasks.push(Task::Cross {
            first,
            second,
            after,
        });
    }
    for (k, r) in model.relations.iter().enumerate() {
        if !matches!(r.kind, RelationKind::After) {
            tasks.push(Task::Related { relation: k });
        }
    }
    tasks.sort();
    tasks
}

/// Pairs `(i, j)`, `i < j`, of faults whose (non-empty) boxes overlap, by
/// sort-and-sweep along x; sorted.
fn overlapping_pairs(boxes: &[Option<Box3>]) -> Vec<(usize, usize)> {
    let mut boxes: Vec<(usize, Box3)> = boxes
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.map(|b| (i, b)))
        .collect();
    boxes.sort_by(|a, b| a.1.min[0].total_cmp(&b.1.min[0]).then(a.0.cmp(&b.0)));
    let mut active: Vec<(usize, Box3)> = Vec::new();
    let mut pairs = Vec::new();
    for (i, b) in boxes {
        active.retain(|(_, a)| a.max[0] >= b.min[0]);
        for (j, a) in &active {
            if a.overlaps(&b) {
                pairs.push((i.min(*j), i.max(*j)));
            }
        }
        active.push((i, b));
    }
    pairs.sort_unstable();
    pairs
}

impl Cx<'_> {
    /// A point where the bodies of `a` and `b` meet, if they do. Pairs of
    /// triangles off the faces of the bounds are tried first: where bodies
    /// cross, they meet there, and the caps in a face (long slivers with
    /// large boxes, exactly coplanar with what touches that face, which
    /// makes their exact tests slow) are tried only if nothing else meets.
    fn contact(&self, a: &Fault, b: &Fault) -> Option<P> {
        let cap = |i: u32, j: u32| a.caps[i as usize] || b.caps[j as usize];
        first_contact_deferring(&a.mesh, &a.bvh, &b.mesh, &b.bvh, cap).map(|(_, _, p)| p)
    }

    /// A fault the current group reads (made for it).
    fn fault(&self, i: usize) -> &Fault<'_> {
        self.faults[i]
            .as_ref()
            .expect("a group's faults are made before its checks")
    }

    fn units(&self) -> &'static str {
        self.model.frame.units.symbol()
    }

    /// Whether two faults without `cuts`/`abuts` cross (a W0701 to be):
    /// `second` is later in construction order, so the likelier younger one.
    fn cross(&self, first: usize, second: usize, after: Option<usize>) -> Option<Crossing> {
        let (a, b) = (self.fault(second), self.fault(first));
        // The sweep compared boxes that hold the clipped bodies; their own
        // boxes (the trees' roots) decide, as they always did.
        match (a.bvh.root(), b.bvh.root()) {
            (Some(ra), Some(rb)) if ra.overlaps(&rb) => {}
            _ => return None,
        }
        let at = self.contact(a, b)?;
        Some(Crossing {
            first: b.id,
            second: a.id,
            after,
            at,
        })
    }

    fn fault_name(&self, id: FaultId) -> &str {
        &self.model.faults[id.index()].name
    }

    /// W0702 for one `cuts` or `abuts` relation.
    fn related(&self, k: usize) -> Vec<Diagnostic> {
        let r = &self.model.relations[k];
        let (iy, io) = (self.rank[r.younger.index()], self.rank[r.older.index()]);
        let (y, o) = (self.fault(iy), self.fault(io));
        if y.mesh.triangles.is_empty() || o.mesh.triangles.is_empty() {
            // W0602 already says the fault is outside the bounds.
            return Vec::new();
        }
        let mut out = Vec::new();
        if self.contact(y, o).is_none() {
            out.push(self.gap(k, y, o));
        }
        out
    }

    /// W0702: the relation's faults do not meet.
    fn gap(&self, k: usize, y: &Fault, o: &Fault) -> Diagnostic {
        let r = &self.model.relations[k];
        let (ny, no) = (self.fault_name(r.younger), self.fault_name(r.older));
        let verb = r.kind.verb();
        let slack = self.model.frame.tolerance;
        let c = y
            .bvh
            .closest_pair_within(&y.mesh, &o.bvh, &o.mesh, None, slack, GAP_PRECISION)
            .expect("both meshes have triangles");
        let u = self.units();
        Diagnostic::warning(
            codes::RELATION_GAP,
            format!("`{ny} {verb} {no}`, but the faults do not meet inside the bounds"),
        )
        .primary(
            self.spans.relations[k],
            format!("`{ny}` stops {} {u} short of `{no}`", round(c.distance)),
        )
        .with_note(format!(
            "their bodies come closest between {} on `{ny}` and {} on `{no}`",
            point(c.on_a),
            point(c.on_b)
        ))
        .with_help(format!(
            "extend `{ny}` (or `{no}`) so that they meet, or write `{ny} after {no};` if they do not interact"
        ))
    }
}

/// W0701 for a crossing, meeting at `at`: the caret on the later fault.
pub(super) fn crossing_warning(
    model: &Model,
    spans: &SourceMap,
    c: &Crossing,
    at: P,
) -> Diagnostic {
    let name = |id: FaultId| &model.faults[id.index()].name;
    let (na, nb) = (name(c.second), name(c.first));
    let (sa, sb) = (
        spans.faults[c.second.index()],
        spans.faults[c.first.index()],
    );
    match c.after {
        None => Diagnostic::warning(
            codes::UNRELATED_CROSSING,
            format!("faults `{na}` and `{nb}` cross, but no relation says how they meet"),
        )
        .primary(sa, format!("`{na}` crosses `{nb}`"))
        .secondary(sb, format!("`{nb}` is crossed by `{na}`"))
        .with_note(format!("their bodies meet at {}", point(at)))
        .with_help(format!(
            "say which is younger and how it meets the other, e.g. `{na} cuts {nb};` or `{na} abuts {nb};`"
        )),
        Some(k) => {
            let r = &model.relations[k];
            let (y, o) = (name(r.younger), name(r.older));
            Diagnostic::warning(
                codes::UNRELATED_CROSSING,
                format!("`{y} after {o}` asserts no geometric interaction, but the faults cross"),
            )
            .primary(sa, format!("`{na}` crosses `{nb}`"))
            .secondary(sb, format!("`{nb}` is crossed by `{na}`"))
            .secondary(spans.relations[k], "order only")
            .with_note(format!("their bodies meet at {}", point(at)))
            .with_help(format!(
                "say how they meet: `{y} cuts {o};` or `{y} abuts {o};` instead of `after`, or move them apart"
            ))
        }
    }
}

/// A triangle lying in a face of the bounds (a clip cap).
fn on_bounds_face(c: &[P; 3], b: &Aabb) -> bool {
    (0..3).any(|k| {
        [b.min[k], b.max[k]]
            .iter()
            .any(|&f| c.iter().all(|p| p[k] == f))
    })
}
