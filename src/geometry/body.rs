//! Fault bodies: equation 2 of the NURBS paper, f = S_u ∪ S_d ∪ S_c.
//!
//! A fault of thickness t is the zone between two offsets of its mid-surface
//! S: the upper sheet S_u = p + (t/2) n and the lower sheet S_d = p - (t/2) n,
//! both taken at the same samples p (unit normals n) of the same parameter
//! grid, closed by S_c, four strips along the grid's boundary that join the
//! rims of S_u and S_d. Thickness 0 gives the mid-surface itself, an open
//! sheet. [`body`] is the one entry point.
//!
//! # Triangulation
//! Grid cell (i, j) has corners a = (i, j), b = (i+1, j), c = (i+1, j+1),
//! d = (i, j+1). It is split along its shorter diagonal, measured on the
//! mid-surface so that both sheets use the same split (which is what lets the
//! fold test compare an offset triangle with its mid-surface triangle). Strip
//! quads follow the same rule on their own positions. On a tie, the diagonal
//! through the corner with the (lexicographically) smallest position: the
//! split depends on positions only, never on labels, so flipping the grid's
//! normals gives the same solid.
//!
//! # Poles
//! Where a control row collapses to a point (a fault tip), a row of samples
//! coincides, to a few ulps of evaluator rounding. Grid neighbours within
//! [`POLE_TOLERANCE`] are made one exact point with one normal, and triangles
//! with two corners at one position are left out (they have no area, and
//! would break the manifold once copies are joined).
//!
//! # Rim vertices
//! The strips' vertices are copies of the sheets' rim vertices (bit-identical
//! positions) with the strip's own normals, so the rim renders sharp; each of
//! the four strips has its own copies, so corners are sharp too. The body is
//! therefore a closed 2-manifold once copies are joined:
//! [`TriMesh::topology_welded`] checks exactly that (by exact position
//! equality, never by distance), while [`TriMesh::topology`] by index sees the
//! six pieces (two sheets, four strips) each with a boundary.
//!
//! # Orientation
//! Triangles wind counter-clockwise seen from outside: the upper sheet faces
//! +n, the lower -n, whichever way the grid's normals point relative to its
//! parameter directions. That is decided on the mid-surface (do the grid
//! normals agree with the cells' winding? each cell votes with its area), and
//! only if that is undecidable by the sign of the volume.
//!
//! # Folds
//! Where t/2 exceeds the local radius of curvature on the concave side, that
//! side's offset folds over: its triangles face the opposite way to their
//! mid-surface triangles. They are kept (the mesh stays closed, but is no
//! longer an embedded solid there), and every such patch is reported as a
//! [`Fold`], never hidden. Only this local folding is detected: two distant
//! parts of a surface closer than t (a tight overturned fold of the fault
//! itself) overlap without a report.
//!
//! # Statistics and cost
//! Area and volume are summed from the body's own triangles as they are made
//! (equal to [`TriMesh::area_and_volume`] of the result up to summation
//! order), the volume measured from the bounding box centre. One pass over
//! the samples, one over the cells, and the rim; nothing is allocated per
//! triangle, and nothing depends on hashing or threads: the same grid gives
//! the same bytes.

use std::fmt;

use super::aabb::Aabb;
use super::mesh::TriMesh;
use super::sampled::SurfaceGrid;
use super::vec3::{add, cross, dot, neg, norm, norm2, sub};

/// A positive thickness below this fraction of the grid's scale (its bounding
/// box diagonal or its largest coordinate magnitude, whichever is larger) is
/// refused: the rim strips would be numerically degenerate slivers, and at
/// world coordinates (one ulp of 2.5e6 is 5e-10) the two sheets would round
/// onto each other. Ask for thickness 0 instead.
pub const MIN_RELATIVE_THICKNESS: f64 = 1e-10;

/// A grid normal shorter than this is no direction (grid normals are meant to
/// be unit; anything longer is rescaled).
pub const MIN_NORMAL_LENGTH: f64 = 1e-12;

/// Largest accepted coordinate magnitude (and thickness): areas and volumes,
/// up to the cube of a length, stay finite below it.
pub const MAX_COORDINATE: f64 = 1e100;

