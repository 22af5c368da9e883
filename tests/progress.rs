//! The progress line of a long build is for a person at a terminal: a pipe
//! (a script, a CI log) gets none of it.

mod common;

use common::generate::{network, NetworkSpec};

/// A build that lasts more than the second after which a terminal would show
/// progress, with its stderr piped: the stream has the usual lines and no
/// spinner, carriage return or escape sequence.
#[test]
fn a_long_build_piped_shows_no_progress() {
    let dir = tempfile::tempdir().unwrap();
    let mut faults = 150;
    loop {
        let spec = NetworkSpec {
            faults,
            resolution: (40, 30),
            seed: 1,
            relations: true,
        };
        std::fs::write(dir.path().join("long.fault"), network(&spec)).unwrap();
        let started = std::time::Instant::now();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_faultline"))
            .args(["build", "long.fault", "-o", "out"])
            .current_dir(dir.path())
            .env_remove("CI")
            .env("NO_COLOR", "1")
            .output()
            .expect("faultline runs");
        let took = started.elapsed();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("built long.fault:"), "{err}");
        assert!(
            !err.contains("building"),
            "a progress line in a pipe: {err}"
        );
        assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
        if took.as_secs_f64() > 1.5 {
            break;
        }
        // Too quick to have shown progress anywhere: try a larger network.
        assert!(
            faults < 5000,
            "no build of up to {faults} faults took 1.5 s"
        );
        faults *= 4;
    }
}
