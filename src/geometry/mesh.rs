//! Triangle meshes: the tessellated form of surfaces and bodies.
//!
//! Positions are f64 in model coordinates; the glTF writer subtracts the model
//! origin before narrowing to f32. Triangles are counter-clockwise seen from the
//! side their normal points to; for a closed body that is outward.

/// An indexed triangle mesh with one normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f64; 3]>,
    /// Unit normals, one per position.
    pub normals: Vec<[f64; 3]>,
    /// Counter-clockwise vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

use std::collections::HashMap;

/// How a mesh's edges and vertices are connected: the facts behind "closed,
/// consistently oriented 2-manifold". Counts, not booleans, so a failing test
/// or a diagnostic can say how bad it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Topology {
    /// Distinct vertices used by triangles (after welding, if welded).
    pub vertices: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    pub triangles: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges used by two triangles that traverse it in the same direction.
    pub inconsistent_edges: usize,
    /// Triangles with a repeated vertex or (numerically) zero area.
    pub degenerate_triangles: usize,
    /// Vertices whose triangle fan is not a single disk (or half-disk).
    pub pinched_vertices: usize,
}

impl Topology {
    /// A 2-manifold, possibly with boundary, with one consistent orientation.
    pub fn is_oriented_manifold(&self) -> bool {
        self.non_manifold_edges == 0
            && self.inconsistent_edges == 0
            && self.degenerate_triangles == 0
            && self.pinched_vertices == 0
    }

    /// A closed, consistently oriented 2-manifold: what every body must be.
    pub fn is_closed_manifold(&self) -> bool {
        self.triangles > 0 && self.boundary_edges == 0 && self.is_oriented_manifold()
    }

    /// V - E + F (2 for a closed surface of genus 0, 1 for a disk).
    pub fn euler_characteristic(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.triangles as i64
    }
}

/// Triangles whose doubled area is at most this fraction of the squared bounding
/// box diagonal count as degenerate (relative, so world coordinates work).
const DEGENERATE_REL: f64 = 1e-24;

impl TriMesh {
    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.triangle_cross_products().map(|c| norm(c) / 2.0).sum()
    }

    /// Signed enclosed volume by the divergence theorem: positive for a closed
    /// mesh whose triangles wind counter-clockwise seen from outside. Measured
    /// from the bounding box centre, so that world coordinates (x ~ 4e5,
    /// y ~ 2.5e6) do not cancel the digits that matter.
    pub fn volume(&self) -> f64 {
        let Some((lo, hi)) = self.bounding_box() else {
            return 0.0;
        };
        let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let rel = |v: u32| {
            let p = self.positions[v as usize];
            [p[0] - c[0], p[1] - c[1], p[2] - c[2]]
        };
        let six_v: f64 = self
            .valid_triangles()
            .map(|t| dot(rel(t[0]), cross(rel(t[1]), rel(t[2]))))
            .sum();
        six_v / 6.0
    }

    /// Axis-aligned bounding box `(min, max)` of the positions; `None` if empty.
    pub fn bounding_box(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), p| {
            (
                [0, 1, 2].map(|k| lo[k].min(p[k])),
                [0, 1, 2].map(|k| hi[k].max(p[k])),
            )
        }))
    }

    /// Connectivity by exact vertex index. Vertices at the same position but
    /// with different indices are different vertices here.
    pub fn topology(&self) -> Topology {
        let ids: Vec<u32> = (0..self.positions.len() as u32).collect();
        self.topology_with(&ids)
    }

    /// Connectivity after welding vertices whose positions are bit-identical
    /// (with -0.0 == 0.0). This is not welding by distance: it only joins
    /// copies, such as the rim vertices a body duplicates so that its rim
    /// strips get their own normals.
    pub fn topology_welded(&self) -> Topology {
        let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(self.positions.len());
        let ids: Vec<u32> = (0..self.positions.len() as u32)
            .map(|v| {
                let key = self.positions[v as usize].map(|x| (x + 0.0).to_bits());
                *first.entry(key).or_insert(v)
            })
            .collect();
        self.topology_with(&ids)
    }

    /// `topology()` by index: every undirected edge shared by exactly two
    /// triangles in opposite directions, nothing degenerate, no pinched vertex.
    pub fn is_closed_manifold(&self) -> bool {
        self.topology().is_closed_manifold()
    }

    /// Connectivity where vertex `v` counts as vertex `ids[v]`.
    fn topology_with(&self, ids: &[u32]) -> Topology {
        let tris: Vec<[u32; 3]> = self
            .valid_triangles()
            .map(|t| t.map(|v| ids[v as usize]))
            .collect();
        let mut topo = Topology {
            triangles: self.triangles.len(),
            degenerate_triangles: self.degenerate_count(&tris)
                + (self.triangles.len() - tris.len()),
            ..Topology::default()
        };
        count_edges(&tris, &mut topo);
        let (used, pinched) = fan_report(&tris);
        topo.vertices = used;
        topo.pinched_vertices = pinched;
        topo
    }

    /// Triangles with a repeated (welded) index or negligible area.
    fn degenerate_count(&self, tris: &[[u32; 3]]) -> usize {
        let diag2 = self.bounding_box().map_or(0.0, |(lo, hi)| {
            norm2([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]])
        });
        tris.iter()
            .filter(|t| {
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || {
                    let a2 = norm2(self.cross_of([t[0], t[1], t[2]]));
                    a2.is_nan() || a2 <= DEGENERATE_REL * diag2 * diag2
                }
            })
            .count()
    }

    /// Triangles whose indices are all in range (others count as degenerate).
    fn valid_triangles(&self) -> impl Iterator<Item = &[u32; 3]> + '_ {
        let n = self.positions.len();
        self.triangles
            .iter()
            .filter(move |t| t.iter().all(|&v| (v as usize) < n))
    }

    /// (b - a) x (c - a) for every valid triangle: twice its area along its normal.
    pub fn triangle_cross_products(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.valid_triangles().map(|t| self.cross_of(*t))
    }

    fn cross_of(&self, t: [u32; 3]) -> [f64; 3] {
        let [a, b, c] = t.map(|v| self.positions[v as usize]);
        cross(sub(b, a), sub(c, a))
    }
}

