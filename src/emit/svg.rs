//! Profile drawings as SVG: one file per profile, the network cut by the
//! profile's plane (see [`crate::geometry::section`]).
//!
//! The drawing, the same bytes for the same network and profile:
//!
//! - **real units**: `width`/`height` in mm and a viewBox in mm, at a scale
//!   1:N of the model's units (`m`, or `ft`). By default N is the smallest
//!   "nice" scale (1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten)
//!   at which the frame is at most [`DEFAULT_WIDTH_MM`] wide; [`SvgOptions::scale`]
//!   sets N. Vertical sections are not exaggerated.
//! - **the frame** is the model's bounds: x by y for a plan (north, +y, up),
//!   distance 0..length along the line by the bounds' z range for a vertical
//!   section (elevation up, `from` on the left). Coordinate ticks at round
//!   steps in model units are labelled on the left and bottom edges.
//! - **each part's section**, in the network's order: for a body (thickness
//!   above 0) one `<path class="body">` per polygon (outer ring and holes,
//!   `fill-rule="evenodd"`) filled with the fault's colour and stroked darker;
//!   for an open surface one `<path class="trace">` per polyline, stroked in
//!   the fault's colour. Every element of a fault carries `data-fault` (and,
//!   for the section's paths, `data-part`), one element per line, so a change
//!   of one fault changes only its own lines.
//! - **one label per fault** that the profile cuts, beside its longest piece:
//!   greedy placement in construction order over candidate positions along the
//!   piece, keeping to the frame and off the labels already placed (bounding
//!   boxes from a conservative estimate of the text's width) and, among those,
//!   crossing the fewest section lines and covering the least of the fills;
//!   positions farther out, joined to the trace by a leader line, cost more.
//!   A fault with no free position gets no label in the drawing (the legend
//!   still names it). Since labels make way for each other and for the
//!   sections, moving one fault can move a neighbour's label, and nothing
//!   else of the neighbour.
//! - **the legend** lists every fault of `network.order`, so that all profiles
//!   of a network share it: a swatch in the fault's colour (a line for an open
//!   surface) and its name; faults this profile does not cut are listed in
//!   grey with a hollow swatch.
//! - a **title** (the profile's name) and a line saying the plane (elevation,
//!   or the line's ends, length and grid azimuth), the scale, the model's name
//!   and CRS; a **scale bar**; a **north arrow** (grid north, +y) on plans.
//!
//! Section coordinates are rounded to the model tolerance, then to 0.01 mm on
//! paper; attributes are written in a fixed order and text is escaped.
//! Fonts: `font-family="sans-serif"`, nothing external.

use std::fmt::Write;

use crate::build::network::Network;
use crate::geometry::section::{ProfileSpec, Section, SectionPlane};

/// Default largest width of the frame on paper.
pub const DEFAULT_WIDTH_MM: f64 = 250.0;

/// How to draw a profile.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// The scale 1:N; `None` picks a nice one from `width_mm`.
    pub scale: Option<f64>,
    /// Largest frame width on paper, in mm, when `scale` is `None`.
    pub width_mm: f64,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions {
            scale: None,
            width_mm: DEFAULT_WIDTH_MM,
        }
    }
}

/// Millimetres of one model unit at 1:1 (`ft`, otherwise metres).
pub fn mm_per_unit(units: &str) -> f64 {
    match units {
        "ft" => 304.8,
        _ => 1000.0,
    }
}

/// The smallest nice N (1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 8 x 10^k) at which
/// `extent` model units (of `mm_per_unit` mm each) fit in `width_mm`.
pub fn default_scale(extent: f64, mm_per_unit: f64, width_mm: f64) -> f64 {
    const NICE: [f64; 10] = [1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0];
    let raw = extent * mm_per_unit / width_mm;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mut k = raw.log10().floor() as i32 - 1;
    loop {
        let p = 10f64.powi(k);
        for n in NICE {
            let s = n * p;
            // A hair of slack so that an exact fit is not pushed to the next step.
            if s >= raw * (1.0 - 1e-12) {
                return s;
            }
        }
        k += 1;
    }
}

// ---- geometry on paper -------------------------------------------------------------

