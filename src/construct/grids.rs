//! The sampled mid-surfaces, held only by the stages that read them.
//!
//! A fault's grid (positions and normals, 48 bytes a sample: 0.6 GB for
//! 1,000 faults at 160 x 80) is read to build its body, by the
//! interactions and by the fault blocks, and by nothing in between: the
//! consistency checks and the validity check read the bodies and parts. A
//! grid is the same bits every time it is evaluated (`Surface::grid` does
//! the same operations in the same order for any split and kernel), so the
//! bodies stage drops each grid once its body is built (keeping its sample
//! counts and spacing), and the grids are evaluated again for the
//! interactions and for the blocks, and dropped after each: a fraction of a
//! second instead of holding them through the peaks of the bodies and the
//! checks.

use rayon::prelude::*;

use super::bodies::FaultGeometry;
use crate::geometry::nurbs::Surface;
use crate::geometry::sampled::SurfaceGrid;

/// Drops every fault's grid (its sample counts stay in `samples`).
pub(super) fn drop_grids(geometry: &mut [FaultGeometry]) {
    for g in geometry {
        g.grid = SurfaceGrid::default();
    }
}

/// Each fault's grid again, from its surface (as extended) and its sample
/// counts, in construction order.
pub(super) fn sampled(surfaces: &[Surface], samples: &[(usize, usize)]) -> Vec<SurfaceGrid> {
    surfaces
        .par_iter()
        .zip(samples)
        .map(|(s, &(nu, nv))| s.grid(nu, nv, true))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fault `a` is extended to reach `b` (its surface grows a strip and
    /// its samples are counted on the extended surface); `c` is curved.
    const SOURCE: &str = "model { bounds (-10, -10, -1500) to (4000, 2010, 10); resolution 41 x 11; }\n\
         fault a { degree 1 x 1; thickness 4; control { (0, 0, 0) (0, 2000, 0); (2000, 0, -500) (2000, 2000, -500); } }\n\
         fault b { degree 1 x 1; thickness 20; control { (3000, -100, 100) (3000, 2100, 100); (3000, -100, -1600) (3000, 2100, -1600); } }\n\
         fault c { resolution 37 x 23; degree 1 x 2; control { (500, 0, 0) (520, 1000, -50) (500, 2000, 0); (900, 0, -700) (950, 1000, -760) (900, 2000, -700); } }\n\
         a abuts b extend;\n";

    #[test]
    fn a_grid_made_again_is_the_grid_the_body_was_built_from() {
        let (checked, diags) = crate::check(SOURCE);
        let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
        let mut surfaces = super::super::bodies::surfaces(&checked).expect("surfaces");
        let extended = super::super::extend::extend_all(&checked, &mut surfaces).expect("extends");
        assert_eq!(extended.len(), 1, "the abut is extended");
        let geometry = super::super::bodies::bodies(&checked, &surfaces).expect("bodies");
        // What the bodies were built from, evaluated as the bodies stage does.
        let built: Vec<SurfaceGrid> = checked
            .plan
            .order
            .iter()
            .zip(&surfaces)
            .map(|(&id, s)| {
                let (nu, nv) = super::super::extend::samples(checked.model().fault(id), s);
                s.grid(nu, nv, true)
            })
            .collect();
        assert!(geometry.iter().all(|g| g.grid.positions.is_empty()));
        let samples: Vec<(usize, usize)> = geometry.iter().map(|g| g.samples).collect();
        let again = sampled(&surfaces, &samples);
        assert_eq!(again.len(), 3);
        for (a, b) in again.iter().zip(&built) {
            assert_eq!((a.nu, a.nv), (b.nu, b.nv));
            assert!(!a.positions.is_empty());
            let bits = |g: &SurfaceGrid| -> Vec<u64> {
                g.positions
                    .iter()
                    .chain(&g.normals)
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect()
            };
            assert_eq!(bits(a), bits(b));
        }
    }
}