/// Grid neighbours closer than this fraction of the grid's scale (see
/// [`MIN_RELATIVE_THICKNESS`]) are the same point, a pole: 64 ulps, well above
/// the evaluator's rounding scatter and far below any real sample spacing.
pub const POLE_TOLERANCE: f64 = 64.0 * f64::EPSILON;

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
    /// folded cells: cells `i0..=i1` span samples `i0..=i1 + 1`.
    pub u_range: [usize; 2],
    /// The same along v.
    pub v_range: [usize; 2],
    /// Number of inverted (or collapsed to zero area) triangles in the patch.
    pub count: usize,
}

/// What the manifest reports per body, computed from its mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyStats {
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Vertices of the mesh, rim copies included (what a renderer receives).
    pub vertices: usize,
    /// Total area of the mesh (both sheets and strips for a body).
    pub area: f64,
    /// Enclosed volume (divergence theorem, measured from the bounding box
    /// centre); `None` for an open surface (thickness 0), which encloses
    /// nothing.
    pub volume: Option<f64>,
    /// `(min, max)` corners of the mesh's positions.
    pub bbox: ([f64; 3], [f64; 3]),
}

/// A fault body (or, for thickness 0, its open surface) with its statistics and
/// the folds found while offsetting.
///
/// Mesh layout, for a body: vertices `0..n` are the upper sheet and `n..2n` the
/// lower (`n = nu * nv`, grid order), then the four strips' rim copies in the
/// order of the boundary sides (j = 0, i = nu-1, j = nv-1, i = 0; each side's
/// upper rim, then its lower rim). Triangles: upper sheet, lower sheet, strips.
/// For thickness 0 the vertices are the grid's samples themselves (poles made
/// exact) with their unit normals.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub mesh: TriMesh,
    pub stats: BodyStats,
    /// Upper sheet's folds first, then the lower's, each in grid scan order.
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
    /// A position component at this sample exceeds [`MAX_COORDINATE`].
    OutOfRange { index: usize },
    /// Every cell of the grid has collapsed (all its triangles have two
    /// corners at one position): there is no surface to thicken.
    ZeroArea,
    /// Thickness negative, NaN, infinite, or above [`MAX_COORDINATE`].
    BadThickness(f64),
    /// Thickness positive but below `min` ([`MIN_RELATIVE_THICKNESS`] of the
    /// grid's scale): the sheets would not be told apart.
    TooThin { thickness: f64, min: f64 },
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
            Self::OutOfRange { index } => {
                write!(f, "sample {index} is beyond {MAX_COORDINATE:e} from the origin")
            }
            Self::ZeroArea => write!(f, "the surface has collapsed to zero area"),
            Self::BadThickness(t) => {
                write!(f, "thickness {t} is not a number in [0, {MAX_COORDINATE:e}]")
            }
            Self::TooThin { thickness, min } => write!(
                f,
                "thickness {thickness} is too thin to resolve at this surface's size \
                 and coordinates (minimum {min:e}); use 0 for a surface"
            ),
            Self::TooLarge { vertices } => {
                write!(f, "{vertices} vertices exceed 32-bit indices")
            }
        }
    }
}

impl std::error::Error for BodyError {}

/// Builds the body of thickness `thickness` around the sampled mid-surface
/// `grid`; thickness 0 gives the open surface itself (one sheet, facing the
/// grid's normals). Never panics: every input it cannot use is a
/// [`BodyError`]. The result depends only on the grid's numbers.
///
/// ```
/// use faultline::geometry::body::body;
/// use faultline::geometry::sampled::SurfaceGrid;
///
/// // A 100 x 60 horizontal rectangle, normals up, sampled 3 x 2.
/// let grid = SurfaceGrid {
///     nu: 3,
///     nv: 2,
///     positions: vec![
///         [0.0, 0.0, 0.0], [0.0, 60.0, 0.0],
///         [50.0, 0.0, 0.0], [50.0, 60.0, 0.0],
///         [100.0, 0.0, 0.0], [100.0, 60.0, 0.0],
///     ],
///     normals: vec![[0.0, 0.0, 1.0]; 6],
/// };
/// let zone = body(&grid, 2.0).unwrap();
/// assert!(zone.mesh.topology_welded().is_closed_manifold());
/// assert!((zone.stats.volume.unwrap() - 100.0 * 60.0 * 2.0).abs() < 1e-9);
/// assert_eq!(zone.stats.bbox, ([0.0, 0.0, -1.0], [100.0, 60.0, 1.0]));
/// assert!(zone.folds.is_empty());
///
/// let sheet = body(&grid, 0.0).unwrap();
/// assert_eq!(sheet.stats.volume, None);
/// ```
pub fn body(grid: &SurfaceGrid, thickness: f64) -> Result<Body, BodyError> {
    let Valid { bbox, mut normals } = validate(grid, thickness)?;
    let welded = weld_poles(grid, &mut normals, &bbox);
    let mid = Mid {
        nu: grid.nu,
        nv: grid.nv,
        positions: welded.as_deref().unwrap_or(&grid.positions),
    };
    if thickness > 0.0 {
        closed_body(&mid, normals, thickness / 2.0)
    } else {
        open_surface(&mid, normals)
    }
}

