//! The plane a fault's data all face: for a fault that wraps round along
//! strike (its tip turns through more than a right angle from its mean
//! strike, as the SCEC Red Mountain south strand's west end does), the
//! best-fit plane's projection folds, and so does the fallback by elevation.
//! The data may still be a height field over some other plane: one whose
//! normal makes an acute angle with the surface's normal everywhere. This
//! module estimates the surface's normal at the points (the local best-fit
//! plane of each point's nearest neighbours, oriented consistently by
//! walking from neighbour to neighbour) and finds the direction that
//! maximises the smallest cosine with them.
//!
//! Everything is in the points' canonical order, neighbours ordered by
//! distance then index, so the result depends on the point set alone.

use std::collections::{BTreeMap, VecDeque};

use nalgebra::{Matrix3, SymmetricEigen};

use super::super::vec3::{add, cross, dot, scale, sub, unit};

/// Neighbours of a point that shape its normal.
const NEIGHBOURS: usize = 12;

/// Most points whose normals are estimated: beyond, every k-th point (in
/// canonical order) stands for its neighbours.
const MOST_NORMALS: usize = 20_000;

/// A neighbourhood whose second spread is below this fraction of its first
/// lies along a line (one stick, one row of a mesh) and gives no normal.
const THIN: f64 = 0.05;

/// The smallest cosine with every normal the chosen direction must reach
/// to be of use: the surface then stays a height field over its plane with
/// a margin for the smoothing between the points.
pub const LEAST_COSINE: f64 = 0.05;

/// The direction (a unit vector within a right angle of `normal`, the
/// best-fit plane's) that every estimated surface normal faces most nearly,
/// and the smallest cosine it reaches; `None` when no normal could be
/// estimated. `rel` are the points relative to their centroid; `spacing`
/// their mean sample spacing.
pub fn facing(rel: &[[f64; 3]], normal: [f64; 3], spacing: f64) -> Option<([f64; 3], f64)> {
    let step = rel.len().div_ceil(MOST_NORMALS).max(1);
    let pts: Vec<[f64; 3]> = rel.iter().step_by(step).copied().collect();
    let near = neighbours(&pts, spacing * step as f64);
    let normals = oriented(&pts, &near, normal);
    let normals: Vec<[f64; 3]> = normals.into_iter().flatten().collect();
    if normals.is_empty() {
        return None;
    }
    Some(widest(&normals, normal))
}

/// Each point's nearest neighbours (up to [`NEIGHBOURS`]), from a grid of
/// cells of twice the spacing; nearest first, ties by index.
fn neighbours(pts: &[[f64; 3]], spacing: f64) -> Vec<Vec<usize>> {
    let cell = (2.0 * spacing).max(f64::MIN_POSITIVE);
    let key = |p: &[f64; 3]| {
        let k = |c: f64| (c / cell).floor() as i64;
        (k(p[0]), k(p[1]), k(p[2]))
    };
    let mut grid: BTreeMap<(i64, i64, i64), Vec<usize>> = BTreeMap::new();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            let (a, b, c) = key(p);
            let mut found: Vec<(f64, usize)> = Vec::new();
            for da in -1..=1 {
                for db in -1..=1 {
                    for dc in -1..=1 {
                        let Some(ids) = grid.get(&(a + da, b + db, c + dc)) else {
                            continue;
                        };
                        for &j in ids {
                            if j != i {
                                let d = sub(pts[j], *p);
                                found.push((dot(d, d), j));
                            }
                        }
                    }
                }
            }
            found.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            found.truncate(NEIGHBOURS);
            found.into_iter().map(|(_, j)| j).collect()
        })
        .collect()
}

/// The normal of the plane through a point and its neighbours (`None`
/// where they lie along a line), with an arbitrary sign.
fn local_normal(pts: &[[f64; 3]], i: usize, near: &[usize]) -> Option<[f64; 3]> {
    if near.len() < 3 {
        return None;
    }
    let mut c = pts[i];
    for &j in near {
        c = add(c, pts[j]);
    }
    let c = scale(c, 1.0 / (near.len() + 1) as f64);
    let mut cov: Matrix3<f64> = Matrix3::zeros();
    for &k in near.iter().chain(std::iter::once(&i)) {
        let d = sub(pts[k], c);
        for r in 0..3 {
            for s in 0..3 {
                cov[(r, s)] += d[r] * d[s];
            }
        }
    }
    let eig = SymmetricEigen::new(cov);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let spread = |k: usize| eig.eigenvalues[k].max(0.0).sqrt();
    let (mid, large) = (spread(idx[1]), spread(idx[2]));
    if mid.is_nan() || mid <= THIN * large {
        return None;
    }
    let col = eig.eigenvectors.column(idx[0]);
    unit([col[0], col[1], col[2]])
}

