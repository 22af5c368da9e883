//! `<stem>.manifest.ron`: the review document of a build. What a reviewer
//! reads next to a diff of the source: the order, each part's size, each
//! relation as given, the fault blocks, what each profile shows, and the hash of every other
//! output. Numbers are rounded to the model tolerance so that changes below
//! it do not show up in a diff.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::crossings::Crossing;
use super::{OutputFile, StreamedFile};
use crate::construct::network::{Applied, AppliedRelation, Measurement, Network, Validity};
use crate::geometry::section::{ProfileSpec, Section, SectionPlane};
use crate::model::data::{FitReport, Inputs};

#[derive(Serialize)]
struct Manifest<'a> {
    model: Option<&'a str>,
    units: &'a str,
    crs: Option<&'a str>,
    origin: [f64; 3],
    tool: &'static str,
    order: Vec<&'a str>,
    parts: Vec<PartEntry<'a>>,
    relations: Vec<RelationEntry<'a>>,
    /// The faults sampled at a spacing; left out when none is.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sampling: Vec<SamplingEntry<'a>>,
    blocks: Vec<BlockEntry<'a>>,
    profiles: Vec<ProfileEntry>,
    /// Where fault zones meet excavations (`<stem>.crossings.csv`); left out
    /// of a model without excavations.
    #[serde(skip_serializing_if = "<[Crossing]>::is_empty")]
    crossings: &'a [Crossing],
    files: Vec<FileEntry<'a>>,
    /// The final validity check (docs/validity.md); absent for a network
    /// that did not go through it.
    #[serde(skip_serializing_if = "Option::is_none")]
    validity: Option<ValidityEntry<'a>>,
    /// The data files read (their SHA-256) and each fit; absent for a model
    /// without data.
    #[serde(skip_serializing_if = "Option::is_none")]
    inputs: Option<InputsEntry>,
}

/// [`Validity`], rounded.
#[derive(Serialize)]
struct ValidityEntry<'a> {
    /// Pairs of closed parts of different faults whose boxes meet.
    pairs_checked: usize,
    /// Those that overlap by more than the tolerance (each a warning).
    overlapping: Vec<OverlapEntry<'a>>,
    /// Parts with thickness that are closed 2-manifolds in f32.
    closed_in_f32: usize,
    open_in_f32: Vec<&'a str>,
    /// Slivers left out of every output.
    dropped: Vec<DroppedEntry<'a>>,
}

#[derive(Serialize)]
struct OverlapEntry<'a> {
    a: &'a str,
    b: &'a str,
    volume: f64,
    depth: f64,
    contact_area: f64,
    at: [f64; 3],
}

#[derive(Serialize)]
struct DroppedEntry<'a> {
    name: &'a str,
    volume: f64,
    floor: f64,
}

/// [`Inputs`]: what `build --check` compares to notice a changed data file.
#[derive(Serialize, Deserialize)]
struct InputsEntry {
    files: Vec<InputFileEntry>,
    #[serde(default)]
    fits: Vec<FitEntry>,
}

#[derive(Serialize, Deserialize)]
struct InputFileEntry {
    path: String,
    sha256: String,
}

/// [`FitReport`], rounded.
#[derive(Serialize, Deserialize)]
struct FitEntry {
    fault: String,
    /// `points`, `sticks`, `tsurf`, `trace` or `strokes`.
    source: String,
    file: Option<String>,
    object: Option<String>,
    points: usize,
    net: (usize, usize),
    degree: (usize, usize),
    sigma: Option<f64>,
    /// `full` (the whole parameter rectangle) or `hull` (the data's outline
    /// grown by `margin`).
    #[serde(default)]
    extent: String,
    #[serde(default)]
    margin: Option<f64>,
    /// `plane` or `depth`: how the points got their first parameters.
    #[serde(default)]
    parameters: String,
    smoothing: f64,
    rms: f64,
    largest: f64,
    largest_at: [f64; 3],
    largest_line: Option<usize>,
    /// The points the robust fit ignored (absent when none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    outliers: Option<OutliersEntry>,
}

/// [`crate::model::data::OutlierReport`], rounded.
#[derive(Serialize, Deserialize)]
struct OutliersEntry {
    count: usize,
    largest: f64,
    largest_at: [f64; 3],
    largest_line: Option<usize>,
}

#[derive(Serialize)]
struct PartEntry<'a> {
    name: &'a str,
    fault: &'a str,
    /// The fault's `label`, when it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<&'a str>,
    /// The side of each fault that cut it, in construction order.
    sides: Vec<String>,
    triangles: usize,
    vertices: usize,
    area: f64,
    /// `None` for an open surface (thickness 0).
    volume: Option<f64>,
    bbox: ([f64; 3], [f64; 3]),
}

