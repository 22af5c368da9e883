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
//!   `{"fault", "thickness"}` (and `"label"`, the fault's, when it has one),
//!   and its own mesh of the same name: one triangle
//!   primitive with `POSITION`, `NORMAL` and indices. A part without triangles
//!   keeps its node but gets no mesh, since glTF allows neither an empty
//!   accessor nor a mesh without primitives; a network without parts is a root
//!   node without children and no buffer at all.
//! - **then a node per intersection line**, named as the relation is
//!   written and the line's wall (`f2 cuts f1 fw`), with one `LINES`
//!   primitive: see [`gltf_lines`](super::gltf_lines).
//! - **then one node per excavation** (cavern or tunnel), after the parts,
//!   named after it, with its closed mesh and `extras` `{"kind":
//!   "excavation", "excavation": "cavern" | "tunnel", "label"}` and a
//!   double-sided material of its own colour, named after it.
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
//! - the **fault blocks** (docs/blocks.md) are in a second scene, `fault
//!   blocks`, so that the default scene shows the faults: its root node
//!   (after the parts' nodes, with the same matrix) has one child per block,
//!   named after it, with `extras` `{"sides", "inside"}` and a closed mesh
//!   of the block's own grey material (`fault block`). A network without
//!   blocks has no second scene.
//! - the **scene's `extras`** record the model: `name`, `units`, `crs`,
//!   `origin` (add it to a position, before the root's rotation, to get model
//!   coordinates), `bounds`, `tolerance` and `order` (faults in construction
//!   order), and `relations` (each as written, with its faults, kind, and a
//!   cut's mode and slip as applied). Positions are in the model's units,
//!   unscaled.
//!
//! gltf-json serialises `extras` only with its `extras` feature, which this
//! crate does not turn on; the writer builds the document with gltf-json,
//! turns it into a JSON value and adds the extras there.

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, Read, Write};

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::Target;
use json::mesh::{Mode, Semantic};
use json::validation::{Checked::Valid, USize64};
use rayon::prelude::*;
use serde_json::Value;

use super::gltf_lines::{self, LineBytes};
use crate::construct::network::{ExcavationInfo, Network, Part};
use crate::geometry::mesh::TriMesh;
use crate::model::FaultId;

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

/// The name of the blocks' scene, its root node and their material.
pub const BLOCKS_SCENE: &str = "fault blocks";
const BLOCK_MATERIAL: &str = "fault block";
/// The blocks' colour (sRGB): a neutral grey, so that the faults stand out.
const BLOCK_COLOR: [f64; 3] = [0.62, 0.62, 0.6];

/// Every mesh the buffer holds, in its order: the parts', the
/// excavations', then the blocks' (the intersection lines' bytes lie
/// between the excavations' and the blocks').
fn meshes(network: &Network) -> Vec<&TriMesh> {
    let parts = network.parts.iter().map(|p| &p.mesh);
    parts
        .chain(network.excavations.iter().map(|e| &e.solid.mesh))
        .chain(network.blocks.blocks.iter().map(|b| &b.mesh))
        .collect()
}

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
    let bytes = glb_container(json.as_bytes(), &doc.bin, &meshes(network))?;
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
    let mut bin = vec![0; doc.bin.len];
    doc.bin.write(&meshes(network), &mut bin);
    Ok((json, bin))
}

/// [`gltf_separate`] with its buffer not held: the JSON, and the `.bin`'s
/// bytes to be written with [`BinStream::write_to`].
pub fn gltf_separate_stream<'a>(
    network: &'a Network,
    bin_name: &str,
) -> Result<(String, BinStream<'a>), GltfError> {
    let uri = bin_uri(bin_name)?;
    let doc = build(network, Some(uri))?;
    let json =
        serde_json::to_string_pretty(&doc.json).map_err(|e| GltfError::Json(e.to_string()))?;
    let stream = BinStream {
        bin: doc.bin,
        meshes: meshes(network),
    };
    Ok((json, stream))
}

