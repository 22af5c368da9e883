//! The built network: the typed IR the back ends (glTF, SVG, manifest) read.
//! It holds no spans and no syntax: faults by [`FaultId`], sides and modes as
//! model types, and names only where an output writes them
//! ([`Network::fault_name`], [`Part::name`]).

use super::blocks::Blocks;
use crate::geometry::excavation::Solid;
use crate::geometry::mesh::TriMesh;
use crate::model::{CutMode, ExcavationKind, FaultId, PerFault, Side, Units};

/// Model-wide facts the outputs carry.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub name: Option<String>,
    pub units: Units,
    pub crs: Option<String>,
    /// The glb's positions are measured from here: the model's `origin`, else
    /// the bounds' centre, rounded ([`crate::geometry::precision::default_origin`]).
    pub origin: [f64; 3],
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
}

/// What the outputs say of a fault as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultInfo {
    pub name: String,
    /// The display name for people (`label "...";`), shown beside the name
    /// in the SVG legend, the glTF node extras and the manifest.
    pub label: Option<String>,
    /// Fault-zone width; 0 is a bare surface.
    pub thickness: f64,
    /// sRGB colour, 0..=1 per channel: the fault's own, else the palette's
    /// colour for its place in construction order.
    pub color: [f64; 3],
    /// For a fault sampled at a spacing (`resolution 250 m;`): the spacing
    /// and the counts along u and v chosen from it.
    pub sampling: Option<(f64, (u32, u32))>,
}

/// One closed body (or open surface, for thickness 0) of a fault.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Stable, meaningful name, what every output calls the part: the
    /// fault, then the sides it lies on ([`part_name`]).
    pub name: String,
    pub fault: FaultId,
    /// For each fault that cut this one, in construction order, the side
    /// the part lies on.
    pub sides: Vec<(FaultId, Side)>,
    /// sRGB colour, 0..=1 per channel.
    pub color: [f64; 3],
    pub thickness: f64,
    pub mesh: TriMesh,
}

/// A cavern or tunnel as the outputs draw and report it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcavationInfo {
    pub name: String,
    pub label: Option<String>,
    pub kind: ExcavationKind,
    /// sRGB colour, 0..=1 per channel: its own, else [`EXCAVATION_COLOR`].
    pub color: [f64; 3],
    pub solid: Solid,
}

/// The colour of an excavation that gives none: near-black, as plans draw
/// the outlines of openings, apart from every palette colour of the faults.
pub const EXCAVATION_COLOR: [f64; 3] = [0.2, 0.2, 0.2];

/// A relation as the construction applied it, indexed like the model's
/// relations (by [`RelationId`](crate::model::RelationId)).
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedRelation {
    pub younger: FaultId,
    pub older: FaultId,
    pub kind: Applied,
    /// How well the faces this cut or abut made still lie on the fault they
    /// end on once the whole network is built; `None` for `after`, or when
    /// the relation left no face inside the bounds.
    pub seal: Option<Seal>,
    /// Where the two faults meet as built (cuts and abuts; none for
    /// `after`, or when they do not meet inside the bounds).
    pub lines: Vec<TraceLine>,
    /// For `abuts ... extend`: the largest length the younger fault was
    /// extended by to meet the older one's mid-surface (0 when it already
    /// crossed it).
    pub extended: Option<f64>,
}

/// The junction a cut or abut made, measured on the finished network: its
/// border points (moved with their part by every later cut) against the
/// final parts of the fault they end on.
#[derive(Clone, Debug, PartialEq)]
pub struct Seal {
    /// The largest distance of a border point from those parts (a sealed
    /// junction measures the meshes' sag, an opened one the displacement
    /// that opened it).
    pub gap: f64,
    /// Where the gap is largest.
    pub at: [f64; 3],
    /// Border points measured (those inside the bounds).
    pub points: usize,
}

/// One intersection line of a relation: a polyline in model coordinates
/// where the older fault's mid-surface meets the younger's (for a cut) or
/// the younger's meets the older's (for an abut), inside the bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceLine {
    /// For a cut that displaces the older fault: the footwall trace, or the
    /// hanging-wall trace (the footwall one moved by the projected slip).
    /// `None` where the faults meet undisplaced (an abut, a cut without
    /// slip, a slit).
    pub wall: Option<Side>,
    /// Two or more points; a closed loop repeats its first point last.
    pub points: Vec<[f64; 3]>,
}

impl TraceLine {
    pub fn length(&self) -> f64 {
        crate::geometry::polyline::length(&self.points)
    }
}

impl AppliedRelation {
    /// What the cut stage measured, for a cut.
    pub fn measured(&self) -> Option<&Measurement> {
        match &self.kind {
            Applied::Cuts { measured, .. } => measured.as_ref(),
            Applied::Abuts | Applied::After => None,
        }
    }
}

/// What a relation did, after the language's defaults (docs/language.md).
#[derive(Clone, Debug, PartialEq)]
pub enum Applied {
    Cuts {
        /// As given, else small when |slip| <= the younger fault's thickness.
        mode: CutMode,
        /// The relation's, else the younger fault's, else zero.
        slip: [f64; 3],
        /// What the cut stage measured, once it has run.
        measured: Option<Measurement>,
    },
    Abuts,
    After,
}

