//! Polylines from loose segments: a trace comes out of marching squares as
//! one segment per grid cell, and an intersection line is written as a
//! polyline (a GOCAD `PLine`, a DXF `POLYLINE`, a glTF line strip of
//! segments). Neighbouring cells compute their shared crossing from either
//! end of the grid edge, so the two copies of a point can differ in the
//! last bits: ends closer than `eps` are one point.

use super::vec3::dist;

/// The segments joined end to end into polylines, deterministically: ends
/// within `eps` of each other are one point (the first copy in segment
/// order stands for it); open chains come first, each started at its end
/// that comes first in segment order, then closed loops (first point
/// repeated last), each started at its first segment. A point where three or
/// more segments meet ends the chains that reach it. Zero-length segments
/// are dropped.
pub fn chain(segments: &[[[f64; 3]; 2]], eps: f64) -> Vec<Vec<[f64; 3]>> {
    let segments: Vec<[[f64; 3]; 2]> = segments
        .iter()
        .copied()
        .filter(|s| dist(s[0], s[1]) > eps)
        .collect();
    let point = cluster(&segments, eps);
    let nodes = point.iter().copied().max().map_or(0, |m| m + 1);
    // Each point's segments, in segment order.
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (s, ends) in point.chunks_exact(2).enumerate() {
        at[ends[0]].push(s);
        if ends[1] != ends[0] {
            at[ends[1]].push(s);
        }
    }
    let mut used = vec![false; segments.len()];
    let position = |s: usize, end: usize| segments[s][end];
    let mut out = Vec::new();
    // Walks from `node` along unused segments while the path continues
    // through points of exactly two segments.
    let walk = |start_seg: usize, start_node: usize, used: &mut [bool]| {
        let mut line = Vec::new();
        let (mut s, mut node) = (start_seg, start_node);
        let first = if point[2 * s] == node { 0 } else { 1 };
        line.push(position(s, first));
        loop {
            used[s] = true;
            let far = if point[2 * s] == node { 1 } else { 0 };
            node = point[2 * s + far];
            line.push(position(s, far));
            if at[node].len() != 2 {
                break;
            }
            match at[node].iter().copied().find(|&n| !used[n]) {
                Some(next) => s = next,
                None => break,
            }
        }
        line
    };
    // Open chains: from every point that is not a pass-through.
    for s in 0..segments.len() {
        for end in 0..2 {
            let node = point[2 * s + end];
            if !used[s] && at[node].len() != 2 {
                out.push(walk(s, node, &mut used));
            }
        }
    }
    // What is left runs through points of two segments only: closed loops.
    for s in 0..segments.len() {
        if !used[s] {
            let mut line = walk(s, point[2 * s], &mut used);
            let first = line[0];
            if let Some(last) = line.last_mut() {
                *last = first;
            }
            out.push(line);
        }
    }
    out
}

/// The point each segment end belongs to (`2 s + end`), numbered in order
/// of first appearance: ends within `eps` are joined (transitively), found
/// by a sweep along x.
fn cluster(segments: &[[[f64; 3]; 2]], eps: f64) -> Vec<usize> {
    let ends: Vec<[f64; 3]> = segments.iter().flatten().copied().collect();
    let mut parent: Vec<usize> = (0..ends.len()).collect();
    fn root(parent: &mut [usize], mut a: usize) -> usize {
        while parent[a] != a {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        a
    }
    let mut by_x: Vec<usize> = (0..ends.len()).collect();
    by_x.sort_by(|&a, &b| ends[a][0].total_cmp(&ends[b][0]).then(a.cmp(&b)));
    for (k, &a) in by_x.iter().enumerate() {
        for &b in &by_x[k + 1..] {
            if ends[b][0] - ends[a][0] > eps {
                break;
            }
            if dist(ends[a], ends[b]) <= eps {
                let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                // The smaller index stands for the class: first appearance.
                let (lo, hi) = (ra.min(rb), ra.max(rb));
                parent[hi] = lo;
            }
        }
    }
    let mut number = vec![usize::MAX; ends.len()];
    let mut next = 0;
    (0..ends.len())
        .map(|e| {
            let r = root(&mut parent, e);
            if number[r] == usize::MAX {
                number[r] = next;
                next += 1;
            }
            number[r]
        })
        .collect()
}

/// The length of a polyline.
pub fn length(points: &[[f64; 3]]) -> f64 {
    points.windows(2).map(|w| dist(w[0], w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shuffled_segments_with_nearly_equal_ends_make_one_line() {
        let e = 1e-12;
        let segs = [
            [[2.0, 0.0, 0.0], [3.0, 0.0, 0.0]],
            [[1.0 + e, 0.0, 0.0], [0.0, 0.0, 0.0]],
            [[2.0, e, 0.0], [1.0, 0.0, 0.0]],
        ];
        let lines = chain(&segs, 1e-9);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert_eq!(line.len(), 4);
        assert_eq!(length(line), 3.0);
        let xs: Vec<f64> = line.iter().map(|p| p[0].round()).collect();
        assert!(
            xs == [3.0, 2.0, 1.0, 0.0] || xs == [0.0, 1.0, 2.0, 3.0],
            "{xs:?}"
        );
    }

    #[test]
    fn a_loop_closes_and_separate_pieces_stay_apart() {
        let segs = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            [[5.0, 5.0, 0.0], [6.0, 5.0, 0.0]],
            [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            [[1.0, 1.0, 0.0], [0.0, 0.0, 0.0]],
        ];
        let lines = chain(&segs, 1e-9);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].len(), 2);
        assert_eq!(lines[1].len(), 4);
        assert_eq!(lines[1][0], lines[1][3]);
    }
}
