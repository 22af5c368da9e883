//! Where a fault zone meets an excavation: the axis's stretches inside the
//! zone, the zone's traces on the walls, and the area of wall inside it.
//!
//! Exact for plane facets and a triangle mesh zone, up to rounding:
//!
//! - **traces**: each zone triangle that crosses a facet's plane gives one
//!   segment, clipped to the (convex) facet; drawn on the wall map;
//! - **area** of the facet inside a closed zone, by Green's theorem: the sum,
//!   over the oriented boundary of the region, of `(x dy - y dx) / 2`. The
//!   boundary is the traces (oriented so that the zone lies on their left, from
//!   the zone's outward normals) and the stretches of the facet's edges that
//!   lie inside the zone (each decided by one point-in-mesh test). No loop
//!   needs chaining: the sum over segments is the same;
//! - **axis**: the axis crosses the zone's triangles at chainages that split
//!   it into stretches, each inside or outside (a point-in-mesh test at its
//!   middle); each maximal inside stretch is one crossing. For an open
//!   surface (a fault of thickness 0) each hit is a crossing of no width.

use super::{Facet, Solid, Surface};
use crate::geometry::aabb::Aabb;
use crate::geometry::bvh::Bvh;
use crate::geometry::inside::contains;
use crate::geometry::mesh::TriMesh;
use crate::geometry::vec3::{add, cross, dot, norm, scale, sub, unit};

/// A stretch of the axis inside a zone (`from == to` for an open surface).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisCrossing {
    pub from: f64,
    pub to: f64,
    /// The zone's upward unit normal there: the mean of the faces the axis
    /// enters and leaves by.
    pub normal: [f64; 3],
}

/// A piece of a zone's trace on a wall, in wall-map coordinates
/// `(chainage, s)` (see [`super::Solid`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    pub surface: Surface,
    pub a: [f64; 2],
    pub b: [f64; 2],
}

/// How one zone (a part's mesh) meets one excavation.
#[derive(Clone, Debug, PartialEq)]
pub struct Meeting {
    /// In chainage order.
    pub axis: Vec<AxisCrossing>,
    /// Area of the excavation's surface (walls, roof, floor and ends) inside
    /// the zone; 0 for an open surface.
    pub area: f64,
    /// The area-weighted centroid of that surface, `None` for no area.
    pub centroid: Option<[f64; 3]>,
    /// The traces on the walls, roof and floor (the ends are not mapped).
    pub traces: Vec<Trace>,
    /// The zone's mean upward unit normal where it cuts the surface
    /// (weighted by trace length), `None` without traces.
    pub normal: Option<[f64; 3]>,
}

/// A zone triangle near the excavation.
struct Tri {
    p: [[f64; 3]; 3],
    /// Unit normal, as the mesh orients it.
    n: [f64; 3],
    bbox: Aabb,
}

/// Green's-theorem sums over oriented segments in one facet's frame.
#[derive(Default)]
struct Green {
    area: f64,
    mx: f64,
    my: f64,
}

impl Green {
    fn add(&mut self, a: [f64; 2], b: [f64; 2]) {
        let c = a[0] * b[1] - b[0] * a[1];
        self.area += c / 2.0;
        self.mx += (a[0] + b[0]) * c / 6.0;
        self.my += (a[1] + b[1]) * c / 6.0;
    }
}