impl Applied {
    /// The verb as written in the DSL.
    pub fn verb(&self) -> &'static str {
        match self {
            Applied::Cuts { .. } => "cuts",
            Applied::Abuts => "abuts",
            Applied::After => "after",
        }
    }
}

/// What the cut stage measured of one `cuts` relation.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// The mode applied: as the relation says, except that a cut by a fault
    /// that ends inside the older one is small (a slit).
    pub mode: CutMode,
    /// The slip without its component normal to the cutting fault (its
    /// area-weighted mean normal): the displacement of its hanging-wall block.
    pub projected_slip: [f64; 3],
    /// Length of the older fault's mid-surface trace on the younger's, inside
    /// the bounds.
    pub intersection_length: f64,
    /// Largest distance of a cut border vertex from the face of the cutting
    /// zone it should lie on (On-To-Surface).
    pub on_surface_deviation: f64,
    /// Separation of the hanging-wall and footwall traces on the cutting
    /// fault, across the trace (median; at the faces for a large cut, at the
    /// drag's reach for a small one). `None` if a trace is missing.
    pub offset: Option<f64>,
    /// What the offset should be: the projected slip's component across the
    /// footwall trace (Vector-Link).
    pub expected_offset: Option<f64>,
    /// The older fault's mid-surface trace on the younger's, where it lies
    /// on the younger fault proper, inside the bounds: loose segments, one
    /// per grid cell (joined into [`AppliedRelation::lines`] later).
    pub trace: Vec<[[f64; 3]; 2]>,
}

/// The result of a construction, parts in construction order.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    pub info: ModelInfo,
    /// Indexed by the model's fault ids (name order).
    pub faults: PerFault<FaultInfo>,
    /// The faults in construction order.
    pub order: Vec<FaultId>,
    pub parts: Vec<Part>,
    /// In the model's (younger, older) order.
    pub relations: Vec<AppliedRelation>,
    /// What the final validity check measured on the parts; `None` for a
    /// network that did not go through the construction's check.
    pub validity: Option<Validity>,
    /// Caverns and tunnels, by name.
    pub excavations: Vec<ExcavationInfo>,
    /// The fault blocks (the region tree), once the blocks stage has run.
    pub blocks: Blocks,
}

/// The final validity check of a built network (docs/validity.md).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Validity {
    /// Pairs of closed parts of different faults whose boxes meet: those
    /// measured.
    pub pairs_checked: usize,
    /// Pairs that overlap by more than the tolerance, largest volume first.
    pub overlapping: Vec<PartOverlap>,
    /// Parts with thickness that are closed 2-manifolds with f32 positions.
    pub closed_in_f32: usize,
    /// Parts with thickness that are not (by name), after the f32 repair.
    pub open_in_f32: Vec<String>,
    /// Parts below the sliver floor, dropped from the output.
    pub dropped: Vec<DroppedPart>,
}

/// Two parts of different faults that run into each other.
#[derive(Clone, Debug, PartialEq)]
pub struct PartOverlap {
    pub a: String,
    pub b: String,
    pub volume: f64,
    /// How far one's surface reaches into the other.
    pub depth: f64,
    pub contact_area: f64,
    /// The deepest point found.
    pub at: [f64; 3],
}

/// A sliver part the construction dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct DroppedPart {
    pub name: String,
    pub volume: f64,
    /// The floor it fell below.
    pub floor: f64,
}

impl Network {
    /// A network without relations, of `faults` (indexed by id) constructed
    /// in `order`: what back-end tests and tools that make parts themselves
    /// start from.
    pub fn new(info: ModelInfo, faults: Vec<FaultInfo>, order: Vec<FaultId>) -> Network {
        Network {
            info,
            faults: PerFault::from_vec(faults),
            order,
            parts: Vec::new(),
            relations: Vec::new(),
            validity: None,
            excavations: Vec::new(),
            blocks: Blocks::default(),
        }
    }

    pub fn fault_name(&self, id: FaultId) -> &str {
        &self.faults[id].name
    }

    /// A relation as written in the DSL: `f2 cuts f1`.
    pub fn relation_name(&self, r: &AppliedRelation) -> String {
        format!(
            "{} {} {}",
            self.fault_name(r.younger),
            r.kind.verb(),
            self.fault_name(r.older)
        )
    }

    /// The fault names in construction order.
    pub fn order_names(&self) -> Vec<&str> {
        self.order.iter().map(|&id| self.fault_name(id)).collect()
    }

    /// A part's sides as the outputs write them: `f49:hw`.
    pub fn side_names(&self, part: &Part) -> Vec<String> {
        part.sides
            .iter()
            .map(|&(y, side)| format!("{}:{}", self.fault_name(y), side.short()))
            .collect()
    }
}

/// The name of a part of `fault` lying on `sides`: the fault's name, then
/// the sides in brackets (`f304[f49:hw,f31:fw]`), the fault's name alone for
/// an uncut part.
pub fn part_name(
    faults: &PerFault<FaultInfo>,
    fault: FaultId,
    sides: &[(FaultId, Side)],
) -> String {
    let name = &faults[fault].name;
    if sides.is_empty() {
        return name.clone();
    }
    let sides: Vec<String> = sides
        .iter()
        .map(|&(y, side)| format!("{}:{}", faults[y].name, side.short()))
        .collect();
    format!("{name}[{}]", sides.join(","))
}
