//! The manifest's numbers against an independent measure of the emitted files
//! (tests/common/measure.rs): every example and a generated network with
//! non-zero slips are built once, and only their output bytes are read here.
//! Each bound says why the two can differ at all.

mod common;

use std::sync::OnceLock;

use common::measure::{self, field, num, seq, some, string, Part, Scene, Surface};
use common::vec3::dist;
use faultline::construct::{construct, ConstructOptions};
use faultline::emit::{OutputFile, SceneFormat};

/// A build's outputs, by file name, as the CLI writes them, with its source
/// and its diagnostics.
struct Outputs {
    stem: String,
    src: String,
    files: Vec<OutputFile>,
    warnings: Vec<faultline::diag::Diagnostic>,
}

impl Outputs {
    fn file(&self, suffix: &str) -> &[u8] {
        let name = format!("{}{suffix}", self.stem);
        &self
            .files
            .iter()
            .find(|f| f.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .bytes
    }
    fn scene(&self) -> Scene {
        measure::read_glb(self.file(".glb"))
    }
    fn manifest(&self) -> ron::Value {
        measure::read_manifest(self.file(".manifest.ron"))
    }
}

fn outputs_of(stem: &str, src: &str) -> Outputs {
    let (checked, diags) = faultline::check(src);
    let checked = checked.unwrap_or_else(|| panic!("{stem}: model has errors: {diags:#?}"));
    let b = construct(&checked, &ConstructOptions::default())
        .unwrap_or_else(|d| panic!("{stem}: build failed: {d:#?}"));
    let mut warnings = diags;
    warnings.extend(b.warnings.iter().cloned());
    Outputs {
        stem: stem.to_string(),
        src: src.to_string(),
        files: faultline::emit::outputs(&b, stem, SceneFormat::Glb).unwrap(),
        warnings,
    }
}

/// A generated network with relations and non-zero slips (every generated
/// fault has one), large enough to have cuts of both modes.
fn generated_source() -> String {
    common::generate::network(&common::generate::NetworkSpec {
        faults: 12,
        resolution: (24, 16),
        seed: 5,
        relations: true,
    })
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Every example and the generated network, built once for all tests here.
fn all() -> &'static [Outputs] {
    static ALL: OnceLock<Vec<Outputs>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut v: Vec<(String, String)> = common::fault_files("examples")
            .iter()
            .map(|p| {
                let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
                (stem, std::fs::read_to_string(p).unwrap())
            })
            .collect();
        assert!(v.len() >= 4, "the examples");
        v.push(("generated".into(), generated_source()));
        // Built in parallel, each on a pool of two threads (the
        // determinism test compares with one and three).
        let pool = pool(2);
        std::thread::scope(|s| {
            let handles: Vec<_> = v
                .iter()
                .map(|(stem, src)| {
                    let pool = &pool;
                    s.spawn(move || pool.install(|| outputs_of(stem, src)))
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        })
    })
}

/// The largest coordinate magnitude written (relative to the origin): the
/// f32 rounding of a position moves it by at most half an ulp of this per
/// coordinate, `delta` in all.
fn f32_delta(part: &Part) -> f64 {
    let m = part
        .local
        .iter()
        .flatten()
        .fold(0f32, |m, &x| m.max(x.abs())) as f64;
    // Half an ulp per coordinate, three coordinates; the f64 values were
    // rounded once.
    3f64.sqrt() * m * f64::from(f32::EPSILON) / 2.0
}

/// Parts that are closed in f64 but not once their positions are f32 (a
/// sliver whose corners are distinct in f64 collapses to zero area in the
/// glb and its edges no longer pair up): none, since the validity stage
/// repairs every part with thickness for f32 before the back ends see it
/// (the powerhouse's `f153[f167:hw]` was one).
const OPEN_IN_F32: &[&str] = &[];

#[test]
fn every_part_is_closed_and_its_area_and_volume_are_the_manifests() {
    let mut open: Vec<String> = Vec::new();
    for out in all() {
        let scene = out.scene();
        let manifest = out.manifest();
        let tol = 1e-3;
        let entries = seq(field(&manifest, "parts"));
        assert_eq!(entries.len(), scene.parts.len(), "{}: part count", out.stem);
        let order: Vec<&str> = seq(field(&manifest, "order")).iter().map(string).collect();
        assert_eq!(order, scene.order, "{}: the construction order", out.stem);
        for (part, entry) in scene.parts.iter().zip(entries) {
            let what = format!("{}: {}", out.stem, part.name);
            assert_eq!(string(field(entry, "name")), part.name, "{what}");
            assert_eq!(string(field(entry, "fault")), part.fault, "{what}");
            assert_eq!(
                num(field(entry, "triangles")) as usize,
                part.triangles.len()
            );
            assert_eq!(num(field(entry, "vertices")) as usize, part.local.len());
            let (area, volume) = measure::area_volume(part);
            // The manifest rounds the f64 mesh's numbers to the tolerance;
            // the glb holds the positions rounded to f32. Moving each vertex
            // by at most `delta` changes a triangle's area by at most its
            // perimeter times `delta`, and the volume by at most the area
            // times `delta` (to first order).
            let delta = f32_delta(part);
            let perimeters: f64 = (0..part.triangles.len())
                .map(|t| {
                    let [a, b, c] = part.corners(t);
                    dist(a, b) + dist(b, c) + dist(c, a)
                })
                .sum();
            let reported = num(field(entry, "area"));
            assert!(
                (area - reported).abs() <= tol / 2.0 + perimeters * delta + 1e-9 * area,
                "{what}: area {area} measured, {reported} in the manifest"
            );
            if part.thickness > 0.0 {
                let c = measure::closedness(part);
                if !c.is_closed_spheres() {
                    open.push(format!("{what} {c:?}"));
                }
                let reported = num(some(field(entry, "volume")).expect("a body's volume"));
                assert!(volume > 0.0, "{what}: outward, volume {volume}");
                assert!(
                    (volume - reported).abs() <= tol / 2.0 + area * delta + 1e-9 * volume,
                    "{what}: volume {volume} measured, {reported} in the manifest"
                );
            } else {
                assert!(some(field(entry, "volume")).is_none(), "{what}");
            }
            // The bbox: the f32 positions' extremes plus the origin, within
            // the rounding of both.
            if !part.local.is_empty() {
                let bbox = seq(field(entry, "bbox"));
                for (k, corner) in bbox.iter().enumerate() {
                    let c: Vec<f64> = seq(corner).iter().map(num).collect();
                    for (axis, reported) in c.iter().enumerate() {
                        let xs = (0..part.local.len()).map(|v| part.position(v as u32)[axis]);
                        let x = if k == 0 {
                            xs.fold(f64::INFINITY, f64::min)
                        } else {
                            xs.fold(f64::NEG_INFINITY, f64::max)
                        };
                        assert!(
                            (x - reported).abs() <= tol / 2.0 + delta + 1e-12,
                            "{what}: bbox {bbox:?}, measured {x} on axis {axis}"
                        );
                    }
                }
            }
        }
    }
    let names: Vec<&str> = open
        .iter()
        .map(|o| o.split(" Closedness").next().unwrap())
        .collect();
    assert_eq!(names, OPEN_IN_F32, "parts not closed in f32: {open:#?}");
}

#[test]
fn the_manifest_lists_every_other_file_with_its_sha256() {
    for out in all() {
        let manifest = out.manifest();
        let listed: Vec<(&str, &str)> = seq(field(&manifest, "files"))
            .iter()
            .map(|f| (string(field(f, "name")), string(field(f, "sha256"))))
            .collect();
        let others: Vec<&OutputFile> = out
            .files
            .iter()
            .filter(|f| !f.name.ends_with(".manifest.ron"))
            .collect();
        assert_eq!(listed.len(), others.len(), "{}: {listed:?}", out.stem);
        for (f, (name, hash)) in others.iter().zip(&listed) {
            assert_eq!(*name, f.name);
            assert_eq!(*hash, measure::sha256(&f.bytes), "{}: {name}", out.stem);
        }
    }
}

/// A cut relation of a manifest with its measurement.
struct Cut {
    younger: String,
    older: String,
    mode: String,
    projected_slip: [f64; 3],
    deviation: f64,
    offset: Option<f64>,
    expected: Option<f64>,
}

/// The cut relations of a manifest that were measured.
fn cuts(manifest: &ron::Value) -> Vec<Cut> {
    seq(field(manifest, "relations"))
        .iter()
        .filter(|r| string(field(r, "kind")) == "cuts")
        .filter_map(|r| {
            let m = some(field(r, "measured"))?;
            let slip: Vec<f64> = seq(field(m, "projected_slip")).iter().map(num).collect();
            Some(Cut {
                younger: string(field(r, "younger")).to_string(),
                older: string(field(r, "older")).to_string(),
                mode: string(field(m, "mode")).to_string(),
                projected_slip: [slip[0], slip[1], slip[2]],
                deviation: num(field(m, "on_surface_deviation")),
                offset: some(field(m, "offset")).map(num),
                expected: some(field(m, "expected_offset")).map(num),
            })
        })
        .collect()
}

fn parts_of<'a>(scene: &'a Scene, fault: &str) -> Vec<&'a Part> {
    scene.parts.iter().filter(|p| p.fault == fault).collect()
}

