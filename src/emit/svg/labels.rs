//! One label per fault the profile cuts, beside its longest piece: greedy
//! placement in construction order over candidate positions along the piece
//! (see the module docs of [`super`] for the rules).

use super::grid::Grid;
use super::layout::{round2, PaperPart, Pt, Rect, FONT_LABEL};
use super::Source;

/// A conservative estimate of the width of `s` in sans-serif at font size
/// `size` (per-character widths a little above DejaVu Sans', the widest common
/// sans-serif), in the same units as `size`. Label placement uses it.
pub fn text_width(s: &str, size: f64) -> f64 {
    s.chars()
        .map(|c| match c {
            'i' | 'l' | 'j' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'I' => 0.32,
            'f' | 't' | 'r' | ' ' | '(' | ')' | '[' | ']' | '-' => 0.44,
            'm' | 'w' | 'M' | 'W' => 1.0,
            'A'..='Z' => 0.8,
            c if (c as u32) >= 0x2e80 => 1.05,
            c if (c as u32) >= 0x80 => 0.8,
            _ => 0.66,
        })
        .sum::<f64>()
        * size
}

/// A placed label: the fault, where its text starts (baseline), and the
/// leader line from its trace when it is not right beside it.
pub(super) struct Label<'a> {
    pub fault: &'a str,
    pub color: [f64; 3],
    pub x: f64,
    pub y: f64,
    pub leader: Option<[Pt; 2]>,
}

/// A position found for a label: its score, box, baseline start, and the
/// point of the trace a leader starts from.
struct Choice {
    score: usize,
    rect: Rect,
    x: f64,
    y: f64,
    leader: Option<Pt>,
}

/// What labels keep off, indexed on paper: every section line, every filled
/// polygon, and the labels placed so far.
struct Obstacles<'p> {
    segments: Vec<(Pt, Pt)>,
    /// The fault (index in the source) each segment belongs to.
    owners: Vec<usize>,
    segment_grid: Grid,
    /// Filled polygons (their rings) and their boxes.
    areas: Vec<(&'p Vec<Vec<Pt>>, Rect)>,
    area_grid: Grid,
    placed: Vec<Rect>,
    placed_grid: Grid,
}

/// A position whose box crosses more section lines than this is not used:
/// a label there is not readable, and in a dense drawing the bound keeps the
/// scoring of a position to a fixed amount of work.
const MAX_CROSSINGS: usize = 10;

/// A label set right beside a trace (no leader) keeps this far (mm) from the
/// lines of other faults, so that it reads as the label of its own.
const NEAR: f64 = 1.5;

/// Cells of the fine grids (lines, labels), in mm: about a label's height.
const FINE_CELL: f64 = 3.0;

