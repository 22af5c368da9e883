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

use std::io::{self, Write};

use sha2::{Digest, Sha256};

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

/// An output written where it goes as it was made, not held (the glb of
/// [`outputs_streaming`]): its name inside the output directory, its length
/// and its SHA-256, computed while it was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StreamedFile {
    pub name: String,
    pub len: u64,
    pub sha256: [u8; 32],
}

/// Where [`outputs_streaming`] sends a file it does not hold: called with the
/// file's name and a writer of its bytes, which it calls once with where
/// the bytes go.
pub type Sink<'s> =
    dyn FnMut(&str, &mut dyn FnMut(&mut dyn Write) -> io::Result<()>) -> io::Result<()> + 's;

/// A build's outputs: those streamed to a [`Sink`], then those held, each
/// list in [`Format`]'s order (a streamed file comes before every held one).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Outputs {
    pub streamed: Vec<StreamedFile>,
    pub files: Vec<OutputFile>,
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
    /// A streamed file could not be written: its name and why.
    Write {
        file: String,
        message: String,
    },
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::Gltf(e) => e.fmt(f),
            EmitError::Export(e) => e.fmt(f),
            EmitError::Write { file, message } => write!(f, "cannot write {file}: {message}"),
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
    Ok(outputs_made(built, stem, format, formats, None)?.files)
}

/// [`outputs_of`], but the `.glb` (or the `.gltf` and its `.bin`) is written
/// to `sink` as it is made, with its SHA-256 computed on the way for the
/// manifest, instead of being held: the same bytes, without a buffer the
/// size of the parts in f32 beside them. (With `html` among `formats` the
/// glb is held, since the viewer page embeds it.)
pub fn outputs_streaming(
    built: &Built,
    stem: &str,
    format: SceneFormat,
    formats: &[Format],
    sink: &mut Sink<'_>,
) -> Result<Outputs, EmitError> {
    outputs_made(built, stem, format, formats, Some(sink))
}

fn outputs_made(
    built: &Built,
    stem: &str,
    format: SceneFormat,
    formats: &[Format],
    sink: Option<&mut Sink<'_>>,
) -> Result<Outputs, EmitError> {
    let network = &built.network;
    let wants = |f: Format| formats.contains(&f);
    let mut files = Vec::new();
    let mut streamed = Vec::new();
    match format {
        _ if !wants(Format::Glb) => {}
        SceneFormat::Glb => match sink {
            Some(sink) if !wants(Format::Html) => {
                let name = format!("{stem}.glb");
                streamed.push(stream_glb(network, name, sink)?);
            }
            _ => files.push(OutputFile {
                name: format!("{stem}.glb"),
                bytes: gltf::glb(network)?,
            }),
        },
        SceneFormat::GltfSeparate => match sink {
            // Both streamed, so that the manifest lists them in order.
            Some(sink) => {
                let bin = format!("{stem}.bin");
                let (json, stream) = gltf::gltf_separate_stream(network, &bin)?;
                let json = json.into_bytes();
                let name = format!("{stem}.gltf");
                let len = json.len() as u64;
                streamed.push(stream_file(sink, name, len, &|w| w.write_all(&json))?);
                streamed.push(stream_file(sink, bin, stream.len(), &|w| {
                    stream.write_to(w)
                })?);
            }
            None => {
                let bin = format!("{stem}.bin");
                let (json, bytes) = gltf::gltf_separate(network, &bin)?;
                files.push(OutputFile {
                    name: format!("{stem}.gltf"),
                    bytes: json.into_bytes(),
                });
                files.push(OutputFile { name: bin, bytes });
            }
        },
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
            &streamed,
            &files,
            &built.inputs,
        );
        files.push(OutputFile {
            name: format!("{stem}.manifest.ron"),
            bytes: manifest.into_bytes(),
        });
    }
    Ok(Outputs { streamed, files })
}

/// The network's `.glb` written to `sink` as `name`, hashed on the way.
fn stream_glb(
    network: &Network,
    name: String,
    sink: &mut Sink<'_>,
) -> Result<StreamedFile, EmitError> {
    let glb = gltf::glb_stream(network)?;
    stream_file(sink, name, glb.len(), &|w| glb.write_to(w))
}

/// The file `name` of `len` bytes, which `bytes` writes, sent to `sink` and
/// hashed on the way.
fn stream_file(
    sink: &mut Sink<'_>,
    name: String,
    len: u64,
    bytes: &dyn Fn(&mut dyn Write) -> io::Result<()>,
) -> Result<StreamedFile, EmitError> {
    let mut sha256 = None;
    sink(&name, &mut |w: &mut dyn Write| {
        let mut hashing = Hashing {
            to: w,
            sha: Sha256::new(),
        };
        bytes(&mut hashing)?;
        sha256 = Some(hashing.sha.finalize().into());
        Ok(())
    })
    .map_err(|e| EmitError::Write {
        file: name.clone(),
        message: e.to_string(),
    })?;
    let sha256 = sha256.ok_or_else(|| EmitError::Write {
        file: name.clone(),
        message: "the sink wrote nothing".into(),
    })?;
    Ok(StreamedFile { name, len, sha256 })
}

