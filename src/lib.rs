//! faultline: a compiler for geological fault networks.
//!
//! ```text
//! .fault text --syntax--> AST --model--> Model --check--> Checked (Plan)
//!     --construct--> Network --emit--> files
//! ```
//! [`check()`] runs the front end (parse, lower, check); [`construct`] turns a
//! [`Checked`] model into the typed [`Network`](construct::network::Network)
//! that the back ends ([`emit`]) write; [`diff`] compares two checked models
//! and their networks. Each stage owns its types and hands the next one its
//! result or diagnostics; the CLI is a thin layer over these functions.
//!
//! ```
//! use faultline::construct::{construct, ConstructOptions};
//!
//! let source = r#"
//!     model "two" { bounds (0, 0, 0) to (100, 100, 100); resolution 8 x 8; }
//!     fault old { degree 1 x 1; thickness 2;
//!         control { (0, 50, 0) (0, 50, 100); (100, 50, 0) (100, 50, 100); } }
//!     fault young { degree 1 x 1; thickness 2; slip (0, 0, -10);
//!         control { (50, 0, 0) (50, 100, 0); (50, 0, 100) (50, 100, 100); } }
//!     young cuts old;
//! "#;
//! let (checked, diagnostics) = faultline::check(source);
//! let checked = checked.expect("the model checks");
//! assert!(!faultline::diag::has_errors(&diagnostics));
//!
//! let built = construct(&checked, &ConstructOptions::default()).expect("it builds");
//! let network = &built.network;
//! assert_eq!(network.order_names(), ["old", "young"]);
//! for part in &network.parts {
//!     // Each part names its fault and the side of every fault that cut it.
//!     let fault = network.fault_name(part.fault);
//!     assert!(part.name.starts_with(fault));
//!     assert!(!part.mesh.triangles.is_empty());
//! }
//! // `young` splits `old` into a hanging-wall and a footwall part.
//! let old = network.parts.iter().filter(|p| network.fault_name(p.fault) == "old");
//! assert_eq!(old.count(), 2);
//! ```

pub mod check;
pub mod cli;
pub mod construct;
pub mod diag;
pub mod diff;
pub mod emit;
pub mod fmt;
pub mod geometry;
pub mod input;
pub mod model;
pub mod query;
pub mod syntax;

pub use check::Checked;
use diag::Diagnostic;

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
