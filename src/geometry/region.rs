//! Fault blocks: the region tree of the sketch-based paper (Algorithms 3-5).
//! The root is the model's bounds; each inner node is a fault dividing its
//! region into the hanging-wall and footwall sides; the leaves are the fault
//! blocks. A point's block is found by walking down the tree, asking at each
//! node on which side of that fault the point lies.
//!
//! A region is a closed mesh. [`divide`] cuts it by a fault's mid-surface
//! (the level set `d = 0` of [`Projector`]'s signed distance, through the
//! same capped half-space cutter as the zone cuts), and then decides whether
//! the fault really divides the region: the mid-surface continues beyond the
//! fault's edges as its tangent plane, so a cut always goes through, but a
//! fault that ends inside the region does not separate it. The fault divides
//! the region only if every point where the cut meets the region's boundary
//! lies on the fault itself (its foot within `reach` of the surface proper);
//! otherwise the fault lies inside the region ([`Division::Inside`]).
//!
//! Volumes are exact to rounding for planar faults; for curved faults the
//! cap between the cut's border points is flat triangles (chords), so the
//! box is divided finely ([`box_mesh`]) to keep the border close to the
//! fault.

use super::aabb::Aabb;
use super::bvh::Bvh;
use super::cut::Side;
use super::field::{Field, Motion};
use super::foot::{Foot, Projector};
use super::halfspace::{cut_by, Cutter};
use super::inside::contains;
use super::mesh::TriMesh;
use super::nurbs::Surface;
use super::triangulate::CapError;

use super::sampled::SurfaceGrid;
use super::vec3::{add, dist2, dot, lex_cmp, scale, sub};
use super::zone::Feet;
use super::FastMap;
use std::cell::RefCell;

type P = [f64; 3];

/// One node of a [`RegionTree`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    /// A fault block: its index in the caller's list of blocks.
    Block(u32),
    /// A region divided by splitter `splitter` (the caller's index of a
    /// fault) into its hanging-wall and footwall sides (node indices).
    Split {
        splitter: u32,
        hanging: u32,
        foot: u32,
    },
}

/// The region tree in one flat list: node 0 is the root (the bounds).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RegionTree {
    pub nodes: Vec<Node>,
}

impl RegionTree {
    /// The block a point lies in, `side(splitter)` saying on which side of
    /// each fault asked about it lies; `None` for an empty tree (or a
    /// malformed one: a node index out of range or a cycle).
    pub fn locate(&self, mut side: impl FnMut(u32) -> Side) -> Option<u32> {
        let mut at = 0usize;
        for _ in 0..=self.nodes.len() {
            match *self.nodes.get(at)? {
                Node::Block(b) => return Some(b),
                Node::Split {
                    splitter,
                    hanging,
                    foot,
                } => {
                    at = match side(splitter) {
                        Side::Hanging => hanging,
                        Side::Foot => foot,
                    } as usize;
                }
            }
        }
        None
    }
}

/// What a fault does to a region.
#[derive(Debug)]
pub enum Division {
    /// The fault's surface (continued as its tangent planes) misses the
    /// region, or only grazes it.
    Apart,
    /// The fault enters the region but ends inside it: no division.
    Inside,
    /// The fault divides the region; both sides closed.
    Divided { hanging: TriMesh, foot: TriMesh },
}