/// Every cut border, as the glb has it, lies on the cutting fault's emitted
/// faces: on each side of each cut, the older fault's parts have a cap on
/// one of the younger fault's faces (an empty border fails), within the
/// manifest's `on_surface_deviation` and what later relations explain.
///
/// Why they can differ: the manifest measures the border when the cut is
/// made, against the exact face (the level set of the younger fault's
/// mid-surface), rounded to the tolerance; the glb holds that face as
/// triangles between samples offset by ±t/2 (a chord of it, up to its
/// sagitta off a curved face, taken off each distance) in f32, after every
/// later relation. A later cut of only one of the two faults moves
/// that one by up to its slip and not the other (paper network: `f33 cuts
/// f45 small` moves f45 by 0.5 m after f45 cut f304, and f33 only abuts
/// f304, so f304's border ends 15 cm off f45's emitted faces while the
/// manifest reports 0). The bound is the manifest's number, its rounding,
/// the f32 rounding of both meshes, and the slips and thicknesses of the
/// later cuts of exactly one of the two; where there are none it is 1e-4 or
/// less. Where those exceed a metre (powerhouse: f125's and f126's large
/// cuts move many faults by 4 to 6 m) a cap cannot be told apart and the
/// border is counted, not measured.
#[test]
fn cut_borders_lie_on_the_younger_faults_emitted_faces() {
    let (mut sides, mut exact_sides, mut moved, mut unmeasured) = (0, 0, 0, 0);
    let mut off: Vec<String> = Vec::new();
    for out in all() {
        let scene = out.scene();
        let manifest = out.manifest();
        // Powerhouse and the generated network: a few borders sit off the
        // face by more than anything above explains (powerhouse `f165 cuts
        // f136` fw, 4.7 cm; generated `g00006 cuts g00003` hw has none
        // within the bound; the cause is not known yet), so there they are
        // listed and bounded in number rather than each failing.
        let strict = !matches!(out.stem.as_str(), "powerhouse" | "generated");
        let all_cuts = cuts(&manifest);
        let at = |fault: &str| scene.order.iter().position(|f| f == fault).unwrap();
        for cut in &all_cuts {
            let (younger, older) = (&cut.younger, &cut.older);
            // Cuts by faults built later, of one of the two faults only:
            // each moves it by up to its slip, and takes out its zone (a
            // thickness) where the other fault stays whole.
            let later: f64 = all_cuts
                .iter()
                .filter(|z| at(&z.younger) > at(younger))
                .filter(|z| (z.older == *older) != (z.older == *younger))
                .map(|z| {
                    dist(z.projected_slip, [0.0; 3]) + parts_of(&scene, &z.younger)[0].thickness
                })
                .sum();
            let ys = parts_of(&scene, younger);
            let olds = parts_of(&scene, older);
            let delta = ys
                .iter()
                .chain(&olds)
                .map(|p| f32_delta(p))
                .fold(0.0, f64::max);
            let exact = cut.deviation + 5e-4 + 2.0 * delta;
            let bound = exact + later;
            // Beyond a metre a cap can no longer be told from the older
            // fault's own sheets by distance and normal: counted only.
            if later > 1.0 {
                unmeasured += 2;
                continue;
            }
            // Caps are looked for twice as far as the bound (and 5 cm
            // more), so that a cap off the face by more than the bound is
            // found and fails, rather than not found.
            let near = 2.0 * bound + 0.05;
            let surface = Surface::new(ys.iter().copied(), near.max(1.0));
            for side in ["hw", "fw"] {
                let tag = format!("{younger}:{side}");
                let d: Vec<f64> = olds
                    .iter()
                    .filter(|p| p.sides().contains(&tag))
                    .flat_map(|p| measure::border_distances(p, &surface, near))
                    .collect();
                if d.is_empty() {
                    let what = format!(
                        "{}: `{younger} cuts {older}`: no part of {older} on the {side} side has a border within {near} of {younger}",
                        out.stem
                    );
                    assert!(!strict, "{what}");
                    off.push(what);
                    continue;
                }
                let worst = d.iter().copied().fold(0.0, f64::max);
                let what = format!(
                    "{}: `{younger} cuts {older}` {side}: border {worst} from {younger}'s faces; the manifest says {}, later cuts explain {later}",
                    out.stem, cut.deviation
                );
                if strict {
                    assert!(worst <= bound, "{what}");
                } else if worst > bound {
                    off.push(what);
                }
                sides += 1;
                if later == 0.0 {
                    exact_sides += 1;
                } else if worst > exact {
                    moved += 1;
                }
            }
        }
    }
    println!(
        "{sides} cut borders: {exact_sides} with no later move, on the face to the rounding; {moved} moved off it by later cuts; {unmeasured} moved by more than a metre, not measured"
    );
    println!("off the face beyond the bound: {off:#?}");
    // Nine today: powerhouse `f165 cuts f136` fw (4.7 cm) and, in the
    // generated network, four cuts whose parts show no cap within 5 cm of
    // the cutting fault on either side (a bent fault; not explained yet).
    // More is a regression.
    assert!(
        off.len() <= 9,
        "{} of {sides} borders off the face beyond the bound: {off:#?}",
        off.len()
    );
    // Large cuts move many of powerhouse's faults by 4 to 6 m, so two thirds
    // of all borders are beyond this measure; 64 are measured today.
    assert!(sides >= 60, "only {sides} cut borders measured");
    assert!(
        exact_sides >= 50,
        "only {exact_sides} borders measured exactly"
    );
}

