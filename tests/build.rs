//! `build`: every fault becomes its surface and its closed body; the result is
//! deterministic and a failed build writes nothing.

mod common;
use common::built;
use common::faultline;

use faultline::construct::{construct, network::Network, Built, ConstructOptions};

use common::generate;

/// The stems of every `.fault` file in `examples/`.
fn example_names() -> Vec<String> {
    common::fault_files("examples")
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect()
}

fn example(name: &str) -> String {
    std::fs::read_to_string(common::example(name)).unwrap()
}

/// Every example built once for all the tests of this file (in parallel,
/// each build deterministic on its own), by stem.
fn built_examples() -> &'static [(String, Built)] {
    static ALL: std::sync::OnceLock<Vec<(String, Built)>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        let names = example_names();
        std::thread::scope(|s| {
            let handles: Vec<_> = names
                .iter()
                .map(|name| s.spawn(move || built(&example(&format!("{name}.fault")))))
                .collect();
            names
                .iter()
                .cloned()
                .zip(handles.into_iter().map(|h| h.join().unwrap()))
                .collect()
        })
    })
}

fn built_example(stem: &str) -> &'static Built {
    &built_examples()
        .iter()
        .find(|(n, _)| n == stem)
        .unwrap_or_else(|| panic!("no example {stem}"))
        .1
}

/// Every body closed and consistently oriented (after welding the rim copies
/// by exact position), outward with positive volume; open surfaces oriented
/// with a rim. Clipping to the bounds may leave genuinely thin triangles where
/// a body only grazes a face of the box, so thin is allowed; a triangle with
/// exactly zero area is not.
fn assert_closed_bodies(net: &Network) {
    for part in &net.parts {
        let topo = part.mesh.topology_welded();
        let m = &part.mesh;
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| m.positions[v as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            // A part that pokes out of a corner of the bounds by less than
            // the clip's snap distance leaves a cap of zero width there: its
            // triangles lie on two faces of the bounds at once (an edge of
            // the box). Anywhere else a zero-area triangle is a bug.
            let on_box_edge = [a, b, c].iter().all(|p| {
                (0..3)
                    .filter(|&k| p[k] == net.info.bounds.0[k] || p[k] == net.info.bounds.1[k])
                    .count()
                    >= 2
            });
            assert!(
                n.iter().any(|&x| x != 0.0) || on_box_edge,
                "{}: a zero-area triangle {t:?}",
                part.name
            );
            // Turned the way its vertices' normals point: the surface does
            // not fold over (a needle, narrower than 1e-6 of its length,
            // faces whichever way rounding says).
            let len = |p: [f64; 3], q: [f64; 3]| {
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            };
            let longest = len(a, b).max(len(b, c)).max(len(c, a));
            let twice_area = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let normals = t.map(|v| m.normals[v as usize]);
            let along: f64 = (0..3)
                .map(|k| n[k] * (normals[0][k] + normals[1][k] + normals[2][k]))
                .sum();
            assert!(
                twice_area <= 1e-6 * longest * longest || along >= 0.0,
                "{}: triangle {t:?} at {a:?} folds over",
                part.name
            );
        }
        let manifold = topo.non_manifold_edges == 0
            && topo.inconsistent_edges == 0
            && topo.pinched_vertices == 0;
        assert!(
            manifold,
            "{} is not an oriented manifold: {topo:?}",
            part.name
        );
        if part.thickness > 0.0 {
            assert_eq!(
                topo.boundary_edges, 0,
                "{} is not closed: {topo:?}",
                part.name
            );
            assert!(
                spheres(&part.mesh),
                "{}: not a sphere per piece: {topo:?}",
                part.name
            );
            let v = part.mesh.volume();
            assert!(v > 0.0, "{} has volume {v}", part.name);
        } else {
            assert!(topo.boundary_edges > 0, "an open surface has a rim");
        }
    }
}

/// Each connected piece of a closed mesh (welded by exact position) is a
/// sphere: Euler characteristic 2 per piece. A fault's slab, clipped and
/// cut, stays a ball; a handle (a torus has 0) or a hole is a defect. An even
/// characteristic alone, the old check, lets a torus through.
fn spheres(m: &faultline::geometry::mesh::TriMesh) -> bool {
    let pieces = common::measure::pieces(&m.positions, &m.triangles);
    m.topology_welded().euler_characteristic() == 2 * pieces as i64
}

