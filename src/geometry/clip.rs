//! Clipping bodies and surfaces to the model's bounds.
//!
//! [`clip_to_box`] cuts a mesh by the six faces of an axis-aligned box, one
//! after another in the fixed order of [`FACE_ORDER`], drops what lies outside
//! and, for a closed body, caps every cut with the polygons of its cut loops so
//! that the result is closed again.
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
//! - Caps are triangulated in 2-D with exact orientation predicates.
//!
//! # Caps
//!
//! Each triangle that crosses a plane contributes one directed segment of the
//! cut; the segments form loops (several, nested, possibly touching at
//! vertices) that bound the cap. The cap is the constrained Delaunay
//! triangulation of the region they bound (spade) unless that would use an
//! edge along which the body touches the plane from inside. Otherwise the
//! loops are traced so that touching loops are
//! separated wherever the region they bound is, the loops winding
//! counter-clockwise (seen from outside) become outer boundaries and the
//! clockwise ones holes, each hole is bridged into the smallest outer boundary
//! that contains it, and the resulting polygons are ear-clipped, preferring
//! ears that are not nearly flat and whose diagonal passes no point nearly
//! (so no sliver is left for last), and never taking as a diagonal an edge
//! along which the body touches the plane from inside. Cap triangles
//! face the plane's outward normal and have their own vertex copies (same
//! positions as the body's rim), so their normals are sharp.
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

use super::FastMap as HashMap;
use std::borrow::Cow;
use std::fmt;

use robust::Coord;

use super::aabb::Aabb;
use super::mesh::TriMesh;
use super::predicates::orient2d;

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

/// What a mesh is cut by: one plane of the clipping box here, one face of a
/// fault zone in [`crate::geometry::zone`]. The cut keeps the side a cutter
/// classifies as kept, and caps it in the cutter's 2-D chart.
///
/// Every method must be a pure function of its arguments (the same bits in,
/// the same bits out): a position shared by several vertices (rim vertices
/// split for sharp normals) must be classified, cut and charted the same way
/// each time, or the cut would not close.
pub(crate) trait Cutter {
    /// `(keep, on)`: whether `p` is on the kept side, and whether it lies on
    /// the cutting surface (within the cutter's snap distance). An `on` point
    /// is kept or not as the cutter decides, the same for all on points.
    fn classify(&self, p: [f64; 3]) -> (bool, bool);
    /// An `on` point moved onto the cutting surface.
    fn snap(&self, p: [f64; 3]) -> [f64; 3];
    /// The cut point of the edge from kept `inside` to dropped `outside`, and
    /// where it lies along the edge (0 at `inside`, 1 at `outside`), by which
    /// the vertex normal is interpolated.
    fn split(&self, inside: [f64; 3], outside: [f64; 3]) -> ([f64; 3], f64);
    /// Coordinates of a point of the cutting surface in a 2-D chart that is
    /// counter-clockwise seen from outside the kept side.
    fn chart(&self, p: [f64; 3]) -> [f64; 2];
    /// The normal of a cap vertex at `p`: outward from the kept side.
    fn cap_normal(&self, p: [f64; 3]) -> [f64; 3];
    /// The cutting surface is curved: where a cap cannot have the
    /// constrained Delaunay triangulation, the ear-clipped fallback is still
    /// flipped toward it, to keep triangles short across the curvature.
    const CURVED: bool = false;
}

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

const KEEP: u8 = 1;
/// On the plane, or within [`SNAP`] of it and moved onto it.
const ON: u8 = 2;

/// Vertices this close to a plane (relative to the largest coordinate along
/// its axis, mesh or plane) are moved onto it before the cut, so that rounding
/// (samples meant to lie on the model's bounds, vertices meant to lie on
/// another's plane) makes no slivers.
const SNAP: f64 = 1e-12;

/// Set on an [`ON`] vertex once a kept triangle uses it.
const USED: u8 = 4;

/// The output under construction.
struct Builder<'a, C> {
    src: &'a TriMesh,
    cutter: &'a C,
    closed: bool,
    flags: Vec<u8>,
    /// Output index of each input vertex, `u32::MAX` until it has one.
    remap: Vec<u32>,
    splits: HashMap<u64, u32>,
    out: TriMesh,
    bounds: Aabb,
    /// Cap boundary edges, counter-clockwise around the cap in the chart.
    rim: Vec<[[f64; 2]; 2]>,
    /// The position of each rim point, by the bits of its chart coordinates.
    rim_points: HashMap<[u64; 2], [f64; 3]>,
    /// Chart coordinates of output vertices, once computed.
    charts: HashMap<u32, [f64; 2]>,
    /// Output vertices on the cutting surface (cut points and vertices on it).
    border: Vec<u32>,
    /// Edges of kept triangles that lie in the plane: the body touches the
    /// plane along them from inside, and a cap diagonal along one would
    /// share it (a pinch the welded mesh cannot tell from a fold).
    seams: Vec<[[f64; 2]; 2]>,
}

