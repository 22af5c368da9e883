//! A geometry error turned into a diagnostic at the fault it happened to
//! (the analogue of typst's `.at(span)`): every stage that makes something
//! of one fault reports its failure the same way.

use std::fmt::Display;

use crate::check::Checked;
use crate::diag::{codes, Diagnostic};
use crate::model::FaultId;

/// What could not be made of a fault.
#[derive(Clone, Copy, Debug)]
pub(super) enum Failed {
    Surface,
    Body,
    /// The body clipped to the bounds (or to the bounds grown by the slips).
    Clip,
    /// A part left by the interactions, clipped to the bounds.
    PartClip,
}

/// `result.at_fault(checked, id, Failed::Body)`: the error, if any, as an
/// error diagnostic on the fault's name.
pub(super) trait AtFault<T> {
    fn at_fault(self, checked: &Checked, id: FaultId, what: Failed) -> Result<T, Diagnostic>;
}

impl<T, E: Display> AtFault<T> for Result<T, E> {
    fn at_fault(self, checked: &Checked, id: FaultId, what: Failed) -> Result<T, Diagnostic> {
        self.map_err(|e| fault_error(checked, id, what, &e))
    }
}

fn fault_error(checked: &Checked, id: FaultId, what: Failed, e: &dyn Display) -> Diagnostic {
    let name = &checked.model().fault(id).name;
    let message = match what {
        Failed::Surface => format!("the surface of fault `{name}` cannot be built"),
        Failed::Body => format!("the body of fault `{name}` cannot be built"),
        Failed::Clip => format!("the body of fault `{name}` cannot be clipped to the bounds"),
        Failed::PartClip => format!("a part of fault `{name}` cannot be clipped to the bounds"),
    };
    let d = Diagnostic::error(codes::SURFACE_FAILED, message)
        .primary(checked.spans().faults[id.index()], e.to_string());
    match what {
        Failed::Surface => d.with_help("check the net for repeated or collinear points"),
        _ => d,
    }
}

/// The values, or every error (in order) if there is any.
pub(super) fn all_or_errors<T>(
    results: impl IntoIterator<Item = Result<T, Diagnostic>>,
) -> Result<Vec<T>, Vec<Diagnostic>> {
    let (mut ok, mut errors) = (Vec::new(), Vec::new());
    for r in results {
        match r {
            Ok(v) => ok.push(v),
            Err(d) => errors.push(d),
        }
    }
    if errors.is_empty() {
        Ok(ok)
    } else {
        Err(errors)
    }
}
