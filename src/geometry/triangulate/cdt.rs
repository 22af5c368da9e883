//! Constrained Delaunay triangulation of a cap (spade): the region to the
//! left of a set of directed boundary edges, triangulated so that no
//! triangle's circumcircle holds a point it can see. On a curved cutting
//! face (a fault's, charted in its parameters) this keeps triangles short
//! across the face, so they stay close to it; and it is unique, so the caps
//! made on one face from either side are the same triangles.

use std::collections::VecDeque;

use crate::geometry::FastSet as HashSet;

use spade::handles::FixedFaceHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// Triangles (counter-clockwise, over indices into `points`) of the region
/// left of `edges`, or `None` if the edges cross each other, repeat a point,
/// or do not bound a region consistently (the caller then falls back to ear
/// clipping).
pub(crate) fn region(points: &[[f64; 2]], edges: &[(u32, u32)]) -> Option<Vec<[u32; 3]>> {
    let vertices: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let constraints: Vec<[usize; 2]> = edges
        .iter()
        .map(|&(a, b)| [a as usize, b as usize])
        .collect();
    let mut conflict = false;
    let cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, constraints, |_| {
            conflict = true
        })
        .ok()?;
    if conflict || cdt.num_vertices() != points.len() || cdt.num_constraints() != edges.len() {
        return None;
    }
    let directed: HashSet<(u32, u32)> = edges.iter().copied().collect();
    let mut inside = vec![0u8; cdt.num_all_faces()];
    let mut queue: VecDeque<FixedFaceHandle<spade::handles::InnerTag>> = VecDeque::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if !e.is_constraint_edge() {
                continue;
            }
            let (a, b) = (e.from().fix().index() as u32, e.to().fix().index() as u32);
            // The face lies left of its own edges: inside if that is one of
            // ours in the same direction.
            let mark = if directed.contains(&(a, b)) { 1 } else { 2 };
            let slot = &mut inside[f.fix().index()];
            if *slot != 0 && *slot != mark {
                return None;
            }
            *slot = mark;
            if mark == 1 {
                queue.push_back(f.fix());
            }
        }
    }
    while let Some(f) = queue.pop_front() {
        for e in cdt.face(f).adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            // Reaching the outer face: the edges do not close a region.
            let g = e.rev().face().as_inner()?;
            match inside[g.fix().index()] {
                0 => {
                    inside[g.fix().index()] = 1;
                    queue.push_back(g.fix());
                }
                2 => return None,
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    for f in cdt.inner_faces() {
        if inside[f.fix().index()] == 1 {
            out.push(f.vertices().map(|v| v.fix().index() as u32));
        }
    }
    out.sort_unstable();
    Some(out)
}

/// The constrained Delaunay triangulation of the region left of `edges`
/// over the points they use, if it exists and uses no forbidden edge.
pub(super) fn delaunay_region(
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
    let tris = region(&sub, &sub_edges)?;
    let tris: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|v| used[v as usize])).collect();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let blocked = tris
        .iter()
        .any(|t| (0..3).any(|k| forbidden.binary_search(&key(t[k], t[(k + 1) % 3])).is_ok()));
    (!blocked).then_some(tris)
}
