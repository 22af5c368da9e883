//! Triangle meshes: the tessellated form of surfaces and bodies.
//!
//! Positions are f64 in model coordinates; the glTF writer subtracts the model
//! origin before narrowing to f32. Triangles are counter-clockwise seen from the
//! side their normal points to; for a closed body that is outward.

/// An indexed triangle mesh with one normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f64; 3]>,
    /// Unit normals, one per position.
    pub normals: Vec<[f64; 3]>,
    /// Counter-clockwise vertex indices.
    pub triangles: Vec<[u32; 3]>,
}