/// The mid-surface samples a body is built on: the grid's, with poles made
/// exact.
struct Mid<'a> {
    nu: usize,
    nv: usize,
    positions: &'a [[f64; 3]],
}

/// A checked grid's bounding box and unit normals (with room for a body's).
struct Valid {
    bbox: Aabb,
    normals: Vec<[f64; 3]>,
}

/// Checks the grid and thickness, so that nothing after it can fail but
/// [`BodyError::ZeroArea`].
fn validate(grid: &SurfaceGrid, thickness: f64) -> Result<Valid, BodyError> {
    if !(0.0..=MAX_COORDINATE).contains(&thickness) {
        return Err(BodyError::BadThickness(thickness));
    }
    let (nu, nv) = (grid.nu, grid.nv);
    if nu < 2 || nv < 2 {
        return Err(BodyError::TooFewSamples { nu, nv });
    }
    let expected = nu.saturating_mul(nv);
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
    let mut bbox = Aabb::EMPTY;
    let capacity = if thickness > 0.0 { vertices } else { expected };
    let mut normals = Vec::with_capacity(capacity);
    let finite = |v: [f64; 3]| v[0].is_finite() & v[1].is_finite() & v[2].is_finite();
    let small = |x: f64| x.abs() <= MAX_COORDINATE;
    let in_range = |v: [f64; 3]| small(v[0]) & small(v[1]) & small(v[2]);
    for (index, (&p, &n)) in grid.positions.iter().zip(&grid.normals).enumerate() {
        if !(finite(p) & finite(n)) {
            return Err(BodyError::NonFinite { index });
        }
        if !in_range(p) {
            return Err(BodyError::OutOfRange { index });
        }
        normals.push(unit_normal(n).ok_or(BodyError::ZeroNormal { index })?);
        bbox.include(p);
    }
    if thickness > 0.0 {
        let min = MIN_RELATIVE_THICKNESS * bbox.scale();
        if thickness < min {
            return Err(BodyError::TooThin { thickness, min });
        }
    }
    Ok(Valid { bbox, normals })
}

/// Makes poles exact. Grid neighbours (along u or v) within
/// [`POLE_TOLERANCE`] of the grid's scale are one point: where a control row
/// collapses, the evaluator leaves a few ulps of scatter (more with weights
/// and at world coordinates), which would leave sliver triangles and offsets
/// that almost, but not exactly, coincide. Each group of such samples takes
/// the position of its first sample and, in `normals`, the mean of its
/// normals, so that its offsets coincide exactly and the cells it collapses
/// are left out. Returns the new positions, or `None` if there is no pole.
fn weld_poles(grid: &SurfaceGrid, normals: &mut [[f64; 3]], bbox: &Aabb) -> Option<Vec<[f64; 3]>> {
    let (nu, nv, p) = (grid.nu, grid.nv, &grid.positions);
    let tol = POLE_TOLERANCE * bbox.scale();
    let close = |a: usize, b: usize| (0..3).all(|k| (p[a][k] - p[b][k]).abs() <= tol);
    let pairs = (0..nu)
        .flat_map(|i| (1..nv).map(move |j| (i * nv + j - 1, i * nv + j)))
        .chain((nv..nu * nv).map(|b| (b - nv, b)));
    // Union-find whose roots are each group's smallest index.
    let mut root: Vec<u32> = Vec::new();
    fn find(root: &mut [u32], mut x: u32) -> u32 {
        while root[x as usize] != x {
            root[x as usize] = root[root[x as usize] as usize];
            x = root[x as usize];
        }
        x
    }
    for (a, b) in pairs.filter(|&(a, b)| close(a, b)) {
        if root.is_empty() {
            root = (0..nu as u32 * nv as u32).collect();
        }
        let (ra, rb) = (find(&mut root, a as u32), find(&mut root, b as u32));
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        root[hi as usize] = lo;
    }
    if root.is_empty() {
        return None;
    }
    let mut sums = vec![[0.0; 3]; p.len()];
    let mut positions = p.clone();
    for k in 0..p.len() {
        let r = find(&mut root, k as u32);
        root[k] = r;
        let r = r as usize;
        sums[r] = add(sums[r], normals[k]);
        positions[k] = p[r];
    }
    for k in 0..p.len() {
        let r = root[k] as usize;
        normals[k] = unit_normal(sums[r]).unwrap_or(normals[r]);
    }
    Some(positions)
}

