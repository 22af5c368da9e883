//! A uniform grid over the paper, the spatial index of label placement: each
//! cell lists the items (section lines, filled polygons, placed labels) whose
//! box may reach it, so a query reads only the cells under its box instead of
//! every item of the drawing.
//!
//! Queries are conservative (they may return items that do not touch the
//! box; every item that does is returned, once) and the callers apply their
//! exact tests to what is returned, so an index changes the time, never the
//! result. Items beyond the grid are kept in its border cells.

use super::layout::{Pt, Rect};

/// Largest number of cells along a side: bounds the memory of a drawing at a
/// huge scale.
const MAX_SIDE: usize = 256;

/// Margin in mm added around every item and query, so that rounding at a
/// cell border never loses an item.
const SLACK: f64 = 1e-6;

pub(super) struct Grid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    /// Per item, the query that returned it last (each item once per query).
    seen: Vec<u32>,
    query: u32,
}

impl Grid {
    /// A grid over `area` with cells of about `cell` mm, fewer and larger
    /// ones when the area is big.
    pub fn new(area: &Rect, cell: f64) -> Grid {
        let (w, h) = ((area.x1 - area.x0).max(0.0), (area.y1 - area.y0).max(0.0));
        let finite = w.is_finite() && h.is_finite() && cell > 0.0;
        let cell = if finite {
            cell.max(w.max(h) / MAX_SIDE as f64)
        } else {
            1.0
        };
        let side = |l: f64| {
            if finite {
                ((l / cell).ceil() as usize).clamp(1, MAX_SIDE)
            } else {
                1
            }
        };
        let (nx, ny) = (side(w), side(h));
        Grid {
            x0: if area.x0.is_finite() { area.x0 } else { 0.0 },
            y0: if area.y0.is_finite() { area.y0 } else { 0.0 },
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
            seen: Vec::new(),
            query: 0,
        }
    }

    /// The cell column or row of coordinate `v` (from origin `o`), clamped
    /// to `0..n`.
    fn index(&self, v: f64, o: f64, n: usize) -> usize {
        let i = ((v - o) / self.cell).floor();
        if i.is_nan() || i < 0.0 {
            0
        } else {
            (i as usize).min(n - 1)
        }
    }

    /// Cells under `r` (grown by the slack): columns and rows, inclusive.
    fn span(&self, r: &Rect) -> (usize, usize, usize, usize) {
        (
            self.index(r.x0 - SLACK, self.x0, self.nx),
            self.index(r.x1 + SLACK, self.x0, self.nx),
            self.index(r.y0 - SLACK, self.y0, self.ny),
            self.index(r.y1 + SLACK, self.y0, self.ny),
        )
    }

    /// Adds item `id` to every cell under `r`.
    pub fn insert_rect(&mut self, id: u32, r: &Rect) {
        let (i0, i1, j0, j1) = self.span(r);
        for j in j0..=j1 {
            for i in i0..=i1 {
                self.cells[j * self.nx + i].push(id);
            }
        }
        if self.seen.len() <= id as usize {
            self.seen.resize(id as usize + 1, 0);
        }
    }

    /// Adds item `id`, the segment a-b, to the cells along it: the segment
    /// in pieces no longer than a cell, each piece by its box, so a long line
    /// fills a strip of cells rather than its whole bounding box.
    pub fn insert_segment(&mut self, id: u32, a: Pt, b: Pt) {
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let pieces = if len.is_finite() {
            ((len / self.cell).ceil() as usize).clamp(1, 4 * MAX_SIDE)
        } else {
            1
        };
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        for k in 0..pieces {
            let (p, q) = (
                at(k as f64 / pieces as f64),
                at((k + 1) as f64 / pieces as f64),
            );
            let (p, q) = if k + 1 == pieces { (p, b) } else { (p, q) };
            let r = Rect {
                x0: p[0].min(q[0]),
                y0: p[1].min(q[1]),
                x1: p[0].max(q[0]),
                y1: p[1].max(q[1]),
            };
            let (i0, i1, j0, j1) = self.span(&r);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    // Neighbouring pieces share cells; an item's cells are
                    // filled before the next item's, so a repeat is last.
                    let cell = &mut self.cells[j * self.nx + i];
                    if cell.last() != Some(&id) {
                        cell.push(id);
                    }
                }
            }
        }
        if self.seen.len() <= id as usize {
            self.seen.resize(id as usize + 1, 0);
        }
    }

    /// Calls `f` once with every item that may reach `r`, until it returns
    /// `false`.
    pub fn query(&mut self, r: &Rect, mut f: impl FnMut(u32) -> bool) {
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.query = 1;
        }
        let (i0, i1, j0, j1) = self.span(r);
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &id in &self.cells[j * self.nx + i] {
                    let s = &mut self.seen[id as usize];
                    if *s != self.query {
                        *s = self.query;
                        if !f(id) {
                            return;
                        }
                    }
                }
            }
        }
    }
}
