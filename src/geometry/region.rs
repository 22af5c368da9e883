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
use super::foot::Projector;
use super::halfspace::cut_by;
use super::inside::contains;
use super::mesh::TriMesh;
use super::triangulate::CapError;
use super::zone::{Face, Feet};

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
/// (see the module docs). Vertices within `snap` of the surface are moved
/// onto it; the fault reaches a point of the region's boundary if the point
/// lies within `reach` of the fault's edges or inside them.
pub fn divide(
    region: &TriMesh,
    proj: &Projector<'_>,
    samples: &[P],
    snap: f64,
    reach: f64,
) -> Result<Division, CapError> {
    let feet = Feet::default();
    let up = Face::new(proj, 0.0, true, snap, &feet);
    let hanging = cut_by(region, &up, true)?;
    if hanging.mesh.triangles.is_empty() {
        return Ok(Division::Apart);
    }
    let down = Face::new(proj, 0.0, false, snap, &feet);
    let foot = cut_by(region, &down, true)?;
    if foot.mesh.triangles.is_empty() {
        return Ok(Division::Apart);
    }
    // A cut that leaves a sliver of no volume only grazes the region.
    let whole = region.volume().abs();
    let least = hanging.mesh.volume().min(foot.mesh.volume());
    if least <= 1e-9 * whole {
        return Ok(Division::Apart);
    }
    let on_fault = |p: &P| {
        let f = up.foot(*p);
        f.beyond[0].abs().max(f.beyond[1].abs()) <= reach
    };
    if hanging.border.iter().all(on_fault) {
        return Ok(Division::Divided {
            hanging: hanging.mesh,
            foot: foot.mesh,
        });
    }
    if hanging.border.iter().any(on_fault) || meets_inside(region, samples) {
        Ok(Division::Inside)
    } else {
        Ok(Division::Apart)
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