/// The `.bin` beside a `.gltf`, ready to be written where it goes.
pub struct BinStream<'a> {
    bin: BinLayout,
    meshes: Vec<&'a TriMesh>,
}

impl BinStream<'_> {
    /// The file's length in bytes (0 for a network without geometry).
    pub fn len(&self) -> u64 {
        self.bin.len as u64
    }

    pub fn is_empty(&self) -> bool {
        self.bin.len == 0
    }

    /// Writes the whole file to `w`.
    pub fn write_to(&self, w: &mut dyn Write) -> io::Result<()> {
        self.bin.stream(&self.meshes, w, STREAM_BATCH)
    }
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

/// A document being written: the JSON (extras included) and the layout of the
/// buffer, whose bytes are written straight into the output afterwards.
struct Document {
    json: Value,
    bin: BinLayout,
}

/// Where each part's data goes in the buffer: `len` bytes in all; per part
/// with triangles, in part order, the offsets of its positions, normals and
/// indices (each 4-byte aligned, as glTF requires).
struct BinLayout {
    len: usize,
    origin: [f64; 3],
    parts: Vec<Option<PartViews>>,
    /// The intersection lines' data, after the parts'.
    lines: LineBytes,
}

#[derive(Clone, Copy)]
struct PartViews {
    positions: usize,
    normals: usize,
    indices: usize,
    end: usize,
}

impl BinLayout {
    /// Fills `bin` (`self.len` bytes) with the positions relative to the
    /// origin and the unit normals as f32 and the indices as u32, all
    /// little-endian; parts in parallel, each into its own range.
    fn write(&self, meshes: &[&TriMesh], bin: &mut [u8]) {
        let mut ranges = Vec::with_capacity(self.parts.len());
        let mut rest = bin;
        let mut at = 0;
        let lines = &self.lines;
        let mut lines_done = false;
        for (&mesh, views) in meshes.iter().zip(&self.parts) {
            if !lines_done
                && !lines.bytes.is_empty()
                && views.is_some_and(|v| v.positions >= lines.offset)
            {
                // The lines' bytes lie between the excavations' and the blocks'.
                let (_, tail) = rest.split_at_mut(lines.offset - at);
                let (mine, tail) = tail.split_at_mut(lines.bytes.len());
                mine.copy_from_slice(&lines.bytes);
                rest = tail;
                at = lines.offset + lines.bytes.len();
                lines_done = true;
            }
            if let Some(v) = views {
                let (_, tail) = rest.split_at_mut(v.positions - at);
                let (mine, tail) = tail.split_at_mut(v.end - v.positions);
                ranges.push((mesh, *v, mine));
                rest = tail;
                at = v.end;
            }
        }
        if !lines_done && !lines.bytes.is_empty() {
            rest[lines.offset - at..lines.offset - at + lines.bytes.len()]
                .copy_from_slice(&lines.bytes);
        }
        let origin = self.origin;
        ranges
            .into_par_iter()
            .for_each(|(mesh, v, out)| fill(mesh, v, origin, out));
    }

