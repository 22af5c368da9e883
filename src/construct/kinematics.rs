//! Block kinematics: the slip of a cut belongs to the cutting fault.
//!
//! A younger fault V that cuts something moves its hanging-wall block once,
//! with one displacement field ([`fields`], `geometry::field`): V's slip
//! projected onto V's own area-weighted mean normal, times the taper to V's
//! tip lines and to the faults V abuts. The field applies, in construction
//! order, to every part of every older fault (cut by V or not, except those
//! V abuts), so a junction between two of them inside V's hanging wall moves
//! with the block. Two relations of one V with different slips would move two
//! faults of one block apart: W0705 says so. W0703 judges the slip against
//! the same normal, relative to the slip.
//!
//! `Y abuts X` trims Y at X as X is placed when Y is built: X moved by the
//! fields of the faults between them in construction order, point by point
//! ([`Placement`]: Y is cut in X's frame, each of its points walked back
//! through those fields, and the cut walked forward again), so the abut face
//! lies on X's displaced face wherever those fields drag or taper X along
//! the junction. The taper of Y's own field at X reads X moved by one shift,
//! taken where Y meets X ([`abut_shift`]).

use crate::check::{Checked, Resolved};
use crate::diag::{codes, point, round, Diagnostic};
use crate::geometry::cut::Zone;
use crate::geometry::field::{self, End, Field, Motion};
use crate::geometry::foot::Projector;
use crate::geometry::junction::{distances, Bounds, Junction};
use crate::geometry::mesh::TriMesh;
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::vec3::{add, dist, dot, norm, scale, sub};
use crate::model::{CutMode, FaultId};

/// W0703 fires when the slip's component normal to the cutting fault
/// exceeds this share of |slip| (and the model tolerance): picks with 1 m of
/// noise on a fault a few hundred metres across tilt its mean plane by a few
/// tenths of a degree, about 0.5 % of the slip; a slip drawn off the fault
/// on purpose is off by far more.
pub const SLIP_NORMAL_SHARE: f64 = 0.02;

/// The taper's band along a fault is at least this share of the fault's
/// size (and twice the drag's reach, so at least 4 |slip|): a coarse mesh
/// (a part's triangles are as long as its sample spacing) sees the slip
/// vary gently enough across each triangle not to fold its rims.
pub const BAND_SHARE: f64 = 0.25;

/// Diagnostics keyed for the stage's order: (younger's rank, abut 0 / cut 1,
/// older's rank).
pub(super) type Keyed = ((usize, u8, usize), Diagnostic);

/// Each relation's applied slip: a cut's slip projected onto its younger
/// fault's mean normal (`None` for abuts and `after`), with W0703 and W0705.
pub(super) fn block_slips(
    checked: &Checked,
    projectors: &[Projector],
) -> (Vec<Option<[f64; 3]>>, Vec<Keyed>) {
    let (model, plan) = (checked.model(), &checked.plan);
    let rank = &plan.rank;
    let tolerance = model.frame.tolerance;
    let mut warnings = Vec::new();
    let slips: Vec<Option<[f64; 3]>> = plan
        .relations
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let Resolved::Cut {
                younger,
                older,
                slip,
                ..
            } = *r
            else {
                return None;
            };
            let n = projectors[rank[younger]].mean_normal();
            let along = dot(slip, n);
            if along.abs() > tolerance.max(SLIP_NORMAL_SHARE * norm(slip)) {
                let key = (rank[younger], 1, rank[older]);
                warnings.push((key, slip_off_fault(checked, k, n)));
            }
            Some(Zone::project_slip(slip, n))
        })
        .collect();
    // Per younger fault, its cuts by the older's rank: each slip that differs
    // from the first one's.
    let mut cuts: Vec<(usize, usize, usize)> = plan
        .relations
        .iter()
        .enumerate()
        .filter(|(k, _)| slips[*k].is_some())
        .map(|(k, r)| (rank[r.younger()], rank[r.older()], k))
        .collect();
    cuts.sort_unstable();
    for pair in cuts.chunk_by(|a, b| a.0 == b.0) {
        let (y, _, first) = pair[0];
        let s0 = slips[first].unwrap_or_default();
        for &(_, o, k) in &pair[1..] {
            let s = slips[k].unwrap_or_default();
            if dist(s, s0) > tolerance {
                warnings.push(((y, 1, o), slips_differ(checked, first, k, s0, s)));
            }
        }
    }
    (slips, warnings)
}

