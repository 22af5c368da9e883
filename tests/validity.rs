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