/// How `mesh` meets `solid`; `closed` says it bounds a volume (a zone body)
/// rather than being an open surface. `None` if they do not meet.
pub fn meet(solid: &Solid, mesh: &TriMesh, closed: bool) -> Option<Meeting> {
    let tris = near(solid, mesh);
    if tris.is_empty() {
        return None;
    }
    let zone_box = Aabb::around(tris.iter().flat_map(|t| t.p))?;
    let bvh = closed.then(|| Bvh::new(mesh));
    let inside = |p: [f64; 3]| bvh.as_ref().is_some_and(|b| contains(mesh, b, p));
    let mut traces = Vec::new();
    let (mut area, mut moment) = (0.0, [0.0; 3]);
    let (mut normal, mut weight) = ([0.0; 3], 0.0);
    for facet in &solid.facets {
        if !facet.bbox.overlaps(&zone_box) {
            continue;
        }
        let mut green = Green::default();
        let mut traced = false;
        for t in tris.iter().filter(|t| t.bbox.overlaps(&facet.bbox)) {
            let Some((a, b)) = facet_segment(facet, t) else {
                continue;
            };
            traced = true;
            green.add(a, b);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            normal = add(normal, scale(upward(t.n), len));
            weight += len;
            if let Some(at) = facet.developed {
                let map = |q: [f64; 2]| [at[0] + q[0], at[1] + q[1]];
                traces.push(Trace {
                    surface: facet.surface,
                    a: map(a),
                    b: map(b),
                });
            }
        }
        let whole = zone_box.contains(&facet.bbox);
        if closed && (traced || whole) {
            edges_inside(facet, &tris, &inside, &mut green);
            if green.area > 0.0 {
                let c = facet.to_model([green.mx / green.area, green.my / green.area]);
                area += green.area;
                moment = add(moment, scale(c, green.area));
            }
        }
    }
    let axis = axis_crossings(solid, &tris, closed, &inside);
    if axis.is_empty() && traces.is_empty() && area <= 0.0 {
        return None;
    }
    Some(Meeting {
        axis,
        area,
        centroid: (area > 0.0).then(|| scale(moment, 1.0 / area)),
        traces,
        normal: (weight > 0.0).then(|| unit(normal)).flatten(),
    })
}

/// The zone's triangles whose boxes meet the excavation's.
fn near(solid: &Solid, mesh: &TriMesh) -> Vec<Tri> {
    let n = mesh.positions.len();
    mesh.triangles
        .iter()
        .filter(|t| t.iter().all(|&i| (i as usize) < n))
        .filter_map(|t| {
            let p = t.map(|i| mesh.positions[i as usize]);
            let bbox = Aabb::of_points(&p);
            if !bbox.overlaps(&solid.bbox) {
                return None;
            }
            let n = unit(cross(sub(p[1], p[0]), sub(p[2], p[0])))?;
            Some(Tri { p, n, bbox })
        })
        .collect()
}

/// The normal turned to point up (or, if horizontal-free, kept).
fn upward(n: [f64; 3]) -> [f64; 3] {
    if n[2] < 0.0 {
        scale(n, -1.0)
    } else {
        n
    }
}

/// The segment where triangle `t` crosses the facet's plane, clipped to the
/// facet, oriented with the zone's inside on its left.
fn facet_segment(f: &Facet, t: &Tri) -> Option<([f64; 2], [f64; 2])> {
    let n = f.normal();
    let d = t.p.map(|p| dot(n, sub(p, f.origin)));
    // A corner on the plane counts as above it: every crossed triangle then
    // has exactly two crossed edges.
    let above = d.map(|x| x >= 0.0);
    let mut pts = Vec::with_capacity(2);
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        if above[i] != above[j] {
            let s = d[i] / (d[i] - d[j]);
            pts.push(add(t.p[i], scale(sub(t.p[j], t.p[i]), s)));
        }
    }
    let [p, q] = <[[f64; 3]; 2]>::try_from(pts).ok()?;
    let dir = cross(n, t.n);
    let (p, q) = if dot(sub(q, p), dir) < 0.0 {
        (q, p)
    } else {
        (p, q)
    };
    clip_to_convex(&f.polygon, f.to_frame(p), f.to_frame(q))
}

/// The part of segment `a -> b` inside the convex counter-clockwise polygon
/// (Cyrus-Beck), or `None`.
fn clip_to_convex(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = [b[0] - a[0], b[1] - a[1]];
    for k in 0..poly.len() {
        let (e0, e1) = (poly[k], poly[(k + 1) % poly.len()]);
        let e = [e1[0] - e0[0], e1[1] - e0[1]];
        // Inside is left of the edge: cross(e, p - e0) >= 0.
        let num = e[0] * (a[1] - e0[1]) - e[1] * (a[0] - e0[0]);
        let den = e[0] * d[1] - e[1] * d[0];
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
            continue;
        }
        let t = -num / den;
        if den > 0.0 {
            t0 = t0.max(t);
        } else {
            t1 = t1.min(t);
        }
        if t0 >= t1 {
            return None;
        }
    }
    let at = |t: f64| [a[0] + d[0] * t, a[1] + d[1] * t];
    Some((at(t0), at(t1)))
}