/// W0703: the slip has a component along the cutting fault's mean normal.
fn slip_off_fault(checked: &Checked, k: usize, n: [f64; 3]) -> Diagnostic {
    let (model, spans) = (checked.model(), checked.spans());
    let r = &model.relations[k];
    let Resolved::Cut {
        slip, slip_given, ..
    } = checked.plan.relations[k]
    else {
        unreachable!("W0703 is for cuts")
    };
    let (ny, no) = (
        &model.faults[r.younger.index()].name,
        &model.faults[r.older.index()].name,
    );
    let u = model.frame.units.symbol();
    let along = dot(slip, n);
    let projected = Zone::project_slip(slip, n);
    let mut d = Diagnostic::warning(
        codes::SLIP_OFF_FAULT,
        format!("the slip of `{ny} cuts {no}` is not in the plane of `{ny}`"),
    )
    .primary(
        spans.relations[k],
        format!("{} {u} of the slip is normal to `{ny}`", round(along)),
    );
    if !slip_given {
        d = d.secondary(
            spans.faults[r.younger.index()],
            format!("the slip is `{ny}`'s"),
        );
    }
    d.with_note(format!(
        "slip {} has a component of {} {u} along the mean normal {} of `{ny}` \
         (more than {} % of |slip|); in the fault's plane it is {}",
        point(slip),
        round(along),
        unit_point(n),
        SLIP_NORMAL_SHARE * 100.0,
        point(projected)
    ))
    .with_help(format!(
        "the cut moves `{no}` by the projected slip; give a slip along `{ny}`, e.g. `slip {}`",
        point(projected)
    ))
}

/// W0705: two cuts of one fault move its hanging-wall block differently.
fn slips_differ(
    checked: &Checked,
    first: usize,
    k: usize,
    s0: [f64; 3],
    s: [f64; 3],
) -> Diagnostic {
    let (model, spans) = (checked.model(), checked.spans());
    let name = |id: FaultId| &model.faults[id.index()].name;
    let (a, b) = (&model.relations[first], &model.relations[k]);
    let y = name(a.younger);
    let (x0, x1) = (name(a.older), name(b.older));
    Diagnostic::warning(
        codes::SLIPS_DIFFER,
        format!("`{y} cuts {x0}` and `{y} cuts {x1}` move the hanging wall of `{y}` differently"),
    )
    .primary(
        spans.relations[k],
        format!("moves `{x1}` by {}", point(s)),
    )
    .secondary(
        spans.relations[first],
        format!("moves `{x0}` by {}", point(s0)),
    )
    .with_note(format!(
        "a fault's slip moves its whole hanging-wall block; with two slips the junction of `{x0}` and `{x1}` on `{y}`'s hanging wall opens"
    ))
    .with_help(format!(
        "give the slip once, on `{y}` (`slip {}` in `fault {y}`), and drop it from the relations",
        point(s0)
    ))
}

/// A unit vector for a message: four decimals.
fn unit_point(n: [f64; 3]) -> String {
    let f = |x: f64| {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    format!("({}, {}, {})", f(n[0]), f(n[1]), f(n[2]))
}

/// A younger fault's field as it moves the faults older than it.
pub(super) struct Mover<'a> {
    pub field: Field<'a>,
    /// How it moves a fault it does not cut: as by a large cut (a step
    /// across V) if any of its cuts is large, else as by a small one (drag).
    pub uncut: Motion,
}

/// How each younger fault moves the older ones, and where each abut's
/// older fault was when the younger one formed.
pub(super) struct Kinematics<'a> {
    /// By rank: the field of each fault that cuts something.
    pub movers: Vec<Option<Mover<'a>>>,
    /// By relation: an abut's [`abut_shift`] (zero for the others).
    pub shifts: Vec<[f64; 3]>,
    /// By relation: the fields that moved an abut's older fault before its
    /// younger one formed (rank of the moving fault and how it moved it,
    /// oldest first; empty for the others).
    earlier: Vec<Vec<(usize, Motion)>>,
    /// (younger rank, older rank) -> the cut's relation.
    cuts: std::collections::BTreeMap<(usize, usize), usize>,
    /// (younger rank, older rank) of each abut.
    abuts: std::collections::BTreeSet<(usize, usize)>,
}

