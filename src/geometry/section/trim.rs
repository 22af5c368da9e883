//! A vertical section trimmed to the segment between its line's two ends:
//! polygons clipped to a half-plane on each side (rings rejoined along the
//! cut), polylines cut into the pieces inside.

use super::rings::{nest, tidy_ring};
use super::{Polygon, Polyline};

/// The half-plane kept by a clip: `u >= at` (`keep_above`) or `u <= at`.
#[derive(Clone, Copy)]
struct HalfPlane {
    at: f64,
    keep_above: bool,
}

impl HalfPlane {
    /// The two half-planes that keep `0 <= u <= len`, the section's extent.
    fn span(len: f64) -> [HalfPlane; 2] {
        [
            HalfPlane {
                at: 0.0,
                keep_above: true,
            },
            HalfPlane {
                at: len,
                keep_above: false,
            },
        ]
    }

    /// Signed distance, >= 0 inside; a point exactly on the line is inside
    /// (the line is moved out by an infinitesimal).
    fn s(&self, p: [f64; 2]) -> f64 {
        if self.keep_above {
            p[0] - self.at
        } else {
            self.at - p[0]
        }
    }

    /// Position along the line in the direction that has the inside on its
    /// left: down for `u >= at`, up for `u <= at`.
    fn tau(&self, p: [f64; 2]) -> f64 {
        if self.keep_above {
            -p[1]
        } else {
            p[1]
        }
    }

    /// The crossing of segment a (inside) - b (outside), on the line exactly.
    fn crossing(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let (sa, sb) = (self.s(a), self.s(b));
        let denom = sa - sb;
        let t = if denom > 0.0 {
            (sa / denom).clamp(0.0, 1.0)
        } else {
            0.0
        };
        [self.at, a[1] + t * (b[1] - a[1])]
    }

    /// How the crossing on segment a-b moves along the line as the line moves
    /// out: the tie-break between crossings at the same point.
    fn slope(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let ds = self.s(b) - self.s(a);
        if ds == 0.0 {
            0.0
        } else {
            -(self.tau(b) - self.tau(a)) / ds
        }
    }
}

pub(super) fn clip_polygons(polygons: Vec<Polygon>, len: f64) -> Vec<Polygon> {
    let mut rings: Vec<Vec<[f64; 2]>> = Vec::new();
    for p in polygons {
        rings.push(p.outer);
        rings.extend(p.holes);
    }
    for h in HalfPlane::span(len) {
        rings = clip_rings(rings, h);
    }
    nest(rings)
}

