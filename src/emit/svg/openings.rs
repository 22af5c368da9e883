//! The excavations in a profile: each one's section by the profile's plane,
//! drawn over the fault sections in its own colour (a light fill, a firm
//! outline, its name in the middle), and listed under the faults' legend. A
//! plan that misses an excavation shows its projection from above, dashed
//! (as the paper's plans show the powerhouses).

use std::fmt::Write;

use super::layout::{round2, View};
use super::writing::{esc, hex, num};
use crate::construct::network::Network;
use crate::geometry::section::{section_mesh, SectionPlane, Shape};

/// One excavation as the profile cuts it, on paper.
pub(super) struct Opening<'a> {
    pub name: &'a str,
    pub color: [f64; 3],
    /// Rings on paper, outer first, without a closing point.
    pub rings: Vec<Vec<[f64; 2]>>,
    /// On a plan the plane misses: the outline projected from above, one
    /// ring per axis segment, drawn dashed.
    pub projected: bool,
}

/// The excavations the plane cuts, by name.
pub(super) fn openings<'a>(
    network: &'a Network,
    plane: &SectionPlane,
    view: &View,
) -> Vec<Opening<'a>> {
    network
        .excavations
        .iter()
        .filter_map(|e| {
            let section = section_mesh(&e.solid.mesh, plane, Shape::Body);
            if section.polygons.is_empty() && matches!(plane, SectionPlane::Elevation(_)) {
                let rings = footprint(&e.solid, view);
                return (!rings.is_empty()).then_some(Opening {
                    name: &e.name,
                    color: e.color,
                    rings,
                    projected: true,
                });
            }
            let rings: Vec<Vec<[f64; 2]>> = section
                .polygons
                .iter()
                .flat_map(|p| std::iter::once(&p.outer).chain(&p.holes))
                .map(|r| {
                    let mut pts: Vec<[f64; 2]> = r.iter().map(|&q| view.paper(q)).collect();
                    pts.dedup();
                    pts
                })
                .filter(|r| r.len() >= 3)
                .collect();
            (!rings.is_empty()).then_some(Opening {
                name: &e.name,
                color: e.color,
                rings,
                projected: false,
            })
        })
        .collect()
}

/// The plan projection of each axis segment: the convex hull of its two
/// end sections seen from above, on paper.
fn footprint(solid: &crate::geometry::excavation::Solid, view: &View) -> Vec<Vec<[f64; 2]>> {
    solid
        .rings
        .windows(2)
        .filter_map(|w| {
            let pts: Vec<[f64; 2]> = w
                .iter()
                .flatten()
                .map(|p| view.paper([p[0], p[1]]))
                .collect();
            let hull = hull(pts);
            (hull.len() >= 3).then_some(hull)
        })
        .collect()
}

/// The convex hull (Andrew's monotone chain), counter-clockwise on paper.
fn hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0
            {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

/// The openings' group, clipped to the frame.
pub(super) fn write(w: &mut String, openings: &[Opening]) {
    if openings.is_empty() {
        return;
    }
    let _ = writeln!(w, r#"<g class="excavations" clip-path="url(#frame-clip)">"#);
    for o in openings {
        let mut d = String::new();
        for ring in &o.rings {
            for (i, p) in ring.iter().enumerate() {
                let _ = write!(
                    d,
                    "{}{} {}",
                    if i == 0 { 'M' } else { 'L' },
                    num(p[0]),
                    num(p[1])
                );
            }
            d.push('Z');
        }
        if o.projected {
            let _ = writeln!(
                w,
                r#"<path class="excavation-projection" data-excavation="{}" fill="none" stroke="{}" stroke-width="0.3" stroke-dasharray="1.2 0.8" stroke-linejoin="round" d="{d}"/>"#,
                esc(o.name),
                hex(o.color)
            );
        } else {
            let _ = writeln!(
                w,
                r#"<path class="excavation" data-excavation="{}" fill="{}" fill-opacity="0.25" fill-rule="evenodd" stroke="{}" stroke-width="0.4" stroke-linejoin="round" d="{d}"/>"#,
                esc(o.name),
                hex(o.color),
                hex(o.color)
            );
        }
        let (lo, hi) = o.rings.iter().flatten().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), p| {
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            },
        );
        // A section is named in its middle; a projection above its highest
        // corner, clear of what the plane cuts inside it (a shaft over a cavern).
        let at = if o.projected {
            let top = o
                .rings
                .iter()
                .flatten()
                .min_by(|a, b| a[1].total_cmp(&b[1]).then(a[0].total_cmp(&b[0])))
                .copied()
                .unwrap_or(lo);
            [top[0], top[1] - 1.2]
        } else {
            [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0 + 0.8]
        };
        let _ = writeln!(
            w,
            r#"<text data-excavation="{}" x="{}" y="{}" font-size="2.2" text-anchor="middle" fill="{}">{}</text>"#,
            esc(o.name),
            num(at[0]),
            num(at[1]),
            hex(o.color),
            esc(o.name)
        );
    }
    let _ = writeln!(w, "</g>");
}

/// Rows of the excavations' legend at `(x, top)`; returns its bottom.
pub(super) fn legend(w: &mut String, openings: &[Opening], x: f64, top: f64) -> f64 {
    if openings.is_empty() {
        return top;
    }
    let _ = writeln!(w, r#"<g class="legend-excavations" font-size="3">"#);
    let _ = writeln!(
        w,
        r##"<text x="{}" y="{}" font-size="3.5" font-weight="bold" fill="#000000">Excavations</text>"##,
        num(x),
        num(top + 3.5)
    );
    for (i, o) in openings.iter().enumerate() {
        let y = top + 7.0 + 5.0 * i as f64;
        let _ = writeln!(
            w,
            r#"<rect data-excavation="{}" x="{}" y="{}" width="5" height="3" fill="{}" fill-opacity="0.25" stroke="{}" stroke-width="0.4"/>"#,
            esc(o.name),
            num(x),
            num(y),
            hex(o.color),
            hex(o.color)
        );
        let _ = writeln!(
            w,
            r##"<text data-excavation="{}" x="{}" y="{}" fill="#000000">{}</text>"##,
            esc(o.name),
            num(x + 7.0),
            num(y + 2.6),
            esc(o.name)
        );
    }
    let _ = writeln!(w, "</g>");
    round2(top + 7.0 + 5.0 * openings.len() as f64)
}