/// `d` scaled to unit length; `None` if shorter than [`MIN_NORMAL_LENGTH`].
/// Normals already unit to rounding (the usual case) pass through unchanged.
#[inline]
fn unit_normal(d: [f64; 3]) -> Option<[f64; 3]> {
    let len2 = norm2(d);
    if (len2 - 1.0).abs() <= 8.0 * f64::EPSILON {
        return Some(d);
    }
    if (1e-200..1e200).contains(&len2) {
        let len = len2.sqrt();
        return (len >= MIN_NORMAL_LENGTH).then(|| [d[0] / len, d[1] / len, d[2] / len]);
    }
    // Squares would under- or overflow: scale first.
    let m = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let e = d.map(|x| x / m);
    let len = norm(e);
    (m > 0.0 && m * len >= MIN_NORMAL_LENGTH).then(|| e.map(|x| x / len))
}

/// Twice the area and six times the signed volume (about `centre`) of the
/// triangles added so far, as in [`TriMesh::area_and_volume`].
struct Measure {
    centre: [f64; 3],
    twice_area: f64,
    six_volume: f64,
}

impl Measure {
    /// Adds the triangles of a fan from `p` whose `(b - a) x (c - a)` are
    /// `g1` and `g2` (one triangle when `g2` is zero).
    #[inline]
    fn add(&mut self, p: [f64; 3], g1: [f64; 3], g2: [f64; 3]) {
        self.twice_area += norm(g1) + norm(g2);
        self.six_volume += dot(sub(p, self.centre), add(g1, g2));
    }
}

/// Does triangle `t` have two corners at the same position?
#[inline]
fn collapsed(positions: &[[f64; 3]], t: &[u32; 3]) -> bool {
    let [a, b, c] = t.map(|v| positions[v as usize]);
    a == b || b == c || a == c
}

/// Quad `q` (a closed loop of vertex indices) rotated so that its shorter
/// diagonal runs from its first corner: r0-r2, giving triangles [r0, r1, r2]
/// and [r0, r2, r3], both in the loop's winding. On a tie, the diagonal
/// through the corner with the smallest position (lexicographically), so
/// that the split depends on the geometry only, not on the labels.
#[inline]
fn split_quad(q: [u32; 4], positions: &[[f64; 3]]) -> [u32; 4] {
    let pos = |k: usize| positions[q[k] as usize];
    let (d02, d13) = (norm2(sub(pos(0), pos(2))), norm2(sub(pos(1), pos(3))));
    if d02 < d13 || (d02 == d13 && smallest_corner(q.map(|v| positions[v as usize])) % 2 == 0) {
        q
    } else {
        [q[1], q[2], q[3], q[0]]
    }
}

/// Which of four (finite) positions is lexicographically smallest (the first
/// of equals).
fn smallest_corner(p: [[f64; 3]; 4]) -> usize {
    let less = |a: &[f64; 3], b: &[f64; 3]| a.partial_cmp(b) == Some(std::cmp::Ordering::Less);
    (1..4).fold(0, |best, k| if less(&p[k], &p[best]) { k } else { best })
}

/// The two triangles of a split quad (see [`split_quad`]).
#[inline]
fn fan(r: [u32; 4]) -> [[u32; 3]; 2] {
    [[r[0], r[1], r[2]], [r[0], r[2], r[3]]]
}

/// `(b - a) x (c - a)` of both triangles of split quad `r` in `positions`.
#[inline]
fn fan_crosses(positions: &[[f64; 3]], r: [u32; 4]) -> ([f64; 3], [f64; 3]) {
    let p = |k: usize| positions[r[k] as usize];
    let a = p(0);
    let (e1, e2, e3) = (sub(p(1), a), sub(p(2), a), sub(p(3), a));
    (cross(e1, e2), cross(e2, e3))
}

