//! The built network: the typed IR the back ends (glTF, SVG, manifest) read.
//! It holds no spans and no syntax: faults by [`FaultId`], sides and modes as
//! model types, and names only where an output writes them
//! ([`Network::fault_name`], [`Part::name`]).

use super::blocks::Blocks;
use crate::geometry::mesh::TriMesh;
use crate::model::{CutMode, FaultId, PerFault, Side, Units};

/// Model-wide facts the outputs carry.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub name: Option<String>,
    pub units: Units,
    pub crs: Option<String>,
    /// Positions in outputs are measured from here (the bounds' min corner unless
    /// the model gives `origin`).
    pub origin: [f64; 3],
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
}

/// What the outputs say of a fault as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultInfo {
    pub name: String,
    /// Fault-zone width; 0 is a bare surface.
    pub thickness: f64,
    /// sRGB colour, 0..=1 per channel: the fault's own, else the palette's
    /// colour for its place in construction order.
    pub color: [f64; 3],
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

/// A relation as the construction applied it, indexed like the model's
/// relations (by [`RelationId`](crate::model::RelationId)).
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedRelation {
    pub younger: FaultId,
    pub older: FaultId,
    pub kind: Applied,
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
    /// The slip without its component normal to the cutting fault (its mean
    /// normal where the two meet).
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
    /// The fault blocks (the region tree), once the blocks stage has run.
    pub blocks: Blocks,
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
            blocks: Blocks::default(),
        }
    }

    pub fn fault_name(&self, id: FaultId) -> &str {
        &self.faults[id].name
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
