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
//! Vertex ids are 1-based and ascending within each object (each object
//! numbers its own vertices); a `TRGL` lists them counter-clockwise, outward
//! for a body. Coordinates are full model coordinates, z up (`ZPOSITIVE
//! Elevation`); the colour is the fault's sRGB colour, opaque.

use std::fmt::Write;

use super::export::{push_num, push_point, ExportModel, ExportPart};

/// The TSurf file of `model`.
pub fn tsurf(model: &ExportModel) -> String {
    let mut out = String::new();
    for part in &model.parts {
        object(&mut out, model, part);
    }
    out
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
    out.push_str("GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\n");
    out.push_str("AXIS_NAME \"X\" \"Y\" \"Z\"\n");
    let u = model.units;
    let _ = writeln!(out, "AXIS_UNIT \"{u}\" \"{u}\" \"{u}\"");
    out.push_str("ZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n");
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
