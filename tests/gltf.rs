//! The glTF back end: networks built by hand, written, read back with the
//! `gltf` crate, and (with FAULTLINE_VALIDATE=1) checked by the Khronos
//! glTF-Validator.

mod common;
use common::{part, typed};

use faultline::construct::named::{ModelInfo, Network as Named};
use faultline::construct::network::Network;
use faultline::emit::gltf::{
    glb, gltf_separate, json_chunk, srgb_to_linear, GltfError, GENERATOR, ROUGHNESS,
};
use faultline::geometry::mesh::TriMesh;

// ---- networks ----------------------------------------------------------------

fn info(name: Option<&str>, origin: [f64; 3]) -> ModelInfo {
    ModelInfo {
        name: name.map(str::to_string),
        units: "m".to_string(),
        crs: Some("EPSG:32633".to_string()),
        origin,
        bounds: (
            origin,
            [origin[0] + 1000.0, origin[1] + 1000.0, origin[2] + 500.0],
        ),
        tolerance: 0.01,
    }
}

/// An axis-aligned box: four vertices and two outward, counter-clockwise
/// triangles per face, flat normals.
fn box_mesh(lo: [f64; 3], hi: [f64; 3]) -> TriMesh {
    let mut mesh = TriMesh::default();
    // For each axis and side: the normal, and two in-face axes (u, v) with u x v = normal.
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (u, v) = if side > 0.0 {
                ((axis + 1) % 3, (axis + 2) % 3)
            } else {
                ((axis + 2) % 3, (axis + 1) % 3)
            };
            let mut normal = [0.0; 3];
            normal[axis] = side;
            let base = mesh.positions.len() as u32;
            for (a, b) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
                let mut p = [0.0; 3];
                p[axis] = if side > 0.0 { hi[axis] } else { lo[axis] };
                p[u] = if a == 0 { lo[u] } else { hi[u] };
                p[v] = if b == 0 { lo[v] } else { hi[v] };
                mesh.positions.push(p);
                mesh.normals.push(normal);
            }
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
        }
    }
    mesh
}

/// An open quad in the plane z = `z`, normal +z (scaled by `normal_scale`, to
/// check that the writer normalises).
fn quad_mesh(lo: [f64; 2], hi: [f64; 2], z: f64, normal_scale: f64) -> TriMesh {
    TriMesh {
        positions: vec![
            [lo[0], lo[1], z],
            [hi[0], lo[1], z],
            [hi[0], hi[1], z],
            [lo[0], hi[1], z],
        ],
        normals: vec![[0.0, 0.0, normal_scale]; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// A tilted open surface with normals that are unit in f64 but not on the
/// f32 grid: a plane with normal (1, 2, 3)/|..|.
fn tilted_mesh(n: usize) -> TriMesh {
    let normal = [1.0, 2.0, 3.0].map(|c: f64| c / 14f64.sqrt());
    let mut mesh = TriMesh::default();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 * 7.3, j as f64 * 5.1);
            mesh.positions.push([x, y, -(x + 2.0 * y) / 3.0]);
            mesh.normals.push(normal);
        }
    }
    for j in 0..n as u32 - 1 {
        for i in 0..n as u32 - 1 {
            let a = j * n as u32 + i;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32);
            mesh.triangles.push([a, b, c]);
            mesh.triangles.push([a, c, d]);
        }
    }
    mesh
}

const RED: [f64; 3] = [0.839, 0.153, 0.157];
const BLUE: [f64; 3] = [0.122, 0.467, 0.706];
const GREY: [f64; 3] = [0.5, 0.5, 0.5];

/// A closed box body and an open quad, at small coordinates.
fn two_faults_by_name() -> Named {
    Named {
        info: info(Some("two faults"), [0.0, 0.0, 0.0]),
        order: vec!["F1".into(), "F2".into()],
        parts: vec![
            part(
                "F1",
                "F1",
                RED,
                10.0,
                box_mesh([0.0, 0.0, -100.0], [10.0, 200.0, 0.0]),
            ),
            part(
                "F2",
                "F2",
                GREY,
                0.0,
                quad_mesh([0.0, 0.0], [300.0, 150.0], -50.0, 1.0),
            ),
        ],
    }
}

