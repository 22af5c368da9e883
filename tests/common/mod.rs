//! Shared test helpers: snapshots live in the top-level `snapshots/` directory.
#![allow(dead_code)]

#[path = "../../benches/support/generate.rs"]
pub mod generate;
pub mod mutate;
pub mod vec3;
pub mod xorshift;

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

/// The `.fault` files of a directory of the repository, sorted by path; none
/// if it does not exist.
pub fn fault_files(dir: &str) -> Vec<std::path::PathBuf> {
    let Ok(entries) = std::fs::read_dir(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
    else {
        return Vec::new();
    };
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
