//! Polygon triangulation for caps: the region of a plane (or of a curved
//! face's 2-D chart) bounded by directed cut segments, turned into
//! triangles by one entry point, [`triangulate`].
//!
//! The segments form loops (several, nested, possibly touching at vertices)
//! that bound the cap. The cap is the constrained Delaunay triangulation of
//! the region they bound ([`cdt`], spade) unless that would use an edge
//! along which the body touches the plane from inside (a seam). Otherwise
//! the loops are traced so that touching loops are separated wherever the
//! region they bound is ([`loops`]); the loops winding counter-clockwise
//! become outer boundaries and the clockwise ones holes, each hole is
//! bridged into the smallest outer boundary that contains it, and the
//! resulting polygons are ear-clipped ([`ear`]), preferring ears that are
//! not nearly flat and whose diagonal passes no point nearly (so no sliver
//! is left for last), and never taking a seam as a diagonal. Slivers are then
//! flipped away and, on a curved face, the triangles flipped toward Delaunay
//! ([`flips`]). Every decision is an exact orientation or incircle sign.

mod cdt;
mod ear;
mod flips;
mod loops;

use cdt::delaunay_region;
use ear::Polygon;
use flips::{delaunay_flips, flip_slivers};
use loops::{contains, trace_loops, twice_area};

/// Why a cut could not be capped (see
/// `clip::ClipError` for the meaning).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapError {
    /// This many cut points have more segments arriving than leaving or the
    /// reverse.
    Open(usize),
    StrayHole,
}

/// A triangulated cap: its distinct points (in lexicographic order) and
/// counter-clockwise triangles over them.
pub(crate) struct Cap {
    pub points: Vec<[f64; 2]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Triangulates the region bounded by `rim` (directed edges with the region on
/// their left), returning triangles over the distinct rim points. No diagonal
/// runs along a seam (an edge of the body lying in the plane) unless it must.
///
/// The region is given the constrained Delaunay triangulation
/// ([`cdt`]) when that uses no forbidden edge: well-shaped triangles
/// even where the cut runs straight through many points (a plane through a
/// planar fault), and on a curved cutting face short triangles across it.
/// Otherwise it is ear-clipped, slivers flipped, and on a `curved` face
/// (`delaunay`) improved toward Delaunay by bounded flips.
pub(crate) fn triangulate(
    rim: &[[[f64; 2]; 2]],
    seams: &[[[f64; 2]; 2]],
    delaunay: bool,
) -> Result<Cap, CapError> {
    let (points, ends) = distinct_points(rim);
    let (mut edges, mut forbidden) = net_edges(&ends);
    if edges.is_empty() {
        return Ok(Cap {
            points,
            triangles: Vec::new(),
        });
    }
    edges.sort_unstable();
    let mut degree = vec![0i64; points.len()];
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
    let triangles = match delaunay_region(&points, &edges, &forbidden) {
        Some(t) => t,
        None => ear_clipped(&points, &edges, &forbidden, delaunay)?,
    };
    Ok(Cap { points, triangles })
}

/// The rim's distinct points in lexicographic order, and the point of each
/// segment end (`2 e` the start of segment `e`, `2 e + 1` its end).
fn distinct_points(rim: &[[[f64; 2]; 2]]) -> (Vec<[f64; 2]>, Vec<u32>) {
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
    (points, ends)
}

/// An edge between two of a cap's points, by index.
type Edge = (u32, u32);

/// Net directed edges between the segments' end points: opposite copies of
/// an edge cancel, and an edge that cancelled is a seam (forbidden as a
/// diagonal), as the body touches the plane along it.
fn net_edges(ends: &[u32]) -> (Vec<Edge>, Vec<Edge>) {
    let mut und: Vec<(u32, u32, i32)> = Vec::with_capacity(ends.len() / 2);
    for e in 0..ends.len() / 2 {
        let (p, q) = (ends[2 * e], ends[2 * e + 1]);
        match p.cmp(&q) {
            std::cmp::Ordering::Less => und.push((p, q, 1)),
            std::cmp::Ordering::Greater => und.push((q, p, -1)),
            std::cmp::Ordering::Equal => {}
        }
    }
    und.sort_unstable();
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(und.len());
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
    (edges, forbidden)
}

/// The fallback where the constrained Delaunay triangulation fails or would
/// use a seam: the loops traced, each hole given to the smallest outer loop
/// around it, each polygon ear-clipped and its slivers flipped (and, with
/// `delaunay`, flipped toward Delaunay).
fn ear_clipped(
    points: &[[f64; 2]],
    edges: &[(u32, u32)],
    forbidden: &[(u32, u32)],
    delaunay: bool,
) -> Result<Vec<[u32; 3]>, CapError> {
    let mut outers: Vec<(Vec<u32>, f64)> = Vec::new();
    let mut holes: Vec<Vec<u32>> = Vec::new();
    for l in trace_loops(points, edges) {
        let area = twice_area(points, &l);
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
            .filter(|(_, (o, _))| contains(points, o, hole))
            .min_by(|x, y| x.1 .1.total_cmp(&y.1 .1))
            .map(|(k, _)| k)
            .ok_or(CapError::StrayHole)?;
        owned[owner].push(h);
    }
    let mut triangles = Vec::new();
    for (k, (outer, _)) in outers.iter().enumerate() {
        let hs: Vec<&[u32]> = owned[k].iter().map(|&h| holes[h].as_slice()).collect();
        let mut poly = Polygon::new(points, forbidden, outer, &hs);
        let first = triangles.len();
        poly.clip_ears(&mut triangles);
        flip_slivers(points, forbidden, &mut triangles[first..]);
        if delaunay {
            delaunay_flips(points, forbidden, &mut triangles[first..]);
        }
    }
    Ok(triangles)
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

fn cmp_uv(a: [f64; 2], b: [f64; 2]) -> std::cmp::Ordering {
    a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]))
}

/// For `a`, `b` collinear with `o`: whether `o -> a` and `o -> b` point the same way.
fn same_direction(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    (0..2).all(|k| (a[k] > o[k]) == (b[k] > o[k]) && (a[k] < o[k]) == (b[k] < o[k]))
}
