//! The exchange formats (TSurf, VTK, OBJ + MTL, DXF): their structure, as a
//! reader of each format relies on it, and `build --format`. The files are
//! read back by independent readers (meshio, trimesh, ezdxf) in
//! `scripts/check-exports.py`, which CI runs.

mod common;
use common::{built, code, faultline, part};

use faultline::construct::named::{ModelInfo, Network};
use faultline::emit::export::view;
use faultline::emit::{dxf, obj, outputs_of, tsurf, vtk, Format, SceneFormat};
use faultline::geometry::mesh::TriMesh;

/// A UTM-sized origin with digits below the millimetre, to see them survive.
const AT: [f64; 3] = [431_250.123_456_789, 2_500_100.987_654_321, -120.5];

/// An axis-aligned box as a body mesh is made: each face its own four
/// vertices (copies at the corners), two outward triangles per face.
fn box_mesh(lo: [f64; 3], hi: [f64; 3]) -> TriMesh {
    let mut mesh = TriMesh::default();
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

/// A body (a box) of fault `Main` and an open surface (a quad) of fault `Seal`.
fn network() -> faultline::construct::network::Network {
    named().typed()
}

/// [`network`], by fault name.
fn named() -> Network {
    let hi = [AT[0] + 10.25, AT[1] + 20.5, AT[2] + 5.0];
    let quad = TriMesh {
        positions: vec![
            [AT[0], AT[1], 0.0],
            [hi[0], AT[1], 0.0],
            [hi[0], hi[1], 0.0],
            [AT[0], hi[1], 0.0],
        ],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    Network {
        info: ModelInfo {
            name: Some("two parts".into()),
            units: "ft".into(),
            crs: None,
            origin: AT,
            bounds: (AT, hi),
            tolerance: 0.001,
        },
        order: vec!["Main".into(), "Seal".into()],
        parts: vec![
            part(
                "Main[Seal:hw]",
                "Main",
                [0.8, 0.2, 0.1],
                2.5,
                box_mesh(AT, hi),
            ),
            part("Seal", "Seal", [0.1, 0.4, 0.9], 0.0, quad),
        ],
    }
}

/// The lines of `text` that start with `word` and a space, split into words.
fn records<'a>(text: &'a str, word: &str) -> Vec<Vec<&'a str>> {
    text.lines()
        .filter(|l| l.split_whitespace().next() == Some(word))
        .map(|l| l.split_whitespace().skip(1).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn tsurf_has_one_object_per_part_with_its_header_and_coordinate_system() {
    let n = network();
    let ts = tsurf::tsurf(&view(&n).unwrap());
    let objects: Vec<&str> = ts.split("GOCAD TSurf 1\n").skip(1).collect();
    assert_eq!(objects.len(), 2);
    for (object, p) in objects.iter().zip(&n.parts) {
        assert!(object.starts_with(&format!("HEADER {{\nname: {}\n*solid*color: ", p.name)));
        assert!(object.contains("AXIS_UNIT \"ft\" \"ft\" \"ft\"\nZPOSITIVE Elevation\n"));
        assert!(object.contains(&format!("GEOLOGICAL_FEATURE {}\n", n.fault_name(p.fault))));
        assert!(object.contains("GEOLOGICAL_TYPE fault\nTFACE\n"));
        assert_eq!(object.matches("TFACE").count(), 1);
        assert!(object.ends_with("END\n"));
        let color = records(object, "*solid*color:");
        let rgba: Vec<f64> = color[0].iter().map(|s| num(s)).collect();
        assert_eq!(rgba, [p.color[0], p.color[1], p.color[2], 1.0]);
    }
}

#[test]
fn tsurf_vertex_ids_are_1_based_ascending_and_the_box_is_welded_and_closed() {
    let n = network();
    let ts = tsurf::tsurf(&view(&n).unwrap());
    let body = ts.split("GOCAD TSurf 1\n").nth(1).unwrap();
    let vrtx = records(body, "VRTX");
    let ids: Vec<u32> = vrtx.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(
        ids,
        (1..=8).collect::<Vec<_>>(),
        "24 corner copies welded to 8"
    );
    let trgl = records(body, "TRGL");
    assert_eq!(trgl.len(), 12);
    let mesh = TriMesh {
        positions: vrtx
            .iter()
            .map(|r| [num(r[1]), num(r[2]), num(r[3])])
            .collect(),
        normals: Vec::new(),
        triangles: trgl
            .iter()
            .map(|r| [0, 1, 2].map(|k| r[k].parse::<u32>().unwrap() - 1))
            .collect(),
    };
    assert!(mesh.topology().is_closed_manifold(), "closed by vertex id");
    assert!(mesh.volume() > 0.0, "triangles wind outward");
    let exact = &n.parts[0].mesh;
    assert!(
        mesh.positions.iter().all(|p| exact.positions.contains(p)),
        "every coordinate reads back to the model's f64"
    );
}

#[test]
fn vtk_cells_carry_fault_part_and_thickness() {
    let n = network();
    let text = vtk::vtk(&view(&n).unwrap());
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    assert_eq!(lines[2..4], ["ASCII", "DATASET UNSTRUCTURED_GRID"]);
    assert!(text.contains("POINTS 12 double\n"), "8 welded + 4");
    assert!(text.contains("CELLS 14 56\n"));
    let cells = records(&text, "3");
    assert_eq!(cells.len(), 14);
    assert!(cells[12..]
        .iter()
        .flatten()
        .all(|v| (8..12).contains(&v.parse::<u32>().unwrap())));
    let after = |header: &str| -> Vec<&str> {
        let start = lines.iter().position(|l| *l == header).unwrap() + 2;
        lines[start..start + 14].to_vec()
    };
    let mut fault = vec!["0"; 12];
    fault.extend(["1"; 2]);
    assert_eq!(after("SCALARS fault int 1"), fault);
    assert_eq!(after("SCALARS part int 1"), fault);
    let mut thickness = vec!["2.5"; 12];
    thickness.extend(["0"; 2]);
    assert_eq!(after("SCALARS thickness double 1"), thickness);
}

#[test]
fn obj_has_an_object_per_part_and_a_material_per_fault() {
    let n = network();
    let model = view(&n).unwrap();
    let text = obj::obj(&model, "m.mtl");
    assert!(text.contains("\nmtllib m.mtl\n"));
    let objects = records(&text, "o");
    assert_eq!(objects, [vec!["Main[Seal:hw]"], vec!["Seal"]]);
    assert_eq!(records(&text, "usemtl"), [vec!["Main"], vec!["Seal"]]);
    assert_eq!(records(&text, "v").len(), 12);
    let faces = records(&text, "f");
    assert_eq!(faces.len(), 14);
    let ids: Vec<usize> = faces.iter().flatten().map(|v| v.parse().unwrap()).collect();
    assert_eq!((ids.iter().min(), ids.iter().max()), (Some(&1), Some(&12)));
    let mtl = obj::mtl(&model);
    assert_eq!(records(&mtl, "newmtl"), [vec!["Main"], vec!["Seal"]]);
    assert_eq!(records(&mtl, "Kd")[1], ["0.1", "0.4", "0.9"]);
}

#[test]
fn dxf_has_a_layer_per_fault_and_a_3dface_per_triangle() {
    let n = network();
    let text = dxf::dxf(&view(&n).unwrap(), &[], &[]);
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    assert_eq!(lines[..6], ["0", "SECTION", "2", "HEADER", "9", "$ACADVER"]);
    assert_eq!(lines[6..8], ["1", "AC1009"]);
    assert_eq!(lines[lines.len() - 2..], ["0", "EOF"]);
    let values_after = |code: &str, word: &str| -> Vec<&str> {
        lines
            .chunks(2)
            .zip(lines.chunks(2).skip(1))
            .filter(|(a, b)| a == &["0", word] && b[0] == code)
            .map(|(_, b)| b[1])
            .collect()
    };
    assert_eq!(values_after("2", "LAYER"), ["Main", "Seal"]);
    let faces = values_after("8", "3DFACE");
    assert_eq!(faces.iter().filter(|l| **l == "Main").count(), 12);
    assert_eq!(faces.iter().filter(|l| **l == "Seal").count(), 2);
    assert!(
        lines.contains(&"431250.123456789"),
        "full f64 coordinates, no origin shift"
    );
}

#[test]
fn every_format_is_the_same_bytes_for_any_thread_count_and_the_manifest_hashes_it() {
    let src = std::fs::read_to_string(common::example("minimal.fault")).unwrap();
    let b = built(&src);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| outputs_of(&b, "m", SceneFormat::Glb, &Format::ALL).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(3));
    let names: Vec<&str> = one.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "m.glb",
            "m.mid.svg",
            "m.ts",
            "m.vtk",
            "m.obj",
            "m.mtl",
            "m.dxf",
            "m.html",
            "m.manifest.ron"
        ]
    );
    let manifest = String::from_utf8(one.last().unwrap().bytes.clone()).unwrap();
    for name in &names[..names.len() - 1] {
        assert!(manifest.contains(&format!("name: \"{name}\"")), "{name}");
    }
    let dxf = String::from_utf8(one[6].bytes.clone()).unwrap();
    assert!(dxf.contains("\nf1-mid\n"), "the profile's outline layer");
    assert!(dxf.contains("\nPOLYLINE\n"));
}

