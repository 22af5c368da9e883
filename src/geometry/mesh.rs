//! Triangle meshes: the tessellated form of surfaces and bodies.
//!
//! Positions are f64 in model coordinates; the glTF writer subtracts the model
//! origin before narrowing to f32. Triangles are counter-clockwise seen from the
//! side their normal points to; for a closed body that is outward.

use super::vec3::{cross, dot, norm, norm2, sub};

/// An indexed triangle mesh with one normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f64; 3]>,
    /// Unit normals, one per position.
    pub normals: Vec<[f64; 3]>,
    /// Counter-clockwise vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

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
    /// The corner positions of triangle `t`.
    #[inline]
    pub fn corners(&self, t: u32) -> [[f64; 3]; 3] {
        self.triangles[t as usize].map(|v| self.positions[v as usize])
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.area_and_volume().0
    }

    /// Signed enclosed volume by the divergence theorem: positive for a closed
    /// mesh whose triangles wind counter-clockwise seen from outside. Measured
    /// from the bounding box centre, so that world coordinates (x ~ 4e5,
    /// y ~ 2.5e6) do not cancel the digits that matter. Meaningless (it
    /// depends on the reference point) unless the mesh is closed.
    pub fn volume(&self) -> f64 {
        self.area_and_volume().1
    }

    /// [`area`](Self::area) and [`volume`](Self::volume) in one pass. Each
    /// triangle contributes |g| / 2 and (a - centre) . g / 6, where
    /// g = (b - a) x (c - a); differences of nearby world coordinates are
    /// exact, so both stay precise far from the origin.
    pub fn area_and_volume(&self) -> (f64, f64) {
        let Some((lo, hi)) = self.bounding_box() else {
            return (0.0, 0.0);
        };
        let centre = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let (mut twice_area, mut six_volume) = (0.0, 0.0);
        for t in self.valid_triangles() {
            let [a, b, c] = t.map(|v| self.positions[v as usize]);
            let g = cross(sub(b, a), sub(c, a));
            twice_area += norm(g);
            six_volume += dot(sub(a, centre), g);
        }
        (twice_area / 2.0, six_volume / 6.0)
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
    /// strips get their own normals. Sorting, O(n log n).
    pub fn topology_welded(&self) -> Topology {
        let key = |v: u32| self.positions[v as usize].map(|x| (x + 0.0).to_bits());
        let mut order: Vec<u32> = (0..self.positions.len() as u32).collect();
        order.sort_unstable_by_key(|&v| (key(v), v));
        let mut ids = vec![0; self.positions.len()];
        for run in order.chunk_by(|&a, &b| key(a) == key(b)) {
            for &v in run {
                ids[v as usize] = run[0];
            }
        }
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

/// Fills the edge counts of `topo` from the triangles' directed edges
/// (sorted, so O(n log n) and independent of any hashing).
fn count_edges(tris: &[[u32; 3]], topo: &mut Topology) {
    // (lo, hi, traversed lo -> hi) per directed edge.
    let mut edges: Vec<(u32, u32, bool)> = tris
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b), a < b))
        .collect();
    edges.sort_unstable();
    for uses in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        topo.edges += 1;
        let forward = uses.iter().filter(|e| e.2).count();
        match uses.len() {
            1 => topo.boundary_edges += 1,
            2 if forward != 1 => topo.inconsistent_edges += 1,
            2 => {}
            _ => topo.non_manifold_edges += 1,
        }
    }
}

/// (vertices used, pinched vertices). A vertex's fan is a single disk (or
/// half-disk) when its triangles are connected through the edges they share
/// at that vertex; here, when the neighbours joined by each triangle's
/// opposite edge form one group. Sorted by vertex, O(n log n).
fn fan_report(tris: &[[u32; 3]]) -> (usize, usize) {
    // (vertex, the opposite edge of one of its triangles).
    let mut corners: Vec<(u32, u32, u32)> = tris
        .iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .flat_map(|t| [(t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])])
        .collect();
    corners.sort_unstable();
    let (mut used, mut pinched) = (0, 0);
    let (mut nodes, mut parent) = (Vec::new(), Vec::new());
    for fan in corners.chunk_by(|x, y| x.0 == y.0) {
        used += 1;
        if fan_components(fan, &mut nodes, &mut parent) > 1 {
            pinched += 1;
        }
    }
    (used, pinched)
}

