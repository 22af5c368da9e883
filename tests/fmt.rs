//! `fmt`: the canonical layout is stable, idempotent, keeps every comment and
//! changes no meaning.

mod common;

use std::path::PathBuf;

use faultline::syntax::parse;

/// Every parseable `.fault` file we ship or test with.
fn sources() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for dir in ["examples", "tests/inputs/fmt", "tests/inputs/diagnostics"] {
        for p in common::fault_files(dir) {
            let text = std::fs::read_to_string(&p).unwrap();
            if parse(&text).is_ok() {
                out.push((p.file_stem().unwrap().to_string_lossy().into_owned(), text));
            }
        }
    }
    assert!(
        out.len() > 20,
        "expected the examples and test inputs, got {}",
        out.len()
    );
    out
}

fn fmt(src: &str) -> String {
    let file = parse(src).unwrap_or_else(|d| panic!("does not parse: {d:?}\n{src}"));
    faultline::fmt::format(&file, src)
}

#[test]
fn every_example_formats_as_its_snapshot() {
    for dir in ["examples", "tests/inputs/fmt"] {
        for p in common::fault_files(dir) {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            let out = fmt(&std::fs::read_to_string(&p).unwrap());
            common::snapshots("fmt", || insta::assert_snapshot!(name, out));
        }
    }
}

#[test]
fn shipped_examples_are_already_formatted() {
    for name in ["minimal.fault", "paper-network.fault"] {
        let src = std::fs::read_to_string(common::example(name)).unwrap();
        assert_eq!(
            fmt(&src),
            src,
            "{name} is not in canonical layout; run `faultline fmt`"
        );
    }
}

#[test]
fn fmt_is_idempotent() {
    for (name, src) in sources() {
        let once = fmt(&src);
        let twice = fmt(&once);
        assert_eq!(once, twice, "fmt is not idempotent on {name}");
    }
}

#[test]
fn fmt_keeps_every_comment() {
    for (name, src) in sources() {
        let before: Vec<String> = parse(&src)
            .unwrap()
            .comments
            .into_iter()
            .map(|c| c.text)
            .collect();
        let after: Vec<String> = parse(&fmt(&src))
            .unwrap()
            .comments
            .into_iter()
            .map(|c| c.text)
            .collect();
        assert_eq!(before, after, "comments changed in {name}");
    }
}

#[test]
fn fmt_keeps_the_checked_model_and_the_diagnostics() {
    for (name, src) in sources() {
        let formatted = fmt(&src);
        let (a, da) = faultline::check(&src);
        let (b, db) = faultline::check(&formatted);
        assert_eq!(a.is_some(), b.is_some(), "{name}: check outcome changed");
        if let (Some(a), Some(b)) = (a, b) {
            assert_eq!(a.model(), b.model(), "{name}: model changed");
            assert_eq!(a.plan, b.plan, "{name}: plan changed");
        }
        let codes = |d: &[faultline::diag::Diagnostic]| -> Vec<String> {
            d.iter()
                .map(|d| format!("{} {}", d.code, d.message))
                .collect()
        };
        assert_eq!(codes(&da), codes(&db), "{name}: diagnostics changed");
    }
}

#[test]
fn messy_input_is_actually_rewritten() {
    let src = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/inputs/fmt/messy.fault"),
    )
    .unwrap();
    let out = fmt(&src);
    assert_ne!(out, src);
    assert!(out.contains("resolution 20 x 10;"));
    assert!(out.contains("thickness 2.50; // trailing comment stays on this line"));
    assert!(out.contains("(0, 0, 100) (0, 100, 100) w 2.0;"));
    assert!(out.ends_with("}\n") && !out.ends_with("\n\n"));
}

#[test]
fn spacings_and_extends_are_written_canonically() {
    let src = "model{resolution 250m;}\nfault a{resolution 2.5e2ft;}\na   abuts b   extend ;\n";
    let out = fmt(src);
    assert!(out.contains("    resolution 250 m;\n"), "{out}");
    assert!(out.contains("    resolution 2.5e2 ft;\n"), "{out}");
    assert!(out.contains("a abuts b extend;\n"), "{out}");
    assert_eq!(fmt(&out), out, "idempotent");
}