impl<'p> Obstacles<'p> {
    fn of(source: &Source, parts: &'p [PaperPart], frame: &Rect) -> Obstacles<'p> {
        let mut segments: Vec<(Pt, Pt)> = Vec::new();
        let mut owners = Vec::new();
        for pp in parts {
            for rings in &pp.polygons {
                for r in rings {
                    for i in 0..r.len() {
                        segments.push((r[i], r[(i + 1) % r.len()]));
                    }
                }
            }
            for (pts, closed) in &pp.lines {
                for w in pts.windows(2) {
                    segments.push((w[0], w[1]));
                }
                if *closed && pts.len() > 2 {
                    segments.push((pts[pts.len() - 1], pts[0]));
                }
            }
            owners.resize(segments.len(), source.parts[pp.part].fault);
        }
        let mut segment_grid = Grid::new(frame, FINE_CELL);
        for (i, &(a, b)) in segments.iter().enumerate() {
            segment_grid.insert_segment(i as u32, a, b);
        }
        let areas: Vec<(&Vec<Vec<Pt>>, Rect)> = parts
            .iter()
            .flat_map(|pp| &pp.polygons)
            .filter_map(|rings| Some((rings, bounding_box(rings.iter().flatten())?)))
            .collect();
        // Polygons go in by their boxes: a coarser grid keeps a long body's
        // box to fewer cells.
        let side = (frame.x1 - frame.x0).max(frame.y1 - frame.y0);
        let mut area_grid = Grid::new(frame, (side / 96.0).max(FINE_CELL));
        for (i, (_, b)) in areas.iter().enumerate() {
            area_grid.insert_rect(i as u32, b);
        }
        Obstacles {
            segments,
            owners,
            segment_grid,
            areas,
            area_grid,
            placed: Vec::new(),
            placed_grid: Grid::new(frame, FINE_CELL),
        }
    }

    /// Whether the box comes within half a millimetre of a placed label.
    fn near_placed(&mut self, b: &Rect) -> bool {
        let placed = &self.placed;
        let mut near = false;
        self.placed_grid.query(&b.grow(0.5), |i| {
            near = placed[i as usize].grow(0.5).overlaps(b);
            !near
        });
        near
    }

    fn place(&mut self, b: Rect) {
        self.placed_grid.insert_rect(self.placed.len() as u32, &b);
        self.placed.push(b);
    }

    /// Whether a line of a fault other than `fault` meets the box.
    fn near_other(&mut self, b: &Rect, fault: usize) -> bool {
        let (segments, owners) = (&self.segments, &self.owners);
        let mut near = false;
        self.segment_grid.query(b, |i| {
            let (a, c) = segments[i as usize];
            near = owners[i as usize] != fault && b.meets(a, c);
            !near
        });
        near
    }

    /// How many section lines the box crosses, counting no further than
    /// `limit`.
    fn crossings(&mut self, b: &Rect, limit: usize) -> usize {
        let segments = &self.segments;
        let mut n = 0;
        self.segment_grid.query(b, |i| {
            let (a, c) = segments[i as usize];
            if b.meets(a, c) {
                n += 1;
            }
            n < limit
        });
        n
    }

    /// Points of a box inside a filled polygon: a label there hides the
    /// fill. Counts no further than `limit`.
    fn covered(&mut self, b: &Rect, limit: usize) -> usize {
        let (xm, ym) = ((b.x0 + b.x1) / 2.0, (b.y0 + b.y1) / 2.0);
        let mut n = 0;
        for p in [
            [b.x0, b.y0],
            [b.x1, b.y0],
            [b.x1, b.y1],
            [b.x0, b.y1],
            [xm, ym],
            [b.x0, ym],
            [b.x1, ym],
        ] {
            if n >= limit {
                break;
            }
            let areas = &self.areas;
            let mut inside = false;
            let at = Rect {
                x0: p[0],
                y0: p[1],
                x1: p[0],
                y1: p[1],
            };
            self.area_grid.query(&at, |i| {
                let (rings, b) = &areas[i as usize];
                // Off the box (with a hair of slack for rounding) is outside.
                inside = at.inside(&b.grow(1e-6)) && in_rings(p, rings);
                !inside
            });
            n += inside as usize;
        }
        n
    }
}

/// One label per fault that has a piece on paper, in the source's order.
pub(super) fn place_labels<'a>(
    source: &Source<'a>,
    parts: &[PaperPart],
    frame: &Rect,
) -> Vec<Label<'a>> {
    let mut obstacles = Obstacles::of(source, parts, frame);
    let inner = frame.grow(-0.8);
    let mut labels = Vec::new();
    for (f, fault) in source.faults.iter().enumerate() {
        let Some((len, piece)) = longest_piece(&fault.parts, parts) else {
            continue;
        };
        let color = fault.parts.first().map(|&p| source.parts[p].color);
        let w = text_width(fault.name, FONT_LABEL);
        let Some(c) = choose(&piece, len, w, f, &inner, &mut obstacles) else {
            continue;
        };
        let b = c.rect;
        obstacles.place(b);
        let leader = c.leader.map(|p| {
            // To the nearest point of the box.
            let q = [p[0].clamp(b.x0, b.x1), p[1].clamp(b.y0, b.y1)];
            [[round2(p[0]), round2(p[1])], [round2(q[0]), round2(q[1])]]
        });
        labels.push(Label {
            fault: fault.name,
            color: color.unwrap_or([0.0; 3]),
            x: round2(c.x),
            y: round2(c.y),
            leader,
        });
    }
    labels
}

/// The longest piece on paper of the parts `of_fault` (closed pieces with
/// their closing point), and its length.
fn longest_piece(of_fault: &[usize], parts: &[PaperPart]) -> Option<(f64, Vec<Pt>)> {
    let mut best: Option<(f64, Vec<Pt>)> = None;
    for pp in of_fault.iter().map(|&p| &parts[p]) {
        let pieces = pp
            .polygons
            .iter()
            .map(|r| {
                let mut c = r[0].clone();
                c.push(r[0][0]);
                c
            })
            .chain(pp.lines.iter().map(|(p, closed)| {
                let mut c = p.clone();
                if *closed {
                    c.push(p[0]);
                }
                c
            }));
        for piece in pieces {
            let len = polyline_length(&piece);
            if best.as_ref().is_none_or(|(l, _)| len > *l) {
                best = Some((len, piece));
            }
        }
    }
    best
}

