//! Plane sections of triangle meshes: what a profile drawing shows.
//!
//! A mesh is cut by a horizontal plane `z = c` or by the vertical plane through
//! a 2-D line, and the plane ∩ triangle segments are chained into closed
//! polygons (a closed body) or polylines (an open surface).
//!
//! **The 2-D frame.** A plan section ([`SectionPlane::Elevation`]) is drawn in
//! (x, y), seen from above. A vertical section ([`SectionPlane::Vertical`]) is
//! drawn in (distance along the line from `from`, z), seen from the right-hand
//! side of the line (walking from `from` to `to`), so that `from` is on the left;
//! it is clipped to the segment between the two ends.
//!
//! **Robustness.** Vertices are welded by exact position first (a body's rim
//! vertices are duplicated with bit-identical positions), so a closed body is
//! a closed 2-manifold to the chaining. Which side of the plane a vertex is on
//! is decided exactly (a comparison for the horizontal plane, an exact
//! orientation predicate for the vertical one), and the plane is offset
//! symbolically by an infinitesimal towards negative distance ("simulation of
//! simplicity"): a vertex exactly on the plane counts as above it (plan) or to
//! the right of the line (vertical). No vertex is then ever on the plane, every
//! cut triangle has exactly two cut edges, and the segments chain into closed
//! rings even when the plane passes through vertices, along edges or through
//! whole faces. The result is the limit of the sections by planes just below
//! `z = c` (or just to the left of the line): a plane through a body's top
//! face gives the face, through its bottom face nothing. Each crossing point is
//! computed once per edge, from the edge's endpoints in a canonical
//! (lexicographic) order, so it is bit-identical for the triangles sharing the
//! edge. Zero-length steps and back-and-forth spikes that the limit leaves where
//! the plane runs along mesh edges are removed, and rings that collapse to
//! nothing are dropped.
//!
//! **Rings.** Closed rings are nested geometrically, whatever the mesh's
//! orientation: a ring inside an even number of others is an outer ring and is
//! reported counter-clockwise in the 2-D frame, one inside an odd number is a
//! hole of the smallest ring around it and is reported clockwise. An island in
//! a hole is a polygon of its own. Rings do not repeat their first point.

mod rings;
mod trim;

use rings::{nest, tidy_ring};
use trim::{clip_polygons, clip_polyline};

use crate::geometry::FastMap as HashMap;
use std::cmp::Ordering;

use crate::geometry::mesh::TriMesh;
use crate::geometry::predicates::orient2d;
use crate::geometry::vec3::lex_cmp;

/// The plane a profile cuts, as plain numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SectionPlane {
    /// The horizontal plane `z = elevation`; 2-D frame (x, y).
    Elevation(f64),
    /// The vertical plane through the line `from` -> `to` (x, y); 2-D frame
    /// (distance from `from` along the line, z), clipped to `0..=length`.
    Vertical { from: [f64; 2], to: [f64; 2] },
}

impl SectionPlane {
    /// The length of a vertical section's line; `None` for a plan section.
    pub fn length(&self) -> Option<f64> {
        match *self {
            SectionPlane::Elevation(_) => None,
            SectionPlane::Vertical { from, to } => Some((to[0] - from[0]).hypot(to[1] - from[1])),
        }
    }

    /// A model point in the section's 2-D frame (for a vertical section, its
    /// orthogonal projection onto the plane).
    pub fn to_frame(&self, p: [f64; 3]) -> [f64; 2] {
        match *self {
            SectionPlane::Elevation(_) => [p[0], p[1]],
            SectionPlane::Vertical { from, to } => {
                let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
                let len = dx.hypot(dy);
                let u = if len > 0.0 {
                    ((p[0] - from[0]) * dx + (p[1] - from[1]) * dy) / len
                } else {
                    0.0
                };
                [u, p[2]]
            }
        }
    }
}

/// A profile to draw: its name and its plane. The build stage converts the
/// model's profiles to these, so that geometry and back ends know no syntax.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileSpec {
    pub name: String,
    pub kind: SectionPlane,
    /// Vertical scale over horizontal scale of the drawing (1: true scale);
    /// above 1 only on vertical sections.
    pub exaggeration: f64,
}

