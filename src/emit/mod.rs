//! The back ends: a built [`Network`](crate::construct::network::Network) written
//! out as files. Each back end only reads the network; none knows the syntax.

pub mod crossings;
pub mod dxf;
pub mod export;
pub mod gltf;
mod gltf_lines;
pub mod html;
pub mod manifest;
pub mod obj;
pub mod svg;
pub mod tsurf;
pub mod vtk;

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

/// An output a build can write (`--format`). The order here is the order of
/// the files: the manifest, which hashes the others, comes last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Format {
    /// The 3-D scene: `.glb`, or `.gltf` + `.bin` (see [`SceneFormat`]).
    Glb,
    /// One SVG per profile.
    Svg,
    /// GOCAD TSurf (`.ts`).
    Ts,
    /// Legacy VTK (`.vtk`).
    Vtk,
    /// Wavefront OBJ (`.obj` + `.mtl`).
    Obj,
    /// AutoCAD DXF R12 (`.dxf`).
    Dxf,
    /// The viewer: one self-contained HTML page (`.html`).
    Html,
    /// The review document (`.manifest.ron`).
    Manifest,
}

impl Format {
    /// Every format, in file order.
    pub const ALL: [Format; 8] = [
        Format::Glb,
        Format::Svg,
        Format::Ts,
        Format::Vtk,
        Format::Obj,
        Format::Dxf,
        Format::Html,
        Format::Manifest,
    ];
    /// What a build writes unless told otherwise.
    pub const DEFAULT: [Format; 3] = [Format::Glb, Format::Svg, Format::Manifest];
}