#[test]
fn the_sphere_check_rejects_a_torus_that_an_even_euler_check_passes() {
    let torus = common::measure::torus(12, 8, 10.0, 3.0);
    let topo = torus.topology_welded();
    assert_eq!(topo.boundary_edges, 0, "closed");
    assert!(topo.is_oriented_manifold());
    assert_eq!(
        topo.euler_characteristic() % 2,
        0,
        "the old check passes it"
    );
    assert!(!spheres(&torus), "a torus is not a fault body");
}

/// Every vertex of every part inside the model's bounds.
fn assert_inside_bounds(net: &Network) {
    let (lo, hi) = net.info.bounds;
    for part in &net.parts {
        for p in &part.mesh.positions {
            for k in 0..3 {
                assert!(
                    lo[k] <= p[k] && p[k] <= hi[k],
                    "{} has {p:?} outside the bounds",
                    part.name
                );
            }
        }
    }
}

#[test]
fn paper_network_builds_closed_parts_in_order() {
    let b = built_example("paper-network");
    let n = &b.network;
    assert_eq!(
        n.order_names(),
        ["f304", "f45", "f48", "f31", "f49", "f33", "f47"]
    );
    // Parts in construction order of their faults, every fault with one at
    // least, each named after its fault and the sides of its cuts.
    let mut faults: Vec<_> = n.parts.iter().map(|p| p.fault).collect();
    faults.dedup();
    assert_eq!(faults, n.order);
    for p in &n.parts {
        let fault = n.fault_name(p.fault);
        let expected = if p.sides.is_empty() {
            fault.to_string()
        } else {
            let sides: Vec<String> = p
                .sides
                .iter()
                .map(|&(y, side)| format!("{}:{}", n.fault_name(y), side.short()))
                .collect();
            format!("{fault}[{}]", sides.join(","))
        };
        assert_eq!(p.name, expected);
    }
    let f304: Vec<&str> = b
        .network
        .parts
        .iter()
        .filter(|p| n.fault_name(p.fault) == "f304")
        .map(|p| p.name.as_str())
        .collect();
    assert!(f304.len() >= 2, "f304 is cut into parts: {f304:?}");
    assert_closed_bodies(&b.network);
    assert_inside_bounds(&b.network);
    for w in &b.warnings {
        assert_ne!(w.code, "W0601", "the paper network should not fold: {w:?}");
    }
}

#[test]
fn every_example_builds_closed_parts_inside_the_bounds() {
    for (_, b) in built_examples() {
        assert_closed_bodies(&b.network);
        assert_inside_bounds(&b.network);
    }
}

#[test]
fn clipped_body_volume_matches_the_closed_form() {
    // minimal.fault: a plane through (30,0,100)-(70,100,0), thickness 2, in a
    // 100 m cube. The zone's ends are square to the fault, so clipping at
    // z = 0 and z = 100 cuts off one wedge at each end: legs t/2 along the
    // normal and (t/2) |n_z / d_z| down the dip.
    let b = built_example("minimal");
    let part = &b.network.parts[0];
    let (run, drop, t, width) = (40.0f64, 100.0f64, 2.0, 100.0);
    let along_dip = (run * run + drop * drop).sqrt();
    let slab = along_dip * width * t;
    let wedge = 0.5 * (t / 2.0) * (t / 2.0) * (run / drop);
    let expected = slab - 2.0 * wedge * width;
    let v = part.mesh.volume();
    assert!(
        (v - expected).abs() < 1e-9 * v,
        "volume {v}, expected {expected}"
    );
}

#[test]
fn generated_networks_give_closed_bodies() {
    for seed in 1..4 {
        let src = generate::network(&generate::NetworkSpec {
            faults: 40,
            resolution: (20, 12),
            seed,
            relations: true,
        });
        let b = built(&src);
        let mut faults: Vec<_> = b.network.parts.iter().map(|p| p.fault).collect();
        faults.dedup();
        assert_eq!(faults, b.network.order, "every fault has parts, in order");
        assert_closed_bodies(&b.network);
        assert_inside_bounds(&b.network);
    }
}

