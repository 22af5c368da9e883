//! glTF 2.0 output: a binary `.glb`, or a `.gltf` JSON file beside its `.bin`.
//!
//! The document, the same bytes for the same network (no maps with random
//! order, no timestamps; JSON object keys are written sorted):
//!
//! - **node 0** is the root, named after the model (`faultline` when the model
//!   has no name). Its `matrix` only turns the z-up model into glTF's y-up,
//!   (x, y, z) -> (x, z, -y), a rotation of -90° about x that is exact in f32.
//!   Its children are the parts' nodes in the network's order, and the one
//!   scene holds the root alone.
//! - **node i + 1** is part i, named after the part, with `extras`
//!   `{"fault", "thickness"}`, and its own mesh of the same name: one triangle
//!   primitive with `POSITION`, `NORMAL` and indices. A part without triangles
//!   keeps its node but gets no mesh, since glTF allows neither an empty
//!   accessor nor a mesh without primitives; a network without parts is a root
//!   node without children and no buffer at all.
//! - **one material per fault**, named after it and shared by its parts: the
//!   fault's sRGB colour turned linear (glTF's `baseColorFactor` is linear) by
//!   the exact piecewise sRGB transfer function, metallic 0, roughness
//!   [`ROUGHNESS`], `doubleSided` for open surfaces (thickness 0) only, so that
//!   closed bodies keep back-face culling. (Parts of one fault that disagree
//!   on colour or openness, which the build does not make, would get one
//!   material each, of the same name.) Materials are made when a mesh first
//!   needs one, so a fault whose parts are all empty leaves no unused material.
//! - **positions** are model coordinates minus `info.origin`, subtracted in f64
//!   and only then narrowed to f32, so a UTM-scale model keeps millimetres;
//!   the root adds no translation back. `POSITION` min/max are exactly those of
//!   the f32 values written. **Normals** are normalised in f64 and rounded to
//!   the nearest f32, unit to well within the validator's tolerance.
//!   **Indices** are u32 for every part.
//! - one buffer; one buffer view per accessor, each starting on a 4-byte
//!   boundary, with target `ARRAY_BUFFER` or `ELEMENT_ARRAY_BUFFER`.
//! - the **scene's `extras`** record the model: `name`, `units`, `crs`,
//!   `origin` (add it to a position, before the root's rotation, to get model
//!   coordinates), `bounds`, `tolerance` and `order` (faults in construction
//!   order). Positions are in the model's units, unscaled.
//!
//! gltf-json serialises `extras` only with its `extras` feature, which this
//! crate does not turn on; the writer builds the document with gltf-json,
//! turns it into a JSON value and adds the extras there.

use std::collections::BTreeMap;
use std::fmt;

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::Target;
use json::mesh::{Mode, Semantic};
use json::validation::{Checked::Valid, USize64};
use serde_json::Value;

use crate::build::network::{Network, Part};

/// `asset.generator`.
pub const GENERATOR: &str = concat!("faultline ", env!("CARGO_PKG_VERSION"));

/// The root node's matrix (column-major): model z-up to glTF y-up,
/// (x, y, z) -> (x, z, -y).
pub const Z_UP_TO_Y_UP: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, // x -> x
    0.0, 0.0, -1.0, 0.0, // y -> -z
    0.0, 1.0, 0.0, 0.0, // z -> y
    0.0, 0.0, 0.0, 1.0,
];

/// The materials' roughness (metallic is 0): rock, not plastic.
pub const ROUGHNESS: f32 = 0.8;

/// The root's name when the model has none.
pub const DEFAULT_NAME: &str = "faultline";

/// Why a network could not be written. Each names the part at fault.
#[derive(Clone, Debug, PartialEq)]
pub enum GltfError {
    /// A mesh's normals and positions differ in number.
    NormalCount {
        part: String,
        positions: usize,
        normals: usize,
    },
    /// A triangle names a vertex the mesh does not have.
    IndexOutOfRange {
        part: String,
        triangle: usize,
        index: u32,
        vertices: usize,
    },
    /// A position or normal (`what`) has a NaN or infinite coordinate.
    NonFinite {
        part: String,
        what: &'static str,
        vertex: usize,
    },
    /// A position, less the origin, does not fit in an f32.
    OutOfRange { part: String, vertex: usize },
    /// A normal of length zero: it has no direction to write.
    ZeroNormal { part: String, vertex: usize },
    /// A colour channel outside 0..=1 or NaN.
    BadColor { part: String, color: [f64; 3] },
    /// The model's origin has a NaN or infinite coordinate.
    NonFiniteOrigin([f64; 3]),
    /// A `.glb` is limited to 4 GiB by its 32-bit length fields.
    TooLarge { bytes: u64 },
    /// The `.bin` file name cannot be a relative URI.
    BadBinName(String),
    /// Serialising the document failed.
    Json(String),
}