impl<C: Cutter> Builder<'_, C> {
    /// A source position, snapped onto the plane when flagged [`ON`].
    fn pos(&self, i: u32) -> [f64; 3] {
        let p = self.src.positions[i as usize];
        if self.flags[i as usize] & ON != 0 {
            self.cutter.snap(p)
        } else {
            p
        }
    }

    fn push(&mut self, p: [f64; 3], n: [f64; 3]) -> u32 {
        let r = self.out.positions.len() as u32;
        self.out.positions.push(p);
        self.out.normals.push(n);
        self.bounds.include(p);
        r
    }

    /// The output index of input vertex `i` (kept, or on the plane).
    fn vertex(&mut self, i: u32) -> u32 {
        let f = &mut self.flags[i as usize];
        if *f & ON != 0 {
            *f |= USED;
        }
        let r = self.remap[i as usize];
        if r != u32::MAX {
            return r;
        }
        let r = self.push(self.pos(i), self.src.normals[i as usize]);
        self.remap[i as usize] = r;
        if self.flags[i as usize] & ON != 0 {
            self.border.push(r);
        }
        r
    }

    /// The cut point of the edge from kept vertex `vin` to dropped vertex
    /// `vout`: one of them when it lies on the plane, else a new vertex shared
    /// by both triangles on the edge.
    fn split(&mut self, vin: u32, vout: u32) -> u32 {
        let (fin, fout) = (self.flags[vin as usize], self.flags[vout as usize]);
        if fin & ON != 0 {
            return self.vertex(vin);
        }
        if fout & ON != 0 {
            return self.vertex(vout);
        }
        let key = (u64::from(vin.min(vout)) << 32) | u64::from(vin.max(vout));
        if let Some(&r) = self.splits.get(&key) {
            return r;
        }
        let (pi, po) = (
            self.src.positions[vin as usize],
            self.src.positions[vout as usize],
        );
        let (p, t) = self.cutter.split(pi, po);
        let (ni, no) = (
            self.src.normals[vin as usize],
            self.src.normals[vout as usize],
        );
        let mut n = [0.0; 3];
        for k in 0..3 {
            n[k] = ni[k] + t * (no[k] - ni[k]);
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = if len > 0.0 && len.is_finite() {
            [n[0] / len, n[1] / len, n[2] / len]
        } else {
            ni
        };
        let r = self.push(p, n);
        self.splits.insert(key, r);
        self.border.push(r);
        r
    }

    fn at(&self, r: u32) -> [f64; 3] {
        self.out.positions[r as usize]
    }

    /// The chart coordinates of output vertex `r` (computed once).
    fn uv(&mut self, r: u32) -> [f64; 2] {
        if let Some(&uv) = self.charts.get(&r) {
            return uv;
        }
        let uv = self.cutter.chart(self.at(r));
        self.charts.insert(r, uv);
        uv
    }

    /// Records a cap boundary edge from output vertex `a` to `b`.
    fn rim_edge(&mut self, a: u32, b: u32) {
        let (ua, ub) = (self.uv(a), self.uv(b));
        if ua != ub {
            self.rim_points.insert(bits(ua), self.at(a));
            self.rim_points.insert(bits(ub), self.at(b));
            self.rim.push([ua, ub]);
        }
    }

    /// A triangle with a corner on the plane, or crossing it.
    #[inline(never)]
    fn triangle(&mut self, t: [u32; 3], f: [u8; 3]) {
        let kept = (f[0] & KEEP) + (f[1] & KEEP) + (f[2] & KEEP);
        if kept == 3 {
            // A triangle lying in a max plane (on-plane points count as inside)
            // that faces into the body: the body is outside here, and in the
            // limit the triangle and the cap over it cancel. Drop it and let
            // its edges cancel against the cap's.
            if self.closed && (f[0] & f[1] & f[2] & ON) != 0 {
                let x = t.map(|i| self.pos(i));
                let p = x.map(|x| self.cutter.chart(x));
                if orient2d(p[0], p[1], p[2]) <= 0.0 {
                    for k in 0..3 {
                        self.rim_points.insert(bits(p[k]), x[k]);
                        self.rim.push([p[k], p[(k + 1) % 3]]);
                    }
                    return;
                }
            }
            let o = t.map(|i| self.vertex(i));
            // Snapping can move two corners onto the same point.
            let [p, q, r] = o.map(|i| self.at(i));
            if p != q && q != r && r != p {
                self.out.triangles.push(o);
                if self.closed {
                    for k in 0..3 {
                        if f[k] & f[(k + 1) % 3] & ON != 0 {
                            let seam = [self.uv(o[k]), self.uv(o[(k + 1) % 3])];
                            self.seams.push(seam);
                        }
                    }
                }
            }
            return;
        }
        let mut poly = [0u32; 4];
        let mut len = 0;
        let (mut exit, mut entry) = (0, 0);
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            let (ki, kj) = (f[k] & KEEP != 0, f[(k + 1) % 3] & KEEP != 0);
            if ki {
                poly[len] = self.vertex(i);
                len += 1;
            }
            if ki != kj {
                let r = if ki {
                    self.split(i, j)
                } else {
                    self.split(j, i)
                };
                poly[len] = r;
                len += 1;
                if ki {
                    exit = r;
                } else {
                    entry = r;
                }
            }
        }
        // Drop repeated points: a cut through a vertex repeats it, and two cut
        // points can round to the same position (the triangle between them
        // would be degenerate once positions are welded).
        let mut q = [0u32; 4];
        let mut m = 0;
        for &r in &poly[..len] {
            if m == 0 || self.at(q[m - 1]) != self.at(r) {
                q[m] = r;
                m += 1;
            }
        }
        while m > 1 && self.at(q[m - 1]) == self.at(q[0]) {
            m -= 1;
        }
        if m >= 3 {
            self.out.triangles.push([q[0], q[1], q[2]]);
            if m == 4 {
                self.out.triangles.push([q[0], q[2], q[3]]);
            }
        }
        // The kept part's boundary runs exit -> entry along the plane; the cap
        // runs the other way.
        if self.closed {
            self.rim_edge(entry, exit);
        }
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

/// What [`cut_by`] returns.
pub(crate) struct Cut {
    pub mesh: TriMesh,
    pub bounds: Aabb,
    /// Positions of the cut's border on the cutting surface: the cut points
    /// and the vertices that lay on it, each once.
    pub border: Vec<[f64; 3]>,
}

/// Why a cut could not be capped (see [`ClipError`] for the meaning).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapError {
    /// This many cut points have more segments arriving than leaving or the
    /// reverse.
    Open(usize),
    StrayHole,
}