fn two_faults() -> Network {
    typed(two_faults_by_name())
}

const UTM: [f64; 3] = [400_000.0, 2_500_000.0, -3_000.0];

/// A box at UTM scale, whose corners are not on any coarse grid.
fn utm_box() -> Network {
    let lo = [400_123.456_7, 2_500_321.987_6, -2_345.678_9];
    let hi = [400_987.654_3, 2_500_765.432_1, -1_234.567_8];
    typed(Named {
        info: info(Some("utm"), UTM),
        order: vec!["Main".into()],
        parts: vec![part("Main", "Main", BLUE, 25.0, box_mesh(lo, hi))],
    })
}

/// Two parts of the same fault (split by another), and that other fault.
fn shared_fault() -> Network {
    typed(Named {
        info: info(None, [0.0, 0.0, 0.0]),
        order: vec!["Cut".into(), "F1".into()],
        parts: vec![
            part(
                "Cut",
                "Cut",
                GREY,
                0.0,
                quad_mesh([0.0, 0.0], [10.0, 10.0], 0.0, 3.0),
            ),
            part(
                "F1.north",
                "F1",
                RED,
                5.0,
                box_mesh([0.0, 5.0, -5.0], [1.0, 10.0, 0.0]),
            ),
            part(
                "F1.south",
                "F1",
                RED,
                5.0,
                box_mesh([0.0, 0.0, -5.0], [1.0, 5.0, 0.0]),
            ),
        ],
    })
}

fn empty_network() -> Network {
    typed(Named {
        info: info(Some("empty"), [0.0, 0.0, 0.0]),
        order: vec![],
        parts: vec![],
    })
}

/// A part without triangles between two that have some.
fn with_empty_part() -> Network {
    let mut network = two_faults_by_name();
    network.order.insert(1, "Ghost".into());
    network
        .parts
        .insert(1, part("Ghost", "Ghost", BLUE, 3.0, TriMesh::default()));
    typed(network)
}

/// More than 65 535 vertices: u32 indices.
fn big_network() -> Network {
    typed(Named {
        info: info(Some("big"), [0.0, 0.0, 0.0]),
        order: vec!["Tilted".into()],
        parts: vec![part("Tilted", "Tilted", BLUE, 0.0, tilted_mesh(260))],
    })
}

// ---- reading back --------------------------------------------------------------

struct Read {
    doc: gltf::Document,
    buffers: Vec<gltf::buffer::Data>,
    json: serde_json::Value,
}

fn read_glb(bytes: &[u8]) -> Read {
    let (doc, buffers, _) = gltf::import_slice(bytes).expect("the glb parses");
    let glb = gltf::Glb::from_slice(bytes).expect("a glb container");
    let json = serde_json::from_slice(&glb.json).expect("JSON chunk");
    Read { doc, buffers, json }
}

fn glb_of(network: &Network) -> Vec<u8> {
    glb(network).expect("the network is written")
}

