//! `faultline diff`: what changed between two versions of a model, in words a
//! reviewer reads.
//!
//! Two comparisons, each over one stage's result:
//! - [`models`] compares two [`Checked`] models: the frame, the faults (matched
//!   by name: net, largest point move, weights, knots, degree, resolution,
//!   thickness, slip, label, colour), the construction order, the profiles
//!   and the excavations (by name: box, axis, section, label, colour);
//! - [`builds`] compares two [`Built`] networks: the relations as the build
//!   applies them (mode and slip after the defaults), the parts, matched by
//!   [`Part::name`](crate::construct::network::Part::name), by volume and area,
//!   and the crossings of excavations and parts (chainage, apparent width,
//!   wall area).
//!
//! [`diff`] runs both (it builds the two models) and returns a [`Diff`]: a
//! list of typed [`Change`]s in a fixed order (model, faults by name, relations
//! by (younger, older), order, profiles, excavations by name, parts by name,
//! crossings by (excavation, part); within one fault the
//! kinds in the order of [`Change`]), rendered as text by [`Diff::text`] or
//! serialised with serde.
//!
//! Equivalent models compare equal: lengths are compared with the model
//! tolerance (the finer of the two), dimensionless numbers (weights, knots,
//! the tolerance itself) relatively with [`RELATIVE`], volumes and areas as
//! the manifest rounds them (or relatively with [`RELATIVE`]); defaults are
//! resolved before comparing (a weight left out is 1, a slip left out is 0,
//! a colour left out is the palette's), so writing out a default is no change.

mod built;
mod excavations;
mod model;
mod text;

use serde::Serialize;

use crate::construct::{construct, Built, ConstructOptions};
use crate::diag::Diagnostic;
use crate::emit::manifest::Rounder;
use crate::Checked;

/// Relative difference up to which two dimensionless numbers (weights, knots,
/// the tolerance) or two volumes or areas are the same.
pub const RELATIVE: f64 = 1e-9;

/// A value before or after a change, as the DSL writes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    /// Not given (a label, a crs); `null` in JSON.
    None,
    /// A number, rounded to the tolerance if it is a length.
    Number(f64),
    /// A 2-D or 3-D point, rounded to the tolerance.
    Point(Vec<f64>),
    /// `u x v`: a degree or a resolution.
    Pair([usize; 2]),
    /// A knot vector.
    Numbers(Vec<f64>),
    /// A keyword or an unquoted text (`m`, `#d62728`, `default`).
    Word(String),
    /// A string, shown quoted.
    Text(String),
    /// An axis-aligned box, min corner then max corner.
    Box([[f64; 3]; 2]),
}

