//! How far two closed parts run into each other: the volume they share, how
//! deep one's surface reaches into the other, the area where they meet, and
//! a representative place. The final validity check of a network
//! ([`overlapping_parts`]) measures every pair of parts of different faults
//! whose boxes meet; see docs/validity.md.
//!
//! # The measure
//! The boundary of A ∩ B is A's surface inside B plus B's surface inside A,
//! so by the divergence theorem V(A ∩ B) = 1/3 of the flux of (x - c) through
//! those pieces. Each triangle of A whose box meets a triangle of B is cut
//! into convex cells by the planes of the triangles of B it actually meets
//! ([`triangles_intersect`], exact): every intersection segment lies on a
//! cell boundary, so each cell is wholly inside, outside or on B, decided at
//! its centre by ray parity ([`contains`]). Triangles no box of B meets are
//! classified a connected group at a time (their shared edges cannot cross
//! B). The volume is therefore exact for polyhedra (convex or not) up to
//! rounding, except for cells thinner than the offset used to tell a cell on
//! B's surface from one beside it (about 1e-9 of the pair's size).
//!
//! A face of A lying on a face of B (a junction) is in A ∩ B's boundary only
//! when both face the same way, and then once: A's copy counts, B's does not.
//! Such faces count towards the contact area, which is the mean of the area
//! of A's surface in or on B and of B's in or on A (the area of the
//! interface: for two slabs overlapping by a thin sheet, its face).
//!
//! The depth is the largest distance to B's surface of a point of A's
//! surface inside B (and the other way round), sampled at the corners and
//! centres of the inside cells: exact when it is reached at a corner (boxes,
//! any convex pair), a lower bound otherwise.

use std::borrow::Cow;

use rayon::prelude::*;

use super::aabb::Aabb;
use super::bvh::Bvh;
use super::inside::{classify_along, closest_on_triangle, distance_to_surface_beyond};
use super::mesh::{first_with_key, sorted_edges, TriMesh};
use super::triangle::triangles_intersect;
use super::vec3::{add, cross, dist, dot, norm, scale, sub, unit};

type P = [f64; 3];

/// Most cells one triangle is cut into; past it the remaining planes are
/// ignored (a triangle meeting that many others is a tangle, not a junction,
/// and its error is at most its own area times its size).
const MAX_CELLS: usize = 4096;

/// Most planes a triangle may be cut along for [`by_plane`] to classify its
/// cells (it costs cells x planes² at worst).
const MAX_PLANES: usize = 12;

/// What [`measure`] finds for a pair of parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overlap {
    /// Volume of A ∩ B.
    pub volume: f64,
    /// Largest distance from a point of one surface inside the other part
    /// to that part's surface.
    pub depth: f64,
    /// Area of the interface: the mean of A's surface area in or on B and
    /// B's in or on A.
    pub contact_area: f64,
    /// The deepest point found (on the surface of the part it belongs to);
    /// the centre of the contact if nothing lies inside.
    pub at: P,
}

impl Overlap {
    /// Whether the parts overlap by more than coincident faces within
    /// `tolerance` would: volume above `tolerance` times the contact area and
    /// depth above `tolerance`.
    pub fn exceeds(&self, tolerance: f64) -> bool {
        self.depth > tolerance && self.volume > tolerance * self.contact_area
    }
}

/// A mesh that is not a closed surface cannot be measured (it has no inside).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotClosed {
    /// Edges (welded by exact position) used by one triangle.
    pub boundary_edges: usize,
    /// Edges used by three or more.
    pub non_manifold_edges: usize,
}

impl std::fmt::Display for NotClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "not a closed surface: {} open edges, {} edges shared by more than two triangles",
            self.boundary_edges, self.non_manifold_edges
        )
    }
}

/// A closed mesh ready to be measured: its tree and which triangle lies
/// across each edge (its own, or borrowed from a [`Prepared`] part).
#[derive(Debug)]
pub struct Solid<'a> {
    pub mesh: &'a TriMesh,
    pub bvh: Cow<'a, Bvh>,
    /// For triangle t, the triangles across its edges (v0 v1, v1 v2, v2 v0).
    across: Cow<'a, [[u32; 3]]>,
    /// 1 if the triangles face outward (positive volume), else -1.
    orientation: f64,
}

