//! Excavations as solids: a cross-section swept along an axis polyline.
//!
//! A cavern (`box`) is the same thing as a tunnel with a two-point axis and a
//! rectangular section, so one sweep serves both, and so do the crossings
//! ([`crossing`]) and the developed wall map.
//!
//! **The section frame.** Looking along the axis (increasing chainage),
//! `x` is to the right (horizontal, `tangent x up`) and `y` up; the axis
//! passes through the centre of the section's bounding rectangle. A vertical
//! axis segment (a shaft) takes east as its right.
//!
//! **The outline** is a convex polygon, counter-clockwise in (x, y), that
//! starts at the middle of the floor and runs along the floor to the right,
//! up the right wall, over the roof, down the left wall and back along the
//! floor: cut open at the floor's middle, its perimeter coordinate `s`
//! (the length along the outline from there) is the vertical coordinate of a
//! wall map, with the roof in the middle, the tunnel face-mapping convention.
//!
//! **The sweep.** Each axis segment is a prism of the section (in the
//! segment's own frame), cut at each inner axis point by the plane bisecting
//! the two segments (a mitre joint), so that every wall facet is a planar
//! quadrilateral and consecutive prisms meet without a gap. The two ends are
//! closed by the section itself, perpendicular to the first and last segment.

pub mod crossing;

use super::aabb::Aabb;
use super::mesh::TriMesh;
use super::vec3::{add, cross, dot, norm, scale, sub, unit};

/// Points of a circle's outline: fine enough that the 48-gon's area is within
/// 0.3 % of the circle's, coarse enough for a light mesh.
const CIRCLE_POINTS: usize = 48;
/// Points of a horseshoe's roof arc (a half circle).
const ARC_POINTS: usize = 24;
/// Most points of one axis: a surveyed alignment has one every few metres,
/// so this is tens of kilometres; each point costs a ring of facets.
pub const MAX_AXIS_POINTS: usize = 10_000;

/// A tunnel's cross-section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outline {
    /// A circle of this diameter.
    Circle {
        diameter: f64,
    },
    /// A flat floor of this width, vertical walls, and a half-circle roof of
    /// diameter `width`, `height` from floor to crown (`height >= width / 2`).
    Horseshoe {
        width: f64,
        height: f64,
    },
    Rectangle {
        width: f64,
        height: f64,
    },
}

impl Outline {
    /// The outline's points in the section frame, counter-clockwise from the
    /// middle of the floor (see the module's doc), no point repeated.
    pub fn points(&self) -> Vec<[f64; 2]> {
        let mut pts = match *self {
            Outline::Circle { diameter } => {
                let r = diameter / 2.0;
                (0..CIRCLE_POINTS)
                    .map(|k| {
                        let a = -std::f64::consts::FRAC_PI_2
                            + std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64;
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect()
            }
            Outline::Rectangle { width, height } => {
                let (w, h) = (width / 2.0, height / 2.0);
                vec![[0.0, -h], [w, -h], [w, h], [-w, h], [-w, -h]]
            }
            Outline::Horseshoe { width, height } => {
                let (r, h) = (width / 2.0, height / 2.0);
                let spring = h - r;
                let mut v = vec![[0.0, -h], [r, -h]];
                for k in 0..=ARC_POINTS {
                    let a = std::f64::consts::PI * k as f64 / ARC_POINTS as f64;
                    v.push([r * a.cos(), spring + r * a.sin()]);
                }
                v.push([-r, -h]);
                v
            }
        };
        pts.dedup_by(|a, b| a == b);
        pts
    }

    /// Width and height of the section's bounding rectangle.
    pub fn extent(&self) -> (f64, f64) {
        match *self {
            Outline::Circle { diameter } => (diameter, diameter),
            Outline::Horseshoe { width, height } | Outline::Rectangle { width, height } => {
                (width, height)
            }
        }
    }
}

/// What the walls of one outline edge are called on a wall map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Surface {
    Floor,
    RightWall,
    Roof,
    LeftWall,
    /// The first (chainage 0) or last section, closing the solid.
    End,
}

impl Surface {
    pub fn name(self) -> &'static str {
        match self {
            Surface::Floor => "floor",
            Surface::RightWall => "right wall",
            Surface::Roof => "roof",
            Surface::LeftWall => "left wall",
            Surface::End => "end",
        }
    }
}

