//! `<stem>.dxf`: AutoCAD DXF, release 12 (`AC1009`, the version every CAD,
//! FLAC3D, Unwedge and mine-planning program reads), ASCII.
//!
//! - **A layer per fault**, in the construction order, coloured with the
//!   AutoCAD Colour Index nearest to the fault's colour (R12 has no true
//!   colour). Each part's triangles are `3DFACE`s on its fault's layer (the
//!   fourth corner repeats the third, as DXF writes a triangle).
//! - **Profile outlines**: each profile's section of each part, as 3-D
//!   `POLYLINE`s (closed for a body's rings, open for a surface's traces) in
//!   model coordinates: a plan section at its elevation, a vertical section
//!   standing on its line. They go on layer `<fault>-<profile>` (fault and
//!   profile names are identifiers, which have no `-`), in the fault's colour,
//!   so that a profile can be shown or hidden on its own.
//!
//! - **Intersection lines**: where two faults meet as built, as open (or,
//!   for a loop, closed) 3-D `POLYLINE`s on one layer per fault pair,
//!   `<younger>-<verb>-<older>` (`f2-cuts-f1`; a displacing cut's footwall
//!   and hanging-wall traces both go there), colour 7 (black on white, white
//!   on black).
//!
//! Coordinates are full model coordinates, z up, in the model's units (R12
//! records no units: see the manifest's `units`).

use rayon::prelude::*;

use super::export::{push_num, ExportModel, ExportPart};
use crate::geometry::section::{ProfileSpec, Section, SectionPlane};

/// The DXF file of `model` with the outlines of `profiles`; `sections[i]` is
/// the section of every part (in part order) by `profiles[i]`.
pub fn dxf(model: &ExportModel, profiles: &[ProfileSpec], sections: &[Vec<Section>]) -> String {
    let mut layers: Vec<(String, u8)> = Vec::new();
    for fault in &model.faults {
        let color = fault.color.map_or(7, nearest_aci);
        layers.push((fault.name.to_string(), color));
    }
    let faces: Vec<String> = model.parts.par_iter().map(faces).collect();
    let mut entities = faces.concat();
    for (profile, cut) in profiles.iter().zip(sections) {
        for fault in &model.faults {
            let layer = format!("{}-{}", fault.name, profile.name);
            let mut any = false;
            for (part, section) in model.parts.iter().zip(cut) {
                if part.fault != fault.name {
                    continue;
                }
                for polygon in &section.polygons {
                    for ring in std::iter::once(&polygon.outer).chain(&polygon.holes) {
                        polyline(&mut entities, &layer, &profile.kind, ring, true);
                        any = true;
                    }
                }
                for line in &section.polylines {
                    polyline(
                        &mut entities,
                        &layer,
                        &profile.kind,
                        &line.points,
                        line.closed,
                    );
                    any = true;
                }
            }
            if any {
                layers.push((layer, fault.color.map_or(7, nearest_aci)));
            }
        }
    }
    for line in &model.lines {
        let layer = format!("{}-{}-{}", line.younger, line.kind, line.older);
        let closed = line.points.len() > 2 && line.points.first() == line.points.last();
        let n = line.points.len() - usize::from(closed);
        polyline_3d(
            &mut entities,
            &layer,
            line.points[..n].iter().copied(),
            closed,
        );
        if !layers.iter().any(|(l, _)| *l == layer) {
            layers.push((layer, 7));
        }
    }
    let mut out = String::new();
    header(&mut out, model);
    tables(&mut out, &layers);
    pair(&mut out, 0, "SECTION");
    pair(&mut out, 2, "ENTITIES");
    out.push_str(&entities);
    pair(&mut out, 0, "ENDSEC");
    pair(&mut out, 0, "EOF");
    out
}