/// Cuts `mesh` by `cutter`, keeping the side it keeps, and for a closed mesh
/// caps the cut in the cutter's chart. Returns the mesh and its bounds.
pub(crate) fn cut_by<C: Cutter>(mesh: &TriMesh, cutter: &C, closed: bool) -> Result<Cut, CapError> {
    let n = mesh.positions.len();
    let mut b = Builder {
        src: mesh,
        cutter,
        closed,
        flags: Vec::with_capacity(n),
        remap: Vec::with_capacity(n),
        splits: HashMap::with_capacity_and_hasher(256, Default::default()),
        out: TriMesh {
            positions: Vec::with_capacity(n),
            normals: Vec::with_capacity(n),
            triangles: Vec::with_capacity(mesh.triangles.len()),
        },
        bounds: Aabb::EMPTY,
        rim: Vec::new(),
        rim_points: HashMap::default(),
        charts: HashMap::default(),
        border: Vec::new(),
        seams: Vec::new(),
    };
    // Classify the vertices and copy the kept ones, in order.
    let mut kept_on = 0usize;
    for (p, nrm) in mesh.positions.iter().zip(&mesh.normals) {
        let (keep, on) = cutter.classify(*p);
        b.flags.push(u8::from(keep) * KEEP + u8::from(on) * ON);
        if keep {
            let p = if on {
                kept_on += 1;
                cutter.snap(*p)
            } else {
                *p
            };
            let r = b.push(p, *nrm);
            b.remap.push(r);
        } else {
            b.remap.push(u32::MAX);
        }
    }
    for &t in &mesh.triangles {
        let f = t.map(|i| b.flags[i as usize]);
        let (any, all) = (f[0] | f[1] | f[2], f[0] & f[1] & f[2]);
        if all & KEEP != 0 && any & ON == 0 {
            let o = t.map(|i| b.remap[i as usize]);
            b.out.triangles.push(o);
        } else if any & KEEP != 0 {
            b.triangle(t, f);
        }
    }
    let bounds = b.bounds;
    let mut border: Vec<[f64; 3]> = b
        .border
        .iter()
        .map(|&r| b.out.positions[r as usize])
        .collect();
    border.sort_unstable_by(|p, q| cmp3(*p, *q));
    border.dedup();
    let (mut out, rim, seams, rim_points) = (b.out, b.rim, b.seams, b.rim_points);
    if kept_on > 0 {
        // Kept vertices on the surface are copied up front; drop those that no
        // kept triangle uses (where the body only touches it from outside).
        let unused = |i: usize| b.flags[i] & (KEEP | ON | USED) == KEEP | ON;
        if (0..n).any(unused) {
            let mut keep = vec![true; out.positions.len()];
            for i in (0..n).filter(|&i| unused(i)) {
                keep[b.remap[i] as usize] = false;
            }
            compact(&mut out, &keep);
        }
    }
    if closed && !rim.is_empty() {
        let cap = cap(&rim, &seams, C::CURVED)?;
        let mut ids = vec![u32::MAX; cap.points.len()];
        for t in &cap.triangles {
            let o = t.map(|i| {
                let r = &mut ids[i as usize];
                if *r == u32::MAX {
                    *r = out.positions.len() as u32;
                    let p = rim_points[&bits(cap.points[i as usize])];
                    out.positions.push(p);
                    out.normals.push(cutter.cap_normal(p));
                }
                *r
            });
            out.triangles.push(o);
        }
    }
    // Sized for the input and grown by the cut points and the cap: give
    // back what the part does not use, since parts are kept.
    out.positions.shrink_to_fit();
    out.normals.shrink_to_fit();
    out.triangles.shrink_to_fit();
    Ok(Cut {
        mesh: out,
        bounds,
        border,
    })
}

fn cmp3(p: [f64; 3], q: [f64; 3]) -> std::cmp::Ordering {
    p[0].total_cmp(&q[0])
        .then(p[1].total_cmp(&q[1]))
        .then(p[2].total_cmp(&q[2]))
}

/// The bits of chart coordinates, as a map key.
fn bits(uv: [f64; 2]) -> [u64; 2] {
    [uv[0].to_bits(), uv[1].to_bits()]
}

/// Removes the vertices not marked in `keep` (which no triangle uses).
fn compact(m: &mut TriMesh, keep: &[bool]) {
    let mut remap = vec![u32::MAX; keep.len()];
    let mut next = 0usize;
    for i in 0..keep.len() {
        if keep[i] {
            remap[i] = next as u32;
            m.positions[next] = m.positions[i];
            m.normals[next] = m.normals[i];
            next += 1;
        }
    }
    m.positions.truncate(next);
    m.normals.truncate(next);
    for t in &mut m.triangles {
        *t = t.map(|i| remap[i as usize]);
    }
}

// ---------------------------------------------------------------------------
// Caps: loops of directed segments in the plane -> triangles.

struct Cap {
    points: Vec<[f64; 2]>,
    triangles: Vec<[u32; 3]>,
}

/// Triangulates the region bounded by `rim` (directed edges with the region on
/// their left), returning triangles over the distinct rim points. No diagonal
/// runs along a seam (an edge of the body lying in the plane) unless it must.
///
/// The region is given the constrained Delaunay triangulation
/// ([`super::cdt`]) when that uses no forbidden edge: well-shaped triangles
/// even where the cut runs straight through many points (a plane through a
/// planar fault), and on a curved cutting face short triangles across it.
/// Otherwise it is ear-clipped, slivers flipped, and on a `curved` face
/// (`delaunay`) improved toward Delaunay by bounded flips.
fn cap(rim: &[[[f64; 2]; 2]], seams: &[[[f64; 2]; 2]], delaunay: bool) -> Result<Cap, CapError> {
    // Distinct points, in lexicographic order.
    let mut occ: Vec<(f64, f64, u32)> = Vec::with_capacity(rim.len() * 2);
    for (e, s) in rim.iter().enumerate() {
        occ.push((s[0][0], s[0][1], 2 * e as u32));
        occ.push((s[1][0], s[1][1], 2 * e as u32 + 1));
    }
    occ.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut ends = vec![0u32; occ.len()];
    for &(u, v, k) in &occ {
        if points.last() != Some(&[u, v]) {
            points.push([u, v]);
        }
        ends[k as usize] = points.len() as u32 - 1;
    }
    // Net directed edges: opposite copies of an edge cancel.
    let mut und: Vec<(u32, u32, i32)> = Vec::with_capacity(rim.len());
    for e in 0..rim.len() {
        let (p, q) = (ends[2 * e], ends[2 * e + 1]);
        match p.cmp(&q) {
            std::cmp::Ordering::Less => und.push((p, q, 1)),
            std::cmp::Ordering::Greater => und.push((q, p, -1)),
            std::cmp::Ordering::Equal => {}
        }
    }
    und.sort_unstable();
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(und.len());
    // Edges that cancelled are seams too.
    let mut forbidden: Vec<(u32, u32)> = Vec::new();
    let mut i = 0;
    while i < und.len() {
        let (lo, hi) = (und[i].0, und[i].1);
        let mut net = 0;
        while i < und.len() && und[i].0 == lo && und[i].1 == hi {
            net += und[i].2;
            i += 1;
        }
        if net == 0 {
            forbidden.push((lo, hi));
        }
        for _ in 0..net.unsigned_abs() {
            edges.push(if net > 0 { (lo, hi) } else { (hi, lo) });
        }
    }
    let mut triangles = Vec::new();
    if edges.is_empty() {
        return Ok(Cap { points, triangles });
    }
    edges.sort_unstable();
    let np = points.len();
    let mut degree = vec![0i64; np];
    for &(p, q) in &edges {
        degree[p as usize] += 1;
        degree[q as usize] -= 1;
    }
    let open = degree.iter().filter(|&&d| d != 0).count();
    if open > 0 {
        return Err(CapError::Open(open));
    }
    let find = |p: [f64; 2]| points.binary_search_by(|q| cmp_uv(*q, p)).ok();
    for s in seams {
        if let (Some(p), Some(q)) = (find(s[0]), find(s[1])) {
            if p != q {
                forbidden.push((p.min(q) as u32, p.max(q) as u32));
            }
        }
    }
    forbidden.sort_unstable();
    forbidden.dedup();
    if let Some(t) = delaunay_region(&points, &edges, &forbidden) {
        return Ok(Cap {
            points,
            triangles: t,
        });
    }
    let loops = trace_loops(&points, &edges);

    let mut outers: Vec<(Vec<u32>, f64)> = Vec::new();
    let mut holes: Vec<Vec<u32>> = Vec::new();
    for l in loops {
        let area = twice_area(&points, &l);
        if area > 0.0 {
            outers.push((l, area));
        } else if area < 0.0 {
            holes.push(l);
        }
    }
    let mut owned: Vec<Vec<usize>> = vec![Vec::new(); outers.len()];
    for (h, hole) in holes.iter().enumerate() {
        let owner = outers
            .iter()
            .enumerate()
            .filter(|(_, (o, _))| contains(&points, o, hole))
            .min_by(|x, y| x.1 .1.total_cmp(&y.1 .1))
            .map(|(k, _)| k)
            .ok_or(CapError::StrayHole)?;
        owned[owner].push(h);
    }
    for (k, (outer, _)) in outers.iter().enumerate() {
        let hs: Vec<&[u32]> = owned[k].iter().map(|&h| holes[h].as_slice()).collect();
        let mut poly = Polygon::new(&points, &forbidden, outer, &hs);
        let first = triangles.len();
        poly.triangulate(&mut triangles);
        flip_slivers(&points, &forbidden, &mut triangles[first..]);
        if delaunay {
            delaunay_flips(&points, &forbidden, &mut triangles[first..]);
        }
    }
    Ok(Cap { points, triangles })
}