/// The best free position for a label `w` wide beside `piece` (of length
/// `len`): inside `inner`, off the labels placed, crossing the fewest section
/// lines and covering the least fill. Near the trace first; farther out,
/// with a leader line, at a cost. A candidate stops being scored as soon as
/// it cannot beat the best so far.
fn choose(
    piece: &[Pt],
    len: f64,
    w: f64,
    fault: usize,
    inner: &Rect,
    obstacles: &mut Obstacles,
) -> Option<Choice> {
    let h = 1.05 * FONT_LABEL;
    let mut choice: Option<Choice> = None;
    'search: for (g, cost) in [
        (1.0, 0),
        (5.0, 3),
        (10.0, 6),
        (18.0, 10),
        (30.0, 14),
        (50.0, 18),
    ] {
        for f in [
            0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.05, 0.95, 0.42, 0.58, 0.27, 0.73,
        ] {
            let p = point_at(piece, f * len);
            // (x of the text's start, y of the box's top) around p.
            for (x, top) in [
                (p[0] + g, p[1] - g - h),
                (p[0] - g - w, p[1] - g - h),
                (p[0] + g, p[1] + g),
                (p[0] - g - w, p[1] + g),
                (p[0] - w / 2.0, p[1] - g - h),
                (p[0] - w / 2.0, p[1] + g),
                (p[0] + g, p[1] - h / 2.0),
                (p[0] - g - w, p[1] - h / 2.0),
            ] {
                let best = choice.as_ref().map_or(usize::MAX, |c| c.score);
                if best <= cost {
                    break 'search;
                }
                let b = Rect {
                    x0: x,
                    y0: top,
                    x1: x + w,
                    y1: top + h,
                };
                if !b.inside(inner) || obstacles.near_placed(&b) {
                    continue;
                }
                // Beside a trace, a label must be nearer its own than any other.
                if cost == 0 && obstacles.near_other(&b.grow(NEAR), fault) {
                    continue;
                }
                // The most of each term that still leaves the score below the best.
                let room = best - cost;
                let crossings = obstacles.crossings(&b, room.div_ceil(3).min(MAX_CROSSINGS + 1));
                let score = cost + 3 * crossings;
                if crossings > MAX_CROSSINGS || score >= best {
                    continue;
                }
                let score = score + 8 * obstacles.covered(&b, (best - score).div_ceil(8));
                if score < best {
                    choice = Some(Choice {
                        score,
                        rect: b,
                        x,
                        y: top + 0.8 * FONT_LABEL,
                        leader: (cost > 0).then_some(p),
                    });
                }
            }
        }
    }
    choice
}

/// The box around `pts`, if there are any.
fn bounding_box<'q>(pts: impl Iterator<Item = &'q Pt>) -> Option<Rect> {
    pts.fold(None, |r: Option<Rect>, p| {
        Some(match r {
            None => Rect {
                x0: p[0],
                y0: p[1],
                x1: p[0],
                y1: p[1],
            },
            Some(r) => Rect {
                x0: r.x0.min(p[0]),
                y0: r.y0.min(p[1]),
                x1: r.x1.max(p[0]),
                y1: r.y1.max(p[1]),
            },
        })
    })
}

/// Even-odd inside test over a polygon's rings.
fn in_rings(p: Pt, rings: &[Vec<Pt>]) -> bool {
    let mut inside = false;
    for r in rings {
        for i in 0..r.len() {
            let (a, b) = (r[i], r[(i + 1) % r.len()]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

fn polyline_length(p: &[Pt]) -> f64 {
    p.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

fn point_at(p: &[Pt], at: f64) -> Pt {
    let mut rest = at;
    for w in p.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if l > 0.0 && rest <= l {
            let t = rest / l;
            return [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
        }
        rest -= l;
    }
    p[p.len() - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: Rect = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: 250.0,
        y1: 250.0,
    };

    #[test]
    fn a_dense_grid_finds_every_line_a_box_meets() {
        // 100,000 short lines scattered over a 250 mm plan (10,000 faults
        // on one plan): the line grid, about 20 lines a cell, returns every line
        // a label's box meets, once.
        let mut segments = Vec::new();
        let mut s = 7u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..100_000 {
            let a = [250.0 * next(), 250.0 * next()];
            let b = [a[0] + 2.0 * next() - 1.0, a[1] + 2.0 * next() - 1.0];
            segments.push((a, b));
        }
        let mut grid = Grid::new(&PLAN, FINE_CELL);
        for (i, &(a, b)) in segments.iter().enumerate() {
            grid.insert_segment(i as u32, a, b);
        }
        for k in 0..100 {
            let (x, y) = (240.0 * next(), 245.0 * next());
            let b = Rect {
                x0: x,
                y0: y,
                x1: x + 3.0 + (k % 7) as f64,
                y1: y + 3.0,
            };
            let mut found = Vec::new();
            grid.query(&b, |i| {
                let (p, q) = segments[i as usize];
                if b.meets(p, q) {
                    found.push(i);
                }
                true
            });
            found.sort_unstable();
            let all: Vec<u32> = (0..segments.len() as u32)
                .filter(|&i| b.meets(segments[i as usize].0, segments[i as usize].1))
                .collect();
            assert_eq!(found, all, "box {k}");
        }
    }
}
