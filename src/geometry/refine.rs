//! A mesh refined where a displacement bends across its triangles, before
//! the displacement moves it.
//!
//! A field moves a mesh by its vertices; a triangle stays flat between them.
//! Where the field varies strongly within one coarse triangle (a drag across
//! a thin zone, the taper near a junction) the moved mesh cuts the corner
//! and runs into its neighbour. So every edge whose midpoint the field moves
//! by more than `deviation` away from the mean of its two ends' moves,
//! across the surface (along the normals of its triangles: a move along the
//! surface does not change where it is), is split at that midpoint, level
//! by level. A small cut refines the part it drags so (`construct::interact`):
//! the junctions ending on that part move with the drag point by point, and
//! the seal measures them against its mesh.
//!
//! The splits are conforming: an edge is known by its two *welded* ends
//! (vertices within `snap` of each other are one, so the seams of cuts and
//! caps, whose copies differ in their normals or by a rounding, count as one
//! vertex), the decision reads only the welded ends, and every copy of the
//! split point gets the same position (the midpoint of the welded ends). So
//! the triangles on both sides of an edge split it alike, and a mesh closed
//! after welding stays closed: no T-junction, nothing for f32 to crack.
//!
//! Where the move would turn a piece of a split over though the triangle it
//! splits stays upright (a bend along one edge only, a sliver at a crease,
//! a midpoint carried past its neighbour), the triangle's other edges are
//! split too (its four half-sized pieces follow the field more closely);
//! if its pieces still turn over, its splits are refused: its edges are
//! left whole and not probed again, and the rest of the mesh is refined all
//! the same. Refined
//! after the move ([`refined`]): the vertices keep where the field took
//! them, only the split points are moved here.
//!
//! Bounded: at most [`MAX_LEVELS`] levels, and at most [`MAX_GROWTH`] times
//! the mesh's vertex count of new split points, or [`MIN_SPLITS`] if more
//! (the edges that bend most go first). Edges shorter than `coherent` whose
//! ends move alike are taken to move alike along their length and are not probed (the field's features
//! are at least that wide), which keeps the cost to the triangles near the
//! field's bends.

use super::field::{Field, Motion};
use super::mesh::{sorted_edges, TriMesh};
use super::vec3::{add, cross, dist, dot, norm, scale, sub, unit};
use super::FastMap;

/// Most levels of splitting: each halves the edges that still bend, so the
/// deviation of a smooth field falls about fourfold per level.
pub const MAX_LEVELS: usize = 6;

/// At most this many new (welded) split points per vertex of the mesh.
pub const MAX_GROWTH: f64 = 1.0;

/// New split points allowed a mesh however few vertices it has: a coarse
/// part (a plane of a few samples) needs more splits than it has vertices
/// to follow a drag a tenth of its spacing wide.
pub const MIN_SPLITS: usize = 4096;

/// What counts as bending, and which vertices are one.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// The largest deviation of the field from linear along an edge (at its
    /// midpoint) left unsplit.
    pub deviation: f64,
    /// Vertices within this distance are one vertex (a seam's copies).
    pub snap: f64,
    /// An edge at most this long whose ends move alike is not probed.
    pub coherent: f64,
}

/// Weld classes by distance: `class[v]` is the first vertex (by index)
/// within `snap` of `v` that is itself the first of its class, found on a
/// grid of `snap`-sized cells. Deterministic: vertices are taken in order.
pub fn welded_by_snap(positions: &[[f64; 3]], snap: f64) -> Vec<u32> {
    let exact = super::mesh::first_with_key(positions.len(), |v| {
        positions[v].map(|x| (x + 0.0).to_bits())
    });
    if snap.is_nan() || snap <= 0.0 {
        return exact;
    }
    let cell = |p: [f64; 3]| p.map(|x| (x / snap).floor() as i64);
    let mut grid: FastMap<[i64; 3], Vec<u32>> = FastMap::default();
    let mut class = exact;
    for v in 0..positions.len() {
        if class[v] != v as u32 {
            // A bit-identical copy of an earlier vertex.
            class[v] = class[class[v] as usize];
            continue;
        }
        let p = positions[v];
        let c = cell(p);
        let mut found: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(reps) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &r in reps {
                        if dist(positions[r as usize], p) <= snap {
                            found = Some(found.map_or(r, |f| f.min(r)));
                        }
                    }
                }
            }
        }
        match found {
            Some(r) => class[v] = r,
            None => grid.entry(c).or_default().push(v as u32),
        }
    }
    class
}

