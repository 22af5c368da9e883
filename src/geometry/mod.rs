//! The geometry core: NURBS, tessellation, fault bodies, cuts and sections.
//! It knows nothing about syntax or spans; the construction stage feeds it
//! plain numbers.
//!
//! # Layers
//!
//! Each module imports only modules of the layers below it (no cycles):
//!
//! ```text
//! cutting    clip         the box clip: a body or surface cut to the model's bounds
//!            halfspace    one cut by a surface (a box face, a zone face), capped
//!            triangulate  caps: cut loops -> triangles (cdt, loops, ear, flips)
//! queries    intersect    mesh vs mesh: do they meet, how far apart
//!            bvh          the box tree over a mesh's triangles
//! meshes     mesh         TriMesh, its measures and topology
//! triangles  triangle     triangle vs triangle: meet (exactly), distance, part in a box
//!            predicates   exact orientation and incircle signs (robust)
//! boxes      aabb         the one axis-aligned box (the model's bounds too)
//! vectors    vec3         [f64; 3] helpers
//! ```
//!
//! Beside the stack, using it: `nurbs` (the surfaces, The NURBS Book) and
//! `sampled` (a surface sampled on a grid); `foot` (the closest point on a
//! fault's mid-surface); `body` (a fault's body from its samples); `zone` (a
//! zone face as a curved `halfspace` cutter) and `cut` (a part cut by a
//! younger fault's zone, dragged or displaced); `section` (plane sections for
//! the profiles); `trace` (where a mid-surface crosses a level of another
//! fault's distance); `inside` (point in a closed mesh, distance to it),
//! `overlap` (how far two closed parts run into each other: the final
//! validity check) and `weld` (a mesh as an f32 reader welds it);
//! `region` (the region tree of fault blocks: a region divided by a fault's
//! mid-surface, a point's block).

pub mod aabb;
pub mod body;
pub mod bvh;
pub mod clip;
pub mod cut;
pub mod excavation;
pub mod extend;
pub mod field;
pub mod fit;
pub mod foot;
pub(crate) mod halfspace;
pub mod hrbf;
pub mod inside;
pub mod intersect;
pub mod junction;
pub mod mesh;
pub mod notch;
pub mod nurbs;
pub mod overlap;
pub mod polyline;
pub mod precision;
pub mod predicates;
pub mod refine;
pub mod region;
pub mod sampled;
pub mod section;
pub mod trace;
pub mod triangle;
pub mod triangulate;
pub mod vec3;
pub mod weld;
pub mod zone;

/// Hash maps and sets keyed by vertex ids and position bits, on the hot paths
/// of cuts, caps and sections: a fast hasher with a fixed seed (foldhash).
/// Nothing depends on their iteration order.
pub(crate) type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;
pub(crate) type FastSet<K> = std::collections::HashSet<K, foldhash::fast::FixedState>;