#[test]
fn build_format_writes_the_chosen_outputs_and_check_compares_them() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(common::example("minimal.fault"), dir.path().join("m.fault")).unwrap();
    let listing = |dir: &std::path::Path| {
        let mut names: Vec<String> = std::fs::read_dir(dir.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let o = faultline(&["build", "m.fault", "--format", "ts,obj"], dir.path());
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(listing(dir.path()), ["m.mtl", "m.obj", "m.ts"]);
    let o = faultline(&["build", "m.fault", "--format", "all"], dir.path());
    assert_eq!(code(&o), 0);
    assert_eq!(
        listing(dir.path()).len(),
        9,
        "every format, the viewer page included"
    );
    let o = faultline(
        &["build", "m.fault", "--format", "all", "--check"],
        dir.path(),
    );
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    std::fs::write(dir.path().join("out/m.dxf"), "0\nEOF\n").unwrap();
    let o = faultline(
        &["build", "m.fault", "--format", "dxf", "--check"],
        dir.path(),
    );
    assert_eq!(code(&o), 1);
    assert!(String::from_utf8_lossy(&o.stdout).contains("differs: out/m.dxf"));
    // `view --no-open` writes the page alone, the same bytes as `--format html`.
    let page = std::fs::read(dir.path().join("out/m.html")).unwrap();
    let o = faultline(&["view", "m.fault", "-o", "v", "--no-open"], dir.path());
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let names: Vec<_> = std::fs::read_dir(dir.path().join("v")).unwrap().collect();
    assert_eq!(names.len(), 1);
    assert_eq!(std::fs::read(dir.path().join("v/m.html")).unwrap(), page);
}

#[test]
fn an_unknown_format_is_a_usage_error_that_lists_the_formats() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(common::example("minimal.fault"), dir.path().join("m.fault")).unwrap();
    let o = faultline(&["build", "m.fault", "--format", "glb,stl"], dir.path());
    assert_eq!(code(&o), 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("stl"), "{err}");
    for name in ["glb", "svg", "manifest", "ts", "vtk", "obj", "dxf", "all"] {
        assert!(err.contains(name), "{name} listed: {err}");
    }
    assert!(!dir.path().join("out").exists(), "nothing written");
}

