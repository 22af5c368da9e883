//! Fault bodies: equation 2 of the NURBS paper, f = S_u ∪ S_d ∪ S_c.
//!
//! A fault of thickness t is the zone between two offsets of its mid-surface
//! S: the upper sheet S_u = p + (t/2) n and the lower sheet S_d = p - (t/2) n,
//! both taken at the same samples p of the same parameter grid, closed by S_c,
//! four strips along the grid's boundary that join the rims of S_u and S_d.
//!
//! # Triangulation
//! Grid cell (i, j) has corners a = (i, j), b = (i+1, j), c = (i+1, j+1),
//! d = (i, j+1). It is split along its shorter diagonal, measured on the
//! mid-surface so that both sheets use the same split (which is what lets the
//! fold test compare an offset triangle with its mid-surface triangle); on a
//! tie, the diagonal through the quad's lowest vertex index (a-c). Strip quads
//! follow the same rule on their own positions. The result depends only on
//! the numbers in the grid.
//!
//! # Rim vertices
//! The strips' vertices are copies of the sheets' rim vertices (bit-identical
//! positions) with the strip's own normals, so the rim renders sharp. The body
//! is therefore a closed 2-manifold once copies are joined:
//! [`TriMesh::topology_welded`] checks exactly that (by exact position
//! equality, never by distance), while [`TriMesh::topology`] by index sees the
//! three pieces (two sheets, one strip ring) each with a boundary.
//!
//! # Orientation
//! Triangles wind counter-clockwise seen from outside: the upper sheet faces
//! +n, the lower -n, whichever way the grid's normals point relative to its
//! parameter directions. That is decided from the mid-surface (do the grid
//! normals agree with the cells' winding?), and only if that is undecidable
//! (e.g. a fully collapsed grid) by the sign of the volume. Where the offset
//! folds over (t/2 above the local radius of curvature) some offset triangles
//! face inward; they are kept, but reported as [`Fold`]s, never hidden.

use std::fmt;

use super::mesh::{cross, dot, norm, norm2, sub, TriMesh};
use super::sampled::SurfaceGrid;

/// Which offset sheet of a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sheet {
    /// S_u = p + (t/2) n.
    Upper,
    /// S_d = p - (t/2) n.
    Lower,
}

/// A connected patch of grid cells where an offset sheet folds over: its
/// triangles face the opposite way to the mid-surface's. The build stage turns
/// each into warning W0601, naming the fault and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fold {
    pub sheet: Sheet,
    /// First and last grid sample index along u (inclusive) touched by the
    /// folded cells: cells `i0..i1` span samples `i0..=i1`.
    pub u_range: [usize; 2],
    /// The same along v.
    pub v_range: [usize; 2],
    /// Number of inverted triangles in the patch.
    pub count: usize,
}

/// What the manifest reports per body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyStats {
    pub triangles: usize,
    pub vertices: usize,
    /// Total area of the mesh (both sheets and strips for a body).
    pub area: f64,
    /// Enclosed volume; 0 for an open surface (thickness 0).
    pub volume: f64,
    /// `(min, max)` corners.
    pub bbox: ([f64; 3], [f64; 3]),
}

/// A fault body (or, for thickness 0, its open surface) with its statistics and
/// the folds found while offsetting.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub mesh: TriMesh,
    pub stats: BodyStats,
    pub folds: Vec<Fold>,
}

/// Why a grid cannot become a body.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyError {
    /// Fewer than two samples along u or v: no cell to triangulate.
    TooFewSamples { nu: usize, nv: usize },
    /// `positions` / `normals` do not hold `nu * nv` samples.
    LengthMismatch {
        expected: usize,
        positions: usize,
        normals: usize,
    },
    /// A position or normal component at this sample is NaN or infinite.
    NonFinite { index: usize },
    /// The normal at this sample has (almost) zero length.
    ZeroNormal { index: usize },
    /// Thickness negative, NaN or infinite.
    BadThickness(f64),
    /// More vertices than 32-bit indices can address.
    TooLarge { vertices: usize },
}

