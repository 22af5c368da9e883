//! The back ends: a built [`Network`](crate::construct::network::Network) written
//! out as files. Each back end only reads the network; none knows the syntax.

pub mod gltf;
pub mod manifest;
pub mod svg;

use crate::construct::network::Network;
use crate::construct::Built;
use crate::geometry::section::{section_mesh, Section, SectionPlane, Shape};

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
/// then the manifest with the hashes of the others. Nothing is written here:
/// the caller decides whether to write them (atomically) or to compare them
/// with what is on disk. Each profile's sections are computed once, for both
/// its drawing and the manifest.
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
    let sections: Vec<Vec<Section>> = built
        .profiles
        .iter()
        .map(|p| part_sections(network, &p.kind))
        .collect();
    for (profile, cut) in built.profiles.iter().zip(&sections) {
        let svg = svg::profile_svg_of(network, profile, cut, &svg::SvgOptions::default());
        files.push(OutputFile {
            name: format!("{stem}.{}.svg", profile.name),
            bytes: svg.into_bytes(),
        });
    }
    let manifest = manifest::manifest(network, &built.profiles, &sections, &files);
    files.push(OutputFile {
        name: format!("{stem}.manifest.ron"),
        bytes: manifest.into_bytes(),
    });
    Ok(files)
}

/// The section of every part of `network` by `plane`, in part order: closed
/// polygons for bodies, traces for bare surfaces (thickness 0).
pub fn part_sections(network: &Network, plane: &SectionPlane) -> Vec<Section> {
    network
        .parts
        .iter()
        .map(|part| {
            let shape = if part.thickness > 0.0 {
                Shape::Body
            } else {
                Shape::Surface
            };
            section_mesh(&part.mesh, plane, shape)
        })
        .collect()
}