    /// The same `self.len` bytes as [`BinLayout::write`], written to `w` in
    /// order: a batch of meshes at a time (about `batch` bytes, at least one)
    /// converted in parallel, so that the buffer is never held whole.
    fn stream(&self, meshes: &[&TriMesh], w: &mut dyn Write, batch: usize) -> io::Result<()> {
        // What lies where in the buffer: a mesh (its views), or the lines.
        let mut pieces: Vec<(usize, Option<(&TriMesh, PartViews)>)> = meshes
            .iter()
            .zip(&self.parts)
            .filter_map(|(&m, v)| v.map(|v| (v.positions, Some((m, v)))))
            .collect();
        if !self.lines.bytes.is_empty() {
            pieces.push((self.lines.offset, None));
        }
        pieces.sort_by_key(|&(offset, _)| offset);
        let mut at = 0;
        let mut rest = &pieces[..];
        while !rest.is_empty() {
            let mut size = 0;
            let take = rest
                .iter()
                .take_while(|(_, piece)| {
                    let first = size == 0;
                    size += piece.map_or(self.lines.bytes.len(), |(_, v)| v.end - v.positions);
                    first || size <= batch
                })
                .count();
            let (batch, tail) = rest.split_at(take);
            rest = tail;
            let filled: Vec<Option<Vec<u8>>> = batch
                .par_iter()
                .map(|(_, piece)| {
                    piece.map(|(mesh, v)| {
                        let mut out = vec![0; v.end - v.positions];
                        fill(mesh, v, self.origin, &mut out);
                        out
                    })
                })
                .collect();
            for ((offset, _), bytes) in batch.iter().zip(&filled) {
                let bytes = bytes.as_deref().unwrap_or(&self.lines.bytes);
                zeros(w, offset - at)?;
                w.write_all(bytes)?;
                at = offset + bytes.len();
            }
        }
        zeros(w, self.len - at)
    }
}

/// About how many bytes of the buffer [`GlbStream::write_to`] converts at
/// once (a few meshes of a large network: the memory it adds).
const STREAM_BATCH: usize = 32 << 20;

/// `n` zero bytes (padding) to `w`.
fn zeros(w: &mut dyn Write, n: usize) -> io::Result<()> {
    io::copy(&mut io::repeat(0).take(n as u64), w).map(|_| ())
}

/// One mesh's bytes, `out` (its views' range of the buffer): the positions
/// relative to the origin and the unit normals as f32 and the indices as
/// u32, all little-endian.
fn fill(mesh: &TriMesh, v: PartViews, origin: [f64; 3], out: &mut [u8]) {
    let (pos, out) = out.split_at_mut(v.normals - v.positions);
    let (nrm, idx) = out.split_at_mut(v.indices - v.normals);
    for (dst, p) in pos.chunks_exact_mut(12).zip(&mesh.positions) {
        write_f32x3(dst, relative_f32(p, origin));
    }
    for (dst, n) in nrm
        .chunks_mut(12 * UNIT_LANES)
        .zip(mesh.normals.chunks(UNIT_LANES))
    {
        let units = unit_f32_lanes(n);
        for (dst, u) in dst.chunks_exact_mut(12).zip(units) {
            write_f32x3(dst, u);
        }
    }
    for (dst, t) in idx.chunks_exact_mut(12).zip(&mesh.triangles) {
        for (d, i) in dst.chunks_exact_mut(4).zip(t) {
            d.copy_from_slice(&i.to_le_bytes());
        }
    }
}

/// Three little-endian f32 into 12 bytes.
#[inline]
fn write_f32x3(dst: &mut [u8], v: [f32; 3]) {
    for (d, c) in dst.chunks_exact_mut(4).zip(v) {
        d.copy_from_slice(&c.to_le_bytes());
    }
}

/// A position relative to the origin, narrowed to f32.
#[inline]
fn relative_f32(p: &[f64; 3], origin: [f64; 3]) -> [f32; 3] {
    [0, 1, 2].map(|k| (p[k] - origin[k]) as f32)
}

