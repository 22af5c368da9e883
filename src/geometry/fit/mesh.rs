//! Parameters from a mesh's own triangulation: Floater's mean-value
//! parameterisation (Floater 2003, "Mean value coordinates"), for a TSurf
//! whose projection onto any plane folds (an overhanging or strongly
//! listric fault, one that hooks round along strike).
//!
//! The boundary loop of a triangulated disk is laid on the unit square (its
//! four corners where the outline turns most, the sides by chord length),
//! and every
//! inner vertex is the mean-value combination of its neighbours: a sparse
//! linear system, solved by BiCGSTAB. Tutte's and Floater's theorem makes
//! the map one-to-one for any boundary on a convex polygon, so unlike a
//! projection it cannot fold, whatever the surface does in space.

use super::super::vec3::{add, cross, dot, norm, scale, sub};

/// A mesh laid flat on the unit square.
pub(super) struct Flat {
    /// Each vertex's parameters.
    pub params: Vec<[f64; 2]>,
    /// Each vertex's normal (area-weighted), signed as the parameters'
    /// `u x v`: what a fitted surface's normal must face.
    pub normals: Vec<[f64; 3]>,
    /// The mesh's length along u and v (its boundary's sides, opposite
    /// sides averaged): the square's scale in model units.
    pub span: [f64; 2],
}

/// The relative residual at which the solve stops.
const TOLERANCE: f64 = 1e-11;

/// Lays the triangulated disk `triangles` over `points` flat; `guess` (the
/// projection's parameters in [0, 1]^2) chooses the corners and orientation
/// and starts the solve. `None` when the triangles are no disk (an edge of
/// three triangles, several boundary loops, a vertex in no triangle) or the
/// solve fails.
pub(super) fn flatten(
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
    guess: &[[f64; 2]],
) -> Option<Flat> {
    let n = points.len();
    if triangles.is_empty() || guess.len() != n {
        return None;
    }
    let mut used = vec![false; n];
    let mut edges: Vec<(usize, usize)> = Vec::with_capacity(3 * triangles.len());
    for t in triangles {
        if t.iter().any(|&k| k >= n) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return None;
        }
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            used[a] = true;
            edges.push((a.min(b), a.max(b)));
        }
    }
    if used.iter().any(|u| !u) {
        return None;
    }
    edges.sort_unstable();
    // Undirected edges with their counts: 1 on the boundary, 2 inside.
    let mut boundary: Vec<(usize, usize)> = Vec::new();
    let mut unique = 0usize;
    let mut k = 0;
    while k < edges.len() {
        let mut m = k + 1;
        while m < edges.len() && edges[m] == edges[k] {
            m += 1;
        }
        match m - k {
            1 => boundary.push(edges[k]),
            2 => {}
            _ => return None,
        }
        unique += 1;
        k = m;
    }
    // A disk: V - E + F = 1.
    if n + triangles.len() != unique + 1 {
        return None;
    }
    let ring = boundary_loop(n, &boundary)?;
    let ring = oriented(ring, guess);
    let ring = from_corners(ring, points, triangles, guess)?;
    let mut fixed: Vec<Option<[f64; 2]>> = vec![None; n];
    let mut sides = [0.0; 4];
    for (side, run) in ring.iter().enumerate() {
        let lengths: Vec<f64> = run
            .windows(2)
            .map(|w| norm(sub(points[w[1]], points[w[0]])))
            .collect();
        let total: f64 = lengths.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        sides[side] = total;
        let (from, to) = (CORNERS[side], CORNERS[(side + 1) % 4]);
        let mut along = 0.0;
        for (i, &v) in run.iter().enumerate() {
            if i > 0 {
                along += lengths[i - 1];
            }
            let s = along / total;
            fixed[v] = Some([
                from[0] + s * (to[0] - from[0]),
                from[1] + s * (to[1] - from[1]),
            ]);
        }
    }
    let weights = mean_value_weights(points, triangles)?;
    let params = solve(&weights, &fixed, guess)?;
    let normals = normals(points, triangles, &params);
    Some(Flat {
        params,
        normals,
        span: [0.5 * (sides[0] + sides[2]), 0.5 * (sides[1] + sides[3])],
    })
}

/// The unit square's corners, counter-clockwise from the origin.
const CORNERS: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

/// The boundary edges as one closed loop of vertices, from the smallest;
/// `None` unless every boundary vertex has two boundary edges and they
/// close in one loop.
fn boundary_loop(n: usize, boundary: &[(usize, usize)]) -> Option<Vec<usize>> {
    let mut next: Vec<[usize; 2]> = vec![[usize::MAX; 2]; n];
    let mut degree = vec![0u8; n];
    for &(a, b) in boundary {
        for (x, y) in [(a, b), (b, a)] {
            if degree[x] >= 2 {
                return None;
            }
            next[x][degree[x] as usize] = y;
            degree[x] += 1;
        }
    }
    let start = boundary.iter().map(|e| e.0).min()?;
    let mut ring = vec![start];
    let (mut prev, mut here) = (start, next[start][0]);
    while here != start {
        if ring.len() > boundary.len() || degree[here] != 2 {
            return None;
        }
        ring.push(here);
        let step = if next[here][0] == prev {
            next[here][1]
        } else {
            next[here][0]
        };
        (prev, here) = (here, step);
    }
    (ring.len() == boundary.len()).then_some(ring)
}

