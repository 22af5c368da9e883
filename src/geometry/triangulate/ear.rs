//! Ear clipping of one polygon with its holes bridged in: a circular doubly
//! linked list of nodes and a bucket grid over them for the ear tests.

use super::loops::within;
use super::{cmp_uv, dist2, same_direction};
use crate::geometry::predicates::orient2d;

/// Corners turning less than this (as the sine of the angle) are clipped only
/// when no other ear is left.
const STRAIGHT: f64 = 1e-9;

/// A polygon (with its holes bridged in) as a circular doubly linked list of
/// nodes, and a bucket grid over the nodes for the ear tests.
pub(super) struct Polygon<'a> {
    points: &'a [[f64; 2]],
    /// Point pairs (lower id first) no diagonal may join.
    forbidden: &'a [(u32, u32)],
    id: Vec<u32>,
    prev: Vec<u32>,
    next: Vec<u32>,
    alive: Vec<bool>,
    start: u32,
    len: usize,
    grid: Grid,
}

struct Grid {
    min: [f64; 2],
    scale: [f64; 2],
    dims: [usize; 2],
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn cell(&self, p: [f64; 2], k: usize) -> usize {
        (((p[k] - self.min[k]) * self.scale[k]) as usize).min(self.dims[k] - 1)
    }
}

