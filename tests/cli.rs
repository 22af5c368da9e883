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

/// A small model that builds in a moment, even in a debug build.
const SMALL: &str = "model { bounds (0, 0, 0) to (10, 10, 10); resolution 8 x 8; }\n\
                     fault a { degree 1 x 1; control { (2, 0, 10) (2, 10, 10); (8, 0, 0) (8, 10, 0); } }\n";

/// The model of `warnings_alone_do_not_fail_check`, saved in Latin-1: the
/// é of its label is the single byte 0xE9 on line 2.
const LATIN1: &[u8] = b"model { bounds (0, 0, 0) to (10, 10, 10); }\n\
    fault a { label \"Mont\xe9limar\"; degree 1 x 1; control { (0, 0, 10) (0, 10, 10); (10, 0, 0) (10, 10, 0); } }\n";

#[test]
fn a_file_that_is_not_utf8_is_a_located_error_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.fault"), LATIN1).unwrap();
    std::fs::write(dir.path().join("good.fault"), SMALL).unwrap();
    let commands: [&[&str]; 8] = [
        &["check", "bad.fault"],
        &["check", "good.fault", "bad.fault"],
        &["order", "bad.fault"],
        &["fmt", "bad.fault"],
        &["fmt", "--check", "bad.fault"],
        &["build", "bad.fault"],
        &["build", "--check", "bad.fault"],
        &["diff", "good.fault", "bad.fault"],
    ];
    for args in commands {
        let o = faultline(args, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(err.contains("error[E0107]"), "{args:?}: {err}");
        assert!(
            err.contains("bad.fault:2:22"),
            "{args:?}: line and column: {err}"
        );
        assert!(
            !err.contains("cannot read"),
            "{args:?}: not an I/O error: {err}"
        );
    }
    assert_eq!(std::fs::read(dir.path().join("bad.fault")).unwrap(), LATIN1);
    assert!(
        !dir.path().join("out").exists(),
        "a failed build writes nothing"
    );

    let o = faultline(
        &["--message-format", "json", "check", "bad.fault"],
        dir.path(),
    );
    assert_eq!(code(&o), 1);
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert_eq!(
        (v["code"].as_str(), v["line"].as_u64(), v["column"].as_u64()),
        (Some("E0107"), Some(2), Some(22))
    );
    assert_eq!(
        v["labels"][0]["start"],
        LATIN1.iter().position(|&b| b == 0xE9).unwrap()
    );
}

#[test]
fn check_prints_a_summary_on_success_except_quiet_or_json() {
    let dir = tempfile::tempdir().unwrap();
    let o = faultline(&["check", &example()], dir.path());
    assert_eq!(code(&o), 0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.trim(),
        format!("checked {}: 7 faults, 13 relations, 0 warnings", example())
    );

    std::fs::write(dir.path().join("bad.fault"), "fault a { thickness -1; }\n").unwrap();
    let o = faultline(&["check", "bad.fault"], dir.path());
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("checked"),
        "no summary on errors"
    );

    for flags in [&["--quiet"][..], &["-q"], &["--message-format", "json"]] {
        let o = faultline(&[flags, &["check", &example()]].concat(), dir.path());
        assert_eq!(code(&o), 0);
        assert!(
            o.stderr.is_empty(),
            "{flags:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(o.stdout.is_empty(), "{flags:?}");
    }
}

/// The summary line with its time (which varies) replaced by `T`.
fn summary_of(stderr: &[u8]) -> String {
    let text = String::from_utf8_lossy(stderr);
    let last = text.lines().last().unwrap_or_default().to_string();
    let (head, secs) = last.rsplit_once(", ").expect("a time at the end");
    let secs = secs.strip_suffix(" s").expect("in seconds");
    assert!(secs.parse::<f64>().is_ok_and(|s| s >= 0.0), "{last}");
    format!("{head}, T s")
}