/// Fills the edge counts of `topo` from the triangles' directed edges.
fn count_edges(tris: &[[u32; 3]], topo: &mut Topology) {
    // (forward uses, backward uses) per undirected edge (lo, hi).
    let mut uses: HashMap<(u32, u32), (u32, u32)> = HashMap::with_capacity(tris.len() * 2);
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let e = uses.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    topo.edges = uses.len();
    for &(f, b) in uses.values() {
        match f + b {
            1 => topo.boundary_edges += 1,
            2 if f != 1 => topo.inconsistent_edges += 1,
            2 => {}
            _ => topo.non_manifold_edges += 1,
        }
    }
}

/// (vertices used, pinched vertices). A vertex's fan is a single disk when its
/// triangles are connected through the edges they share at that vertex; here,
/// when the neighbours joined by each triangle's opposite edge form one group.
fn fan_report(tris: &[[u32; 3]]) -> (usize, usize) {
    let mut fans: HashMap<u32, Vec<(u32, u32)>> = HashMap::new();
    for t in tris.iter().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) {
        for k in 0..3 {
            fans.entry(t[k])
                .or_default()
                .push((t[(k + 1) % 3], t[(k + 2) % 3]));
        }
    }
    let pinched = fans.values().filter(|fan| fan_components(fan) > 1).count();
    (fans.len(), pinched)
}

/// Number of connected groups among a fan's neighbour vertices, joined by the
/// opposite edges `(a, b)` of the fan's triangles (a tiny union-find).
fn fan_components(fan: &[(u32, u32)]) -> usize {
    let mut nodes: Vec<u32> = fan.iter().flat_map(|&(a, b)| [a, b]).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let mut parent: Vec<usize> = (0..nodes.len()).collect();
    fn root(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let slot = |v: u32| nodes.binary_search(&v).unwrap_or(0);
    let mut groups = nodes.len();
    for &(a, b) in fan {
        let (ra, rb) = (root(&mut parent, slot(a)), root(&mut parent, slot(b)));
        if ra != rb {
            parent[ra] = rb;
            groups -= 1;
        }
    }
    groups
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn norm2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    norm2(a).sqrt()
}
