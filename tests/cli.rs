//! The command line as a user meets it: exit codes, streams, and that a
//! failed or checking run writes nothing.

mod common;

use common::{code, faultline};

fn example() -> String {
    common::example("paper-network.fault").display().to_string()
}

#[test]
fn check_exits_0_on_a_good_model_1_on_errors_2_on_a_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&faultline(&["check", &example()], dir.path())), 0);

    let bad = dir.path().join("bad.fault");
    std::fs::write(&bad, "fault a { thickness -1; }\n").unwrap();
    let o = faultline(&["check", "bad.fault"], dir.path());
    assert_eq!(code(&o), 1);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("error[E0303]") && err.contains("bad.fault:1:"),
        "{err}"
    );
    assert!(!err.contains("\u{1b}["), "no colour when not on a terminal");

    assert_eq!(code(&faultline(&["check", "missing.fault"], dir.path())), 2);
    assert_eq!(code(&faultline(&["frobnicate"], dir.path())), 2);
}

#[test]
fn warnings_alone_do_not_fail_check() {
    let dir = tempfile::tempdir().unwrap();
    let src = "model { bounds (0, 0, 0) to (10, 10, 10); }\n\
               fault a { degree 1 x 1; control { (0, 0, 10) (0, 10, 10); (10, 0, 0) (10, 10, 0); } }\n\
               profile high { elevation 50; }\n";
    std::fs::write(dir.path().join("w.fault"), src).unwrap();
    let o = faultline(&["check", "w.fault"], dir.path());
    assert_eq!(code(&o), 0);
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning[W0301]"));
}

#[test]
fn json_messages_are_one_object_per_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.fault"),
        "fault a { thickness -1; }\nb cuts a;\n",
    )
    .unwrap();
    let o = faultline(
        &["--message-format", "json", "check", "bad.fault"],
        dir.path(),
    );
    assert_eq!(code(&o), 1);
    let out = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert!(lines.len() >= 2, "{out}");
    for v in &lines {
        assert!(v["code"].as_str().unwrap().starts_with('E'));
        assert_eq!(v["file"], "bad.fault");
        assert!(v["line"].as_u64().unwrap() >= 1);
    }
}

#[test]
fn order_prints_the_papers_order() {
    let dir = tempfile::tempdir().unwrap();
    let o = faultline(&["order", &example()], dir.path());
    assert_eq!(code(&o), 0);
    let order: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(order, ["f304", "f45", "f48", "f31", "f49", "f33", "f47"]);
}

#[test]
fn fmt_check_writes_nothing_and_lists_what_would_change() {
    let dir = tempfile::tempdir().unwrap();
    let messy = "fault a{degree 1x1; control{(0,0,1)(0,1,1);(1,0,0)(1,1,0);}}\n";
    let path = dir.path().join("m.fault");
    std::fs::write(&path, messy).unwrap();
    let o = faultline(&["fmt", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 1);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "m.fault");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        messy,
        "--check must not write"
    );

    assert_eq!(code(&faultline(&["fmt", "m.fault"], dir.path())), 0);
    let formatted = std::fs::read_to_string(&path).unwrap();
    assert_ne!(formatted, messy);
    let o = faultline(&["fmt", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 0, "formatted file passes --check");
}

#[test]
fn fmt_leaves_a_file_with_syntax_errors_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let broken = "fault a { thickness 1 }\n";
    let path = dir.path().join("b.fault");
    std::fs::write(&path, broken).unwrap();
    assert_eq!(code(&faultline(&["fmt", "b.fault"], dir.path())), 1);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), broken);
}

#[cfg(unix)]
#[test]
fn fmt_keeps_the_files_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.fault");
    std::fs::write(
        &path,
        "fault a{degree 1x1; control{(0,0,1)(0,1,1);(1,0,0)(1,1,0);}}\n",
    )
    .unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    assert_eq!(code(&faultline(&["fmt", "p.fault"], dir.path())), 0);
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}
