//! faultline: a compiler for geological fault networks.
//!
//! ```text
//! .fault text --syntax--> AST --model--> Model --check--> Plan --build--> Network --emit--> files
//! ```
//! [`diff`] compares two checked models and their builds.
//! Each stage owns its types and hands the next one its result or diagnostics;
//! [`check`] runs the front end, the CLI is a thin layer over these functions.

pub mod check;
pub mod cli;
pub mod construct;
/// Transitional (issue 11): what `src/emit/svg.rs` imports as
/// `crate::build::network::Network`, until the SVG back end (being split
/// into `src/emit/svg/`) reads the typed network; see [`emit::named`].
pub(crate) mod build {
    pub mod network {
        pub use crate::emit::named::Network;
    }
}
pub mod diag;
pub mod diff;
pub mod emit;
pub mod fmt;
pub mod geometry;
pub mod model;
pub mod syntax;

pub use check::Checked;
use diag::Diagnostic;

/// Parses, lowers and checks a source text. All diagnostics (warnings and notes
/// too) come back sorted by position; the model only when there is no error.
pub fn check(source: &str) -> (Option<Checked>, Vec<Diagnostic>) {
    let (lowered, mut diags) = match syntax::parse(source) {
        Ok(file) => model::lower(&file),
        Err(diags) => return (None, sorted(diags)),
    };
    let plan = match check::plan(&lowered.model, &lowered.spans) {
        Ok(plan) => Some(plan),
        Err(cycles) => {
            diags.extend(cycles);
            None
        }
    };
    if diag::has_errors(&diags) {
        return (None, sorted(diags));
    }
    let checked = plan.map(|plan| Checked { lowered, plan });
    (checked, sorted(diags))
}

fn sorted(mut diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    diag::sort(&mut diags);
    diags
}