/// The loop turned counter-clockwise in the guessed parameters (u along
/// strike, v up dip), so the flat map keeps the projection's orientation.
fn oriented(mut ring: Vec<usize>, guess: &[[f64; 2]]) -> Vec<usize> {
    let mut area = 0.0;
    for (k, &a) in ring.iter().enumerate() {
        let b = ring[(k + 1) % ring.len()];
        area += guess[a][0] * guess[b][1] - guess[b][0] * guess[a][1];
    }
    if area < 0.0 {
        ring[1..].reverse();
    }
    ring
}

/// The loop cut into the square's four sides (each run from one corner's
/// vertex to the next, both included). The corners are where the outline
/// turns most: the boundary vertices of least angle inside the mesh (the
/// sum of their triangles' angles there: 180 degrees along a straight
/// edge, 90 at a square corner), each at least an eighth of the loop's
/// length from the others. The first is the one nearest the guessed
/// rectangle's origin, so u runs along strike and v up dip as there.
fn from_corners(
    ring: Vec<usize>,
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
    guess: &[[f64; 2]],
) -> Option<[Vec<usize>; 4]> {
    let m = ring.len();
    if m < 4 {
        return None;
    }
    let mut angle = vec![0.0; points.len()];
    for t in triangles {
        for c in 0..3 {
            let (i, j, k) = (t[c], t[(c + 1) % 3], t[(c + 2) % 3]);
            let (e1, e2) = (sub(points[j], points[i]), sub(points[k], points[i]));
            angle[i] += norm(cross(e1, e2)).atan2(dot(e1, e2));
        }
    }
    let mut along = vec![0.0; m + 1];
    for k in 0..m {
        along[k + 1] = along[k] + norm(sub(points[ring[(k + 1) % m]], points[ring[k]]));
    }
    let total = along[m];
    let apart = |a: usize, b: usize| {
        let d = (along[a] - along[b]).abs();
        d.min(total - d)
    };
    let mut by_angle: Vec<usize> = (0..m).collect();
    by_angle.sort_by(|&a, &b| angle[ring[a]].total_cmp(&angle[ring[b]]).then(a.cmp(&b)));
    let mut chosen: Vec<usize> = Vec::with_capacity(4);
    for k in by_angle {
        if chosen.iter().all(|&c| apart(c, k) >= total / 8.0) {
            chosen.push(k);
            if chosen.len() == 4 {
                break;
            }
        }
    }
    if chosen.len() < 4 {
        return None;
    }
    chosen.sort_unstable();
    let origin = (0..4)
        .min_by(|&a, &b| {
            let d = |k: usize| {
                let g = guess[ring[chosen[k]]];
                g[0] * g[0] + g[1] * g[1]
            };
            d(a).total_cmp(&d(b)).then(a.cmp(&b))
        })
        .unwrap_or(0);
    let first = chosen[origin];
    let corners: Vec<usize> = (0..4)
        .map(|q| (chosen[(origin + q) % 4] + m - first) % m)
        .collect();
    let vertex = |k: usize| ring[(first + k) % m];
    let run = |a: usize, b: usize| (a..=b).map(vertex).collect::<Vec<_>>();
    Some([
        run(corners[0], corners[1]),
        run(corners[1], corners[2]),
        run(corners[2], corners[3]),
        run(corners[3], m),
    ])
}

/// Each vertex's neighbours with their mean-value weights
/// `(tan(a/2) + tan(b/2)) / |edge|` (a, b the angles at the vertex beside
/// the edge), normalised to sum 1; sorted by neighbour. `None` for a vertex
/// whose weights do not sum to a positive finite number.
fn mean_value_weights(
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
) -> Option<Vec<Vec<(usize, f64)>>> {
    let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(6 * triangles.len());
    for t in triangles {
        for c in 0..3 {
            let (i, j, k) = (t[c], t[(c + 1) % 3], t[(c + 2) % 3]);
            let (e1, e2) = (sub(points[j], points[i]), sub(points[k], points[i]));
            let (l1, l2) = (norm(e1), norm(e2));
            let sine = norm(cross(e1, e2));
            if !(l1 > 0.0 && l2 > 0.0) {
                return None;
            }
            // tan(a/2) = (1 - cos a) / sin a; 0 for a sliver's zero angle.
            let half = if sine > 0.0 {
                (l1 * l2 - dot(e1, e2)) / sine
            } else {
                0.0
            };
            entries.push((i, j, half / l1));
            entries.push((i, k, half / l2));
        }
    }
    entries.sort_by_key(|a| (a.0, a.1));
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); points.len()];
    for (i, j, w) in entries {
        match rows[i].last_mut() {
            Some(last) if last.0 == j => last.1 += w,
            _ => rows[i].push((j, w)),
        }
    }
    for row in &mut rows {
        let sum: f64 = row.iter().map(|e| e.1).sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return None;
        }
        for e in row.iter_mut() {
            e.1 /= sum;
        }
    }
    Some(rows)
}