/// One planar face of the solid: a convex polygon in its own 2-D frame
/// (`origin + u e_u + v e_v`), counter-clockwise about `e_u x e_v`, which
/// points out of the solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    pub origin: [f64; 3],
    pub e_u: [f64; 3],
    pub e_v: [f64; 3],
    pub polygon: Vec<[f64; 2]>,
    pub surface: Surface,
    /// For a wall facet, its place on the wall map: `(chainage, s)` of
    /// `(u, v) = (0, 0)` (the map point is `(chainage + u, s + v)`).
    pub developed: Option<[f64; 2]>,
    pub bbox: Aabb,
}

impl Facet {
    /// The outward unit normal.
    pub fn normal(&self) -> [f64; 3] {
        cross(self.e_u, self.e_v)
    }

    /// A model point in the facet's frame (its projection on the plane).
    pub fn to_frame(&self, p: [f64; 3]) -> [f64; 2] {
        let d = sub(p, self.origin);
        [dot(d, self.e_u), dot(d, self.e_v)]
    }

    /// A facet-frame point in model coordinates.
    pub fn to_model(&self, q: [f64; 2]) -> [f64; 3] {
        add(
            self.origin,
            add(scale(self.e_u, q[0]), scale(self.e_v, q[1])),
        )
    }
}

/// An excavation as geometry: the axis, the section, and what is derived.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    pub axis: Vec<[f64; 3]>,
    pub outline: Outline,
    /// Chainage (length along the axis from its first point) of each axis point.
    pub chainages: Vec<f64>,
    /// The outline's points and their perimeter coordinate `s`; the last
    /// entry of `perimeter` is the whole perimeter (back at the floor's middle).
    pub section: Vec<[f64; 2]>,
    pub perimeter: Vec<f64>,
    /// The surface each outline edge (from point k to k + 1) belongs to.
    pub edge_surfaces: Vec<Surface>,
    /// The outline placed at each axis point (on the mitre plane inside).
    pub rings: Vec<Vec<[f64; 3]>>,
    pub facets: Vec<Facet>,
    /// The closed, outward-oriented surface.
    pub mesh: TriMesh,
    pub bbox: Aabb,
}

/// Why an axis cannot be swept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisError {
    /// Fewer than two points.
    TooFew,
    /// Point `k` repeats point `k - 1`.
    Repeated(usize),
    /// The axis turns back by more than 120 degrees at point `k`.
    FoldsBack(usize),
    /// More than [`MAX_AXIS_POINTS`] points.
    TooMany,
}

/// The frame of one axis segment: tangent, right, up (unit, right-handed as
/// (right, tangent, up)).
fn segment_frame(a: [f64; 3], b: [f64; 3]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let t = unit(sub(b, a)).unwrap_or([1.0, 0.0, 0.0]);
    let right = unit(cross(t, [0.0, 0.0, 1.0]))
        .filter(|_| t[2].abs() < 0.999_999)
        .unwrap_or([1.0, 0.0, 0.0]);
    let right = unit(sub(right, scale(t, dot(right, t)))).unwrap_or([0.0, 1.0, 0.0]);
    let up = cross(right, t);
    (t, right, up)
}

/// Checks an axis: at least two points, none repeating the one before, no
/// turn back sharper than 120 degrees (the mitre joint would fold).
pub fn check_axis(axis: &[[f64; 3]]) -> Result<(), AxisError> {
    if axis.len() < 2 {
        return Err(AxisError::TooFew);
    }
    if axis.len() > MAX_AXIS_POINTS {
        return Err(AxisError::TooMany);
    }
    if let Some(k) = (1..axis.len()).find(|&k| norm(sub(axis[k], axis[k - 1])) == 0.0) {
        return Err(AxisError::Repeated(k));
    }
    for k in 1..axis.len() - 1 {
        let a = unit(sub(axis[k], axis[k - 1])).unwrap_or_default();
        let b = unit(sub(axis[k + 1], axis[k])).unwrap_or_default();
        if dot(a, b) < -0.5 {
            return Err(AxisError::FoldsBack(k));
        }
    }
    Ok(())
}