impl<'a> Solid<'a> {
    /// The solid of a closed mesh (vertices welded by exact position, as
    /// rim copies are), or why it is not one.
    pub fn new(mesh: &'a TriMesh) -> Result<Solid<'a>, NotClosed> {
        let across = neighbours(mesh)?;
        Ok(Solid {
            mesh,
            bvh: Cow::Owned(Bvh::new(mesh)),
            across: Cow::Owned(across),
            orientation: orientation(mesh),
        })
    }

    fn corners(&self, t: u32) -> [P; 3] {
        self.mesh.triangles[t as usize].map(|v| self.mesh.positions[v as usize])
    }
}

/// 1 if a closed mesh's triangles face outward (positive volume), else -1.
fn orientation(mesh: &TriMesh) -> f64 {
    if mesh.volume() < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// What the check keeps of a part while pairs still read it: its tree and,
/// for a part that is measured, the links across its edges (or why it is
/// not closed). Built once, shared by every pair and check that reads the
/// part, and dropped after the last ([`in_sweep`]).
#[derive(Debug)]
pub struct Prepared {
    pub tree: Bvh,
    links: Option<Result<Links, NotClosed>>,
}

/// A closed part's links: for each triangle the triangle across each of its
/// edges, and the part's orientation (the sign of its volume).
type Links = (Vec<[u32; 3]>, f64);

impl Prepared {
    /// The tree of `mesh`, and its links if `measured`.
    pub fn new(mesh: &TriMesh, measured: bool) -> Prepared {
        Prepared {
            tree: Bvh::new(mesh),
            links: measured.then(|| neighbours(mesh).map(|a| (a, orientation(mesh)))),
        }
    }

    /// The solid of `mesh` (the mesh this was prepared from) on the shared
    /// tree and links; `None` if it was prepared without links.
    pub fn solid<'a>(&'a self, mesh: &'a TriMesh) -> Option<Result<Solid<'a>, NotClosed>> {
        Some(match self.links.as_ref()? {
            Ok((across, orientation)) => Ok(Solid {
                mesh,
                bvh: Cow::Borrowed(&self.tree),
                across: Cow::Borrowed(across),
                orientation: *orientation,
            }),
            Err(e) => Err(*e),
        })
    }
}

/// Triangles across each edge, edges welded by exact position bits.
fn neighbours(mesh: &TriMesh) -> Result<Vec<[u32; 3]>, NotClosed> {
    let n = mesh.positions.len();
    let mut bad = NotClosed {
        boundary_edges: 0,
        non_manifold_edges: 0,
    };
    if mesh.triangles.is_empty() || mesh.triangles.iter().flatten().any(|&v| v as usize >= n) {
        bad.boundary_edges = mesh.triangles.len().max(1);
        return Err(bad);
    }
    let id = first_with_key(n, |v| mesh.positions[v].map(|x| (x + 0.0).to_bits()));
    let edges = sorted_edges(&mesh.triangles, n, |v| id[v as usize]);
    let mut across = vec![[u32::MAX; 3]; mesh.triangles.len()];
    for uses in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        match uses {
            [x, y] => {
                across[x.2 as usize][x.3 as usize] = y.2;
                across[y.2 as usize][y.3 as usize] = x.2;
            }
            [_] => bad.boundary_edges += 1,
            _ => bad.non_manifold_edges += 1,
        }
    }
    if bad.boundary_edges + bad.non_manifold_edges > 0 {
        return Err(bad);
    }
    Ok(across)
}

/// What one surface contributes: its pieces inside the other solid.
#[derive(Default)]
struct Side {
    six_volume: f64,
    area_in_or_on: f64,
    depth: f64,
    at: Option<P>,
}

impl Side {
    /// Adds a piece (corners relative to `centre`) lying inside or on the other.
    fn add_piece(&mut self, poly: &[P], counts: bool) {
        for i in 1..poly.len().saturating_sub(1) {
            let g = cross(sub(poly[i], poly[0]), sub(poly[i + 1], poly[0]));
            self.area_in_or_on += norm(g) / 2.0;
            if counts {
                self.six_volume += dot(poly[0], g);
            }
        }
    }