/// One group: its code right-aligned in three columns, then its value.
/// Written by hand: a DXF of a large network has millions of groups.
fn pair(out: &mut String, code: u16, value: &str) {
    let mut digits = [b' '; 3];
    let (mut c, mut i) = (code, 3);
    while i > 0 {
        i -= 1;
        digits[i] = b'0' + (c % 10) as u8;
        c /= 10;
        if c == 0 {
            break;
        }
    }
    out.extend(digits.iter().map(|&b| b as char));
    out.push('\n');
    out.push_str(value);
    out.push('\n');
}

/// A group whose value is a number.
fn num(out: &mut String, code: u16, x: f64) {
    let mut value = String::new();
    push_num(&mut value, x);
    pair(out, code, &value);
}

/// A point as the groups `base`, `base + 10`, `base + 20` (x, y, z).
fn point(out: &mut String, base: u16, p: [f64; 3]) {
    for (k, c) in p.into_iter().enumerate() {
        num(out, base + 10 * k as u16, c);
    }
}

/// The header: the version and the drawing's extents (the model bounds).
fn header(out: &mut String, model: &ExportModel) {
    pair(out, 0, "SECTION");
    pair(out, 2, "HEADER");
    pair(out, 9, "$ACADVER");
    pair(out, 1, "AC1009");
    pair(out, 9, "$EXTMIN");
    point(out, 10, model.bounds.0);
    pair(out, 9, "$EXTMAX");
    point(out, 10, model.bounds.1);
    pair(out, 0, "ENDSEC");
}

/// The line type every layer uses, and the layers.
fn tables(out: &mut String, layers: &[(String, u8)]) {
    pair(out, 0, "SECTION");
    pair(out, 2, "TABLES");
    pair(out, 0, "TABLE");
    pair(out, 2, "LTYPE");
    pair(out, 70, "1");
    pair(out, 0, "LTYPE");
    pair(out, 2, "CONTINUOUS");
    pair(out, 70, "0");
    pair(out, 3, "Solid line");
    pair(out, 72, "65");
    pair(out, 73, "0");
    pair(out, 40, "0");
    pair(out, 0, "ENDTAB");
    pair(out, 0, "TABLE");
    pair(out, 2, "LAYER");
    pair(out, 70, &layers.len().to_string());
    for (name, color) in layers {
        pair(out, 0, "LAYER");
        pair(out, 2, name);
        pair(out, 70, "0");
        pair(out, 62, &color.to_string());
        pair(out, 6, "CONTINUOUS");
    }
    pair(out, 0, "ENDTAB");
    pair(out, 0, "ENDSEC");
}

/// A part's triangles as `3DFACE`s on its fault's layer (the fourth corner
/// repeats the third). Each vertex's coordinates are formatted once, not once
/// per triangle that uses it.
fn faces(part: &ExportPart) -> String {
    let mut text = String::new();
    let mut ends = Vec::with_capacity(part.positions.len() * 3);
    for p in &part.positions {
        for c in p {
            push_num(&mut text, *c);
            ends.push(text.len());
        }
    }
    let coord = |v: u32, k: usize| {
        let i = v as usize * 3 + k;
        let start = if i == 0 { 0 } else { ends[i - 1] };
        &text[start..ends[i]]
    };
    let mut out = String::with_capacity(part.triangles.len() * 280);
    for t in &part.triangles {
        pair(&mut out, 0, "3DFACE");
        pair(&mut out, 8, part.fault);
        for (corner, v) in [t[0], t[1], t[2], t[2]].into_iter().enumerate() {
            for k in 0..3 {
                pair(&mut out, (10 + corner + 10 * k) as u16, coord(v, k));
            }
        }
    }
    out
}

/// A 3-D `POLYLINE` through the section points `ring` (in `plane`'s 2-D
/// frame), closed if `closed`.
fn polyline(out: &mut String, layer: &str, plane: &SectionPlane, ring: &[[f64; 2]], closed: bool) {
    polyline_3d(out, layer, ring.iter().map(|q| to_model(plane, *q)), closed);
}