impl fmt::Display for GltfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GltfError::NormalCount {
                part,
                positions,
                normals,
            } => write!(
                f,
                "part `{part}` has {positions} positions but {normals} normals"
            ),
            GltfError::IndexOutOfRange {
                part,
                triangle,
                index,
                vertices,
            } => write!(
                f,
                "triangle {triangle} of part `{part}` uses vertex {index}, but the part has {vertices} vertices"
            ),
            GltfError::NonFinite { part, what, vertex } => {
                write!(f, "{what} {vertex} of part `{part}` is not finite")
            }
            GltfError::OutOfRange { part, vertex } => write!(
                f,
                "position {vertex} of part `{part}` is too far from the origin for glTF's 32-bit floats"
            ),
            GltfError::ZeroNormal { part, vertex } => {
                write!(f, "normal {vertex} of part `{part}` has length zero")
            }
            GltfError::BadColor { part, color } => {
                write!(f, "part `{part}` has colour {color:?}, outside 0..=1")
            }
            GltfError::NonFiniteOrigin(origin) => {
                write!(f, "the model origin {origin:?} is not finite")
            }
            GltfError::TooLarge { bytes } => write!(
                f,
                "the glTF binary would be {bytes} bytes, more than the 4 GiB a .glb can hold"
            ),
            GltfError::BadBinName(name) => {
                write!(f, "`{name}` cannot name the .bin file beside a .gltf")
            }
            GltfError::Json(e) => write!(f, "cannot serialise the glTF JSON: {e}"),
        }
    }
}

impl std::error::Error for GltfError {}

/// The network as a binary glTF (`.glb`): a JSON chunk and, when there is any
/// geometry, a BIN chunk.
pub fn glb(network: &Network) -> Result<Vec<u8>, GltfError> {
    let doc = build(network, None)?;
    let json = serde_json::to_string(&doc.json).map_err(|e| GltfError::Json(e.to_string()))?;
    let bytes = glb_container(json.as_bytes(), &doc.bin)?;
    #[cfg(debug_assertions)]
    check_read_back(&bytes, network);
    Ok(bytes)
}

/// The network as a `.gltf` (pretty JSON) and the bytes of its buffer, which
/// the JSON names `bin_name` (a relative path, URI-encoded in the JSON). When
/// the network has no geometry there is no buffer: the JSON does not name
/// `bin_name` and the bytes are empty.
pub fn gltf_separate(network: &Network, bin_name: &str) -> Result<(String, Vec<u8>), GltfError> {
    let uri = bin_uri(bin_name)?;
    let doc = build(network, Some(uri))?;
    let json =
        serde_json::to_string_pretty(&doc.json).map_err(|e| GltfError::Json(e.to_string()))?;
    Ok((json, doc.bin))
}

/// The JSON document that [`glb`] writes, pretty-printed: stable, for reading
/// and snapshots (the `.glb` holds the same document without the white space).
pub fn json_chunk(network: &Network) -> Result<String, GltfError> {
    let doc = build(network, None)?;
    serde_json::to_string_pretty(&doc.json).map_err(|e| GltfError::Json(e.to_string()))
}

/// sRGB-encoded channel (0..=1) to linear light: the exact piecewise sRGB
/// transfer function (IEC 61966-2-1).
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A document being written: the JSON (extras included) and the buffer.
struct Document {
    json: Value,
    bin: Vec<u8>,
}

/// What makes a material: parts that agree on all of it share one.
#[derive(PartialEq)]
struct MaterialKey {
    fault: String,
    color: [u64; 3],
    double_sided: bool,
}

