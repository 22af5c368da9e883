//! The box clip: bodies and surfaces clipped to the model's bounds.
//!
//! [`clip_to_box`] cuts a mesh by the six faces of an axis-aligned box, one
//! after another in the fixed order of [`FACE_ORDER`], drops what lies outside
//! and, for a closed body, caps every cut with the polygons of its cut loops so
//! that the result is closed again.
//!
//! Each face is one cut by the half-space cutter ([`super::halfspace`]), with
//! the face's plane as its [`Cutter`]; this module is the plane, the box's
//! face order and the errors reported per face.
//!
//! # Exactness
//!
//! - A vertex is classified by comparing one coordinate with the plane's, which
//!   is exact. A point exactly on a plane counts as lying just below it (on its
//!   −axis side), as if every plane were raised by an infinitesimal amount. Two
//!   boxes that share a face therefore split a mesh without gap or overlap, and a
//!   plane through vertices makes no slivers: where a cut passes through a
//!   vertex, the vertex itself is the cut point. Vertices within `1e-12`
//!   (relative to the coordinates along the axis) of a plane are first moved
//!   onto it, so rounding (samples meant to lie on the bounds, vertices meant
//!   to lie on each other's planes) makes no slivers either.
//! - A new vertex on an edge is interpolated from the endpoint inside to the one
//!   outside, an order that depends on the positions alone, so the two triangles
//!   sharing the edge (even through rim vertices duplicated for sharp normals)
//!   get the same bits. Its coordinate along the axis is set to the plane's, and
//!   its other coordinates are clamped to the edge's range, so it still
//!   satisfies the planes already applied: every output vertex lies in the box.
//! - Caps are triangulated in 2-D with exact orientation predicates
//!   ([`super::triangulate`]).
//!
//! A closed input must be a closed, consistently oriented surface once vertices
//! with equal positions are welded; a cut whose segments do not close up is
//! reported as [`ClipError::OpenCut`].
//!
//! # Limits
//!
//! - The output is closed and consistently oriented edge by edge. Where the
//!   exact intersection is pinched (a plane tangent to a saddle, so that two
//!   lobes of the cap meet at a vertex), the output is pinched there too.
//! - A plane that passes within rounding of where two edges meet, without
//!   going through a vertex, can leave a genuine sliver (two cut points a few
//!   ulps apart); it stays consistent.
//! - Snapping moves vertices by up to `1e-12` of the coordinate magnitude.
//! - An open surface lying wholly in a face plane is kept by both boxes that
//!   share that face (each sees it in its closed box).

use std::borrow::Cow;
use std::fmt;

use super::aabb::Aabb;
use super::halfspace::{cut_by, Cutter};
use super::mesh::TriMesh;
use super::triangulate::CapError;

/// One face of the clipping box: the plane `axis = min[axis]` (`max == false`,
/// keeping the side above it) or `axis = max[axis]` (keeping the side below).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BoxFace {
    /// 0, 1 or 2 for x, y or z.
    pub axis: usize,
    pub max: bool,
}

impl fmt::Display for BoxFace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let axis = ["x", "y", "z"].get(self.axis).copied().unwrap_or("?");
        write!(f, "{axis} {}", if self.max { "max" } else { "min" })
    }
}

/// The order in which [`clip_to_box`] applies the box's faces.
pub const FACE_ORDER: [BoxFace; 6] = [
    BoxFace {
        axis: 0,
        max: false,
    },
    BoxFace { axis: 0, max: true },
    BoxFace {
        axis: 1,
        max: false,
    },
    BoxFace { axis: 1, max: true },
    BoxFace {
        axis: 2,
        max: false,
    },
    BoxFace { axis: 2, max: true },
];