/// Clips oriented rings (outers counter-clockwise, holes clockwise) to a
/// half-plane: the pieces inside, joined along the line from each exit to the
/// next entry in the line's direction.
fn clip_rings(rings: Vec<Vec<[f64; 2]>>, h: HalfPlane) -> Vec<Vec<[f64; 2]>> {
    struct Piece {
        points: Vec<[f64; 2]>,
    }
    struct Crossing {
        tau: f64,
        slope: f64,
        exit: bool,
        piece: usize,
    }
    let mut out = Vec::new();
    let mut pieces: Vec<Piece> = Vec::new();
    let mut crossings: Vec<Crossing> = Vec::new();
    for ring in rings {
        let n = ring.len();
        let ins: Vec<bool> = ring.iter().map(|&p| h.s(p) >= 0.0).collect();
        let Some(first_out) = ins.iter().position(|&i| !i) else {
            out.push(ring);
            continue;
        };
        if ins.iter().all(|&i| !i) {
            continue;
        }
        // Walk from an outside vertex; each run of inside vertices is a piece.
        let mut current: Option<Vec<[f64; 2]>> = None;
        for k in 1..=n {
            let i = (first_out + k) % n;
            let prev = (first_out + k - 1) % n;
            let (a, b) = (ring[prev], ring[i]);
            match (ins[prev], ins[i]) {
                (false, true) => {
                    let c = h.crossing(b, a);
                    crossings.push(Crossing {
                        tau: h.tau(c),
                        slope: h.slope(a, b),
                        exit: false,
                        piece: pieces.len(),
                    });
                    current = Some(vec![c, b]);
                }
                (true, true) => {
                    if let Some(c) = current.as_mut() {
                        c.push(b);
                    }
                }
                (true, false) => {
                    let c = h.crossing(a, b);
                    crossings.push(Crossing {
                        tau: h.tau(c),
                        slope: h.slope(a, b),
                        exit: true,
                        piece: pieces.len(),
                    });
                    let mut pts = current.take().unwrap_or_default();
                    pts.push(c);
                    pieces.push(Piece { points: pts });
                }
                (false, false) => {}
            }
        }
    }
    if pieces.is_empty() {
        return out;
    }
    // Pair each exit with the next entry along the line.
    let mut order: Vec<usize> = (0..crossings.len()).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (&crossings[i], &crossings[j]);
        a.tau
            .total_cmp(&b.tau)
            .then(a.slope.total_cmp(&b.slope))
            .then(b.exit.cmp(&a.exit))
            .then(i.cmp(&j))
    });
    let mut next_piece: Vec<Option<usize>> = vec![None; pieces.len()];
    let mut open_exits: Vec<usize> = Vec::new();
    let mut lone_entries: Vec<usize> = Vec::new();
    for &c in &order {
        let c = &crossings[c];
        if c.exit {
            open_exits.push(c.piece);
        } else if let Some(e) = open_exits.pop() {
            next_piece[e] = Some(c.piece);
        } else {
            lone_entries.push(c.piece);
        }
    }
    // Only inconsistent input leaves any: pair them in order, so rings still close.
    for (e, s) in open_exits.into_iter().zip(lone_entries) {
        next_piece[e] = Some(s);
    }
    let mut used = vec![false; pieces.len()];
    for start in 0..pieces.len() {
        if used[start] {
            continue;
        }
        let mut ring = Vec::new();
        let mut p = start;
        while !used[p] {
            used[p] = true;
            ring.extend_from_slice(&pieces[p].points);
            match next_piece[p] {
                Some(n) => p = n,
                None => break,
            }
        }
        out.extend(tidy_ring(ring));
    }
    out
}

/// Clips a trace to `0 <= u <= len`: the pieces inside.
pub(super) fn clip_polyline(line: Polyline, len: f64) -> Vec<Polyline> {
    let mut lines = vec![line];
    for h in HalfPlane::span(len) {
        lines = lines
            .into_iter()
            .flat_map(|l| clip_polyline_half(l, h))
            .collect();
    }
    lines
}

fn clip_polyline_half(line: Polyline, h: HalfPlane) -> Vec<Polyline> {
    let ins: Vec<bool> = line.points.iter().map(|&p| h.s(p) >= 0.0).collect();
    if ins.iter().all(|&i| i) {
        return vec![line];
    }
    let mut pts = line.points;
    let mut ins = ins;
    if line.closed {
        // Open the loop at an outside vertex, walking back to it at the end.
        let k = ins.iter().position(|&i| !i).unwrap_or(0);
        pts.rotate_left(k);
        ins.rotate_left(k);
        pts.push(pts[0]);
        ins.push(ins[0]);
    }
    let mut out = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    for i in 0..pts.len() {
        if i > 0 {
            let (a, b) = (pts[i - 1], pts[i]);
            match (ins[i - 1], ins[i]) {
                (false, true) => current.push(h.crossing(b, a)),
                (true, false) => {
                    current.push(h.crossing(a, b));
                    out.push(std::mem::take(&mut current));
                }
                _ => {}
            }
        }
        if ins[i] {
            current.push(pts[i]);
        }
    }
    out.push(current);
    out.into_iter()
        .filter_map(|mut p| {
            p.dedup();
            (p.len() >= 2).then_some(Polyline {
                points: p,
                closed: false,
            })
        })
        .collect()
}
