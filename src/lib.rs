//! faultline: a compiler for geological fault networks.
//!
//! ```text
//! .fault text --syntax--> AST --model--> Model --check--> Plan --build--> Network --emit--> files
//! ```
//! Each stage owns its types and hands the next one its result or diagnostics.

pub mod build;
pub mod diag;
pub mod fmt;
pub mod geometry;
pub mod syntax;