/// A closed box, each face divided into `n` x `n` squares (two triangles
/// each), outward-facing. Positions on shared edges are bit-identical, as
/// the half-space cutter needs.
pub fn box_mesh(b: &Aabb, n: usize) -> TriMesh {
    let n = n.max(1);
    let at = |k: usize, i: usize| {
        if i == n {
            b.max[k]
        } else {
            b.min[k] + (b.max[k] - b.min[k]) * (i as f64 / n as f64)
        }
    };
    let mut mesh = TriMesh::default();
    for k in 0..3 {
        // (a, c, k) right-handed: e_a x e_c = e_k.
        let (a, c) = ((k + 1) % 3, (k + 2) % 3);
        for max in [false, true] {
            let first = mesh.positions.len() as u32;
            let mut normal = [0.0; 3];
            normal[k] = if max { 1.0 } else { -1.0 };
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = [0.0; 3];
                    p[k] = if max { b.max[k] } else { b.min[k] };
                    p[a] = at(a, i);
                    p[c] = at(c, j);
                    mesh.positions.push(p);
                    mesh.normals.push(normal);
                }
            }
            let id = |i: usize, j: usize| first + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    let (p00, p10, p11, p01) =
                        (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    if max {
                        mesh.triangles.push([p00, p10, p11]);
                        mesh.triangles.push([p00, p11, p01]);
                    } else {
                        mesh.triangles.push([p00, p11, p10]);
                        mesh.triangles.push([p00, p01, p11]);
                    }
                }
            }
        }
    }
    mesh
}

/// Divides the closed `region` by the mid-surface `proj` projects onto
/// (see the module docs), `grid` its samples. Vertices within `snap` of the
/// surface are moved onto it; the fault reaches a point of the region's
/// boundary if the point lies within `reach` of the fault's edges or inside
/// them.
pub fn divide(
    region: &TriMesh,
    proj: &Projector<'_>,
    grid: &SurfaceGrid,
    snap: f64,
    reach: f64,
) -> Result<Division, CapError> {
    let samples = &grid.positions;
    let known = Known::default();
    let up = MidSurface::new(proj, grid, true, snap, &known);
    let down = MidSurface::new(proj, grid, false, snap, &known);
    let on_fault = |p: &P| {
        let f = up.foot(*p);
        f.beyond[0].abs().max(f.beyond[1].abs()) <= reach
    };
    let (hanging, foot) = match (cut_by(region, &up, true), cut_by(region, &down, true)) {
        (Ok(h), Ok(f)) => (h, f),
        (Err(e), _) | (_, Err(e)) => {
            // The caps do not close. Where the cut leaves the fault (its
            // tangent continuation, far past a curved fault's edges, turns
            // with the edge and folds), the fault does not divide the
            // region, and that needs no cap: decide from the open cut.
            let open = cut_by(region, &up, false)?;
            if open.mesh.triangles.is_empty() {
                return Ok(Division::Apart);
            }
            if open.border.iter().all(on_fault) {
                return Err(e);
            }
            return Ok(not_divided(region, samples, &open.border, on_fault));
        }
    };
    if hanging.mesh.triangles.is_empty() || foot.mesh.triangles.is_empty() {
        return Ok(Division::Apart);
    }
    // A cut that leaves a sliver of no volume only grazes the region.
    let whole = region.volume().abs();
    let least = hanging.mesh.volume().min(foot.mesh.volume());
    if least <= 1e-9 * whole {
        return Ok(Division::Apart);
    }
    if hanging.border.iter().all(on_fault) {
        return Ok(Division::Divided {
            hanging: hanging.mesh,
            foot: foot.mesh,
        });
    }
    Ok(not_divided(region, samples, &hanging.border, on_fault))
}

/// A fault whose cut leaves it somewhere on the region's boundary: it lies
/// inside the region if it reaches the boundary somewhere or a sample of it
/// lies inside, else it is apart (only its continuation meets the region).
fn not_divided(
    region: &TriMesh,
    samples: &[P],
    border: &[P],
    on_fault: impl Fn(&P) -> bool,
) -> Division {
    if border.iter().any(on_fault) || meets_inside(region, samples) {
        Division::Inside
    } else {
        Division::Apart
    }
}