/// The constrained Delaunay triangulation of the region left of `edges`
/// over the points they use, if it exists and uses no forbidden edge.
fn delaunay_region(
    points: &[[f64; 2]],
    edges: &[(u32, u32)],
    forbidden: &[(u32, u32)],
) -> Option<Vec<[u32; 3]>> {
    let mut index = vec![u32::MAX; points.len()];
    let mut used: Vec<u32> = Vec::new();
    for &(a, b) in edges {
        for v in [a, b] {
            if index[v as usize] == u32::MAX {
                index[v as usize] = used.len() as u32;
                used.push(v);
            }
        }
    }
    let sub: Vec<[f64; 2]> = used.iter().map(|&v| points[v as usize]).collect();
    let sub_edges: Vec<(u32, u32)> = edges
        .iter()
        .map(|&(a, b)| (index[a as usize], index[b as usize]))
        .collect();
    let tris = super::cdt::region(&sub, &sub_edges)?;
    let tris: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|v| used[v as usize])).collect();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let blocked = tris
        .iter()
        .any(|t| (0..3).any(|k| forbidden.binary_search(&key(t[k], t[(k + 1) % 3])).is_ok()));
    (!blocked).then_some(tris)
}

/// In [`edge_triangles`]: more than two triangles on an edge (never flipped
/// across).
const MANY: u32 = u32::MAX - 1;

/// The triangles on each edge (lower id first): `[t, u32::MAX]` for a border
/// edge, `[t, MANY]` for one with more than two.
fn edge_triangles(tris: &[[u32; 3]]) -> HashMap<(u32, u32), [u32; 2]> {
    let mut edges: HashMap<(u32, u32), [u32; 2]> =
        HashMap::with_capacity_and_hasher(tris.len() * 2, Default::default());
    for (k, t) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let slot = edges.entry((a.min(b), a.max(b))).or_insert([u32::MAX; 2]);
            if slot[0] == u32::MAX {
                slot[0] = k as u32;
            } else if slot[1] == u32::MAX {
                slot[1] = k as u32;
            } else {
                slot[1] = MANY;
            }
        }
    }
    edges
}

/// Lawson's flips toward the constrained Delaunay triangulation of the cap's
/// polygon (boundary and forbidden edges kept), with exact incircle tests:
/// on a curved cutting face where [`super::cdt`] could not triangulate the
/// outline, this shortens the ear-clipped triangles across the curvature.
fn delaunay_flips(points: &[[f64; 2]], forbidden: &[(u32, u32)], tris: &mut [[u32; 3]]) {
    let pt = |v: u32| points[v as usize];
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut edges = edge_triangles(tris);
    let mut stack: Vec<(u32, u32)> = edges.keys().copied().collect();
    stack.sort_unstable();
    // Lawson's flips can take O(n^2) steps from an ear-clipped start; this is
    // the fallback when the exact triangulation fails (a cap outline that
    // rounding made touch itself), so it improves and then stops.
    let mut budget = 8 * tris.len() + 64;
    while let Some(e) = stack.pop() {
        if budget == 0 {
            break;
        }
        let Some(&[a, b]) = edges.get(&e) else {
            continue;
        };
        if b == u32::MAX || b == MANY || forbidden.binary_search(&e).is_ok() {
            continue;
        }
        // t1 = (p, q, r) with the edge as p -> q, t2 = (q, p, s).
        let t1 = tris[a as usize];
        let i = (0..3)
            .find(|&i| key(t1[i], t1[(i + 1) % 3]) == e)
            .unwrap_or(0);
        let (p, q, r) = (t1[i], t1[(i + 1) % 3], t1[(i + 2) % 3]);
        let Some(s) = tris[b as usize].iter().copied().find(|&v| v != p && v != q) else {
            continue;
        };
        if s == r || forbidden.binary_search(&key(r, s)).is_ok() || edges.contains_key(&key(r, s)) {
            continue;
        }
        let inside = robust::incircle(c(pt(p)), c(pt(q)), c(pt(r)), c(pt(s))) > 0.0;
        if !inside || orient2d(pt(p), pt(s), pt(r)) <= 0.0 || orient2d(pt(s), pt(q), pt(r)) <= 0.0 {
            continue;
        }
        budget -= 1;
        tris[a as usize] = [p, s, r];
        tris[b as usize] = [s, q, r];
        edges.remove(&e);
        edges.insert(key(r, s), [a, b]);
        for (x, y, from, to) in [(q, r, a, b), (p, s, b, a)] {
            if let Some(slot) = edges.get_mut(&key(x, y)) {
                for t in slot.iter_mut() {
                    if *t == from {
                        *t = to;
                    }
                }
            }
        }
        stack.extend([key(p, s), key(s, q), key(q, r), key(r, p)]);
    }
}

fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Shape of a triangle in 0..=1 (1 for equilateral): 4√3 area over the sum of
/// its squared sides.
fn shape(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let sum = dist2(a, b) + dist2(b, c) + dist2(c, a);
    if sum > 0.0 {
        2.0 * 3f64.sqrt() * orient2d(a, b, c) / sum
    } else {
        0.0
    }
}

/// Ear clipping can leave slivers where the cap's boundary runs nearly
/// straight through several cut points. Each sliver's longest edge, when it is
/// a diagonal shared with another cap triangle, is flipped if both new
/// triangles are properly oriented, better shaped than the worse of the two
/// old ones, and the new diagonal is not forbidden. The boundary never moves,
/// so the cap still closes the body exactly.
fn flip_slivers(points: &[[f64; 2]], forbidden: &[(u32, u32)], tris: &mut [[u32; 3]]) {
    const SLIVER: f64 = 1e-3;
    let pt = |v: u32| points[v as usize];
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let sliver = |t: &[u32; 3]| {
        let s = shape(pt(t[0]), pt(t[1]), pt(t[2]));
        (s.is_nan() || s < SLIVER).then_some(s)
    };
    let mut slivers: Vec<(usize, f64)> = tris
        .iter()
        .enumerate()
        .filter_map(|(k, t)| sliver(t).map(|s| (k, s)))
        .collect();
    if slivers.is_empty() {
        return;
    }
    // The triangles on each edge, kept up to date across flips.
    let mut edges = edge_triangles(tris);
    let mut touched = vec![false; tris.len()];
    for pass in 0..8 {
        // A pass visits the slivers in order; a triangle not yet touched in
        // the pass is as it was when the pass began, and so is its shape.
        if pass > 0 {
            slivers.clear();
            slivers.extend(
                tris.iter()
                    .enumerate()
                    .filter_map(|(k, t)| sliver(t).map(|s| (k, s))),
            );
            touched.iter_mut().for_each(|t| *t = false);
        }
        let mut flipped = false;
        for &(k, old_k) in &slivers {
            if touched[k] {
                continue;
            }
            let t = tris[k];
            // The longest edge p -> q of t = (p, q, r).
            let e = (0..3)
                .max_by(|&i, &j| {
                    dist2(pt(t[i]), pt(t[(i + 1) % 3]))
                        .total_cmp(&dist2(pt(t[j]), pt(t[(j + 1) % 3])))
                })
                .unwrap_or(0);
            let (p, q, r) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
            let m = match edges.get(&key(p, q)) {
                Some(&[a, b]) if b != MANY && b != u32::MAX && a == k as u32 => b as usize,
                Some(&[a, b]) if b != MANY && b == k as u32 => a as usize,
                _ => continue,
            };
            if touched[m] {
                continue;
            }
            let u = tris[m];
            let Some(s) = u.iter().copied().find(|&v| v != p && v != q) else {
                continue;
            };
            if s == r || forbidden.binary_search(&key(r, s)).is_ok() {
                continue;
            }
            let (a, b) = ([p, s, r], [s, q, r]);
            let new_shape =
                shape(pt(a[0]), pt(a[1]), pt(a[2])).min(shape(pt(b[0]), pt(b[1]), pt(b[2])));
            let old = old_k.min(shape(pt(u[0]), pt(u[1]), pt(u[2])));
            if new_shape > old
                && orient2d(pt(a[0]), pt(a[1]), pt(a[2])) > 0.0
                && orient2d(pt(b[0]), pt(b[1]), pt(b[2])) > 0.0
            {
                tris[k] = a;
                tris[m] = b;
                touched[k] = true;
                touched[m] = true;
                flipped = true;
                // (p, q) becomes (r, s); (q, r) moves from k to m, (p, s)
                // from m to k.
                edges.remove(&key(p, q));
                let (k, m) = (k as u32, m as u32);
                let slot = edges.entry(key(r, s)).or_insert([u32::MAX; 2]);
                *slot = if slot[0] == u32::MAX {
                    [k, m]
                } else {
                    [slot[0], MANY]
                };
                for (x, y, from, to) in [(q, r, k, m), (p, s, m, k)] {
                    if let Some(slot) = edges.get_mut(&key(x, y)) {
                        for t in slot.iter_mut() {
                            if *t == from {
                                *t = to;
                            }
                        }
                    }
                }
            }
        }
        if !flipped {
            break;
        }
    }
}

/// Splits the directed edges (sorted by origin, every point with as many in as
/// out) into closed loops. At a point with several outgoing edges, the loop
/// takes the first one clockwise from the edge it came by, so that loops that
/// touch at a point are separated wherever the region (on the left) is.
fn trace_loops(points: &[[f64; 2]], edges: &[(u32, u32)]) -> Vec<Vec<u32>> {
    let np = points.len();
    let mut start = vec![0usize; np + 1];
    for &(p, _) in edges {
        start[p as usize + 1] += 1;
    }
    for k in 0..np {
        start[k + 1] += start[k];
    }
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    for e0 in 0..edges.len() {
        if used[e0] {
            continue;
        }
        let mut l = Vec::new();
        let mut e = e0;
        loop {
            used[e] = true;
            l.push(edges[e].0);
            let (p, v) = edges[e];
            let range = start[v as usize]..start[v as usize + 1];
            let mut next = if range.len() == 1 {
                range.start
            } else {
                first_clockwise(points, p, v, edges, range.clone())
            };
            if next == e0 {
                break;
            }
            if used[next] {
                // Only for inconsistent input: any edge still free.
                match range.clone().find(|&x| !used[x]) {
                    Some(x) => next = x,
                    None => break,
                }
            }
            e = next;
        }
        loops.push(l);
    }
    loops
}