fn build(network: &Network, buffer_uri: Option<String>) -> Result<Document, GltfError> {
    let info = &network.info;
    if !info.origin.iter().all(|c| c.is_finite()) {
        return Err(GltfError::NonFiniteOrigin(info.origin));
    }
    let model_name = info
        .name
        .clone()
        .unwrap_or_else(|| DEFAULT_NAME.to_string());
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(GENERATOR.to_string()),
            ..json::Asset::default()
        },
        ..json::Root::default()
    };
    let mut bin = Vec::new();
    let top = root.push(json::Node {
        name: Some(model_name.clone()),
        matrix: Some(Z_UP_TO_Y_UP),
        ..json::Node::default()
    });
    let mut materials: Vec<(MaterialKey, json::Index<json::Material>)> = Vec::new();
    let mut children = Vec::with_capacity(network.parts.len());
    for part in &network.parts {
        let data = encode(part, info.origin)?;
        let mesh = match data {
            Some(data) => {
                let material = material(&mut root, &mut materials, part)?;
                Some(mesh(&mut root, &mut bin, part, &data, material))
            }
            None => None,
        };
        children.push(root.push(json::Node {
            name: Some(part.name.clone()),
            mesh,
            ..json::Node::default()
        }));
    }
    if !children.is_empty() {
        root.nodes[top.value()].children = Some(children);
    }
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(model_name),
        nodes: vec![top],
    });
    root.scene = Some(scene);
    if !bin.is_empty() {
        align4(&mut bin);
        root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            name: None,
            uri: buffer_uri,
            extensions: None,
            extras: Default::default(),
        });
    }

    let mut doc = serde_json::to_value(&root).map_err(|e| GltfError::Json(e.to_string()))?;
    doc["scenes"][0]["extras"] = serde_json::json!({
        "name": info.name,
        "units": info.units,
        "crs": info.crs,
        "origin": info.origin,
        "bounds": { "min": info.bounds.0, "max": info.bounds.1 },
        "tolerance": info.tolerance,
        "order": network.order,
    });
    if let Some(materials) = doc.get_mut("materials").and_then(Value::as_array_mut) {
        for material in materials {
            shortest_f32(&mut material["pbrMetallicRoughness"]);
        }
    }
    for (i, part) in network.parts.iter().enumerate() {
        doc["nodes"][i + 1]["extras"] = serde_json::json!({
            "fault": part.fault,
            "thickness": part.thickness,
        });
    }
    Ok(Document {
        json: sorted_keys(doc),
        bin,
    })
}

/// A part's checked f32 data, `None` when it has no triangles.
struct Encoded {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    min: [f32; 3],
    max: [f32; 3],
}

fn encode(part: &Part, origin: [f64; 3]) -> Result<Option<Encoded>, GltfError> {
    let mesh = &part.mesh;
    let name = || part.name.clone();
    if mesh.normals.len() != mesh.positions.len() {
        return Err(GltfError::NormalCount {
            part: name(),
            positions: mesh.positions.len(),
            normals: mesh.normals.len(),
        });
    }
    let vertices = mesh.positions.len();
    for (triangle, t) in mesh.triangles.iter().enumerate() {
        // u32::MAX is reserved (primitive restart) even if a mesh were that large.
        if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices || i == u32::MAX) {
            return Err(GltfError::IndexOutOfRange {
                part: name(),
                triangle,
                index,
                vertices,
            });
        }
    }
    let mut positions = Vec::with_capacity(vertices);
    let mut normals = Vec::with_capacity(vertices);
    for (vertex, (p, n)) in mesh.positions.iter().zip(&mesh.normals).enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(GltfError::NonFinite {
                part: name(),
                what: "position",
                vertex,
            });
        }
        let relative = [0, 1, 2].map(|k| (p[k] - origin[k]) as f32);
        if !relative.iter().all(|c| c.is_finite()) {
            return Err(GltfError::OutOfRange {
                part: name(),
                vertex,
            });
        }
        positions.push(relative);
        if !n.iter().all(|c| c.is_finite()) {
            return Err(GltfError::NonFinite {
                part: name(),
                what: "normal",
                vertex,
            });
        }
        normals.push(unit_f32(*n).ok_or_else(|| GltfError::ZeroNormal {
            part: name(),
            vertex,
        })?);
    }
    if mesh.triangles.is_empty() {
        return Ok(None);
    }
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in &positions {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    Ok(Some(Encoded {
        positions,
        normals,
        min,
        max,
    }))
}

