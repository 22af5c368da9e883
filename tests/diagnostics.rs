//! Every diagnostic code has an input in `tests/inputs/diagnostics/` whose name
//! starts with the code, and its rendering (human and JSON) is a snapshot.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use faultline::diag::{codes, render_human, render_json};

fn inputs() -> Vec<std::path::PathBuf> {
    let files = common::fault_files("tests/inputs/diagnostics");
    assert!(!files.is_empty(), "no inputs in tests/inputs/diagnostics");
    files
}

fn stem(p: &Path) -> String {
    p.file_stem().expect("stem").to_string_lossy().into_owned()
}

#[test]
fn each_input_reports_the_code_it_is_named_after() {
    for path in inputs() {
        let name = stem(&path);
        let Some(code) = name.split('-').next().filter(|c| c.len() == 5) else {
            continue;
        };
        let source = std::fs::read_to_string(&path).expect("read");
        let (_, diags) = faultline::check_in(&source, path.parent().expect("dir"));
        assert!(
            diags.iter().any(|d| d.code == code),
            "{name}: expected {code}, got {:?}",
            diags.iter().map(|d| d.code).collect::<Vec<_>>()
        );
    }
}

#[test]
fn every_front_end_code_has_an_input() {
    let named: BTreeSet<String> = inputs()
        .iter()
        .filter_map(|p| stem(p).split('-').next().map(str::to_owned))
        .collect();
    for (code, _) in codes::ALL {
        // E06xx/W06xx/W07xx come from the build stage and are covered there.
        if code[1..].starts_with("06") || code[1..].starts_with("07") {
            continue;
        }
        // E0809 needs a file of two million points; src/input covers the
        // limit with a unit test.
        if *code == codes::DATA_TOO_LARGE {
            continue;
        }
        assert!(named.contains(*code), "no input for {code}");
    }
}

#[test]
fn diagnostics_render_as_snapshots() {
    for path in inputs() {
        let name = stem(&path);
        let source = std::fs::read_to_string(&path).expect("read");
        let (_, diags) = faultline::check_in(&source, path.parent().expect("dir"));
        let file = format!("{name}.fault");
        let human = render_human(&diags, &file, &source, false);
        let json = render_json(&diags, &file, &source);
        common::snapshots("diagnostics", || {
            insta::assert_snapshot!(format!("{name}.human"), human);
            insta::assert_snapshot!(format!("{name}.json"), json);
        });
    }
}

#[test]
fn a_file_with_many_errors_reports_them_all() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/inputs/diagnostics/multiple-errors.fault");
    let source = std::fs::read_to_string(path).expect("read");
    let (checked, diags) = faultline::check(&source);
    assert!(checked.is_none());
    let found: BTreeSet<&str> = diags.iter().map(|d| d.code).collect();
    for code in [
        "E0301", "E0307", "E0303", "E0302", "E0404", "E0203", "E0204",
    ] {
        assert!(found.contains(code), "missing {code} in {found:?}");
    }
}

#[test]
fn examples_check_without_errors() {
    for entry in
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")).expect("examples")
    {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "fault") {
            continue;
        }
        let source = std::fs::read_to_string(&path).expect("read");
        let (checked, diags) = faultline::check_in(&source, path.parent().expect("dir"));
        assert!(checked.is_some(), "{}: {diags:#?}", path.display());
        assert!(
            diags
                .iter()
                .all(|d| d.severity != faultline::diag::Severity::Error),
            "{}",
            path.display()
        );
    }
}