#[test]
fn build_and_build_check_print_a_summary_on_success() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.fault"), SMALL).unwrap();
    let o = faultline(&["build", "m.fault"], dir.path());
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        summary_of(&o.stderr),
        "built m.fault: 1 fault, 0 relations, 1 part, 0 warnings, T s"
    );
    let o = faultline(&["build", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 0);
    assert_eq!(
        summary_of(&o.stderr),
        "checked the outputs of m.fault in out: up to date; 1 fault, 0 relations, 1 part, 0 warnings, T s"
    );
    for args in [
        &["-q", "build", "m.fault"][..],
        &["build", "--check", "--quiet", "m.fault"],
    ] {
        let o = faultline(args, dir.path());
        assert_eq!(code(&o), 0);
        assert!(
            o.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }

    std::fs::remove_file(dir.path().join("out/m.glb")).unwrap();
    let o = faultline(&["build", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 1);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("up to date"));
}

#[test]
fn timings_are_a_table_with_aligned_columns() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.fault"), SMALL).unwrap();
    let o = faultline(&["build", "--timings", "-q", "m.fault"], dir.path());
    assert_eq!(code(&o), 0);
    let err = String::from_utf8_lossy(&o.stderr);
    let rows: Vec<&str> = err.lines().filter(|l| l.ends_with(" ms")).collect();
    assert!(rows.len() >= 5, "{err}");
    assert!(
        rows.iter().any(|r| r.starts_with("clip to bounds ")),
        "{err}"
    );
    assert!(rows.last().unwrap().starts_with("total "), "{err}");
    let point = |r: &str| r.find('.').expect("a decimal point");
    for r in &rows {
        assert_eq!(r.len(), rows[0].len(), "{err}");
        assert_eq!(point(r), point(rows[0]), "{err}");
    }
}

#[test]
fn help_describes_every_argument_and_points_to_the_docs() {
    use clap::CommandFactory;
    let mut cmd = faultline::cli::Cli::command();
    cmd.build();
    let mut missing = Vec::new();
    for sub in std::iter::once(&cmd).chain(cmd.get_subcommands()) {
        for arg in sub.get_arguments() {
            if arg.get_help().is_none() && arg.get_long_help().is_none() {
                missing.push(format!("{} {}", sub.get_name(), arg.get_id()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "arguments without a description: {missing:?}"
    );

    let dir = tempfile::tempdir().unwrap();
    let o = faultline(&["--help"], dir.path());
    assert_eq!(code(&o), 0);
    let help = String::from_utf8_lossy(&o.stdout);
    for want in [
        "Examples:",
        "faultline build",
        "docs/tutorial.md",
        "docs/language.md",
        "--quiet",
    ] {
        assert!(help.contains(want), "--help lacks {want}:\n{help}");
    }
    let o = faultline(&["build", "--help"], dir.path());
    assert!(String::from_utf8_lossy(&o.stdout).contains("The .fault file"));
}

/// Three fault zones at `resolution 4096 x 4096`: under the sample cap of
/// `check`, and about 17 GB and more at the peak of a build.
const HUGE: &str = "model { bounds (0, 0, 0) to (10, 10, 10); resolution 4096 x 4096; }\n\
    fault a { thickness 1; control { (1, 0, 10) (1, 10, 10); (3, 0, 0) (3, 10, 0); } }\n\
    fault b { thickness 1; control { (4, 0, 10) (4, 10, 10); (6, 0, 0) (6, 10, 0); } }\n\
    fault c { thickness 1; control { (7, 0, 10) (7, 10, 10); (9, 0, 0) (9, 10, 0); } }\n";

#[test]
fn a_build_that_would_exhaust_memory_is_refused_quickly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("huge.fault"), HUGE).unwrap();
    assert_eq!(code(&faultline(&["check", "huge.fault"], dir.path())), 0);

    let started = std::time::Instant::now();
    let o = faultline(&["build", "--max-memory", "16GB", "huge.fault"], dir.path());
    let took = started.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 1, "{err}");
    assert!(took.as_secs_f64() < 2.0, "took {took:?}");
    assert!(err.contains("error[E0313]"), "{err}");
    assert!(
        err.contains("huge.fault:1:"),
        "located at the resolution: {err}"
    );
    assert!(err.contains("16.0 GB"), "the limit: {err}");
    assert!(err.contains("would fit"), "a resolution that fits: {err}");
    assert!(!dir.path().join("out").exists(), "wrote something");

    // Without a limit, the memory available is one: the estimate (32 GB)
    // exceeds it, except on a machine with more (where this part would build).
    let available_kb = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m
            .lines()
            .find(|l| l.starts_with("MemAvailable:"))?
            .to_owned();
        line.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    if available_kb.is_none_or(|kb| kb > 30 << 20) {
        return;
    }
    let started = std::time::Instant::now();
    let o = faultline(&["build", "--check", "huge.fault"], dir.path());
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("error[E0313]"));
    assert!(started.elapsed().as_secs_f64() < 2.0);
    assert!(!dir.path().join("out").exists(), "wrote something");
}

#[test]
fn a_model_under_the_limit_builds() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.fault"), SMALL).unwrap();
    let o = faultline(&["build", "--max-memory", "512MB", "m.fault"], dir.path());
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("out/m.glb").exists());
    // The paper network needs about 110 MB by the estimate: 64 MB is too little.
    let o = faultline(&["build", "--max-memory", "64M", &example()], dir.path());
    assert_eq!(code(&o), 1);
    assert!(String::from_utf8_lossy(&o.stderr).contains("error[E0313]"));
}

