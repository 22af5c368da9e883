//! The geometry core: NURBS, tessellation, fault bodies. It knows nothing about
//! syntax or spans; the build stage feeds it plain numbers.

pub mod body;
pub mod bvh;
pub mod clip;
pub mod intersect;
pub mod mesh;
pub mod nurbs;
pub mod sampled;
pub mod section;