impl ProfileSpec {
    /// A profile drawn at true scale.
    pub fn new(name: impl Into<String>, kind: SectionPlane) -> ProfileSpec {
        ProfileSpec {
            name: name.into(),
            kind,
            exaggeration: 1.0,
        }
    }
}

/// What a mesh is: a closed body, cut into polygons, or an open surface, cut
/// into polylines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Body,
    Surface,
}

/// A polygon of a section: a counter-clockwise outer ring and its clockwise
/// holes, each without a repeated closing point.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    pub outer: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

impl Polygon {
    /// The area: the outer ring's less its holes'.
    pub fn area(&self) -> f64 {
        ring_area(&self.outer) + self.holes.iter().map(|h| ring_area(h)).sum::<f64>()
    }
}

/// A trace of an open surface. A `closed` one does not repeat its first point.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<[f64; 2]>,
    pub closed: bool,
}

impl Polyline {
    /// Length along the points (and back to the first when closed).
    pub fn length(&self) -> f64 {
        let mut l: f64 = self.points.windows(2).map(|w| dist(w[0], w[1])).sum();
        if self.closed && self.points.len() > 2 {
            l += dist(self.points[self.points.len() - 1], self.points[0]);
        }
        l
    }
}

/// The section of one mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// The cut of a closed body.
    pub polygons: Vec<Polygon>,
    /// The traces of an open surface, and any chain of a body that does not
    /// close (a mesh with a gap), so that nothing cut is lost.
    pub polylines: Vec<Polyline>,
}

impl Section {
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty() && self.polylines.is_empty()
    }

    /// The polygons' total area.
    pub fn area(&self) -> f64 {
        self.polygons.iter().map(Polygon::area).sum()
    }
}

/// Signed area of a ring (shoelace), positive when counter-clockwise.
pub fn ring_area(ring: &[[f64; 2]]) -> f64 {
    let Some(&o) = ring.first() else {
        return 0.0;
    };
    let mut twice = 0.0;
    for i in 1..ring.len().saturating_sub(1) {
        let (a, b) = (ring[i], ring[i + 1]);
        twice += (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    }
    twice / 2.0
}

/// Cuts `mesh` with `plane`. Triangles with an index out of range, a repeated
/// (welded) vertex or a non-finite vertex are ignored.
pub fn section_mesh(mesh: &TriMesh, plane: &SectionPlane, shape: Shape) -> Section {
    let Some(eval) = Eval::new(plane) else {
        return Section::default();
    };
    // A part wholly on one side of the plane (most parts, for a plan through
    // a large network) has no cut triangle: skip the weld and the triangles.
    let mut sides = mesh
        .positions
        .iter()
        .filter(|p| p.iter().all(|c| c.is_finite()))
        .map(|&p| eval.positive(p));
    if let Some(first) = sides.next() {
        if sides.all(|s| s == first) {
            return Section::default();
        }
    }
    let (weld, ids) = weld(&mesh.positions);
    let side: Vec<bool> = weld.iter().map(|p| eval.positive(*p)).collect();

    // One segment per cut triangle, from the edge where the boundary goes from
    // + to - (in the triangle's counter-clockwise order) to the edge where it
    // goes from - to +: with the distance growing towards the viewer, the ring
    // of a body with outward triangles comes out counter-clockwise.
    let mut segments: Vec<(Edge, Edge)> = Vec::new();
    for t in &mesh.triangles {
        let (Some(&a), Some(&b), Some(&c)) = (
            ids.get(t[0] as usize),
            ids.get(t[1] as usize),
            ids.get(t[2] as usize),
        ) else {
            continue;
        };
        let v = [a, b, c];
        if v[0] == v[1] || v[1] == v[2] || v[2] == v[0] {
            continue;
        }
        if v.iter()
            .any(|&i| !weld[i as usize].iter().all(|c| c.is_finite()))
        {
            continue;
        }
        let s = v.map(|i| side[i as usize]);
        if s[0] == s[1] && s[1] == s[2] {
            continue;
        }
        let mut start = None;
        let mut end = None;
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            let (sa, sb) = (s[k], s[(k + 1) % 3]);
            if sa && !sb {
                start = Some(edge(a, b));
            } else if !sa && sb {
                end = Some(edge(a, b));
            }
        }
        if let (Some(a), Some(b)) = (start, end) {
            segments.push((a, b));
        }
    }

    let mut points: HashMap<Edge, [f64; 2]> = HashMap::default();
    let mut point = |e: Edge| -> [f64; 2] {
        *points
            .entry(e)
            .or_insert_with(|| eval.crossing(weld[e.0 as usize], weld[e.1 as usize]))
    };

    let chains = chain(&segments);
    let mut rings = Vec::new();
    let mut lines = Vec::new();
    for c in chains {
        let mut pts: Vec<[f64; 2]> = c.edges.iter().map(|&e| point(e)).collect();
        if c.closed {
            rings.extend(tidy_ring(pts));
        } else {
            pts.dedup();
            if pts.len() >= 2 {
                lines.push(Polyline {
                    points: pts,
                    closed: false,
                });
            }
        }
    }

    let mut section = Section::default();
    match shape {
        Shape::Body => {
            let mut polygons = nest(rings);
            if let Some(len) = plane.length() {
                polygons = clip_polygons(polygons, len);
            }
            section.polygons = polygons;
        }
        Shape::Surface => {
            for r in rings {
                // A loop of an open surface: a closed trace.
                lines.push(Polyline {
                    points: r,
                    closed: true,
                });
            }
        }
    }
    if let Some(len) = plane.length() {
        lines = lines
            .into_iter()
            .flat_map(|l| clip_polyline(l, len))
            .collect();
    }
    section.polylines = lines;
    section
}