#[test]
fn max_memory_takes_kb_mb_gb_and_refuses_anything_else() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.fault"), SMALL).unwrap();
    for size in ["1GB", "2G", "300MB", "300m", "900000KB", "900000K", "1.5GB"] {
        let o = faultline(
            &["build", "--check", "--max-memory", size, "m.fault"],
            dir.path(),
        );
        // Nothing built yet: exit 1 for the missing outputs, not 2.
        assert_eq!(
            code(&o),
            1,
            "{size}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    for size in ["2", "2TB", "GB", "-1GB", "0MB", "lots"] {
        let flag = format!("--max-memory={size}");
        let o = faultline(&["build", &flag, "m.fault"], dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{size}: {err}");
        assert!(err.contains("--max-memory"), "{size}: {err}");
    }
    assert!(!dir.path().join("out").exists());
}

/// [`SMALL`] with two plans, `low` and `high`.
fn two_plans() -> String {
    format!("{SMALL}profile low {{ elevation 3; }}\nprofile high {{ elevation 7; }}\n")
}

/// The names of the files in `dir`, sorted.
fn files_in(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_rebuild_removes_the_outputs_it_no_longer_writes_and_check_reports_them() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.fault");
    std::fs::write(&model, two_plans()).unwrap();
    assert_eq!(code(&faultline(&["build", "m.fault"], dir.path())), 0);
    let out = dir.path().join("out");
    // Files of the user's in the output directory, which no manifest lists.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("m.extra.svg"), "mine too").unwrap();

    // The profile `high` is removed from the source.
    std::fs::write(
        &model,
        two_plans().replace("profile high { elevation 7; }\n", ""),
    )
    .unwrap();
    let o = faultline(&["build", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 1);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("stale: out/m.high.svg\n"), "{stdout}");
    assert!(!stdout.contains("m.low.svg"), "{stdout}");
    assert!(out.join("m.high.svg").exists(), "--check removes nothing");

    let o = faultline(&["build", "m.fault"], dir.path());
    assert_eq!(code(&o), 0);
    assert!(String::from_utf8_lossy(&o.stderr).contains("removed out/m.high.svg"));
    assert_eq!(
        files_in(&out),
        [
            "m.extra.svg",
            "m.glb",
            "m.low.svg",
            "m.manifest.ron",
            "notes.txt"
        ]
    );
    let o = faultline(&["build", "--check", "m.fault"], dir.path());
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));

    // Switching to `.gltf` + `.bin` makes the glb stale.
    assert_eq!(
        code(&faultline(&["build", "--gltf", "m.fault"], dir.path())),
        0
    );
    assert!(!out.join("m.glb").exists());
    assert!(out.join("m.gltf").exists() && out.join("m.bin").exists());
}

#[test]
fn a_failed_build_removes_nothing_and_a_manifest_cannot_name_foreign_files() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.fault");
    std::fs::write(&model, two_plans()).unwrap();
    assert_eq!(code(&faultline(&["build", "m.fault"], dir.path())), 0);
    let out = dir.path().join("out");
    let before = files_in(&out);

    let broken = two_plans().replace(
        "profile high { elevation 7; }\n",
        "fault b { thickness -1; }\n",
    );
    std::fs::write(&model, broken).unwrap();
    assert_eq!(code(&faultline(&["build", "m.fault"], dir.path())), 1);
    assert_eq!(files_in(&out), before, "a failed build changes nothing");

    // A hand-edited manifest naming files that are not outputs of `m`.
    std::fs::write(dir.path().join("victim"), "keep").unwrap();
    std::fs::write(out.join("other.glb"), "keep").unwrap();
    let manifest = out.join("m.manifest.ron");
    let text = std::fs::read_to_string(&manifest).unwrap().replace(
        "    files: [\n",
        "    files: [\n        (name: \"../victim\", sha256: \"\"),\n        (name: \"other.glb\", sha256: \"\"),\n",
    );
    std::fs::write(&manifest, text).unwrap();
    std::fs::write(
        &model,
        two_plans().replace("profile high { elevation 7; }\n", ""),
    )
    .unwrap();
    let o = faultline(&["build", "m.fault"], dir.path());
    assert_eq!(code(&o), 0);
    assert!(dir.path().join("victim").exists());
    assert!(out.join("other.glb").exists());
    assert!(!out.join("m.high.svg").exists());
}
