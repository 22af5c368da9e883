//! The back ends: a built [`Network`](crate::build::network::Network) written
//! out as files. Each back end only reads the network; none knows the syntax.

pub mod gltf;
pub mod svg;