/// The surface an outline edge belongs to, from its outward normal in the
/// section frame.
fn edge_surface(a: [f64; 2], b: [f64; 2]) -> Surface {
    let n = [b[1] - a[1], a[0] - b[0]];
    if n[1].abs() >= n[0].abs() {
        if n[1] < 0.0 {
            Surface::Floor
        } else {
            Surface::Roof
        }
    } else if n[0] > 0.0 {
        Surface::RightWall
    } else {
        Surface::LeftWall
    }
}

impl Solid {
    /// Sweeps `outline` along `axis` (checked by [`check_axis`]).
    pub fn new(axis: Vec<[f64; 3]>, outline: Outline) -> Result<Solid, AxisError> {
        check_axis(&axis)?;
        let section = outline.points();
        let mut perimeter = vec![0.0];
        let mut edge_surfaces = Vec::new();
        for k in 0..section.len() {
            let (a, b) = (section[k], section[(k + 1) % section.len()]);
            perimeter.push(perimeter[k] + (b[0] - a[0]).hypot(b[1] - a[1]));
            edge_surfaces.push(edge_surface(a, b));
        }
        let mut chainages = vec![0.0];
        for k in 1..axis.len() {
            chainages.push(chainages[k - 1] + norm(sub(axis[k], axis[k - 1])));
        }
        let rings = rings(&axis, &section);
        let facets = facets(
            &axis,
            &section,
            &rings,
            &chainages,
            &perimeter,
            &edge_surfaces,
        );
        let mesh = mesh(&axis, &rings);
        let bbox = Aabb::around(mesh.positions.iter().copied()).unwrap_or(Aabb {
            min: axis[0],
            max: axis[0],
        });
        Ok(Solid {
            axis,
            outline,
            chainages,
            section,
            perimeter,
            edge_surfaces,
            rings,
            facets,
            mesh,
            bbox,
        })
    }

    /// The whole length of the axis.
    pub fn length(&self) -> f64 {
        self.chainages.last().copied().unwrap_or(0.0)
    }

    /// The outline's whole perimeter.
    pub fn perimeter_length(&self) -> f64 {
        self.perimeter.last().copied().unwrap_or(0.0)
    }

    /// The axis point at `chainage` and the unit tangent there.
    pub fn at_chainage(&self, chainage: f64) -> ([f64; 3], [f64; 3]) {
        let n = self.axis.len();
        let k = self
            .chainages
            .partition_point(|&c| c <= chainage)
            .clamp(1, n - 1);
        let (a, b) = (self.axis[k - 1], self.axis[k]);
        let len = self.chainages[k] - self.chainages[k - 1];
        let t = ((chainage - self.chainages[k - 1]) / len).clamp(0.0, 1.0);
        (
            add(a, scale(sub(b, a), t)),
            unit(sub(b, a)).unwrap_or([1.0, 0.0, 0.0]),
        )
    }

    /// The chainage of the axis point closest to `p`.
    pub fn chainage_of(&self, p: [f64; 3]) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for k in 1..self.axis.len() {
            let (a, b) = (self.axis[k - 1], self.axis[k]);
            let d = sub(b, a);
            let len2 = dot(d, d);
            let t = (dot(sub(p, a), d) / len2).clamp(0.0, 1.0);
            let q = add(a, scale(d, t));
            let dist = norm(sub(p, q));
            if dist < best.0 {
                best = (dist, self.chainages[k - 1] + t * len2.sqrt());
            }
        }
        best.1
    }
}

/// The outline placed at every axis point: at the ends perpendicular to the
/// first and last segment, inside on the bisecting (mitre) plane.
fn rings(axis: &[[f64; 3]], section: &[[f64; 2]]) -> Vec<Vec<[f64; 3]>> {
    let n = axis.len();
    (0..n)
        .map(|k| {
            // The frame of the segment that ends here (the first: that starts here).
            let seg = k.max(1) - 1;
            let (t, r, u) = segment_frame(axis[seg], axis[seg + 1]);
            let mitre = if k > 0 && k + 1 < n {
                let (t_out, _, _) = segment_frame(axis[k], axis[k + 1]);
                unit(add(t, t_out)).unwrap_or(t)
            } else {
                t
            };
            section
                .iter()
                .map(|&[x, y]| {
                    let off = add(scale(r, x), scale(u, y));
                    let lambda = -dot(mitre, off) / dot(mitre, t);
                    add(axis[k], add(off, scale(t, lambda)))
                })
                .collect()
        })
        .collect()
}

