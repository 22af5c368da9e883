//! Where a sampled fault surface meets a cutting zone: signed distances of
//! its samples to the zone's mid-surface, the traces of level sets of those
//! distances, and the offset a displacement opens across the zone
//! (Vector-Link, measured). The construction's cut stage measures each cut
//! with these.

use super::cut::{self, Zone};
use super::mesh::TriMesh;
use super::sampled::SurfaceGrid;
use super::trace;
use super::vec3::{add, dist, dot, norm, scale, sub, unit};

/// An axis-aligned box as (min, max) corners.
pub type Bounds = ([f64; 3], [f64; 3]);

/// A cutting zone `y` and the box the traces are kept inside (everywhere
/// without one).
#[derive(Clone, Copy)]
pub struct Junction<'a> {
    pub y: &'a Zone<'a>,
    pub bounds: Option<Bounds>,
}

/// How the hanging-wall side of the older surface is moved by a cut.
#[derive(Clone, Debug)]
pub enum Displacement {
    /// Moved rigidly by the slip (a large cut).
    Rigid { slip: [f64; 3] },
    /// Dragged across the zone, reaching `reach` beyond its faces (a small cut).
    Drag { slip: [f64; 3], reach: f64 },
    /// Moved to `positions` (one per sample) by a field whose slip is
    /// `slip` times `share` where X meets the zone (a taper).
    Moved {
        slip: [f64; 3],
        share: f64,
        positions: Vec<[f64; 3]>,
    },
}

/// A segment of a trace on Y, inside the bounds.
pub struct TracePiece {
    pub segment: [[f64; 3]; 2],
    /// Both ends project onto Y proper (not its continuation).
    pub on_y: bool,
    /// Y's normal at the first end's foot.
    pub normal: [f64; 3],
    /// The foot point on Y's mid-surface of each end.
    pub feet: [[f64; 3]; 2],
}

/// Signed distances to Y's mid-surface of a sampled surface (`nu` x `nv`
/// samples), for its traces at `levels`: exact (from the foot) where a level
/// may be within two sample spacings (the distance changes by at most about
/// twice the distance moved, allowing for Y's tangent continuation past its
/// edges), so both ends of every grid edge that crosses a level are exact.
/// Elsewhere the value is only on the right side of every level: the quick
/// distance from the nearest sample's tangent plane, or, where the last
/// point valued is far enough from every level, that point's value.
pub fn distances(
    nu: usize,
    nv: usize,
    positions: &[[f64; 3]],
    y: &Zone,
    levels: &[f64],
) -> Vec<f64> {
    let near = 2.0 * spacing(nu, nv, positions) + y.proj.margin();
    let clear = |d: f64, by: f64| levels.iter().all(|&l| (d - l).abs() > by);
    let mut hint = (0, 0);
    // The last point valued, its value and the value's error bound.
    let mut last: Option<([f64; 3], f64, f64)> = None;
    positions
        .iter()
        .map(|&p| {
            if let Some((q, dq, err)) = last {
                if clear(dq, 2.0 * dist(p, q) + near + err) {
                    return dq;
                }
            }
            let quick = y.proj.side_hint(p, &mut hint);
            let err = y.proj.hint_error(quick);
            let (d, err) = if clear(quick, near.max(err)) {
                (quick, err)
            } else {
                (y.proj.foot_near(p, &mut hint).distance, 0.0)
            };
            last = Some((p, d, err));
            d
        })
        .collect()
}

/// The largest distance between neighbouring samples of a grid.
fn spacing(nu: usize, nv: usize, positions: &[[f64; 3]]) -> f64 {
    let at = |i: usize, j: usize| positions[i * nv + j];
    let mut s: f64 = 0.0;
    for i in 0..nu {
        for j in 0..nv {
            if i + 1 < nu {
                s = s.max(dist(at(i, j), at(i + 1, j)));
            }
            if j + 1 < nv {
                s = s.max(dist(at(i, j), at(i, j + 1)));
            }
        }
    }
    s
}