/// A fault block (docs/blocks.md): its sides, the faults that end inside
/// it, its volume and box.
#[derive(Serialize)]
struct BlockEntry<'a> {
    name: &'a str,
    /// The side of each fault that divided it, in construction order.
    sides: Vec<String>,
    /// Faults that enter the block but end inside it, in construction order.
    inside: Vec<&'a str>,
    volume: f64,
    bbox: ([f64; 3], [f64; 3]),
}

/// A relation as applied: the mode and slip after the defaults of docs/language.md,
/// and the cut stage's measurements for a cut.
#[derive(Serialize)]
struct RelationEntry<'a> {
    younger: &'a str,
    older: &'a str,
    /// `cuts`, `abuts` or `after`.
    kind: &'static str,
    /// `small` or `large` for a cut.
    mode: Option<&'static str>,
    slip: Option<[f64; 3]>,
    measured: Option<MeasurementEntry>,
    /// The junction the cut or abut made, on the finished network.
    seal: Option<SealEntry>,
    /// Where the two faults meet as built, in the order the other outputs
    /// write them.
    lines: Vec<LineEntry>,
    /// `abuts ... extend`: the largest length added to the younger fault
    /// (to the older one's mid-surface); left out for other relations.
    #[serde(skip_serializing_if = "Option::is_none")]
    extended: Option<f64>,
}

/// A fault sampled at a spacing (`resolution 250 m;`): the counts chosen.
#[derive(Serialize)]
struct SamplingEntry<'a> {
    fault: &'a str,
    spacing: f64,
    samples: (u32, u32),
}

/// [`Seal`](crate::construct::network::Seal), rounded.
#[derive(Serialize)]
struct SealEntry {
    gap: f64,
    at: [f64; 3],
    points: usize,
}

/// One intersection line: which wall of a displacing cut (`fw`, `hw`, or
/// none), its number of points and its length, rounded.
#[derive(Serialize)]
struct LineEntry {
    wall: Option<&'static str>,
    points: usize,
    length: f64,
}

/// [`Measurement`], rounded, its mode as the keyword.
#[derive(Serialize)]
struct MeasurementEntry {
    mode: &'static str,
    projected_slip: [f64; 3],
    intersection_length: f64,
    on_surface_deviation: f64,
    offset: Option<f64>,
    expected_offset: Option<f64>,
}

#[derive(Serialize)]
struct ProfileEntry {
    name: String,
    /// `elevation 135` or `section (x0, y0) to (x1, y1)`, then
    /// `; exaggeration 2` for a section drawn with one.
    plane: String,
    faults: Vec<ProfileFault>,
}

#[derive(Serialize)]
struct ProfileFault {
    fault: String,
    polygons: usize,
    polylines: usize,
}

#[derive(Serialize)]
struct FileEntry<'a> {
    name: &'a str,
    sha256: String,
}