/// Of the edges in `range` (all leaving `v`), the one reached first turning
/// clockwise from the direction back to `p`.
fn first_clockwise(
    points: &[[f64; 2]],
    p: u32,
    v: u32,
    edges: &[(u32, u32)],
    range: std::ops::Range<usize>,
) -> usize {
    let (pp, pv) = (points[p as usize], points[v as usize]);
    // 0: clockwise of the back direction, up to and including opposite to it;
    // 1: counter-clockwise of it; 2: along it (a full turn).
    let half = |w: [f64; 2]| {
        let o = orient2d(pv, pp, w);
        if o < 0.0 {
            0
        } else if o > 0.0 {
            1
        } else if same_direction(pv, pp, w) {
            2
        } else {
            0
        }
    };
    let mut best = range.start;
    let mut best_w = points[edges[best].1 as usize];
    let mut best_h = half(best_w);
    for x in range.skip(1) {
        let w = points[edges[x].1 as usize];
        let h = half(w);
        // `w` comes first when it is in an earlier half, or in the same half
        // and counter-clockwise of the best so far (a smaller clockwise turn).
        let earlier = h < best_h || (h == best_h && h < 2 && orient2d(pv, best_w, w) > 0.0);
        if earlier {
            best = x;
            best_w = w;
            best_h = h;
        }
    }
    best
}

/// For `a`, `b` collinear with `o`: whether `o -> a` and `o -> b` point the same way.
fn same_direction(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    (0..2).all(|k| (a[k] > o[k]) == (b[k] > o[k]) && (a[k] < o[k]) == (b[k] < o[k]))
}

/// Twice the signed area of a loop. Where rounding could flip its sign (a
/// sliver loop), the sign is taken exactly from the turn at the loop's
/// lowest-leftmost point instead, and only the sign is meaningful.
fn twice_area(points: &[[f64; 2]], l: &[u32]) -> f64 {
    let o = points[l[0] as usize];
    let (mut s, mut size) = (0.0, 0.0);
    for k in 1..l.len().saturating_sub(1) {
        let (p, q) = (points[l[k] as usize], points[l[k + 1] as usize]);
        let (x, y) = ((p[0] - o[0]) * (q[1] - o[1]), (p[1] - o[1]) * (q[0] - o[0]));
        s += x - y;
        size += x.abs() + y.abs();
    }
    if s.abs() > 1e-9 * size {
        return s;
    }
    let n = l.len();
    let m = (0..n)
        .min_by(|&x, &y| cmp_uv(points[l[x] as usize], points[l[y] as usize]))
        .unwrap_or(0);
    let at = |k: usize| points[l[k % n] as usize];
    orient2d(at(m + n - 1), at(m), at(m + 1))
}

/// Whether the loop `hole` lies inside the loop `outer` (judged at its first
/// point not on `outer`).
fn contains(points: &[[f64; 2]], outer: &[u32], hole: &[u32]) -> bool {
    for &h in hole {
        if let Some(w) = winding(points, outer, points[h as usize]) {
            return w != 0;
        }
    }
    false
}

/// The winding number of `l` around `p`, or None when `p` is on `l`.
fn winding(points: &[[f64; 2]], l: &[u32], p: [f64; 2]) -> Option<i32> {
    let mut w = 0;
    for k in 0..l.len() {
        let a = points[l[k] as usize];
        let b = points[l[(k + 1) % l.len()] as usize];
        let o = orient2d(a, b, p);
        if o == 0.0 && within(a, b, p) {
            return None;
        }
        if a[1] <= p[1] {
            if b[1] > p[1] && o > 0.0 {
                w += 1;
            }
        } else if b[1] <= p[1] && o < 0.0 {
            w -= 1;
        }
    }
    Some(w)
}

/// For `p` collinear with `a`, `b`: whether it lies on the closed segment.
fn within(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    (0..2).all(|k| a[k].min(b[k]) <= p[k] && p[k] <= a[k].max(b[k]))
}

/// Corners turning less than this (as the sine of the angle) are clipped only
/// when no other ear is left.
const STRAIGHT: f64 = 1e-9;

/// A polygon (with its holes bridged in) as a circular doubly linked list of
/// nodes, and a bucket grid over the nodes for the ear tests.
struct Polygon<'a> {
    points: &'a [[f64; 2]],
    /// Point pairs (lower id first) no diagonal may join.
    forbidden: &'a [(u32, u32)],
    id: Vec<u32>,
    prev: Vec<u32>,
    next: Vec<u32>,
    alive: Vec<bool>,
    start: u32,
    len: usize,
    grid: Grid,
}

struct Grid {
    min: [f64; 2],
    scale: [f64; 2],
    dims: [usize; 2],
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn cell(&self, p: [f64; 2], k: usize) -> usize {
        (((p[k] - self.min[k]) * self.scale[k]) as usize).min(self.dims[k] - 1)
    }
}

