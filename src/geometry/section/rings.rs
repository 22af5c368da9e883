//! A section's closed rings made simple (repeated points, spikes and pinches
//! removed) and nested into polygons with holes.

use super::{ring_area, Polygon};
use crate::geometry::FastMap as HashMap;

/// Removes repeated points and back-and-forth spikes (x, y, x) from a cyclic
/// ring, which collapses a ring without area to (almost) nothing.
fn clean_ring(ring: &mut Vec<[f64; 2]>) {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(ring.len());
    for &p in ring.iter() {
        if out.last() == Some(&p) {
            continue;
        }
        if out.len() >= 2 && out[out.len() - 2] == p {
            out.pop();
            continue;
        }
        out.push(p);
    }
    loop {
        let n = out.len();
        // A repeated point across the seam, or a spike at the last point.
        if (n >= 2 && out[n - 1] == out[0]) || (n >= 3 && out[n - 2] == out[0]) {
            out.pop();
        } else if n >= 3 && out[n - 1] == out[1] {
            out.remove(0);
        } else {
            break;
        }
    }
    if out.len() < 3 {
        out.clear();
    }
    *ring = out;
}

/// A ring as simple rings: repeated points and spikes removed, then split at
/// the points it still visits twice (where it pinches, as the limit section
/// does at a saddle or along a face edge-on to the plane), each piece cleaned
/// again. Pieces without three points are dropped.
pub(super) fn tidy_ring(mut ring: Vec<[f64; 2]>) -> Vec<Vec<[f64; 2]>> {
    clean_ring(&mut ring);
    let mut out = Vec::new();
    let mut stack: Vec<[f64; 2]> = Vec::with_capacity(ring.len());
    let mut at: HashMap<[u64; 2], usize> = HashMap::default();
    for p in ring {
        let key = p.map(f64::to_bits);
        if let Some(&j) = at.get(&key) {
            // The loop from the first visit to here is a ring of its own.
            let mut piece: Vec<[f64; 2]> = stack.drain(j..).collect();
            for q in &piece {
                at.remove(&q.map(f64::to_bits));
            }
            clean_ring(&mut piece);
            if piece.len() >= 3 {
                out.push(piece);
            }
        }
        at.insert(key, stack.len());
        stack.push(p);
    }
    clean_ring(&mut stack);
    if stack.len() >= 3 {
        out.push(stack);
    }
    out
}

/// Even-odd point in ring.
fn inside(p: [f64; 2], ring: &[[f64; 2]]) -> bool {
    let mut c = false;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

/// Whether ring `inner` lies inside ring `outer` (rings do not cross): a vote
/// of points along `inner`, edge midpoints, which rarely lie on `outer`.
fn ring_in_ring(inner: &[[f64; 2]], outer: &[[f64; 2]]) -> bool {
    let n = inner.len();
    let samples = n.min(9);
    let mut yes = 0;
    for k in 0..samples {
        let i = k * n / samples;
        let (a, b) = (inner[i], inner[(i + 1) % n]);
        let m = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        if inside(m, outer) {
            yes += 1;
        }
    }
    2 * yes > samples
}

/// Nests rings by containment: outers counter-clockwise, holes clockwise,
/// polygons in the order of their outer rings, holes in ring order. Rings
/// without area are dropped.
pub(super) fn nest(rings: Vec<Vec<[f64; 2]>>) -> Vec<Polygon> {
    let rings: Vec<(Vec<[f64; 2]>, f64)> = rings
        .into_iter()
        .map(|r| {
            let a = ring_area(&r);
            (r, a)
        })
        .filter(|(_, a)| *a != 0.0 && a.is_finite())
        .collect();
    let n = rings.len();
    // Largest first, so that a ring's containers are placed before it.
    let mut by_size: Vec<usize> = (0..n).collect();
    by_size.sort_by(|&i, &j| {
        rings[j]
            .1
            .abs()
            .total_cmp(&rings[i].1.abs())
            .then(i.cmp(&j))
    });
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut depth = vec![0usize; n];
    for (k, &i) in by_size.iter().enumerate() {
        // The smallest ring around i: the last container in size order.
        for &j in by_size[..k].iter().rev() {
            if rings[j].1.abs() > rings[i].1.abs() && ring_in_ring(&rings[i].0, &rings[j].0) {
                parent[i] = Some(j);
                depth[i] = depth[j] + 1;
                break;
            }
        }
    }
    let mut polygon_of: Vec<Option<usize>> = vec![None; n];
    let mut polygons: Vec<Polygon> = Vec::new();
    for i in 0..n {
        if depth[i] % 2 == 0 {
            let mut r = rings[i].0.clone();
            if rings[i].1 < 0.0 {
                r.reverse();
            }
            polygon_of[i] = Some(polygons.len());
            polygons.push(Polygon {
                outer: r,
                holes: Vec::new(),
            });
        }
    }
    for i in 0..n {
        if depth[i] % 2 == 1 {
            let mut r = rings[i].0.clone();
            if rings[i].1 > 0.0 {
                r.reverse();
            }
            if let Some(p) = parent[i].and_then(|j| polygon_of[j]) {
                polygons[p].holes.push(r);
            }
        }
    }
    polygons
}
