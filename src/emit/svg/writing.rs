//! Writing the drawing's elements: numbers on paper and in model units,
//! colours, escaped text, and one function per group of the SVG, each
//! writing one element per line in a fixed attribute order.

use std::fmt::Write;

use super::labels::{text_width, Label};
use super::layout::{
    nice_floor, round2, step_decimals, Page, PaperPart, Pt, FONT_LABEL, FONT_SUB, FONT_TICK,
    FONT_TITLE, MARGIN, TICK,
};
use super::Source;
use crate::geometry::section::SectionPlane;

/// A number on paper: at most two decimals, no trailing zeros.
pub(super) fn num(v: f64) -> String {
    let v = round2(v);
    if !v.is_finite() {
        return "0".to_string();
    }
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A number in model units with `decimals` at most, no trailing zeros.
pub(super) fn num_model(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s.chars().all(|c| c == '-' || c == '0' || c == '.') && s.starts_with('-') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Decimals that show the tolerance.
fn tol_decimals(tol: f64) -> usize {
    if tol > 0.0 && tol.is_finite() {
        ((-tol.log10()).ceil().max(0.0) as usize).min(6)
    } else {
        3
    }
}

pub(super) fn hex(c: [f64; 3]) -> String {
    let b = c.map(|v| {
        if v.is_finite() {
            (v.clamp(0.0, 1.0) * 255.0).round() as u8
        } else {
            0
        }
    });
    format!("#{:02x}{:02x}{:02x}", b[0], b[1], b[2])
}

pub(super) fn darker(c: [f64; 3], f: f64) -> [f64; 3] {
    c.map(|v| v * f)
}

/// Escapes text for XML content and attribute values; characters XML 1.0
/// does not allow become U+FFFD.
pub(super) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

#[derive(Clone, Copy, PartialEq)]
enum Anchor {
    Middle,
    Start,
    End,
}

impl Anchor {
    fn attr(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

fn scale_text(n: f64) -> String {
    if n >= 1.0 && n.fract() == 0.0 && n < 1e15 {
        format!("{}", n as u64)
    } else {
        let s = format!("{n:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Path data for rings/polylines on paper.
fn path_d<'a>(pieces: impl Iterator<Item = (&'a [Pt], bool)>) -> String {
    let mut d = String::new();
    for (pts, closed) in pieces {
        for (i, p) in pts.iter().enumerate() {
            let _ = write!(
                d,
                "{}{} {}",
                if i == 0 { 'M' } else { 'L' },
                num(p[0]),
                num(p[1])
            );
        }
        if closed {
            d.push('Z');
        }
    }
    d
}

/// The XML declaration, the `<svg>` element of `width` x `height` mm, its
/// title, the frame's clip path and the white paper.
pub(super) fn header(w: &mut String, page: &Page, title: &str, width: f64, height: f64) {
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="0 0 {} {}" font-family="sans-serif">"#,
        num(width),
        num(height),
        num(width),
        num(height)
    );
    let _ = writeln!(w, "<title>{}</title>", esc(title));
    let _ = writeln!(
        w,
        r#"<defs><clipPath id="frame-clip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        num(page.ox),
        num(page.oy),
        num(page.fw),
        num(page.fh)
    );
    let _ = writeln!(
        w,
        r##"<rect class="paper" x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        num(width),
        num(height)
    );
}

/// The sections, in construction order, clipped to the frame.
pub(super) fn sections(w: &mut String, source: &Source, parts: &[PaperPart]) {
    let _ = writeln!(w, r#"<g class="sections" clip-path="url(#frame-clip)">"#);
    for pp in parts {
        let part = &source.parts[pp.part];
        let (name, fault) = (esc(part.name), esc(source.faults[part.fault].name));
        for rings in &pp.polygons {
            let _ = writeln!(
                w,
                r#"<path class="body" data-part="{name}" data-fault="{fault}" fill="{}" fill-rule="evenodd" stroke="{}" stroke-width="0.25" stroke-linejoin="round" d="{}"/>"#,
                hex(part.color),
                hex(darker(part.color, 0.6)),
                path_d(rings.iter().map(|r| (r.as_slice(), true)))
            );
        }
        for (pts, closed) in &pp.lines {
            let _ = writeln!(
                w,
                r#"<path class="trace" data-part="{name}" data-fault="{fault}" fill="none" stroke="{}" stroke-width="0.6" stroke-linejoin="round" stroke-linecap="round" d="{}"/>"#,
                hex(part.color),
                path_d(std::iter::once((pts.as_slice(), *closed)))
            );
        }
    }
    let _ = writeln!(w, "</g>");
}

/// The frame, its ticks on all four edges and their labels on the left and
/// bottom.
pub(super) fn frame(w: &mut String, page: &Page) {
    let frame = &page.frame;
    let _ = writeln!(
        w,
        r##"<rect class="frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-width="0.3"/>"##,
        num(page.ox),
        num(page.oy),
        num(page.fw),
        num(page.fh)
    );
    let mut d = String::new();
    for &t in &page.xticks {
        let x = page.view.paper([t, page.vmax])[0];
        let _ = write!(
            d,
            "M{} {}V{}M{} {}V{}",
            num(x),
            num(frame.y1),
            num(frame.y1 + TICK),
            num(x),
            num(frame.y0),
            num(frame.y0 - TICK)
        );
    }
    for &t in &page.yticks {
        let y = page.view.paper([page.umin, t])[1];
        let _ = write!(
            d,
            "M{} {}H{}M{} {}H{}",
            num(frame.x0),
            num(y),
            num(frame.x0 - TICK),
            num(frame.x1),
            num(y),
            num(frame.x1 + TICK)
        );
    }
    let _ = writeln!(
        w,
        r##"<path class="ticks" fill="none" stroke="#000000" stroke-width="0.2" d="{d}"/>"##
    );
    let _ = writeln!(
        w,
        r##"<g class="tick-labels" font-size="{}" fill="#000000">"##,
        num(FONT_TICK)
    );
    for &t in &page.xticks {
        let x = page.view.paper([t, page.vmax])[0];
        let _ = writeln!(
            w,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            num(x),
            num(frame.y1 + TICK + 1.0 + 0.8 * FONT_TICK),
            num_model(t, step_decimals(page.xstep))
        );
    }
    for (&t, label) in page.yticks.iter().zip(&page.ylabels) {
        let y = page.view.paper([page.umin, t])[1];
        let _ = writeln!(
            w,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            num(frame.x0 - TICK - 1.0),
            num(y + 0.3 * FONT_TICK),
            label
        );
    }
    let _ = writeln!(w, "</g>");
}

/// The axis captions: below the frame, and rotated on its left.
pub(super) fn axes(w: &mut String, page: &Page) {
    let (xcap, ycap) = match page.plane {
        SectionPlane::Elevation(_) => ("x", "y"),
        SectionPlane::Vertical { .. } => ("distance", "z"),
    };
    let uesc = esc(page.units);
    let yunits = if page.exaggeration == 1.0 {
        uesc.clone()
    } else {
        format!(
            "{uesc}, {}\u{d7} exaggerated",
            scale_text(page.exaggeration)
        )
    };
    let _ = writeln!(
        w,
        r##"<text class="axis" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="middle">{xcap} ({uesc})</text>"##,
        num(page.ox + page.fw / 2.0),
        num(page.frame.y1 + 10.0),
        num(FONT_SUB)
    );
    let ycx = MARGIN + FONT_SUB;
    let ycy = page.oy + page.fh / 2.0;
    let _ = writeln!(
        w,
        r##"<text class="axis" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="middle" transform="rotate(-90 {} {})">{ycap} ({yunits})</text>"##,
        num(ycx),
        num(ycy),
        num(FONT_SUB),
        num(ycx),
        num(ycy)
    );
}

/// The fault labels, after their leader lines.
pub(super) fn labels(w: &mut String, labels: &[Label]) {
    let _ = writeln!(
        w,
        r##"<g class="leaders" fill="none" stroke="#444444" stroke-width="0.15">"##
    );
    for l in labels {
        if let Some([p, q]) = l.leader {
            let _ = writeln!(
                w,
                r#"<path data-fault="{}" d="M{} {}L{} {}"/>"#,
                esc(l.fault),
                num(p[0]),
                num(p[1]),
                num(q[0]),
                num(q[1])
            );
        }
    }
    let _ = writeln!(w, "</g>");
    let _ = writeln!(
        w,
        r##"<g class="labels" font-size="{}" stroke="#ffffff" stroke-width="0.6" stroke-linejoin="round" paint-order="stroke">"##,
        num(FONT_LABEL)
    );
    for l in labels {
        let _ = writeln!(
            w,
            r#"<text class="label" data-fault="{}" x="{}" y="{}" fill="{}">{}</text>"#,
            esc(l.fault),
            num(l.x),
            num(l.y),
            hex(darker(l.color, 0.5)),
            esc(l.fault)
        );
    }
    let _ = writeln!(w, "</g>");
}

/// A scale bar below the frame, about 30 % of its width, in four parts, and
/// the scale 1:N beside it.
pub(super) fn scale_bar(w: &mut String, page: &Page) {
    let units = page.units;
    let bar_units = nice_floor(0.3 * page.fw / page.k);
    let bar = round2(bar_units * page.k);
    let (bx, by) = (page.ox, page.frame.y1 + 15.0);
    let _ = writeln!(w, r#"<g class="scale-bar">"#);
    for i in 0..4 {
        let fill = if i % 2 == 0 { "#000000" } else { "#ffffff" };
        let _ = writeln!(
            w,
            r##"<rect x="{}" y="{}" width="{}" height="1.5" fill="{fill}" stroke="#000000" stroke-width="0.2"/>"##,
            num(bx + bar * i as f64 / 4.0),
            num(by),
            num(bar / 4.0)
        );
    }
    let bar_dec = step_decimals(bar_units);
    let end_w = text_width(
        &format!("{} {units}", num_model(bar_units, bar_dec)),
        FONT_TICK,
    );
    for (x, text, anchor) in [
        (bx, "0".to_string(), Anchor::Middle),
        (
            bx + bar / 2.0,
            num_model(bar_units / 2.0, bar_dec + 1),
            Anchor::Middle,
        ),
        (
            bx + bar,
            format!("{} {}", num_model(bar_units, bar_dec), units),
            Anchor::Middle,
        ),
    ] {
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="{}">{}</text>"##,
            num(x),
            num(by + 1.5 + 1.0 + 0.8 * FONT_TICK),
            num(FONT_TICK),
            anchor.attr(),
            esc(&text)
        );
    }
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" font-size="{}" fill="#000000">{}</text>"##,
        num(bx + bar + 6.0 + end_w / 2.0),
        num(by + 1.5),
        num(FONT_SUB),
        esc(&scales(page))
    );
    let _ = writeln!(w, "</g>");
}

/// `1:N`, or on an exaggerated section the horizontal and vertical scales.
fn scales(page: &Page) -> String {
    if page.exaggeration == 1.0 {
        format!("1:{}", scale_text(page.scale))
    } else {
        format!(
            "H 1:{}, V 1:{} (vertical exaggeration {}\u{d7})",
            scale_text(page.scale),
            scale_text(page.scale / page.exaggeration),
            scale_text(page.exaggeration)
        )
    }
}

/// A north arrow (grid north, +y) at the top of the right column at `rx`.
pub(super) fn north_arrow(w: &mut String, page: &Page, rx: f64) {
    let cx = rx + 4.0;
    let top = page.oy + 4.0;
    let _ = writeln!(w, r#"<g class="north-arrow">"#);
    let _ = writeln!(
        w,
        r##"<path fill="#000000" stroke="#000000" stroke-width="0.2" stroke-linejoin="round" d="M{} {}L{} {}L{} {}Z"/>"##,
        num(cx),
        num(top),
        num(cx),
        num(top + 7.0),
        num(cx - 3.0),
        num(top + 10.0)
    );
    let _ = writeln!(
        w,
        r##"<path fill="#ffffff" stroke="#000000" stroke-width="0.2" stroke-linejoin="round" d="M{} {}L{} {}L{} {}Z"/>"##,
        num(cx),
        num(top),
        num(cx + 3.0),
        num(top + 10.0),
        num(cx),
        num(top + 7.0)
    );
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="middle">N</text>"##,
        num(cx),
        num(top - 1.0),
        num(FONT_SUB)
    );
    let _ = writeln!(w, "</g>");
}

/// The title, the line saying the plane, scale, model and CRS, and on a
/// vertical section the coordinates of its two ends above the frame.
pub(super) fn title(w: &mut String, page: &Page, name: &str, source: &Source) {
    let units = page.units;
    let plane = page.plane;
    let _ = writeln!(
        w,
        r##"<text class="title" x="{}" y="{}" font-size="{}" font-weight="bold" fill="#000000">{}</text>"##,
        num(MARGIN),
        num(MARGIN + FONT_TITLE),
        num(FONT_TITLE),
        esc(name)
    );
    let dec = tol_decimals(page.tol);
    let mut sub = vec![match plane {
        SectionPlane::Elevation(z) => format!("plan at z = {} {units}", num_model(z, dec)),
        SectionPlane::Vertical { from, to } => {
            let az = (to[0] - from[0]).atan2(to[1] - from[1]).to_degrees();
            let az = if az < 0.0 { az + 360.0 } else { az };
            format!(
                "section from ({}, {}) to ({}, {}), {} {units} long, azimuth {}°",
                num_model(from[0], dec),
                num_model(from[1], dec),
                num_model(to[0], dec),
                num_model(to[1], dec),
                num_model(plane.length().unwrap_or(0.0), dec.min(2)),
                num_model(az, 1)
            )
        }
    }];
    sub.push(format!("scale {}", scales(page)));
    if let Some(name) = source.name {
        sub.push(format!("model {name}"));
    }
    if let Some(crs) = source.crs {
        sub.push(crs.to_string());
    }
    let _ = writeln!(
        w,
        r##"<text class="subtitle" x="{}" y="{}" font-size="{}" fill="#333333">{}</text>"##,
        num(MARGIN),
        num(MARGIN + FONT_TITLE + 5.5),
        num(FONT_SUB),
        esc(&sub.join(" · "))
    );
    if let SectionPlane::Vertical { from, to } = plane {
        for (x, p, anchor) in [
            (page.frame.x0, from, Anchor::Start),
            (page.frame.x1, to, Anchor::End),
        ] {
            let _ = writeln!(
                w,
                r##"<text class="end" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="{}">({}, {})</text>"##,
                num(x),
                num(page.oy - TICK - 1.5),
                num(FONT_TICK),
                anchor.attr(),
                num_model(p[0], dec),
                num_model(p[1], dec)
            );
        }
    }
}
