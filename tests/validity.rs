//! The final validity check of the construction (src/construct/validity.rs)
//! on small models with known answers: an overlap a missing relation makes
//! (its volume in closed form, the fix named), a sliver dropped, a crossing
//! an abut removed, and the manifest's `validity` section.

mod common;

use faultline::construct::network::Validity;
use faultline::construct::{construct, Built, ConstructOptions};
use faultline::diag::{codes, Diagnostic};
use faultline::emit::SceneFormat;

fn build(path: &str) -> (Built, Vec<Diagnostic>) {
    let src =
        std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).expect("input");
    let (checked, diags) = faultline::check(&src);
    let checked = checked.unwrap_or_else(|| panic!("{path}: {diags:#?}"));
    let built = construct(&checked, &ConstructOptions::default()).expect("builds");
    let warnings = built.warnings.clone();
    (built, warnings)
}

fn validity(b: &Built) -> &Validity {
    b.network
        .validity
        .as_ref()
        .expect("the construction runs the check")
}

fn with_code<'a>(d: &'a [Diagnostic], code: &str) -> Vec<&'a Diagnostic> {
    d.iter().filter(|d| d.code == code).collect()
}

/// `y cuts x` moves the part of `x` west of `z` and above `y` 4 m east,
/// through `z`'s zone (1 m thick) which `y` does not cut: were `z` not
/// moved, they would share the 1 m x 1 m section of `x` times its height
/// above `y`'s zone (100 - 50.5).
#[test]
fn a_part_moved_into_another_fault_is_warned_with_the_fix() {
    let (b, warnings) = build("tests/inputs/build/W0720-parts-overlap.fault");
    let v = validity(&b);
    let pair = v
        .overlapping
        .iter()
        .find(|o| {
            let names = [o.a.as_str(), o.b.as_str()];
            names.contains(&"z")
                && names
                    .iter()
                    .any(|n| n.starts_with("x[") && n.contains("z:fw"))
        })
        .unwrap_or_else(|| panic!("no x-z overlap in {:#?}", v.overlapping));
    // `y`'s field drags `z` (which it crosses without a relation) along
    // with its block near `y`, so the overlap is less than the rigid bound
    // (z unmoved) but stays a real share of it.
    let rigid = 1.0 * 1.0 * 49.5;
    assert!(
        pair.volume > 0.1 * rigid && pair.volume <= 1.02 * rigid,
        "volume {} against at most {rigid}",
        pair.volume
    );
    // The depth reaches across z's zone at most (half of it from a face).
    assert!(
        pair.depth > 0.4 && pair.depth <= 0.5 + 1e-9,
        "depth {}",
        pair.depth
    );
    let w = with_code(&warnings, codes::PARTS_OVERLAP);
    let named = w
        .iter()
        .find(|d| {
            d.message.contains(&format!("`{}`", pair.a))
                && d.message.contains(&format!("`{}`", pair.b))
        })
        .unwrap_or_else(|| panic!("no W0720 names {} and {}: {w:#?}", pair.a, pair.b));
    assert_eq!(named.help.as_deref(), Some("add `y cuts z;`"));
    // `y` and `z` cross as drawn and as built: one W0701, carrying their
    // overlap, and no W0720 of its own for that pair of faults.
    let crossing = with_code(&warnings, codes::UNRELATED_CROSSING);
    assert_eq!(crossing.len(), 1, "{crossing:#?}");
    assert!(
        crossing[0]
            .notes
            .iter()
            .any(|n| n.contains("as built, parts `")),
        "{crossing:#?}"
    );
    assert!(w
        .iter()
        .all(|d| !(d.message.contains("faults `y` and `z`")
            || d.message.contains("faults `z` and `y`"))));
    // Every overlapping pair is named by some warning.
    for o in &v.overlapping {
        let named = |d: &&Diagnostic| {
            let text = format!("{} {}", d.message, d.notes.join(" "));
            text.contains(&format!("`{}`", o.a)) && text.contains(&format!("`{}`", o.b))
        };
        assert!(
            warnings.iter().any(|d| named(&d)),
            "{} / {} not named",
            o.a,
            o.b
        );
    }
}

