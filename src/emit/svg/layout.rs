//! Where everything goes on paper: the scale, the frame and its ticks, the
//! map from the section's 2-D frame to millimetres, and the sections drawn
//! through that map (rounded and simplified).

use super::writing::num_model;
use super::{text_width, Source, SvgOptions, DEFAULT_WIDTH_MM};
use crate::geometry::section::{Section, SectionPlane};
use crate::model::Units;

pub(super) const FONT_TICK: f64 = 2.5;
pub(super) const FONT_LABEL: f64 = 2.8;
pub(super) const FONT_LEGEND: f64 = 3.0;
pub(super) const FONT_TITLE: f64 = 5.0;
pub(super) const FONT_SUB: f64 = 3.0;
pub(super) const MARGIN: f64 = 8.0;
pub(super) const TICK: f64 = 1.5;

pub(super) type Pt = [f64; 2];

/// Millimetres of one model unit at 1:1.
pub fn mm_per_unit(units: Units) -> f64 {
    match units {
        Units::Feet => 304.8,
        Units::Metres => 1000.0,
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

/// An axis-aligned box on paper: x0 <= x1, y0 <= y1 (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    pub fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }
    pub fn grow(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    /// Whether segment a-b meets the box.
    pub fn meets(&self, a: Pt, b: Pt) -> bool {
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
pub(super) struct View {
    pub umin: f64,
    pub vmax: f64,
    /// mm per model unit, along the frame and (`kv`) up it.
    pub k: f64,
    pub kv: f64,
    pub ox: f64,
    pub oy: f64,
    pub tol: f64,
}

impl View {
    pub fn paper(&self, p: Pt) -> Pt {
        let (u, v) = (snap(p[0], self.tol), snap(p[1], self.tol));
        [
            round2(self.ox + (u - self.umin) * self.k),
            round2(self.oy + (self.vmax - v) * self.kv),
        ]
    }
}

/// The page of one profile: its scale, the frame on paper and its ticks.
pub(super) struct Page<'a> {
    pub plane: SectionPlane,
    pub units: &'a str,
    pub umin: f64,
    pub vmax: f64,
    /// The scale 1:N.
    pub scale: f64,
    /// mm per model unit.
    pub k: f64,
    /// The vertical exaggeration: 1 on a plan and on a true-scale section.
    pub exaggeration: f64,
    /// The frame's width and height on paper.
    pub fw: f64,
    pub fh: f64,
    pub tol: f64,
    pub xstep: f64,
    pub xticks: Vec<f64>,
    pub yticks: Vec<f64>,
    pub ylabels: Vec<String>,
    /// The frame's top left corner.
    pub ox: f64,
    pub oy: f64,
    pub frame: Rect,
    pub view: View,
}

impl<'a> Page<'a> {
    /// The frame of `plane` through the model's bounds, at the options' scale,
    /// the vertical axis of a section stretched by `exaggeration`.
    pub fn new(
        source: &Source<'a>,
        plane: SectionPlane,
        exaggeration: f64,
        options: &SvgOptions,
    ) -> Page<'a> {
        let (lo, hi) = source.bounds;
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
        let units = source.units.symbol();
        let mpu = mm_per_unit(source.units);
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
        let exaggeration = match plane {
            SectionPlane::Vertical { .. } if exaggeration > 0.0 && exaggeration.is_finite() => {
                exaggeration
            }
            _ => 1.0,
        };
        let kv = k * exaggeration;
        let fw = round2((umax - umin) * k);
        let fh = round2((vmax - vmin) * kv);
        let tol = source.tolerance;

        // Ticks, and the left margin their labels need.
        let xdec = |s: f64| step_decimals(s);
        let xstep = tick_step(umax - umin, k, 15.0, |s| {
            ticks(umin, umax, s)
                .iter()
                .map(|&v| text_width(&num_model(v, xdec(s)), FONT_TICK))
                .fold(0.0, f64::max)
        });
        let ystep = tick_step(vmax - vmin, kv, 8.0, |_| FONT_TICK);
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
            kv,
            ox,
            oy,
            tol,
        };
        Page {
            plane,
            units,
            umin,
            vmax,
            scale,
            k,
            exaggeration,
            fw,
            fh,
            tol,
            xstep,
            xticks,
            yticks,
            ylabels,
            ox,
            oy,
            frame,
            view,
        }
    }

    /// Whether this is a plan (which gets a north arrow).
    pub fn is_plan(&self) -> bool {
        matches!(self.plane, SectionPlane::Elevation(_))
    }
}

/// A part's section on paper.
pub(super) struct PaperPart {
    pub part: usize,
    /// Polygons as rings (outer first), each without a closing point.
    pub polygons: Vec<Vec<Vec<Pt>>>,
    pub lines: Vec<(Vec<Pt>, bool)>,
}

impl PaperPart {
    /// Whether the profile shows anything of this part.
    pub fn is_drawn(&self) -> bool {
        !self.polygons.is_empty() || !self.lines.is_empty()
    }
}

/// The sections on paper, one per part in part order: rings with fewer than
/// three points and lines with fewer than two are dropped (a polygon whose
/// outer ring is dropped goes with its holes).
pub(super) fn paper_parts(sections: &[Section], view: &View) -> Vec<PaperPart> {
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
    parts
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

/// A length on paper rounded to 0.01 mm (never -0).
pub(super) fn round2(v: f64) -> f64 {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 {
        0.0
    } else {
        r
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
pub(super) fn nice_floor(max: f64) -> f64 {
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

/// Decimals that show a step of `step` model units.
pub(super) fn step_decimals(step: f64) -> usize {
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