/// What makes a material: parts that agree on all of it share one.
#[derive(PartialEq)]
struct MaterialKey {
    fault: FaultId,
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
    let mut bin = 0;
    let mut views = Vec::with_capacity(network.parts.len());
    let encoded: Vec<Result<Option<Encoded>, GltfError>> = network
        .parts
        .par_iter()
        .map(|part| encode(&part.name, &part.mesh, info.origin))
        .collect();
    let top = root.push(json::Node {
        name: Some(model_name.clone()),
        matrix: Some(Z_UP_TO_Y_UP),
        ..json::Node::default()
    });
    let mut materials: Vec<(MaterialKey, json::Index<json::Material>)> = Vec::new();
    let mut children = Vec::with_capacity(network.parts.len());
    for (part, data) in network.parts.iter().zip(encoded) {
        let mesh = match data? {
            Some(data) => {
                let material = material(&mut root, &mut materials, network, part)?;
                let (mesh, v) = mesh(&mut root, &mut bin, &part.name, &part.mesh, &data, material);
                views.push(Some(v));
                Some(mesh)
            }
            None => {
                views.push(None);
                None
            }
        };
        children.push(root.push(json::Node {
            name: Some(part.name.clone()),
            mesh,
            ..json::Node::default()
        }));
    }
    for e in &network.excavations {
        let mesh = match encode(&e.name, &e.solid.mesh, info.origin)? {
            Some(data) => {
                let material = excavation_material(&mut root, e)?;
                let (mesh, v) = mesh(&mut root, &mut bin, &e.name, &e.solid.mesh, &data, material);
                views.push(Some(v));
                Some(mesh)
            }
            None => {
                views.push(None);
                None
            }
        };
        children.push(root.push(json::Node {
            name: Some(e.name.clone()),
            mesh,
            ..json::Node::default()
        }));
    }
    let (line_nodes, lines) = gltf_lines::push_lines(&mut root, &mut bin, network)?;
    children.extend(line_nodes);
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
    block_nodes(&mut root, &mut bin, &mut views, network)?;
    if bin > 0 {
        bin = bin.next_multiple_of(4);
        root.push(json::Buffer {
            byte_length: USize64::from(bin),
            name: None,
            uri: buffer_uri,
            extensions: None,
            extras: Default::default(),
        });
    }

    let mut doc = serde_json::to_value(&root).map_err(|e| GltfError::Json(e.to_string()))?;
    doc["scenes"][0]["extras"] = serde_json::json!({
        "name": info.name,
        "units": info.units.symbol(),
        "crs": info.crs,
        "origin": info.origin,
        "bounds": { "min": info.bounds.0, "max": info.bounds.1 },
        "tolerance": info.tolerance,
        "order": network.order_names(),
        "relations": gltf_lines::relations(network),
    });
    if let Some(materials) = doc.get_mut("materials").and_then(Value::as_array_mut) {
        for material in materials {
            shortest_f32(&mut material["pbrMetallicRoughness"]);
        }
    }
    for (i, part) in network.parts.iter().enumerate() {
        let extras = &mut doc["nodes"][i + 1]["extras"];
        *extras = serde_json::json!({
            "fault": network.fault_name(part.fault),
            "thickness": part.thickness,
        });
        if let Some(label) = &network.faults[part.fault].label {
            extras["label"] = Value::from(label.as_str());
        }
    }
    // Node order: the root, the parts, the excavations, the relations'
    // lines, then the blocks' root and its blocks.
    let first_line = 1 + network.parts.len() + network.excavations.len();
    let mut line_nodes = 0;
    for (j, (rel, line)) in gltf_lines::lines(network).enumerate() {
        doc["nodes"][first_line + j]["extras"] = gltf_lines::extras(network, rel, line);
        line_nodes += 1;
    }
    for (i, e) in network.excavations.iter().enumerate() {
        doc["nodes"][network.parts.len() + i + 1]["extras"] = serde_json::json!({
            "kind": "excavation",
            "excavation": e.kind.word(),
            "label": e.label,
        });
    }
    let first_block = first_line + line_nodes + 1;
    for (i, block) in network.blocks.blocks.iter().enumerate() {
        let names = |ids: &mut dyn Iterator<Item = String>| ids.collect::<Vec<String>>();
        doc["nodes"][first_block + i]["extras"] = serde_json::json!({
            "sides": names(&mut block.sides.iter().map(|&(f, s)| {
                format!("{}:{}", network.fault_name(f), s.short())
            })),
            "inside": names(&mut block.inside.iter().map(|&f| network.fault_name(f).to_string())),
        });
    }
    Ok(Document {
        json: sorted_keys(doc),
        bin: BinLayout {
            len: bin,
            origin: info.origin,
            parts: views,
            lines,
        },
    })
}

