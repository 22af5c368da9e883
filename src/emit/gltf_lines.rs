//! The intersection lines in the glb: after the parts' and excavations'
//! nodes, one node per line, named as the exchange formats name it (the
//! relation as written, then a displacing cut's wall: `f2 cuts f1 fw`,
//! `f2 cuts f1 hw`, `f3 abuts f1`), with its own mesh of the same name and
//! one `LINES` primitive: positions relative to the origin as f32 like the
//! parts', u32 index pairs, and one shared black material, `intersection`.
//! The node's `extras` say which relation it is, the line's wall and its
//! length (model units).
//!
//! One primitive per mesh, not one mesh per relation with a primitive per
//! line: trimesh (4.10) cannot merge a mesh's `LINES` primitives
//! (`merge_primitives`, as scripts/part-overlaps loads), and it reads a
//! `LINES` primitive as one polyline through its vertices in order, so two
//! traces merged into one primitive would be joined by a false segment.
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
use crate::construct::network::{Applied, AppliedRelation, Network, TraceLine};

/// The lines' buffer bytes, from `offset` in the buffer.
pub(super) struct LineBytes {
    pub offset: usize,
    pub bytes: Vec<u8>,
}

/// The lines that get a node, each with its relation: relations in the
/// model's order, a relation's lines in its order (a displacing cut's
/// footwall traces, then its hanging-wall traces).
pub(super) fn lines(network: &Network) -> impl Iterator<Item = (&AppliedRelation, &TraceLine)> {
    network
        .relations
        .iter()
        .flat_map(|r| r.lines.iter().map(move |l| (r, l)))
}

/// A line's node and mesh name: its relation, then its wall if it has one
/// (as the exchange formats name it).
fn line_name(network: &Network, rel: &AppliedRelation, line: &TraceLine) -> String {
    let relation = network.relation_name(rel);
    match line.wall {
        Some(w) => format!("{relation} {}", w.short()),
        None => relation,
    }
}

/// Appends a node (and mesh) per intersection line to `root`, their data
/// at byte `*bin` of the buffer (which advances past it); returns the
/// nodes, to be the root's children, and the bytes.
pub(super) fn push_lines(
    root: &mut json::Root,
    bin: &mut usize,
    network: &Network,
) -> Result<(Vec<json::Index<json::Node>>, LineBytes), GltfError> {
    let start = bin.next_multiple_of(4);
    let mut bytes = Vec::new();
    let mut nodes = Vec::new();
    let mut material = None;
    for (rel, line) in lines(network) {
        let name = line_name(network, rel, line);
        let primitive = push_primitive(root, bin, &mut bytes, start, network, &name, line)?;
        let material = *material.get_or_insert_with(|| black(root));
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.clone()),
            primitives: vec![json::mesh::Primitive {
                material: Some(material),
                ..primitive
            }],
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

/// One line's `LINES` primitive (without its material): its positions and
/// index pairs written into `bytes` (buffer offset `start`) and their views
/// and accessors pushed to `root`.
fn push_primitive(
    root: &mut json::Root,
    bin: &mut usize,
    bytes: &mut Vec<u8>,
    start: usize,
    network: &Network,
    name: &str,
    line: &TraceLine,
) -> Result<json::mesh::Primitive, GltfError> {
    let origin = network.info.origin;
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    let mut positions = Vec::with_capacity(12 * line.points.len());
    for (vertex, p) in line.points.iter().enumerate() {
        let q = [0, 1, 2].map(|k| (p[k] - origin[k]) as f32);
        if !q.iter().all(|c| c.is_finite()) {
            return Err(GltfError::OutOfRange {
                part: name.to_string(),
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
    put(bytes, start, at, &positions);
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
    put(bytes, start, at, &indices);
    let index = root.push(accessor(
        view,
        2 * (n - 1),
        ComponentType::U32,
        Type::Scalar,
        None,
    ));
    Ok(json::mesh::Primitive {
        attributes: BTreeMap::from([(Valid(Semantic::Positions), position)]),
        extensions: None,
        extras: Default::default(),
        indices: Some(index),
        material: None,
        mode: Valid(Mode::Lines),
        targets: None,
    })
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

/// The `extras` of a line's node: its relation, the line's wall (`fw`,
/// `hw`, or null) and length.
pub(super) fn extras(network: &Network, rel: &AppliedRelation, line: &TraceLine) -> Value {
    serde_json::json!({
        "relation": network.relation_name(rel),
        "younger": network.fault_name(rel.younger),
        "older": network.fault_name(rel.older),
        "kind": rel.kind.verb(),
        "wall": line.wall.map(|s| s.short()),
        "length": line.length(),
    })
}