/// Why the outputs could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum EmitError {
    Gltf(gltf::GltfError),
    Export(export::ExportError),
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::Gltf(e) => e.fmt(f),
            EmitError::Export(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for EmitError {}

impl From<gltf::GltfError> for EmitError {
    fn from(e: gltf::GltfError) -> Self {
        EmitError::Gltf(e)
    }
}

impl From<export::ExportError> for EmitError {
    fn from(e: export::ExportError) -> Self {
        EmitError::Export(e)
    }
}

/// The default outputs of a build: [`outputs_of`] with [`Format::DEFAULT`].
pub fn outputs(
    built: &Built,
    stem: &str,
    format: SceneFormat,
) -> Result<Vec<OutputFile>, EmitError> {
    outputs_of(built, stem, format, &Format::DEFAULT)
}

/// Every file a build of `network` writes in `formats`, named after the
/// source's `stem`, in [`Format`]'s order whatever the order of `formats`:
/// the scene, one SVG per profile (`<stem>.<profile>.svg`), the exchange
/// formats (`<stem>.ts`, `.vtk`, `.obj` + `.mtl`, `.dxf`), then the manifest
/// with the hashes of the others. Nothing is written here: the caller decides
/// whether to write them (atomically) or to compare them with what is on
/// disk. Each profile's sections are computed once, for its drawing, the DXF
/// and the manifest.
pub fn outputs_of(
    built: &Built,
    stem: &str,
    format: SceneFormat,
    formats: &[Format],
) -> Result<Vec<OutputFile>, EmitError> {
    let network = &built.network;
    let wants = |f: Format| formats.contains(&f);
    let mut files = Vec::new();
    match format {
        _ if !wants(Format::Glb) => {}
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
    let sections: Vec<Vec<Section>> = if [Format::Svg, Format::Dxf, Format::Html, Format::Manifest]
        .into_iter()
        .any(wants)
    {
        built
            .profiles
            .iter()
            .map(|p| part_sections(network, &p.kind))
            .collect()
    } else {
        Vec::new()
    };
    let meetings =
        if !network.excavations.is_empty() && (wants(Format::Svg) || wants(Format::Manifest)) {
            crossings::meetings(network)
        } else {
            Vec::new()
        };
    if wants(Format::Svg) {
        for (profile, cut) in built.profiles.iter().zip(&sections) {
            let svg = svg::profile_svg_of(network, profile, cut, &svg::SvgOptions::default());
            files.push(OutputFile {
                name: format!("{stem}.{}.svg", profile.name),
                bytes: svg.into_bytes(),
            });
        }
        for (e, ex) in network.excavations.iter().enumerate() {
            let on_it: Vec<_> = meetings
                .iter()
                .filter(|(k, _, _)| *k == e)
                .map(|(_, p, m)| (*p, m))
                .collect();
            files.push(OutputFile {
                name: format!("{stem}.{}.wallmap.svg", ex.name),
                bytes: svg::wallmap::wallmap_svg(network, e, &on_it).into_bytes(),
            });
        }
    }
    files.extend(exchange_files(built, stem, formats, &sections)?);
    if wants(Format::Html) {
        files.push(viewer(built, stem, &files, &sections)?);
    }
    if wants(Format::Manifest) {
        let rows = crossings::crossings(network, &meetings);
        if !network.excavations.is_empty() {
            files.push(OutputFile {
                name: format!("{stem}.crossings.csv"),
                bytes: crossings::csv(&rows).into_bytes(),
            });
        }
        let manifest = manifest::manifest(
            network,
            &built.profiles,
            &sections,
            &rows,
            &files,
            &built.inputs,
        );
        files.push(OutputFile {
            name: format!("{stem}.manifest.ron"),
            bytes: manifest.into_bytes(),
        });
    }
    Ok(files)
}

/// The viewer page: the glb and SVGs already made, else made for it.
fn viewer(
    built: &Built,
    stem: &str,
    files: &[OutputFile],
    sections: &[Vec<Section>],
) -> Result<OutputFile, EmitError> {
    let network = &built.network;
    let made = |name: String| files.iter().find(|f| f.name == name).map(|f| &f.bytes);
    let glb = match made(format!("{stem}.glb")) {
        Some(bytes) => bytes.clone(),
        None => gltf::glb(network)?,
    };
    let svgs: Vec<(&str, String)> = built
        .profiles
        .iter()
        .zip(sections)
        .map(|(profile, cut)| {
            let svg = match made(format!("{stem}.{}.svg", profile.name)) {
                Some(bytes) => String::from_utf8_lossy(bytes).into_owned(),
                None => svg::profile_svg_of(network, profile, cut, &svg::SvgOptions::default()),
            };
            (profile.name.as_str(), svg)
        })
        .collect();
    let svgs: Vec<(&str, &str)> = svgs.iter().map(|(n, s)| (*n, s.as_str())).collect();
    let title = network.info.name.as_deref().unwrap_or(stem);
    Ok(OutputFile {
        name: format!("{stem}.html"),
        bytes: html::html(title, &glb, &svgs, &html::cards(network)).into_bytes(),
    })
}

/// The TSurf, VTK, OBJ (+ MTL) and DXF files among `formats`, in that order,
/// written in parallel from one [`export::view`] of the network.
fn exchange_files(
    built: &Built,
    stem: &str,
    formats: &[Format],
    sections: &[Vec<Section>],
) -> Result<Vec<OutputFile>, EmitError> {
    use rayon::prelude::*;
    let wanted: Vec<Format> = [Format::Ts, Format::Vtk, Format::Obj, Format::Dxf]
        .into_iter()
        .filter(|f| formats.contains(f))
        .collect();
    if wanted.is_empty() {
        return Ok(Vec::new());
    }
    let model = export::view(&built.network)?;
    let file = |name: String, text: String| OutputFile {
        name,
        bytes: text.into_bytes(),
    };
    let per_format: Vec<Vec<OutputFile>> = wanted
        .par_iter()
        .map(|f| match f {
            Format::Ts => vec![file(format!("{stem}.ts"), tsurf::tsurf(&model))],
            Format::Vtk => vec![file(format!("{stem}.vtk"), vtk::vtk(&model))],
            Format::Obj => {
                let mtl = format!("{stem}.mtl");
                vec![
                    file(format!("{stem}.obj"), obj::obj(&model, &mtl)),
                    file(mtl, obj::mtl(&model)),
                ]
            }
            _ => vec![file(
                format!("{stem}.dxf"),
                dxf::dxf(&model, &built.profiles, sections),
            )],
        })
        .collect();
    Ok(per_format.into_iter().flatten().collect())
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