/// Where segment `a -> b` crosses triangle `t`: the parameter in `0..=1`.
fn segment_hit(a: [f64; 3], b: [f64; 3], t: &Tri) -> Option<f64> {
    let d = sub(b, a);
    let (e1, e2) = (sub(t.p[1], t.p[0]), sub(t.p[2], t.p[0]));
    let h = cross(d, e2);
    let det = dot(e1, h);
    if det.abs() <= 1e-300 {
        return None;
    }
    let s = sub(a, t.p[0]);
    let u = dot(s, h) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let r = dot(e2, q) / det;
    (0.0..=1.0).contains(&r).then_some(r)
}

/// The parameters (sorted, with the hit triangles' normals) where segment
/// `a -> b` crosses the zone.
fn hits(a: [f64; 3], b: [f64; 3], tris: &[Tri]) -> Vec<(f64, [f64; 3])> {
    let sb = Aabb::of_points(&[a, b]);
    let mut out: Vec<(f64, [f64; 3])> = tris
        .iter()
        .filter(|t| t.bbox.overlaps(&sb))
        .filter_map(|t| segment_hit(a, b, t).map(|r| (r, t.n)))
        .collect();
    out.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1[0].total_cmp(&y.1[0])));
    out
}

/// Adds to `green` the stretches of the facet's edges inside the zone.
fn edges_inside(f: &Facet, tris: &[Tri], inside: &dyn Fn([f64; 3]) -> bool, green: &mut Green) {
    let m = f.polygon.len();
    for k in 0..m {
        let (a, b) = (f.polygon[k], f.polygon[(k + 1) % m]);
        let (pa, pb) = (f.to_model(a), f.to_model(b));
        let mut ts: Vec<f64> = vec![0.0];
        ts.extend(hits(pa, pb, tris).into_iter().map(|(t, _)| t));
        ts.push(1.0);
        for w in ts.windows(2) {
            if w[1] <= w[0] {
                continue;
            }
            let mid = (w[0] + w[1]) / 2.0;
            if inside(add(pa, scale(sub(pb, pa), mid))) {
                let at = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                green.add(at(w[0]), at(w[1]));
            }
        }
    }
}

/// The axis's crossings of the zone, in chainage order.
fn axis_crossings(
    solid: &Solid,
    tris: &[Tri],
    closed: bool,
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Vec<AxisCrossing> {
    let mut all: Vec<(f64, [f64; 3])> = Vec::new();
    for k in 1..solid.axis.len() {
        let (a, b) = (solid.axis[k - 1], solid.axis[k]);
        let len = norm(sub(b, a));
        let c0 = solid.chainages[k - 1];
        all.extend(
            hits(a, b, tris)
                .into_iter()
                .map(|(t, n)| (c0 + t * len, upward(n))),
        );
    }
    if !closed {
        all.dedup_by(|x, y| (x.0 - y.0).abs() <= 1e-9);
        return all
            .into_iter()
            .map(|(c, n)| AxisCrossing {
                from: c,
                to: c,
                normal: n,
            })
            .collect();
    }
    let length = solid.length();
    let mut cuts: Vec<(f64, Option<[f64; 3]>)> = vec![(0.0, None)];
    cuts.extend(all.into_iter().map(|(c, n)| (c, Some(n))));
    cuts.push((length, None));
    let mut out: Vec<AxisCrossing> = Vec::new();
    let mut open: Option<(f64, Option<[f64; 3]>)> = None;
    for w in cuts.windows(2) {
        let ((c0, n0), (c1, n1)) = (w[0], w[1]);
        if c1 <= c0 {
            continue;
        }
        let (mid, _) = solid.at_chainage((c0 + c1) / 2.0);
        let is_in = inside(mid);
        match (is_in, open) {
            (true, None) => open = Some((c0, n0)),
            (false, Some((from, nf))) => {
                out.push(crossing(from, c0, nf, n0));
                open = None;
            }
            _ => {}
        }
        if is_in && c1 >= length {
            if let Some((from, nf)) = open.take() {
                out.push(crossing(from, c1, nf, n1));
            }
        }
    }
    out
}

fn crossing(from: f64, to: f64, a: Option<[f64; 3]>, b: Option<[f64; 3]>) -> AxisCrossing {
    let n = match (a, b) {
        (Some(a), Some(b)) => unit(add(a, b)).unwrap_or(a),
        (Some(n), None) | (None, Some(n)) => n,
        (None, None) => [0.0, 0.0, 1.0],
    };
    AxisCrossing {
        from,
        to,
        normal: n,
    }
}