/// Positions, normals and triangles of each mesh node, by node name.
#[allow(clippy::type_complexity)]
fn meshes(read: &Read) -> Vec<(String, Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>)> {
    let mut out = Vec::new();
    for node in read.doc.nodes() {
        let Some(mesh) = node.mesh() else { continue };
        let primitive = mesh.primitives().next().unwrap();
        let reader = primitive.reader(|b| Some(&read.buffers[b.index()]));
        out.push((
            node.name().unwrap().to_string(),
            reader.read_positions().unwrap().collect(),
            reader.read_normals().unwrap().collect(),
            reader.read_indices().unwrap().into_u32().collect(),
        ));
    }
    out
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---- structure -----------------------------------------------------------------

#[test]
fn one_node_and_mesh_per_part_under_a_root() {
    let read = read_glb(&glb_of(&two_faults()));
    let nodes: Vec<_> = read.doc.nodes().collect();
    assert_eq!(nodes.len(), 3);
    assert_eq!(read.doc.meshes().count(), 2);
    assert_eq!(read.doc.materials().count(), 2);

    let scene = read.doc.default_scene().expect("a default scene");
    assert_eq!(scene.name(), Some("two faults"));
    let roots: Vec<_> = scene.nodes().collect();
    assert_eq!(roots.len(), 1);
    let root = &roots[0];
    assert_eq!(root.name(), Some("two faults"));
    assert!(root.mesh().is_none());
    let children: Vec<_> = root
        .children()
        .map(|n| n.name().unwrap().to_string())
        .collect();
    assert_eq!(children, ["F1", "F2"]);
    for child in root.children() {
        let mesh = child.mesh().expect("a part node has a mesh");
        assert_eq!(mesh.name(), child.name());
        let primitive = mesh.primitives().next().unwrap();
        assert_eq!(primitive.mode(), gltf::mesh::Mode::Triangles);
        assert_eq!(primitive.material().name(), child.name());
    }
    assert_eq!(read.doc.buffers().count(), 1);
}

#[test]
fn counts_survive_the_round_trip() {
    let network = shared_fault();
    let read = read_glb(&glb_of(&network));
    let meshes = meshes(&read);
    assert_eq!(meshes.len(), network.parts.len());
    for ((name, positions, normals, indices), part) in meshes.iter().zip(&network.parts) {
        assert_eq!(name, &part.name);
        assert_eq!(positions.len(), part.mesh.positions.len());
        assert_eq!(normals.len(), part.mesh.normals.len());
        let triangles: Vec<u32> = part.mesh.triangles.iter().flatten().copied().collect();
        assert_eq!(indices, &triangles);
    }
}

#[test]
fn root_rotation_turns_z_up_into_y_up() {
    let read = read_glb(&glb_of(&two_faults()));
    let root = read.doc.default_scene().unwrap().nodes().next().unwrap();
    let m = root.transform().matrix(); // column-major: m[column][row]
    let apply = |v: [f32; 3]| -> [f32; 3] {
        [0, 1, 2].map(|r| (0..3).map(|c| m[c][r] * v[c]).sum::<f32>() + m[3][r])
    };
    assert_eq!(
        apply([0.0, 0.0, 1.0]),
        [0.0, 1.0, 0.0],
        "model up is glTF up"
    );
    assert_eq!(apply([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0], "east stays +x");
    assert_eq!(apply([0.0, 1.0, 0.0]), [0.0, 0.0, -1.0], "north is -z");
    let (translation, _, scale) = root.transform().decomposed();
    assert_eq!(translation, [0.0; 3], "the root only rotates");
    assert_eq!(scale, [1.0; 3]);
    // Part nodes carry no transform of their own.
    for child in root.children() {
        assert_eq!(
            child.transform().matrix(),
            gltf::scene::Transform::Decomposed {
                translation: [0.0; 3],
                rotation: [0.0, 0.0, 0.0, 1.0],
                scale: [1.0; 3]
            }
            .matrix()
        );
    }
}

// ---- positions and normals ------------------------------------------------------

#[test]
fn position_min_max_are_those_of_the_data() {
    for network in [two_faults(), utm_box(), shared_fault(), big_network()] {
        let read = read_glb(&glb_of(&network));
        for mesh in read.doc.meshes() {
            let primitive = mesh.primitives().next().unwrap();
            let accessor = primitive.get(&gltf::Semantic::Positions).unwrap();
            let reader = primitive.reader(|b| Some(&read.buffers[b.index()]));
            let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in &positions {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let as_f32 = |v: gltf::json::Value| -> Vec<f32> {
                let v: Vec<f64> = serde_json::from_value(v).unwrap();
                // Exact: the JSON holds the f32 values widened to f64.
                v.into_iter()
                    .map(|c| {
                        assert_eq!(c, f64::from(c as f32), "min/max not an f32 value");
                        c as f32
                    })
                    .collect()
            };
            assert_eq!(as_f32(accessor.min().unwrap()), lo, "{:?}", mesh.name());
            assert_eq!(as_f32(accessor.max().unwrap()), hi, "{:?}", mesh.name());
            // The bounding box of the box part is that of the model data too.
            assert_eq!(accessor.data_type(), gltf::accessor::DataType::F32);
            assert_eq!(accessor.dimensions(), gltf::accessor::Dimensions::Vec3);
        }
    }
}

#[test]
fn positions_are_relative_to_the_origin_with_millimetre_precision() {
    let network = utm_box();
    let read = read_glb(&glb_of(&network));
    let meshes = meshes(&read);
    let (_, positions, _, _) = &meshes[0];
    let model = &network.parts[0].mesh.positions;
    assert_eq!(positions.len(), model.len());
    let mut worst: f64 = 0.0;
    for (written, original) in positions.iter().zip(model) {
        for k in 0..3 {
            let back = f64::from(written[k]) + UTM[k];
            worst = worst.max((back - original[k]).abs());
        }
    }
    assert!(worst < 1e-3, "worst error {worst} m");
    // Narrowing the absolute coordinate instead would be off by up to 0.125 m here.
    let naive = (2_500_321.987_6f64 as f32 as f64 - 2_500_321.987_6).abs();
    assert!(
        naive > 1e-2,
        "the test would not see a missing origin ({naive})"
    );
}

#[test]
fn normals_are_unit_in_f32() {
    for network in [two_faults(), shared_fault(), big_network()] {
        let read = read_glb(&glb_of(&network));
        for (name, _, normals, _) in meshes(&read) {
            for n in normals {
                let len = n
                    .iter()
                    .map(|&c| f64::from(c) * f64::from(c))
                    .sum::<f64>()
                    .sqrt();
                assert!(close(len, 1.0, 1e-6), "{name}: |{n:?}| = {len}");
            }
        }
    }
    // The quad's normals were given with length 3.
    let read = read_glb(&glb_of(&shared_fault()));
    assert_eq!(meshes(&read)[0].2[0], [0.0, 0.0, 1.0]);
}

#[test]
fn indices_are_u32_for_any_vertex_count() {
    let small = read_glb(&glb_of(&two_faults()));
    for mesh in small.doc.meshes() {
        let indices = mesh.primitives().next().unwrap().indices().unwrap();
        assert_eq!(indices.data_type(), gltf::accessor::DataType::U32);
    }
    let network = big_network();
    assert!(network.parts[0].mesh.positions.len() > 65_535);
    let big = read_glb(&glb_of(&network));
    let mesh = big.doc.meshes().next().unwrap();
    let indices = mesh.primitives().next().unwrap().indices().unwrap();
    assert_eq!(indices.data_type(), gltf::accessor::DataType::U32);
    let (_, _, _, read) = &meshes(&big)[0];
    let written: Vec<u32> = network.parts[0]
        .mesh
        .triangles
        .iter()
        .flatten()
        .copied()
        .collect();
    assert_eq!(read, &written);
}

// ---- materials ----------------------------------------------------------------

#[test]
fn srgb_transfer_function() {
    assert_eq!(srgb_to_linear(0.0), 0.0);
    assert_eq!(srgb_to_linear(1.0), 1.0);
    assert!(close(srgb_to_linear(0.5), 0.214_041_140_5, 1e-9));
    assert!(close(srgb_to_linear(0.04045), 0.04045 / 12.92, 1e-15));
    // The two pieces meet (to within the rounding of the standard's constants).
    assert!(close(srgb_to_linear(0.040_450_001), 0.04045 / 12.92, 1e-8));
    assert!(close(srgb_to_linear(0.02), 0.02 / 12.92, 1e-15));
}

#[test]
fn materials_are_linear_and_sided_by_thickness() {
    let read = read_glb(&glb_of(&two_faults()));
    let materials: Vec<_> = read.doc.materials().collect();
    assert_eq!(materials.len(), 2);

    let body = &materials[0];
    assert_eq!(body.name(), Some("F1"));
    assert!(
        !body.double_sided(),
        "a closed body keeps back-face culling"
    );
    let pbr = body.pbr_metallic_roughness();
    let expected = RED.map(|c| srgb_to_linear(c) as f32);
    assert_eq!(&pbr.base_color_factor()[..3], &expected[..]);
    assert_eq!(pbr.base_color_factor()[3], 1.0);
    assert_eq!(pbr.metallic_factor(), 0.0);
    assert_eq!(pbr.roughness_factor(), ROUGHNESS);

    let open = &materials[1];
    assert_eq!(open.name(), Some("F2"));
    assert!(
        open.double_sided(),
        "an open surface is seen from both sides"
    );
    let grey = open.pbr_metallic_roughness().base_color_factor();
    for c in &grey[..3] {
        assert!(
            close(f64::from(*c), 0.21404, 1e-5),
            "sRGB 0.5 is linear {c}"
        );
    }
    assert_eq!(open.alpha_mode(), gltf::material::AlphaMode::Opaque);
}

#[test]
fn parts_of_a_fault_share_its_material() {
    let read = read_glb(&glb_of(&shared_fault()));
    let materials: Vec<_> = read
        .doc
        .materials()
        .map(|m| m.name().unwrap().to_string())
        .collect();
    assert_eq!(materials, ["Cut", "F1"]);
    let by_node: Vec<(String, Option<usize>)> = read
        .doc
        .nodes()
        .filter_map(|n| {
            let mesh = n.mesh()?;
            let material = mesh.primitives().next()?.material().index();
            Some((n.name()?.to_string(), material))
        })
        .collect();
    assert_eq!(
        by_node,
        [
            ("Cut".to_string(), Some(0)),
            ("F1.north".to_string(), Some(1)),
            ("F1.south".to_string(), Some(1)),
        ]
    );
}

// ---- metadata -----------------------------------------------------------------

#[test]
fn extras_record_the_model_and_the_parts() {
    let network = utm_box();
    let read = read_glb(&glb_of(&network));
    let json = &read.json;
    assert_eq!(json["asset"]["version"], "2.0");
    assert_eq!(json["asset"]["generator"], GENERATOR);
    assert_eq!(
        GENERATOR,
        format!("faultline {}", env!("CARGO_PKG_VERSION"))
    );

    let scene = &json["scenes"][0]["extras"];
    assert_eq!(scene["name"], "utm");
    assert_eq!(scene["units"], "m");
    assert_eq!(scene["crs"], "EPSG:32633");
    assert_eq!(scene["origin"], serde_json::json!(UTM));
    assert_eq!(scene["order"], serde_json::json!(["Main"]));
    assert_eq!(scene["tolerance"], 0.01);
    assert_eq!(
        scene["bounds"]["min"],
        serde_json::json!(network.info.bounds.0)
    );

    assert!(json["nodes"][0].get("extras").is_none());
    let node = &json["nodes"][1];
    assert_eq!(node["name"], "Main");
    assert_eq!(
        node["extras"],
        serde_json::json!({"fault": "Main", "thickness": 25.0})
    );
}

#[test]
fn unnamed_model_root_is_called_faultline() {
    let read = read_glb(&glb_of(&shared_fault()));
    let root = read.doc.default_scene().unwrap().nodes().next().unwrap();
    assert_eq!(root.name(), Some("faultline"));
    assert_eq!(
        read.json["scenes"][0]["extras"]["name"],
        serde_json::Value::Null
    );
}

// ---- edge cases ---------------------------------------------------------------

#[test]
fn empty_network_is_a_valid_file() {
    let bytes = glb_of(&empty_network());
    let read = read_glb(&bytes);
    assert_eq!(read.doc.nodes().count(), 1);
    assert_eq!(read.doc.meshes().count(), 0);
    assert_eq!(read.doc.buffers().count(), 0);
    assert_eq!(read.doc.accessors().count(), 0);
    let root = read.doc.default_scene().unwrap().nodes().next().unwrap();
    assert_eq!(root.children().count(), 0);
    assert!(
        read.json["nodes"][0].get("children").is_none(),
        "no empty children array"
    );
    // Header and a JSON chunk only.
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 20 + json_len);

    let (json, bin) = gltf_separate(&empty_network(), "empty.bin").unwrap();
    assert!(bin.is_empty());
    assert!(!json.contains("empty.bin"));
    gltf::Gltf::from_slice(json.as_bytes()).expect("the .gltf parses");
}

#[test]
fn a_part_without_triangles_keeps_its_node_but_has_no_mesh() {
    let network = with_empty_part();
    let read = read_glb(&glb_of(&network));
    let names: Vec<_> = read
        .doc
        .nodes()
        .map(|n| n.name().unwrap().to_string())
        .collect();
    assert_eq!(names, ["two faults", "F1", "Ghost", "F2"]);
    let ghost = read.doc.nodes().nth(2).unwrap();
    assert!(ghost.mesh().is_none());
    assert_eq!(read.doc.meshes().count(), 2);
    // Its fault has no other part: no unused material.
    let materials: Vec<_> = read
        .doc
        .materials()
        .map(|m| m.name().unwrap().to_string())
        .collect();
    assert_eq!(materials, ["F1", "F2"]);
    assert_eq!(read.json["nodes"][2]["extras"]["fault"], "Ghost");
}

#[test]
fn bad_meshes_are_refused_with_the_part_named() {
    let mut network = two_faults();
    network.parts[1].mesh.triangles.push([0, 1, 4]);
    assert_eq!(
        glb(&network),
        Err(GltfError::IndexOutOfRange {
            part: "F2".into(),
            triangle: 2,
            index: 4,
            vertices: 4
        })
    );

    let mut network = two_faults();
    network.parts[1].mesh.normals.pop();
    assert!(matches!(glb(&network), Err(GltfError::NormalCount { .. })));

    let mut network = two_faults();
    network.parts[1].mesh.normals[2] = [0.0; 3];
    let err = glb(&network).unwrap_err();
    assert_eq!(
        err,
        GltfError::ZeroNormal {
            part: "F2".into(),
            vertex: 2
        }
    );
    assert_eq!(err.to_string(), "normal 2 of part `F2` has length zero");

    let mut network = two_faults();
    network.parts[0].mesh.positions[3][1] = f64::NAN;
    assert!(matches!(
        glb(&network),
        Err(GltfError::NonFinite {
            what: "position",
            vertex: 3,
            ..
        })
    ));

    let mut network = two_faults();
    network.parts[0].mesh.positions[3][0] = 1e300;
    assert!(matches!(
        glb(&network),
        Err(GltfError::OutOfRange { vertex: 3, .. })
    ));

    let mut network = two_faults();
    network.parts[0].color = [1.5, 0.0, 0.0];
    assert!(matches!(glb(&network), Err(GltfError::BadColor { .. })));

    assert!(matches!(
        gltf_separate(&two_faults(), ""),
        Err(GltfError::BadBinName(_))
    ));
    assert!(matches!(
        gltf_separate(&two_faults(), "/abs.bin"),
        Err(GltfError::BadBinName(_))
    ));
}

// ---- container and determinism -----------------------------------------------------

#[test]
fn glb_layout_follows_the_spec() {
    let bytes = glb_of(&two_faults());
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(bytes[4..8].try_into().unwrap()), 2);
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
        bytes.len()
    );
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json = &bytes[20..20 + json_len];
    let text = std::str::from_utf8(json).unwrap();
    let trimmed = text.trim_end_matches(' ');
    assert!(json_len - trimmed.len() < 4, "padded with at most 3 spaces");
    serde_json::from_str::<serde_json::Value>(trimmed).expect("JSON, then spaces");
    let bin_at = 20 + json_len;
    let bin_len = u32::from_le_bytes(bytes[bin_at..bin_at + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(bin_at + 8 + bin_len, bytes.len());

    let read = read_glb(&bytes);
    assert_eq!(read.doc.buffers().next().unwrap().length(), bin_len);
    for view in read.doc.views() {
        assert_eq!(view.offset() % 4, 0, "view {} is aligned", view.index());
        assert!(view.target().is_some());
        assert!(view.offset() + view.length() <= bin_len);
    }
}

#[test]
fn same_network_same_bytes() {
    for network in [
        two_faults(),
        utm_box(),
        shared_fault(),
        empty_network(),
        with_empty_part(),
    ] {
        let once = glb_of(&network);
        let twice = glb_of(&network.clone());
        assert_eq!(once, twice);
        assert_eq!(json_chunk(&network).unwrap(), json_chunk(&network).unwrap());
        assert_eq!(
            gltf_separate(&network, "x.bin").unwrap(),
            gltf_separate(&network, "x.bin").unwrap()
        );
    }
}

#[test]
fn json_chunk_is_the_glb_document() {
    let network = two_faults();
    let read = read_glb(&glb_of(&network));
    let pretty: serde_json::Value = serde_json::from_str(&json_chunk(&network).unwrap()).unwrap();
    assert_eq!(pretty, read.json);
}

#[test]
fn gltf_with_separate_bin_parses() {
    let network = shared_fault();
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = gltf_separate(&network, "shared fault.bin").unwrap();
    assert!(json.contains(r#""uri": "shared%20fault.bin""#), "{json}");
    std::fs::write(dir.path().join("shared.gltf"), &json).unwrap();
    std::fs::write(dir.path().join("shared fault.bin"), &bin).unwrap();
    let (doc, buffers, _) = gltf::import(dir.path().join("shared.gltf")).expect(".gltf + .bin");
    assert_eq!(buffers.len(), 1);
    assert_eq!(buffers[0].len(), bin.len());
    let read = Read {
        doc,
        buffers,
        json: serde_json::from_str(&json).unwrap(),
    };
    let from_glb = read_glb(&glb_of(&network));
    assert_eq!(meshes(&read), meshes(&from_glb));
    // Same document but for the buffer's uri.
    let mut with_uri = from_glb.json.clone();
    with_uri["buffers"][0]["uri"] = "shared%20fault.bin".into();
    assert_eq!(read.json, with_uri);
}

// ---- snapshot -------------------------------------------------------------------

#[test]
fn json_chunk_snapshot() {
    let network = typed(Named {
        info: ModelInfo {
            name: Some("snapshot".into()),
            units: "m".into(),
            crs: None,
            origin: [1000.0, 2000.0, -500.0],
            bounds: ([1000.0, 2000.0, -500.0], [1100.0, 2100.0, 0.0]),
            tolerance: 0.001,
        },
        order: vec!["Cut".into(), "Main".into()],
        parts: vec![
            part(
                "Cut",
                "Cut",
                GREY,
                0.0,
                quad_mesh([1000.0, 2000.0], [1100.0, 2100.0], -250.0, 1.0),
            ),
            part(
                "Main.north",
                "Main",
                RED,
                2.0,
                box_mesh([1040.0, 2050.0, -500.0], [1042.0, 2100.0, 0.0]),
            ),
            part("Main.south", "Main", RED, 2.0, TriMesh::default()),
        ],
    });
    let json = json_chunk(&network)
        .unwrap()
        .replace(GENERATOR, "faultline <version>");
    common::snapshots("gltf", || {
        insta::assert_snapshot!("small-network.json", json)
    });
}

// ---- the Khronos validator ----------------------------------------------------------

/// Writes every test network as .glb (and one as .gltf + .bin) and runs
/// scripts/validate-gltf.sh on them: zero errors and zero warnings. Runs only
/// with FAULTLINE_VALIDATE=1 and `node` on the PATH (CI sets the variable).
#[test]
fn khronos_validator_accepts_the_files() {
    if std::env::var("FAULTLINE_VALIDATE").as_deref() != Ok("1") {
        println!("skipped: set FAULTLINE_VALIDATE=1 to run the Khronos glTF-Validator");
        return;
    }
    let has_node = std::process::Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_node {
        println!("skipped: FAULTLINE_VALIDATE=1 but `node` is not on the PATH");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (name, network) in [
        ("two-faults", two_faults()),
        ("utm-box", utm_box()),
        ("shared-fault", shared_fault()),
        ("empty", empty_network()),
        ("with-empty-part", with_empty_part()),
        ("big", big_network()),
    ] {
        let path = dir.path().join(format!("{name}.glb"));
        std::fs::write(&path, glb_of(&network)).unwrap();
        files.push(path);
    }
    let (json, bin) = gltf_separate(&shared_fault(), "shared fault.bin").unwrap();
    std::fs::write(dir.path().join("shared fault.bin"), bin).unwrap();
    let path = dir.path().join("separate.gltf");
    std::fs::write(&path, json).unwrap();
    files.push(path);

    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/validate-gltf.sh");
    let output = std::process::Command::new("bash")
        .arg(script)
        .args(&files)
        .output()
        .expect("runs scripts/validate-gltf.sh");
    let stdout = String::from_utf8_lossy(&output.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&output.stderr));
    assert!(
        output.status.success(),
        "the validator found errors or warnings:\n{stdout}"
    );
    assert_eq!(stdout.matches("\nok ").count(), files.len(), "{stdout}");
}