/// What moves a fault after it formed: (rank of the younger fault, the cut
/// relation if it cuts it).
pub(super) type Move = (usize, Option<usize>);

impl<'a> Kinematics<'a> {
    /// The faults younger than `x` (by rank) whose fields move it, in
    /// construction order, with the relation if it is a cut: every fault
    /// that cuts something, except those that end at `x` (abut it).
    pub fn moves(&self, x: usize) -> Vec<Move> {
        (x + 1..self.movers.len())
            .filter(|&w| self.movers[w].is_some() && !self.abuts.contains(&(w, x)))
            .map(|w| (w, self.cuts.get(&(w, x)).copied()))
            .collect()
    }

    /// Where abut relation `k`'s older fault was when its younger one formed.
    pub fn placement(&self, k: usize) -> Placement<'_, 'a> {
        Placement {
            earlier: self.earlier[k]
                .iter()
                .filter_map(|&(w, m)| Some((&self.movers[w].as_ref()?.field, m)))
                .collect(),
        }
    }

    /// How `w`'s field moves a part of `x` (the cut's mode if it cuts it).
    pub fn motion(&self, checked: &Checked, w: usize, cut: Option<usize>) -> Motion {
        match cut.map(|k| &checked.plan.relations[k]) {
            Some(Resolved::Cut {
                mode: CutMode::Large,
                ..
            }) => Motion::Step,
            Some(Resolved::Cut { .. }) => Motion::Drag,
            _ => self.movers[w].as_ref().map_or(Motion::Step, |m| m.uncut),
        }
    }
}

/// The drag's reach beyond a cutting zone's faces: max(2 t, 2 |slip|).
pub(super) fn reach(half: f64, slip: [f64; 3]) -> f64 {
    (2.0 * 2.0 * half).max(2.0 * norm(slip))
}

/// Every fault's field and every abut's shift, in construction order (a
/// field ends at the faults its fault abuts, as placed when it formed, and
/// an abut's shift is the fields of the faults between its two).
pub(super) fn fields<'a>(
    checked: &Checked,
    zones: &[Zone<'a>],
    grids: &[&SurfaceGrid],
    slips: &[Option<[f64; 3]>],
    bounds: Option<Bounds>,
) -> Kinematics<'a> {
    let plan = &checked.plan;
    let rank = &plan.rank;
    let n = zones.len();
    let mut cuts = std::collections::BTreeMap::new();
    let mut abuts = std::collections::BTreeSet::new();
    // By younger rank: (older rank, relation) of its cuts and of its abuts.
    let mut cut_list: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    let mut abut_list: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (k, r) in plan.relations.iter().enumerate() {
        let (y, o) = (rank[r.younger()], rank[r.older()]);
        match r {
            Resolved::Cut { .. } if slips[k].is_some() => {
                cuts.insert((y, o), k);
                cut_list[y].push((o, k));
            }
            Resolved::Abut { .. } => {
                abuts.insert((y, o));
                abut_list[y].push((o, k));
            }
            _ => {}
        }
    }
    let mut kin = Kinematics {
        movers: (0..n).map(|_| None).collect(),
        shifts: vec![[0.0; 3]; plan.relations.len()],
        earlier: vec![Vec::new(); plan.relations.len()],
        cuts,
        abuts,
    };
    for v in 0..n {
        abut_list[v].sort_unstable();
        cut_list[v].sort_unstable();
        let mut ends = Vec::new();
        for &(o, k) in &abut_list[v] {
            let moved: Vec<(usize, Motion)> = kin
                .moves(o)
                .into_iter()
                .filter(|m| m.0 < v && kin.movers[m.0].is_some())
                .map(|(w, c)| (w, kin.motion(checked, w, c)))
                .collect();
            let placed = Placement {
                earlier: moved
                    .iter()
                    .filter_map(|&(w, m)| Some((&kin.movers[w].as_ref()?.field, m)))
                    .collect(),
            };
            let shift = abut_shift(grids[v], &zones[o], &placed.earlier, bounds);
            kin.shifts[k] = shift;
            kin.earlier[k] = moved;
            let keep = kept_side(grids[v], &zones[o], shift, bounds);
            ends.push(End {
                zone: zones[o],
                shift,
                keep,
            });
        }
        let Some(&(_, first)) = cut_list[v].first() else {
            continue;
        };
        let slip = slips[first].unwrap_or_default();
        let large = cut_list[v].iter().any(|&(_, k)| {
            matches!(
                plan.relations[k],
                Resolved::Cut {
                    mode: CutMode::Large,
                    ..
                }
            )
        });
        let z = zones[v];
        let r = reach(z.half, slip);
        let tips = field::tip_edges(grids[v], bounds);
        let mut field = Field::new(z, grids[v], slip, r, 2.0 * r, tips, ends);
        field.band = field.band.max(BAND_SHARE * field.size());
        kin.movers[v] = Some(Mover {
            field,
            uncut: if large { Motion::Step } else { Motion::Drag },
        });
    }
    kin
}

