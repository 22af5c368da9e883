//! The precedence graph as Graphviz DOT, for `faultline order --dot`.
//!
//! Written by hand so that the text is stable: nodes in name order, edges in
//! relation order (younger, older), relation kinds as edge labels.

use std::fmt::Write;

use crate::model::{CutMode, Model, RelationKind};

/// DOT text of the precedence graph; edges point from older to younger.
pub fn to_dot(model: &Model) -> String {
    let mut s = String::from("digraph precedence {\n    rankdir=LR;\n    node [shape=box];\n");
    for f in &model.faults {
        let _ = writeln!(s, "    {};", quote(&f.name));
    }
    for r in &model.relations {
        let label = match &r.kind {
            RelationKind::Cuts { mode, .. } => match mode {
                Some(CutMode::Small) => "cuts small",
                Some(CutMode::Large) => "cuts large",
                None => "cuts",
            },
            RelationKind::Abuts => "abuts",
            RelationKind::After => "after",
        };
        let style = if matches!(r.kind, RelationKind::After) {
            ", style=dashed"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "    {} -> {} [label={}{style}];",
            quote(&model.fault(r.older).name),
            quote(&model.fault(r.younger).name),
            quote(label)
        );
    }
    s.push_str("}\n");
    s
}

/// A DOT identifier in quotes (names are identifiers already, but the quotes
/// keep keywords such as `node` or `graph` safe).
fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}
