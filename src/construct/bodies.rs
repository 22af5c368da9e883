//! The fault-bodies stage: each fault's NURBS surface, its sampled grid and
//! body, and the body clipped to the bounds (still closed: the cuts are
//! capped). Each fault is independent here (interactions come with the cut
//! stage), so faults are built in parallel with rayon; results are collected
//! in construction order, and every number depends only on the fault's own
//! data, so the bytes are the same for any thread count.

use rayon::prelude::*;

use super::failure::{all_or_errors, AtFault, Failed};
use super::interact::Portion;
use super::surface;
use crate::check::{Checked, Resolved};
use crate::diag::Diagnostic;
use crate::geometry::body::{self, Body, Fold, Sheet};
use crate::geometry::clip;
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::sampled::SurfaceGrid;
use crate::model::{Aabb, FaultId, PerFault};

/// One fault's geometry before assembly.
pub(super) struct FaultGeometry {
    pub id: FaultId,
    /// The mid-surface samples the body was built from: empty from the body
    /// on, made again for the stages that read it (`grids.rs`).
    pub grid: SurfaceGrid,
    /// The grid's sample counts `(nu, nv)`.
    pub samples: (usize, usize),
    /// The mean distance between neighbouring samples (the validity check's
    /// scale).
    pub spacing: f64,
    /// The body as built, its mesh clipped to the bounds once the clip stage
    /// has run (its `stats` and `folds` stay those of the whole body).
    pub body: Body,
    /// Where each fold is, in model coordinates (taken before clipping).
    pub fold_centres: Vec<Option<[f64; 3]>>,
}

/// The mid-surface of every fault, in construction order.
pub(super) fn surfaces(checked: &Checked) -> Result<Vec<Surface>, Vec<Diagnostic>> {
    let model = checked.model();
    let made: Vec<Result<Surface, Diagnostic>> = checked
        .plan
        .order
        .par_iter()
        .map(|&id| surface::surface(model.fault(id)).at_fault(checked, id, Failed::Surface))
        .collect();
    all_or_errors(made)
}

/// Every fault's sampled grid and body, in construction order.
pub(super) fn bodies(
    checked: &Checked,
    surfaces: &[Surface],
) -> Result<Vec<FaultGeometry>, Vec<Diagnostic>> {
    let model = checked.model();
    let made: Vec<Result<FaultGeometry, Diagnostic>> = checked
        .plan
        .order
        .par_iter()
        .zip(surfaces)
        .map(|(&id, s)| {
            let fault = model.fault(id);
            let (nu, nv) = super::extend::samples(fault, s);
            let grid = s.grid(nu, nv, true);
            body::body(&grid, fault.thickness)
                .map(|body| FaultGeometry {
                    id,
                    fold_centres: body
                        .folds
                        .iter()
                        .map(|f| fold_centre(&body, (grid.nu, grid.nv), f))
                        .collect(),
                    body,
                    samples: (grid.nu, grid.nv),
                    spacing: super::validity::sample_spacing(&grid),
                    // Not held for every fault at once beside the bodies.
                    grid: SurfaceGrid::default(),
                })
                .at_fault(checked, id, Failed::Body)
        })
        .collect();
    all_or_errors(made)
}

/// Clips each body to the bounds grown by how far the cuts can move its
/// parts (so that a displaced part still fills the bounds); a body the
/// interactions leave as it is, to the bounds at once. The parts are clipped
/// to the bounds themselves after the interactions ([`clip_parts`]).
pub(super) fn clip_bodies(
    checked: &Checked,
    bounds: &Aabb,
    geometry: &mut [FaultGeometry],
) -> Result<(), Vec<Diagnostic>> {
    let model = checked.model();
    let margins = interaction_margins(checked);
    let touched = touched(checked);
    let clipped: Vec<Result<(), Diagnostic>> = geometry
        .par_iter_mut()
        .map(|g| {
            let (min, max) = if touched[g.id] {
                grown(&g.body.mesh, bounds, margins[g.id])
            } else {
                (bounds.min, bounds.max)
            };
            let closed = model.fault(g.id).thickness > 0.0;
            clip::clip_in_place(&mut g.body.mesh, min, max, closed).at_fault(
                checked,
                g.id,
                Failed::Clip,
            )
        })
        .collect();
    all_or_errors(clipped).map(|_| ())
}

