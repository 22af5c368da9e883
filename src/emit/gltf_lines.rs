//! The intersection lines in the glb: after the parts' nodes, one node per
//! relation that has lines, named as the relation is written (`f2 cuts f1`),
//! with its own mesh of the same name: one `LINES` primitive per line (a
//! displacing cut has its footwall trace, then its hanging-wall trace),
//! positions relative to the origin as f32 like the parts', u32 index pairs,
//! and one shared black material, `intersection`. The node's `extras` say
//! which relation it is and each line's wall and length (model units).
//!
//! Lines are small next to the parts' meshes: their bytes are made here,
//! in full, and copied after the parts' data.

use std::collections::BTreeMap;

use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::buffer::Target;
use json::mesh::{Mode, Semantic};
use json::validation::Checked::Valid;
use serde_json::Value;

use super::gltf::{accessor, push_view, GltfError};
use crate::construct::network::{Applied, AppliedRelation, Network};

/// The lines' buffer bytes, from `offset` in the buffer.
pub(super) struct LineBytes {
    pub offset: usize,
    pub bytes: Vec<u8>,
}

/// The relations that get a node: those with lines, in the model's order.
pub(super) fn with_lines(network: &Network) -> impl Iterator<Item = &AppliedRelation> {
    network.relations.iter().filter(|r| !r.lines.is_empty())
}

/// Appends a node (and mesh) per relation with lines to `root`, their data
/// at byte `*bin` of the buffer (which advances past it); returns the
/// nodes, to be the root's children, and the bytes.
pub(super) fn push_lines(
    root: &mut json::Root,
    bin: &mut usize,
    network: &Network,
) -> Result<(Vec<json::Index<json::Node>>, LineBytes), GltfError> {
    let origin = network.info.origin;
    let start = bin.next_multiple_of(4);
    let mut bytes = Vec::new();
    let mut nodes = Vec::new();
    let mut material = None;
    for rel in with_lines(network) {
        let name = network.relation_name(rel);
        let mut primitives = Vec::with_capacity(rel.lines.len());
        for line in &rel.lines {
            let mut min = [f32::INFINITY; 3];
            let mut max = [f32::NEG_INFINITY; 3];
            let mut positions = Vec::with_capacity(12 * line.points.len());
            for (vertex, p) in line.points.iter().enumerate() {
                let q = [0, 1, 2].map(|k| (p[k] - origin[k]) as f32);
                if !q.iter().all(|c| c.is_finite()) {
                    return Err(GltfError::OutOfRange {
                        part: name.clone(),
                        vertex,
                    });
                }
                for k in 0..3 {
                    min[k] = min[k].min(q[k]);
                    max[k] = max[k].max(q[k]);
                    positions.extend(q[k].to_le_bytes());
                }
            }
            let n = line.points.len();
            let vec3 = |v: [f32; 3]| Value::from(v.map(f64::from).to_vec());
            let (view, at) = push_view(root, bin, Target::ArrayBuffer, positions.len());
            put(&mut bytes, start, at, &positions);
            let position = root.push(accessor(
                view,
                n,
                ComponentType::F32,
                Type::Vec3,
                Some((vec3(min), vec3(max))),
            ));
            let indices: Vec<u8> = (1..n as u32)
                .flat_map(|k| [k - 1, k])
                .flat_map(u32::to_le_bytes)
                .collect();
            let (view, at) = push_view(root, bin, Target::ElementArrayBuffer, indices.len());
            put(&mut bytes, start, at, &indices);
            let index = root.push(accessor(
                view,
                2 * (n - 1),
                ComponentType::U32,
                Type::Scalar,
                None,
            ));
            let material = *material.get_or_insert_with(|| black(root));
            primitives.push(json::mesh::Primitive {
                attributes: BTreeMap::from([(Valid(Semantic::Positions), position)]),
                extensions: None,
                extras: Default::default(),
                indices: Some(index),
                material: Some(material),
                mode: Valid(Mode::Lines),
                targets: None,
            });
        }
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.clone()),
            primitives,
            weights: None,
        });
        nodes.push(root.push(json::Node {
            name: Some(name),
            mesh: Some(mesh),
            ..json::Node::default()
        }));
    }
    Ok((
        nodes,
        LineBytes {
            offset: start,
            bytes,
        },
    ))
}

/// Writes `data` at buffer offset `at` into `bytes`, which starts at buffer
/// offset `start` (zero padding between views).
fn put(bytes: &mut Vec<u8>, start: usize, at: usize, data: &[u8]) {
    bytes.resize(at - start, 0);
    bytes.extend_from_slice(data);
}

/// The lines' material: black, matte, not metallic.
fn black(root: &mut json::Root) -> json::Index<json::Material> {
    root.push(json::Material {
        name: Some("intersection".to_string()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([0.0, 0.0, 0.0, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(1.0),
            ..Default::default()
        },
        ..Default::default()
    })
}

/// Every relation for the scene's `extras`: as written, its faults and
/// kind, and a cut's mode and slip as applied (what the viewer shows for a
/// picked part).
pub(super) fn relations(network: &Network) -> Value {
    network
        .relations
        .iter()
        .map(|rel| {
            let mut v = serde_json::json!({
                "relation": network.relation_name(rel),
                "younger": network.fault_name(rel.younger),
                "older": network.fault_name(rel.older),
                "kind": rel.kind.verb(),
            });
            if let Applied::Cuts { mode, slip, .. } = &rel.kind {
                v["mode"] = Value::from(mode.keyword());
                v["slip"] = serde_json::json!(slip);
            }
            v
        })
        .collect()
}

/// The `extras` of a relation's node.
pub(super) fn extras(network: &Network, rel: &AppliedRelation) -> Value {
    let lines: Vec<Value> = rel
        .lines
        .iter()
        .map(|l| {
            serde_json::json!({
                "wall": l.wall.map(|s| s.short()),
                "length": l.length(),
            })
        })
        .collect();
    serde_json::json!({
        "relation": network.relation_name(rel),
        "younger": network.fault_name(rel.younger),
        "older": network.fault_name(rel.older),
        "kind": rel.kind.verb(),
        "lines": lines,
    })
}
