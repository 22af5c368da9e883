//! The build owns its outputs: the manifest a build writes lists every other
//! file it wrote, so the next build into the same directory knows which files
//! are its own. Those the previous manifest lists and the new build no longer
//! writes (a removed profile, `.gltf` + `.bin` after `--gltf` is dropped, a
//! format no longer asked for) are stale: a build removes them once every new
//! file is in place, `build --check` reports them.
//!
//! Only files the previous manifest names are ever touched, and of those only
//! plain file names in the output directory that start with the source's stem
//! and a dot: a hand-edited or foreign manifest cannot make a build remove
//! anything else. A build that writes no manifest takes over no record, so it
//! finds nothing stale.

use std::path::{Path, PathBuf};

/// The outputs in `dir` that the previous manifest of `stem` lists, that the
/// new build (writing the file names in `written`) does not write, and that
/// still exist; in the manifest's order. Empty when the new build writes no
/// manifest, or there is no readable previous one.
pub fn stale_outputs(dir: &Path, stem: &str, written: &[&str]) -> Vec<PathBuf> {
    let manifest = format!("{stem}.manifest.ron");
    if !written.contains(&manifest.as_str()) {
        return Vec::new();
    }
    let Ok(text) = std::fs::read_to_string(dir.join(&manifest)) else {
        return Vec::new();
    };
    let Some(listed) = crate::emit::manifest::listed_files(&text) else {
        return Vec::new();
    };
    let mut stale: Vec<PathBuf> = Vec::new();
    for name in listed {
        let path = dir.join(&name);
        if owned_name(&name, stem)
            && !written.contains(&name.as_str())
            && !stale.contains(&path)
            && path.is_file()
        {
            stale.push(path);
        }
    }
    stale
}

/// Whether `name` is a file name a build of `stem` could have written: one
/// plain path component, `<stem>.` followed by something.
fn owned_name(name: &str, stem: &str) -> bool {
    let mut components = Path::new(name).components();
    let plain = matches!(
        (components.next(), components.next()),
        (Some(std::path::Component::Normal(c)), None) if c == name
    );
    plain
        && !name.contains(['/', '\\'])
        && name
            .strip_prefix(stem)
            .and_then(|rest| rest.strip_prefix('.'))
            .is_some_and(|ext| !ext.is_empty())
}

#[cfg(test)]
mod tests {
    use super::owned_name;

    #[test]
    fn only_plain_names_of_the_stem_are_owned() {
        assert!(owned_name("model.BB.svg", "model"));
        assert!(owned_name("model.glb", "model"));
        for foreign in [
            "other.glb",
            "model",
            "model.",
            "modelx.glb",
            "../model.glb",
            "sub/model.glb",
            "/etc/model.glb",
            "model.glb/../../x",
        ] {
            assert!(!owned_name(foreign, "model"), "{foreign}");
        }
    }
}
