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
        // E0107 is about the bytes of a file: its inputs are in
        // tests/inputs/encoding (other tests read this directory as text).
        if *code == codes::NOT_UTF8 {
            continue;
        }
        // E0313 depends on the memory of the machine (or `--max-memory`),
        // not on the text alone: tests/cli.rs and src/check/budget.rs cover it.
        if *code == codes::MEMORY_BUDGET {
            continue;
        }
        // E0809 needs a file of two million points; src/input covers the
        // limit with a unit test.
        if *code == codes::DATA_TOO_LARGE {
            continue;
        }
        // E0811 is about a `where` query point, not a model: tests/blocks.rs
        // covers it on the command line and in a points file.
        if *code == codes::QUERY_POINT {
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

/// The inputs that are not UTF-8: each is one E0107 at its first invalid
/// byte, located by line and column in the text shown to the user.
#[test]
fn a_file_that_is_not_utf8_is_one_located_error() {
    let files = common::fault_files("tests/inputs/encoding");
    assert!(files.len() >= 2, "no inputs in tests/inputs/encoding");
    for path in files {
        let name = stem(&path);
        let bytes = std::fs::read(&path).expect("read");
        let first_bad = std::str::from_utf8(&bytes).expect_err(&name).valid_up_to();
        let bad = faultline::syntax::decode(bytes.clone()).expect_err(&name);
        assert_eq!(bad.error.code, codes::NOT_UTF8);
        assert!(bad.error.is_error());
        let span = bad.error.primary_span().expect("located");
        assert_eq!(
            span.start, first_bad,
            "{name}: the caret is on the first invalid byte"
        );
        assert_eq!(&bad.text[span.start..span.end], "\u{FFFD}");
        assert_eq!(bad.text.as_bytes()[..first_bad], bytes[..first_bad]);
        let (line, column) = faultline::diag::line_col(&bad.text, span.start);
        let before = &bytes[..first_bad];
        let want_line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        assert_eq!(line, want_line, "{name}");
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let want_column = std::str::from_utf8(&before[line_start..])
            .unwrap()
            .chars()
            .count()
            + 1;
        assert_eq!(column, want_column, "{name}");

        let file = format!("{name}.fault");
        let diags = [*bad.error];
        let human = render_human(&diags, &file, &bad.text, false);
        let json = render_json(&diags, &file, &bad.text);
        common::snapshots("diagnostics", || {
            insta::assert_snapshot!(format!("{name}.human"), human);
            insta::assert_snapshot!(format!("{name}.json"), json);
        });
    }
}

#[test]
fn utf8_text_decodes_unchanged() {
    let text = "fault f { label \"Montélimar\"; }\n";
    assert_eq!(
        faultline::syntax::decode(text.as_bytes().to_vec()).unwrap(),
        text
    );
}

#[test]
fn a_resolution_with_both_values_out_of_range_is_one_error_naming_both() {
    let (_, diags) = faultline::check("model { resolution 100000 x 100000; }\n");
    let e0304: Vec<_> = diags
        .iter()
        .filter(|d| d.code == codes::RESOLUTION_RANGE)
        .collect();
    assert_eq!(e0304.len(), 1, "{diags:#?}");
    assert_eq!(e0304[0].labels.len(), 2, "both values are marked");
    assert!(e0304[0].notes[0].contains("`100000` in u and `100000` in v"));

    let (_, diags) = faultline::check("model { resolution 160 x 5000; }\n");
    let e0304: Vec<_> = diags
        .iter()
        .filter(|d| d.code == codes::RESOLUTION_RANGE)
        .collect();
    assert_eq!(e0304.len(), 1);
    assert_eq!(e0304[0].labels.len(), 1, "only the value out of range");
    assert!(e0304[0].notes[0].contains("`5000` in v"));
}

/// The help of N0401 gives the line that silences it, and that line does.
#[test]
fn the_degree_note_says_how_to_silence_it() {
    let net = "control { (0, 0, 10) (0, 10, 10) (0, 20, 10); (10, 0, 0) (10, 10, 0) (10, 20, 0); }";
    let (_, diags) = faultline::check(&format!("fault a {{ {net} }}\n"));
    let notes: Vec<_> = diags
        .iter()
        .filter(|d| d.code == codes::DEGREE_LOWERED)
        .collect();
    assert_eq!(notes.len(), 2, "{diags:#?}");
    let help = notes[0].help.as_deref().expect("a help");
    let line = help.split('`').nth(1).expect("a quoted line");
    assert_eq!(line, "degree 1 x 2;");
    let (checked, diags) = faultline::check(&format!("fault a {{ {line} {net} }}\n"));
    assert!(checked.is_some());
    assert!(diags.is_empty(), "{diags:#?}");
}

#[test]
fn a_unit_after_a_number_says_units_are_model_wide() {
    for (statement, unit) in [
        ("thickness 2 m;", "units m;"),
        ("thickness 2 ft;", "units ft;"),
    ] {
        let (_, diags) = faultline::check(&format!("fault a {{ {statement} }}\n"));
        let help = diags[0].help.as_deref().unwrap_or_default();
        assert!(
            help.contains(unit) && help.contains("model block"),
            "{diags:#?}"
        );
    }
    let (_, diags) = faultline::check("fault a { slip (0, 0, 3 km); }\n");
    assert!(diags[0]
        .help
        .as_deref()
        .unwrap_or_default()
        .contains("model-wide"));
    let (_, diags) = faultline::check("fault a { thickness 2 q; }\n");
    assert!(
        diags[0].help.is_none(),
        "not every word after a number is a unit"
    );
}