impl fmt::Display for BodyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewSamples { nu, nv } => {
                write!(f, "a {nu} x {nv} grid has no cell; need at least 2 x 2")
            }
            Self::LengthMismatch {
                expected,
                positions,
                normals,
            } => write!(
                f,
                "grid should hold {expected} samples, has {positions} positions and {normals} normals"
            ),
            Self::NonFinite { index } => write!(f, "sample {index} is not finite"),
            Self::ZeroNormal { index } => write!(f, "sample {index} has a zero normal"),
            Self::BadThickness(t) => write!(f, "thickness {t} is not a finite number >= 0"),
            Self::TooLarge { vertices } => {
                write!(f, "{vertices} vertices exceed 32-bit indices")
            }
        }
    }
}

impl std::error::Error for BodyError {}

/// Builds the body of thickness `thickness` around the sampled mid-surface
/// `grid`; thickness 0 gives the open surface itself (one sheet).
pub fn body(grid: &SurfaceGrid, thickness: f64) -> Result<Body, BodyError> {
    let normals = validate(grid, thickness)?;
    let base = sheet_triangles(grid);
    let mut orient = winding_sign(grid, &normals, &base);
    let (mut mesh, folds) = if thickness == 0.0 {
        let mesh = TriMesh {
            positions: grid.positions.clone(),
            normals: normals.clone(),
            triangles: base,
        };
        (mesh, Vec::new())
    } else {
        closed_body(grid, &normals, base, thickness / 2.0)
    };
    if orient == 0.0 && thickness > 0.0 {
        orient = mesh.volume();
    }
    if orient < 0.0 {
        mesh.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    if thickness > 0.0 {
        strip_normals(&mut mesh, 2 * grid.positions.len(), grid, &normals);
    }
    let stats = stats_of(&mesh, thickness > 0.0);
    Ok(Body { mesh, stats, folds })
}

/// Checks the grid and returns its normals scaled to unit length.
fn validate(grid: &SurfaceGrid, thickness: f64) -> Result<Vec<[f64; 3]>, BodyError> {
    if !thickness.is_finite() || thickness < 0.0 {
        return Err(BodyError::BadThickness(thickness));
    }
    let (nu, nv) = (grid.nu, grid.nv);
    if nu < 2 || nv < 2 {
        return Err(BodyError::TooFewSamples { nu, nv });
    }
    let expected = nu.checked_mul(nv).unwrap_or(usize::MAX);
    if grid.positions.len() != expected || grid.normals.len() != expected {
        return Err(BodyError::LengthMismatch {
            expected,
            positions: grid.positions.len(),
            normals: grid.normals.len(),
        });
    }
    let vertices = expected.saturating_mul(2).saturating_add(4 * (nu + nv));
    if vertices > u32::MAX as usize {
        return Err(BodyError::TooLarge { vertices });
    }
    let finite = |p: &[f64; 3]| p.iter().all(|x| x.is_finite());
    let unit = |(index, (p, n)): (usize, (&[f64; 3], &[f64; 3]))| {
        if !finite(p) || !finite(n) {
            return Err(BodyError::NonFinite { index });
        }
        let len = norm(*n);
        if len < 1e-12 {
            return Err(BodyError::ZeroNormal { index });
        }
        Ok(n.map(|x| x / len))
    };
    grid.positions
        .iter()
        .zip(&grid.normals)
        .enumerate()
        .map(unit)
        .collect()
}

/// Splits quad `q` (a closed loop of vertex indices) along its shorter
/// diagonal, on a tie along the one through its lowest index; both triangles
/// keep the loop's winding.
fn split_quad(q: [u32; 4], pos: impl Fn(u32) -> [f64; 3]) -> [[u32; 3]; 2] {
    let d02 = norm2(sub(pos(q[0]), pos(q[2])));
    let d13 = norm2(sub(pos(q[1]), pos(q[3])));
    let lowest = (0..4).min_by_key(|&k| q[k]).unwrap_or(0);
    let use02 = d02 < d13 || (d02 == d13 && lowest % 2 == 0);
    if use02 {
        [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    } else {
        [[q[0], q[1], q[3]], [q[1], q[2], q[3]]]
    }
}

/// Two triangles per cell, cell-major (cell (i, j) owns triangles
/// `2 * (i * (nv-1) + j)` and the next), in grid indices, wound a -> b -> c -> d
/// (counter-clockwise in the (u, v) plane, i.e. facing S_u x S_v).
fn sheet_triangles(grid: &SurfaceGrid) -> Vec<[u32; 3]> {
    let (nu, nv) = (grid.nu, grid.nv);
    let mut tris = Vec::with_capacity(2 * (nu - 1) * (nv - 1));
    let pos = |v: u32| grid.positions[v as usize];
    for i in 0..nu - 1 {
        for j in 0..nv - 1 {
            let id = |i: usize, j: usize| grid.index(i, j) as u32;
            let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            tris.extend(split_quad(q, pos));
        }
    }
    tris
}

/// > 0 when the grid normals agree with the cells' winding, < 0 when they
/// oppose it, 0 when undecidable. Each triangle votes with its area.
fn winding_sign(grid: &SurfaceGrid, normals: &[[f64; 3]], tris: &[[u32; 3]]) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| grid.positions[v as usize]);
            let n = t.iter().fold([0.0; 3], |s, &v| {
                let n = normals[v as usize];
                [s[0] + n[0], s[1] + n[1], s[2] + n[2]]
            });
            dot(cross(sub(b, a), sub(c, a)), n)
        })
        .sum()
}

