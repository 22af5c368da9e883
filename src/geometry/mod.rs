//! The geometry core: NURBS, tessellation, fault bodies. It knows nothing about
//! syntax or spans; the build stage feeds it plain numbers.

pub mod clip;
pub mod mesh;
pub mod nurbs;
pub mod sampled;