/// Why a mesh could not be clipped.
#[derive(Clone, Debug, PartialEq)]
pub enum ClipError {
    /// A bound is NaN, or `min > max` on this axis.
    InvalidBox { axis: usize, min: f64, max: f64 },
    /// The mesh was passed as closed, but its cut by this face does not close
    /// up: `open_ends` cut vertices have more segments arriving than leaving or
    /// the reverse. The mesh is not closed (or not consistently oriented) there.
    OpenCut { face: BoxFace, open_ends: usize },
    /// The mesh was passed as closed, but a clockwise cut loop (a hole in the
    /// cap) lies inside no counter-clockwise one: the mesh is inside out or
    /// self-intersecting there.
    StrayHole { face: BoxFace },
}

impl fmt::Display for ClipError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClipError::InvalidBox { axis, min, max } => {
                write!(f, "invalid clipping box: axis {axis} from {min} to {max}")
            }
            ClipError::OpenCut { face, open_ends } => write!(
                f,
                "the cut by the box's {face} face does not close ({open_ends} open ends): \
                 the body is not a closed surface there"
            ),
            ClipError::StrayHole { face } => write!(
                f,
                "the cut by the box's {face} face has a hole outside any outline: \
                 the body is inside out or self-intersecting there"
            ),
        }
    }
}

impl std::error::Error for ClipError {}

/// Clips `mesh` to the box `[min, max]`.
///
/// With `closed`, the mesh is taken as a closed, consistently oriented body
/// (counter-clockwise outward, closed once equal positions are welded) and each
/// cut is capped, so the result is closed too; otherwise it is an open surface
/// that is cut and trimmed, without caps.
///
/// A mesh that lies in the (closed) box is returned unchanged, one with no
/// vertex strictly inside a face's half-space comes back empty
/// ([`TriMesh::default`]). The faces are applied in the order of
/// [`FACE_ORDER`]; the work is linear in the number of triangles per face that
/// cuts the mesh, and the output is deterministic.
///
/// [`clip_in_place`] does the same without copying a mesh that is inside.
pub fn clip_to_box(
    mesh: &TriMesh,
    min: [f64; 3],
    max: [f64; 3],
    closed: bool,
) -> Result<TriMesh, ClipError> {
    clip(mesh, min, max, closed).map(Cow::into_owned)
}

/// [`clip_to_box`] without a copy of a mesh that is inside the box: borrowed
/// then, owned if the box cut it.
pub fn clip_borrowed(
    mesh: &TriMesh,
    min: [f64; 3],
    max: [f64; 3],
    closed: bool,
) -> Result<Cow<'_, TriMesh>, ClipError> {
    clip(mesh, min, max, closed)
}

/// [`clip_to_box`] on a mesh the caller owns: one inside the box is left as it
/// is (no copy), any other replaced by its clipped version. On error the mesh
/// is unchanged.
pub fn clip_in_place(
    mesh: &mut TriMesh,
    min: [f64; 3],
    max: [f64; 3],
    closed: bool,
) -> Result<(), ClipError> {
    if let Cow::Owned(clipped) = clip(mesh, min, max, closed)? {
        *mesh = clipped;
    }
    Ok(())
}

fn clip(
    mesh: &TriMesh,
    min: [f64; 3],
    max: [f64; 3],
    closed: bool,
) -> Result<Cow<'_, TriMesh>, ClipError> {
    for axis in 0..3 {
        if min[axis].is_nan() || max[axis].is_nan() || min[axis] > max[axis] {
            return Err(ClipError::InvalidBox {
                axis,
                min: min[axis],
                max: max[axis],
            });
        }
    }
    let mut cur: Cow<'_, TriMesh> = Cow::Borrowed(mesh);
    let mut bounds = Aabb::EMPTY;
    cur.positions.iter().for_each(|&p| bounds.include(p));
    for face in FACE_ORDER {
        let a = face.axis;
        let c = if face.max { max[a] } else { min[a] };
        let (lo, hi) = (bounds.min[a], bounds.max[a]);
        let inside = if face.max { hi <= c } else { lo >= c };
        if inside {
            continue;
        }
        let reaches_in = if face.max { lo < c } else { hi > c };
        if !reaches_in {
            return Ok(Cow::Owned(TriMesh::default()));
        }
        let (next, next_bounds) = cut(&cur, face, c, [lo, hi], closed)?;
        if next.triangles.is_empty() {
            return Ok(Cow::Owned(TriMesh::default()));
        }
        bounds = next_bounds;
        cur = Cow::Owned(next);
    }
    Ok(cur)
}