#[test]
fn a_sliver_is_dropped_listed_and_noted() {
    let (b, warnings) = build("tests/inputs/build/N0601-sliver-dropped.fault");
    let v = validity(&b);
    assert_eq!(v.dropped.len(), 1, "{:#?}", v.dropped);
    let d = &v.dropped[0];
    assert_eq!(d.name, "edge");
    // 5 mm of a 10 m x 10 m face, against a floor of 10 x 0.001 x 10².
    assert!((d.volume - 0.5).abs() < 1e-6, "volume {}", d.volume);
    assert!((d.floor - 1.0).abs() < 1e-9, "floor {}", d.floor);
    assert!(b.network.parts.iter().all(|p| p.name != "edge"));
    assert!(b.network.parts.iter().any(|p| p.name == "keep"));
    let notes = with_code(&warnings, codes::SLIVER_DROPPED);
    assert_eq!(notes.len(), 1);
    assert!(notes[0].message.contains("`edge`"));
    // The manifest lists it.
    let files = faultline::emit::outputs(&b, "m", SceneFormat::Glb).expect("outputs");
    let manifest = files
        .iter()
        .find(|f| f.name == "m.manifest.ron")
        .expect("manifest");
    let text = String::from_utf8_lossy(&manifest.bytes);
    assert!(
        text.contains("dropped: [") && text.contains("name: \"edge\""),
        "{text}"
    );
}

