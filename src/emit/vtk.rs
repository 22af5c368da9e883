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
//! - `line` (int): -1.
//!
//! After the triangles come the intersection lines: each line's points after
//! the parts', and each of its segments a cell of type 3 (`VTK_LINE`, which
//! every reader takes; meshio has no polyline cell) with `fault` and `part`
//! -1, `thickness` 0 and `line` the line's index (in the order of the
//! manifest's relations and their `lines`).
//!
//! The title line names the model and its units.

use std::fmt::Write;

use super::export::{push_num, push_point, ExportModel};

/// The VTK file of `model`.
pub fn vtk(model: &ExportModel) -> String {
    let part_points: usize = model.parts.iter().map(|p| p.positions.len()).sum();
    let points = part_points + model.lines.iter().map(|l| l.points.len()).sum::<usize>();
    let triangles: usize = model.parts.iter().map(|p| p.triangles.len()).sum();
    let segments: usize = model.lines.iter().map(|l| l.points.len() - 1).sum();
    let cells = triangles + segments;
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
    for line in &model.lines {
        for p in line.points {
            push_point(&mut out, *p, " ");
            out.push('\n');
        }
    }
    let _ = writeln!(out, "CELLS {cells} {}", triangles * 4 + segments * 3);
    let mut base = 0;
    for part in &model.parts {
        for t in &part.triangles {
            let [a, b, c] = t.map(|v| base + v as usize);
            let _ = writeln!(out, "3 {a} {b} {c}");
        }
        base += part.positions.len();
    }
    for line in &model.lines {
        for k in 1..line.points.len() {
            let _ = writeln!(out, "2 {} {}", base + k - 1, base + k);
        }
        base += line.points.len();
    }
    let _ = writeln!(out, "CELL_TYPES {cells}");
    // VTK_TRIANGLE, then VTK_LINE.
    out.push_str(&"5\n".repeat(triangles));
    out.push_str(&"3\n".repeat(segments));
    let on_lines = |out: &mut String, value: &str| out.push_str(&value.repeat(segments));
    let _ = writeln!(out, "CELL_DATA {cells}");
    out.push_str("SCALARS fault int 1\nLOOKUP_TABLE default\n");
    for part in &model.parts {
        let line = format!("{}\n", part.fault_index);
        out.push_str(&line.repeat(part.triangles.len()));
    }
    on_lines(&mut out, "-1\n");
    out.push_str("SCALARS part int 1\nLOOKUP_TABLE default\n");
    for (i, part) in model.parts.iter().enumerate() {
        out.push_str(&format!("{i}\n").repeat(part.triangles.len()));
    }
    on_lines(&mut out, "-1\n");
    out.push_str("SCALARS thickness double 1\nLOOKUP_TABLE default\n");
    for part in &model.parts {
        let mut line = String::new();
        push_num(&mut line, part.thickness);
        line.push('\n');
        out.push_str(&line.repeat(part.triangles.len()));
    }
    on_lines(&mut out, "0\n");
    out.push_str("SCALARS line int 1\nLOOKUP_TABLE default\n");
    out.push_str(&"-1\n".repeat(triangles));
    for line in &model.lines {
        out.push_str(&format!("{}\n", line.index).repeat(line.points.len() - 1));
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
