//! The back ends: a built [`Network`](crate::build::network::Network) written
//! out as files. Each back end only reads the network; none knows the syntax.

pub mod gltf;
pub mod manifest;
pub mod svg;

use crate::build::Built;

/// Which 3-D container to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SceneFormat {
    /// One binary `.glb` (the default: one file to commit and to open).
    #[default]
    Glb,
    /// `.gltf` JSON beside a `.bin` buffer (diff-friendly JSON).
    GltfSeparate,
}

/// One output file: its name inside the output directory, and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    pub name: String,
    pub bytes: Vec<u8>,
}

/// Every file a build of `network` writes, named after the source's `stem`, in
/// a fixed order: the scene, one SVG per profile (`<stem>.<profile>.svg`),
/// then the manifest with the hashes of the others. Nothing is written here: the caller decides whether to write
/// them (atomically) or to compare them with what is on disk.
pub fn outputs(
    built: &Built,
    stem: &str,
    format: SceneFormat,
) -> Result<Vec<OutputFile>, gltf::GltfError> {
    let network = &built.network;
    let mut files = Vec::new();
    match format {
        SceneFormat::Glb => files.push(OutputFile {
            name: format!("{stem}.glb"),
            bytes: gltf::glb(network)?,
        }),
        SceneFormat::GltfSeparate => {
            let bin = format!("{stem}.bin");
            let (json, bytes) = gltf::gltf_separate(network, &bin)?;
            files.push(OutputFile {
                name: format!("{stem}.gltf"),
                bytes: json.into_bytes(),
            });
            files.push(OutputFile { name: bin, bytes });
        }
    }
    for profile in &built.profiles {
        files.push(OutputFile {
            name: format!("{stem}.{}.svg", profile.name),
            bytes: svg::profile_svg(network, profile, &svg::SvgOptions::default()).into_bytes(),
        });
    }
    let manifest = manifest::manifest(network, &built.relations, &built.profiles, &files);
    files.push(OutputFile {
        name: format!("{stem}.manifest.ron"),
        bytes: manifest.into_bytes(),
    });
    Ok(files)
}