    /// [`sample`](Self::sample) for a point next to the triangles `near` of
    /// `other`: skipped when one of them alone shows it to be no deeper than
    /// the deepest so far (the distance to any triangle bounds the distance
    /// to the surface from above; the margin is far above the rounding of
    /// either). Most cells inside are, and each costs a few triangles then
    /// instead of a search of `other`'s tree.
    fn sample_near(&mut self, other: &Solid, p: P, near: &[u32]) {
        if self.at.is_some() {
            let bound = near
                .iter()
                .map(|&h| dist(p, closest_on_triangle(p, other.corners(h))))
                .fold(f64::INFINITY, f64::min);
            let margin = 1e-9 * (1.0 + p.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            if bound + margin < self.depth {
                return;
            }
        }
        self.sample(other, p);
    }

    /// Takes `p` as the deepest point if it lies farther from `other`'s
    /// surface than the deepest so far (a search that finds the surface
    /// nearer than that stops there).
    fn sample(&mut self, other: &Solid, p: P) {
        let reach = if self.at.is_some() {
            self.depth
        } else {
            f64::NEG_INFINITY
        };
        if let Some((d, _)) = distance_to_surface_beyond(other.mesh, &other.bvh, p, reach) {
            if d > self.depth || self.at.is_none() {
                self.depth = d;
                self.at = Some(p);
            }
        }
    }
}

/// Where a cell lies relative to the other solid.
#[derive(PartialEq)]
enum Place {
    Inside,
    Outside,
    /// On its surface, facing the same way.
    OnSame,
    /// On its surface, facing the other way.
    OnOpposite,
}

/// A ray direction near `n` but off any axis or diagonal a mesh's edges may
/// follow (a part's normal crosses the other part's sheet most directly).
fn skew(n: P) -> P {
    let l = norm(n);
    add(n, scale([0.031_415_9, -0.027_182_8, 0.016_180_3], l))
}

/// Classifies a point of a surface with unit normal `n` by the two points
/// `eps` to either side of it (the point itself may be rounded off a face it
/// lies on).
fn place(other: &Solid, p: P, n: P, eps: f64) -> Place {
    let test = |q: P| classify_along(other.mesh, &other.bvh, q, Some(skew(n))) == Some(true);
    let (behind, ahead) = (test(sub(p, scale(n, eps))), test(add(p, scale(n, eps))));
    match (behind, ahead) {
        (true, true) => Place::Inside,
        (false, false) => Place::Outside,
        (true, false) => Place::OnSame,
        (false, true) => Place::OnOpposite,
    }
}

/// Splits convex polygon `poly` by the plane through `o` with normal `n`.
fn split(poly: &[P], o: P, n: P, eps: f64) -> Option<(Vec<P>, Vec<P>)> {
    let s: Vec<f64> = poly.iter().map(|&p| dot(sub(p, o), n)).collect();
    let s: Vec<f64> = s
        .iter()
        .map(|&x| if x.abs() <= eps { 0.0 } else { x })
        .collect();
    if s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0) {
        return None;
    }
    let (mut neg, mut pos) = (Vec::new(), Vec::new());
    for i in 0..poly.len() {
        let j = (i + 1) % poly.len();
        let (p, q, sp, sq) = (poly[i], poly[j], s[i], s[j]);
        if sp <= 0.0 {
            neg.push(p);
        }
        if sp >= 0.0 {
            pos.push(p);
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let x = add(p, scale(sub(q, p), sp / (sp - sq)));
            neg.push(x);
            pos.push(x);
        }
    }
    Some((neg, pos))
}

/// The cells of triangle `tri` (relative to `centre`) cut by the planes of
/// the other's triangles `hits` (which meet it).
struct Cells {
    cells: Vec<Vec<P>>,
    /// The hits lying in the triangle's plane (within `eps`), relative to
    /// `centre`, with their unit normals: only on these can a cell lie on the
    /// other's surface rather than beside it.
    coplanar: Vec<([P; 3], P)>,
    /// The hits the triangle was cut along (relative, unit normals).
    planes: Vec<([P; 3], P)>,
    /// More than [`MAX_CELLS`]: some planes were not cut along, so a cell
    /// may straddle the other's surface.
    capped: bool,
}

fn cells(tri: [P; 3], other: &Solid, hits: &[u32], centre: P, eps: f64) -> Cells {
    let mut out = Cells {
        cells: vec![tri.to_vec()],
        coplanar: Vec::new(),
        planes: Vec::new(),
        capped: false,
    };
    for &h in hits {
        let c = other.corners(h).map(|p| sub(p, centre));
        let Some(n) = unit(cross(sub(c[1], c[0]), sub(c[2], c[0]))) else {
            continue;
        };
        if tri.iter().all(|&p| dot(sub(p, c[0]), n).abs() <= eps) {
            out.coplanar.push((c, n)); // no line to cut along
            continue;
        }
        if out.cells.len() >= MAX_CELLS {
            out.capped = true;
            continue;
        }
        out.planes.push((c, n));
        let mut next = Vec::with_capacity(out.cells.len() + 2);
        for poly in std::mem::take(&mut out.cells) {
            match split(&poly, c[0], n, eps) {
                Some((a, b)) => {
                    next.push(a);
                    next.push(b);
                }
                None => next.push(poly),
            }
        }
        out.cells = next;
    }
    out
}

/// Whether `m` (in the plane of `t`, unit normal `n`) lies inside triangle
/// `t` by more than `margin` from each edge.
fn strictly_inside(t: &[P; 3], n: P, m: P, margin: f64) -> bool {
    (0..3).all(|i| {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        let e = sub(b, a);
        dot(cross(e, sub(m, a)), n) > margin * norm(e)
    })
}

/// Inside or outside the other part, for a cell with an edge on the plane
/// of a hit `h` whose middle lies inside `h` (away from its edges and from
/// every other hit's plane): next to that point the other's surface is `h`
/// alone, and the cell lies wholly on one side of its plane, so the side of
/// the cell's centre `c` decides (behind an outward face is inside; `sign`
/// is -1 for an inward-oriented part). `None` if no edge of the cell shows
/// it; the caller sends a ray.
fn by_plane(cell: &[P], c: P, planes: &[([P; 3], P)], sign: f64, eps: f64) -> Option<bool> {
    // Past a few planes a ray is cheaper than the pairs of planes.
    if planes.len() > MAX_PLANES {
        return None;
    }
    for (k, (t, n)) in planes.iter().enumerate() {
        let off = |p: P| dot(sub(p, t[0]), *n);
        let side = off(c);
        if side.abs() <= 8.0 * eps {
            continue;
        }
        for i in 0..cell.len() {
            let (p, q) = (cell[i], cell[(i + 1) % cell.len()]);
            if off(p).abs() > eps || off(q).abs() > eps {
                continue;
            }
            let m = scale(add(p, q), 0.5);
            if !strictly_inside(t, *n, m, 8.0 * eps) {
                continue;
            }
            let alone = planes
                .iter()
                .enumerate()
                .all(|(j, (u, v))| j == k || dot(sub(m, u[0]), *v).abs() > 8.0 * eps);
            if alone {
                return Some(side * sign < 0.0);
            }
        }
    }
    None
}

/// Where a cell centre `c` (relative, like `coplanar`) of a face with unit
/// normal `n` lies if it is inside one of the coplanar triangles of the
/// other part by more than `eps`: on its surface, facing as that triangle
/// does relative to `n` (the parts' triangles face outward). `None` if it is
/// in none of them, or too near an edge of one to say.
fn on_coplanar(coplanar: &[([P; 3], P)], c: P, n: P, eps: f64) -> Option<Option<Place>> {
    let mut near_edge = false;
    for (t, m) in coplanar {
        let sides = [0, 1, 2].map(|i| {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let e = sub(b, a);
            dot(cross(e, sub(c, a)), *m) / norm(e).max(f64::MIN_POSITIVE)
        });
        if sides.iter().all(|&s| s > eps) {
            let facing = if dot(n, *m) > 0.0 {
                Place::OnSame
            } else {
                Place::OnOpposite
            };
            return Some(Some(facing));
        }
        near_edge |= sides.iter().all(|&s| s > -eps);
    }
    if near_edge {
        None
    } else {
        Some(None)
    }
}

fn centroid(poly: &[P]) -> P {
    let s = poly.iter().fold([0.0; 3], |s, &p| add(s, p));
    scale(s, 1.0 / poly.len() as f64)
}

/// The pieces of `x`'s surface inside or on `y`. `keep_same`: whether a face
/// of `x` on a face of `y` facing the same way is part of the intersection's
/// boundary (true for exactly one of the two sides).
/// `pairs`: (triangle of x, triangle of y, whether they meet) for every pair
/// whose boxes overlap, sorted.
fn side(
    x: &Solid,
    y: &Solid,
    pairs: &[(u32, u32, bool)],
    keep_same: bool,
    centre: P,
    eps: f64,
) -> Side {
    let mut out = Side::default();
    let Some(yroot) = y.bvh.root() else {
        return out;
    };
    // Triangles that meet y's surface: cut into cells.
    let mut hit: Vec<u32> = Vec::new();
    for run in pairs.chunk_by(|a, b| a.0 == b.0) {
        let hits: Vec<u32> = run.iter().filter(|p| p.2).map(|p| p.1).collect();
        if !hits.is_empty() {
            hit.push(run[0].0);
            cut_triangle(x, y, run[0].0, &hits, keep_same, centre, eps, &mut out);
        }
    }
    // A triangle meeting no triangle of y (the test is exact and closed)
    // lies wholly inside or outside y, and so does each connected group of
    // them (a shared edge of two cannot cross y's surface). Only those whose
    // boxes lie in y's box can be inside: a group reaching out of it is out.
    // Per triangle of x: 0 not in y's box, 1 in it, 2 met y, 3 grouped.
    let mut state = vec![0u8; x.mesh.triangles.len()];
    x.bvh
        .for_each_within(x.mesh, &yroot, |t| state[t as usize] = 1);
    for &t in &hit {
        state[t as usize] = 2;
    }
    let mut stack = Vec::new();
    // In increasing order, as the groups' pieces are summed.
    for start in 0..x.mesh.triangles.len() as u32 {
        if state[start as usize] != 1 {
            continue;
        }
        state[start as usize] = 3;
        let mut members = vec![start];
        stack.push(start);
        let mut may_be_inside = true;
        while let Some(t) = stack.pop() {
            for &u in &x.across[t as usize] {
                match state[u as usize] {
                    0 => may_be_inside = false,
                    1 => {
                        state[u as usize] = 3;
                        members.push(u);
                        stack.push(u);
                    }
                    _ => {}
                }
            }
        }
        if !may_be_inside {
            continue;
        }
        let first = x.corners(start);
        let normal = cross(sub(first[1], first[0]), sub(first[2], first[0]));
        let inside = classify_along(y.mesh, &y.bvh, centroid(&first), Some(skew(normal)));
        if inside != Some(true) {
            continue;
        }
        members.sort_unstable();
        let mut vertices: Vec<u32> = Vec::with_capacity(members.len() * 3);
        for &t in &members {
            out.add_piece(&x.corners(t).map(|p| sub(p, centre)), true);
            vertices.extend(x.mesh.triangles[t as usize]);
        }
        vertices.sort_unstable();
        vertices.dedup();
        for v in vertices {
            out.sample(y, x.mesh.positions[v as usize]);
        }
    }
    out
}

/// Triangle `t` of `x`, which meets the triangles `hits` of `y`, cut into
/// cells along their planes, each cell added to `out` where it lies in or on
/// `y`.
#[allow(clippy::too_many_arguments)]
fn cut_triangle(
    x: &Solid,
    y: &Solid,
    t: u32,
    hits: &[u32],
    keep_same: bool,
    centre: P,
    eps: f64,
    out: &mut Side,
) {
    let tri = x.corners(t);
    let Some(n) = unit(cross(sub(tri[1], tri[0]), sub(tri[2], tri[0]))) else {
        return;
    };
    let corners = tri.map(|p| sub(p, centre));
    let cut = cells(corners, y, hits, centre, eps);
    // Rays along y's normal where it meets the triangle cross y's sheets
    // most directly (a ray at a grazing angle meets many of its boxes).
    let ray = hits
        .iter()
        .find_map(|&h| {
            let c = y.corners(h);
            unit(cross(sub(c[1], c[0]), sub(c[2], c[0])))
        })
        .unwrap_or(n);
    for cell in cut.cells {
        let rel = centroid(&cell);
        let c = add(rel, centre);
        // A cell inside a face of y lying in its plane is on y's surface;
        // one in no such face meets y's surface only along its boundary:
        // its centre alone decides. Near a face's edge, or past the cap on
        // cells, the points to either side of the cell decide.
        let on = if cut.capped {
            None
        } else {
            on_coplanar(&cut.coplanar, rel, n, eps)
        };
        let place = match on {
            Some(Some(p)) => p,
            Some(None) => match (cut.coplanar.is_empty())
                .then(|| by_plane(&cell, rel, &cut.planes, y.orientation, eps))
                .flatten()
                .or_else(|| classify_along(y.mesh, &y.bvh, c, Some(skew(ray))))
            {
                Some(true) => Place::Inside,
                Some(false) => Place::Outside,
                None => place(y, c, n, eps),
            },
            None => place(y, c, n, eps),
        };
        if place == Place::Outside {
            continue;
        }
        out.add_piece(
            &cell,
            place == Place::Inside || (place == Place::OnSame && keep_same),
        );
        if place == Place::Inside {
            // Cut corners lie on y's surface: only the centre and the
            // triangle's own corners can be deepest.
            out.sample_near(y, c, hits);
            for &p in cell.iter().filter(|p| corners.contains(p)) {
                out.sample_near(y, add(p, centre), hits);
            }
        }
    }
}

/// The distinct triangle pairs `pairs` (their ends swapped with `swap`)
/// sorted, as a comparison sort would: a counting sort by the first
/// triangle (below `n`), then each short run sorted. Junctions give a pair
/// of parts some hundred thousand pairs, and this is linear in them.
fn by_first(pairs: &[(u32, u32, bool)], n: usize, swap: bool) -> Vec<(u32, u32, bool)> {
    let flip = |&(i, j, m): &(u32, u32, bool)| if swap { (j, i, m) } else { (i, j, m) };
    let mut start = vec![0usize; n + 1];
    for p in pairs {
        start[flip(p).0 as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut out = vec![(0, 0, false); pairs.len()];
    let mut next = start.clone();
    for p in pairs {
        let q = flip(p);
        out[next[q.0 as usize]] = q;
        next[q.0 as usize] += 1;
    }
    for w in start.windows(2) {
        if w[1] - w[0] > 1 {
            out[w[0]..w[1]].sort_unstable();
        }
    }
    out
}

/// The overlap of two closed solids (parts of different faults).
pub fn measure(a: &Solid, b: &Solid) -> Overlap {
    let (Some(ra), Some(rb)) = (a.bvh.root(), b.bvh.root()) else {
        return Overlap::default();
    };
    if !ra.overlaps(&rb) {
        return Overlap::default();
    }
    let lo = [0, 1, 2].map(|k| ra.min[k].max(rb.min[k]));
    let hi = [0, 1, 2].map(|k| ra.max[k].min(rb.max[k]));
    let centre = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let size = (0..3)
        .map(|k| (ra.max[k] - ra.min[k]).max(rb.max[k] - rb.min[k]))
        .fold(0.0, f64::max);
    let far = ra
        .min
        .iter()
        .chain(&ra.max)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let eps = (1e-9 * size).max(1e-12 * far);
    // Which triangles meet, once for both sides (only those are cut into
    // cells; pairs whose boxes alone overlap are not kept, nor sorted).
    let mut ab: Vec<(u32, u32, bool)> = Vec::new();
    a.bvh.overlapping_pairs(a.mesh, &b.bvh, b.mesh, |i, j| {
        if triangles_intersect(a.corners(i), b.corners(j)) {
            ab.push((i, j, true));
        }
    });
    let ab = by_first(&ab, a.mesh.triangles.len(), false);
    let ba = by_first(&ab, b.mesh.triangles.len(), true);
    // The two sides are independent: side by side, so that one large pair
    // does not hold up the check on one thread.
    let (sa, sb) = rayon::join(
        || side(a, b, &ab, true, centre, eps),
        || side(b, a, &ba, false, centre, eps),
    );
    let (da, db) = (sa.depth, sb.depth);
    let at = if da >= db { sa.at } else { sb.at }.unwrap_or(centre);
    Overlap {
        volume: ((sa.six_volume + sb.six_volume) / 6.0).max(0.0),
        depth: da.max(db),
        contact_area: (sa.area_in_or_on + sb.area_in_or_on) / 2.0,
        at,
    }
}

/// One pair found by [`overlapping_parts`]: indices into its `parts`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartOverlap {
    pub a: usize,
    pub b: usize,
    pub overlap: Overlap,
}

/// The result of [`overlapping_parts`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NetworkOverlaps {
    /// Pairs whose overlap [`exceeds`](Overlap::exceeds) the tolerance,
    /// largest volume first (ties by indices).
    pub overlaps: Vec<PartOverlap>,
    /// Parts that are not closed and so were not measured, by index.
    pub not_closed: Vec<(usize, NotClosed)>,
    /// Pairs of parts of different faults whose boxes meet: those measured.
    pub candidate_pairs: usize,
}

/// Every pair of parts of different faults (`(fault, mesh)`; the fault is
/// any id) whose overlap exceeds `tolerance` (see [`Overlap::exceeds`]).
/// Pairs whose boxes do not meet cost a box test; the rest are measured in
/// parallel, each on one thread, so the result is the same on any number.
/// Each part's tree is held only while pairs still read it ([`in_sweep`]).
pub fn overlapping_parts(parts: &[(usize, &TriMesh)], tolerance: f64) -> NetworkOverlaps {
    let boxes = part_boxes(parts);
    let pairs = candidate_pairs(parts, &boxes);
    let needs: Vec<[usize; 2]> = pairs.iter().map(|&(i, j)| [i, j]).collect();
    let lo_x: Vec<f64> = boxes.iter().map(|b| b.map_or(0.0, |b| b.min[0])).collect();
    let swept = in_sweep(
        &needs,
        &lo_x,
        |i| Prepared::new(parts[i].1, true),
        |k, held| {
            let [i, j] = needs[k];
            let solid = |p: usize| held[p].as_ref()?.solid(parts[p].1);
            let (Some(Ok(a)), Some(Ok(b))) = (solid(i), solid(j)) else {
                return None;
            };
            let overlap = measure(&a, &b);
            overlap.exceeds(tolerance).then_some(PartOverlap {
                a: i,
                b: j,
                overlap,
            })
        },
        |i, p| p.solid(parts[i].1).and_then(Result::err),
    );
    NetworkOverlaps {
        overlaps: sorted(swept.results.into_iter().flatten().collect()),
        not_closed: swept.noted,
        candidate_pairs: pairs.len(),
    }
}

/// `overlaps` largest volume first, ties by indices.
pub fn sorted(mut overlaps: Vec<PartOverlap>) -> Vec<PartOverlap> {
    overlaps.sort_by(|x, y| {
        y.overlap
            .volume
            .total_cmp(&x.overlap.volume)
            .then((x.a, x.b).cmp(&(y.a, y.b)))
    });
    overlaps
}

/// Which of `parts` [`overlapping_parts`] measures (those whose box meets
/// the box of a part of another fault).
pub fn measured_parts(parts: &[(usize, &TriMesh)]) -> Vec<bool> {
    let mut wanted = vec![false; parts.len()];
    for (i, j) in part_pairs(parts) {
        wanted[i] = true;
        wanted[j] = true;
    }
    wanted
}

/// Pairs `(i, j)`, `i < j`, of parts of different faults whose boxes meet,
/// sorted: the pairs [`overlapping_parts`] measures.
pub fn part_pairs(parts: &[(usize, &TriMesh)]) -> Vec<(usize, usize)> {
    candidate_pairs(parts, &part_boxes(parts))
}

/// Jobs run in batches of this many: enough to keep every thread busy, few
/// enough that the parts a batch adds stay a small share of those held.
const SWEEP_BATCH: usize = 64;

/// What [`in_sweep`] returns.
pub struct Swept<R, N> {
    /// Each job's result, in the jobs' order.
    pub results: Vec<R>,
    /// What `note` said of each part as it was prepared, by part index.
    pub noted: Vec<(usize, N)>,
    /// The most parts prepared at once.
    pub most_held: usize,
}

/// Runs every job (`needs[k]`: the parts job k reads) with the parts it
/// reads prepared, each part prepared once and dropped after the last job
/// that reads it: the whole network's trees are never held at once. Jobs
/// run in sweep order (by the least `lo_x` of their parts, then index), in
/// batches, each batch's preparing and jobs in parallel; every result is a
/// function of its job alone, so it is the same on any number of threads.
/// `note` records something of each part as it is prepared (a part that is
/// not closed), returned sorted by part.
pub fn in_sweep<T, R, N, Need>(
    needs: &[Need],
    lo_x: &[f64],
    prepare: impl Fn(usize) -> T + Sync,
    run: impl Fn(usize, &[Option<T>]) -> R + Sync,
    note: impl Fn(usize, &T) -> Option<N>,
) -> Swept<R, N>
where
    T: Send + Sync,
    R: Send,
    Need: AsRef<[usize]> + Sync,
{
    let n = lo_x.len();
    let first = |k: usize| {
        needs[k]
            .as_ref()
            .iter()
            .map(|&p| lo_x[p])
            .fold(f64::INFINITY, f64::min)
    };
    let mut order: Vec<usize> = (0..needs.len()).collect();
    let keys: Vec<f64> = order.iter().map(|&k| first(k)).collect();
    order.sort_by(|&x, &y| keys[x].total_cmp(&keys[y]).then(x.cmp(&y)));
    let batches: Vec<&[usize]> = order.chunks(SWEEP_BATCH).collect();
    // The last batch reading each part.
    let mut last = vec![usize::MAX; n];
    for (b, jobs) in batches.iter().enumerate() {
        for &k in *jobs {
            for &p in needs[k].as_ref() {
                last[p] = b;
            }
        }
    }
    let mut held: Vec<Option<T>> = (0..n).map(|_| None).collect();
    let (mut count, mut most_held) = (0usize, 0usize);
    let mut noted = Vec::new();
    let mut results: Vec<Option<R>> = (0..needs.len()).map(|_| None).collect();
    for (b, jobs) in batches.iter().enumerate() {
        let mut fresh: Vec<usize> = jobs
            .iter()
            .flat_map(|&k| needs[k].as_ref().iter().copied())
            .filter(|&p| held[p].is_none())
            .collect();
        fresh.sort_unstable();
        fresh.dedup();
        let made: Vec<T> = fresh.par_iter().map(|&p| prepare(p)).collect();
        for (&p, t) in fresh.iter().zip(made) {
            noted.extend(note(p, &t).map(|x| (p, x)));
            held[p] = Some(t);
        }
        count += fresh.len();
        most_held = most_held.max(count);
        let done: Vec<R> = jobs.par_iter().map(|&k| run(k, &held)).collect();
        for (&k, r) in jobs.iter().zip(done) {
            results[k] = Some(r);
        }
        for &k in *jobs {
            for &p in needs[k].as_ref() {
                if last[p] == b && held[p].take().is_some() {
                    count -= 1;
                }
            }
        }
    }
    noted.sort_by_key(|x| x.0);
    Swept {
        results: results.into_iter().flatten().collect(),
        noted,
        most_held,
    }
}

fn part_boxes(parts: &[(usize, &TriMesh)]) -> Vec<Option<Aabb>> {
    parts
        .iter()
        .map(|(_, m)| m.bounding_box().map(|(lo, hi)| Aabb { min: lo, max: hi }))
        .collect()
}

/// Pairs `(i, j)`, `i < j`, of parts of different faults whose boxes meet,
/// sorted: a sweep along x.
fn candidate_pairs(parts: &[(usize, &TriMesh)], boxes: &[Option<Aabb>]) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..parts.len()).filter(|&i| boxes[i].is_some()).collect();
    let lo_x = |i: usize| boxes[i].map_or(0.0, |b| b.min[0]);
    order.sort_by(|&i, &j| lo_x(i).total_cmp(&lo_x(j)).then(i.cmp(&j)));
    let mut pairs = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        let Some(bi) = boxes[i] else { continue };
        for &j in &order[k + 1..] {
            let Some(bj) = boxes[j] else { continue };
            if bj.min[0] > bi.max[0] {
                break;
            }
            if parts[i].0 != parts[j].0 && bi.overlaps(&bj) {
                pairs.push((i.min(j), i.max(j)));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}