/// A part's checked data: its vertex count and the bounds of its f32
/// positions (`None` when it has no triangles). The bytes themselves are
/// written by [`BinLayout::write`], with the same conversions.
struct Encoded {
    vertices: usize,
    min: [f32; 3],
    max: [f32; 3],
}

/// The blocks' scene (see the module docs): its root node, a node per
/// block, their meshes (buffer views appended to `views`) and material.
fn block_nodes(
    root: &mut json::Root,
    bin: &mut usize,
    views: &mut Vec<Option<PartViews>>,
    network: &Network,
) -> Result<(), GltfError> {
    let blocks = &network.blocks.blocks;
    if blocks.is_empty() {
        return Ok(());
    }
    let origin = network.info.origin;
    let encoded: Vec<Result<Option<Encoded>, GltfError>> = blocks
        .par_iter()
        .map(|b| encode(&b.name, &b.mesh, origin))
        .collect();
    let top = root.push(json::Node {
        name: Some(BLOCKS_SCENE.to_string()),
        matrix: Some(Z_UP_TO_Y_UP),
        ..json::Node::default()
    });
    let [r, g, b] = BLOCK_COLOR.map(|c| srgb_to_linear(c) as f32);
    let mut material = None;
    let mut children = Vec::with_capacity(blocks.len());
    for (block, data) in blocks.iter().zip(encoded) {
        let mesh = match data? {
            Some(data) => {
                let m = *material.get_or_insert_with(|| {
                    root.push(json::Material {
                        name: Some(BLOCK_MATERIAL.to_string()),
                        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
                            metallic_factor: json::material::StrengthFactor(0.0),
                            roughness_factor: json::material::StrengthFactor(ROUGHNESS),
                            ..Default::default()
                        },
                        ..Default::default()
                    })
                });
                let (mesh, v) = mesh(root, bin, &block.name, &block.mesh, &data, m);
                views.push(Some(v));
                Some(mesh)
            }
            None => {
                views.push(None);
                None
            }
        };
        children.push(root.push(json::Node {
            name: Some(block.name.clone()),
            mesh,
            ..json::Node::default()
        }));
    }
    root.nodes[top.value()].children = Some(children);
    root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(BLOCKS_SCENE.to_string()),
        nodes: vec![top],
    });
    Ok(())
}

fn encode(name: &str, mesh: &TriMesh, origin: [f64; 3]) -> Result<Option<Encoded>, GltfError> {
    let name = || name.to_string();
    if mesh.normals.len() != mesh.positions.len() {
        return Err(GltfError::NormalCount {
            part: name(),
            positions: mesh.positions.len(),
            normals: mesh.normals.len(),
        });
    }
    let vertices = mesh.positions.len();
    // The largest index first (a loop without early exit, which vectorises);
    // only a mesh with a bad index is searched for the first one.
    let largest = mesh.triangles.iter().flatten().fold(0, |m, &i| m.max(i));
    let indices_ok = (largest as usize) < vertices && largest != u32::MAX;
    for (triangle, t) in mesh.triangles.iter().enumerate().filter(|_| !indices_ok) {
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
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for (vertex, (p, n)) in mesh.positions.iter().zip(&mesh.normals).enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(GltfError::NonFinite {
                part: name(),
                what: "position",
                vertex,
            });
        }
        let relative = relative_f32(p, origin);
        if !relative.iter().all(|c| c.is_finite()) {
            return Err(GltfError::OutOfRange {
                part: name(),
                vertex,
            });
        }
        for k in 0..3 {
            min[k] = min[k].min(relative[k]);
            max[k] = max[k].max(relative[k]);
        }
        if !n.iter().all(|c| c.is_finite()) {
            return Err(GltfError::NonFinite {
                part: name(),
                what: "normal",
                vertex,
            });
        }
        if n.iter().all(|&c| c == 0.0) {
            return Err(GltfError::ZeroNormal {
                part: name(),
                vertex,
            });
        }
    }
    if mesh.triangles.is_empty() {
        return Ok(None);
    }
    Ok(Some(Encoded { vertices, min, max }))
}

