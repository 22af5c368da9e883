//! What a glTF reader sees of a mesh: positions relative to an origin,
//! narrowed to f32 and welded where they became equal. Two vertices a few
//! nanometres apart in f64 are one vertex in f32 at world coordinates, so a
//! body closed in f64 can come out with zero-area triangles and edges shared
//! by three or more triangles. [`f32_report`] says where; [`repair_for_f32`]
//! changes the f64 mesh so that its f32 form is closed again.

use super::mesh::{first_with_key, sorted_edges, TriMesh};

/// A position relative to `origin`, narrowed to f32 (as the glTF writer does).
pub fn narrow(p: [f64; 3], origin: [f64; 3]) -> [f32; 3] {
    [0, 1, 2].map(|k| (p[k] - origin[k]) as f32)
}

/// An edge of the welded f32 mesh not shared by exactly two triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct BadEdge {
    /// Its two ends, in model coordinates (the f64 position of the first
    /// vertex of each weld class).
    pub ends: [[f64; 3]; 2],
    /// How many triangles use it (1: a hole; 3 or more: a fin or pinch).
    pub triangles: usize,
}

/// A triangle that has no area once its corners are f32 and welded.
#[derive(Clone, Debug, PartialEq)]
pub struct ZeroArea {
    pub triangle: u32,
    /// Its first corner, in model coordinates.
    pub at: [f64; 3],
}

/// The f32 welded mesh's defects, in triangle and edge order (deterministic).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeldReport {
    /// Distinct f32 positions used by triangles.
    pub vertices: usize,
    pub bad_edges: Vec<BadEdge>,
    pub zero_area: Vec<ZeroArea>,
}

impl WeldReport {
    /// Every edge shared by exactly two triangles and no zero-area triangle:
    /// what every body must be in the glb.
    pub fn is_closed_manifold(&self) -> bool {
        self.bad_edges.is_empty() && self.zero_area.is_empty()
    }
}

/// Weld classes: `class[v]` is the smallest index whose f32 position equals
/// vertex `v`'s (with -0.0 == 0.0).
pub fn weld_classes(mesh: &TriMesh, origin: [f64; 3]) -> Vec<u32> {
    first_with_key(mesh.positions.len(), |v| {
        narrow(mesh.positions[v], origin).map(|x| (x + 0.0).to_bits())
    })
}

/// Twice the area vector of a triangle of f32 corners, computed in f64 (the
/// differences and products of f32 values are exact there, so collinear f32
/// corners give exactly zero).
fn f32_cross(t: [[f32; 3]; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|p| p.map(f64::from));
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// Whether triangle `t` has no area in f32 after welding by `class`.
fn is_zero_area(mesh: &TriMesh, origin: [f64; 3], class: &[u32], t: [u32; 3]) -> bool {
    let w = t.map(|v| class[v as usize]);
    w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || {
        let g = f32_cross(t.map(|v| narrow(mesh.positions[v as usize], origin)));
        g == [0.0; 3]
    }
}

/// Sorted undirected welded edges `(lo, hi, triangle, which edge)`,
/// repeated vertices left out.
fn welded_edges(mesh: &TriMesh, class: &[u32]) -> Vec<(u32, u32, u32, u8)> {
    sorted_edges(&mesh.triangles, mesh.positions.len(), |v| class[v as usize])
}

/// The defects of `mesh` as a glTF reader sees it with positions relative to
/// `origin`. Triangles with an out-of-range index are reported as zero-area.
pub fn f32_report(mesh: &TriMesh, origin: [f64; 3]) -> WeldReport {
    let n = mesh.positions.len();
    let valid = |t: &[u32; 3]| t.iter().all(|&v| (v as usize) < n);
    let class = weld_classes(mesh, origin);
    let mut report = WeldReport::default();
    // Which weld classes the triangles use.
    let mut used = vec![false; n];
    for (i, t) in mesh.triangles.iter().enumerate() {
        if !valid(t) {
            let at = mesh.positions.first().copied().unwrap_or_default();
            report.zero_area.push(ZeroArea {
                triangle: i as u32,
                at,
            });
            continue;
        }
        for v in t {
            used[class[*v as usize] as usize] = true;
        }
        if is_zero_area(mesh, origin, &class, *t) {
            let at = mesh.positions[t[0] as usize];
            report.zero_area.push(ZeroArea {
                triangle: i as u32,
                at,
            });
        }
    }
    report.vertices = used.iter().filter(|&&u| u).count();
    // Triangles with an out-of-range index are left out of the edges (a
    // copy of the mesh only then).
    let checked = if mesh.triangles.iter().all(valid) {
        std::borrow::Cow::Borrowed(mesh)
    } else {
        let mut m = mesh.clone();
        m.triangles.retain(valid);
        std::borrow::Cow::Owned(m)
    };
    for uses in welded_edges(&checked, &class).chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        if uses.len() != 2 {
            report.bad_edges.push(BadEdge {
                ends: [uses[0].0, uses[0].1].map(|v| mesh.positions[v as usize]),
                triangles: uses.len(),
            });
        }
    }
    report
}

