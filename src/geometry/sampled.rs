//! A surface sampled on a regular parameter grid: the hand-off from NURBS
//! evaluation to tessellation and bodies.

/// Samples of a surface at `nu x nv` parameters, stored u-major:
/// sample (i, j) is at index `i * nv + j`, i along u (across rows of the control
/// net), j along v (along a row).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceGrid {
    pub nu: usize,
    pub nv: usize,
    pub positions: Vec<[f64; 3]>,
    /// Unit normals S_u x S_v / |S_u x S_v| (a fallback where that vanishes).
    pub normals: Vec<[f64; 3]>,
}

impl SurfaceGrid {
    /// Index of sample (i, j).
    pub fn index(&self, i: usize, j: usize) -> usize {
        i * self.nv + j
    }
}
