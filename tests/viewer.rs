//! The viewer page (`--format html`): self-contained, its three.js the npm
//! package's bytes, and (with FAULTLINE_VALIDATE=1) driven in a real
//! headless Chromium by scripts/test-viewer.mjs.

mod common;

use std::path::Path;

use faultline::construct::{construct, ConstructOptions};
use faultline::emit::html::{self, ORBIT_CONTROLS, THREE_CORE, THREE_LICENSE, THREE_MODULE};
use faultline::emit::{gltf, outputs_of, Format, SceneFormat};

fn scripts() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts")
}

/// Whether the npm packages and Chromium are there; with FAULTLINE_VALIDATE=1
/// their absence is a failure, not a skip.
fn browser_tools() -> bool {
    let three = scripts().join("node_modules/three").is_dir();
    let playwright = scripts().join("node_modules/playwright-core").is_dir();
    let chromium =
        Path::new(&std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".to_string()))
            .exists();
    if three && playwright && chromium {
        return true;
    }
    assert!(
        std::env::var("FAULTLINE_VALIDATE").as_deref() != Ok("1"),
        "FAULTLINE_VALIDATE=1 but the viewer cannot be tested: three {three}, playwright-core {playwright}, chromium {chromium} (npm ci --prefix scripts; apt-get install chromium)"
    );
    eprintln!("skipped: npm packages or chromium missing");
    false
}

fn figure4_page() -> (String, Vec<u8>) {
    let src = std::fs::read_to_string(common::example("figure4.fault")).unwrap();
    let (checked, diags) = faultline::check(&src);
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let built = construct(&checked, &ConstructOptions::default()).unwrap();
    let files = outputs_of(&built, "figure4", SceneFormat::Glb, &[Format::Html]).unwrap();
    assert_eq!(files.len(), 1, "only the page");
    let glb = gltf::glb(&built.network).unwrap();
    (String::from_utf8(files[0].bytes.clone()).unwrap(), glb)
}

#[test]
fn the_page_holds_the_glb_the_profiles_and_three_js_and_names_nothing_outside() {
    let (page, glb) = figure4_page();
    let model: Vec<&str> = page
        .split("<script class=\"model\" type=\"application/octet-stream\">")
        .skip(1)
        .map(|s| s.split("</script>").next().unwrap())
        .collect();
    let chunks: Vec<String> = glb.chunks(html::MODEL_CHUNK).map(html::base64).collect();
    assert_eq!(model, chunks, "the glb, inlined in slices, in order");
    assert_eq!(
        page.matches("<img alt=\"profile ").count(),
        2,
        "AA and EL80"
    );
    let copyright = THREE_LICENSE
        .lines()
        .find(|l| l.contains("Copyright"))
        .unwrap();
    assert!(page.contains(copyright), "three.js's licence kept");
    assert!(
        page.contains("default-src 'none'"),
        "a policy that forbids requests"
    );
    // No URL to fetch: every src and import is a data: URL.
    for needle in ["src=\"http", "src=\"//", "href=\"http", "\"three\":\"http"] {
        assert!(!page.contains(needle), "{needle}");
    }
    let map = page.split("<script type=\"importmap\">").nth(1).unwrap();
    let map = map.split("</script>").next().unwrap();
    let map: serde_json::Value = serde_json::from_str(map).unwrap();
    for (name, url) in map["imports"].as_object().unwrap() {
        assert!(
            url.as_str()
                .unwrap()
                .starts_with("data:text/javascript;base64,"),
            "{name}"
        );
    }
}

#[test]
fn the_page_is_the_same_bytes_for_any_thread_count() {
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(figure4_page)
    };
    assert_eq!(run(1).0, run(3).0);
}

#[test]
fn vendored_three_js_is_the_pinned_npm_package_byte_for_byte() {
    let pinned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scripts().join("package.json")).unwrap())
            .unwrap();
    assert_eq!(pinned["dependencies"]["three"], html::THREE_VERSION);
    if !browser_tools() {
        return;
    }
    let package = scripts().join("node_modules/three");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(package.join("package.json")).unwrap())
            .unwrap();
    assert_eq!(meta["version"], html::THREE_VERSION);
    for (path, ours) in [
        ("build/three.module.min.js", THREE_MODULE),
        ("build/three.core.min.js", THREE_CORE),
        ("examples/jsm/controls/OrbitControls.js", ORBIT_CONTROLS),
        ("LICENSE", THREE_LICENSE),
    ] {
        let theirs = std::fs::read_to_string(package.join(path)).unwrap();
        assert!(
            theirs == ours,
            "assets/three differs from the npm package's {path}"
        );
    }
}

#[test]
fn chromium_draws_toggles_and_picks_every_fault() {
    if !browser_tools() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("figure4.html");
    std::fs::write(&path, figure4_page().0).unwrap();
    let out = std::process::Command::new("node")
        .arg(scripts().join("test-viewer.mjs"))
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("4 faults, 4 colours seen"), "{text}");
}