/// Vertices this close to a plane (relative to the largest coordinate along
/// its axis, mesh or plane) are moved onto it before the cut, so that rounding
/// (samples meant to lie on the model's bounds, vertices meant to lie on
/// another's plane) makes no slivers.
const SNAP: f64 = 1e-12;

/// One face of the box as a [`Cutter`]. The chart is the in-plane frame
/// `(u, v, outward normal)`, right-handed, so counter-clockwise in `(u, v)` is
/// counter-clockwise seen from outside.
#[derive(Clone, Copy)]
struct PlaneCut {
    axis: usize,
    u: usize,
    v: usize,
    c: f64,
    /// Keeps the side below the plane (a max face); on-plane points are kept.
    max: bool,
    /// The snap distance ([`SNAP`] relative to the coordinates along the axis).
    tol: f64,
    normal: [f64; 3],
}

impl PlaneCut {
    fn new(face: BoxFace, c: f64, tol: f64) -> PlaneCut {
        let (a1, a2) = ((face.axis + 1) % 3, (face.axis + 2) % 3);
        let (u, v) = if face.max { (a1, a2) } else { (a2, a1) };
        let mut normal = [0.0; 3];
        normal[face.axis] = if face.max { 1.0 } else { -1.0 };
        PlaneCut {
            axis: face.axis,
            u,
            v,
            c,
            max: face.max,
            tol,
            normal,
        }
    }
}

impl Cutter for PlaneCut {
    #[inline(always)]
    fn classify(&self, p: [f64; 3]) -> (bool, bool) {
        let x = p[self.axis];
        let on = x == self.c || (x - self.c).abs() <= self.tol;
        let keep = if on {
            self.max
        } else if self.max {
            x < self.c
        } else {
            x > self.c
        };
        (keep, on)
    }

    fn snap(&self, mut p: [f64; 3]) -> [f64; 3] {
        p[self.axis] = self.c;
        p
    }

    /// Interpolated from inside to outside, the axis coordinate set to the
    /// plane's and the others clamped to the edge's range, so the point still
    /// satisfies the planes already applied.
    fn split(&self, pi: [f64; 3], po: [f64; 3]) -> ([f64; 3], f64) {
        let (a, c) = (self.axis, self.c);
        let t = (c - pi[a]) / (po[a] - pi[a]);
        let mut p = [0.0; 3];
        for k in 0..3 {
            p[k] = if k == a {
                c
            } else {
                let x = pi[k] + t * (po[k] - pi[k]);
                x.max(pi[k].min(po[k])).min(pi[k].max(po[k]))
            };
        }
        (p, t)
    }

    /// In-plane coordinates, with −0.0 folded into 0.0 so that equal points
    /// compare equal under a total order.
    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        [p[self.u] + 0.0, p[self.v] + 0.0]
    }

    fn cap_normal(&self, _: [f64; 3]) -> [f64; 3] {
        self.normal
    }
}

/// Cuts by one face plane and, for a closed mesh, caps the cut. Returns the
/// mesh and its bounds.
fn cut(
    mesh: &TriMesh,
    face: BoxFace,
    c: f64,
    bounds: [f64; 2],
    closed: bool,
) -> Result<(TriMesh, Aabb), ClipError> {
    let tol = SNAP * c.abs().max(bounds[0].abs()).max(bounds[1].abs());
    let plane = PlaneCut::new(face, c, tol);
    cut_by(mesh, &plane, closed)
        .map(|c| (c.mesh, c.bounds))
        .map_err(|e| match e {
            CapError::Open(open_ends) => ClipError::OpenCut { face, open_ends },
            CapError::StrayHole => ClipError::StrayHole { face },
        })
}