/// Normals converted together by [`unit_f32_lanes`].
const UNIT_LANES: usize = 4;

/// The nearest f32 vectors to the directions of up to [`UNIT_LANES`]
/// normals, none of them zero ([`encode`] checks): each is divided by its
/// largest component first, so that squaring cannot overflow, then by its
/// length. In structure-of-arrays form, so that the divisions and square
/// roots run on vectors of normals; each lane does the operations of one
/// normal in the same order. Missing lanes repeat the first normal.
// Indexed loops over lanes and components: the structure-of-arrays form is the point.
#[allow(clippy::needless_range_loop)]
fn unit_f32_lanes(normals: &[[f64; 3]]) -> [[f32; 3]; UNIT_LANES] {
    let mut n = [[0.0; UNIT_LANES]; 3];
    for k in 0..UNIT_LANES {
        let v = normals
            .get(k)
            .or(normals.first())
            .copied()
            .unwrap_or([1.0; 3]);
        for c in 0..3 {
            n[c][k] = v[c];
        }
    }
    let mut scale = [0.0f64; UNIT_LANES];
    for c in 0..3 {
        for k in 0..UNIT_LANES {
            scale[k] = scale[k].max(n[c][k].abs());
        }
    }
    let mut s = [[0.0; UNIT_LANES]; 3];
    for c in 0..3 {
        for k in 0..UNIT_LANES {
            s[c][k] = n[c][k] / scale[k];
        }
    }
    let mut len = [0.0f64; UNIT_LANES];
    for k in 0..UNIT_LANES {
        len[k] = (s[0][k] * s[0][k] + s[1][k] * s[1][k] + s[2][k] * s[2][k]).sqrt();
    }
    let mut out = [[0.0f32; 3]; UNIT_LANES];
    for (k, o) in out.iter_mut().enumerate() {
        for c in 0..3 {
            o[c] = (s[c][k] / len[k]) as f32;
        }
    }
    out
}

fn material(
    root: &mut json::Root,
    materials: &mut Vec<(MaterialKey, json::Index<json::Material>)>,
    network: &Network,
    part: &Part,
) -> Result<json::Index<json::Material>, GltfError> {
    if !part.color.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(GltfError::BadColor {
            part: part.name.clone(),
            color: part.color,
        });
    }
    let key = MaterialKey {
        fault: part.fault,
        color: part.color.map(f64::to_bits),
        double_sided: part.thickness == 0.0,
    };
    if let Some((_, index)) = materials.iter().find(|(k, _)| *k == key) {
        return Ok(*index);
    }
    let [r, g, b] = part.color.map(|c| srgb_to_linear(c) as f32);
    let index = root.push(json::Material {
        name: Some(network.fault_name(part.fault).to_string()),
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

/// An excavation's own material, named after it: its colour, double-sided
/// so that its walls show from inside too.
fn excavation_material(
    root: &mut json::Root,
    e: &ExcavationInfo,
) -> Result<json::Index<json::Material>, GltfError> {
    if !e.color.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(GltfError::BadColor {
            part: e.name.clone(),
            color: e.color,
        });
    }
    let [r, g, b] = e.color.map(|c| srgb_to_linear(c) as f32);
    Ok(root.push(json::Material {
        name: Some(e.name.clone()),
        double_sided: true,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(ROUGHNESS),
            ..Default::default()
        },
        ..Default::default()
    }))
}