/// Clips every part left by the interactions to the bounds, dropping those
/// left empty.
pub(super) fn clip_parts(
    checked: &Checked,
    bounds: &Aabb,
    geometry: &[FaultGeometry],
    parts: &mut [Vec<Portion>],
) -> Result<(), Vec<Diagnostic>> {
    let model = checked.model();
    let clipped: Vec<Result<(), Diagnostic>> = parts
        .par_iter_mut()
        .zip(geometry)
        .map(|(portions, g)| {
            let closed = model.fault(g.id).thickness > 0.0;
            for p in portions.iter_mut() {
                clip::clip_in_place(&mut p.mesh, bounds.min, bounds.max, closed).at_fault(
                    checked,
                    g.id,
                    Failed::PartClip,
                )?;
            }
            portions.retain(|p| !p.mesh.triangles.is_empty());
            Ok(())
        })
        .collect();
    all_or_errors(clipped).map(|_| ())
}

/// The box a body is clipped to before the interactions: the bounds grown
/// by `margin`, except on a side where the body reaches less than `margin`
/// past that. The clip only saves the interactions work (the bounds clip
/// after them is exact), and a body ending just past a face (a fault drawn
/// to the bounds' edge plus the margin) would be cut through its rim into
/// caps of slivers.
fn grown(mesh: &TriMesh, bounds: &Aabb, margin: f64) -> ([f64; 3], [f64; 3]) {
    let min = bounds.min.map(|c| c - margin);
    let max = bounds.max.map(|c| c + margin);
    let Some((lo, hi)) = mesh.bounding_box() else {
        return (min, max);
    };
    let (mut min, mut max) = (min, max);
    for k in 0..3 {
        if lo[k] >= min[k] - margin {
            min[k] = min[k].min(lo[k]);
        }
        if hi[k] <= max[k] + margin {
            max[k] = max[k].max(hi[k]);
        }
    }
    (min, max)
}

/// Per fault: whether the interactions change its body (it is cut, it
/// abuts another, or a younger fault that cuts something may move it with
/// its hanging-wall block: see `kinematics`). The others are clipped to the
/// bounds once, before the consistency checks, which then see the body the
/// output gets.
pub(super) fn touched(checked: &Checked) -> PerFault<bool> {
    let mut touched = PerFault::filled(checked.model().faults.len(), false);
    for r in &checked.plan.relations {
        match *r {
            Resolved::Cut { older, .. } => touched[older] = true,
            Resolved::Abut { younger, .. } => touched[younger] = true,
            Resolved::After { .. } => {}
        }
    }
    let movers = movers(checked);
    for &x in &checked.plan.order {
        touched[x] |= movers[x].0 > 0;
    }
    touched
}

/// Per fault: how many younger faults that cut something (and do not abut
/// it) may move it with their fields, and the sum of their largest slips.
fn movers(checked: &Checked) -> PerFault<(usize, f64)> {
    let plan = &checked.plan;
    let n = checked.model().faults.len();
    let norm = |s: [f64; 3]| (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    // By rank: the largest slip of each fault that cuts something.
    let mut slip: Vec<Option<f64>> = vec![None; n];
    for r in &plan.relations {
        if let Resolved::Cut {
            younger, slip: s, ..
        } = *r
        {
            let e = slip[plan.rank[younger]].get_or_insert(0.0);
            *e = e.max(norm(s));
        }
    }
    let mut out = PerFault::filled(n, (0, 0.0));
    let mut suffix = (0usize, 0.0f64);
    for (rx, &x) in plan.order.iter().enumerate().rev() {
        out[x] = suffix;
        if let Some(s) = slip[rx] {
            suffix = (suffix.0 + 1, suffix.1 + s);
        }
    }
    for r in &plan.relations {
        if let Resolved::Abut { younger, older } = *r {
            if let Some(s) = slip[plan.rank[younger]] {
                let e = &mut out[older];
                *e = (e.0.saturating_sub(1), (e.1 - s).max(0.0));
            }
        }
    }
    out
}

/// Per fault: how far its parts can be moved by the fields of younger
/// faults (each moves a hanging wall by at most its slip, and the moves add
/// up), plus the largest thickness.
fn interaction_margins(checked: &Checked) -> PerFault<f64> {
    let model = checked.model();
    let thick = model.faults.iter().map(|f| f.thickness).fold(0.0, f64::max);
    let mut margins = PerFault::filled(model.faults.len(), thick);
    let movers = movers(checked);
    for &x in &checked.plan.order {
        margins[x] += movers[x].1;
    }
    margins
}

/// The upper or lower sheet vertex at the middle of a fold's sample range.
/// (The body's mesh starts with the upper sheet's samples, then the lower's.)
fn fold_centre(body: &Body, (nu, nv): (usize, usize), fold: &Fold) -> Option<[f64; 3]> {
    let i = (fold.u_range[0] + fold.u_range[1]) / 2;
    let j = (fold.v_range[0] + fold.v_range[1]) / 2;
    let n = nu * nv;
    let offset = match fold.sheet {
        Sheet::Upper => 0,
        Sheet::Lower => n,
    };
    body.mesh.positions.get(offset + i * nv + j).copied()
}