/// One change, tagged in JSON with `"change": "<kebab-case name>"`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "change", rename_all = "kebab-case")]
pub enum Change {
    /// A property of the `model` block: `name`, `units`, `crs`, `bounds`,
    /// `resolution`, `tolerance` or `origin`.
    Model {
        property: &'static str,
        old: Value,
        new: Value,
    },
    FaultAdded {
        fault: String,
    },
    FaultRemoved {
        fault: String,
    },
    /// The surface is now given the other way (`control` or `through`).
    NetKind {
        fault: String,
        old: &'static str,
        new: &'static str,
    },
    /// The net has another number of rows x points per row.
    NetShape {
        fault: String,
        net: &'static str,
        old: [usize; 2],
        new: [usize; 2],
    },
    /// Points of the net moved by more than the tolerance: the largest move
    /// (`row` and `point` count from 1) and how many points moved.
    FaultMoved {
        fault: String,
        net: &'static str,
        row: usize,
        point: usize,
        distance: f64,
        old: [f64; 3],
        new: [f64; 3],
        moved: usize,
    },
    /// Weights changed (one left out is 1): the largest change and how many.
    Weights {
        fault: String,
        net: &'static str,
        row: usize,
        point: usize,
        old: f64,
        new: f64,
        changed: usize,
    },
    /// `knots u`, `knots v`, `degree`, `resolution`, `thickness`, `slip`,
    /// `label` or `color`.
    FaultProperty {
        fault: String,
        property: &'static str,
        old: Value,
        new: Value,
    },
    RelationAdded {
        younger: String,
        older: String,
        kind: &'static str,
        mode: Option<&'static str>,
        slip: Option<[f64; 3]>,
    },
    RelationRemoved {
        younger: String,
        older: String,
        kind: &'static str,
        mode: Option<&'static str>,
        slip: Option<[f64; 3]>,
    },
    /// `kind` (old and new are then the whole relations as written, e.g.
    /// `f47 after f33`), `mode` or `slip` (both after the defaults).
    RelationChanged {
        younger: String,
        older: String,
        property: &'static str,
        old: Value,
        new: Value,
    },
    /// The construction order differs first at `position` (from 1); `old` and
    /// `new` are the whole orders.
    OrderChanged {
        position: usize,
        old: Vec<String>,
        new: Vec<String>,
    },
    ProfileAdded {
        profile: String,
        plane: String,
    },
    ProfileRemoved {
        profile: String,
        plane: String,
    },
    ProfileChanged {
        profile: String,
        old: String,
        new: String,
    },
    /// A cavern or tunnel added: `kind` is `cavern` or `tunnel`, `shape` its
    /// box, or its axis and section, as the DSL writes them.
    ExcavationAdded {
        excavation: String,
        kind: &'static str,
        shape: String,
    },
    ExcavationRemoved {
        excavation: String,
        kind: &'static str,
        shape: String,
    },
    /// `box` (a cavern's centre, size or azimuth), `axis` (a tunnel's axis
    /// with another number of points), `section`, `kind` (old and new are
    /// then the whole shapes), `label` or `color`; `kind` is the new one's.
    ExcavationChanged {
        excavation: String,
        kind: &'static str,
        property: &'static str,
        old: Value,
        new: Value,
    },
    /// Points of a tunnel's axis moved by more than the tolerance: the
    /// largest move (`point` counts from 1) and how many points moved.
    ExcavationMoved {
        excavation: String,
        point: usize,
        distance: f64,
        old: [f64; 3],
        new: [f64; 3],
        moved: usize,
    },
    /// `volume` is `None` for an open surface (thickness 0).
    PartAdded {
        part: String,
        fault: String,
        area: f64,
        volume: Option<f64>,
    },
    PartRemoved {
        part: String,
        fault: String,
        area: f64,
        volume: Option<f64>,
    },
    /// `quantity` is `volume` or `area`; `delta` is new - old, `relative` is
    /// delta / old (both `None` where a side has no volume or old is 0).
    PartChanged {
        part: String,
        fault: String,
        quantity: &'static str,
        old: Option<f64>,
        new: Option<f64>,
        delta: Option<f64>,
        relative: Option<f64>,
    },
    /// An excavation now meets a fault part (a row of the crossings report):
    /// where along the axis, the length of axis inside the zone (`None`
    /// where only the walls meet it) and the wall area inside it.
    CrossingAdded {
        excavation: String,
        part: String,
        fault: String,
        chainage: f64,
        apparent_width: Option<f64>,
        area: f64,
    },
    CrossingRemoved {
        excavation: String,
        part: String,
        fault: String,
        chainage: f64,
        apparent_width: Option<f64>,
        area: f64,
    },
    /// `quantity` is `chainage`, `apparent width` or `area`; `delta` is new -
    /// old (`None` where a side has no apparent width).
    CrossingChanged {
        excavation: String,
        part: String,
        fault: String,
        quantity: &'static str,
        old: Option<f64>,
        new: Option<f64>,
        delta: Option<f64>,
    },
}

impl Change {
    /// The section of the report the change belongs to, in report order.
    fn section(&self) -> u8 {
        match self {
            Change::Model { .. } => 0,
            Change::FaultAdded { .. }
            | Change::FaultRemoved { .. }
            | Change::NetKind { .. }
            | Change::NetShape { .. }
            | Change::FaultMoved { .. }
            | Change::Weights { .. }
            | Change::FaultProperty { .. } => 1,
            Change::RelationAdded { .. }
            | Change::RelationRemoved { .. }
            | Change::RelationChanged { .. } => 2,
            Change::OrderChanged { .. } => 3,
            Change::ProfileAdded { .. }
            | Change::ProfileRemoved { .. }
            | Change::ProfileChanged { .. } => 4,
            Change::ExcavationAdded { .. }
            | Change::ExcavationRemoved { .. }
            | Change::ExcavationChanged { .. }
            | Change::ExcavationMoved { .. } => 5,
            Change::PartAdded { .. } | Change::PartRemoved { .. } | Change::PartChanged { .. } => 6,
            Change::CrossingAdded { .. }
            | Change::CrossingRemoved { .. }
            | Change::CrossingChanged { .. } => 7,
        }
    }
}

/// The changes from one model to another, with the units to show them in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diff {
    /// The new model's units symbol (`m` or `ft`).
    pub units: String,
    pub changes: Vec<Change>,
}

impl Diff {
    /// Whether the two models are equivalent.
    pub fn is_empty(&self) -> bool {
        self.changes.is_empty()
    }

    /// The report: one line per change, or `no changes`.
    pub fn text(&self) -> String {
        text::render(self)
    }

