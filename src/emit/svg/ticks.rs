//! Hanging-wall ticks: where a younger fault cuts an older one, a short tick
//! on the younger fault's trace, on the side of its hanging wall, as a
//! geologist marks the downthrown side of a fault on a map.
//!
//! The side is the construction's, not guessed from the drawing: the parts of
//! the older fault that lie in the younger fault's hanging wall are known (a
//! part's `sides`). The tick stands where such a part comes nearest to the
//! younger fault's drawn section, perpendicular to it and pointing the way
//! that part's nearby segments leave the trace; a cut whose hanging-wall part is not drawn within
//! [`REACH`] of the trace gets no tick, so a tick never points across the
//! drawing at a part that is elsewhere.

use super::layout::{round2, PaperPart, Pt};
use super::Source;

/// Length of a tick on paper, in mm.
pub(super) const TICK_MM: f64 = 2.0;
/// Farthest a hanging-wall part may be drawn from the trace, in mm.
const REACH: f64 = 3.0;
/// Points of the hanging-wall parts considered, at most (evenly spaced), so
/// the cost per cut stays bounded by the size of the younger fault's trace.
const SAMPLES: usize = 96;

/// One tick: the fault whose trace carries it, the fault it cuts, and the
/// segment on paper (from the trace towards the hanging wall).
pub(super) struct Tick<'a> {
    pub fault: &'a str,
    pub cuts: &'a str,
    pub color: [f64; 3],
    pub from: Pt,
    pub to: Pt,
}

/// The ticks of every cut the drawing shows, in the network's relation order.
pub(super) fn hanging_wall_ticks<'a>(source: &Source<'a>, parts: &[PaperPart]) -> Vec<Tick<'a>> {
    let mut ticks = Vec::new();
    for cut in &source.cuts {
        let younger = &source.faults[cut.younger];
        let segments: Vec<[Pt; 2]> = younger
            .parts
            .iter()
            .flat_map(|&p| segments_of(&parts[p]))
            .collect();
        let hanging: Vec<Pt> = cut
            .hanging
            .iter()
            .flat_map(|&p| points_of(&parts[p]))
            .collect();
        if segments.is_empty() || hanging.is_empty() {
            continue;
        }
        let step = hanging.len().div_ceil(SAMPLES);
        let mut best: Option<(f64, Pt, [Pt; 2])> = None;
        for &q in hanging.iter().step_by(step) {
            for &s in &segments {
                let (d, f) = foot(q, s);
                if best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, f, s));
                }
            }
        }
        let Some((d, f, [a, b])) = best else { continue };
        if d > REACH {
            continue;
        }
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if len == 0.0 {
            continue;
        }
        let n = [-(b[1] - a[1]) / len, (b[0] - a[0]) / len];
        // Which side of the trace the hanging-wall part lies: the way its
        // segments near the foot leave the trace (a segment ending on the
        // trace adds nothing from that end).
        let across = |q: Pt| (q[0] - f[0]) * n[0] + (q[1] - f[1]) * n[1];
        let side: f64 = cut
            .hanging
            .iter()
            .flat_map(|&p| segments_of(&parts[p]))
            .filter(|&s| foot(f, s).0 <= REACH)
            .map(|[a, b]| across(a) + across(b))
            .sum();
        if side == 0.0 {
            continue;
        }
        let s = side.signum() * TICK_MM;
        let color = younger
            .parts
            .first()
            .map_or([0.3; 3], |&p| source.parts[p].color);
        ticks.push(Tick {
            fault: younger.name,
            cuts: source.faults[cut.older].name,
            color,
            from: [round2(f[0]), round2(f[1])],
            to: [round2(f[0] + s * n[0]), round2(f[1] + s * n[1])],
        });
    }
    ticks
}

/// The segments of a part's drawing: every ring (closed) and line.
fn segments_of(pp: &PaperPart) -> Vec<[Pt; 2]> {
    let mut out = Vec::new();
    let mut add = |pts: &[Pt], closed: bool| {
        out.extend(pts.windows(2).map(|w| [w[0], w[1]]));
        if closed && pts.len() > 2 {
            out.push([pts[pts.len() - 1], pts[0]]);
        }
    };
    for rings in &pp.polygons {
        rings.iter().for_each(|r| add(r, true));
    }
    for (pts, closed) in &pp.lines {
        add(pts, *closed);
    }
    out
}

/// Every point of a part's drawing.
fn points_of(pp: &PaperPart) -> Vec<Pt> {
    let rings = pp.polygons.iter().flatten().flatten();
    rings
        .chain(pp.lines.iter().flat_map(|(l, _)| l))
        .copied()
        .collect()
}

/// The distance from `q` to segment `s`, and the nearest point of `s`.
fn foot(q: Pt, [a, b]: [Pt; 2]) -> (f64, Pt) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = [a[0] + t * dx, a[1] + t * dy];
    ((q[0] - f[0]).hypot(q[1] - f[1]), f)
}

/// Writes the ticks' group, clipped to the frame like the sections; nothing
/// when there are none.
pub(super) fn write(w: &mut String, ticks: &[Tick]) {
    use super::writing::{darker, esc, hex, num};
    use std::fmt::Write;
    if ticks.is_empty() {
        return;
    }
    let _ = writeln!(
        w,
        r#"<g class="hanging-wall" fill="none" stroke-width="0.4" stroke-linecap="round" clip-path="url(#frame-clip)">"#
    );
    for t in ticks {
        let _ = writeln!(
            w,
            r#"<path data-fault="{}" data-cuts="{}" stroke="{}" d="M{} {}L{} {}"/>"#,
            esc(t.fault),
            esc(t.cuts),
            hex(darker(t.color, 0.5)),
            num(t.from[0]),
            num(t.from[1]),
            num(t.to[0]),
            num(t.to[1])
        );
    }
    let _ = writeln!(w, "</g>");
}