/// Calls `f(cell, r)` for every grid cell, cell-major (cell (i, j) is number
/// `i * (nv-1) + j`), with `r` its loop a = (i, j) -> b = (i+1, j) ->
/// c = (i+1, j+1) -> d = (i, j+1) of grid indices (counter-clockwise in the
/// (u, v) plane, i.e. facing S_u x S_v), split on the mid-surface as by
/// [`split_quad`].
#[inline]
fn for_each_cell(grid: &Mid, mut f: impl FnMut(usize, [u32; 4])) {
    let (nu, nv) = (grid.nu, grid.nv);
    let mid = &grid.positions[..nu * nv];
    let mut cell = 0;
    for i in 0..nu - 1 {
        for a in i * nv..i * nv + nv - 1 {
            // split_quad, unrolled on the slice (it is the hot loop).
            let (b, c, d) = (a + nv, a + nv + 1, a + 1);
            let (d02, d13) = (norm2(sub(mid[a], mid[c])), norm2(sub(mid[b], mid[d])));
            let tie02 = || smallest_corner([mid[a], mid[b], mid[c], mid[d]]) % 2 == 0;
            let [a, b, c, d] = [a, b, c, d].map(|v| v as u32);
            let r = if d02 < d13 || (d02 == d13 && tie02()) {
                [a, b, c, d]
            } else {
                [b, c, d, a]
            };
            f(cell, r);
            cell += 1;
        }
    }
}

/// A cell's mid-surface winding normal against the sum of its corners' grid
/// normals: > 0 when they agree. Summed over the mid-surface (each cell
/// voting with its area), it decides the orientation.
#[inline]
fn vote(normals: &[[f64; 3]], r: [u32; 4], g: [f64; 3]) -> f64 {
    let n = |k: usize| normals[r[k] as usize];
    dot(g, add(add(n(0), n(1)), add(n(2), n(3))))
}

