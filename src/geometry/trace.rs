//! Traces: where one fault's sampled mid-surface crosses a level of another
//! fault's signed distance, as line segments (marching squares on the grid).
//! The interaction stage measures with them: the intersection length of a
//! relation, and the offset between the traces of the two sides of a cut.

use super::vec3::{add, dist, scale, sub};

/// Segments of the curve `value = 0` over a grid of `nu x nv` samples (row
/// major, `i * nv + j`), each cell's crossing points joined by linear
/// interpolation along its edges. A saddle cell (four crossings) is joined by
/// the sign of its centre's mean value, so the result depends on the values
/// alone.
pub fn zero_segments(
    nu: usize,
    nv: usize,
    positions: &[[f64; 3]],
    values: &[f64],
) -> Vec<[[f64; 3]; 2]> {
    let mut out = Vec::new();
    let at = |i: usize, j: usize| i * nv + j;
    let cross = |a: usize, b: usize| -> Option<[f64; 3]> {
        let (va, vb) = (values[a], values[b]);
        if (va > 0.0) == (vb > 0.0) {
            return None;
        }
        let t = va / (va - vb);
        Some(add(positions[a], scale(sub(positions[b], positions[a]), t)))
    };
    for i in 0..nu.saturating_sub(1) {
        for j in 0..nv.saturating_sub(1) {
            let c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            let pts: Vec<[f64; 3]> = (0..4).filter_map(|k| cross(c[k], c[(k + 1) % 4])).collect();
            match pts.len() {
                2 => out.push([pts[0], pts[1]]),
                4 => {
                    let centre: f64 = c.iter().map(|&k| values[k]).sum();
                    // Join the crossings around the corners whose sign differs
                    // from the centre's.
                    if (centre > 0.0) == (values[c[0]] > 0.0) {
                        out.push([pts[0], pts[3]]);
                        out.push([pts[1], pts[2]]);
                    } else {
                        out.push([pts[0], pts[1]]);
                        out.push([pts[2], pts[3]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Total length of segments.
pub fn length(segments: &[[[f64; 3]; 2]]) -> f64 {
    segments.iter().map(|s| dist(s[0], s[1])).sum()
}

/// Distance from `p` to the nearest of `segments` (infinite if none).
pub fn distance_to(segments: &[[[f64; 3]; 2]], p: [f64; 3]) -> f64 {
    segments
        .iter()
        .map(|s| {
            let d = sub(s[1], s[0]);
            let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let t = if l2 > 0.0 {
                let w = sub(p, s[0]);
                ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            dist(p, add(s[0], scale(d, t)))
        })
        .fold(f64::INFINITY, f64::min)
}