fn glb(src: &str) -> Vec<u8> {
    faultline::emit::gltf::glb(&built(src).network).unwrap()
}

// Same bytes for any thread count and declaration order, for every output
// of every example and of a generated network: tests/measure.rs.

#[test]
fn world_coordinates_keep_millimetres() {
    // The minimal model moved to UTM-like coordinates: the glb's positions,
    // relative to the origin, must be those of the local model to 1 mm.
    // Bounds wide enough that nothing is clipped, so both builds have the
    // same triangles in the same order.
    let local = example("minimal.fault").replace(
        "(0, 0, 0) to (100, 100, 100)",
        "(-10, -10, -10) to (110, 110, 110)",
    );
    let shift = |s: &str| {
        s.replace(
            "(-10, -10, -10) to (110, 110, 110)",
            "(399990, 2499990, -10) to (400110, 2500110, 110)",
        )
        .replace(
            "(30, 0, 100) (30, 100, 100)",
            "(400030, 2500000, 100) (400030, 2500100, 100)",
        )
        .replace(
            "(70, 0, 0) (70, 100, 0)",
            "(400070, 2500000, 0) (400070, 2500100, 0)",
        )
    };
    let world = shift(&local);
    assert_ne!(world, local);
    let read = |bytes: Vec<u8>| -> Vec<[f32; 3]> {
        common::measure::read_glb(&bytes).parts[0].local.clone()
    };
    let a = read(glb(&local));
    let b = read(glb(&world));
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(&b) {
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() < 1e-3, "{p:?} vs {q:?}");
        }
    }
}

#[test]
fn build_writes_a_glb_and_check_compares_it() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.fault");
    std::fs::copy(common::example("minimal.fault"), &model).unwrap();
    let o = faultline(&["build", "m.fault"], dir.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let glb_path = dir.path().join("out/m.glb");
    let bytes = std::fs::read(&glb_path).unwrap();
    gltf::Gltf::from_slice(&bytes).expect("a valid glb");

    let o = faultline(&["build", "m.fault", "--check"], dir.path());
    assert_eq!(o.status.code(), Some(0), "fresh outputs pass --check");

    let edited = std::fs::read_to_string(&model)
        .unwrap()
        .replace("thickness 2;", "thickness 3;");
    std::fs::write(&model, edited).unwrap();
    let o = faultline(&["build", "m.fault", "--check"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("differs: out/m.glb"));
    assert_eq!(
        std::fs::read(&glb_path).unwrap(),
        bytes,
        "--check writes nothing"
    );

    std::fs::remove_file(&glb_path).unwrap();
    let o = faultline(&["build", "m.fault", "--check"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("missing: out/m.glb"));
    assert!(!glb_path.exists());
}

#[test]
fn a_failed_build_writes_nothing_and_keeps_old_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.fault");
    std::fs::copy(common::example("minimal.fault"), &model).unwrap();
    assert_eq!(
        faultline(&["build", "m.fault"], dir.path()).status.code(),
        Some(0)
    );
    let glb_path = dir.path().join("out/m.glb");
    let before = std::fs::read(&glb_path).unwrap();

    let broken = std::fs::read_to_string(&model)
        .unwrap()
        .replace("thickness 2;", "thickness -2;");
    std::fs::write(&model, broken).unwrap();
    assert_eq!(
        faultline(&["build", "m.fault"], dir.path()).status.code(),
        Some(1)
    );
    assert_eq!(std::fs::read(&glb_path).unwrap(), before);
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names.iter().any(|n| n.starts_with('.')),
        "temporary files left behind: {names:?}"
    );
    assert_eq!(
        names.len(),
        3,
        "the glb, the profile and the manifest: {names:?}"
    );

    let fresh = tempfile::tempdir().unwrap();
    std::fs::copy(&model, fresh.path().join("m.fault")).unwrap();
    assert_eq!(
        faultline(&["build", "m.fault"], fresh.path()).status.code(),
        Some(1)
    );
    assert!(
        !fresh.path().join("out").exists(),
        "a failed build creates nothing"
    );
}