#[test]
fn a_non_finite_position_is_an_error_that_names_the_part() {
    let mut n = network();
    n.parts[1].mesh.positions[2][1] = f64::NAN;
    let err = view(&n).unwrap_err().to_string();
    assert_eq!(err, "position 2 of part `Seal` is not finite");
}

/// Figure 4's large cut: both faults are planes, so where they meet is a
/// straight line known in closed form.
#[test]
fn a_cuts_lines_lie_on_both_faults_and_the_hanging_wall_one_is_moved_by_the_slip() {
    let src = std::fs::read_to_string(common::example("figure4.fault")).unwrap();
    let b = built(&src);
    let n = &b.network;
    let rel = n
        .relations
        .iter()
        .find(|r| n.relation_name(r) == "y_large cuts x_large")
        .unwrap();
    let m = rel.measured().unwrap();
    assert_eq!(rel.lines.len(), 2, "footwall and hanging-wall traces");
    let (fw, hw) = (&rel.lines[0], &rel.lines[1]);
    assert_eq!(fw.wall.map(|s| s.short()), Some("fw"));
    assert_eq!(hw.wall.map(|s| s.short()), Some("hw"));
    // x_large: z = 10.7 + (y + 20) 138.6 / 240; y_large: x = 343.7 - (z + 20) 87.4 / 240.
    let on_x = |p: [f64; 3]| p[2] - (10.7 + (p[1] + 20.0) * 138.6 / 240.0);
    let on_y = |p: [f64; 3]| p[0] - (343.7 - (p[2] + 20.0) * 87.4 / 240.0);
    for p in &fw.points {
        assert!(on_x(*p).abs() < 1e-6 && on_y(*p).abs() < 1e-6, "{p:?}");
    }
    for (a, b) in fw.points.iter().zip(&hw.points) {
        for k in 0..3 {
            assert!((b[k] - a[k] - m.projected_slip[k]).abs() < 1e-9);
        }
    }
    // The line crosses the bounds from y = 0 to y = 200, less a grid cell at
    // either end (the trace keeps segments inside the bounds).
    let full =
        200.0 * (1.0 + (138.6f64 / 240.0).powi(2) * (1.0 + (87.4f64 / 240.0).powi(2))).sqrt();
    assert!(
        fw.length() > 0.95 * full && fw.length() <= full,
        "{}",
        fw.length()
    );
    assert!((fw.length() - m.intersection_length).abs() < 1e-9);
}