// ---- the plane ------------------------------------------------------------------

enum Eval {
    Horizontal(f64),
    Vertical { from: [f64; 2], to: [f64; 2] },
}

impl Eval {
    fn new(plane: &SectionPlane) -> Option<Eval> {
        match *plane {
            SectionPlane::Elevation(z) if z.is_finite() => Some(Eval::Horizontal(z)),
            SectionPlane::Vertical { from, to }
                if from.iter().chain(&to).all(|c| c.is_finite()) && from != to =>
            {
                Some(Eval::Vertical { from, to })
            }
            _ => None,
        }
    }

    /// Whether `p` is on the positive side of the symbolically lowered plane:
    /// exactly, and "on the plane" counts as positive.
    fn positive(&self, p: [f64; 3]) -> bool {
        match *self {
            Eval::Horizontal(c) => p[2] >= c,
            // Positive is to the right of the line, where the viewer stands.
            Eval::Vertical { from, to } => orient2d(from, to, [p[0], p[1]]) <= 0.0,
        }
    }

    /// Distance (unnormalised for the vertical plane), growing to the positive side.
    fn distance(&self, p: [f64; 3]) -> f64 {
        match *self {
            Eval::Horizontal(c) => p[2] - c,
            Eval::Vertical { from, to } => {
                (to[1] - from[1]) * (p[0] - from[0]) - (to[0] - from[0]) * (p[1] - from[1])
            }
        }
    }

    fn frame(&self, p: [f64; 3]) -> [f64; 2] {
        match *self {
            Eval::Horizontal(_) => [p[0], p[1]],
            Eval::Vertical { from, to } => SectionPlane::Vertical { from, to }.to_frame(p),
        }
    }