#[test]
fn gltf_flag_writes_json_and_bin() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(common::example("minimal.fault"), dir.path().join("m.fault")).unwrap();
    let o = faultline(&["build", "m.fault", "--gltf", "-o", "models"], dir.path());
    assert_eq!(o.status.code(), Some(0));
    let json = std::fs::read(dir.path().join("models/m.gltf")).unwrap();
    let doc = gltf::Gltf::from_slice(&json).expect("the .gltf parses");
    // The part's mesh, and the two fault blocks' (its second scene).
    assert_eq!(doc.meshes().count(), 3);
    assert_eq!(doc.scenes().count(), 2);
    let value: serde_json::Value = serde_json::from_slice(&json).unwrap();
    let bin = std::fs::read(dir.path().join("models/m.bin")).expect("the .bin beside it");
    assert_eq!(value["buffers"][0]["uri"], "m.bin");
    let scene = common::measure::scene_of(&value, &bin);
    assert_eq!(scene.parts.len(), 1);
    assert!(!scene.parts[0].triangles.is_empty());
}

#[test]
fn gltf_json_of_every_example_is_reviewed() {
    for (name, b) in built_examples() {
        let name = name.as_str();
        let json = faultline::emit::gltf::json_chunk(&b.network).unwrap();
        let json = json.replace(faultline::emit::gltf::GENERATOR, "faultline <version>");
        common::snapshots("gltf", || {
            insta::assert_snapshot!(format!("{name}.json"), json)
        });
    }
}

/// Build-stage diagnostics: each input in `tests/inputs/build/` reports the
/// code it is named after, and its rendering is a snapshot.
#[test]
fn build_diagnostics_render_as_snapshots() {
    let paths = common::fault_files("tests/inputs/build");
    assert!(paths.len() >= 3);
    for path in paths {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let code = name.split('-').next().unwrap().to_owned();
        let src = std::fs::read_to_string(&path).unwrap();
        let (checked, front) = faultline::check(&src);
        assert!(checked.is_some(), "{name}: front end failed: {front:?}");
        let diags = match construct(&checked.unwrap(), &ConstructOptions::default()) {
            Ok(b) => b.warnings,
            Err(errors) => errors,
        };
        assert!(
            diags.iter().any(|d| d.code == code),
            "{name}: expected {code}, got {:?}",
            diags.iter().map(|d| d.code).collect::<Vec<_>>()
        );
        let file = format!("{name}.fault");
        let human = faultline::diag::render_human(&diags, &file, &src, false);
        common::snapshots("diagnostics", || {
            insta::assert_snapshot!(format!("{name}.human"), human)
        });
    }
}

#[test]
fn profile_svgs_of_every_example_are_reviewed() {
    for (name, b) in built_examples() {
        let name = name.as_str();
        assert!(!b.profiles.is_empty());
        for p in &b.profiles {
            let svg = faultline::emit::svg::profile_svg(&b.network, p, &Default::default());
            assert!(
                svg.starts_with("<?xml") || svg.starts_with("<svg"),
                "{svg:.80}"
            );
            common::snapshots("svg", || {
                insta::assert_snapshot!(format!("{name}.{}.svg", p.name), svg)
            });
        }
    }
}

#[test]
fn manifests_of_every_example_are_reviewed() {
    for (name, b) in built_examples() {
        let name = name.as_str();
        let files = faultline::emit::outputs(b, name, faultline::emit::SceneFormat::Glb).unwrap();
        let manifest = files.last().unwrap();
        assert_eq!(manifest.name, format!("{name}.manifest.ron"));
        let text = String::from_utf8(manifest.bytes.clone()).unwrap();
        // Every other output is listed with its hash (tests/measure.rs
        // reads the manifest generically and checks the same).
        for f in &files[..files.len() - 1] {
            let entry = format!(
                "name: \"{}\",\n            sha256: \"{}\",",
                f.name,
                common::measure::sha256(&f.bytes)
            );
            assert!(
                text.contains(&entry),
                "{} not in the manifest with its hash",
                f.name
            );
        }
        let text = text.replace(faultline::emit::gltf::GENERATOR, "faultline <version>");
        common::snapshots("manifest", || {
            insta::assert_snapshot!(format!("{name}.manifest"), text)
        });
    }
}

