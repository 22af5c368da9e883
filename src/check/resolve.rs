//! Every relation resolved once, with the language's defaults (docs/language.md) applied: what the
//! construction and the outputs read, so that no later stage works the rules
//! out again.

use crate::diag::{codes, round, Diagnostic};
use crate::model::{CutMode, FaultId, Model, Relation, RelationKind, SourceMap};

/// W0704: an explicit `small` cut whose |slip| exceeds the cutting fault's
/// thickness by more than this factor. `small` drags the older fault across
/// the zone for at most max(2 t, 2 |slip|) on each side (docs/language.md); at four
/// times the thickness the drag is dominated by the slip, not the zone, and
/// the older fault would be stretched into a ramp longer than the zone is
/// wide: that is a `large` cut.
pub const SMALL_SLIP_FACTOR: f64 = 4.0;

/// A relation as the construction applies it.
#[derive(Clone, Debug, PartialEq)]
pub enum Resolved {
    /// `younger cuts older`, mode and slip after the defaults.
    Cut {
        younger: FaultId,
        older: FaultId,
        mode: CutMode,
        /// The mode was written in the relation.
        mode_given: bool,
        /// The relation's slip, else the younger fault's, else zero.
        slip: [f64; 3],
        /// The slip was written in the relation (not the younger fault's).
        slip_given: bool,
    },
    /// `younger abuts older`: the younger is trimmed at the older's zone.
    Abut { younger: FaultId, older: FaultId },
    /// `younger after older`: order only.
    After { younger: FaultId, older: FaultId },
}

impl Resolved {
    pub fn younger(&self) -> FaultId {
        match *self {
            Resolved::Cut { younger, .. }
            | Resolved::Abut { younger, .. }
            | Resolved::After { younger, .. } => younger,
        }
    }

    pub fn older(&self) -> FaultId {
        match *self {
            Resolved::Cut { older, .. }
            | Resolved::Abut { older, .. }
            | Resolved::After { older, .. } => older,
        }
    }

    /// The cut's slip (after the defaults); `None` for `abuts` and `after`.
    pub fn slip(&self) -> Option<[f64; 3]> {
        match *self {
            Resolved::Cut { slip, .. } => Some(slip),
            _ => None,
        }
    }
}

/// The one place the language's relation defaults (docs/language.md) are applied: slip from the
/// relation, else the younger fault, else zero; mode as given, else small
/// when |slip| <= the younger fault's thickness.
pub fn resolve(model: &Model, r: &Relation) -> Resolved {
    let (younger, older) = (r.younger, r.older);
    match &r.kind {
        RelationKind::Cuts { mode, slip } => {
            let y = model.fault(younger);
            let given = *slip;
            let slip = given.or(y.slip).unwrap_or([0.0; 3]);
            let length = slip.iter().map(|c| c * c).sum::<f64>().sqrt();
            let default = if length <= y.thickness {
                CutMode::Small
            } else {
                CutMode::Large
            };
            Resolved::Cut {
                younger,
                older,
                mode: mode.unwrap_or(default),
                mode_given: mode.is_some(),
                slip,
                slip_given: given.is_some(),
            }
        }
        RelationKind::Abuts => Resolved::Abut { younger, older },
        RelationKind::After => Resolved::After { younger, older },
    }
}

/// W0704: explicit `small` cuts with a slip far beyond the zone's thickness.
/// It needs no geometry, but is reported with the construction's warnings
/// (sorted among them), where it has always appeared.
pub fn small_cuts_with_large_slip(
    model: &Model,
    relations: &[Resolved],
    spans: &SourceMap,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (k, r) in relations.iter().enumerate() {
        let Resolved::Cut {
            younger,
            older,
            mode: CutMode::Small,
            mode_given: true,
            slip,
            ..
        } = *r
        else {
            continue;
        };
        let y = model.fault(younger);
        let length = slip.iter().map(|c| c * c).sum::<f64>().sqrt();
        if length <= SMALL_SLIP_FACTOR * y.thickness {
            continue;
        }
        let (ny, no) = (&y.name, &model.fault(older).name);
        let u = model.frame.units.symbol();
        out.push(
            Diagnostic::warning(
                codes::SMALL_CUT_LARGE_SLIP,
                format!("`{ny} cuts {no} small` with a slip far larger than `{ny}` is thick"),
            )
            .primary(
                spans.relations[k],
                format!(
                    "|slip| is {} {u}, more than {} times the thickness of `{ny}` ({} {u})",
                    round(length),
                    SMALL_SLIP_FACTOR,
                    round(y.thickness)
                ),
            )
            .with_note(
                "a small cut drags the older fault across the cutting zone; with this slip the drag \
                 would be a long ramp rather than a bend within the zone",
            )
            .with_help(format!(
                "write `{ny} cuts {no} large`, or leave the mode out (it then follows from the slip)"
            )),
        );
    }
    out
}
