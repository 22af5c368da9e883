//! The build stage: the construction plan applied to the geometry core.

pub mod network;
pub mod output;