/// The manifest of a build whose other outputs are `streamed` (hashed as they
/// were written; they come first) and `files`; `sections` holds,
/// per profile, the section of every part in part order; `crossings` the
/// rows of the crossings report.
pub fn manifest(
    network: &Network,
    profiles: &[ProfileSpec],
    sections: &[Vec<Section>],
    crossings: &[Crossing],
    streamed: &[StreamedFile],
    files: &[OutputFile],
    inputs: &Inputs,
) -> String {
    let r = Rounder::new(network.info.tolerance);
    let parts = network
        .parts
        .iter()
        .map(|p| {
            let (lo, hi) = p.mesh.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
            PartEntry {
                name: &p.name,
                fault: network.fault_name(p.fault),
                label: network.faults[p.fault].label.as_deref(),
                sides: network.side_names(p),
                triangles: p.mesh.triangles.len(),
                vertices: p.mesh.positions.len(),
                area: r.round(p.mesh.area()),
                volume: (p.thickness > 0.0).then(|| r.round(p.mesh.volume())),
                bbox: (r.point(lo), r.point(hi)),
            }
        })
        .collect();
    let relations = network
        .relations
        .iter()
        .map(|rel| relation_entry(network, rel, &r))
        .collect();
    let blocks = network
        .blocks
        .blocks
        .iter()
        .map(|b| {
            let (lo, hi) = b.mesh.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
            BlockEntry {
                name: &b.name,
                sides: b
                    .sides
                    .iter()
                    .map(|&(f, s)| format!("{}:{}", network.fault_name(f), s.short()))
                    .collect(),
                inside: b.inside.iter().map(|&f| network.fault_name(f)).collect(),
                volume: r.round(b.mesh.volume()),
                bbox: (r.point(lo), r.point(hi)),
            }
        })
        .collect();
    let profiles = profiles
        .iter()
        .zip(sections)
        .map(|(p, s)| profile_entry(network, p, s, &r))
        .collect();
    // One file's SHA-256 is sequential (SHA-NI where the CPU has it, through
    // `sha2`'s runtime detection); the files are hashed in parallel.
    let held: Vec<FileEntry> = files
        .par_iter()
        .map(|f| FileEntry {
            name: &f.name,
            sha256: hex(&Sha256::digest(&f.bytes)),
        })
        .collect();
    let files = streamed
        .iter()
        .map(|f| FileEntry {
            name: &f.name,
            sha256: hex(&f.sha256),
        })
        .chain(held)
        .collect();
    let m = Manifest {
        model: network.info.name.as_deref(),
        units: network.info.units.symbol(),
        crs: network.info.crs.as_deref(),
        origin: r.point(network.info.origin),
        tool: concat!("faultline ", env!("CARGO_PKG_VERSION")),
        order: network.order_names(),
        parts,
        relations,
        sampling: network
            .faults
            .iter()
            .filter_map(|(_, f)| {
                f.sampling.map(|(spacing, samples)| SamplingEntry {
                    fault: &f.name,
                    spacing,
                    samples,
                })
            })
            .collect(),
        blocks,
        profiles,
        crossings,
        files,
        validity: network.validity.as_ref().map(|v| validity_entry(v, &r)),
        inputs: inputs_entry(inputs, &r),
    };
    let config = ron::ser::PrettyConfig::new().indentor("    ".to_string());
    let mut text = ron::ser::to_string_pretty(&m, config).expect("a manifest always serialises");
    text.push('\n');
    text
}

fn validity_entry<'a>(v: &'a Validity, r: &Rounder) -> ValidityEntry<'a> {
    ValidityEntry {
        pairs_checked: v.pairs_checked,
        overlapping: v
            .overlapping
            .iter()
            .map(|o| OverlapEntry {
                a: &o.a,
                b: &o.b,
                volume: r.round(o.volume),
                depth: r.round(o.depth),
                contact_area: r.round(o.contact_area),
                at: r.point(o.at),
            })
            .collect(),
        closed_in_f32: v.closed_in_f32,
        open_in_f32: v.open_in_f32.iter().map(String::as_str).collect(),
        dropped: v
            .dropped
            .iter()
            .map(|d| DroppedEntry {
                name: &d.name,
                volume: r.round(d.volume),
                floor: r.round(d.floor),
            })
            .collect(),
    }
}

fn inputs_entry(inputs: &Inputs, r: &Rounder) -> Option<InputsEntry> {
    if inputs.files.is_empty() && inputs.fits.is_empty() {
        return None;
    }
    let files = inputs
        .files
        .iter()
        .map(|f| InputFileEntry {
            path: f.path.clone(),
            sha256: f.sha256.clone(),
        })
        .collect();
    let fits = inputs.fits.iter().map(|f| fit_entry(f, r)).collect();
    Some(InputsEntry { files, fits })
}

fn fit_entry(f: &FitReport, r: &Rounder) -> FitEntry {
    FitEntry {
        fault: f.fault.clone(),
        source: f.source.to_string(),
        file: f.file.clone(),
        object: f.object.clone(),
        points: f.points,
        net: f.net,
        degree: f.degree,
        sigma: f.sigma.map(|s| r.round(s)),
        extent: if f.margin.is_some() { "hull" } else { "full" }.to_string(),
        margin: f.margin.map(|m| r.round(m)),
        parameters: f.parameters.to_string(),
        // A ratio, not a length: six significant digits.
        smoothing: format!("{:.5e}", f.smoothing)
            .parse()
            .unwrap_or(f.smoothing),
        rms: r.round(f.rms),
        largest: r.round(f.largest),
        largest_at: r.point(f.largest_at),
        largest_line: f.largest_line,
        outliers: f.outliers.as_ref().map(|o| OutliersEntry {
            count: o.count,
            largest: r.round(o.largest),
            largest_at: r.point(o.largest_at),
            largest_line: o.largest_line,
        }),
    }
}

/// The data files (path, SHA-256) a manifest records, to tell which input of
/// a build changed (`build --check`). `None` when the text is not a manifest;
/// empty for one without data.
pub fn input_hashes(manifest: &str) -> Option<Vec<(String, String)>> {
    #[derive(Deserialize)]
    struct Read {
        #[serde(default)]
        inputs: Option<InputsEntry>,
    }
    let read: Read = ron::from_str(manifest).ok()?;
    Some(
        read.inputs
            .map(|i| i.files.into_iter().map(|f| (f.path, f.sha256)).collect())
            .unwrap_or_default(),
    )
}