impl Junction<'_> {
    /// Where a sampled surface crosses `d = level` of Y, inside the bounds.
    pub fn level_trace(
        &self,
        (nu, nv): (usize, usize),
        positions: &[[f64; 3]],
        d: &[f64],
        level: f64,
    ) -> Vec<TracePiece> {
        let values: Vec<f64> = d.iter().map(|x| x - level).collect();
        let mut hint = (0, 0);
        trace::zero_segments(nu, nv, positions, &values)
            .into_iter()
            .filter(|s| within(self.bounds, s[0]) && within(self.bounds, s[1]))
            .map(|s| {
                let f0 = self.y.proj.foot_near(s[0], &mut hint);
                let f1 = self.y.proj.foot_near(s[1], &mut hint);
                TracePiece {
                    segment: s,
                    on_y: f0.inside && f1.inside,
                    normal: f0.normal,
                    feet: [f0.point, f1.point],
                }
            })
            .collect()
    }

    /// Vector-Link, measured: the hanging-wall side of X (sampled as `g`) as
    /// the cut displaced it and X undisplaced, both crossing the same face of
    /// Y (`level`: the hanging-wall face for a large cut, the drag's reach
    /// for a small one); their traces, footed onto Y, differ by the
    /// displacement alone (the traces of one surface on two faces would also
    /// differ by the thickness over the angle between the faults). `d` are
    /// X's distances, exact near `level`. Returns the median distance of the
    /// displaced trace's points from the undisplaced trace, and the slip's
    /// component across that trace, which it should equal.
    pub fn offset(
        &self,
        g: &SurfaceGrid,
        d: &[f64],
        moved: Displacement,
        level: f64,
    ) -> (Option<f64>, Option<f64>) {
        let y = self.y;
        let (slip, positions) = match moved {
            Displacement::Moved {
                slip,
                share,
                positions,
            } => (scale(slip, share), positions),
            Displacement::Rigid { slip } => (
                slip,
                g.positions
                    .iter()
                    .map(|&p| add(p, slip))
                    .collect::<Vec<_>>(),
            ),
            Displacement::Drag { slip, reach } => {
                let mut m = TriMesh {
                    positions: g.positions.clone(),
                    normals: g.normals.clone(),
                    triangles: Vec::new(),
                };
                cut::drag(&mut m, y, slip, reach, None);
                (slip, m.positions)
            }
        };
        let dm = distances(g.nu, g.nv, &positions, y, &[level]);
        let feet = |t: Vec<TracePiece>| -> Vec<[[f64; 3]; 2]> {
            t.into_iter().filter(|t| t.on_y).map(|t| t.feet).collect()
        };
        let hw = feet(self.level_trace((g.nu, g.nv), &positions, &dm, level));
        let fw = feet(self.level_trace((g.nu, g.nv), &g.positions, d, level));
        if hw.is_empty() || fw.is_empty() {
            return (None, None);
        }
        // Across the undisplaced trace: the slip without its component along it.
        let along = fw.iter().map(|s| sub(s[1], s[0])).fold([0.0; 3], |acc, e| {
            let e = if dot(acc, e) < 0.0 { scale(e, -1.0) } else { e };
            add(acc, e)
        });
        let expected = unit(along).map(|t| norm(sub(slip, scale(t, dot(slip, t)))));
        // The median: robust to the ends, where the bounds trim the two traces
        // differently.
        let mut ds: Vec<f64> = hw
            .iter()
            .map(|s| trace::distance_to(&fw, s[0]))
            .filter(|d| d.is_finite())
            .collect();
        ds.sort_by(f64::total_cmp);
        (ds.get(ds.len() / 2).copied(), expected)
    }
}

/// Whether `p` lies in the closed box (everywhere without one).
fn within(bounds: Option<Bounds>, p: [f64; 3]) -> bool {
    bounds.is_none_or(|(lo, hi)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]))
}