/// The nearest f32 vector to the direction of `n`; `None` for a zero vector.
fn unit_f32(n: [f64; 3]) -> Option<[f32; 3]> {
    // Scale by the largest component first so that squaring cannot overflow.
    let scale = n.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if scale == 0.0 {
        return None;
    }
    let s = n.map(|c| c / scale);
    let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(s.map(|c| (c / len) as f32))
}

fn material(
    root: &mut json::Root,
    materials: &mut Vec<(MaterialKey, json::Index<json::Material>)>,
    part: &Part,
) -> Result<json::Index<json::Material>, GltfError> {
    if !part.color.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(GltfError::BadColor {
            part: part.name.clone(),
            color: part.color,
        });
    }
    let key = MaterialKey {
        fault: part.fault.clone(),
        color: part.color.map(f64::to_bits),
        double_sided: part.thickness == 0.0,
    };
    if let Some((_, index)) = materials.iter().find(|(k, _)| *k == key) {
        return Ok(*index);
    }
    let [r, g, b] = part.color.map(|c| srgb_to_linear(c) as f32);
    let index = root.push(json::Material {
        name: Some(part.fault.clone()),
        double_sided: key.double_sided,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(ROUGHNESS),
            ..Default::default()
        },
        ..Default::default()
    });
    materials.push((key, index));
    Ok(index)
}

fn mesh(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    part: &Part,
    data: &Encoded,
    material: json::Index<json::Material>,
) -> json::Index<json::Mesh> {
    let vertices = data.positions.len();
    let vec3 = |v: [f32; 3]| Value::from(v.map(f64::from).to_vec());

    let view = push_view(root, bin, Target::ArrayBuffer, |bin| {
        data.positions
            .iter()
            .flatten()
            .for_each(|c| bin.extend(c.to_le_bytes()))
    });
    let positions = root.push(accessor(view, vertices, ComponentType::F32, Type::Vec3, {
        Some((vec3(data.min), vec3(data.max)))
    }));

    let view = push_view(root, bin, Target::ArrayBuffer, |bin| {
        data.normals
            .iter()
            .flatten()
            .for_each(|c| bin.extend(c.to_le_bytes()))
    });
    let normals = root.push(accessor(
        view,
        vertices,
        ComponentType::F32,
        Type::Vec3,
        None,
    ));

    let triangles = &part.mesh.triangles;
    // Always u32, as the issue specifies: one index type for every part, so
    // readers and diffs of the JSON see the same layout for any mesh size.
    let view = push_view(root, bin, Target::ElementArrayBuffer, |bin| {
        triangles
            .iter()
            .flatten()
            .for_each(|i| bin.extend(i.to_le_bytes()))
    });
    let component = ComponentType::U32;
    let indices = root.push(accessor(
        view,
        3 * triangles.len(),
        component,
        Type::Scalar,
        None,
    ));

    root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(part.name.clone()),
        primitives: vec![json::mesh::Primitive {
            attributes: BTreeMap::from([
                (Valid(Semantic::Positions), positions),
                (Valid(Semantic::Normals), normals),
            ]),
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(Mode::Triangles),
            targets: None,
        }],
        weights: None,
    })
}

/// Appends a buffer view, starting on a 4-byte boundary, of what `write` adds.
fn push_view(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    target: Target,
    write: impl FnOnce(&mut Vec<u8>),
) -> json::Index<json::buffer::View> {
    align4(bin);
    let offset = bin.len();
    write(bin);
    root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(bin.len() - offset),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Valid(target)),
        extensions: None,
        extras: Default::default(),
    })
}