/// The mid-surface as a cutter of a region: the level set `d = 0` of the
/// signed distance to the fault, continued past its edges as its tangent
/// planes, every answer taken from the exact foot ([`Projector::foot`]) of
/// the position asked about and nothing else (where the quick distance to
/// a tangent plane is certain of the side, it decides; the sample it is
/// taken at is found from the position alone too).
///
/// Why not the zone faces' cutter (`zone::Face`): to be quick it classifies
/// by the distance to the tangent plane at the sample a walk from the last
/// query ends on, and walks a cut point from its end's cached foot. Across a
/// region many times the fault's size, far from a curved fault, the tangent
/// continuations past a wavy edge disagree with one another, so two copies
/// of one box corner (or of one box edge, cut from the two faces that share
/// it) could be classified or cut differently depending on what was asked
/// before, and the cap would not close (W0630 on real faults). Here every
/// answer is a pure function of the position (the same bits in, the same
/// bits out), and the two cuts of one division agree on every vertex.
struct MidSurface<'p, 's> {
    proj: &'p Projector<'s>,
    /// +1 keeps the hanging wall (`d > 0`), -1 the footwall.
    keep: f64,
    snap: f64,
    lengths: (f64, f64),
    /// Chart `(v, u)`: counter-clockwise seen from outside the kept side.
    swap: bool,
    grid: &'p SurfaceGrid,
    /// What is known of each position asked about (pure, so shared by the
    /// division's two cuts).
    known: &'p Known,
}

/// Exact feet and signed distances by the bits of the point asked about,
/// and the cut points of edges by the bits of their ends (lexicographic
/// order): the division's two cuts split the same edges, and a split (a
/// dozen exact feet) is a pure function of the edge.
#[derive(Default)]
struct Known {
    feet: Feet,
    distances: RefCell<FastMap<[u64; 3], f64>>,
    splits: RefCell<FastMap<EdgeBits, (P, f64)>>,
}

/// An edge by the bits of its ends, the lexicographically smaller first.
type EdgeBits = [[u64; 3]; 2];

impl<'p, 's> MidSurface<'p, 's> {
    fn new(
        proj: &'p Projector<'s>,
        grid: &'p SurfaceGrid,
        hanging: bool,
        snap: f64,
        known: &'p Known,
    ) -> Self {
        let keep = if hanging { 1.0 } else { -1.0 };
        MidSurface {
            proj,
            keep,
            snap,
            lengths: proj.lengths(),
            // As `zone::Face`: outward from the kept side is -keep along the
            // oriented normal, to which (u, v) is right-handed when the
            // orientation is +1.
            swap: -keep * proj.orientation() < 0.0,
            grid,
            known,
        }
    }

    /// The signed distance of `p`: the quick one to the tangent plane at the
    /// nearest sample where it is sure of the side (and off the surface by
    /// more than the snap), else the exact foot's. Computed once per
    /// position, and from the position alone: the walk to the nearest
    /// sample starts from the nearest of a fixed sub-grid.
    fn distance(&self, p: P) -> f64 {
        let key = p.map(f64::to_bits);
        if let Some(&d) = self.known.distances.borrow().get(&key) {
            return d;
        }
        let mut hint = self.start(p);
        let quick = self.proj.side_hint(p, &mut hint);
        let d = if self.proj.sure(quick, 0.0) && quick.abs() > 2.0 * self.snap {
            quick
        } else {
            self.foot(p).distance
        };
        self.known.distances.borrow_mut().insert(key, d);
        d
    }

    /// The nearest sample of about 9 x 9 spread over the grid, corners
    /// included.
    fn start(&self, p: P) -> (usize, usize) {
        let g = self.grid;
        let spread = |n: usize| {
            let step = n.div_ceil(8).max(1);
            (0..n)
                .step_by(step)
                .chain(std::iter::once(n.saturating_sub(1)))
        };
        let mut best = (f64::INFINITY, (0, 0));
        for i in spread(g.nu) {
            for j in spread(g.nv) {
                let d = dist2(g.positions[g.index(i, j)], p);
                if d < best.0 {
                    best = (d, (i, j));
                }
            }
        }
        best.1
    }

    /// The exact foot of `p`, computed once per position.
    fn foot(&self, p: P) -> Foot {
        let key = p.map(f64::to_bits);
        if let Some(f) = self.known.feet.borrow().get(&key) {
            return *f;
        }
        let f = self.proj.foot(p);
        self.known.feet.borrow_mut().insert(key, f);
        f
    }