/// `mesh` with its bending edges split (see the module doc). `moved` maps
/// points to where the field moves them (in order); it is asked about the
/// welded vertices once and about each probed midpoint once.
pub fn refine(
    mesh: &TriMesh,
    tol: &Tolerance,
    moved: impl Fn(&[[f64; 3]]) -> Vec<[f64; 3]>,
) -> TriMesh {
    let after = TriMesh {
        positions: moved(&mesh.positions),
        ..mesh.clone()
    };
    refined(mesh, after, tol, moved).0
}

/// `before` and `after` (the same mesh before and after a field moved it:
/// same triangles, `after`'s normals carried by the field) with the edges
/// that bend split alike in both: `before`'s split points at the edges'
/// midpoints, `after`'s where `moved` takes them, their normals the mean of
/// their ends'. A split whose pieces the move would turn over (though the
/// triangle it splits stays upright) is completed, or else refused (see
/// the module doc).
pub fn refined(
    before: &TriMesh,
    after: TriMesh,
    tol: &Tolerance,
    moved: impl Fn(&[[f64; 3]]) -> Vec<[f64; 3]>,
) -> (TriMesh, TriMesh) {
    let n = before.positions.len();
    let usable = !before.triangles.is_empty()
        && tol.deviation > 0.0
        && after.positions.len() == n
        && after.normals.len() == n
        && before.normals.len() == n
        && after.triangles == before.triangles
        && before.triangles.iter().flatten().all(|&v| (v as usize) < n);
    if !usable || !bends(before, &after, tol) {
        return (before.clone(), after);
    }
    let mut out = Pair {
        before: before.clone(),
        after,
    };
    let mut budget = ((MAX_GROWTH * n as f64) as usize).max(MIN_SPLITS);
    let mut class = welded_by_snap(&out.before.positions, tol.snap);
    let disp_at = |out: &Pair, v: usize| sub(out.after.positions[v], out.before.positions[v]);
    // The displacement of each welded vertex (its class's first vertex's).
    let mut disp: Vec<Option<[f64; 3]>> = (0..n)
        .map(|v| (class[v] as usize == v).then(|| disp_at(&out, v)))
        .collect();
    // Edges whose split would fold, never split.
    let mut refused: Vec<(u32, u32)> = Vec::new();
    // Which welded vertices the last level made (every one at the start).
    let mut fresh = vec![true; n];
    for _ in 0..MAX_LEVELS {
        if budget == 0 {
            break;
        }
        let mesh = &out.before;
        let edges = sorted_edges(&mesh.triangles, mesh.positions.len(), |v| class[v as usize]);
        // Each probed edge with the mean of its ends' displacements and the
        // normals of (up to two of) its triangles.
        let mut probed: Vec<Probe> = Vec::new();
        let mut mids: Vec<[f64; 3]> = Vec::new();
        for e in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            let (a, b) = (e[0].0, e[0].1);
            if !fresh[a as usize] && !fresh[b as usize] {
                // Probed at an earlier level and left whole.
                continue;
            }
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let (Some(da), Some(db)) = (disp[a as usize], disp[b as usize]) else {
                continue;
            };
            if coherent(pa, pb, da, db, tol) || refused.binary_search(&(a, b)).is_ok() {
                continue;
            }
            let across = [0, 1].map(|i| e.get(i).and_then(|x| face_normal(mesh, x.2)));
            probed.push(((a, b), scale(add(da, db), 0.5), across));
            mids.push(scale(add(pa, pb), 0.5));
        }
        if probed.is_empty() {
            break;
        }
        let at_mids = moved(&mids);
        let disp_of = |v: u32| disp[v as usize].unwrap_or_default();
        // (deviation, edge, midpoint, its displacement) of each bending edge.
        let mut bending: Vec<Bending> = Vec::new();
        for ((&(edge, mean, across), &m), q) in probed.iter().zip(&mids).zip(at_mids) {
            let dm = sub(q, m);
            // Only the part across the surface bends it: a move along the
            // surface (most of a drag's slip, for a fault the slip lies
            // nearly in) leaves the surface where it is (on a crease,
            // across either face).
            let dev = sub(dm, mean);
            let off = if across == [None, None] {
                norm(dev)
            } else {
                across
                    .iter()
                    .flatten()
                    .map(|&n| dot(dev, n).abs())
                    .fold(0.0, f64::max)
            };
            if off > tol.deviation && between(dm, disp_of(edge.0), disp_of(edge.1)) {
                bending.push((off, edge, m, dm));
            }
        }
        if bending.len() > budget {
            // The edges that bend most first (ties by edge: deterministic).
            bending.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
            bending.truncate(budget);
            bending.sort_by_key(|x| x.1);
        }
        if bending.is_empty() {
            break;
        }
        // Split; where a split turns a piece over, split the rest of that
        // triangle's edges too (its four halves-sized pieces follow the
        // field more closely), and where that was tried, or cannot be,
        // refuse its splits. Each round adds or refuses at least one edge.
        let first_new = out.before.positions.len();
        let triangles = std::mem::take(&mut out.before.triangles);
        let mut tried: Vec<(u32, u32)> = Vec::new();
        let (kept, made) = loop {
            let split = Split {
                edges: bending.iter().map(|x| x.1).collect(),
                mids: bending.iter().map(|x| x.2).collect(),
                moves: bending.iter().map(|x| x.3).collect(),
            };
            let (kept, made, folds) = split_triangles(&mut out, &mut class, &triangles, &split);
            if folds.is_empty() {
                break (kept, made);
            }
            out.truncate(first_new);
            class.truncate(first_new);
            let mut complete: Vec<(u32, u32)> = Vec::new();
            for fold in folds {
                let fresh_whole: Vec<(u32, u32)> = fold
                    .whole
                    .iter()
                    .copied()
                    .filter(|e| refused.binary_search(e).is_err())
                    .collect();
                let first_try = fold.whole.iter().all(|e| tried.binary_search(e).is_err());
                if first_try && !fresh_whole.is_empty() && bending.len() < budget {
                    complete.extend(fresh_whole);
                } else {
                    refused.extend(fold.split);
                }
            }
            complete.sort_unstable();
            complete.dedup();
            tried.extend(&complete);
            tried.sort_unstable();
            let mids: Vec<[f64; 3]> = complete
                .iter()
                .map(|&(a, b)| {
                    let at = |v: u32| out.before.positions[v as usize];
                    scale(add(at(a), at(b)), 0.5)
                })
                .collect();
            for ((&e, m), q) in complete.iter().zip(&mids).zip(moved(&mids)) {
                let dm = sub(q, *m);
                if between(dm, disp_of(e.0), disp_of(e.1)) {
                    bending.push((0.0, e, *m, dm));
                } else {
                    refused.push(e);
                }
            }
            refused.sort_unstable();
            refused.dedup();
            bending.retain(|x| refused.binary_search(&x.1).is_err());
            bending.sort_by_key(|x| x.1);
            bending.dedup_by_key(|x| x.1);
        };
        out.before.triangles = kept;
        out.after.triangles = out.before.triangles.clone();
        if bending.is_empty() {
            break;
        }
        budget -= bending.len();
        fresh = vec![false; out.before.positions.len()];
        disp.resize(out.before.positions.len(), None);
        for (i, k) in made.into_iter().enumerate() {
            let v = first_new + i;
            if class[v] as usize == v {
                fresh[v] = true;
                disp[v] = Some(bending[k].3);
            }
        }
    }
    (out.before, out.after)
}