/// Number of connected groups among a fan's neighbour vertices, joined by the
/// opposite edges of the fan's triangles (a tiny union-find in reused buffers).
fn fan_components(fan: &[(u32, u32, u32)], nodes: &mut Vec<u32>, parent: &mut Vec<usize>) -> usize {
    nodes.clear();
    nodes.extend(fan.iter().flat_map(|&(_, a, b)| [a, b]));
    nodes.sort_unstable();
    nodes.dedup();
    parent.clear();
    parent.extend(0..nodes.len());
    fn root(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let slot = |v: u32| nodes.binary_search(&v).unwrap_or(0);
    let mut groups = nodes.len();
    for &(_, a, b) in fan {
        let (ra, rb) = (root(parent, slot(a)), root(parent, slot(b)));
        if ra != rb {
            parent[ra] = rb;
            groups -= 1;
        }
    }
    groups
}

/// Vertex classes by exact key: `class[v]` is the smallest index `u` with
/// `key(u) == key(v)`. One hash lookup per vertex rather than a sort of all
/// of them; the map is only looked into, never iterated, so the classes are
/// the same on every run.
pub fn first_with_key<K: std::hash::Hash + Eq>(n: usize, key: impl Fn(usize) -> K) -> Vec<u32> {
    let mut first: super::FastMap<K, u32> =
        super::FastMap::with_capacity_and_hasher(n, Default::default());
    (0..n)
        .map(|v| *first.entry(key(v)).or_insert(v as u32))
        .collect()
}

/// The undirected edges `(lo, hi, triangle, which edge)` of `triangles`,
/// their vertices read as `id(v)` (each below `n`), edges whose two ends are
/// one id left out, in increasing order. A counting sort by `lo` and a sort
/// of each (short) bucket: linear in the triangles, where sorting all the
/// edges costs n log n (it was most of the f32 weld check and of a solid's
/// neighbours).
pub fn sorted_edges(
    triangles: &[[u32; 3]],
    n: usize,
    id: impl Fn(u32) -> u32,
) -> Vec<(u32, u32, u32, u8)> {
    let ends = |t: &[u32; 3], e: usize| {
        let (a, b) = (id(t[e]), id(t[(e + 1) % 3]));
        (a.min(b), a.max(b))
    };
    let mut start = vec![0usize; n + 1];
    for t in triangles {
        for e in 0..3 {
            let (lo, hi) = ends(t, e);
            if lo != hi {
                start[lo as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut out = vec![(0, 0, 0, 0); start[n]];
    let mut next = start.clone();
    for (k, t) in triangles.iter().enumerate() {
        for e in 0..3 {
            let (lo, hi) = ends(t, e);
            if lo != hi {
                out[next[lo as usize]] = (lo, hi, k as u32, e as u8);
                next[lo as usize] += 1;
            }
        }
    }
    for w in start.windows(2) {
        if w[1] - w[0] > 1 {
            out[w[0]..w[1]].sort_unstable();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorted_edges_are_those_of_a_full_sort() {
        // A strip of quads, each vertex twice (a rim copy), one degenerate
        // triangle whose two ends weld to one id.
        let n = 40u32;
        let mut triangles = Vec::new();
        for i in 0..n / 2 - 1 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            triangles.push([a, b, c]);
            triangles.push([c, b, d + n]);
        }
        triangles.push([0, n, 1]);
        let id = |v: u32| v % n;
        let mut expected = Vec::new();
        for (k, t) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (id(t[e]), id(t[(e + 1) % 3]));
                if a != b {
                    expected.push((a.min(b), a.max(b), k as u32, e as u8));
                }
            }
        }
        expected.sort_unstable();
        assert_eq!(sorted_edges(&triangles, 2 * n as usize, id), expected);
    }

    #[test]
    fn each_vertex_class_is_its_first_equal() {
        let keys = [5, 3, 5, 7, 3, 5];
        assert_eq!(
            first_with_key(keys.len(), |v| keys[v]),
            vec![0, 1, 0, 3, 1, 0]
        );
    }
}