    /// The cut point of the edge from `a` to `b` (`a` lexicographically
    /// the smaller) and its parameter from `a`: see [`Cutter::split`].
    fn split_ordered(&self, a: P, b: P) -> (P, f64) {
        let d = sub(b, a);
        let at = |t: f64| add(a, scale(d, t));
        // The ends' distances as they were classified (their signs are the
        // sides), the walk from the nearer end's exact foot.
        let (mut t0, mut g0) = (0.0, self.distance(a));
        let (mut t1, mut g1) = (1.0, self.distance(b));
        let (mut t, mut f) = if g0.abs() <= g1.abs() {
            (t0, self.foot(a))
        } else {
            (t1, self.foot(b))
        };
        let mut best = (t, f.distance.abs());
        let mut stuck = 0;
        for _ in 0..64 {
            if g0 * g1 >= 0.0 || (g0 * g1).is_nan() || t1 - t0 <= 4.0 * f64::EPSILON {
                break;
            }
            let slope = dot(f.normal, d);
            let newton = t - f.distance / slope;
            let next = if slope != 0.0 && newton > t0 && newton < t1 {
                newton
            } else {
                (t0 - g0 * (t1 - t0) / (g1 - g0)).clamp(t0, t1)
            };
            f = self.proj.foot(at(next));
            t = next;
            let g = f.distance;
            if g.abs() < best.1 {
                best = (t, g.abs());
            }
            if g.abs() <= self.snap * 1e-6 {
                break;
            }
            // Illinois: an end kept twice has its value halved, so that the
            // bracket shrinks from both sides.
            if (g > 0.0) == (g0 > 0.0) {
                (t0, g0) = (t, g);
                stuck = if stuck < 0 { stuck - 1 } else { -1 };
                if stuck < -1 {
                    g1 *= 0.5;
                }
            } else {
                (t1, g1) = (t, g);
                stuck = if stuck > 0 { stuck + 1 } else { 1 };
                if stuck > 1 {
                    g0 *= 0.5;
                }
            }
        }
        // A jump, not a zero: the last bracket is where it is.
        let t = if best.1 <= self.snap {
            best.0
        } else {
            0.5 * (t0 + t1)
        };
        (at(t), t)
    }
}

impl Cutter for MidSurface<'_, '_> {
    const CURVED: bool = true;

    fn classify(&self, p: P) -> (bool, bool) {
        let v = self.keep * self.distance(p);
        (v > self.snap, v.abs() <= self.snap)
    }

    /// Along the foot's normal onto the surface (beyond an edge, onto its
    /// tangent plane there).
    fn snap(&self, p: P) -> P {
        let f = self.foot(p);
        if f.inside {
            f.point
        } else {
            sub(p, scale(f.normal, f.distance))
        }
    }

    /// Newton on the exact distance along the edge (its slope is the foot
    /// normal's component along the edge), safeguarded by regula falsi
    /// (Illinois) inside the bracket the vertices' sides give, so it stays
    /// on the edge and converges to the sign change, even where that is a
    /// jump between two tangent continuations rather than a zero (then to
    /// the jump). Walked from the lexicographically smaller end, so it
    /// depends on the edge only.
    fn split(&self, inside: P, outside: P) -> (P, f64) {
        let flip = lex_cmp(outside, inside).is_lt();
        let (a, b) = if flip {
            (outside, inside)
        } else {
            (inside, outside)
        };
        let key = [a.map(f64::to_bits), b.map(f64::to_bits)];
        if let Some(&(p, t)) = self.known.splits.borrow().get(&key) {
            return (p, if flip { 1.0 - t } else { t });
        }
        let (p, t) = self.split_ordered(a, b);
        self.known.splits.borrow_mut().insert(key, (p, t));
        (p, if flip { 1.0 - t } else { t })
    }

