//! Shared test helpers: snapshots live in the top-level `snapshots/` directory.
#![allow(dead_code)]

#[path = "../../benches/support/generate.rs"]
pub mod generate;
pub mod measure;
pub mod mutate;
pub mod vec3;
pub mod xorshift;

use faultline::construct::network::Part;
use faultline::construct::{construct, Built, ConstructOptions};

/// `src` checked and built with the default options; errors fail the test.
pub fn built(src: &str) -> Built {
    let (checked, diags) = faultline::check(src);
    let checked = checked.unwrap_or_else(|| panic!("model has errors: {diags:#?}"));
    construct(&checked, &ConstructOptions::default())
        .unwrap_or_else(|d| panic!("build failed: {d:#?}"))
}

/// The part of `b` named `name` (a fault, or a fault with its sides, as
/// `f1[f2:hw]`); a missing part fails the test with the names there are.
pub fn part_named<'a>(b: &'a Built, name: &str) -> &'a Part {
    b.network
        .parts
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| {
            let names: Vec<&str> = b.network.parts.iter().map(|p| p.name.as_str()).collect();
            panic!("no part {name} among {names:?}")
        })
}

/// Runs `f` with insta writing to `snapshots/<group>/`, without module prefixes.
pub fn snapshots<R>(group: &str, f: impl FnOnce() -> R) -> R {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(format!("{}/snapshots/{group}", env!("CARGO_MANIFEST_DIR")));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(f)
}

/// The path of a file in `examples/`.
pub fn example(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// The `.fault` files of a directory of the repository, sorted by path. A
/// missing or unreadable directory is a test failure, not an empty list: a
/// test that iterates over nothing would pass without checking anything.
pub fn fault_files(dir: &str) -> Vec<std::path::PathBuf> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let entries = std::fs::read_dir(&path)
        .unwrap_or_else(|e| panic!("cannot read the test inputs in {}: {e}", path.display()));
    let mut paths: Vec<_> = entries
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "fault"))
        .collect();
    paths.sort();
    paths
}

/// A part with no sides, by fault name, for back-end tests that build
/// networks by hand.
pub fn part(
    name: &str,
    fault: &str,
    color: [f64; 3],
    thickness: f64,
    mesh: faultline::geometry::mesh::TriMesh,
) -> faultline::construct::named::Part {
    faultline::construct::named::Part {
        name: name.to_string(),
        fault: fault.to_string(),
        sides: Vec::new(),
        color,
        thickness,
        mesh,
    }
}

/// The typed network of a network built by hand, by fault name.
pub fn typed(n: faultline::construct::named::Network) -> faultline::construct::network::Network {
    n.typed()
}

/// Runs the `faultline` binary with `args` in `dir` (without colour).
pub fn faultline(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_faultline"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("faultline runs")
}

/// The exit code of a finished command.
pub fn code(o: &std::process::Output) -> i32 {
    o.status.code().expect("exited")
}

/// Whether the Khronos glTF-Validator can run here: `node` on the PATH and
/// the npm package installed (`npm ci --prefix scripts`). When CI asks for it
/// (`FAULTLINE_VALIDATE=1`) and it cannot run, this fails the test instead of
/// letting it pass without validating anything; elsewhere it says on stderr
/// why the validation is skipped.
pub fn validator_available() -> bool {
    let has_node = std::process::Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let scripts = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    let installed = scripts.join("node_modules/gltf-validator").is_dir();
    let missing = match (has_node, installed) {
        (true, true) => return true,
        (false, _) => "`node` is not on the PATH",
        (true, false) => "the validator is not installed (run `npm ci --prefix scripts`)",
    };
    assert!(
        std::env::var("FAULTLINE_VALIDATE").as_deref() != Ok("1"),
        "FAULTLINE_VALIDATE=1 but {missing}: the glTF files were not validated"
    );
    eprintln!("skipped: {missing}; the Khronos glTF-Validator did not run");
    false
}

/// Runs scripts/validate-gltf.sh on `files`: zero errors and zero warnings,
/// one `ok` line per file.
pub fn validate_gltf(files: &[std::path::PathBuf]) {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/validate-gltf.sh");
    let output = std::process::Command::new("bash")
        .arg(script)
        .args(files)
        .output()
        .expect("runs scripts/validate-gltf.sh");
    let stdout = String::from_utf8_lossy(&output.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&output.stderr));
    assert!(
        output.status.success(),
        "the validator found errors or warnings:\n{stdout}"
    );
    assert_eq!(stdout.matches("\nok ").count(), files.len(), "{stdout}");
}
