//! Whether two meshes meet, and if not how far apart they are: queries over
//! pairs of triangles that the two meshes' box trees ([`Bvh`]) find close,
//! each decided by the exact triangle predicates of [`super::triangle`].
//! Triangles are closed: meshes that only touch meet.

use super::aabb::Aabb;
use super::bvh::Bvh;
use super::mesh::TriMesh;
use super::triangle::{intersection_point, part_in_box, triangles_intersect};
use super::vec3::lex_cmp;

type P = [f64; 3];

/// How two meshes relate inside a box.
#[derive(Clone, Debug, PartialEq)]
pub enum Meeting {
    /// Some triangles meet (touching counts).
    Intersect {
        /// Number of intersecting triangle pairs.
        segments: usize,
        /// The lexicographically smallest (x, then y, then z) of the pairs'
        /// [`intersection_point`]s (midpoints of their intersection
        /// segments): deterministic, independent of traversal.
        point: P,
    },
    /// No triangles meet: the smallest distance and a closest pair of points
    /// (`a` on the first mesh). If either mesh has no triangle in the box,
    /// `gap` is infinite and both points are `[f64::INFINITY; 3]`.
    Apart { gap: f64, a: P, b: P },
}

/// Whether `a` and `b` (with their hierarchies `ba`, `bb`, built from them)
/// meet, and if not, how far apart they are. With `within = Some(w)` both
/// are first cut to that closed box ([`part_in_box`]): they meet if
/// their parts inside it do, and the gap is the distance between those parts.
/// Triangles wholly inside the box are decided exactly; the cut pieces of
/// triangles crossing its faces carry the rounding of the cut.
pub fn meshes_meet(a: &TriMesh, ba: &Bvh, b: &TriMesh, bb: &Bvh, within: Option<Aabb>) -> Meeting {
    let pieces = |m: &TriMesh, t: u32| match &within {
        None => vec![m.corners(t)],
        Some(w) => part_in_box(m.corners(t), w),
    };
    let mut segments = 0usize;
    let mut point: Option<P> = None;
    ba.overlapping_pairs_within(a, bb, b, within, |i, j| {
        let (pa, pb) = (pieces(a, i), pieces(b, j));
        let mut met = false;
        for &ta in &pa {
            for &tb in &pb {
                if !triangles_intersect(ta, tb) {
                    continue;
                }
                met = true;
                let p = intersection_point(ta, tb);
                let smaller = point.is_none_or(|q| lex_cmp(p, q).is_lt());
                if smaller {
                    point = Some(p);
                }
            }
        }
        segments += met as usize;
    });
    if let Some(point) = point {
        return Meeting::Intersect { segments, point };
    }
    match ba.closest_pair(a, bb, b, within) {
        Some(c) => Meeting::Apart {
            gap: c.distance,
            a: c.on_a,
            b: c.on_b,
        },
        None => Meeting::Apart {
            gap: f64::INFINITY,
            a: [f64::INFINITY; 3],
            b: [f64::INFINITY; 3],
        },
    }
}

/// [`first_contact`] with the pairs for which `later(i, j)` holds tried only
/// if no other pair meets, in the same order: the same answer as
/// `first_contact(.., later)` followed by `first_contact(.., !later)`, with
/// one traversal of the trees instead of two.
pub fn first_contact_deferring(
    a: &TriMesh,
    ba: &Bvh,
    b: &TriMesh,
    bb: &Bvh,
    later: impl Fn(u32, u32) -> bool,
) -> Option<(u32, u32, P)> {
    let mut deferred = Vec::new();
    let meets = |i: u32, j: u32| {
        let (ta, tb) = (a.corners(i), b.corners(j));
        triangles_intersect(ta, tb).then(|| (i, j, intersection_point(ta, tb)))
    };
    let mut found = None;
    ba.overlapping_pairs_until(a, bb, b, None, |i, j| {
        if later(i, j) {
            deferred.push((i, j));
            return false;
        }
        found = meets(i, j);
        found.is_some()
    });
    found.or_else(|| deferred.into_iter().find_map(|(i, j)| meets(i, j)))
}

/// The first triangle pair of `a` and `b` that meets, in the fixed traversal
/// order of [`Bvh::overlapping_pairs_until`], as `(triangle of a, triangle of
/// b, a common point)`; `None` if the meshes do not meet. It stops at the
/// first contact, so deciding "they cross" costs one descent of the trees
/// where they do; where they do not, every pair of overlapping boxes is
/// visited (as [`meshes_meet`] does before its gap search, which this skips).
/// Deterministic: the same meshes give the same pair and point.
///
/// Pairs for which `skip(i, j)` holds are not tested (e.g. to look at the
/// cheap pairs first and at the others only if those do not meet).
pub fn first_contact(
    a: &TriMesh,
    ba: &Bvh,
    b: &TriMesh,
    bb: &Bvh,
    skip: impl Fn(u32, u32) -> bool,
) -> Option<(u32, u32, P)> {
    let mut found = None;
    ba.overlapping_pairs_until(a, bb, b, None, |i, j| {
        if skip(i, j) {
            return false;
        }
        let (ta, tb) = (a.corners(i), b.corners(j));
        if triangles_intersect(ta, tb) {
            found = Some((i, j, intersection_point(ta, tb)));
            true
        } else {
            false
        }
    });
    found
}
