//! faultline: a compiler for geological fault networks.
//!
//! ```text
//! .fault text --syntax--> AST --model--> Model --check--> Plan --build--> Network --emit--> files
//! ```
//! [`diff`] compares two checked models and their builds.
//! Each stage owns its types and hands the next one its result or diagnostics;
//! [`check`] runs the front end, the CLI is a thin layer over these functions.

pub mod build;
pub mod check;
pub mod cli;
pub mod diag;
pub mod diff;
pub mod emit;
pub mod fmt;
pub mod geometry;
pub mod input;
pub mod model;
pub mod syntax;

use diag::Diagnostic;
use model::lower::Lowered;

/// A model that passed the front end: checked and ordered.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    pub lowered: Lowered,
    pub plan: check::Plan,
    /// Input data files (path, SHA-256) and each fitted fault's net and
    /// residuals, for the manifest; empty for a model without data.
    pub inputs: model::Inputs,
}

impl Checked {
    pub fn model(&self) -> &model::Model {
        &self.lowered.model
    }
}

/// Parses, lowers and checks a source text. All diagnostics (warnings and notes
/// too) come back sorted by position; the model only when there is no error.
///
/// No file is read: a model naming a data file (`points "f.csv";`) gets a
/// located error; [`check_in`] reads them.
pub fn check(source: &str) -> (Option<Checked>, Vec<Diagnostic>) {
    checked(source, None)
}

/// Like [`check`], reading the data files the model names relative to
/// `base` (the model file's directory).
pub fn check_in(source: &str, base: &std::path::Path) -> (Option<Checked>, Vec<Diagnostic>) {
    checked(source, Some(base))
}

fn checked(source: &str, base: Option<&std::path::Path>) -> (Option<Checked>, Vec<Diagnostic>) {
    let (lowered, inputs, mut diags) = match syntax::parse(source) {
        Ok(file) => {
            let sources = match base {
                Some(base) => input::Sources::read(base, data_paths(&file)),
                None => input::Sources::default(),
            };
            model::lower::lower_with(&file, sources)
        }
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
    let checked = plan.map(|plan| Checked {
        lowered,
        plan,
        inputs,
    });
    (checked, sorted(diags))
}

/// Every data file a parsed model names, in order of appearance.
fn data_paths(file: &syntax::ast::File) -> Vec<&str> {
    use syntax::ast::{DataBody, FaultPropKind, Item};
    let mut out = Vec::new();
    for item in &file.items {
        let Item::Fault(block) = item else { continue };
        for prop in &block.props {
            if let FaultPropKind::Data(d) = &prop.kind {
                if let DataBody::File(path) = &d.body {
                    out.push(path.value.as_str());
                }
            }
        }
    }
    out
}

fn sorted(mut diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    diag::sort(&mut diags);
    diags
}