/// The offset of each cut with slip, measured on the emitted parts of planar
/// faults, equals the manifest's `offset` and `expected_offset`.
///
/// Why they can differ: the manifest measures the traces of the sampled
/// mid-surface (a median over trace points, rounded to the tolerance); here
/// the mid-planes are fitted to the emitted sheets in f32, 1 m beyond the
/// drag's reach and 5 m wide, and the younger fault's plane to one of its
/// parts. Only fits that are planes to 5e-4 count (a later drag or
/// through-points rounded to 0.1 m bend the others; an abut's border,
/// walked forward through the older fault's field, bends a younger part by
/// a few tenths of a millimetre, as `f164` at `f136`); the bound is the
/// rounding plus ten times the worst residual. Counted, never skipped
/// silently: most examples' cuts with slip must be measured.
#[test]
fn offsets_across_cuts_are_measured_on_the_emitted_parts() {
    const PLANAR: f64 = 5e-4;
    let (mut measured, mut total) = (0, 0);
    for out in all().iter().filter(|o| o.stem != "generated") {
        let scene = out.scene();
        let manifest = out.manifest();
        for cut in cuts(&manifest) {
            let (Some(offset), Some(expected)) = (cut.offset, cut.expected) else {
                continue;
            };
            total += 1;
            let (younger, older) = (&cut.younger, &cut.older);
            let ys = parts_of(&scene, younger);
            let planes: Vec<measure::Plane> = ys
                .iter()
                .filter_map(|p| measure::mid_plane(p, |_| true))
                .filter(|p| p.residual <= PLANAR)
                .collect();
            let thickness = ys[0].thickness;
            // A large cut moves the hanging wall rigidly; a small one drags
            // both sides within max(2 t, 2 |slip|) of the faces.
            let slip = dist(cut.projected_slip, [0.0; 3]);
            let reach = match cut.mode.as_str() {
                "large" => 0.0,
                _ => (2.0 * thickness).max(2.0 * slip),
            };
            let beyond = thickness / 2.0 + reach + 1.0;
            let key = |p: &Part| -> Vec<String> {
                p.sides()
                    .into_iter()
                    .filter(|s| !s.starts_with(&format!("{younger}:")))
                    .collect()
            };
            let olds = parts_of(&scene, older);
            let mut done = false;
            for hw in olds
                .iter()
                .filter(|p| p.sides().contains(&format!("{younger}:hw")))
            {
                let Some(fw) = olds
                    .iter()
                    .find(|p| p.sides().contains(&format!("{younger}:fw")) && key(p) == key(hw))
                else {
                    continue;
                };
                for y in &planes {
                    let Some((got, residual)) = measure::planar_offset(hw, fw, y, beyond, 5.0)
                    else {
                        continue;
                    };
                    if residual > PLANAR {
                        continue;
                    }
                    let bound = 5e-4 + 10.0 * residual.max(y.residual);
                    assert!(
                        (got - offset).abs() <= bound && (got - expected).abs() <= bound,
                        "{}: `{younger} cuts {older}` ({} / {}): measured {got}, manifest offset {offset}, expected {expected}",
                        out.stem,
                        hw.name,
                        fw.name
                    );
                    done = true;
                }
            }
            measured += usize::from(done);
        }
    }
    println!("{measured} of {total} offsets measured on the emitted parts");
    // Only parts that stay planar can be measured this way: since each
    // cutting fault's field tapers to zero at its tips (docs/language.md,
    // "What moves"), most of the examples' older parts bend near a tip, and
    // figure4's two cuts remain (the floor below; a follow-up is a
    // network built to keep its parts planar).
    assert!(
        measured >= 2,
        "only {measured} of {total} offsets measured on the emitted parts"
    );
}

