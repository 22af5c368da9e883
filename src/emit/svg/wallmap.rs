//! `<stem>.<excavation>.wallmap.svg`: an excavation's walls, roof and floor
//! laid flat (developed), with the fault zones' traces on them, the
//! convention of tunnel face mapping.
//!
//! The surface is cut open along the middle of the floor and unrolled: the
//! chainage runs left to right along the bottom, the perimeter coordinate `s`
//! (see [`crate::geometry::excavation`]) top to bottom, so that the map reads
//! as seen from inside: the floor's right half at the top, then the right
//! wall, the roof in the middle, the left wall and the floor's left half at
//! the bottom. True scale in both directions (1:N, N nice: the length fits
//! 250 mm, unless the perimeter would then be under 60 mm tall, when the
//! perimeter fits 60 mm and a long tunnel gives a long strip). Each part's
//! traces are one `<path class="trace">` in its fault's colour; the parts
//! are named in a legend, their faults above the frame at the traces' mean
//! chainage. The ends of the excavation are not mapped.

use std::fmt::Write;

use super::layout::{default_scale, mm_per_unit, nice_floor, round2};
use super::writing::{esc, hex, num, num_model};
use crate::construct::network::Network;
use crate::geometry::excavation::crossing::Meeting;
use crate::geometry::excavation::Surface;

const MARGIN: f64 = 8.0;
/// Room to the left of the frame for the surfaces' names.
const LEFT: f64 = 26.0;
/// Room above the frame for the faults' names.
const TOP: f64 = 24.0;

/// The wall map of excavation `e`, from how it meets the parts (`(part,
/// meeting)` in part order).
pub fn wallmap_svg(network: &Network, e: usize, meetings: &[(usize, &Meeting)]) -> String {
    let ex = &network.excavations[e];
    let solid = &ex.solid;
    let (length, perimeter) = (solid.length(), solid.perimeter_length());
    let mm = mm_per_unit(network.info.units);
    let scale = default_scale(length, mm, 250.0).min(default_scale(perimeter, mm, 60.0));
    let k = mm / scale;
    let (fw, fh) = (round2(length * k), round2(perimeter * k));
    let (ox, oy) = (MARGIN + LEFT, MARGIN + TOP);
    let tol = network.info.tolerance;
    let snap = |v: f64| (v / tol).round() * tol;
    let paper = |q: [f64; 2]| [round2(ox + snap(q[0]) * k), round2(oy + snap(q[1]) * k)];
    let legend_x = ox + fw + 10.0;
    let legend_w = meetings
        .iter()
        .map(|(p, _)| 8.0 + super::text_width(&network.parts[*p].name, 3.0))
        .fold(30.0, f64::max);
    let width = round2(legend_x + legend_w + MARGIN);
    let rows = meetings.len() as f64;
    let height = round2((oy + fh + 22.0).max(oy + 7.0 + 5.0 * rows) + MARGIN);

    let mut w = String::new();
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="0 0 {} {}" font-family="sans-serif">"#,
        num(width),
        num(height),
        num(width),
        num(height)
    );
    let _ = writeln!(w, "<title>{} wall map</title>", esc(&ex.name));
    let _ = writeln!(
        w,
        r##"<rect class="paper" x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        num(width),
        num(height)
    );
    bands(&mut w, solid, k, ox, oy, fw);
    for (p, m) in meetings {
        let part = &network.parts[*p];
        if m.traces.is_empty() {
            continue;
        }
        let mut d = String::new();
        for t in &m.traces {
            let (a, b) = (paper(t.a), paper(t.b));
            let _ = write!(
                d,
                "M{} {}L{} {}",
                num(a[0]),
                num(a[1]),
                num(b[0]),
                num(b[1])
            );
        }
        let _ = writeln!(
            w,
            r#"<path class="trace" data-part="{}" data-fault="{}" fill="none" stroke="{}" stroke-width="0.5" stroke-linecap="round" d="{d}"/>"#,
            esc(&part.name),
            esc(network.fault_name(part.fault)),
            hex(part.color)
        );
        let mean =
            m.traces.iter().map(|t| t.a[0] + t.b[0]).sum::<f64>() / (2.0 * m.traces.len() as f64);
        let x = paper([mean, 0.0])[0];
        let _ = writeln!(
            w,
            r##"<text data-part="{}" x="{}" y="{}" font-size="2.5" fill="#000000" transform="rotate(-90 {} {})">{}</text>"##,
            esc(&part.name),
            num(x + 0.9),
            num(oy - 1.5),
            num(x + 0.9),
            num(oy - 1.5),
            esc(network.fault_name(part.fault))
        );
    }
    frame(&mut w, network, length, k, ox, oy, fw, fh);
    legend(&mut w, network, meetings, legend_x, oy);
    let kind = ex.kind.word();
    let units = network.info.units.symbol();
    let _ = writeln!(
        w,
        r##"<text class="title" x="{}" y="{}" font-size="5" font-weight="bold" fill="#000000">{} — wall map</text>"##,
        num(MARGIN),
        num(MARGIN + 5.0),
        esc(&ex.name)
    );
    let _ = writeln!(
        w,
        r##"<text class="subtitle" x="{}" y="{}" font-size="3" fill="#000000">{kind}, {} {units} long, perimeter {} {units}; developed, cut along the floor's middle, seen from inside; scale 1:{}</text>"##,
        num(MARGIN),
        num(MARGIN + 10.0),
        num_model(length, 3),
        num_model(perimeter, 3),
        num_model(scale, 4)
    );
    w.push_str("</svg>\n");
    w
}

