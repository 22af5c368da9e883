//! The geometry core: NURBS, tessellation, fault bodies. It knows nothing about
//! syntax or spans; the build stage feeds it plain numbers.

pub mod body;
pub mod bvh;
mod cdt;
pub mod clip;
pub mod cut;
pub mod foot;
pub mod intersect;
pub mod mesh;
pub mod nurbs;
pub mod sampled;
pub mod section;
pub mod trace;
pub mod vec3;
pub mod zone;
