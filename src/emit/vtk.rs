//! `<stem>.vtk`: the legacy VTK 3.0 ASCII format, an unstructured grid of
//! triangles, for ParaView, PyVista and meshio. Legacy 3.0 rather than the XML
//! `.vtp`: ParaView, VisIt and every VTK since 4 read it, and so does meshio
//! (which reads the legacy unstructured grid and `.vtu`, not `.vtp`).
//!
//! All parts share one grid: the points are each part's welded vertices, part
//! after part in the network's order, as `double` in full model coordinates,
//! z up; each part's triangles follow its points' order. Every triangle
//! carries three cell arrays:
//!
//! - `fault` (int): the fault's index in the construction order (the
//!   manifest's `order`, 0-based);
//! - `part` (int): the part's index in the network's order (the manifest's
//!   `parts` and the glb's nodes after the root, 0-based);
//! - `thickness` (double): the fault's thickness, 0 for an open surface.
//!
//! The title line names the model and its units.

use std::fmt::Write;

use super::export::{push_num, push_point, ExportModel};

/// The VTK file of `model`.
pub fn vtk(model: &ExportModel) -> String {
    let points: usize = model.parts.iter().map(|p| p.positions.len()).sum();
    let cells: usize = model.parts.iter().map(|p| p.triangles.len()).sum();
    let mut out = String::from("# vtk DataFile Version 3.0\n");
    out.push_str(&title(model));
    out.push_str("\nASCII\nDATASET UNSTRUCTURED_GRID\n");
    let _ = writeln!(out, "POINTS {points} double");
    for part in &model.parts {
        for p in &part.positions {
            push_point(&mut out, *p, " ");
            out.push('\n');
        }
    }
    let _ = writeln!(out, "CELLS {cells} {}", cells * 4);
    let mut base = 0;
    for part in &model.parts {
        for t in &part.triangles {
            let [a, b, c] = t.map(|v| base + v as usize);
            let _ = writeln!(out, "3 {a} {b} {c}");
        }
        base += part.positions.len();
    }
    let _ = writeln!(out, "CELL_TYPES {cells}");
    for _ in 0..cells {
        // VTK_TRIANGLE
        out.push_str("5\n");
    }
    let _ = writeln!(out, "CELL_DATA {cells}");
    out.push_str("SCALARS fault int 1\nLOOKUP_TABLE default\n");
    for part in &model.parts {
        let line = format!("{}\n", part.fault_index);
        out.push_str(&line.repeat(part.triangles.len()));
    }
    out.push_str("SCALARS part int 1\nLOOKUP_TABLE default\n");
    for (i, part) in model.parts.iter().enumerate() {
        out.push_str(&format!("{i}\n").repeat(part.triangles.len()));
    }
    out.push_str("SCALARS thickness double 1\nLOOKUP_TABLE default\n");
    for part in &model.parts {
        let mut line = String::new();
        push_num(&mut line, part.thickness);
        line.push('\n');
        out.push_str(&line.repeat(part.triangles.len()));
    }
    out
}

/// The title line: at most 255 bytes, no line break (the format's limit).
fn title(model: &ExportModel) -> String {
    let name: String = model
        .name
        .unwrap_or(super::gltf::DEFAULT_NAME)
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let mut t = format!("{name} (faultline, units {})", model.units);
    while t.len() > 255 {
        t.pop();
    }
    t
}