    fn chart(&self, p: P) -> [f64; 2] {
        let f = self.foot(p);
        // Beyond an edge the chart continues in the tangent plane there.
        let a = f.u * self.lengths.0 + f.beyond[0] + 0.0;
        let b = f.v * self.lengths.1 + f.beyond[1] + 0.0;
        if self.swap {
            [b, a]
        } else {
            [a, b]
        }
    }

    fn cap_normal(&self, p: P) -> P {
        scale(self.foot(p).normal, -self.keep)
    }
}

/// Whether any of a fault's mid-surface samples lies inside the closed
/// `region`: a fault wholly inside a region touches none of its boundary.
fn meets_inside(region: &TriMesh, samples: &[P]) -> bool {
    let Some(b) = Aabb::around(region.positions.iter().copied()) else {
        return false;
    };
    let candidates: Vec<P> = samples
        .iter()
        .copied()
        .filter(|p| b.overlaps(&Aabb { min: *p, max: *p }))
        .collect();
    if candidates.is_empty() {
        return false;
    }
    let bvh = Bvh::new(region);
    // A sample of every few is enough to find a fault inside (it is a
    // surface, not a point), and keeps this linear in the region's size.
    let step = candidates.len().div_ceil(64).max(1);
    candidates
        .iter()
        .step_by(step)
        .any(|&p| contains(region, &bvh, p))
}

/// The side of the fault `proj` projects onto that `p` lies on (a point on
/// the surface counts as footwall), deciding from the quick tangent-plane
/// distance where its error bound allows, else from the exact foot (a pure
/// function of `p`, so the answer never depends on the queries before).
/// `hint` is the walk's start, updated (see [`Projector::side_hint`]).
pub fn side_of(proj: &Projector<'_>, p: P, hint: &mut (usize, usize)) -> Side {
    let quick = proj.side_hint(p, hint);
    let d = if proj.sure(quick, 0.0) {
        quick
    } else {
        proj.foot(p).distance
    };
    if d > 0.0 {
        Side::Hanging
    } else {
        Side::Foot
    }
}

/// `surface` moved by `moves` (each field with its motion, oldest first,
/// each applied where the earlier ones left the surface), sampled again as
/// `grid` was: each control point is moved by the displacement of the
/// surface's point at its Greville parameters. Exact for a rigid move (a
/// block in a field's interior); where a field tapers, off by the field's
/// curvature times the square of the control spacing, which the taper's
/// width (at least four slips) keeps small. `None` without moves or where
/// nothing moves, or if the moved net is not a valid surface.
pub fn displaced_surface(
    surface: &Surface,
    grid: &SurfaceGrid,
    moves: &[(&Field<'_>, Motion)],
) -> Option<(Surface, SurfaceGrid)> {
    let greville = |knots: &[f64], degree: usize, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
            .collect()
    };
    let (nu, nv) = (surface.nu(), surface.nv());
    let gu = greville(surface.knots_u(), surface.degree_u(), nu);
    let gv = greville(surface.knots_v(), surface.degree_v(), nv);
    let at: Vec<P> = gu
        .iter()
        .flat_map(|&u| gv.iter().map(move |&v| (u, v)))
        .map(|(u, v)| surface.point(u, v))
        .collect();
    let mut moved = at.clone();
    for (field, motion) in moves {
        moved = field.displace_points(&moved, *motion);
    }
    if moved == at {
        return None;
    }
    let mut points = Vec::with_capacity(nu * nv);
    let mut weights = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let k = i * nv + j;
            let c = surface.control_point(i, j)?;
            points.push(add(c, sub(moved[k], at[k])));
            weights.push(surface.weight(i, j)?);
        }
    }
    let s = Surface::new(
        surface.degree_u(),
        surface.degree_v(),
        surface.knots_u().to_vec(),
        surface.knots_v().to_vec(),
        nu,
        nv,
        points,
        weights,
    )
    .ok()?;
    let g = s.grid(grid.nu, grid.nv, true);
    Some((s, g))
}