const FONT_TICK: f64 = 2.5;
const FONT_LABEL: f64 = 2.8;
const FONT_LEGEND: f64 = 3.0;
const FONT_TITLE: f64 = 5.0;
const FONT_SUB: f64 = 3.0;
const MARGIN: f64 = 8.0;
const TICK: f64 = 1.5;

type Pt = [f64; 2];

/// An axis-aligned box on paper: x0 <= x1, y0 <= y1 (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }
    fn grow(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    /// Whether segment a-b meets the box.
    fn meets(&self, a: Pt, b: Pt) -> bool {
        if a[0].max(b[0]) < self.x0
            || a[0].min(b[0]) > self.x1
            || a[1].max(b[1]) < self.y0
            || a[1].min(b[1]) > self.y1
        {
            return false;
        }
        let side = |p: Pt| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let s = [
            side([self.x0, self.y0]),
            side([self.x1, self.y0]),
            side([self.x1, self.y1]),
            side([self.x0, self.y1]),
        ];
        !(s.iter().all(|&v| v > 0.0) || s.iter().all(|&v| v < 0.0))
    }
}

/// The map from the section's 2-D frame to paper.
struct View {
    umin: f64,
    vmax: f64,
    /// mm per model unit.
    k: f64,
    ox: f64,
    oy: f64,
    tol: f64,
}

impl View {
    fn paper(&self, p: Pt) -> Pt {
        let (u, v) = (snap(p[0], self.tol), snap(p[1], self.tol));
        [
            round2(self.ox + (u - self.umin) * self.k),
            round2(self.oy + (self.vmax - v) * self.k),
        ]
    }
}

