//! One label per fault the profile cuts, beside its longest piece: greedy
//! placement in construction order over candidate positions along the piece
//! (see the module docs of [`super`] for the rules).

use super::layout::{round2, PaperPart, Pt, Rect, FONT_LABEL};
use crate::construct::network::Network;
use crate::model::FaultId;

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

/// What labels keep off: every section line and every filled polygon.
struct Obstacles<'p> {
    segments: Vec<(Pt, Pt)>,
    areas: Vec<&'p Vec<Vec<Pt>>>,
}

impl<'p> Obstacles<'p> {
    fn of(parts: &'p [PaperPart]) -> Obstacles<'p> {
        let mut segments: Vec<(Pt, Pt)> = Vec::new();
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
        }
        let areas = parts.iter().flat_map(|pp| &pp.polygons).collect();
        Obstacles { segments, areas }
    }

    /// How many section lines the box crosses.
    fn crossings(&self, b: &Rect) -> usize {
        self.segments
            .iter()
            .filter(|(a, c)| b.meets(*a, *c))
            .count()
    }

    /// Points of a box inside a filled polygon: a label there hides the fill.
    fn covered(&self, b: &Rect) -> usize {
        let (xm, ym) = ((b.x0 + b.x1) / 2.0, (b.y0 + b.y1) / 2.0);
        [
            [b.x0, b.y0],
            [b.x1, b.y0],
            [b.x1, b.y1],
            [b.x0, b.y1],
            [xm, ym],
            [b.x0, ym],
            [b.x1, ym],
        ]
        .iter()
        .filter(|&&p| self.areas.iter().any(|rings| in_rings(p, rings)))
        .count()
    }
}

pub(super) fn place_labels<'a>(
    network: &'a Network,
    faults: &[FaultId],
    parts: &[PaperPart],
    frame: &Rect,
) -> Vec<Label<'a>> {
    let obstacles = Obstacles::of(parts);
    let inner = frame.grow(-0.8);
    let mut placed: Vec<Rect> = Vec::new();
    let mut labels = Vec::new();
    for &id in faults {
        let Some((len, piece, color)) = longest_piece(network, id, parts) else {
            continue;
        };
        let fault = network.fault_name(id);
        let w = text_width(fault, FONT_LABEL);
        let Some(c) = choose(&piece, len, w, &inner, &placed, &obstacles) else {
            continue;
        };
        let b = c.rect;
        placed.push(b);
        let leader = c.leader.map(|p| {
            // To the nearest point of the box.
            let q = [p[0].clamp(b.x0, b.x1), p[1].clamp(b.y0, b.y1)];
            [[round2(p[0]), round2(p[1])], [round2(q[0]), round2(q[1])]]
        });
        labels.push(Label {
            fault,
            color: color.unwrap_or([0.0; 3]),
            x: round2(c.x),
            y: round2(c.y),
            leader,
        });
    }
    labels
}

/// The fault's longest piece on paper (closed pieces with their closing
/// point), its length, and the colour of the fault's first part.
fn longest_piece(
    network: &Network,
    fault: FaultId,
    parts: &[PaperPart],
) -> Option<(f64, Vec<Pt>, Option<[f64; 3]>)> {
    let mut best: Option<(f64, Vec<Pt>)> = None;
    let mut color = None;
    for pp in parts
        .iter()
        .filter(|pp| network.parts[pp.part].fault == fault)
    {
        color.get_or_insert(network.parts[pp.part].color);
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
    best.map(|(len, piece)| (len, piece, color))
}

/// The best free position for a label `w` wide beside `piece` (of length
/// `len`): inside `inner`, off the `placed` labels, crossing the fewest
/// section lines and covering the least fill. Near the trace first; farther
/// out, with a leader line, at a cost.
fn choose(
    piece: &[Pt],
    len: f64,
    w: f64,
    inner: &Rect,
    placed: &[Rect],
    obstacles: &Obstacles,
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
                if choice.as_ref().is_some_and(|c| c.score <= cost) {
                    break 'search;
                }
                let b = Rect {
                    x0: x,
                    y0: top,
                    x1: x + w,
                    y1: top + h,
                };
                if !b.inside(inner) || placed.iter().any(|o| o.grow(0.5).overlaps(&b)) {
                    continue;
                }
                let score = cost + 3 * obstacles.crossings(&b) + 8 * obstacles.covered(&b);
                if choice.as_ref().is_none_or(|c| score < c.score) {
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