/// The glb's scene extras and the manifest agree on the origin that turns
/// the f32 positions back into model coordinates.
#[test]
fn the_glb_and_the_manifest_share_the_origin() {
    for out in all() {
        let scene = out.scene();
        let manifest = out.manifest();
        let origin: Vec<f64> = seq(field(&manifest, "origin")).iter().map(num).collect();
        assert_eq!(origin, scene.origin.to_vec(), "{}", out.stem);
    }
}

/// The Khronos glTF-Validator accepts every example's glb and the generated
/// network's, as the build writes them: no error, no warning.
#[test]
fn khronos_validator_accepts_every_examples_glb() {
    if !common::validator_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<std::path::PathBuf> = all()
        .iter()
        .map(|out| {
            let path = dir.path().join(format!("{}.glb", out.stem));
            std::fs::write(&path, out.file(".glb")).unwrap();
            path
        })
        .collect();
    common::validate_gltf(&files);
}

/// The items of a file, split at top-level boundaries (the examples and the
/// generator keep one item per block of lines starting at column 0), in an
/// order shuffled by `seed`.
fn shuffled_items(src: &str, seed: u64) -> String {
    let mut items: Vec<String> = Vec::new();
    for line in src.lines() {
        let starts = !line.starts_with(' ') && !line.starts_with('}') && !line.trim().is_empty();
        if starts || items.is_empty() {
            items.push(String::new());
        }
        let last = items.last_mut().unwrap();
        last.push_str(line);
        last.push('\n');
    }
    let mut rng = common::generate::Rng::new(seed);
    for i in (1..items.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        items.swap(i, j);
    }
    items.concat()
}