impl<'a> Polygon<'a> {
    fn new(
        points: &'a [[f64; 2]],
        forbidden: &'a [(u32, u32)],
        outer: &[u32],
        holes: &[&[u32]],
    ) -> Polygon<'a> {
        let total = outer.len() + holes.iter().map(|h| h.len()).sum::<usize>();
        let mut poly = Polygon {
            points,
            forbidden,
            id: Vec::with_capacity(total + 2 * holes.len()),
            prev: Vec::with_capacity(total + 2 * holes.len()),
            next: Vec::with_capacity(total + 2 * holes.len()),
            alive: Vec::with_capacity(total + 2 * holes.len()),
            start: 0,
            len: outer.len(),
            grid: Grid {
                min: [0.0; 2],
                scale: [0.0; 2],
                dims: [1, 1],
                cell_start: Vec::new(),
                items: Vec::new(),
            },
        };
        poly.ring(outer);
        let mut hole_starts: Vec<(u32, usize)> = Vec::with_capacity(holes.len());
        for h in holes {
            let first = poly.ring(h);
            // The hole's leftmost (then lowest) node.
            let left = (first..first + h.len() as u32)
                .min_by(|&x, &y| cmp_uv(poly.pt(x), poly.pt(y)))
                .expect("a hole has nodes");
            hole_starts.push((left, h.len()));
        }
        hole_starts.sort_by(|x, y| cmp_uv(poly.pt(x.0), poly.pt(y.0)).then(x.0.cmp(&y.0)));
        for (h, n) in hole_starts {
            poly.bridge(h);
            poly.len += n + 2;
        }
        poly.build_grid();
        poly
    }

    fn pt(&self, n: u32) -> [f64; 2] {
        self.points[self.id[n as usize] as usize]
    }

    /// Appends a ring of nodes; returns its first node.
    fn ring(&mut self, ids: &[u32]) -> u32 {
        let first = self.id.len() as u32;
        let n = ids.len() as u32;
        for (k, &i) in ids.iter().enumerate() {
            let k = k as u32;
            self.id.push(i);
            self.prev.push(first + (k + n - 1) % n);
            self.next.push(first + (k + 1) % n);
            self.alive.push(true);
        }
        first
    }

    /// Links the hole ring through node `h` into the outer ring, through the
    /// nearest outer node that sees `h`.
    fn bridge(&mut self, h: u32) {
        let ph = self.pt(h);
        let mut cands: Vec<(f64, u32)> = Vec::new();
        let mut m = self.start;
        loop {
            let pm = self.pt(m);
            if pm != ph {
                let d = (pm[0] - ph[0]).powi(2) + (pm[1] - ph[1]).powi(2);
                cands.push((d, m));
            }
            m = self.next[m as usize];
            if m == self.start {
                break;
            }
        }
        cands.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let chosen = cands
            .iter()
            .map(|&(_, m)| m)
            .find(|&m| {
                let pm = self.pt(m);
                self.in_wedge(m, ph) && self.in_wedge(h, pm) && !self.blocked(pm, ph)
            })
            // Only for invalid input (nothing sees the hole): the nearest node.
            .or_else(|| cands.first().map(|&(_, m)| m));
        let Some(m) = chosen else { return };
        // m -> h ... (hole) ... h2 -> m2 -> (old m.next)
        let m2 = self.clone_node(m);
        let h2 = self.clone_node(h);
        let (mn, hp) = (self.next[m as usize], self.prev[h as usize]);
        self.next[m as usize] = h;
        self.prev[h as usize] = m;
        self.next[m2 as usize] = mn;
        self.prev[mn as usize] = m2;
        self.next[h2 as usize] = m2;
        self.prev[m2 as usize] = h2;
        self.next[hp as usize] = h2;
        self.prev[h2 as usize] = hp;
    }

    fn clone_node(&mut self, n: u32) -> u32 {
        let r = self.id.len() as u32;
        self.id.push(self.id[n as usize]);
        self.prev.push(u32::MAX);
        self.next.push(u32::MAX);
        self.alive.push(true);
        r
    }

    /// Whether the direction from node `n` to `q` points strictly into the
    /// polygon's interior (which is on the left of its edges) at `n`.
    fn in_wedge(&self, n: u32, q: [f64; 2]) -> bool {
        let (p, x, nx) = (
            self.pt(self.prev[n as usize]),
            self.pt(n),
            self.pt(self.next[n as usize]),
        );
        let (l1, l2) = (orient2d(p, x, q) > 0.0, orient2d(x, nx, q) > 0.0);
        if orient2d(p, x, nx) > 0.0 {
            l1 && l2
        } else {
            l1 || l2
        }
    }

    /// Whether the segment `a`-`b` meets any edge other than at its own ends.
    fn blocked(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (lo, hi) = (
            [a[0].min(b[0]), a[1].min(b[1])],
            [a[0].max(b[0]), a[1].max(b[1])],
        );
        (0..self.id.len() as u32).any(|n| {
            if !self.alive[n as usize] || self.next[n as usize] == u32::MAX {
                return false;
            }
            let (p, q) = (self.pt(n), self.pt(self.next[n as usize]));
            if p[0].max(q[0]) < lo[0]
                || p[0].min(q[0]) > hi[0]
                || p[1].max(q[1]) < lo[1]
                || p[1].min(q[1]) > hi[1]
            {
                return false;
            }
            let (o1, o2) = (orient2d(a, b, p), orient2d(a, b, q));
            let (o3, o4) = (orient2d(p, q, a), orient2d(p, q, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return true;
            }
            let inside = |s: [f64; 2], t: [f64; 2], o: f64, x: [f64; 2]| {
                o == 0.0 && x != s && x != t && within(s, t, x)
            };
            inside(a, b, o1, p) || inside(a, b, o2, q) || inside(p, q, o3, a) || inside(p, q, o4, b)
        })
    }

    fn build_grid(&mut self) {
        let nodes: Vec<u32> = (0..self.id.len() as u32)
            .filter(|&n| self.alive[n as usize])
            .collect();
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for &n in &nodes {
            let p = self.pt(n);
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let cells = (2 * nodes.len()).max(1) as f64;
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let (wide, tall) = (w > 0.0, h > 0.0);
        let nx = if nodes.len() < 24 || !wide {
            1.0
        } else if !tall {
            cells
        } else {
            (cells * w / h).sqrt().ceil().clamp(1.0, cells)
        };
        let ny = if nodes.len() < 24 || !tall {
            1.0
        } else {
            (cells / nx).ceil().clamp(1.0, cells)
        };
        let dims = [nx as usize, ny as usize];
        let scale = [
            if w > 0.0 { nx / w } else { 0.0 },
            if h > 0.0 { ny / h } else { 0.0 },
        ];
        let mut grid = Grid {
            min: lo,
            scale,
            dims,
            cell_start: vec![0; dims[0] * dims[1] + 1],
            items: vec![0; nodes.len()],
        };
        let cell_of = |g: &Grid, p: [f64; 2]| g.cell(p, 1) * g.dims[0] + g.cell(p, 0);
        for &n in &nodes {
            let c = cell_of(&grid, self.pt(n));
            grid.cell_start[c + 1] += 1;
        }
        for c in 0..dims[0] * dims[1] {
            grid.cell_start[c + 1] += grid.cell_start[c];
        }
        let mut fill = grid.cell_start.clone();
        for &n in &nodes {
            let c = cell_of(&grid, self.pt(n));
            grid.items[fill[c] as usize] = n;
            fill[c] += 1;
        }
        self.grid = grid;
    }

    fn remove(&mut self, n: u32) {
        let (p, q) = (self.prev[n as usize], self.next[n as usize]);
        self.next[p as usize] = q;
        self.prev[q as usize] = p;
        self.alive[n as usize] = false;
        if self.start == n {
            self.start = q;
        }
        self.len -= 1;
    }

    fn emit(&self, a: u32, b: u32, c: u32, out: &mut Vec<[u32; 3]>) {
        let t = [
            self.id[a as usize],
            self.id[b as usize],
            self.id[c as usize],
        ];
        if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
            out.push(t);
        }
    }

    /// Ear clipping.
    fn triangulate(&mut self, out: &mut Vec<[u32; 3]>) {
        if self.len < 3 {
            return;
        }
        let mut ear = self.start;
        let mut stop = ear;
        while self.len > 3 {
            let (a, c) = (self.prev[ear as usize], self.next[ear as usize]);
            if self.is_ear(a, ear, c, true) {
                self.emit(a, ear, c, out);
                self.remove(ear);
                ear = self.next[c as usize];
                stop = ear;
                continue;
            }
            ear = c;
            if ear == stop {
                // No well-shaped ear in a whole turn: take the best-shaped
                // valid one, or (only for invalid input) the first convex
                // corner, which still keeps the cap's boundary (and so the
                // body's closedness and volume) right.
                let n = self.best_ear(stop);
                let (p, q) = (self.prev[n as usize], self.next[n as usize]);
                self.emit(p, n, q, out);
                self.remove(n);
                ear = q;
                stop = ear;
            }
        }
        let (a, c) = (self.prev[ear as usize], self.next[ear as usize]);
        self.emit(a, ear, c, out);
    }

    /// The valid ear with the largest smallest angle, else the first convex
    /// corner, else `start`.
    fn best_ear(&self, start: u32) -> u32 {
        let (mut best, mut best_q) = (None, f64::NEG_INFINITY);
        let mut convex = None;
        let mut n = start;
        loop {
            let (p, q) = (self.prev[n as usize], self.next[n as usize]);
            let (pp, pn, pq) = (self.pt(p), self.pt(n), self.pt(q));
            let turn = orient2d(pp, pn, pq);
            if turn > 0.0 {
                convex.get_or_insert(n);
                if self.is_ear(p, n, q, false) {
                    let mut l = [dist2(pp, pn), dist2(pn, pq), dist2(pq, pp)];
                    l.sort_by(f64::total_cmp);
                    let quality = turn / (l[1] * l[2]).sqrt();
                    if quality > best_q {
                        (best, best_q) = (Some(n), quality);
                    }
                }
            }
            n = q;
            if n == start {
                break;
            }
        }
        best.or(convex).unwrap_or(start)
    }

    /// Whether the corner at node `b` is an ear: strictly convex, with no other
    /// node in the closed triangle, and no edge from a node at one of its
    /// corners pointing into it (or along the new diagonal). When `careful`,
    /// also not within [`STRAIGHT`] of a straight angle, nor with a node that
    /// close to the new diagonal (which would leave a sliver to clip later).
    fn is_ear(&self, a: u32, b: u32, c: u32, careful: bool) -> bool {
        let (pa, pb, pc) = (self.pt(a), self.pt(b), self.pt(c));
        let turn = orient2d(pa, pb, pc);
        if turn <= 0.0 {
            return false;
        }
        if !self.forbidden.is_empty() {
            let (x, y) = (self.id[a as usize], self.id[c as usize]);
            if self.forbidden.binary_search(&(x.min(y), x.max(y))).is_ok() {
                return false;
            }
        }
        let mut lo = [pa[0].min(pb[0]).min(pc[0]), pa[1].min(pb[1]).min(pc[1])];
        let mut hi = [pa[0].max(pb[0]).max(pc[0]), pa[1].max(pb[1]).max(pc[1])];
        let diagonal = dist2(pc, pa);
        if careful {
            if turn * turn <= STRAIGHT * STRAIGHT * dist2(pa, pb) * dist2(pb, pc) {
                return false;
            }
            let margin = STRAIGHT * (hi[0] - lo[0]).max(hi[1] - lo[1]);
            lo = [lo[0] - margin, lo[1] - margin];
            hi = [hi[0] + margin, hi[1] + margin];
        }
        let g = &self.grid;
        let (x0, x1) = (g.cell(lo, 0), g.cell(hi, 0));
        let (y0, y1) = (g.cell(lo, 1), g.cell(hi, 1));
        for cy in y0..=y1 {
            let row = cy * g.dims[0];
            let items =
                &g.items[g.cell_start[row + x0] as usize..g.cell_start[row + x1 + 1] as usize];
            for &n in items {
                if n == a || n == b || n == c || !self.alive[n as usize] {
                    continue;
                }
                let p = self.pt(n);
                if p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] {
                    continue;
                }
                let blocks = if p == pa {
                    self.points_into(n, pa, pb, pc, Some(pc))
                } else if p == pb {
                    self.points_into(n, pb, pc, pa, None)
                } else if p == pc {
                    self.points_into(n, pc, pa, pb, Some(pa))
                } else {
                    let o = orient2d(pc, pa, p);
                    (o >= 0.0 && orient2d(pa, pb, p) >= 0.0 && orient2d(pb, pc, p) >= 0.0)
                        || (careful && o * o <= STRAIGHT * STRAIGHT * diagonal * diagonal && {
                            let t =
                                (p[0] - pc[0]) * (pa[0] - pc[0]) + (p[1] - pc[1]) * (pa[1] - pc[1]);
                            t >= 0.0 && t <= diagonal
                        })
                };
                if blocks {
                    return false;
                }
            }
        }
        true
    }

    /// For node `n` at the corner `x` of an ear whose angle there runs
    /// counter-clockwise from `x -> y1` to `x -> y2`: whether one of its edges
    /// points strictly into that angle, or along `x -> diagonal`.
    fn points_into(
        &self,
        n: u32,
        x: [f64; 2],
        y1: [f64; 2],
        y2: [f64; 2],
        diagonal: Option<[f64; 2]>,
    ) -> bool {
        [self.prev[n as usize], self.next[n as usize]]
            .into_iter()
            .any(|m| {
                let q = self.pt(m);
                if q == x {
                    return false;
                }
                if orient2d(x, y1, q) > 0.0 && orient2d(x, y2, q) < 0.0 {
                    return true;
                }
                diagonal.is_some_and(|d| orient2d(x, d, q) == 0.0 && same_direction(x, d, q))
            })
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

fn cmp_uv(a: [f64; 2], b: [f64; 2]) -> std::cmp::Ordering {
    a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]))
}