/// Points on paper (rounded to 0.01 mm) without repeats and without the
/// points that lie within half a hundredth of a millimetre of the chord that
/// skips them (a section through many thin cap triangles crosses many nearly
/// collinear edges); `closed` for a ring, whose seam is simplified where its
/// points are exactly on the line through their neighbours.
fn simplify(pts: Vec<Pt>, closed: bool) -> Vec<Pt> {
    const HALF_UNIT: f64 = 0.005;
    let key = |p: Pt| [(p[0] * 100.0).round() as i64, (p[1] * 100.0).round() as i64];
    let straight = |a: Pt, b: Pt, c: Pt| {
        let (a, b, c) = (key(a), key(b), key(c));
        let cross = (b[0] - a[0]) as i128 * (c[1] - b[1]) as i128
            - (b[1] - a[1]) as i128 * (c[0] - b[0]) as i128;
        cross == 0
    };
    // How far `p` is from the chord a-c (infinite beyond its ends).
    let off = |p: Pt, a: Pt, c: Pt| {
        let (dx, dy) = (c[0] - a[0], c[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        if l2 == 0.0 {
            return f64::INFINITY;
        }
        let t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2;
        if !(0.0..=1.0).contains(&t) {
            return f64::INFINITY;
        }
        ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / l2.sqrt()
    };
    let mut r: Vec<Pt> = pts;
    r.dedup();
    let mut out: Vec<Pt> = Vec::with_capacity(r.len());
    let mut skipped: Vec<Pt> = Vec::new();
    for (i, &p) in r.iter().enumerate() {
        if out.is_empty() || i + 1 == r.len() {
            out.push(p);
            continue;
        }
        let (a, c) = (out[out.len() - 1], r[i + 1]);
        if off(p, a, c) <= HALF_UNIT && skipped.iter().all(|&q| off(q, a, c) <= HALF_UNIT) {
            skipped.push(p);
        } else {
            out.push(p);
            skipped.clear();
        }
    }
    if closed {
        loop {
            let n = out.len();
            // A repeat across the seam, or a straight last point.
            if (n >= 2 && out[0] == out[n - 1])
                || (n >= 3 && straight(out[n - 2], out[n - 1], out[0]))
            {
                out.pop();
            } else if n >= 3 && straight(out[n - 1], out[0], out[1]) {
                out.remove(0);
            } else {
                break;
            }
        }
    }
    out
}

fn snap(v: f64, tol: f64) -> f64 {
    if tol > 0.0 && tol.is_finite() {
        let r = (v / tol).round() * tol;
        if r.is_finite() {
            return r;
        }
    }
    v
}

fn round2(v: f64) -> f64 {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A number on paper: at most two decimals, no trailing zeros.
fn num(v: f64) -> String {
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
fn num_model(v: f64, decimals: usize) -> String {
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

fn hex(c: [f64; 3]) -> String {
    let b = c.map(|v| {
        if v.is_finite() {
            (v.clamp(0.0, 1.0) * 255.0).round() as u8
        } else {
            0
        }
    });
    format!("#{:02x}{:02x}{:02x}", b[0], b[1], b[2])
}

fn darker(c: [f64; 3], f: f64) -> [f64; 3] {
    c.map(|v| v * f)
}

/// Escapes text for XML content and attribute values; characters XML 1.0
/// does not allow become U+FFFD.
fn esc(s: &str) -> String {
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

/// Nice steps 1, 2, 5 x 10^k from `min` up.
fn nice_steps(min: f64) -> impl Iterator<Item = f64> {
    let k0 = if min > 0.0 && min.is_finite() {
        min.log10().floor() as i32 - 1
    } else {
        0
    };
    (k0..k0 + 40)
        .flat_map(|k| [1.0, 2.0, 5.0].map(|n| n * 10f64.powi(k)))
        .filter(move |&s| s >= min * (1.0 - 1e-12))
}

/// The largest nice number (1, 2, 5 x 10^k) at most `max`.
fn nice_floor(max: f64) -> f64 {
    if !(max > 0.0 && max.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powi(max.log10().floor() as i32);
    for n in [5.0, 2.0, 1.0] {
        if n * p <= max * (1.0 + 1e-12) {
            return n * p;
        }
    }
    p
}

fn step_decimals(step: f64) -> usize {
    if step >= 1.0 {
        0
    } else {
        ((-step.log10()).ceil() as usize).min(9)
    }
}

/// Tick values: the multiples of `step` in lo..=hi.
fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    if last < first || last - first > 1000 {
        return Vec::new();
    }
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A step whose labels (of width `width(step)`) fit `min_gap` mm apart.
fn tick_step(extent: f64, k: f64, min_mm: f64, label_mm: impl Fn(f64) -> f64) -> f64 {
    for s in nice_steps(extent / 50.0) {
        if s * k >= min_mm.max(label_mm(s) + 3.0) {
            return s;
        }
    }
    extent
}

// ---- the drawing ------------------------------------------------------------------------

/// A part's section on paper.
struct PaperPart {
    part: usize,
    /// Polygons as rings (outer first), each without a closing point.
    polygons: Vec<Vec<Vec<Pt>>>,
    lines: Vec<(Vec<Pt>, bool)>,
}

/// One SVG drawing of `profile` through `network`.
pub fn profile_svg(network: &Network, profile: &ProfileSpec, options: &SvgOptions) -> String {
    let sections = super::part_sections(network, &profile.kind);
    profile_svg_of(network, profile, &sections, options)
}

/// [`profile_svg`] from sections already computed, one per part in part order
/// ([`super::part_sections`]).
pub fn profile_svg_of(
    network: &Network,
    profile: &ProfileSpec,
    sections: &[Section],
    options: &SvgOptions,
) -> String {
    let info = &network.info;
    let (lo, hi) = info.bounds;
    let plane = profile.kind;
    let (mut umin, mut umax, mut vmin, mut vmax) = match plane {
        SectionPlane::Elevation(_) => (lo[0], hi[0], lo[1], hi[1]),
        SectionPlane::Vertical { .. } => (0.0, plane.length().unwrap_or(0.0), lo[2], hi[2]),
    };
    for (a, b) in [(&mut umin, &mut umax), (&mut vmin, &mut vmax)] {
        if !(a.is_finite() && b.is_finite()) {
            (*a, *b) = (0.0, 1.0);
        } else if *b <= *a {
            (*a, *b) = (*a - 0.5, *a + 0.5);
        }
    }
    let units = info.units.as_str();
    let mpu = mm_per_unit(units);
    let width_mm = if options.width_mm > 0.0 && options.width_mm.is_finite() {
        options.width_mm
    } else {
        DEFAULT_WIDTH_MM
    };
    let scale = match options.scale {
        Some(n) if n > 0.0 && n.is_finite() => n,
        _ => default_scale(umax - umin, mpu, width_mm),
    };
    let k = mpu / scale;
    let fw = round2((umax - umin) * k);
    let fh = round2((vmax - vmin) * k);
    let tol = info.tolerance;

    // Ticks, and the left margin their labels need.
    let xdec = |s: f64| step_decimals(s);
    let xstep = tick_step(umax - umin, k, 15.0, |s| {
        ticks(umin, umax, s)
            .iter()
            .map(|&v| text_width(&num_model(v, xdec(s)), FONT_TICK))
            .fold(0.0, f64::max)
    });
    let ystep = tick_step(vmax - vmin, k, 8.0, |_| FONT_TICK);
    let xticks = ticks(umin, umax, xstep);
    let yticks = ticks(vmin, vmax, ystep);
    let ylabels: Vec<String> = yticks
        .iter()
        .map(|&v| num_model(v, step_decimals(ystep)))
        .collect();
    let ylabel_w = ylabels
        .iter()
        .map(|s| text_width(s, FONT_TICK))
        .fold(0.0, f64::max);
    let ox = round2(MARGIN + FONT_SUB + 2.0 + ylabel_w + 1.0 + TICK);
    let oy = MARGIN + 18.0;
    let frame = Rect {
        x0: ox,
        y0: oy,
        x1: ox + fw,
        y1: oy + fh,
    };
    let view = View {
        umin,
        vmax,
        k,
        ox,
        oy,
        tol,
    };

    // Sections on paper.
    let mut parts: Vec<PaperPart> = Vec::new();
    for (i, section) in sections.iter().enumerate() {
        let mut pp = PaperPart {
            part: i,
            polygons: Vec::new(),
            lines: Vec::new(),
        };
        for poly in &section.polygons {
            let mut rings = Vec::new();
            for (r, ring) in std::iter::once(&poly.outer).chain(&poly.holes).enumerate() {
                let pts = simplify(ring.iter().map(|&p| view.paper(p)).collect(), true);
                if pts.len() >= 3 {
                    rings.push(pts);
                } else if r == 0 {
                    break;
                }
            }
            if !rings.is_empty() {
                pp.polygons.push(rings);
            }
        }
        for line in &section.polylines {
            let pts = simplify(
                line.points.iter().map(|&p| view.paper(p)).collect(),
                line.closed,
            );
            if pts.len() >= 2 {
                pp.lines.push((pts, line.closed));
            }
        }
        parts.push(pp);
    }

    // Faults: the construction order, then any the order does not name.
    let mut faults: Vec<&str> = network.order.iter().map(String::as_str).collect();
    for p in &network.parts {
        if !faults.contains(&p.fault.as_str()) {
            faults.push(&p.fault);
        }
    }

    let labels = place_labels(network, &faults, &parts, &frame);

    // Legend and right column.
    let rx = round2(frame.x1 + 10.0);
    let legend_w = faults
        .iter()
        .map(|f| 8.0 + text_width(f, FONT_LEGEND))
        .fold(text_width("Faults", FONT_LEGEND + 0.5), f64::max);
    let north = matches!(plane, SectionPlane::Elevation(_));
    let legend_top = oy + if north { 20.0 } else { 0.0 };
    let legend_bottom = legend_top + 7.0 + 5.0 * faults.len() as f64;
    let below = frame.y1 + 24.0;
    let width = round2(rx + legend_w + MARGIN);
    let height = round2(below.max(legend_bottom) + MARGIN);

    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="0 0 {} {}" font-family="sans-serif">"#,
        num(width),
        num(height),
        num(width),
        num(height)
    );
    let _ = writeln!(w, "<title>{}</title>", esc(&profile.name));
    let _ = writeln!(
        w,
        r#"<defs><clipPath id="frame-clip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        num(ox),
        num(oy),
        num(fw),
        num(fh)
    );
    let _ = writeln!(
        w,
        r##"<rect class="paper" x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        num(width),
        num(height)
    );

    // Sections, in construction order.
    let _ = writeln!(w, r#"<g class="sections" clip-path="url(#frame-clip)">"#);
    for pp in &parts {
        let part = &network.parts[pp.part];
        let (name, fault) = (esc(&part.name), esc(&part.fault));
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

    // Frame, ticks, tick labels, axis captions.
    let _ = writeln!(
        w,
        r##"<rect class="frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-width="0.3"/>"##,
        num(ox),
        num(oy),
        num(fw),
        num(fh)
    );
    let mut d = String::new();
    for &t in &xticks {
        let x = view.paper([t, vmax])[0];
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
    for &t in &yticks {
        let y = view.paper([umin, t])[1];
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
    for &t in &xticks {
        let x = view.paper([t, vmax])[0];
        let _ = writeln!(
            w,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            num(x),
            num(frame.y1 + TICK + 1.0 + 0.8 * FONT_TICK),
            num_model(t, step_decimals(xstep))
        );
    }
    for (&t, label) in yticks.iter().zip(&ylabels) {
        let y = view.paper([umin, t])[1];
        let _ = writeln!(
            w,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            num(frame.x0 - TICK - 1.0),
            num(y + 0.3 * FONT_TICK),
            label
        );
    }
    let _ = writeln!(w, "</g>");
    let (xcap, ycap) = match plane {
        SectionPlane::Elevation(_) => ("x", "y"),
        SectionPlane::Vertical { .. } => ("distance", "z"),
    };
    let uesc = esc(units);
    let _ = writeln!(
        w,
        r##"<text class="axis" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="middle">{xcap} ({uesc})</text>"##,
        num(ox + fw / 2.0),
        num(frame.y1 + 10.0),
        num(FONT_SUB)
    );
    let ycx = MARGIN + FONT_SUB;
    let ycy = oy + fh / 2.0;
    let _ = writeln!(
        w,
        r##"<text class="axis" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="middle" transform="rotate(-90 {} {})">{ycap} ({uesc})</text>"##,
        num(ycx),
        num(ycy),
        num(FONT_SUB),
        num(ycx),
        num(ycy)
    );

    // Labels, after their leaders.
    let _ = writeln!(
        w,
        r##"<g class="leaders" fill="none" stroke="#444444" stroke-width="0.15">"##
    );
    for l in &labels {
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
    for l in &labels {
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

    // Scale bar.
    let bar_units = nice_floor(0.3 * fw / k);
    let bar = round2(bar_units * k);
    let (bx, by) = (ox, frame.y1 + 15.0);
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
        r##"<text x="{}" y="{}" font-size="{}" fill="#000000">1:{}</text>"##,
        num(bx + bar + 6.0 + end_w / 2.0),
        num(by + 1.5),
        num(FONT_SUB),
        scale_text(scale)
    );
    let _ = writeln!(w, "</g>");

    // North arrow.
    if north {
        let cx = rx + 4.0;
        let top = oy + 4.0;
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

    // Legend, in construction order.
    let _ = writeln!(w, r#"<g class="legend" font-size="{}">"#, num(FONT_LEGEND));
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" font-size="{}" font-weight="bold" fill="#000000">Faults</text>"##,
        num(rx),
        num(legend_top + 3.5),
        num(FONT_LEGEND + 0.5)
    );
    for (i, &fault) in faults.iter().enumerate() {
        let y = legend_top + 7.0 + 5.0 * i as f64;
        let of_fault: Vec<usize> = (0..network.parts.len())
            .filter(|&p| network.parts[p].fault == fault)
            .collect();
        let color = of_fault
            .first()
            .map(|&p| network.parts[p].color)
            .unwrap_or([0.6; 3]);
        let present = of_fault
            .iter()
            .any(|&p| !parts[p].polygons.is_empty() || !parts[p].lines.is_empty());
        let surface =
            !of_fault.is_empty() && of_fault.iter().all(|&p| network.parts[p].thickness <= 0.0);
        let fe = esc(fault);
        if surface {
            let stroke = if present {
                hex(color)
            } else {
                "#aaaaaa".to_string()
            };
            let _ = writeln!(
                w,
                r#"<path data-fault="{fe}" fill="none" stroke="{stroke}" stroke-width="0.6" stroke-linecap="round" d="M{} {}H{}"/>"#,
                num(rx),
                num(y + 1.5),
                num(rx + 5.0)
            );
        } else if present {
            let _ = writeln!(
                w,
                r#"<rect data-fault="{fe}" x="{}" y="{}" width="5" height="3" fill="{}" stroke="{}" stroke-width="0.25"/>"#,
                num(rx),
                num(y),
                hex(color),
                hex(darker(color, 0.6))
            );
        } else {
            let _ = writeln!(
                w,
                r##"<rect data-fault="{fe}" x="{}" y="{}" width="5" height="3" fill="none" stroke="#aaaaaa" stroke-width="0.25"/>"##,
                num(rx),
                num(y)
            );
        }
        let _ = writeln!(
            w,
            r#"<text data-fault="{fe}" x="{}" y="{}" fill="{}">{fe}</text>"#,
            num(rx + 7.0),
            num(y + 2.6),
            if present { "#000000" } else { "#999999" }
        );
    }
    let _ = writeln!(w, "</g>");

    // Title.
    let _ = writeln!(
        w,
        r##"<text class="title" x="{}" y="{}" font-size="{}" font-weight="bold" fill="#000000">{}</text>"##,
        num(MARGIN),
        num(MARGIN + FONT_TITLE),
        num(FONT_TITLE),
        esc(&profile.name)
    );
    let dec = tol_decimals(tol);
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
    sub.push(format!("scale 1:{}", scale_text(scale)));
    if let Some(name) = &info.name {
        sub.push(format!("model {name}"));
    }
    if let Some(crs) = &info.crs {
        sub.push(crs.clone());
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
        for (x, p, anchor) in [(frame.x0, from, Anchor::Start), (frame.x1, to, Anchor::End)] {
            let _ = writeln!(
                w,
                r##"<text class="end" x="{}" y="{}" font-size="{}" fill="#000000" text-anchor="{}">({}, {})</text>"##,
                num(x),
                num(oy - TICK - 1.5),
                num(FONT_TICK),
                anchor.attr(),
                num_model(p[0], dec),
                num_model(p[1], dec)
            );
        }
    }
    let _ = writeln!(w, "</svg>");
    s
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

// ---- labels ----------------------------------------------------------------------------

/// A placed label: the fault, where its text starts (baseline), and the
/// leader line from its trace when it is not right beside it.
struct Label<'a> {
    fault: &'a str,
    color: [f64; 3],
    x: f64,
    y: f64,
    leader: Option<[Pt; 2]>,
}

fn place_labels<'a>(
    network: &Network,
    faults: &[&'a str],
    parts: &[PaperPart],
    frame: &Rect,
) -> Vec<Label<'a>> {
    // Every section line on paper, to keep labels off them.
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
    let areas: Vec<&Vec<Vec<Pt>>> = parts.iter().flat_map(|pp| &pp.polygons).collect();
    // Points of a box inside a filled polygon: a label there hides the fill.
    let covered = |b: &Rect| -> usize {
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
        .filter(|&&p| areas.iter().any(|rings| in_rings(p, rings)))
        .count()
    };
    let inner = frame.grow(-0.8);
    let mut placed: Vec<Rect> = Vec::new();
    let mut labels = Vec::new();
    for &fault in faults {
        // The fault's longest piece on paper.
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
        let Some((len, piece)) = best else {
            continue;
        };
        let w = text_width(fault, FONT_LABEL);
        let h = 1.05 * FONT_LABEL;
        // (score, box, baseline x, baseline y, leader from).
        let mut choice: Option<(usize, Rect, f64, f64, Option<Pt>)> = None;
        // Near the trace first; farther out, with a leader line, at a cost.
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
                let p = point_at(&piece, f * len);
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
                    if choice.as_ref().is_some_and(|c| c.0 <= cost) {
                        break 'search;
                    }
                    let b = Rect {
                        x0: x,
                        y0: top,
                        x1: x + w,
                        y1: top + h,
                    };
                    if !b.inside(&inner) || placed.iter().any(|o| o.grow(0.5).overlaps(&b)) {
                        continue;
                    }
                    let score = cost
                        + 3 * segments.iter().filter(|(a, c)| b.meets(*a, *c)).count()
                        + 8 * covered(&b);
                    if choice.as_ref().is_none_or(|c| score < c.0) {
                        let leader = (cost > 0).then_some(p);
                        choice = Some((score, b, x, top + 0.8 * FONT_LABEL, leader));
                    }
                }
            }
        }
        if let Some((_, b, x, y, leader)) = choice {
            placed.push(b);
            let leader = leader.map(|p| {
                // To the nearest point of the box.
                let q = [p[0].clamp(b.x0, b.x1), p[1].clamp(b.y0, b.y1)];
                [[round2(p[0]), round2(p[1])], [round2(q[0]), round2(q[1])]]
            });
            labels.push(Label {
                fault,
                color: color.unwrap_or([0.0; 3]),
                x: round2(x),
                y: round2(y),
                leader,
            });
        }
    }
    labels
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
