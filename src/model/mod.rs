//! The checked model: the fault network as the geologist meant it, names
//! resolved, every number validated, no syntax left.
//!
//! Faults and profiles are kept sorted by name and relations by (younger, older),
//! so that a model does not depend on the order in which items were declared:
//! `fmt` and a reshuffle of the file both give an equal `Model`. Source spans
//! live beside the model in [`SourceMap`], which only diagnostics read.

mod color;
pub mod data;
pub mod excavation;
mod fault;
mod ids;
pub mod lower;
mod sketch;
pub mod spacing;

/// The side of a fault zone a part lies on (hanging wall or footwall).
pub use crate::geometry::cut::Side;
pub use color::Rgb;
pub use data::Inputs;
pub use excavation::{Excavation, ExcavationKind};
pub use ids::{FaultId, PerFault, RelationId};
pub use lower::lower;

use crate::diag::Span;

/// Most samples (u x v, summed over all faults) one model may ask for. At
/// 160 x 80 per fault this is 5,000+ faults; beyond it a typo such as
/// `resolution 4096 x 4096` on many faults would exhaust memory.
pub const MAX_TOTAL_SAMPLES: u64 = 1 << 26;

/// Resolution bounds per direction: two samples make an edge, 4096 is finer than
/// any survey that feeds a fault model.
pub const RESOLUTION_RANGE: std::ops::RangeInclusive<u64> = 2..=4096;

/// Vertical exaggeration of a section's drawing: from a tenth (a compressed
/// overview) to 50 times (thin sedimentary sections).
pub const EXAGGERATION_RANGE: std::ops::RangeInclusive<f64> = 0.1..=50.0;

/// Largest magnitude of a coordinate: world coordinates (UTM northings ~1e7)
/// fit with room to spare, and anything larger is a typo that would ruin f32
/// output precision.
pub const MAX_COORDINATE: f64 = 1e9;

/// Default samples along u x v when neither the model nor the fault says.
pub const DEFAULT_RESOLUTION: (u32, u32) = (160, 80);

/// Default geometric tolerance in model units.
pub const DEFAULT_TOLERANCE: f64 = 0.001;

/// Default degree in each direction (bicubic, as the paper).
pub const DEFAULT_DEGREE: usize = 3;

/// Length units of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Units {
    #[default]
    Metres,
    Feet,
}

impl Units {
    /// The symbol written in the DSL and in outputs.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metres => "m",
            Units::Feet => "ft",
        }
    }
}

/// The clip box is the geometry core's box; the lowering checks `min < max`
/// on every axis.
pub use crate::geometry::aabb::Aabb;

/// The model frame: units, reference system, clip box, defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub name: Option<String>,
    pub units: Units,
    pub crs: Option<String>,
    /// The clip box; `None` means "the bounding box of all faults".
    pub bounds: Option<Aabb>,
    pub resolution: (u32, u32),
    /// `resolution 250 m;` in the model block: the sample spacing of every
    /// fault that gives neither a count nor a spacing (then `resolution` is
    /// unused).
    pub spacing: Option<f64>,
    pub tolerance: f64,
    /// Where output positions are measured from; `None`: the bounds' min corner.
    pub origin: Option<[f64; 3]>,
}

impl Default for Frame {
    fn default() -> Self {
        Frame {
            name: None,
            units: Units::Metres,
            crs: None,
            bounds: None,
            resolution: DEFAULT_RESOLUTION,
            spacing: None,
            tolerance: DEFAULT_TOLERANCE,
            origin: None,
        }
    }
}

/// A grid of points, `rows` (u) by `cols` (v), row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub rows: usize,
    pub cols: usize,
    pub points: Vec<[f64; 3]>,
    /// One weight per point; `None` where the source gave none.
    pub weights: Vec<Option<f64>>,
}

/// How a fault's surface is given.
#[derive(Clone, Debug, PartialEq)]
pub enum Net {
    /// A NURBS control net, with optional explicit knot vectors.
    Control {
        grid: Grid,
        knots_u: Option<Vec<f64>>,
        knots_v: Option<Vec<f64>>,
    },
    /// Observed points the surface passes through (back-calculated control net).
    Through { grid: Grid },
}

impl Net {
    pub fn grid(&self) -> &Grid {
        match self {
            Net::Control { grid, .. } | Net::Through { grid } => grid,
        }
    }
}