    /// Where the edge p-q crosses the plane, in the 2-D frame, computed from the
    /// endpoints in lexicographic order.
    fn crossing(&self, p: [f64; 3], q: [f64; 3]) -> [f64; 2] {
        let (p, q) = if lex_cmp(p, q) == Ordering::Greater {
            (q, p)
        } else {
            (p, q)
        };
        let (dp, dq) = (self.distance(p), self.distance(q));
        let denom = dp - dq;
        let t = if denom != 0.0 && denom.is_finite() {
            (dp / denom).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (a, b) = (self.frame(p), self.frame(q));
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

// ---- welding and chaining -------------------------------------------------------------

/// An edge between two welded vertices, smaller id first.
type Edge = (u32, u32);

fn edge(a: u32, b: u32) -> Edge {
    (a.min(b), a.max(b))
}

/// Welds positions by exact value (+0 and -0 alike): the distinct positions in
/// order of first appearance, and each input vertex's welded id.
fn weld(positions: &[[f64; 3]]) -> (Vec<[f64; 3]>, Vec<u32>) {
    let mut map: HashMap<[u64; 3], u32> =
        HashMap::with_capacity_and_hasher(positions.len(), Default::default());
    let mut unique = Vec::new();
    let mut ids = Vec::with_capacity(positions.len());
    for p in positions {
        let p = p.map(|c| if c == 0.0 { 0.0 } else { c });
        let key = p.map(f64::to_bits);
        let id = *map.entry(key).or_insert_with(|| {
            unique.push(p);
            (unique.len() - 1) as u32
        });
        ids.push(id);
    }
    (unique, ids)
}

struct Chain {
    /// The cut edges in order: for a closed chain each is a ring vertex; for an
    /// open one the last is the end.
    edges: Vec<Edge>,
    closed: bool,
}

/// Chains segments (start edge -> end edge) into maximal chains: first the open
/// ones from the edges no segment ends at, then the loops, each in the order of
/// its first segment, so the result depends only on the triangle order.
fn chain(segments: &[(Edge, Edge)]) -> Vec<Chain> {
    let mut by_start: HashMap<Edge, Vec<usize>> = HashMap::default();
    let mut ends: HashMap<Edge, usize> = HashMap::default();
    for (i, &(a, b)) in segments.iter().enumerate() {
        by_start.entry(a).or_default().push(i);
        *ends.entry(b).or_default() += 1;
    }
    let mut used = vec![false; segments.len()];
    let mut next_free = |e: Edge, used: &[bool]| -> Option<usize> {
        let list = by_start.get_mut(&e)?;
        while let Some(&i) = list.first() {
            if used[i] {
                list.remove(0);
            } else {
                return Some(i);
            }
        }
        None
    };
    let mut chains = Vec::new();
    let heads: Vec<usize> = (0..segments.len())
        .filter(|&i| !ends.contains_key(&segments[i].0))
        .collect();
    let starts = heads.into_iter().chain(0..segments.len());
    for first in starts {
        if used[first] {
            continue;
        }
        used[first] = true;
        let mut edges = vec![segments[first].0];
        let mut cur = first;
        let closed = loop {
            let e = segments[cur].1;
            if e == segments[first].0 {
                break true;
            }
            edges.push(e);
            match next_free(e, &used) {
                Some(n) => {
                    used[n] = true;
                    cur = n;
                }
                None => break false,
            }
        };
        chains.push(Chain { edges, closed });
    }
    chains
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube, triangles facing out.
    fn cube() -> TriMesh {
        let positions = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriMesh {
            positions,
            triangles,
            ..TriMesh::default()
        }
    }

    #[test]
    fn a_plane_that_misses_the_part_cuts_nothing_and_one_through_it_cuts_a_square() {
        let cube = cube();
        for plane in [
            SectionPlane::Elevation(2.0),
            SectionPlane::Elevation(-0.5),
            SectionPlane::Vertical {
                from: [3.0, -1.0],
                to: [3.0, 5.0],
            },
        ] {
            assert!(
                section_mesh(&cube, &plane, Shape::Body).is_empty(),
                "{plane:?}"
            );
        }
        let through = section_mesh(&cube, &SectionPlane::Elevation(0.5), Shape::Body);
        assert!((through.area() - 1.0).abs() < 1e-12, "{through:?}");
        let vertical = SectionPlane::Vertical {
            from: [0.5, -1.0],
            to: [0.5, 2.0],
        };
        let across = section_mesh(&cube, &vertical, Shape::Body);
        assert!((across.area().abs() - 1.0).abs() < 1e-12, "{across:?}");
    }
}
