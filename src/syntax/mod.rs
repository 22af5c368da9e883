//! The front end: the pest grammar, the AST with spans, and syntax diagnostics.

pub mod ast;