/// Thickness 0: the mid-surface itself, wound to face its normals.
fn open_surface(grid: &Mid, normals: Vec<[f64; 3]>) -> Result<Body, BodyError> {
    let mid = grid.positions;
    let mut bbox = Aabb::EMPTY;
    mid.iter().for_each(|&p| bbox.include(p));
    let mut triangles = Vec::with_capacity(2 * (grid.nu - 1) * (grid.nv - 1));
    let (mut twice_area, mut orientation) = (0.0, 0.0);
    for_each_cell(grid, |_, r| {
        let (g1, g2) = fan_crosses(mid, r);
        twice_area += norm(g1) + norm(g2);
        orientation += vote(&normals, r, add(g1, g2));
        triangles.extend(fan(r));
    });
    if twice_area == 0.0 {
        return Err(BodyError::ZeroArea);
    }
    triangles.retain(|t| !collapsed(mid, t));
    if orientation < 0.0 {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    let stats = BodyStats {
        triangles: triangles.len(),
        vertices: mid.len(),
        area: twice_area / 2.0,
        volume: None,
        bbox: (bbox.min, bbox.max),
    };
    let mesh = TriMesh {
        positions: mid.to_vec(),
        normals,
        triangles,
    };
    Ok(Body {
        mesh,
        stats,
        folds: Vec::new(),
    })
}

/// Thickness > 0: both offset sheets (`half` = t/2 along the grid's unit
/// `normals`, which have room for the whole body's) and the rim strips,
/// wound outward, and the folds of either sheet.
fn closed_body(grid: &Mid, mut normals: Vec<[f64; 3]>, half: f64) -> Result<Body, BodyError> {
    let (nu, nv) = (grid.nu, grid.nv);
    let n = nu * nv;
    let n32 = n as u32;
    // Exact sizes: four strips with 2 copies of each rim sample (corners in
    // two sides), 2 triangles per rim edge.
    let rim = 2 * (nu + nv);
    let cell_count = (nu - 1) * (nv - 1);
    let mid = grid.positions;
    let mut positions = Vec::with_capacity(2 * n + 2 * rim);
    positions.resize(2 * n, [0.0; 3]);
    normals.resize(2 * n, [0.0; 3]);
    let mut bbox = Aabb::EMPTY;
    let (upper, lower) = positions.split_at_mut(n);
    let (unit, opposite) = normals.split_at_mut(n);
    for k in 0..n {
        let (p, d) = (mid[k], unit[k]);
        upper[k] = [p[0] + half * d[0], p[1] + half * d[1], p[2] + half * d[2]];
        lower[k] = [p[0] - half * d[0], p[1] - half * d[1], p[2] - half * d[2]];
        opposite[k] = neg(d);
        bbox.include(upper[k]);
        bbox.include(lower[k]);
    }
    let mut measure = Measure {
        centre: bbox.centre(),
        twice_area: 0.0,
        six_volume: 0.0,
    };

    // The sheets, in the base winding: upper as the cells, lower reversed.
    let (upper, lower) = positions.split_at(n);
    let mut triangles = Vec::with_capacity(4 * cell_count + 2 * (rim - 4));
    triangles.resize(4 * cell_count, [0; 3]);
    let (up_tris, lo_tris) = triangles.split_at_mut(2 * cell_count);
    let (mut up_folds, mut lo_folds) = (vec![0u8; cell_count], vec![0u8; cell_count]);
    let (mut orientation, mut any_fold, mut any_zero, mut any_area) = (0.0, false, false, false);
    let zero = [0.0; 3];
    for_each_cell(grid, |cell, r| {
        let (m1, m2) = fan_crosses(mid, r);
        let (u1, u2) = fan_crosses(upper, r);
        let (l1, l2) = fan_crosses(lower, r);
        orientation += vote(&normals, r, add(m1, m2));
        measure.add(upper[r[0] as usize], u1, u2);
        measure.add(lower[r[0] as usize], neg(l1), neg(l2));
        any_zero |= u1 == zero || u2 == zero || l1 == zero || l2 == zero;
        any_area |= m1 != zero || m2 != zero;
        // Inverted (or vanished) against a mid-surface triangle with area.
        let inverted = |m: [f64; 3], g: [f64; 3]| (m != zero && dot(m, g) <= 0.0) as u8;
        up_folds[cell] = inverted(m1, u1) + inverted(m2, u2);
        lo_folds[cell] = inverted(m1, l1) + inverted(m2, l2);
        any_fold |= up_folds[cell] + lo_folds[cell] > 0;
        for (k, [a, b, c]) in fan(r).into_iter().enumerate() {
            up_tris[2 * cell + k] = [a, b, c];
            lo_tris[2 * cell + k] = [a + n32, c + n32, b + n32];
        }
    });
    if !any_area {
        return Err(BodyError::ZeroArea);
    }
    if any_zero {
        triangles.retain(|t| !collapsed(&positions, t));
    }
    for side in boundary_sides(nu, nv) {
        add_strip(
            side,
            n32,
            &mut positions,
            &mut normals,
            &mut triangles,
            &mut measure,
        );
    }

    // Outward: flip everything if the grid normals oppose the cells' winding
    // (or, if that is undecidable, if the volume came out negative).
    let flip = orientation < 0.0 || (orientation == 0.0 && measure.six_volume < 0.0);
    if flip {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
        measure.six_volume = -measure.six_volume;
    }
    finish_strip_normals(&mut normals, n, nu, nv, flip);

    let folds = if any_fold {
        let mut folds = fold_patches(&up_folds, nu - 1, nv - 1, Sheet::Upper);
        folds.extend(fold_patches(&lo_folds, nu - 1, nv - 1, Sheet::Lower));
        folds
    } else {
        Vec::new()
    };
    let stats = BodyStats {
        triangles: triangles.len(),
        vertices: positions.len(),
        area: measure.twice_area / 2.0,
        volume: Some(measure.six_volume / 6.0),
        bbox: (bbox.min, bbox.max),
    };
    let mesh = TriMesh {
        positions,
        normals,
        triangles,
    };
    Ok(Body { mesh, stats, folds })
}

/// The grid's boundary as four sides of sample indices, in the direction the
/// base winding traverses them: j = 0 with i rising, i = nu-1 with j rising,
/// j = nv-1 with i falling, i = 0 with j falling. Corners appear in two sides.
fn boundary_sides(nu: usize, nv: usize) -> [impl Iterator<Item = u32> + Clone; 4] {
    // Sample k of a side of `len` samples is (i0 + k di, j0 + k dj).
    let side = move |len: usize, (i0, j0): (usize, usize), (di, dj): (isize, isize)| {
        (0..len as isize).map(move |k| {
            let (i, j) = (i0 as isize + k * di, j0 as isize + k * dj);
            (i as usize * nv + j as usize) as u32
        })
    };
    [
        side(nu, (0, 0), (1, 0)),
        side(nv, (nu - 1, 0), (0, 1)),
        side(nu, (nu - 1, nv - 1), (-1, 0)),
        side(nv, (0, nv - 1), (0, -1)),
    ]
}

/// Appends the strip joining the upper rim `side` (sample indices; the lower
/// copy is at `+ n`) to the lower one, in the base winding, with its own
/// copies of the rim vertices (the side's upper rim, then its lower rim).
/// Quad k is the loop U_{k+1} -> U_k -> L_k -> L_{k+1}: it runs each rim edge
/// against the sheet that owns it, so the welded body is consistently
/// oriented. Each copy's normal accumulates its triangles' area-weighted
/// normals, for [`finish_strip_normals`].
fn add_strip(
    side: impl Iterator<Item = u32> + Clone,
    n: u32,
    positions: &mut Vec<[f64; 3]>,
    normals: &mut Vec<[f64; 3]>,
    triangles: &mut Vec<[u32; 3]>,
    measure: &mut Measure,
) {
    let first = positions.len() as u32;
    for g in side.clone() {
        positions.push(positions[g as usize]);
    }
    for g in side {
        positions.push(positions[(g + n) as usize]);
    }
    normals.resize(positions.len(), [0.0; 3]);
    let m = (positions.len() as u32 - first) / 2;
    let (up, lo) = (|k: u32| first + k, |k: u32| first + m + k);
    for k in 0..m - 1 {
        let r = split_quad([up(k + 1), up(k), lo(k), lo(k + 1)], positions);
        let (g1, g2) = fan_crosses(positions, r);
        measure.add(positions[r[0] as usize], g1, g2);
        for (t, g) in fan(r).into_iter().zip([g1, g2]) {
            if g == [0.0; 3] && collapsed(positions, &t) {
                continue;
            }
            for v in t {
                normals[v as usize] = add(normals[v as usize], g);
            }
            triangles.push(t);
        }
    }
}

/// Turns the strip copies' accumulated normals (vertices from `2 n` on) into
/// unit normals in the final winding (`flip`ped like the triangles). Where
/// the sum vanishes (a rim edge collapsed to a point, or running along the
/// normal), a copy takes the normal of the sheet vertex it copies.
fn finish_strip_normals(normals: &mut [[f64; 3]], n: usize, nu: usize, nv: usize, flip: bool) {
    let sign = if flip { -1.0 } else { 1.0 };
    // The sheet vertex each strip copy copies, in add_strip's order.
    let sources = boundary_sides(nu, nv)
        .into_iter()
        .flat_map(|side| side.clone().chain(side.map(|g| g + n as u32)));
    for (v, g) in (2 * n..normals.len()).zip(sources) {
        let len = norm(normals[v]);
        normals[v] = if len > 0.0 {
            normals[v].map(|x| sign * x / len)
        } else {
            normals[g as usize]
        };
    }
}

/// The folds of one sheet from its per-cell counts of inverted triangles in a
/// `cu x cv` cell grid (cell-major): 8-connected patches of cells with a
/// non-zero count, in order of each patch's first cell.
fn fold_patches(counts: &[u8], cu: usize, cv: usize, sheet: Sheet) -> Vec<Fold> {
    let mut seen = vec![false; counts.len()];
    let mut folds = Vec::new();
    let mut stack = Vec::new();
    for start in 0..counts.len() {
        if counts[start] == 0 || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let (mut u, mut v, mut count) = ([cu, 0], [cv, 0], 0);
        while let Some(c) = stack.pop() {
            let (i, j) = (c / cv, c % cv);
            u = [u[0].min(i), u[1].max(i)];
            v = [v[0].min(j), v[1].max(j)];
            count += counts[c] as usize;
            for ni in i.saturating_sub(1)..(i + 2).min(cu) {
                for nj in j.saturating_sub(1)..(j + 2).min(cv) {
                    let d = ni * cv + nj;
                    if counts[d] > 0 && !seen[d] {
                        seen[d] = true;
                        stack.push(d);
                    }
                }
            }
        }
        // Cells i0..=i1 span samples i0..=i1 + 1.
        folds.push(Fold {
            sheet,
            u_range: [u[0], u[1] + 1],
            v_range: [v[0], v[1] + 1],
            count,
        });
    }
    folds
}
