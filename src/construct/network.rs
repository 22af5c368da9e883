//! The built network: what the back ends (glTF, SVG, manifest) read.
//! It holds no spans and no syntax, only names, numbers and meshes.

use crate::geometry::mesh::TriMesh;

/// Model-wide facts the outputs carry.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub name: Option<String>,
    /// `"m"` or `"ft"`.
    pub units: String,
    pub crs: Option<String>,
    /// Positions in outputs are measured from here (the bounds' min corner unless
    /// the model gives `origin`).
    pub origin: [f64; 3],
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
}

/// One closed body (or open surface, for thickness 0) of a fault.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Stable, meaningful name: the fault, then the sides it lies on.
    pub name: String,
    pub fault: String,
    /// For each fault that cut this one, in construction order, the side
    /// the part lies on: `f49:hw`, `f31:fw`.
    pub sides: Vec<String>,
    /// sRGB colour, 0..=1 per channel.
    pub color: [f64; 3],
    pub thickness: f64,
    pub mesh: TriMesh,
}

/// The result of a build, parts in construction order.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    pub info: ModelInfo,
    /// Fault names in construction order.
    pub order: Vec<String>,
    pub parts: Vec<Part>,
}

/// A relation as the build applies it: the mode and slip after the defaults of
/// DSL.md (the cut stage's measurements join it when it exists).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RelationRecord {
    pub younger: String,
    pub older: String,
    /// `cuts`, `abuts` or `after`.
    pub kind: &'static str,
    /// `small` or `large` for a cut: as given, else small when |slip| <= the
    /// younger fault's thickness.
    pub mode: Option<&'static str>,
    /// For a cut, the slip as given: the relation's, else the younger
    /// fault's, else zero.
    pub slip: Option<[f64; 3]>,
    /// What the cut stage measured, for a cut.
    pub measured: Option<Measurement>,
}

/// What the cut stage measured of one `cuts` relation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Measurement {
    /// The mode applied: as the relation says, except that a cut by a fault
    /// that ends inside the older one is small (a slit).
    pub mode: &'static str,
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