/// Whether an edge is taken to move alike along its length: its ends move
/// alike and it is no longer than `coherent`.
fn coherent(pa: [f64; 3], pb: [f64; 3], da: [f64; 3], db: [f64; 3], tol: &Tolerance) -> bool {
    let alike = dist(da, db) <= 1e-9 * (1.0 + dist(da, [0.0; 3]));
    alike && dist(pa, pb) <= tol.coherent
}

/// Whether any edge of the mesh is to be probed at all (its ends move
/// unlike, or it is longer than `coherent`): most parts a drag reaches are
/// moved alike but for a few, and are left as they are without a weld.
fn bends(before: &TriMesh, after: &TriMesh, tol: &Tolerance) -> bool {
    let (p, q) = (&before.positions, &after.positions);
    before.triangles.iter().any(|t| {
        (0..3).any(|e| {
            let (a, b) = (t[e] as usize, t[(e + 1) % 3] as usize);
            !coherent(p[a], p[b], sub(q[a], p[a]), sub(q[b], p[b]), tol)
        })
    })
}

/// A mesh before and after a move: the same triangles.
struct Pair {
    before: TriMesh,
    after: TriMesh,
}

impl Pair {
    fn truncate(&mut self, n: usize) {
        for m in [&mut self.before, &mut self.after] {
            m.positions.truncate(n);
            m.normals.truncate(n);
        }
    }
}