impl<'a> Polygon<'a> {
    pub(super) fn new(
        points: &'a [[f64; 2]],
        forbidden: &'a [(u32, u32)],
        outer: &[u32],
        holes: &[&[u32]],
    ) -> Polygon<'a> {
        let total = outer.len() + holes.iter().map(|h| h.len()).sum::<usize>();
        let mut poly = Polygon {
            points,
            forbidden,
            id: Vec::with_capacity(total + 2 * holes.len()),
            prev: Vec::with_capacity(total + 2 * holes.len()),
            next: Vec::with_capacity(total + 2 * holes.len()),
            alive: Vec::with_capacity(total + 2 * holes.len()),
            start: 0,
            len: outer.len(),
            grid: Grid {
                min: [0.0; 2],
                scale: [0.0; 2],
                dims: [1, 1],
                cell_start: Vec::new(),
                items: Vec::new(),
            },
        };
        poly.ring(outer);
        let mut hole_starts: Vec<(u32, usize)> = Vec::with_capacity(holes.len());
        for h in holes {
            let first = poly.ring(h);
            // The hole's leftmost (then lowest) node.
            let left = (first..first + h.len() as u32)
                .min_by(|&x, &y| cmp_uv(poly.pt(x), poly.pt(y)))
                .expect("a hole has nodes");
            hole_starts.push((left, h.len()));
        }
        hole_starts.sort_by(|x, y| cmp_uv(poly.pt(x.0), poly.pt(y.0)).then(x.0.cmp(&y.0)));
        for (h, n) in hole_starts {
            poly.bridge(h);
            poly.len += n + 2;
        }
        poly.build_grid();
        poly
    }

    fn pt(&self, n: u32) -> [f64; 2] {
        self.points[self.id[n as usize] as usize]
    }

    /// Appends a ring of nodes; returns its first node.
    fn ring(&mut self, ids: &[u32]) -> u32 {
        let first = self.id.len() as u32;
        let n = ids.len() as u32;
        for (k, &i) in ids.iter().enumerate() {
            let k = k as u32;
            self.id.push(i);
            self.prev.push(first + (k + n - 1) % n);
            self.next.push(first + (k + 1) % n);
            self.alive.push(true);
        }
        first
    }

    /// Links the hole ring through node `h` into the outer ring, through the
    /// nearest outer node that sees `h`.
    fn bridge(&mut self, h: u32) {
        let ph = self.pt(h);
        let mut cands: Vec<(f64, u32)> = Vec::new();
        let mut m = self.start;
        loop {
            let pm = self.pt(m);
            if pm != ph {
                let d = (pm[0] - ph[0]).powi(2) + (pm[1] - ph[1]).powi(2);
                cands.push((d, m));
            }
            m = self.next[m as usize];
            if m == self.start {
                break;
            }
        }
        cands.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let chosen = cands
            .iter()
            .map(|&(_, m)| m)
            .find(|&m| {
                let pm = self.pt(m);
                self.in_wedge(m, ph) && self.in_wedge(h, pm) && !self.blocked(pm, ph)
            })
            // Only for invalid input (nothing sees the hole): the nearest node.
            .or_else(|| cands.first().map(|&(_, m)| m));
        let Some(m) = chosen else { return };
        // m -> h ... (hole) ... h2 -> m2 -> (old m.next)
        let m2 = self.clone_node(m);
        let h2 = self.clone_node(h);
        let (mn, hp) = (self.next[m as usize], self.prev[h as usize]);
        self.next[m as usize] = h;
        self.prev[h as usize] = m;
        self.next[m2 as usize] = mn;
        self.prev[mn as usize] = m2;
        self.next[h2 as usize] = m2;
        self.prev[m2 as usize] = h2;
        self.next[hp as usize] = h2;
        self.prev[h2 as usize] = hp;
    }

    fn clone_node(&mut self, n: u32) -> u32 {
        let r = self.id.len() as u32;
        self.id.push(self.id[n as usize]);
        self.prev.push(u32::MAX);
        self.next.push(u32::MAX);
        self.alive.push(true);
        r
    }

    /// Whether the direction from node `n` to `q` points strictly into the
    /// polygon's interior (which is on the left of its edges) at `n`.
    fn in_wedge(&self, n: u32, q: [f64; 2]) -> bool {
        let (p, x, nx) = (
            self.pt(self.prev[n as usize]),
            self.pt(n),
            self.pt(self.next[n as usize]),
        );
        let (l1, l2) = (orient2d(p, x, q) > 0.0, orient2d(x, nx, q) > 0.0);
        if orient2d(p, x, nx) > 0.0 {
            l1 && l2
        } else {
            l1 || l2
        }
    }

    /// Whether the segment `a`-`b` meets any edge other than at its own ends.
    fn blocked(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (lo, hi) = (
            [a[0].min(b[0]), a[1].min(b[1])],
            [a[0].max(b[0]), a[1].max(b[1])],
        );
        (0..self.id.len() as u32).any(|n| {
            if !self.alive[n as usize] || self.next[n as usize] == u32::MAX {
                return false;
            }
            let (p, q) = (self.pt(n), self.pt(self.next[n as usize]));
            if p[0].max(q[0]) < lo[0]
                || p[0].min(q[0]) > hi[0]
                || p[1].max(q[1]) < lo[1]
                || p[1].min(q[1]) > hi[1]
            {
                return false;
            }
            let (o1, o2) = (orient2d(a, b, p), orient2d(a, b, q));
            let (o3, o4) = (orient2d(p, q, a), orient2d(p, q, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return true;
            }
            let inside = |s: [f64; 2], t: [f64; 2], o: f64, x: [f64; 2]| {
                o == 0.0 && x != s && x != t && within(s, t, x)
            };
            inside(a, b, o1, p) || inside(a, b, o2, q) || inside(p, q, o3, a) || inside(p, q, o4, b)
        })
    }

    fn build_grid(&mut self) {
        let nodes: Vec<u32> = (0..self.id.len() as u32)
            .filter(|&n| self.alive[n as usize])
            .collect();
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for &n in &nodes {
            let p = self.pt(n);
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let cells = (2 * nodes.len()).max(1) as f64;
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let (wide, tall) = (w > 0.0, h > 0.0);
        let nx = if nodes.len() < 24 || !wide {
            1.0
        } else if !tall {
            cells
        } else {
            (cells * w / h).sqrt().ceil().clamp(1.0, cells)
        };
        let ny = if nodes.len() < 24 || !tall {
            1.0
        } else {
            (cells / nx).ceil().clamp(1.0, cells)
        };
        let dims = [nx as usize, ny as usize];
        let scale = [
            if w > 0.0 { nx / w } else { 0.0 },
            if h > 0.0 { ny / h } else { 0.0 },
        ];
        let mut grid = Grid {
            min: lo,
            scale,
            dims,
            cell_start: vec![0; dims[0] * dims[1] + 1],
            items: vec![0; nodes.len()],
        };
        let cell_of = |g: &Grid, p: [f64; 2]| g.cell(p, 1) * g.dims[0] + g.cell(p, 0);
        for &n in &nodes {
            let c = cell_of(&grid, self.pt(n));
            grid.cell_start[c + 1] += 1;
        }
        for c in 0..dims[0] * dims[1] {
            grid.cell_start[c + 1] += grid.cell_start[c];
        }
        let mut fill = grid.cell_start.clone();
        for &n in &nodes {
            let c = cell_of(&grid, self.pt(n));
            grid.items[fill[c] as usize] = n;
            fill[c] += 1;
        }
        self.grid = grid;
    }

    fn remove(&mut self, n: u32) {
        let (p, q) = (self.prev[n as usize], self.next[n as usize]);
        self.next[p as usize] = q;
        self.prev[q as usize] = p;
        self.alive[n as usize] = false;
        if self.start == n {
            self.start = q;
        }
        self.len -= 1;
    }

    fn emit(&self, a: u32, b: u32, c: u32, out: &mut Vec<[u32; 3]>) {
        let t = [
            self.id[a as usize],
            self.id[b as usize],
            self.id[c as usize],
        ];
        if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
            out.push(t);
        }
    }

    /// Ear clipping.
    pub(super) fn clip_ears(&mut self, out: &mut Vec<[u32; 3]>) {
        if self.len < 3 {
            return;
        }
        let mut ear = self.start;
        let mut stop = ear;
        while self.len > 3 {
            let (a, c) = (self.prev[ear as usize], self.next[ear as usize]);
            if self.is_ear(a, ear, c, true) {
                self.emit(a, ear, c, out);
                self.remove(ear);
                ear = self.next[c as usize];
                stop = ear;
                continue;
            }
            ear = c;
            if ear == stop {
                // No well-shaped ear in a whole turn: take the best-shaped
                // valid one, or (only for invalid input) the first convex
                // corner, which still keeps the cap's boundary (and so the
                // body's closedness and volume) right.
                let n = self.best_ear(stop);
                let (p, q) = (self.prev[n as usize], self.next[n as usize]);
                self.emit(p, n, q, out);
                self.remove(n);
                ear = q;
                stop = ear;
            }
        }
        let (a, c) = (self.prev[ear as usize], self.next[ear as usize]);
        self.emit(a, ear, c, out);
    }

    /// The valid ear with the largest smallest angle, else the first convex
    /// corner, else `start`.
    fn best_ear(&self, start: u32) -> u32 {
        let (mut best, mut best_q) = (None, f64::NEG_INFINITY);
        let mut convex = None;
        let mut n = start;
        loop {
            let (p, q) = (self.prev[n as usize], self.next[n as usize]);
            let (pp, pn, pq) = (self.pt(p), self.pt(n), self.pt(q));
            let turn = orient2d(pp, pn, pq);
            if turn > 0.0 {
                convex.get_or_insert(n);
                if self.is_ear(p, n, q, false) {
                    let mut l = [dist2(pp, pn), dist2(pn, pq), dist2(pq, pp)];
                    l.sort_by(f64::total_cmp);
                    let quality = turn / (l[1] * l[2]).sqrt();
                    if quality > best_q {
                        (best, best_q) = (Some(n), quality);
                    }
                }
            }
            n = q;
            if n == start {
                break;
            }
        }
        best.or(convex).unwrap_or(start)
    }

    /// Whether the corner at node `b` is an ear: strictly convex, with no other
    /// node in the closed triangle, and no edge from a node at one of its
    /// corners pointing into it (or along the new diagonal). When `careful`,
    /// also not within [`STRAIGHT`] of a straight angle, nor with a node that
    /// close to the new diagonal (which would leave a sliver to clip later).
    fn is_ear(&self, a: u32, b: u32, c: u32, careful: bool) -> bool {
        let (pa, pb, pc) = (self.pt(a), self.pt(b), self.pt(c));
        let turn = orient2d(pa, pb, pc);
        if turn <= 0.0 {
            return false;
        }
        if !self.forbidden.is_empty() {
            let (x, y) = (self.id[a as usize], self.id[c as usize]);
            if self.forbidden.binary_search(&(x.min(y), x.max(y))).is_ok() {
                return false;
            }
        }
        let mut lo = [pa[0].min(pb[0]).min(pc[0]), pa[1].min(pb[1]).min(pc[1])];
        let mut hi = [pa[0].max(pb[0]).max(pc[0]), pa[1].max(pb[1]).max(pc[1])];
        let diagonal = dist2(pc, pa);
        if careful {
            if turn * turn <= STRAIGHT * STRAIGHT * dist2(pa, pb) * dist2(pb, pc) {
                return false;
            }
            let margin = STRAIGHT * (hi[0] - lo[0]).max(hi[1] - lo[1]);
            lo = [lo[0] - margin, lo[1] - margin];
            hi = [hi[0] + margin, hi[1] + margin];
        }
        let g = &self.grid;
        let (x0, x1) = (g.cell(lo, 0), g.cell(hi, 0));
        let (y0, y1) = (g.cell(lo, 1), g.cell(hi, 1));
        for cy in y0..=y1 {
            let row = cy * g.dims[0];
            let items =
                &g.items[g.cell_start[row + x0] as usize..g.cell_start[row + x1 + 1] as usize];
            for &n in items {
                if n == a || n == b || n == c || !self.alive[n as usize] {
                    continue;
                }
                let p = self.pt(n);
                if p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] {
                    continue;
                }
                let blocks = if p == pa {
                    self.points_into(n, pa, pb, pc, Some(pc))
                } else if p == pb {
                    self.points_into(n, pb, pc, pa, None)
                } else if p == pc {
                    self.points_into(n, pc, pa, pb, Some(pa))
                } else {
                    let o = orient2d(pc, pa, p);
                    (o >= 0.0 && orient2d(pa, pb, p) >= 0.0 && orient2d(pb, pc, p) >= 0.0)
                        || (careful && o * o <= STRAIGHT * STRAIGHT * diagonal * diagonal && {
                            let t =
                                (p[0] - pc[0]) * (pa[0] - pc[0]) + (p[1] - pc[1]) * (pa[1] - pc[1]);
                            t >= 0.0 && t <= diagonal
                        })
                };
                if blocks {
                    return false;
                }
            }
        }
        true
    }

    /// For node `n` at the corner `x` of an ear whose angle there runs
    /// counter-clockwise from `x -> y1` to `x -> y2`: whether one of its edges
    /// points strictly into that angle, or along `x -> diagonal`.
    fn points_into(
        &self,
        n: u32,
        x: [f64; 2],
        y1: [f64; 2],
        y2: [f64; 2],
        diagonal: Option<[f64; 2]>,
    ) -> bool {
        [self.prev[n as usize], self.next[n as usize]]
            .into_iter()
            .any(|m| {
                let q = self.pt(m);
                if q == x {
                    return false;
                }
                if orient2d(x, y1, q) > 0.0 && orient2d(x, y2, q) < 0.0 {
                    return true;
                }
                diagonal.is_some_and(|d| orient2d(x, d, q) == 0.0 && same_direction(x, d, q))
            })
    }
}