/// The local normals, signed consistently: from the point whose normal is
/// nearest the best-fit plane's (signed to agree with it), each neighbour
/// reached takes the sign that agrees with the point it was reached from
/// (breadth first), so a surface that turns past a right angle from the
/// plane keeps its side. Points the walk does not reach agree with `normal`.
fn oriented(pts: &[[f64; 3]], near: &[Vec<usize>], normal: [f64; 3]) -> Vec<Option<[f64; 3]>> {
    let mut normals: Vec<Option<[f64; 3]>> = (0..pts.len())
        .map(|i| local_normal(pts, i, &near[i]))
        .collect();
    let mut seen = vec![false; pts.len()];
    let mut order: Vec<usize> = (0..pts.len()).filter(|&i| normals[i].is_some()).collect();
    // Seeds: the most plane-like normals first.
    order.sort_by(|&a, &b| {
        let c = |k: usize| normals[k].map_or(0.0, |n| dot(n, normal).abs());
        c(b).total_cmp(&c(a)).then(a.cmp(&b))
    });
    for seed in order {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        if let Some(n) = normals[seed] {
            if dot(n, normal) < 0.0 {
                normals[seed] = Some(scale(n, -1.0));
            }
        }
        let mut queue = VecDeque::from([seed]);
        while let Some(i) = queue.pop_front() {
            let Some(ni) = normals[i] else { continue };
            for &j in &near[i] {
                if seen[j] {
                    continue;
                }
                seen[j] = true;
                if let Some(nj) = normals[j] {
                    if dot(nj, ni) < 0.0 {
                        normals[j] = Some(scale(nj, -1.0));
                    }
                    queue.push_back(j);
                }
            }
        }
    }
    normals
}

/// The direction within a right angle of `normal` whose smallest cosine with
/// `normals` is largest: a search over tilts and azimuths around `normal`,
/// then a finer one around the best.
fn widest(normals: &[[f64; 3]], normal: [f64; 3]) -> ([f64; 3], f64) {
    let a = unit(cross(normal, [0.0, 0.0, 1.0]))
        .or_else(|| unit(cross(normal, [1.0, 0.0, 0.0])))
        .unwrap_or([1.0, 0.0, 0.0]);
    let b = cross(normal, a);
    let least = |d: [f64; 3]| {
        normals
            .iter()
            .map(|n| dot(*n, d))
            .fold(f64::INFINITY, f64::min)
    };
    let towards =
        |centre: [f64; 3], x: f64, y: f64| unit(add(centre, add(scale(a, x), scale(b, y))));
    let mut best = (normal, least(normal));
    // Tangent offsets up to tan 80 degrees around the plane's normal, then
    // finer around the best so far.
    for (reach, count) in [(5.7, 24), (0.3, 12), (0.04, 8)] {
        let centre = best.0;
        for i in -count..=count {
            for j in -count..=count {
                let x = reach * f64::from(i) / f64::from(count);
                let y = reach * f64::from(j) / f64::from(count);
                if let Some(d) = towards(centre, x, y) {
                    let m = least(d);
                    if m > best.1 && dot(d, normal) > 0.0 {
                        best = (d, m);
                    }
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vertical fault along x that hooks round through 120 degrees at
    /// its east end: its mean plane's normal is y, and the hook's normal
    /// turns past x; a plane whose normal leans towards the hook sees all
    /// of it.
    #[test]
    fn a_fault_that_hooks_round_faces_a_tilted_plane() {
        let mut pts = Vec::new();
        let radius = 3.0;
        for k in 0..=52 {
            // Along the trace: straight for 20 units, then a 120-degree arc.
            let s = k as f64 * 0.5;
            let (x, y) = if s <= 20.0 {
                (s, 0.0)
            } else {
                let t = (s - 20.0) / radius;
                (20.0 + radius * t.sin(), radius * (1.0 - t.cos()))
            };
            for z in 0..10 {
                pts.push([x, y, -(z as f64) * 0.5]);
            }
        }
        let c = scale(
            pts.iter().fold([0.0; 3], |s, p| add(s, *p)),
            1.0 / pts.len() as f64,
        );
        let rel: Vec<[f64; 3]> = pts.iter().map(|p| sub(*p, c)).collect();
        let mean = [0.0, 1.0, 0.0];
        let (d, m) = facing(&rel, mean, 0.5).expect("normals");
        assert!(m > LEAST_COSINE, "smallest cosine {m}");
        assert!(d[0] < -0.2, "leans against the hook's turn: {d:?}");
    }
}