/// As drawn, `c` crosses `a`; `a abuts b` drops the piece of `a` it crosses.
#[test]
fn no_crossing_warning_for_a_piece_an_abut_removed() {
    let (b, warnings) = build("tests/inputs/validity/abut-removes-contact.fault");
    assert!(
        with_code(&warnings, codes::UNRELATED_CROSSING).is_empty(),
        "{warnings:#?}"
    );
    assert!(validity(&b).overlapping.is_empty());
    // Whereas the bodies as drawn do cross: without the abut, W0701.
    let src = std::fs::read_to_string(format!(
        "{}/tests/inputs/validity/abut-removes-contact.fault",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("input")
    .replace("a abuts b;", "");
    let (checked, _) = faultline::check(&src);
    let built = construct(&checked.expect("checks"), &ConstructOptions::default()).expect("builds");
    let crossing = with_code(&built.warnings, codes::UNRELATED_CROSSING);
    assert!(
        crossing.iter().any(|d| d.message.contains("`c` and `a`")),
        "{crossing:#?}"
    );
}

/// The manifest section of the example every reviewer opens first: each
/// part with thickness closed in f32, the pairs counted.
#[test]
fn the_paper_network_is_closed_in_f32_and_its_pairs_are_counted() {
    let (b, _) = build("examples/paper-network.fault");
    let v = validity(&b);
    let solid = b.network.parts.iter().filter(|p| p.thickness > 0.0).count();
    assert_eq!(v.closed_in_f32, solid);
    assert!(v.open_in_f32.is_empty());
    assert!(v.pairs_checked > 0);
    for p in &b.network.parts {
        let report = faultline::geometry::weld::f32_report(&p.mesh, b.network.info.origin);
        assert!(report.is_closed_manifold(), "{} not closed in f32", p.name);
    }
}

/// Each file of tests/data/part-overlaps is one run of the tool: as many
/// `overlap:` lines as its summary counts, largest first, the first being
/// the summary's largest. A line kept from an older build (the powerhouse's
/// `f125`/`f141` at 13 %, which neither the tool nor this check finds on
/// the parts as built) breaks all three, and tests/overlap.rs would then
/// compare the check with a pair the boolean never measured.
#[test]
fn the_part_overlaps_data_are_each_one_run_of_the_tool() {
    let dir = format!("{}/tests/data/part-overlaps", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("data")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for path in files {
        let text = std::fs::read_to_string(&path).expect("text");
        let ratios: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("overlap: "))
            .map(|l| {
                let tail = l.rsplit_once(", ").expect("ratio").1;
                tail.split_whitespace().next().expect("ratio")
            })
            .collect();
        let summary = text
            .lines()
            .find(|l| l.contains(" solid parts, "))
            .unwrap_or_else(|| panic!("{path:?}: no summary line"));
        let counted: usize = summary
            .split("; ")
            .find_map(|s| s.strip_suffix(" of the smaller part)"))
            .and_then(|s| s.split_whitespace().next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{path:?}: {summary}"));
        assert_eq!(ratios.len(), counted, "{path:?}: lines against {summary}");
        let value = |r: &str| r.parse::<f64>().expect("number");
        assert!(
            ratios.windows(2).all(|w| value(w[0]) >= value(w[1])),
            "{path:?}: not largest first"
        );
        let largest = summary
            .split("(largest ")
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .expect("largest");
        let first = ratios.first().copied().unwrap_or("0.0e+00");
        assert_eq!(first, largest, "{path:?}: first line against {summary}");
    }
}

/// A vertical cylinder `m` (radius 90 m about (-20, -20), 2 m thick) drawn
/// at `n` samples along its quarter arc, and a radial plane `x` (1 m thick)
/// that ends on it. `x`'s end face is cut on `m`'s exact surface; at 20
/// samples `m`'s chords sag by about 8 cm at the middle of the arc (R θ²/8),
/// where `x` meets it between two samples, so `x` pokes through them.
fn sag_model(n: u32) -> String {
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let (c, r) = (-20.0, 90.0);
    let e = c + r;
    // x along the diagonal from 40 m off the axis to 1 m past m's far face.
    let (a, b) = (c + 40.0 * w, c + 92.0 * w);
    format!(
        "model {{ bounds (0, 0, 0) to (100, 100, 100); tolerance 0.001; }}
fault m {{
    degree 2 x 1;
    thickness 2;
    resolution {n} x 2;
    control {{
        ({e}, {c}, -20) ({e}, {c}, 120);
        ({e}, {e}, -20) w {w} ({e}, {e}, 120) w {w};
        ({c}, {e}, -20) ({c}, {e}, 120);
    }}
}}
fault x {{
    degree 1 x 1;
    thickness 1;
    resolution 2 x 2;
    control {{
        ({a}, {a}, 30) ({a}, {a}, 70);
        ({b}, {b}, 30) ({b}, {b}, 70);
    }}
}}
x abuts m;
"
    )
}

/// The `resolution u x v` a help names for `fault`, if it names one.
fn resolution_in(help: &str, fault: &str) -> Option<(u32, u32)> {
    let rest = help.strip_prefix("`resolution ")?;
    let (counts, tail) = rest.split_once(";` on `")?;
    if !tail.starts_with(&format!("{fault}`")) {
        return None;
    }
    let (u, v) = counts.split_once(" x ")?;
    Some((u.parse().ok()?, v.parse().ok()?))
}

/// Mesh sag is told apart from a missing relation: the coarse cylinder's
/// W0720 names a resolution of `m` (no relation), and that resolution,
/// applied, removes every overlap (measured again on the new build, not
/// taken from the help), while the chords at the junction then lie within
/// the tolerance of the exact cylinder.
#[test]
fn a_sagging_master_gets_the_resolution_that_removes_its_overlap() {
    let coarse = common::built(&sag_model(20));
    let v = validity(&coarse);
    assert!(!v.overlapping.is_empty(), "no overlap at 20 samples");
    let w = with_code(&coarse.warnings, codes::PARTS_OVERLAP);
    assert_eq!(w.len(), v.overlapping.len(), "{w:#?}");
    let mut counts = None;
    for d in &w {
        let help = d.help.as_deref().expect("a help");
        assert!(!help.contains("cuts"), "a relation for sag: {help}");
        let r = resolution_in(help, "m").unwrap_or_else(|| panic!("no resolution: {help}"));
        assert!(d.notes.iter().any(|n| n.contains("chord sag")), "{d:#?}");
        counts = Some(r);
    }
    let (nu, nv) = counts.expect("one help");
    assert!(nu > 20 && nv == 2, "{nu} x {nv}");
    let fine = common::built(&sag_model(nu));
    let v = validity(&fine);
    assert!(v.overlapping.is_empty(), "{:#?}", v.overlapping);
    assert!(with_code(&fine.warnings, codes::PARTS_OVERLAP).is_empty());
    // Independent measure of the sag: the mesh of `m` near the junction
    // (the diagonal, z = 50) against the cylinder's faces at r = 89 and 91.
    let m = fine
        .network
        .parts
        .iter()
        .filter(|p| p.name.starts_with('m'))
        .flat_map(|p| p.mesh.triangles.iter().map(move |t| (p, t)));
    let mut worst: f64 = 0.0;
    for (p, t) in m {
        let at = |k: usize| p.mesh.positions[t[k] as usize];
        let c = [0, 1, 2].map(|i| (at(0)[i] + at(1)[i] + at(2)[i]) / 3.0);
        let (dx, dy) = (c[0] + 20.0, c[1] + 20.0);
        let angle = dy.atan2(dx);
        if (angle - std::f64::consts::FRAC_PI_4).abs() > 0.05 || (c[2] - 50.0).abs() > 25.0 {
            continue;
        }
        let r = dx.hypot(dy);
        let off = (r - 89.0).abs().min((r - 91.0).abs());
        if off < 0.5 {
            worst = worst.max(off);
        }
    }
    assert!(worst > 0.0 && worst <= 0.001, "sag {worst} at {nu} samples");
}

/// A help ``add `A cuts B;` `` never names an A whose footwall the place
/// lies in: on the powerhouse, every such help's A has the overlap's
/// deepest point on its hanging-wall side (the side its slip moves), on
/// its surface proper; and every pair the check reports is named by a
/// warning.
#[test]
fn a_cuts_help_names_a_fault_whose_hanging_wall_holds_the_place() {
    use faultline::geometry::foot::Projector;
    let (b, warnings) = build("examples/powerhouse.fault");
    let v = validity(&b);
    let src = std::fs::read_to_string(common::example("powerhouse.fault")).expect("input");
    let (checked, _) = faultline::check(&src);
    let checked = checked.expect("checks");
    let model = checked.model();
    let mut helps = 0;
    for d in with_code(&warnings, codes::PARTS_OVERLAP) {
        let o = v
            .overlapping
            .iter()
            .find(|o| {
                d.message
                    .contains(&format!("parts `{}` and `{}`", o.a, o.b))
            })
            .unwrap_or_else(|| panic!("{} not in the manifest", d.message));
        let Some(cutter) = d
            .help
            .as_deref()
            .and_then(|h| h.strip_prefix("add `"))
            .and_then(|h| h.split_once(" cuts "))
            .map(|(a, _)| a)
        else {
            continue;
        };
        if d.help.as_deref().is_some_and(|h| h.contains(" abuts ")) {
            continue; // no relation at all: the younger runs into the older
        }
        let fault = model
            .faults
            .iter()
            .find(|f| f.name == cutter)
            .expect("named fault");
        let surface = faultline::construct::surface::surface(fault).expect("surface");
        let grid = surface.grid(40, 40, true);
        let foot = Projector::new(&surface, &grid).foot(o.at);
        assert!(
            foot.inside && foot.distance > 0.0,
            "{}: {:?} lies {} m from `{cutter}` (inside {})",
            d.message,
            o.at,
            foot.distance,
            foot.inside
        );
        helps += 1;
    }
    assert!(helps > 0, "no `cuts` help to check");
    for o in &v.overlapping {
        let named = |d: &Diagnostic| {
            let text = format!("{} {}", d.message, d.notes.join(" "));
            text.contains(&format!("`{}`", o.a)) && text.contains(&format!("`{}`", o.b))
        };
        assert!(warnings.iter().any(named), "{} / {} not named", o.a, o.b);
    }
}