/// Both offset sheets and the rim strips, in the base winding (upper sheet
/// facing the cells' winding normal), plus the folds of either sheet.
fn closed_body(
    grid: &SurfaceGrid,
    normals: &[[f64; 3]],
    base: Vec<[u32; 3]>,
    half: f64,
) -> (TriMesh, Vec<Fold>) {
    let n = grid.positions.len();
    let offset = |s: f64| {
        grid.positions
            .iter()
            .zip(normals)
            .map(move |(p, d)| [0, 1, 2].map(|k| p[k] + s * half * d[k]))
    };
    let mut positions: Vec<[f64; 3]> = offset(1.0).chain(offset(-1.0)).collect();
    let mut vnormals: Vec<[f64; 3]> = normals.to_vec();
    vnormals.extend(normals.iter().map(|d| d.map(|x| -x)));
    let mut folds = find_folds(grid, &positions[..n], &base, Sheet::Upper);
    folds.extend(find_folds(grid, &positions[n..], &base, Sheet::Lower));
    let lower = base.iter().map(|t| [t[0], t[2], t[1]].map(|v| v + n as u32));
    let mut triangles: Vec<[u32; 3]> = base.iter().copied().chain(lower).collect();
    for side in boundary_sides(grid) {
        add_strip(&side, n as u32, &mut positions, &mut triangles);
    }
    vnormals.resize(positions.len(), [0.0; 3]);
    let mesh = TriMesh {
        positions,
        normals: vnormals,
        triangles,
    };
    (mesh, folds)
}

/// The grid's boundary as four sides of sample indices, in the direction the
/// base winding traverses them: j = 0 with i rising, i = nu-1 with j rising,
/// j = nv-1 with i falling, i = 0 with j falling. Corners appear in two sides.
fn boundary_sides(grid: &SurfaceGrid) -> [Vec<u32>; 4] {
    let (nu, nv) = (grid.nu, grid.nv);
    let id = |i: usize, j: usize| grid.index(i, j) as u32;
    [
        (0..nu).map(|i| id(i, 0)).collect(),
        (0..nv).map(|j| id(nu - 1, j)).collect(),
        (0..nu).rev().map(|i| id(i, nv - 1)).collect(),
        (0..nv).rev().map(|j| id(0, j)).collect(),
    ]
}

/// Appends the strip joining the upper rim `side` (sample indices; the lower
/// copy is at `+ n`) to the lower one, with its own copies of the rim vertices.
/// Quad k is the loop U_{k+1} -> U_k -> L_k -> L_{k+1}: it runs each rim edge
/// against the sheet that owns it, so the welded body is consistently oriented.
fn add_strip(side: &[u32], n: u32, positions: &mut Vec<[f64; 3]>, tris: &mut Vec<[u32; 3]>) {
    let m = side.len() as u32;
    let first = positions.len() as u32;
    let rim: Vec<[f64; 3]> = (side.iter().map(|&g| positions[g as usize]))
        .chain(side.iter().map(|&g| positions[(g + n) as usize]))
        .collect();
    positions.extend(rim);
    let (up, lo) = (|k: u32| first + k, |k: u32| first + m + k);
    for k in 0..m - 1 {
        let q = [up(k + 1), up(k), lo(k), lo(k + 1)];
        tris.extend(split_quad(q, |v| positions[v as usize]));
    }
}

