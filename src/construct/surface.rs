//! A fault's NURBS surface from its checked net: the control net as given, or,
//! for `through`, the net back-calculated so that the surface passes through
//! the observed points (the paper's back-calculation, global interpolation).

use crate::geometry::nurbs::{interpolate, NurbsError, Surface};
use crate::model::{Fault, Net};

/// The mid-surface of `fault`. Weights left out in the source are 1; on a
/// `through` grid a given weight is set on the matching control point after
/// interpolation, as docs/language.md says (so the surface no longer passes exactly
/// through that point).
pub fn surface(fault: &Fault) -> Result<Surface, NurbsError> {
    let (p, q) = fault.degree;
    match &fault.net {
        Net::Control {
            grid,
            knots_u,
            knots_v,
        } => {
            let weights: Vec<f64> = grid.weights.iter().map(|w| w.unwrap_or(1.0)).collect();
            let points = grid.points.clone();
            match (knots_u, knots_v) {
                (None, None) => {
                    Surface::clamped_uniform(p, q, grid.rows, grid.cols, points, weights)
                }
                _ => {
                    let ku = knots_u.clone().unwrap_or_else(|| {
                        crate::geometry::nurbs::clamped_uniform_knots(grid.rows, p)
                    });
                    let kv = knots_v.clone().unwrap_or_else(|| {
                        crate::geometry::nurbs::clamped_uniform_knots(grid.cols, q)
                    });
                    Surface::new(p, q, ku, kv, grid.rows, grid.cols, points, weights)
                }
            }
        }
        Net::Through { grid } => {
            let mut fit = interpolate(&grid.points, grid.rows, grid.cols, p, q)?;
            if grid.weights.iter().any(Option::is_some) {
                let weights: Vec<f64> = grid.weights.iter().map(|w| w.unwrap_or(1.0)).collect();
                fit.apply_weights(&weights)?;
            }
            Ok(fit.surface)
        }
    }
}