/// A probed edge: its welded ends, the mean of their displacements and the
/// unit normals of up to two of its triangles.
type Probe = ((u32, u32), [f64; 3], [Option<[f64; 3]>; 2]);

/// The unit normal of triangle `t` of `mesh` (`None` if degenerate).
fn face_normal(mesh: &TriMesh, t: u32) -> Option<[f64; 3]> {
    let [a, b, c] = mesh.triangles[t as usize].map(|v| mesh.positions[v as usize]);
    unit(cross(sub(b, a), sub(c, a)))
}

/// A bending edge: its deviation, its welded ends, its midpoint and the
/// midpoint's displacement.
type Bending = (f64, (u32, u32), [f64; 3], [f64; 3]);

/// Whether the move `m` of an edge's midpoint lies between the moves `a`
/// and `b` of its ends: the field bends along the edge (a drag's rise, a
/// taper), which a split follows. A midpoint that moves outside them
/// crossed a jump (a step across the moving fault, a fault the field ends
/// at): splitting there would tear the triangle, not follow the field.
fn between(m: [f64; 3], a: [f64; 3], b: [f64; 3]) -> bool {
    let slack = 1e-6 * (dist(a, [0.0; 3]) + dist(b, [0.0; 3])) + 1e-12;
    dist(m, a) + dist(m, b) <= dist(a, b) + slack
}

/// The edges to split (sorted welded pairs), their midpoints and where the
/// move takes them.
struct Split {
    edges: Vec<(u32, u32)>,
    mids: Vec<[f64; 3]>,
    moves: Vec<[f64; 3]>,
}

/// A triangle whose split pieces the move turns over: its split edges and
/// its whole ones (welded pairs).
struct Fold {
    split: Vec<(u32, u32)>,
    whole: Vec<(u32, u32)>,
}

/// `triangles` with split edges replaced by the triangles of their split
/// (one, two or three edges: two, three or four triangles, wound as the
/// original). A split point is one vertex per pair of vertex copies at the
/// edge's ends (so each side of a crease keeps its normal), every copy at
/// the welded midpoint and in one weld class. Returns the triangles, for
/// each new vertex in order the index of the edge it splits, and every
/// triangle whose pieces the move turns over though it stays upright
/// itself.
fn split_triangles(
    out: &mut Pair,
    class: &mut Vec<u32>,
    triangles: &[[u32; 3]],
    split: &Split,
) -> (Vec<[u32; 3]>, Vec<usize>, Vec<Fold>) {
    let mut made: Vec<usize> = Vec::new();
    let mut folds: Vec<Fold> = Vec::new();
    // The split point of each pair of copies, and the first of each edge.
    let mut by_copies: FastMap<(u32, u32), u32> = FastMap::default();
    let mut first_of: Vec<Option<u32>> = vec![None; split.edges.len()];
    let mut kept = Vec::with_capacity(triangles.len() * 2);
    for &t in triangles {
        let mut mid: [Option<u32>; 3] = [None; 3];
        let mut fold = Fold {
            split: Vec::new(),
            whole: Vec::new(),
        };
        for (e, m) in mid.iter_mut().enumerate() {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let (ca, cb) = (class[a as usize], class[b as usize]);
            if ca == cb {
                continue;
            }
            let edge = (ca.min(cb), ca.max(cb));
            let Ok(k) = split.edges.binary_search(&edge) else {
                fold.whole.push(edge);
                continue;
            };
            fold.split.push(edge);
            let copies = if ca < cb { (a, b) } else { (b, a) };
            let v = *by_copies.entry(copies).or_insert_with(|| {
                let v = out.before.positions.len() as u32;
                for (m, at) in [
                    (&mut out.before, split.mids[k]),
                    (&mut out.after, add(split.mids[k], split.moves[k])),
                ] {
                    let (na, nb) = (m.normals[a as usize], m.normals[b as usize]);
                    m.positions.push(at);
                    m.normals.push(unit(add(na, nb)).unwrap_or(na));
                }
                class.push(*first_of[k].get_or_insert(v));
                made.push(k);
                v
            });
            *m = Some(v);
        }
        if mid == [None; 3] {
            kept.push(t);
            continue;
        }
        let pieces = pieces(&out.before, t, mid);
        if !turned(out, &[t]) && turned(out, &pieces) {
            folds.push(fold);
        }
        kept.extend(pieces);
    }
    (kept, made, folds)
}

