//! The geometry core: NURBS, tessellation, fault bodies. It knows nothing about
//! syntax or spans; the build stage feeds it plain numbers.

pub mod body;
pub mod bvh;
mod cdt;
pub mod clip;
pub mod cut;
pub mod foot;
pub mod inside;
pub mod intersect;
pub mod mesh;
pub mod nurbs;
pub mod overlap;
pub mod sampled;
pub mod section;
pub mod trace;
pub mod vec3;
pub mod weld;
pub mod zone;

/// Hash maps and sets keyed by vertex ids and position bits, on the hot paths
/// of cuts, caps and sections: a fast hasher with a fixed seed (foldhash).
/// Nothing depends on their iteration order.
pub(crate) type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;
pub(crate) type FastSet<K> = std::collections::HashSet<K, foldhash::fast::FixedState>;