/// Every example's relations fit its geometry: building it gives no
/// consistency (W07xx) warning but those listed, exactly and in order, in
/// tests/data/examples-open/NAME.txt (one `CODE: message` a line; no file,
/// none), so that any new one fails. What is listed is what the relations
/// cannot seal (issue 12): a junction opened or an overlap left by a fault
/// whose block reaches past its own tip, where every relation the help
/// names is between faults that do not meet (W0702).
#[test]
fn examples_are_consistent() {
    let names = example_names();
    let dir = format!("{}/tests/data/examples-open", env!("CARGO_MANIFEST_DIR"));
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(names.contains(&stem), "{} names no example", path.display());
    }
    assert!(!built_examples().is_empty());
    for (name, b) in built_examples() {
        let w07: Vec<String> = b
            .warnings
            .iter()
            .filter(|w| w.code.starts_with("W07"))
            .map(|w| format!("{}: {}", w.code, w.message))
            .collect();
        let expected: Vec<String> = std::fs::read_to_string(format!("{dir}/{name}.txt"))
            .map(|t| t.lines().map(str::to_string).collect())
            .unwrap_or_default();
        assert_eq!(w07, expected, "{name}");
    }
}

#[test]
fn every_build_code_has_an_input() {
    let named: Vec<String> = common::fault_files("tests/inputs/build")
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    // E0711 (a cut cannot be capped) needs a part that is not a closed
    // surface where a zone crosses it. tests/inputs/interact/abut-near-edge
    // once produced it and no longer does; no model input is known to now,
    // so tests/cut.rs makes the cut error on a mesh with a hole and renders
    // the diagnostic (a_cut_that_cannot_be_capped_reports_e0711_at_the_relation).
    for (code, _) in faultline::diag::codes::ALL {
        if *code == faultline::diag::codes::CUT_FAILED {
            continue;
        }
        // W0630 guards the geometry core like E0711 (no model is known to
        // make a block cut fail); W0631 needs 4,096 blocks, so tests/blocks.rs
        // lowers the cap through ConstructOptions instead.
        if [
            faultline::diag::codes::BLOCK_CUT_FAILED,
            faultline::diag::codes::BLOCKS_CAPPED,
        ]
        .contains(code)
        {
            continue;
        }
        if code[1..].starts_with("06") || code[1..].starts_with("07") {
            assert!(
                named.iter().any(|n| n.starts_with(&format!("{code}-"))),
                "no input in tests/inputs/build for {code}"
            );
        }
    }
}

/// The consistency warnings of a random network (which has some) are the
/// same, in the same order, on one thread and on three.
#[test]
fn consistency_warnings_are_the_same_for_any_thread_count() {
    let src = generate::network(&generate::NetworkSpec {
        faults: 60,
        resolution: (16, 10),
        seed: 7,
        relations: true,
    });
    let warnings = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| built(&src).warnings)
    };
    let one = warnings(1);
    assert!(
        one.iter().any(|w| w.code.starts_with("W07")),
        "the generated network should raise consistency warnings"
    );
    assert_eq!(one, warnings(3));
}

/// The JSON chunk of a glb.
fn glb_json(glb: &[u8]) -> serde_json::Value {
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + len]).expect("the JSON chunk parses")
}