/// +1 if Y (sampled as `y`) keeps to X's hanging wall where it abuts X
/// (moved by `shift`), -1 to its footwall: the side with more of Y's samples
/// inside the bounds (all of them without any inside).
fn kept_side(y: &SurfaceGrid, x: &Zone, shift: [f64; 3], bounds: Option<Bounds>) -> f64 {
    let inside =
        |p: [f64; 3]| bounds.is_none_or(|(lo, hi)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]));
    let count = |all: bool| {
        let mut hint = (0, 0);
        y.positions
            .iter()
            .filter(|&&p| all || inside(p))
            .map(|&p| x.proj.side_hint(sub(p, shift), &mut hint).signum())
            .sum::<f64>()
    };
    let mut s = count(false);
    if s == 0.0 {
        s = count(true);
    }
    if s >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Where Y (sampled as `y`) meets X (`x`) as displaced by `earlier` (the
/// fields of the faults built between X and Y that move it, oldest first):
/// the displacement of X there. Found by a fixed point: Y's trace on X
/// shifted by the displacement so far gives the place, and the place (walked
/// back through the fields, youngest first) the displacement. Zero where Y
/// does not meet X.
pub(super) fn abut_shift(
    y: &SurfaceGrid,
    x: &Zone,
    earlier: &[(&Field, Motion)],
    bounds: Option<Bounds>,
) -> [f64; 3] {
    let mut shift = [0.0; 3];
    if earlier.is_empty() {
        return shift;
    }
    for _ in 0..4 {
        let Some(q) = meeting_point(y, x, shift, bounds) else {
            break;
        };
        let (mut next, mut back) = ([0.0; 3], q);
        for (f, motion) in earlier.iter().rev() {
            let moved = scale(f.slip, f.weight(back, *motion));
            next = add(next, moved);
            back = sub(back, moved);
        }
        if next == shift {
            break;
        }
        shift = next;
    }
    shift
}

/// The middle of Y's trace on X's mid-surface moved by `shift`: the trace
/// segment nearest the centroid of all, inside the bounds if any is.
fn meeting_point(
    y: &SurfaceGrid,
    x: &Zone,
    shift: [f64; 3],
    bounds: Option<Bounds>,
) -> Option<[f64; 3]> {
    let positions: Vec<[f64; 3]> = y.positions.iter().map(|&p| sub(p, shift)).collect();
    let d = distances(y.nu, y.nv, &positions, x, &[0.0]);
    let back = bounds.map(|(lo, hi)| (sub(lo, shift), sub(hi, shift)));
    let trace = |b| Junction { y: x, bounds: b }.level_trace((y.nu, y.nv), &positions, &d, 0.0);
    let mut pieces = trace(back);
    if pieces.is_empty() {
        pieces = trace(None);
    }
    let mids: Vec<[f64; 3]> = pieces
        .iter()
        .map(|t| scale(add(t.segment[0], t.segment[1]), 0.5))
        .collect();
    let n = mids.len() as f64;
    let centroid = scale(mids.iter().fold([0.0; 3], |a, &m| add(a, m)), 1.0 / n);
    let nearest = mids
        .iter()
        .min_by(|a, b| dist(**a, centroid).total_cmp(&dist(**b, centroid)))?;
    Some(add(*nearest, shift))
}

/// An older fault X as placed when a younger fault Y formed: moved, oldest
/// first, by the fields of the faults built between them. Y is cut in X's
/// own frame: each point of Y walked back through those fields
/// ([`Placement::back`]), and what the cut makes walked forward again
/// ([`Placement::forward`]), so a face on X there lies on X as placed,
/// however the fields vary along the junction (one shift is exact only for
/// a rigid displacement).
pub(super) struct Placement<'k, 'a> {
    earlier: Vec<(&'k Field<'a>, Motion)>,
}

/// The walk back through one field stops once no point moves by more than
/// this share of the slip (a fixed point: the field's gradient along the
/// slip stays below a half, `geometry::field`, so each step at least halves
/// the error), or after [`BACK_STEPS`] steps (a point near a step's face,
/// which no point of X maps to).
const BACK_CONVERGED: f64 = 1e-12;
const BACK_STEPS: usize = 40;

impl Placement<'_, '_> {
    /// Whether X has not moved (its own frame is the model's).
    pub fn unmoved(&self) -> bool {
        self.earlier.is_empty()
    }

    /// The farthest the fields carry any point: the sum of their slips (a
    /// field moves a point by its slip times a share in [0, 1], and each
    /// step of the walk back stays within that of the point walked).
    pub fn largest_move(&self) -> f64 {
        self.earlier.iter().map(|(f, _)| norm(f.slip)).sum()
    }

    /// `points` in X's frame: for each field, youngest first, the point b
    /// that the field moves onto the point (`b + slip w(b) = q`).
    pub fn back(&self, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut q = points.to_vec();
        for (f, motion) in self.earlier.iter().rev() {
            let tol = BACK_CONVERGED * (1.0 + norm(f.slip));
            let mut b = q.clone();
            for _ in 0..BACK_STEPS {
                let moved = f.displace_points(&b, *motion);
                let mut change: f64 = 0.0;
                for ((bi, &mi), &qi) in b.iter_mut().zip(&moved).zip(&q) {
                    let next = sub(qi, sub(mi, *bi));
                    change = change.max(dist(next, *bi));
                    *bi = next;
                }
                if change <= tol {
                    break;
                }
            }
            q = b;
        }
        q
    }

    /// `mesh` (in X's frame) moved as X was: every field, oldest first,
    /// normals carried through each.
    pub fn forward(&self, mesh: &mut TriMesh) {
        for (f, motion) in &self.earlier {
            displace(f, mesh, *motion);
        }
    }

    /// `points` (in X's frame) moved as X was.
    pub fn forward_points(&self, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut p = points.to_vec();
        for (f, motion) in &self.earlier {
            p = f.displace_points(&p, *motion);
        }
        p
    }
}

/// A position as a map key: its bits, with -0.0 as 0.0 (as
/// [`TriMesh::topology_welded`] joins copies).
pub(super) fn key(p: [f64; 3]) -> [u64; 3] {
    p.map(|x| (x + 0.0).to_bits())
}

/// Copies of one position put back together after a move, each where the
/// first went. A body duplicates its rim vertices and a cut its border
/// points (each copy with its own normal), and a field's move of a point
/// can depend on the points moved before it (its walks over V's samples
/// start where the last one ended): copies moved apart by a bit open the
/// part along its rims, and the next cut of it cannot close (E0711 on
/// generated networks of a few hundred faults).
pub(super) fn rejoin(before: &[[f64; 3]], after: &mut [[f64; 3]]) {
    let mut first: crate::geometry::FastMap<[u64; 3], usize> = Default::default();
    for (i, &p) in before.iter().enumerate() {
        match first.entry(key(p)) {
            std::collections::hash_map::Entry::Occupied(e) => after[i] = after[*e.get()],
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(i);
            }
        }
    }
}

/// `mesh` moved by `field` (normals carried through), its copies of one
/// position kept together ([`rejoin`]).
pub(super) fn displace(field: &Field, mesh: &mut TriMesh, motion: Motion) {
    let before = mesh.positions.clone();
    field.displace(mesh, motion);
    rejoin(&before, &mut mesh.positions);
}