fn accessor(
    view: json::Index<json::buffer::View>,
    count: usize,
    component: ComponentType,
    type_: Type,
    bounds: Option<(Value, Value)>,
) -> json::Accessor {
    let (min, max) = bounds.unzip();
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

fn align4(bin: &mut Vec<u8>) {
    bin.resize(bin.len().next_multiple_of(4), 0);
}

/// Writes the numbers in `value` (f32 values widened to f64 by serde_json) as
/// the shortest decimal that reads back as the same f32: `0.8`, not
/// `0.800000011920929`. Only for factors; accessor min/max stay exact f64.
fn shortest_f32(value: &mut Value) {
    match value {
        Value::Number(n) => {
            if let Some(x) = n.as_f64().filter(|x| x.fract() != 0.0) {
                let short: f64 = (x as f32)
                    .to_string()
                    .parse()
                    .expect("an f32 prints as a number");
                if let Some(short) = serde_json::Number::from_f64(short) {
                    *n = short;
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(shortest_f32),
        Value::Object(map) => map.values_mut().for_each(shortest_f32),
        _ => {}
    }
}

/// Rebuilds every object with its keys in sorted order, so that the output does
/// not depend on whether serde_json keeps insertion order.
fn sorted_keys(value: Value) -> Value {
    match value {
        Value::Object(map) => {
            let mut entries: Vec<(String, Value)> = map.into_iter().collect();
            entries.sort_by(|a, b| a.0.cmp(&b.0));
            Value::Object(
                entries
                    .into_iter()
                    .map(|(k, v)| (k, sorted_keys(v)))
                    .collect(),
            )
        }
        Value::Array(items) => Value::Array(items.into_iter().map(sorted_keys).collect()),
        other => other,
    }
}

/// `bin_name` as a relative URI: unreserved characters and `/` as they are,
/// every other byte percent-encoded.
fn bin_uri(bin_name: &str) -> Result<String, GltfError> {
    if bin_name.is_empty() || bin_name.starts_with('/') || bin_name.ends_with('/') {
        return Err(GltfError::BadBinName(bin_name.to_string()));
    }
    let mut uri = String::with_capacity(bin_name.len());
    for b in bin_name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    Ok(uri)
}

const GLB_MAGIC: &[u8; 4] = b"glTF";
const GLB_VERSION: u32 = 2;
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The GLB container: 12-byte header, the JSON chunk padded with spaces and,
/// if there is a buffer, the BIN chunk padded with zeros.
fn glb_container(json: &[u8], bin: &[u8]) -> Result<Vec<u8>, GltfError> {
    let json_len = json.len().next_multiple_of(4);
    let bin_len = bin.len().next_multiple_of(4);
    let total = 12
        + 8
        + json_len as u64
        + if bin.is_empty() {
            0
        } else {
            8 + bin_len as u64
        };
    let length = u32::try_from(total).map_err(|_| GltfError::TooLarge { bytes: total })?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend(GLB_MAGIC);
    out.extend(GLB_VERSION.to_le_bytes());
    out.extend(length.to_le_bytes());
    out.extend((json_len as u32).to_le_bytes());
    out.extend(CHUNK_JSON.to_le_bytes());
    out.extend(json);
    out.resize(out.len() + json_len - json.len(), b' ');
    if !bin.is_empty() {
        out.extend((bin_len as u32).to_le_bytes());
        out.extend(CHUNK_BIN.to_le_bytes());
        out.extend(bin);
        out.resize(out.len() + bin_len - bin.len(), 0);
    }
    Ok(out)
}

/// Debug builds read every `.glb` back with the `gltf` crate and compare the
/// counts of nodes, vertices and triangles with the network.
#[cfg(debug_assertions)]
fn check_read_back(bytes: &[u8], network: &Network) {
    let gltf = ::gltf::Gltf::from_slice(bytes).expect("faultline wrote a glTF it cannot read");
    let nodes: Vec<_> = gltf.nodes().collect();
    assert_eq!(nodes.len(), network.parts.len() + 1, "node count");
    for (node, part) in nodes[1..].iter().zip(&network.parts) {
        assert_eq!(node.name(), Some(part.name.as_str()));
        let Some(mesh) = node.mesh() else {
            assert!(
                part.mesh.triangles.is_empty(),
                "part `{}` lost its mesh",
                part.name
            );
            continue;
        };
        let primitive = mesh.primitives().next().expect("a primitive");
        let position = primitive
            .get(&::gltf::Semantic::Positions)
            .expect("POSITION");
        assert_eq!(position.count(), part.mesh.positions.len(), "vertex count");
        let indices = primitive.indices().expect("indices");
        assert_eq!(
            indices.count(),
            3 * part.mesh.triangles.len(),
            "index count"
        );
    }
}