/// Most rounds of [`repair_for_f32`]: each splits the neighbours of the
/// needles found; a needle made by a split is fixed in the next round.
const REPAIR_ROUNDS: usize = 8;

/// `mesh` changed, in f64, so that its f32 form (relative to `origin`)
/// loses no closedness: every weld class is moved to one f64 position (its
/// first vertex's; indices stay, so each copy keeps its normal), triangles
/// with two corners in one class are dropped (their two other edges then
/// pair up), and a triangle whose three distinct corners are collinear in
/// f32 (a needle) is dropped after the triangle across its longest edge is
/// split at the middle corner. Edges that were shared by exactly two
/// triangles stay so; a mesh closed in f64 comes out closed in f32 unless a
/// needle's neighbour is itself a needle more than [`REPAIR_ROUNDS`] deep.
pub fn repair_for_f32(mesh: &TriMesh, origin: [f64; 3]) -> TriMesh {
    let n = mesh.positions.len();
    let mut out = mesh.clone();
    out.triangles
        .retain(|t| t.iter().all(|&v| (v as usize) < n));
    let class = weld_classes(mesh, origin);
    for (p, &c) in out.positions.iter_mut().zip(&class) {
        *p = mesh.positions[c as usize];
    }
    let same = |t: &[u32; 3]| {
        let w = t.map(|v| class[v as usize]);
        w[0] == w[1] || w[1] == w[2] || w[0] == w[2]
    };
    out.triangles.retain(|t| !same(t));
    for _ in 0..REPAIR_ROUNDS {
        if !split_needles(&mut out, origin, &class) {
            break;
        }
    }
    out
}

/// One round of needle removal; whether anything changed.
fn split_needles(mesh: &mut TriMesh, origin: [f64; 3], class: &[u32]) -> bool {
    let needles: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&i| is_zero_area(mesh, origin, class, mesh.triangles[i]))
        .collect();
    if needles.is_empty() {
        return false;
    }
    let edges = welded_edges(mesh, class);
    let mut gone = vec![false; mesh.triangles.len()];
    let mut added: Vec<[u32; 3]> = Vec::new();
    for &i in &needles {
        if gone[i] {
            continue;
        }
        let t = mesh.triangles[i];
        let p = t.map(|v| mesh.positions[v as usize]);
        let len2 = |a: usize, b: usize| (0..3).map(|k| (p[a][k] - p[b][k]).powi(2)).sum::<f64>();
        // The corner opposite the longest edge lies between its ends.
        let m = (0..3)
            .max_by(|&x, &y| {
                let (ex, ey) = (
                    len2((x + 1) % 3, (x + 2) % 3),
                    len2((y + 1) % 3, (y + 2) % 3),
                );
                ex.total_cmp(&ey)
            })
            .unwrap_or(0);
        let (a, c, b) = (t[(m + 1) % 3], t[(m + 2) % 3], t[m]);
        let (wa, wc) = (class[a as usize], class[c as usize]);
        let key = (wa.min(wc), wa.max(wc));
        let start = edges.partition_point(|e| (e.0, e.1) < key);
        let across = edges[start..]
            .iter()
            .take_while(|e| (e.0, e.1) == key)
            .map(|e| e.2 as usize)
            .find(|&j| j != i && !gone[j]);
        let Some(j) = across else { continue };
        let o = mesh.triangles[j];
        // The neighbour runs c -> a; its third corner x.
        let Some(k) =
            (0..3).find(|&k| class[o[k] as usize] == wc && class[o[(k + 1) % 3] as usize] == wa)
        else {
            continue;
        };
        let (oc, oa, x) = (o[k], o[(k + 1) % 3], o[(k + 2) % 3]);
        gone[i] = true;
        gone[j] = true;
        added.push([oc, b, x]);
        added.push([b, oa, x]);
    }
    let mut kept: Vec<[u32; 3]> = (0..mesh.triangles.len())
        .filter(|&i| !gone[i])
        .map(|i| mesh.triangles[i])
        .collect();
    let changed = !added.is_empty();
    kept.extend(added);
    mesh.triangles = kept;
    changed
}