const ABUT: &str = r#"
model "abut" { bounds (0, 0, 0) to (100, 100, 100); resolution 20 x 20; }
fault f1 { degree 1 x 1; thickness 2;
  control { (50, -10, -10) (50, 110, -10); (50, -10, 110) (50, 110, 110); } }
fault f2 { degree 1 x 1; thickness 1;
  control { (0, -10, 20) (0, 110, 20); (60, -10, 80) (60, 110, 80); } }
f2 abuts f1;
"#;

#[test]
fn an_abut_has_one_line_where_the_two_faults_meet_in_every_format() {
    // f2 (z = 20 + x) abuts the wall f1 (x = 50): they meet at x = 50, z = 70.
    let b = built(ABUT);
    let rel = &b.network.relations[0];
    assert_eq!(rel.lines.len(), 1);
    let line = &rel.lines[0];
    assert_eq!(line.wall, None);
    for p in &line.points {
        assert!(
            (p[0] - 50.0).abs() < 1e-6 && (p[2] - 70.0).abs() < 1e-6,
            "{p:?}"
        );
    }
    assert!(
        line.length() > 85.0 && line.length() <= 100.0,
        "{}",
        line.length()
    );
    let files = outputs_of(&b, "a", SceneFormat::Glb, &Format::ALL).unwrap();
    let text = |name: &str| {
        let f = files.iter().find(|f| f.name == name).unwrap();
        String::from_utf8_lossy(&f.bytes).into_owned()
    };
    let ts = text("a.ts");
    let pline = ts.split("GOCAD PLine 1\n").nth(1).expect("a PLine");
    assert!(pline.starts_with("HEADER {\nname: f2 abuts f1\n"));
    assert_eq!(records(pline, "VRTX").len(), line.points.len());
    assert_eq!(records(pline, "SEG").len(), line.points.len() - 1);
    let vtk = text("a.vtk");
    let cells = vtk
        .split("CELL_TYPES")
        .next()
        .unwrap()
        .split("\nCELLS ")
        .nth(1)
        .unwrap();
    let segments = records(cells, "2").len();
    assert_eq!(segments, line.points.len() - 1, "a VTK_LINE per segment");
    assert!(vtk.contains("SCALARS line int 1\n"));
    let dxf = text("a.dxf");
    assert!(dxf.contains("\nf2-abuts-f1\n"), "the pair's layer");
    let glb = text("a.glb");
    assert!(glb.contains(r#""name":"f2 abuts f1""#));
    assert!(glb.contains(r#""mode":1"#), "a LINES primitive");
    let manifest = text("a.manifest.ron");
    assert!(manifest.contains(&format!("points: {},", line.points.len())));
}
