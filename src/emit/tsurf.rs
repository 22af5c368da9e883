//! `<stem>.ts`: GOCAD TSurf, the ASCII surface format that GOCAD/SKUA,
//! Petrel, Leapfrog and ResInsight read. One file holds one `GOCAD TSurf 1`
//! object per part, in the network's order:
//!
//! ```text
//! GOCAD TSurf 1
//! HEADER {
//! name: f1[f2:hw]
//! *solid*color: 0.8 0.2 0.1 1
//! }
//! GOCAD_ORIGINAL_COORDINATE_SYSTEM
//! NAME Default
//! AXIS_NAME "X" "Y" "Z"
//! AXIS_UNIT "m" "m" "m"
//! ZPOSITIVE Elevation
//! END_ORIGINAL_COORDINATE_SYSTEM
//! GEOLOGICAL_FEATURE f1
//! GEOLOGICAL_TYPE fault
//! TFACE
//! VRTX 1 431250.5 2500100.25 -120
//! TRGL 1 2 3
//! END
//! ```
//!
//! Then one `GOCAD PLine 1` object per intersection line (named after its
//! relation and wall, `f2 cuts f1 hw`), a single `ILINE` of `VRTX` and `SEG`
//! records, with `GEOLOGICAL_TYPE intersection`; a closed loop repeats its
//! first vertex id in its last `SEG`.
//!
//! Vertex ids are 1-based and ascending within each object (each object
//! numbers its own vertices); a `TRGL` lists them counter-clockwise, outward
//! for a body. Coordinates are full model coordinates, z up (`ZPOSITIVE
//! Elevation`); the colour is the fault's sRGB colour, opaque.

use std::fmt::Write;

use super::export::{push_num, push_point, ExportLine, ExportModel, ExportPart};

/// The TSurf file of `model`.
pub fn tsurf(model: &ExportModel) -> String {
    let mut out = String::new();
    for part in &model.parts {
        object(&mut out, model, part);
    }
    for line in &model.lines {
        pline(&mut out, model, line);
    }
    out
}

/// The coordinate system block every object carries.
fn coordinate_system(out: &mut String, units: &str) {
    out.push_str("GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\n");
    out.push_str("AXIS_NAME \"X\" \"Y\" \"Z\"\n");
    let u = units;
    let _ = writeln!(out, "AXIS_UNIT \"{u}\" \"{u}\" \"{u}\"");
    out.push_str("ZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n");
}

/// One intersection line's `GOCAD PLine 1` object, drawn black.
fn pline(out: &mut String, model: &ExportModel, line: &ExportLine) {
    out.push_str("GOCAD PLine 1\nHEADER {\nname: ");
    out.push_str(&line.name());
    out.push_str("\n*line*color: 0 0 0 1\n}\n");
    coordinate_system(out, model.units);
    out.push_str("GEOLOGICAL_TYPE intersection\nILINE\n");
    // A closed loop's last point is its first: the last SEG goes back to 1.
    let closed = line.points.len() > 2 && line.points.first() == line.points.last();
    let n = line.points.len() - usize::from(closed);
    for (i, p) in line.points[..n].iter().enumerate() {
        let _ = write!(out, "VRTX {} ", i + 1);
        push_point(out, *p, " ");
        out.push('\n');
    }
    for i in 1..line.points.len() {
        let next = if i == n { 1 } else { i + 1 };
        let _ = writeln!(out, "SEG {i} {next}");
    }
    out.push_str("END\n");
}

/// One part's `GOCAD TSurf 1` object.
fn object(out: &mut String, model: &ExportModel, part: &ExportPart) {
    out.push_str("GOCAD TSurf 1\nHEADER {\nname: ");
    out.push_str(part.name);
    out.push_str("\n*solid*color: ");
    for c in part.color {
        push_num(out, c);
        out.push(' ');
    }
    out.push_str("1\n}\n");
    coordinate_system(out, model.units);
    out.push_str("GEOLOGICAL_FEATURE ");
    out.push_str(part.fault);
    out.push_str("\nGEOLOGICAL_TYPE fault\nTFACE\n");
    for (i, p) in part.positions.iter().enumerate() {
        let _ = write!(out, "VRTX {} ", i + 1);
        push_point(out, *p, " ");
        out.push('\n');
    }
    for t in &part.triangles {
        let _ = writeln!(out, "TRGL {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    out.push_str("END\n");
}