/// The mesh of a part (or excavation, or block) and its buffer views, appended at
/// byte `*bin` of the buffer (which advances past them).
fn mesh(
    root: &mut json::Root,
    bin: &mut usize,
    name: &str,
    tri_mesh: &TriMesh,
    data: &Encoded,
    material: json::Index<json::Material>,
) -> (json::Index<json::Mesh>, PartViews) {
    let vertices = data.vertices;
    let vec3 = |v: [f32; 3]| Value::from(v.map(f64::from).to_vec());

    let (view, at_positions) = push_view(root, bin, Target::ArrayBuffer, 12 * vertices);
    let positions = root.push(accessor(view, vertices, ComponentType::F32, Type::Vec3, {
        Some((vec3(data.min), vec3(data.max)))
    }));

    let (view, at_normals) = push_view(root, bin, Target::ArrayBuffer, 12 * vertices);
    let normals = root.push(accessor(
        view,
        vertices,
        ComponentType::F32,
        Type::Vec3,
        None,
    ));

    let triangles = &tri_mesh.triangles;
    // Always u32, as the issue specifies: one index type for every part, so
    // readers and diffs of the JSON see the same layout for any mesh size.
    let (view, at_indices) = push_view(root, bin, Target::ElementArrayBuffer, 12 * triangles.len());
    let component = ComponentType::U32;
    let indices = root.push(accessor(
        view,
        3 * triangles.len(),
        component,
        Type::Scalar,
        None,
    ));

    let views = PartViews {
        positions: at_positions,
        normals: at_normals,
        indices: at_indices,
        end: *bin,
    };
    let mesh = root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(name.to_string()),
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
    });
    (mesh, views)
}

/// Appends a buffer view of `len` bytes at byte `*bin` rounded up to a 4-byte
/// boundary (advancing `*bin` past it); returns it and its offset.
pub(super) fn push_view(
    root: &mut json::Root,
    bin: &mut usize,
    target: Target,
    len: usize,
) -> (json::Index<json::buffer::View>, usize) {
    let offset = bin.next_multiple_of(4);
    *bin = offset + len;
    let view = root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(len),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Valid(target)),
        extensions: None,
        extras: Default::default(),
    });
    (view, offset)
}

pub(super) fn accessor(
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

/// The GLB container's bytes before the buffer's data: the 12-byte header,
/// the JSON chunk padded with spaces and, if there is a buffer, the BIN
/// chunk's header; with the length of the whole file.
fn glb_head(json: &[u8], bin: &BinLayout) -> Result<(Vec<u8>, u64), GltfError> {
    let json_len = json.len().next_multiple_of(4);
    let bin_len = bin.len.next_multiple_of(4);
    let total = 12 + 8 + json_len as u64 + if bin.len == 0 { 0 } else { 8 + bin_len as u64 };
    let length = u32::try_from(total).map_err(|_| GltfError::TooLarge { bytes: total })?;
    let mut head = Vec::with_capacity(28 + json_len);
    head.extend(GLB_MAGIC);
    head.extend(GLB_VERSION.to_le_bytes());
    head.extend(length.to_le_bytes());
    head.extend((json_len as u32).to_le_bytes());
    head.extend(CHUNK_JSON.to_le_bytes());
    head.extend(json);
    head.resize(head.len() + json_len - json.len(), b' ');
    if bin.len > 0 {
        head.extend((bin_len as u32).to_le_bytes());
        head.extend(CHUNK_BIN.to_le_bytes());
    }
    Ok((head, total))
}

/// The GLB container: [`glb_head`], then the BIN chunk padded with zeros,
/// its data written in place (one allocation for the whole file).
fn glb_container(json: &[u8], bin: &BinLayout, meshes: &[&TriMesh]) -> Result<Vec<u8>, GltfError> {
    let (head, total) = glb_head(json, bin)?;
    // Zeroed in one allocation (fresh pages from the system, not written
    // twice), then filled in place: headers and JSON, then the buffer.
    let mut out = vec![0u8; total as usize];
    out[..head.len()].copy_from_slice(&head);
    if bin.len > 0 {
        let start = head.len();
        bin.write(meshes, &mut out[start..start + bin.len]);
    }
    Ok(out)
}

/// A `.glb` ready to be written where it goes, [`glb`]'s bytes without
/// holding them: a large network's glb is the size of its parts in f32
/// (1.1 GB at 1,000 faults at 160 x 80).
pub struct GlbStream<'a> {
    head: Vec<u8>,
    total: u64,
    bin: BinLayout,
    meshes: Vec<&'a TriMesh>,
}