fn facets(
    axis: &[[f64; 3]],
    section: &[[f64; 2]],
    rings: &[Vec<[f64; 3]>],
    chainages: &[f64],
    perimeter: &[f64],
    surfaces: &[Surface],
) -> Vec<Facet> {
    let m = section.len();
    let mut out = Vec::new();
    for i in 0..axis.len() - 1 {
        let (t, r, u) = segment_frame(axis[i], axis[i + 1]);
        for j in 0..m {
            let (a, b) = (section[j], section[(j + 1) % m]);
            let origin = add(axis[i], add(scale(r, a[0]), scale(u, a[1])));
            let e_v = unit(add(scale(r, b[0] - a[0]), scale(u, b[1] - a[1]))).unwrap_or(u);
            let corners = [
                rings[i][j],
                rings[i + 1][j],
                rings[i + 1][(j + 1) % m],
                rings[i][(j + 1) % m],
            ];
            out.push(facet(
                origin,
                t,
                e_v,
                &corners,
                surfaces[j],
                Some([chainages[i], perimeter[j]]),
            ));
        }
    }
    let last = axis.len() - 1;
    for (k, seg, outward) in [(0, (0, 1), -1.0), (last, (last - 1, last), 1.0)] {
        let (_, r, u) = segment_frame(axis[seg.0], axis[seg.1]);
        // e_u x e_v must point out: r x u is -t, u x r is +t.
        let (e_u, e_v) = if outward > 0.0 { (u, r) } else { (r, u) };
        out.push(facet(axis[k], e_u, e_v, &rings[k], Surface::End, None));
    }
    out
}

fn facet(
    origin: [f64; 3],
    e_u: [f64; 3],
    e_v: [f64; 3],
    corners: &[[f64; 3]],
    surface: Surface,
    developed: Option<[f64; 2]>,
) -> Facet {
    let mut f = Facet {
        origin,
        e_u,
        e_v,
        polygon: Vec::new(),
        surface,
        developed,
        bbox: Aabb::of_points(corners),
    };
    let mut polygon: Vec<[f64; 2]> = corners.iter().map(|&c| f.to_frame(c)).collect();
    if ring_area(&polygon) < 0.0 {
        polygon.reverse();
    }
    f.polygon = polygon;
    f
}

/// Signed area of a ring (positive counter-clockwise).
pub(crate) fn ring_area(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// The closed surface: the rings joined by quads, each end closed by a fan
/// from the axis point. Walls and ends do not share vertices, so that each
/// face keeps its own normal.
fn mesh(axis: &[[f64; 3]], rings: &[Vec<[f64; 3]>]) -> TriMesh {
    let m = rings[0].len();
    let mut mesh = TriMesh::default();
    for i in 0..rings.len() - 1 {
        for j in 0..m {
            let q = [
                rings[i][j],
                rings[i + 1][j],
                rings[i + 1][(j + 1) % m],
                rings[i][(j + 1) % m],
            ];
            // Outward: the outline is counter-clockwise about the tangent, so
            // (a0, a1, b1) turns about the outward normal.
            push_triangle(&mut mesh, [q[0], q[1], q[2]]);
            push_triangle(&mut mesh, [q[0], q[2], q[3]]);
        }
    }
    let last = rings.len() - 1;
    for j in 0..m {
        let (a, b) = (rings[0][j], rings[0][(j + 1) % m]);
        // The outline turns about -t: (centre, a, b) faces back at the start.
        push_triangle(&mut mesh, [axis[0], a, b]);
        let (a, b) = (rings[last][j], rings[last][(j + 1) % m]);
        push_triangle(&mut mesh, [axis[last], b, a]);
    }
    mesh
}

fn push_triangle(mesh: &mut TriMesh, corners: [[f64; 3]; 3]) {
    let n = unit(cross(
        sub(corners[1], corners[0]),
        sub(corners[2], corners[0]),
    ))
    .unwrap_or([0.0, 0.0, 1.0]);
    let base = mesh.positions.len() as u32;
    for c in corners {
        mesh.positions.push(c);
        mesh.normals.push(n);
    }
    mesh.triangles.push([base, base + 1, base + 2]);
}