/// A 3-D `POLYLINE` through model points, closed if `closed`.
fn polyline_3d(
    out: &mut String,
    layer: &str,
    points: impl Iterator<Item = [f64; 3]>,
    closed: bool,
) {
    pair(out, 0, "POLYLINE");
    pair(out, 8, layer);
    pair(out, 66, "1");
    point(out, 10, [0.0; 3]);
    // 8: a 3-D polyline; 1: closed.
    pair(out, 70, if closed { "9" } else { "8" });
    for p in points {
        pair(out, 0, "VERTEX");
        pair(out, 8, layer);
        point(out, 10, p);
        // 32: a vertex of a 3-D polyline.
        pair(out, 70, "32");
    }
    pair(out, 0, "SEQEND");
    pair(out, 8, layer);
}

/// A point of a section's 2-D frame in model coordinates.
pub fn to_model(plane: &SectionPlane, q: [f64; 2]) -> [f64; 3] {
    match *plane {
        SectionPlane::Elevation(z) => [q[0], q[1], z],
        SectionPlane::Vertical { from, to } => {
            let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
            let len = dx.hypot(dy);
            let (ux, uy) = if len > 0.0 {
                (dx / len, dy / len)
            } else {
                (0.0, 0.0)
            };
            [from[0] + q[0] * ux, from[1] + q[0] * uy, q[1]]
        }
    }
}

/// The AutoCAD Colour Index (1..=255) nearest to the sRGB colour `c`, over
/// the standard palette: 1-9 the named colours, 10-249 24 hues in steps of
/// 15° at five brightnesses, each full and half saturated, 250-255 greys.
pub fn nearest_aci(c: [f64; 3]) -> u8 {
    let target = c.map(|x| x.clamp(0.0, 1.0) * 255.0);
    let mut best = (f64::INFINITY, 7);
    for i in 1..=255u8 {
        let p = aci_rgb(i);
        let d: f64 = (0..3).map(|k| (p[k] - target[k]).powi(2)).sum();
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// The palette's colour of index `i` (1..=255), 0..=255 per channel.
fn aci_rgb(i: u8) -> [f64; 3] {
    const NAMED: [[f64; 3]; 9] = [
        [255.0, 0.0, 0.0],
        [255.0, 255.0, 0.0],
        [0.0, 255.0, 0.0],
        [0.0, 255.0, 255.0],
        [0.0, 0.0, 255.0],
        [255.0, 0.0, 255.0],
        [255.0, 255.0, 255.0],
        [128.0, 128.0, 128.0],
        [192.0, 192.0, 192.0],
    ];
    const GREYS: [f64; 6] = [51.0, 91.0, 132.0, 173.0, 214.0, 255.0];
    const VALUES: [f64; 5] = [255.0, 165.0, 127.0, 76.0, 38.0];
    match i {
        1..=9 => NAMED[i as usize - 1],
        250..=255 => [GREYS[i as usize - 250]; 3],
        _ => {
            let hue = f64::from(i / 10 - 1) * 15.0;
            let v = VALUES[(i % 10 / 2) as usize];
            let saturation = if i % 2 == 0 { 1.0 } else { 0.5 };
            hsv(hue, saturation, v)
        }
    }
}

/// HSV (hue in degrees) to RGB, with `v` the largest channel.
fn hsv(hue: f64, s: f64, v: f64) -> [f64; 3] {
    let h = hue / 60.0;
    let f = h - h.floor();
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match h.floor() as u32 % 6 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primary_colours_get_their_named_index() {
        assert_eq!(nearest_aci([1.0, 0.0, 0.0]), 1);
        assert_eq!(nearest_aci([0.0, 0.0, 1.0]), 5);
        assert_eq!(aci_rgb(11), [255.0, 127.5, 127.5]);
    }

    #[test]
    fn a_vertical_section_point_stands_on_its_line() {
        let plane = SectionPlane::Vertical {
            from: [10.0, 20.0],
            to: [13.0, 24.0],
        };
        assert_eq!(to_model(&plane, [5.0, -7.0]), [13.0, 24.0, -7.0]);
    }
}