/// The network's `.glb` as [`glb`] makes it, to be written with
/// [`GlbStream::write_to`].
pub fn glb_stream(network: &Network) -> Result<GlbStream<'_>, GltfError> {
    let doc = build(network, None)?;
    let json = serde_json::to_string(&doc.json).map_err(|e| GltfError::Json(e.to_string()))?;
    let (head, total) = glb_head(json.as_bytes(), &doc.bin)?;
    Ok(GlbStream {
        head,
        total,
        bin: doc.bin,
        meshes: meshes(network),
    })
}

impl GlbStream<'_> {
    /// The file's length in bytes.
    pub fn len(&self) -> u64 {
        self.total
    }

    /// Whether the file is empty (never: a glb has a header).
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Writes the whole file to `w`.
    pub fn write_to(&self, w: &mut dyn Write) -> io::Result<()> {
        self.write_in_batches(w, STREAM_BATCH)
    }

    fn write_in_batches(&self, w: &mut dyn Write, batch: usize) -> io::Result<()> {
        w.write_all(&self.head)?;
        if self.bin.len > 0 {
            self.bin.stream(&self.meshes, w, batch)?;
            zeros(w, self.bin.len.next_multiple_of(4) - self.bin.len)?;
        }
        Ok(())
    }
}

/// Debug builds read every `.glb` back with the `gltf` crate and compare the
/// counts of nodes, vertices and triangles with the network.
#[cfg(debug_assertions)]
fn check_read_back(bytes: &[u8], network: &Network) {
    let gltf = ::gltf::Gltf::from_slice(bytes).expect("faultline wrote a glTF it cannot read");
    let nodes: Vec<_> = gltf.nodes().collect();
    let lines = gltf_lines::lines(network).count();
    let blocks = network.blocks.blocks.len();
    let block_nodes = if blocks > 0 { blocks + 1 } else { 0 };
    let count = network.parts.len() + network.excavations.len() + 1 + lines + block_nodes;
    assert_eq!(nodes.len(), count, "node count");
    for (node, part) in nodes[1..=network.parts.len()].iter().zip(&network.parts) {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn figure4() -> crate::construct::Built {
        let (checked, diags) = crate::check(include_str!("../../examples/figure4.fault"));
        let checked = checked.unwrap_or_else(|| panic!("{diags:?}"));
        crate::construct::construct(&checked, &Default::default()).expect("figure 4 builds")
    }

    #[test]
    fn a_streamed_glb_is_the_held_one_byte_for_byte_in_batches_of_any_size() {
        let built = figure4();
        let held = glb(&built.network).unwrap();
        let stream = glb_stream(&built.network).unwrap();
        assert_eq!(stream.len(), held.len() as u64);
        assert!(built.network.parts.len() > 2 && !built.network.blocks.blocks.is_empty());
        // One mesh a batch, a few, and all at once.
        for batch in [1, 64 << 10, STREAM_BATCH] {
            let mut out = Vec::new();
            stream.write_in_batches(&mut out, batch).unwrap();
            assert!(out == held, "batch {batch}: the streamed glb differs");
        }
    }

    #[test]
    fn a_failing_writer_stops_the_stream_with_its_error() {
        struct Full(usize);
        impl Write for Full {
            fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
                if self.0 < buf.len() {
                    return Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"));
                }
                self.0 -= buf.len();
                Ok(buf.len())
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let built = figure4();
        let stream = glb_stream(&built.network).unwrap();
        let e = stream.write_to(&mut Full(1000)).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
    }
}
