//! Rational tensor-product NURBS surfaces: construction with validation,
//! evaluation (points, derivatives, unit normals), a fast grid sampler that
//! fills [`SurfaceGrid`](crate::geometry::sampled::SurfaceGrid), and global
//! surface interpolation through a grid of observed points.
//!
//! Algorithm numbers refer to Piegl & Tiller, *The NURBS Book*, 2nd ed. (1997).
//!
//! Conventions (shared with the DSL's `control { }` block): the control net has
//! `nu` rows (index `i`, the u direction) of `nv` points each (index `j`, the v
//! direction), stored row-major at `i * nv + j`. Control points are stored
//! homogeneous, `(w x, w y, w z, w)`.

pub mod basis;
mod error;
mod grid;
mod interpolate;
mod surface;

pub use error::{Direction, NurbsError};
pub use grid::sample_parameters;
pub use interpolate::{interpolate, Interpolated, MIN_PARAMETER_GAP};
pub use surface::{
    clamped_uniform_knots, Surface, SurfaceDerivatives, DEGENERATE_DERIVATIVE, FALLBACK_NORMAL,
    NORMAL_FALLBACK_STEPS, PARALLEL_TANGENTS,
};

/// Highest supported degree in either direction. Fault surfaces rarely need
/// more than 3; 7 bounds the fixed-size stack buffers used by evaluation so
/// that no evaluation allocates.
pub const MAX_DEGREE: usize = 7;

/// Size of the per-direction basis buffers (`MAX_DEGREE + 1` functions).
pub const MAX_ORDER: usize = MAX_DEGREE + 1;