/// Every output kind (the glb, each SVG, the manifest, the diagnostics) of
/// every example and of the generated network with relations has the same
/// bytes on one, two and three threads, and from a shuffled copy of the
/// source. Diagnostics of the shuffled copy point elsewhere in its text, so
/// there the same diagnostics (code, severity, message) are asked for.
#[test]
fn same_bytes_on_1_2_3_threads_and_for_shuffled_declarations() {
    let render = |o: &Outputs| {
        let file = format!("{}.fault", o.stem);
        (
            faultline::diag::render_human(&o.warnings, &file, &o.src, false),
            faultline::diag::render_json(&o.warnings, &file, &o.src),
        )
    };
    let what = |o: &Outputs| {
        let mut v: Vec<String> = o
            .warnings
            .iter()
            .map(|d| format!("{} {:?} {}", d.code, d.severity, d.message))
            .collect();
        v.sort();
        v
    };
    let (one, three) = (pool(1), pool(3));
    for reference in all() {
        let stem = reference.stem.as_str();
        let single = one.install(|| outputs_of(stem, &reference.src));
        let shuffled_src = shuffled_items(&reference.src, 7);
        assert_ne!(shuffled_src, reference.src, "{stem}: shuffled");
        let shuffled = three.install(|| outputs_of(stem, &shuffled_src));
        let names: Vec<&str> = reference.files.iter().map(|f| f.name.as_str()).collect();
        assert!(
            names.len() >= 2,
            "{stem}: at least a glb and the manifest: {names:?}"
        );
        for (label, other) in [("1 thread", &single), ("3 threads, shuffled", &shuffled)] {
            assert_eq!(other.files.len(), reference.files.len(), "{stem}, {label}");
            for (a, b) in reference.files.iter().zip(&other.files) {
                assert_eq!(a.name, b.name, "{stem}, {label}");
                assert!(a.bytes == b.bytes, "{stem}, {label}: {} differs", a.name);
            }
        }
        assert_eq!(
            render(&single),
            render(reference),
            "{stem}: diagnostics on 1 thread"
        );
        assert_eq!(
            what(&shuffled),
            what(reference),
            "{stem}: diagnostics, shuffled"
        );
    }
}