#[test]
fn a_faults_label_is_in_the_legend_the_glb_extras_and_the_manifest() {
    let src = "model { bounds (0, 0, 0) to (10, 10, 10); resolution 8 x 8; }\n\
               fault a { label \"F1 <main> & co\"; degree 1 x 1; thickness 1;\n\
                 control { (2, 0, 10) (2, 10, 10); (8, 0, 0) (8, 10, 0); } }\n\
               fault b { degree 1 x 1; control { (0, 5, 0) (0, 5, 10); (10, 5, 0) (10, 5, 10); } }\n\
               profile mid { elevation 5; }\n";
    let b = built(src);
    let files = faultline::emit::outputs(&b, "m", faultline::emit::SceneFormat::Glb).unwrap();
    let file = |name: &str| {
        &files
            .iter()
            .find(|f| f.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .bytes
    };

    let doc = glb_json(file("m.glb"));
    let nodes = doc["nodes"].as_array().unwrap();
    let of = |fault: &str| -> Vec<&serde_json::Value> {
        nodes
            .iter()
            .filter(|n| n["extras"]["fault"] == fault)
            .map(|n| &n["extras"])
            .collect()
    };
    assert!(!of("a").is_empty() && !of("b").is_empty());
    assert!(of("a").iter().all(|e| e["label"] == "F1 <main> & co"));
    assert!(of("b").iter().all(|e| e.get("label").is_none()));

    let svg = String::from_utf8(file("m.mid.svg").clone()).unwrap();
    let legend = &svg[svg.find(r#"<g class="legend""#).expect("a legend")..];
    assert!(
        legend
            .contains("a<tspan fill=\"#555555\"> \u{2013} F1 &lt;main&gt; &amp; co</tspan></text>"),
        "{legend}"
    );
    assert!(legend.contains(">b</text>"), "{legend}");

    let manifest = String::from_utf8(file("m.manifest.ron").clone()).unwrap();
    let parts = &manifest[manifest.find("parts: [").unwrap()..manifest.find("relations:").unwrap()];
    let labels = parts.matches("label: Some(\"F1 <main> & co\")").count();
    let a_parts = parts.matches("fault: \"a\"").count();
    assert!(a_parts > 0 && labels == a_parts, "{manifest}");
    assert_eq!(manifest.matches("label:").count(), labels, "b has none");
}

/// A plan at z = 50 through `y`, a fault zone whose top (z = 100) is at
/// x = `top` and bottom (z = 0) at x = `bottom`, cutting `x`, a vertical
/// surface along y = 50: the hanging-wall tick on `y`'s trace, as drawn.
fn hanging_wall_tick(top: f64, bottom: f64) -> ([f64; 2], [f64; 2]) {
    let src = format!(
        "model {{ bounds (0, 0, 0) to (100, 100, 100); resolution 8 x 8; }}\n\
         fault x {{ degree 1 x 1; control {{ (0, 50, 0) (0, 50, 100); (100, 50, 0) (100, 50, 100); }} }}\n\
         fault y {{ degree 1 x 1; thickness 2;\n\
           control {{ ({top}, 0, 100) ({top}, 100, 100); ({bottom}, 0, 0) ({bottom}, 100, 0); }} }}\n\
         y cuts x slip (0, 0, -3);\n\
         profile mid {{ elevation 50; }}\n"
    );
    let b = built(&src);
    let files = faultline::emit::outputs(&b, "m", faultline::emit::SceneFormat::Glb).unwrap();
    let svg = String::from_utf8(files[1].bytes.clone()).unwrap();
    let group = svg
        .split(r#"<g class="hanging-wall""#)
        .nth(1)
        .unwrap_or_else(|| panic!("no ticks: {svg}"));
    let group = &group[..group.find("</g>").unwrap()];
    let ticks: Vec<&str> = group
        .lines()
        .filter(|l| l.contains("data-cuts=\"x\""))
        .collect();
    assert_eq!(ticks.len(), 1, "{group}");
    assert!(ticks[0].contains(r#"data-fault="y""#), "{}", ticks[0]);
    let d = ticks[0].split(" d=\"M").nth(1).unwrap();
    let d = &d[..d.find('"').unwrap()];
    let n: Vec<f64> = d.split(['L', ' ']).map(|s| s.parse().unwrap()).collect();
    ([n[0], n[1]], [n[2], n[3]])
}

#[test]
fn a_cut_trace_has_a_tick_on_the_hanging_wall_side() {
    // Dipping east: at z = 50 the hanging wall (the block above) is east,
    // to the right on the plan.
    let (from, to) = hanging_wall_tick(30.0, 70.0);
    assert!(to[0] > from[0] + 1.0, "{from:?} -> {to:?}");
    assert!((to[1] - from[1]).abs() < 0.5, "across a N-S trace");
    // Dipping west: the hanging wall is west.
    let (from, to) = hanging_wall_tick(70.0, 30.0);
    assert!(to[0] < from[0] - 1.0, "{from:?} -> {to:?}");
}