fn relation_entry<'a>(
    network: &'a Network,
    rel: &AppliedRelation,
    r: &Rounder,
) -> RelationEntry<'a> {
    let (mode, slip, measured) = match &rel.kind {
        Applied::Cuts {
            mode,
            slip,
            measured,
        } => (
            Some(mode.keyword()),
            Some(r.point(*slip)),
            measured.as_ref().map(|m| measurement_entry(m, r)),
        ),
        Applied::Abuts | Applied::After => (None, None, None),
    };
    RelationEntry {
        younger: network.fault_name(rel.younger),
        older: network.fault_name(rel.older),
        kind: rel.kind.verb(),
        mode,
        slip,
        measured,
        extended: rel.extended.map(|e| r.round(e)),
        seal: rel.seal.as_ref().map(|s| SealEntry {
            gap: r.round(s.gap),
            at: r.point(s.at),
            points: s.points,
        }),
        lines: rel
            .lines
            .iter()
            .map(|l| LineEntry {
                wall: l.wall.map(|s| s.short()),
                points: l.points.len(),
                length: r.round(l.length()),
            })
            .collect(),
    }
}

fn measurement_entry(m: &Measurement, r: &Rounder) -> MeasurementEntry {
    MeasurementEntry {
        mode: m.mode.keyword(),
        projected_slip: r.point(m.projected_slip),
        intersection_length: r.round(m.intersection_length),
        on_surface_deviation: r.round(m.on_surface_deviation),
        offset: m.offset.map(|x| r.round(x)),
        expected_offset: m.expected_offset.map(|x| r.round(x)),
    }
}

fn profile_entry(
    network: &Network,
    p: &ProfileSpec,
    sections: &[Section],
    r: &Rounder,
) -> ProfileEntry {
    let mut plane = match &p.kind {
        SectionPlane::Elevation(z) => format!("elevation {}", r.round(*z)),
        SectionPlane::Vertical { from, to } => format!(
            "section ({}, {}) to ({}, {})",
            r.round(from[0]),
            r.round(from[1]),
            r.round(to[0]),
            r.round(to[1])
        ),
    };
    if p.exaggeration != 1.0 {
        plane.push_str(&format!("; exaggeration {}", p.exaggeration));
    }
    let mut faults: Vec<ProfileFault> = Vec::new();
    for &fault in &network.order {
        let (mut polygons, mut polylines) = (0, 0);
        for (_, s) in network
            .parts
            .iter()
            .zip(sections)
            .filter(|(q, _)| q.fault == fault)
        {
            polygons += s.polygons.len();
            polylines += s.polylines.len();
        }
        if polygons + polylines > 0 {
            faults.push(ProfileFault {
                fault: network.fault_name(fault).to_string(),
                polygons,
                polylines,
            });
        }
    }
    ProfileEntry {
        name: p.name.clone(),
        plane,
        faults,
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Rounds to the decimals the tolerance resolves (0.001 -> 3 decimals), via
/// decimal text so that the printed value is exactly the rounded one. Public
/// so that other review outputs (`faultline diff`) round as the manifest does.
#[derive(Clone, Copy, Debug)]
pub struct Rounder {
    decimals: usize,
}

impl Rounder {
    /// The rounding that `tolerance` resolves (3 decimals if it is not finite).
    pub fn new(tolerance: f64) -> Self {
        let d = (-tolerance.log10()).ceil();
        Rounder {
            decimals: if d.is_finite() {
                d.clamp(0.0, 12.0) as usize
            } else {
                3
            },
        }
    }

    /// `x` rounded, with -0 written as 0.
    pub fn round(&self, x: f64) -> f64 {
        let v: f64 = format!("{x:.*}", self.decimals).parse().unwrap_or(x);
        if v == 0.0 {
            0.0
        } else {
            v
        }
    }

    /// Each coordinate rounded.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        p.map(|c| self.round(c))
    }
}

/// The file names a manifest lists under `files` (the outputs its build
/// wrote besides itself), in its order; `None` if `text` is not a manifest.
/// What a later build in the same directory reads to find the outputs it no
/// longer writes.
pub fn listed_files(text: &str) -> Option<Vec<String>> {
    #[derive(serde::Deserialize)]
    struct Listed {
        files: Vec<Listing>,
    }
    #[derive(serde::Deserialize)]
    struct Listing {
        name: String,
    }
    let listed: Listed = ron::from_str(text).ok()?;
    Some(listed.files.into_iter().map(|f| f.name).collect())
}