/// The surfaces as bands across the frame: a dashed line where one ends and
/// the next begins, the name at the left.
fn bands(
    w: &mut String,
    solid: &crate::geometry::excavation::Solid,
    k: f64,
    ox: f64,
    oy: f64,
    fw: f64,
) {
    let _ = writeln!(w, r#"<g class="surfaces" font-size="2.5">"#);
    let n = solid.edge_surfaces.len();
    let mut start = 0;
    while start < n {
        let s = solid.edge_surfaces[start];
        let mut end = start;
        while end + 1 < n && solid.edge_surfaces[end + 1] == s {
            end += 1;
        }
        let (s0, s1) = (solid.perimeter[start], solid.perimeter[end + 1]);
        let (y0, y1) = (round2(oy + s0 * k), round2(oy + s1 * k));
        if start > 0 {
            let _ = writeln!(
                w,
                r##"<path fill="none" stroke="#9e9e9e" stroke-width="0.2" stroke-dasharray="1 1" d="M{} {}H{}"/>"##,
                num(ox),
                num(y0),
                num(ox + fw)
            );
        }
        let name = if s == Surface::Floor && start == 0 {
            "floor (right half)"
        } else if s == Surface::Floor {
            "floor (left half)"
        } else {
            s.name()
        };
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" text-anchor="end" fill="#424242">{name}</text>"##,
            num(ox - 1.5),
            num((y0 + y1) / 2.0 + 0.9)
        );
        start = end + 1;
    }
    let _ = writeln!(w, "</g>");
}

/// The frame and the chainage ticks along the bottom (`0+050` for 50 m).
#[allow(clippy::too_many_arguments)]
fn frame(
    w: &mut String,
    network: &Network,
    length: f64,
    k: f64,
    ox: f64,
    oy: f64,
    fw: f64,
    fh: f64,
) {
    let _ = writeln!(
        w,
        r##"<rect class="frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-width="0.3"/>"##,
        num(ox),
        num(oy),
        num(fw),
        num(fh)
    );
    // A tick at least every 15 mm.
    let step = nice_floor(length.max(1e-9)).min(nice_step(15.0 / k));
    let _ = writeln!(
        w,
        r#"<g class="chainage" font-size="2.5" text-anchor="middle">"#
    );
    let count = (length / step).floor() as usize;
    for i in 0..=count.min(10_000) {
        let c = i as f64 * step;
        let x = round2(ox + c * k);
        let _ = writeln!(
            w,
            r##"<path stroke="#000000" stroke-width="0.2" d="M{} {}V{}"/>"##,
            num(x),
            num(oy + fh),
            num(oy + fh + 1.5)
        );
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" fill="#000000">{}</text>"##,
            num(x),
            num(oy + fh + 4.5),
            chainage_text(c)
        );
    }
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" fill="#000000">chainage ({})</text>"##,
        num(ox + fw / 2.0),
        num(oy + fh + 9.0),
        network.info.units.symbol()
    );
    let _ = writeln!(w, "</g>");
}

/// The smallest step of 1, 2 or 5 x 10^k at least `min`.
fn nice_step(min: f64) -> f64 {
    let p = 10f64.powf(min.max(1e-9).log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= min)
        .unwrap_or(10.0 * p)
}

/// Chainage as engineers write it: kilometres `+` metres (`1+250`), with
/// decimals only when the step has them.
fn chainage_text(c: f64) -> String {
    let whole = c.round();
    if (c - whole).abs() > 1e-9 {
        return num_model(c, 3);
    }
    let m = whole as i64;
    format!("{}+{:03}", m / 1000, m % 1000)
}

fn legend(w: &mut String, network: &Network, meetings: &[(usize, &Meeting)], x: f64, top: f64) {
    let _ = writeln!(w, r#"<g class="legend" font-size="3">"#);
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" font-weight="bold" fill="#000000">Faults</text>"##,
        num(x),
        num(top + 3.5)
    );
    for (i, (p, _)) in meetings.iter().enumerate() {
        let part = &network.parts[*p];
        let y = top + 7.0 + 5.0 * i as f64;
        let _ = writeln!(
            w,
            r#"<path data-part="{}" fill="none" stroke="{}" stroke-width="0.6" d="M{} {}H{}"/>"#,
            esc(&part.name),
            hex(part.color),
            num(x),
            num(y + 1.5),
            num(x + 5.0)
        );
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" fill="#000000">{}</text>"##,
            num(x + 7.0),
            num(y + 2.6),
            esc(&part.name)
        );
    }
    let _ = writeln!(w, "</g>");
}