/// Sets each strip vertex's normal (vertices from `first` on) to the
/// area-weighted mean of its strip triangles' normals; where that vanishes (a
/// collapsed rim edge), to the nearest sheet's normal.
fn strip_normals(mesh: &mut TriMesh, first: usize, grid: &SurfaceGrid, normals: &[[f64; 3]]) {
    let mut acc = vec![[0.0; 3]; mesh.positions.len() - first];
    for t in mesh.triangles.iter().filter(|t| t[0] as usize >= first) {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        let g = cross(sub(b, a), sub(c, a));
        for &v in t {
            let s = &mut acc[v as usize - first];
            *s = [s[0] + g[0], s[1] + g[1], s[2] + g[2]];
        }
    }
    let sides = boundary_sides(grid);
    let owners = sides.iter().flat_map(|s| s.iter().chain(s.iter()));
    for ((k, s), &g) in acc.iter().enumerate().zip(owners) {
        let len = norm(*s);
        mesh.normals[first + k] = if len > 0.0 {
            s.map(|x| x / len)
        } else {
            normals[g as usize]
        };
    }
}

/// Folded patches of one offset sheet: cells with a triangle whose normal
/// opposes (or vanishes against) its mid-surface triangle's, grouped into
/// 4-connected patches in a deterministic scan order.
fn find_folds(grid: &SurfaceGrid, sheet: &[[f64; 3]], base: &[[u32; 3]], which: Sheet) -> Vec<Fold> {
    let tri_normal = |pts: &[[f64; 3]], t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| pts[v as usize]);
        cross(sub(b, a), sub(c, a))
    };
    let inverted: Vec<usize> = base
        .chunks(2)
        .map(|cell| {
            cell.iter()
                .filter(|t| {
                    let mid = tri_normal(&grid.positions, t);
                    norm2(mid) > 0.0 && dot(mid, tri_normal(sheet, t)) <= 0.0
                })
                .count()
        })
        .collect();
    patches(&inverted, grid.nu - 1, grid.nv - 1)
        .into_iter()
        .map(|(u, v, count)| Fold {
            sheet: which,
            u_range: [u[0], u[1] + 1],
            v_range: [v[0], v[1] + 1],
            count,
        })
        .collect()
}

/// 4-connected groups of cells with a non-zero count in a `cu x cv` cell grid:
/// (cell range along u, along v, summed count), in order of first cell.
fn patches(counts: &[usize], cu: usize, cv: usize) -> Vec<([usize; 2], [usize; 2], usize)> {
    let mut seen = vec![false; counts.len()];
    let mut out = Vec::new();
    for start in 0..counts.len() {
        if counts[start] == 0 || seen[start] {
            continue;
        }
        seen[start] = true;
        let (mut u, mut v, mut total) = ([cu, 0], [cv, 0], 0);
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            let (i, j) = (c / cv, c % cv);
            (u, v, total) = ([u[0].min(i), u[1].max(i)], [v[0].min(j), v[1].max(j)], total + counts[c]);
            let next = [(i > 0, c.wrapping_sub(cv)), (i + 1 < cu, c + cv), (j > 0, c.wrapping_sub(1)), (j + 1 < cv, c + 1)];
            for (ok, d) in next {
                if ok && counts[d] > 0 && !seen[d] {
                    seen[d] = true;
                    stack.push(d);
                }
            }
        }
        out.push((u, v, total));
    }
    out
}

/// Statistics of a finished mesh; `closed` says whether its volume means anything.
fn stats_of(mesh: &TriMesh, closed: bool) -> BodyStats {
    BodyStats {
        triangles: mesh.triangles.len(),
        vertices: mesh.positions.len(),
        area: mesh.area(),
        volume: if closed { mesh.volume() } else { 0.0 },
        bbox: mesh.bounding_box().unwrap_or(([0.0; 3], [0.0; 3])),
    }
}