    /// One JSON object per change per line (nothing for no changes).
    pub fn json_lines(&self) -> String {
        self.changes
            .iter()
            .map(|c| serde_json::to_string(c).expect("a change always serialises") + "\n")
            .collect()
    }
}

/// The builds that failed: each side's errors (empty for a side that built).
#[derive(Debug)]
pub struct BuildFailed {
    pub old: Vec<Diagnostic>,
    pub new: Vec<Diagnostic>,
}

/// Compares two checked models: frame, faults, order, profiles.
pub fn models(old: &Checked, new: &Checked) -> Vec<Change> {
    model::changes(old, new)
}

/// Compares two builds: relations as applied, parts by volume and area.
pub fn builds(old: &Built, new: &Built) -> Vec<Change> {
    built::changes(old, new)
}

/// Compares two checked models and their builds. The build is a function of
/// the model alone (spans only reach diagnostics), so two equal models are
/// not built.
pub fn diff(old: &Checked, new: &Checked) -> Result<Diff, BuildFailed> {
    let mut changes = models(old, new);
    if old.model() != new.model() {
        let a = construct(old, &ConstructOptions::default());
        let b = construct(new, &ConstructOptions::default());
        match (a, b) {
            (Ok(a), Ok(b)) => changes.extend(builds(&a, &b)),
            (a, b) => {
                return Err(BuildFailed {
                    old: a.err().unwrap_or_default(),
                    new: b.err().unwrap_or_default(),
                })
            }
        }
    }
    changes.sort_by_key(Change::section);
    Ok(Diff {
        units: new.model().frame.units.symbol().to_string(),
        changes,
    })
}

/// Lengths compared with a tolerance and shown rounded to it.
#[derive(Clone, Copy, Debug)]
struct Lengths {
    tolerance: f64,
    rounder: Rounder,
}

impl Lengths {
    /// For two models of tolerances `a` and `b`: the finer one.
    fn new(a: f64, b: f64) -> Self {
        let tolerance = a.min(b);
        Lengths {
            tolerance,
            rounder: Rounder::new(tolerance),
        }
    }

    fn differ(&self, a: f64, b: f64) -> bool {
        (a - b).abs() > self.tolerance
    }

    fn points_differ(&self, a: &[f64], b: &[f64]) -> bool {
        distance(a, b) > self.tolerance
    }

    /// Of two lists of points paired in order, the one that moved farthest
    /// (its index and distance) and how many moved by more than the
    /// tolerance; `None` if none did.
    fn largest_move(&self, a: &[[f64; 3]], b: &[[f64; 3]]) -> Option<(usize, f64, usize)> {
        let mut count = 0;
        let mut largest: Option<(usize, f64)> = None;
        for (k, (p, q)) in a.iter().zip(b).enumerate() {
            if !self.points_differ(p, q) {
                continue;
            }
            count += 1;
            let d = distance(p, q);
            if largest.is_none_or(|(_, m)| d > m) {
                largest = Some((k, d));
            }
        }
        largest.map(|(k, d)| (k, d, count))
    }

    fn round(&self, x: f64) -> f64 {
        self.rounder.round(x)
    }

    fn point(&self, p: [f64; 3]) -> [f64; 3] {
        self.rounder.point(p)
    }

    fn number(&self, x: f64) -> Value {
        Value::Number(self.round(x))
    }

    fn value(&self, p: &[f64]) -> Value {
        Value::Point(p.iter().map(|&c| self.round(c)).collect())
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Two dimensionless numbers differ by more than [`RELATIVE`] (of 1 at least).
fn ratio_differs(a: f64, b: f64) -> bool {
    (a - b).abs() > RELATIVE * a.abs().max(b.abs()).max(1.0)
}

/// Walks two lists sorted by `cmp` side by side: `f(Some(a), None)` for an
/// item only in the first, `(None, Some(b))` only in the second, both for a
/// match.
fn merge<'a, T>(
    old: &'a [T],
    new: &'a [T],
    cmp: impl Fn(&T, &T) -> std::cmp::Ordering,
    mut f: impl FnMut(Option<&'a T>, Option<&'a T>),
) {
    let (mut i, mut j) = (0, 0);
    while i < old.len() || j < new.len() {
        let order = match (old.get(i), new.get(j)) {
            (Some(a), Some(b)) => cmp(a, b),
            (Some(_), None) => std::cmp::Ordering::Less,
            _ => std::cmp::Ordering::Greater,
        };
        match order {
            std::cmp::Ordering::Less => {
                f(Some(&old[i]), None);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                f(None, Some(&new[j]));
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                f(Some(&old[i]), Some(&new[j]));
                i += 1;
                j += 1;
            }
        }
    }
}
