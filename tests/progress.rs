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

/// The generated network that stopped with E0711 (`g00124 cuts g00044`
/// cannot be built): a field moved the two copies of a rim vertex of
/// `g00044` to different bits (its walks over the moving fault's samples
/// start where the previous point's ended), which opened the part along its
/// rim, and the next cut of it could not close. Copies now move together,
/// so the network builds. 400 faults take a minute or more on two cores:
/// run with `cargo test --release --test progress -- --ignored`.
#[test]
#[ignore = "slow: 400 generated faults"]
fn the_generated_network_that_gave_e0711_builds() {
    let dir = tempfile::tempdir().unwrap();
    let spec = NetworkSpec {
        faults: 400,
        resolution: (40, 30),
        seed: 1,
        relations: true,
    };
    std::fs::write(dir.path().join("net.fault"), network(&spec)).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_faultline"))
        .args(["build", "net.fault", "-o", "out", "-q", "--color", "never"])
        .current_dir(dir.path())
        .output()
        .expect("faultline runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("E0711"), "{err}");
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(dir.path().join("out/net.glb").exists());
}