/// Whether the move turns any of `triangles` over (its normal against the
/// one before) or collapses it.
fn turned(out: &Pair, triangles: &[[u32; 3]]) -> bool {
    let cross_of = |m: &TriMesh, t: [u32; 3]| {
        let [a, b, c] = t.map(|v| m.positions[v as usize]);
        cross(sub(b, a), sub(c, a))
    };
    triangles.iter().any(|&t| {
        let (a, b) = (cross_of(&out.before, t), cross_of(&out.after, t));
        let (la, lb) = (norm(a), norm(b));
        la > 0.0 && (lb <= 1e-12 * la || dot(a, b) <= 0.0)
    })
}

/// The triangles of `t` split at the points `mid[e]` of its edges
/// `t[e] -> t[e + 1]` (at least one).
fn pieces(out: &TriMesh, t: [u32; 3], mid: [Option<u32>; 3]) -> Vec<[u32; 3]> {
    let count = mid.iter().flatten().count();
    match count {
        3 => {
            let [m0, m1, m2] = mid.map(|m| m.unwrap());
            vec![[t[0], m0, m2], [m0, t[1], m1], [m2, m1, t[2]], [m0, m1, m2]]
        }
        1 => {
            // Turned so that the split edge is p0 -> p1.
            let e = (0..3).find(|&e| mid[e].is_some()).unwrap();
            let (p0, p1, p2) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
            let m = mid[e].unwrap();
            vec![[p0, m, p2], [m, p1, p2]]
        }
        _ => {
            // Turned so that the whole edge is p2 -> p0.
            let e = (0..3).find(|&e| mid[e].is_none()).unwrap();
            let (p0, p1, p2) = (t[(e + 1) % 3], t[(e + 2) % 3], t[e]);
            let (m01, m12) = (mid[(e + 1) % 3].unwrap(), mid[(e + 2) % 3].unwrap());
            let at = |v: u32| out.positions[v as usize];
            // The quad p0, m01, m12, p2 by its shorter diagonal.
            let corner = [m01, p1, m12];
            if dist(at(p0), at(m12)) <= dist(at(m01), at(p2)) {
                vec![corner, [p0, m01, m12], [p0, m12, p2]]
            } else {
                vec![corner, [m01, m12, p2], [m01, p2, p0]]
            }
        }
    }
}

/// `mesh` moved by `field` as `moved` (its vertices already moved, as
/// [`Field::displace`] moves them), refined where the move bends it (see
/// [`refined`]): a deviation of [`DEVIATION_SNAPS`] snaps (the model's
/// tolerance at the default snap fraction: a junction's points move with
/// the field exactly, so the mesh they are measured against must follow it
/// that closely), seams welded at the snap, and edges shorter than the
/// taper band whose ends move alike left unprobed: both ends on one side of
/// the drag's zone (the zone is crossed only by an edge whose ends move
/// differently) and clear of the band. Only the split points are moved
/// here; the rest of `moved` is kept as it is.
pub fn moved_refined(mesh: &TriMesh, moved: TriMesh, field: &Field, motion: Motion) -> TriMesh {
    let zone = &field.zone;
    let tol = Tolerance {
        deviation: DEVIATION_SNAPS * zone.snap,
        snap: zone.snap,
        coherent: field.band,
    };
    refined(mesh, moved, &tol, |points| {
        field.displace_points(points, motion)
    })
    .1
}

/// The deviation left unsplit, in snaps (10 snaps: the model tolerance at
/// the default snap fraction).
pub const DEVIATION_SNAPS: f64 = 10.0;
