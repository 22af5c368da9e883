//! `<stem>.obj` and `<stem>.mtl`: Wavefront OBJ for Blender, MeshLab and
//! CloudCompare. One `o` per part (named after it), in the network's order;
//! its welded vertices (`v`, full model coordinates, z up) and its
//! counter-clockwise triangles (`f`, 1-based indices counted over the whole
//! file, as OBJ requires). One material per fault (`usemtl <fault>`), in the
//! `.mtl` beside it: the fault's sRGB colour as the diffuse colour `Kd`.
//! No normals: readers compute them from the (outward) winding.

use std::fmt::Write;

use super::export::{push_num, push_point, ExportModel};

/// The OBJ file of `model`, naming its material library `mtl_name`.
pub fn obj(model: &ExportModel, mtl_name: &str) -> String {
    let mut out = format!(
        "# {} (faultline, units {})\n",
        model_name(model),
        model.units
    );
    let _ = writeln!(out, "mtllib {mtl_name}");
    let mut base = 1;
    for part in &model.parts {
        let _ = writeln!(out, "o {}", part.name);
        let _ = writeln!(out, "usemtl {}", part.fault);
        for p in &part.positions {
            out.push_str("v ");
            push_point(&mut out, *p, " ");
            out.push('\n');
        }
        for t in &part.triangles {
            let [a, b, c] = t.map(|v| base + v as usize);
            let _ = writeln!(out, "f {a} {b} {c}");
        }
        base += part.positions.len();
    }
    out
}

/// The material library: one material per fault that has parts, in the
/// construction order.
pub fn mtl(model: &ExportModel) -> String {
    let mut out = format!("# {} (faultline)\n", model_name(model));
    for fault in &model.faults {
        let Some(color) = fault.color else { continue };
        let _ = writeln!(out, "newmtl {}", fault.name);
        for key in ["Ka", "Kd"] {
            out.push_str(key);
            for c in color {
                out.push(' ');
                push_num(&mut out, c);
            }
            out.push('\n');
        }
        out.push_str("Ks 0 0 0\nd 1\nillum 1\n");
    }
    out
}

/// The model's name on one line.
fn model_name(model: &ExportModel) -> String {
    model
        .name
        .unwrap_or(super::gltf::DEFAULT_NAME)
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}
