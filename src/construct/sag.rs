//! Chord sag: how far a fault's mesh, drawn through its samples, strays from
//! its NURBS surface between them. A younger fault that ends on (or is cut
//! by) an older one gets a face on the older one's exact NURBS surface (the
//! cut projects onto it), so where the older one's chords sag by more than
//! the tolerance the younger part pokes through them: an overlap that no
//! relation fixes, only a finer resolution of the older fault
//! (docs/validity.md, "Mesh sag or a missing relation").

use crate::geometry::foot::Projector;
use crate::geometry::nurbs::{sample_parameters, Surface};
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::vec3::{cross, dist, dist2, dot, sub, unit};
use crate::model::RESOLUTION_RANGE;

/// The largest sag of a fault's mesh along u (edges from sample (i, j) to
/// (i+1, j)) and along v (from (i, j) to (i, j+1)). Sag grows with the
/// square of the sample spacing, so each direction's count can be chosen
/// on its own.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sag {
    pub along_u: f64,
    pub along_v: f64,
}

/// A fault's surface with the parameters of its grid's samples.
pub struct Chords<'a> {
    surface: &'a Surface,
    grid: &'a SurfaceGrid,
    pu: Vec<f64>,
    pv: Vec<f64>,
}

impl<'a> Chords<'a> {
    /// `grid` must be `surface` sampled on its full domain (the body's grid).
    pub fn new(surface: &'a Surface, grid: &'a SurfaceGrid) -> Chords<'a> {
        let (u0, u1) = surface.domain_u();
        let (v0, v1) = surface.domain_v();
        Chords {
            surface,
            grid,
            pu: sample_parameters(grid.nu, u0, u1),
            pv: sample_parameters(grid.nv, v0, v1),
        }
    }

    fn at(&self, i: usize, j: usize) -> [f64; 3] {
        self.grid.positions[self.grid.index(i, j)]
    }

    /// How far the surface at parameters `(u, v)` lies off the middle of
    /// the chord from `a` to `b`, along the surface normal there: the
    /// tangential part is only the parameterisation's uneven speed, not a
    /// gap between mesh and surface.
    fn off_chord(&self, (u, v): (f64, f64), a: [f64; 3], b: [f64; 3]) -> f64 {
        let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
        let [p, du, dv] = self.surface.first_partials(u, v);
        match unit(cross(du, dv)) {
            Some(n) => dot(sub(p, mid), n).abs(),
            None => dist(p, mid),
        }
    }

    fn edge_u(&self, i: usize, j: usize) -> f64 {
        let u = 0.5 * (self.pu[i] + self.pu[i + 1]);
        self.off_chord((u, self.pv[j]), self.at(i, j), self.at(i + 1, j))
    }

    fn edge_v(&self, i: usize, j: usize) -> f64 {
        let v = 0.5 * (self.pv[j] + self.pv[j + 1]);
        self.off_chord((self.pu[i], v), self.at(i, j), self.at(i, j + 1))
    }

    /// The surface at the middle of cell (i, j) against the middle of the
    /// diagonal the body splits the cell along (the shorter one on the
    /// mid-surface; both on a tie).
    fn middle(&self, i: usize, j: usize) -> f64 {
        let uv = (
            0.5 * (self.pu[i] + self.pu[i + 1]),
            0.5 * (self.pv[j] + self.pv[j + 1]),
        );
        let (a, b, c, d) = (
            self.at(i, j),
            self.at(i + 1, j),
            self.at(i + 1, j + 1),
            self.at(i, j + 1),
        );
        let (ac, bd) = (dist2(a, c), dist2(b, d));
        let on_ac = self.off_chord(uv, a, c);
        let on_bd = self.off_chord(uv, b, d);
        if ac < bd {
            on_ac
        } else if bd < ac {
            on_bd
        } else {
            on_ac.max(on_bd)
        }
    }

    /// The largest sag of the whole mesh, per direction.
    pub fn whole(&self) -> Sag {
        let (nu, nv) = (self.grid.nu, self.grid.nv);
        let mut sag = Sag::default();
        for i in 0..nu {
            for j in 0..nv {
                if i + 1 < nu {
                    sag.along_u = sag.along_u.max(self.edge_u(i, j));
                }
                if j + 1 < nv {
                    sag.along_v = sag.along_v.max(self.edge_v(i, j));
                }
            }
        }
        sag
    }

    /// The largest sag (edges and middles) of the cells around the foot of
    /// `p`: the cell it falls in and its neighbours, which covers a part
    /// moved from its place by slips of less than a cell.
    pub fn near(&self, p: [f64; 3]) -> f64 {
        let (nu, nv) = (self.grid.nu, self.grid.nv);
        if nu < 2 || nv < 2 || self.grid.positions.len() != nu * nv {
            return 0.0;
        }
        let foot = Projector::new(self.surface, self.grid).foot(p);
        let cell = |ps: &[f64], t: f64| ps.partition_point(|&x| x <= t).clamp(1, ps.len() - 1) - 1;
        let (ci, cj) = (cell(&self.pu, foot.u), cell(&self.pv, foot.v));
        let mut worst: f64 = 0.0;
        for i in ci.saturating_sub(1)..=(ci + 1).min(nu - 2) {
            for j in cj.saturating_sub(1)..=(cj + 1).min(nv - 2) {
                worst = worst
                    .max(self.middle(i, j))
                    .max(self.edge_u(i, j).max(self.edge_u(i, j + 1)))
                    .max(self.edge_v(i, j).max(self.edge_v(i + 1, j)));
            }
        }
        worst
    }
}

/// The `resolution u x v` that brings a fault's sag `sag` (measured on its
/// grid, drawn at `declared`) within `tolerance`: each direction whose sag
/// is above half the tolerance (so that a cell's middle, which sags by about
/// both, stays within it) gets its intervals multiplied by
/// `sqrt(sag / (tolerance / 2))`, rounded up to a multiple of ten samples.
/// `None` when the sag is already within it, or the counts would leave the
/// resolution range.
pub fn resolution_for(sag: Sag, declared: (u32, u32), tolerance: f64) -> Option<(u32, u32)> {
    let target = 0.5 * tolerance;
    let more = |n: u32, s: f64| -> Option<u32> {
        if !s.is_finite() || s <= target {
            return Some(n);
        }
        let k = (s / target).sqrt();
        let want = 1.0 + ((n.max(2) - 1) as f64 * k).ceil();
        let rounded = (want / 10.0).ceil() * 10.0;
        (rounded <= *RESOLUTION_RANGE.end() as f64).then_some(rounded as u32)
    };
    let counts = (
        more(declared.0, sag.along_u)?,
        more(declared.1, sag.along_v)?,
    );
    (counts != declared).then_some(counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_resolution_scales_each_direction_by_the_root_of_its_sag() {
        let sag = Sag {
            along_u: 0.0001,
            along_v: 0.0016,
        };
        // v: 79 intervals x sqrt(1.6 / 0.5) = 141.3 -> 143 samples -> 150.
        assert_eq!(resolution_for(sag, (30, 80), 0.001), Some((30, 150)));
        assert_eq!(resolution_for(Sag::default(), (30, 80), 0.001), None);
        let huge = Sag {
            along_u: 1.0,
            along_v: 0.0,
        };
        assert_eq!(resolution_for(huge, (300, 80), 0.001), None);
    }
}