/// A writer that hashes what it passes on.
struct Hashing<'w> {
    to: &'w mut dyn Write,
    sha: Sha256,
}

impl Write for Hashing<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.to.write(buf)?;
        self.sha.update(&buf[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.to.flush()
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn built(source: &str) -> Built {
        let (checked, diags) = crate::check(source);
        let checked = checked.unwrap_or_else(|| panic!("{diags:?}"));
        crate::construct::construct(&checked, &Default::default()).expect("it builds")
    }

    /// Files by name and bytes, as a sink received them.
    type Received = Vec<(String, Vec<u8>)>;

    /// A sink that keeps what is streamed to it.
    fn streamed_into(built: &Built, formats: &[Format]) -> (Result<Outputs, EmitError>, Received) {
        let mut got = Vec::new();
        let mut sink = |name: &str, write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>| {
            let mut bytes = Vec::new();
            write(&mut bytes)?;
            got.push((name.to_string(), bytes));
            Ok(())
        };
        let out = outputs_streaming(built, "m", SceneFormat::Glb, formats, &mut sink);
        (out, got)
    }

    #[test]
    fn streaming_the_glb_writes_the_same_files_and_the_same_manifest() {
        let b = built(include_str!("../../examples/figure4.fault"));
        let held = outputs_of(&b, "m", SceneFormat::Glb, &Format::DEFAULT).unwrap();
        let (out, got) = streamed_into(&b, &Format::DEFAULT);
        let out = out.unwrap();
        assert_eq!(out.streamed.len(), 1);
        let s = &out.streamed[0];
        assert_eq!((s.name.as_str(), got.len()), ("m.glb", 1));
        assert_eq!(got[0].0, "m.glb");
        // The streamed bytes are the held glb, and the hash the manifest
        // records (computed while writing) is theirs.
        assert!(got[0].1 == held[0].bytes);
        assert_eq!(s.len, held[0].bytes.len() as u64);
        assert_eq!(s.sha256, <[u8; 32]>::from(Sha256::digest(&got[0].1)));
        // Everything else, the manifest included, is the same bytes.
        assert_eq!(out.files, held[1..]);
    }

    #[test]
    fn a_streamed_gltf_and_bin_are_the_held_ones_and_keep_their_order() {
        let b = built(include_str!("../../examples/figure4.fault"));
        let held = outputs_of(&b, "m", SceneFormat::GltfSeparate, &Format::DEFAULT).unwrap();
        let mut got = Vec::new();
        let mut sink = |name: &str, write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>| {
            let mut bytes = Vec::new();
            write(&mut bytes)?;
            got.push(OutputFile {
                name: name.to_string(),
                bytes,
            });
            Ok(())
        };
        let out = outputs_streaming(
            &b,
            "m",
            SceneFormat::GltfSeparate,
            &Format::DEFAULT,
            &mut sink,
        )
        .unwrap();
        assert_eq!(got, held[..2]);
        assert_eq!(
            (got[0].name.as_str(), got[1].name.as_str()),
            ("m.gltf", "m.bin")
        );
        for (s, g) in out.streamed.iter().zip(&got) {
            assert_eq!(s.len, g.bytes.len() as u64);
        }
        // The manifest (last) lists and hashes them as the held build does.
        assert_eq!(out.files, held[2..]);
    }

    #[test]
    fn the_viewer_keeps_the_glb_it_embeds() {
        let b = built(include_str!("../../examples/figure4.fault"));
        let formats = [Format::Glb, Format::Html];
        let held = outputs_of(&b, "m", SceneFormat::Glb, &formats).unwrap();
        let (out, got) = streamed_into(&b, &formats);
        let out = out.unwrap();
        assert!(out.streamed.is_empty() && got.is_empty());
        assert_eq!(out.files, held);
    }

    #[test]
    fn a_sink_that_cannot_write_is_an_error_naming_the_file() {
        let b = built(include_str!("../../examples/figure4.fault"));
        let mut sink = |_: &str, _: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>| {
            Err(io::Error::other("no space left"))
        };
        let e = outputs_streaming(&b, "m", SceneFormat::Glb, &Format::DEFAULT, &mut sink);
        assert_eq!(
            e,
            Err(EmitError::Write {
                file: "m.glb".into(),
                message: "no space left".into()
            })
        );
    }
}
