//! The construction stage: the checked model turned into geometry, fault by
//! fault in construction order, and handed to the back ends as a
//! [`Network`](network::Network).
//!
//! Stages, one file each: the fault bodies (`bodies.rs`: surface, sampled
//! grid, body, clipped to the bounds), the consistency checks on those
//! bodies (`consistency.rs`), then the interactions ([`interact`]: abuts
//! and cuts, which take the bodies over as first parts), the parts clipped to the bounds, and the
//! assembly (`assemble.rs`: names, colours, warnings, relations), the
//! validity check on the parts as built (`validity.rs`: slivers dropped,
//! f32-safe meshes, overlaps, crossings confirmed), and last the fault
//! blocks ([`blocks`]: the region tree, read-only on the parts).

mod along;
mod assemble;
pub mod blocks;
mod bodies;
mod consistency;
mod extend;
mod failure;
pub mod interact;
mod kinematics;
pub mod named;
pub mod network;
pub mod output;
mod seal;
pub mod surface;
mod timings;
pub mod validity;

pub use timings::{StageEvent, StageWatcher, Timings};

use crate::check::Checked;
use crate::diag::{codes, Diagnostic};
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::section::ProfileSpec;
use crate::model::PerFault;
use bodies::FaultGeometry;
use network::Network;

/// What the construction takes as fixed; `default()` is what the CLI uses.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstructOptions {
    /// Vertices within this share of the model tolerance of a cutting
    /// zone's face are moved onto it.
    pub snap_fraction: f64,
    /// Most fault blocks the network is divided into (W0631 beyond).
    pub max_blocks: usize,
}

impl Default for ConstructOptions {
    fn default() -> Self {
        ConstructOptions {
            snap_fraction: 0.1,
            max_blocks: blocks::MAX_BLOCKS,
        }
    }
}

/// A built network with the warnings the geometry raised.
#[derive(Debug)]
pub struct Built {
    pub network: Network,
    /// The sections to draw, sorted by name.
    pub profiles: Vec<ProfileSpec>,
    pub warnings: Vec<Diagnostic>,
    /// The data files read and the fits made from them (for the manifest).
    pub inputs: crate::model::Inputs,
}

/// Constructs every fault of a checked model. Errors (a surface that cannot
/// be built) come back as diagnostics and nothing is built.
pub fn construct(checked: &Checked, options: &ConstructOptions) -> Result<Built, Vec<Diagnostic>> {
    construct_timed(checked, options, &mut Timings::default())
}

/// [`construct`], recording each stage's wall-clock time.
pub fn construct_timed(
    checked: &Checked,
    options: &ConstructOptions,
    timings: &mut Timings,
) -> Result<Built, Vec<Diagnostic>> {
    let bounds = checked.model().frame.bounds;
    let mut surfaces = timings.record("surfaces", || bodies::surfaces(checked))?;
    let extensions = timings.record("extend", || extend::extend_all(checked, &mut surfaces))?;
    let mut geometry = timings.record("bodies", || bodies::bodies(checked, &surfaces))?;
    if let Some(b) = &bounds {
        timings.record("clip", || bodies::clip_bodies(checked, b, &mut geometry))?;
    }
    let meshes: Vec<TriMesh> = geometry
        .iter_mut()
        .map(|g| std::mem::take(&mut g.body.mesh))
        .collect();
    let (consistency, interacted) =
        consistency_then_interactions(checked, options, &geometry, &surfaces, meshes, timings);
    let interacted = interacted?;
    let consistency = consistency?;
    let mut parts = interacted.parts;
    if let Some(b) = &bounds {
        timings.record("clip to bounds", || {
            bodies::clip_parts(checked, b, &geometry, &mut parts)
        })?;
    }
    let spacing: PerFault<f64> = {
        let mut s = PerFault::from_vec(vec![0.0; checked.model().faults.len()]);
        for g in &geometry {
            s[g.id] = validity::sample_spacing(&g.grid);
        }
        s
    };
    let grids: Vec<_> = geometry
        .iter_mut()
        .map(|g| std::mem::take(&mut g.grid))
        .collect();
    let geometry = geometry.into_iter().zip(parts).collect();
    let mut built = timings.record("assemble", || assemble::assemble(checked, geometry));
    let found = timings.record("validity", || {
        validity::check(
            checked,
            &mut built.network,
            &spacing,
            &consistency.crossings,
        )
    });
    let mut consistency = consistency.warnings;
    consistency.extend(
        found
            .iter()
            .filter(|d| d.code == codes::UNRELATED_CROSSING)
            .cloned(),
    );
    crate::diag::sort(&mut consistency);
    built.warnings.extend(consistency);
    built.warnings.extend(interacted.warnings);
    built.warnings.extend(
        found
            .into_iter()
            .filter(|d| d.code != codes::UNRELATED_CROSSING),
    );
    assemble::attach_measurements(&mut built, interacted.measured, interacted.abut_traces);
    assemble::attach_seals(&mut built, interacted.seals);
    for e in extensions {
        built.network.relations[e.relation.index()].extended = Some(e.length);
    }
    let input = blocks::Input {
        surfaces: &surfaces,
        grids: &grids,
        max_blocks: options.max_blocks,
        snap: options.snap_fraction * checked.model().frame.tolerance,
    };
    let (blocks, warnings) =
        timings.record("blocks", || blocks::blocks(checked, &built.network, &input));
    built.network.blocks = blocks;
    built.warnings.extend(warnings);
    Ok(built)
}

/// A stage's result, or the errors that stop the construction.
type Staged<T> = Result<T, Vec<Diagnostic>>;

/// The consistency checks on the bodies, then the interactions, which take
/// the bodies over as the faults' first parts. One after the other, not side
/// by side: side by side, the interactions had to copy every body they
/// change while the checks still read it, and the bodies and their parts
/// were held at once (the peak of a large build).
fn consistency_then_interactions(
    checked: &Checked,
    options: &ConstructOptions,
    geometry: &[FaultGeometry],
    surfaces: &[Surface],
    meshes: Vec<TriMesh>,
    timings: &mut Timings,
) -> (Staged<consistency::Findings>, Staged<interact::Interacted>) {
    let touched = bodies::touched(checked);
    let consistency = timings.record("consistency", || {
        consistency::check(checked, geometry, &meshes, &touched)
    });
    let interacted = timings.record("interact", || {
        let sources = interact::sources(checked, geometry, surfaces, &touched);
        let snap = options.snap_fraction * checked.model().frame.tolerance;
        interact::interact(checked, sources, meshes, snap)
    });
    (consistency, interacted)
}