/// The inner vertices' parameters: `x_i - sum_j w_ij x_j = 0`, the boundary
/// `fixed`; one BiCGSTAB solve per coordinate, from `guess`.
fn solve(
    rows: &[Vec<(usize, f64)>],
    fixed: &[Option<[f64; 2]>],
    guess: &[[f64; 2]],
) -> Option<Vec<[f64; 2]>> {
    let inner: Vec<usize> = (0..fixed.len()).filter(|&v| fixed[v].is_none()).collect();
    let mut slot = vec![usize::MAX; fixed.len()];
    for (s, &v) in inner.iter().enumerate() {
        slot[v] = s;
    }
    let mut out: Vec<[f64; 2]> = fixed.iter().map(|f| f.unwrap_or([0.0; 2])).collect();
    if inner.is_empty() {
        return Some(out);
    }
    // The inner block, unit diagonal, as rows of (slot, -w).
    let apply = |x: &[f64], y: &mut [f64]| {
        for (s, &v) in inner.iter().enumerate() {
            let mut acc = x[s];
            for &(j, w) in &rows[v] {
                if slot[j] != usize::MAX {
                    acc -= w * x[slot[j]];
                }
            }
            y[s] = acc;
        }
    };
    for axis in 0..2 {
        let b: Vec<f64> = inner
            .iter()
            .map(|&v| {
                rows[v]
                    .iter()
                    .filter_map(|&(j, w)| fixed[j].map(|f| w * f[axis]))
                    .sum()
            })
            .collect();
        let x0: Vec<f64> = inner.iter().map(|&v| guess[v][axis]).collect();
        let x = bicgstab(&apply, &b, x0)?;
        for (s, &v) in inner.iter().enumerate() {
            out[v][axis] = x[s];
        }
    }
    Some(out)
}

fn dotv(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// BiCGSTAB (van der Vorst 1992) for `A x = b`, `A` given by `apply`;
/// `None` if it breaks down or has not converged within its budget.
fn bicgstab(apply: &impl Fn(&[f64], &mut [f64]), b: &[f64], mut x: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let limit = TOLERANCE * dotv(b, b).sqrt().max(1e-300);
    let mut ax = vec![0.0; n];
    apply(&x, &mut ax);
    let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
    if dotv(&r, &r).sqrt() <= limit {
        return Some(x);
    }
    let hat = r.clone();
    let (mut rho, mut alpha, mut omega) = (1.0, 1.0, 1.0);
    let (mut v, mut p) = (vec![0.0; n], vec![0.0; n]);
    let (mut s, mut t) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..(10 * n + 100) {
        let rho_next = dotv(&hat, &r);
        if rho_next == 0.0 || !rho_next.is_finite() {
            return None;
        }
        let beta = (rho_next / rho) * (alpha / omega);
        for k in 0..n {
            p[k] = r[k] + beta * (p[k] - omega * v[k]);
        }
        apply(&p, &mut v);
        let hv = dotv(&hat, &v);
        if hv == 0.0 {
            return None;
        }
        alpha = rho_next / hv;
        for k in 0..n {
            s[k] = r[k] - alpha * v[k];
        }
        if dotv(&s, &s).sqrt() <= limit {
            for k in 0..n {
                x[k] += alpha * p[k];
            }
            return Some(x);
        }
        apply(&s, &mut t);
        let tt = dotv(&t, &t);
        if tt == 0.0 {
            return None;
        }
        omega = dotv(&t, &s) / tt;
        for k in 0..n {
            x[k] += alpha * p[k] + omega * s[k];
            r[k] = s[k] - omega * t[k];
        }
        if dotv(&r, &r).sqrt() <= limit {
            return Some(x);
        }
        if omega == 0.0 {
            return None;
        }
        rho = rho_next;
    }
    None
}

/// Each vertex's area-weighted normal, each triangle's signed so that it
/// turns as the flat map does (`u x v`): a file's triangles may come in
/// either winding.
fn normals(points: &[[f64; 3]], triangles: &[[usize; 3]], params: &[[f64; 2]]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; points.len()];
    for t in triangles {
        let [a, b, c] = *t;
        let (pa, pb, pc) = (params[a], params[b], params[c]);
        let flat = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (pb[1] - pa[1]);
        if flat.abs() <= 1e-15 {
            continue;
        }
        let normal = scale(
            cross(sub(points[b], points[a]), sub(points[c], points[a])),
            flat.signum(),
        );
        for v in t {
            out[*v] = add(out[*v], normal);
        }
    }
    out
}