/// One fault: its surface, zone thickness and the slip it imposes.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    pub name: String,
    pub label: Option<String>,
    /// Degree in u and v, after any lowering for a small net.
    pub degree: (usize, usize),
    /// Fault-zone width; 0 is a bare surface.
    pub thickness: f64,
    /// Default displacement this fault imposes on what it cuts.
    pub slip: Option<[f64; 3]>,
    pub color: Option<Rgb>,
    /// Samples along u x v (the fault's own or the model's, or chosen from
    /// a spacing).
    pub resolution: (u32, u32),
    /// The spacing `resolution` was chosen from, when one was given.
    pub spacing: Option<SampleSpacing>,
    pub net: Net,
}

/// How a `resolution 250 m;` became a fault's counts: the spacing, and the
/// lengths along u and v it divided (see [`spacing::counts`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleSpacing {
    pub spacing: f64,
    pub lengths: (f64, f64),
}

/// How a younger fault displaces an older one it cuts (docs/language.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CutMode {
    /// The older fault is dragged across the cutting zone.
    Small,
    /// The hanging-wall part is moved rigidly by the slip.
    Large,
}

impl CutMode {
    /// The keyword as written in the DSL and in outputs.
    pub fn keyword(self) -> &'static str {
        match self {
            CutMode::Small => "small",
            CutMode::Large => "large",
        }
    }
}

/// What a relation asserts beyond "younger than".
#[derive(Clone, Debug, PartialEq)]
pub enum RelationKind {
    Cuts {
        mode: Option<CutMode>,
        slip: Option<[f64; 3]>,
    },
    Abuts,
    After,
}

impl RelationKind {
    /// The verb as written in the DSL.
    pub fn verb(&self) -> &'static str {
        match self {
            RelationKind::Cuts { .. } => "cuts",
            RelationKind::Abuts => "abuts",
            RelationKind::After => "after",
        }
    }
}

/// `younger <verb> older`: the precedence edge older -> younger.
#[derive(Clone, Debug, PartialEq)]
pub struct Relation {
    pub younger: FaultId,
    pub older: FaultId,
    pub kind: RelationKind,
    /// `Y abuts X extend;`: Y is extended along its tangent continuation
    /// until it meets X (abuts only).
    pub extend: bool,
}

/// What a profile cuts through the model.
#[derive(Clone, Debug, PartialEq)]
pub enum ProfileKind {
    /// The horizontal plane z = elevation, drawn as a map.
    Elevation(f64),
    /// The vertical plane through a line, drawn along it.
    Section { from: [f64; 2], to: [f64; 2] },
}

/// A section to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub name: String,
    pub kind: ProfileKind,
    /// How many times the vertical scale of a vertical section's drawing is
    /// the horizontal one (`exaggeration`; 1 for a plan, or when not given).
    pub exaggeration: f64,
}

/// The checked model.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Model {
    pub frame: Frame,
    /// Sorted by name; `FaultId` indexes here.
    pub faults: Vec<Fault>,
    /// Sorted by (younger, older).
    pub relations: Vec<Relation>,
    /// Sorted by name.
    pub profiles: Vec<Profile>,
    /// Caverns and tunnels, sorted by name.
    pub excavations: Vec<Excavation>,
}

impl Model {
    pub fn fault(&self, id: FaultId) -> &Fault {
        &self.faults[id.index()]
    }

    pub fn relation(&self, id: RelationId) -> &Relation {
        &self.relations[id.index()]
    }

    /// Every fault with its id, in id (name) order.
    pub fn fault_ids(&self) -> impl ExactSizeIterator<Item = FaultId> {
        (0..self.faults.len() as u32).map(FaultId)
    }

    /// Every relation with its id, in (younger, older) order.
    pub fn relations(&self) -> impl ExactSizeIterator<Item = (RelationId, &Relation)> {
        self.relations
            .iter()
            .enumerate()
            .map(|(k, r)| (RelationId(k as u32), r))
    }

    /// The fault with this name, if any.
    pub fn fault_id(&self, name: &str) -> Option<FaultId> {
        self.faults
            .binary_search_by(|f| f.name.as_str().cmp(name))
            .ok()
            .map(|i| FaultId(i as u32))
    }
}

/// Where things of the model were written, for diagnostics only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SourceMap {
    /// The name span of each fault, indexed by `FaultId`.
    pub faults: Vec<Span>,
    /// The whole statement of each relation, in `Model::relations` order.
    pub relations: Vec<Span>,
    /// The name span of each profile, in `Model::profiles` order.
    pub profiles: Vec<Span>,
    /// Where the output origin is decided: the `origin` statement, else the
    /// `bounds` statement, else the `model` keyword (`None` without a
    /// `model` block).
    pub origin: Option<Span>,
    /// The name span of each excavation, in `Model::excavations` order.
    pub excavations: Vec<Span>,
}
