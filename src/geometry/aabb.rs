//! The one axis-aligned box of the crate: the model's clip bounds, a fault
//! body's extent while it is built, a clip's running bounds and the nodes of
//! a box tree (`bvh::Bvh`) are all an [`Aabb`].
//!
//! Boxes are closed: boxes that only touch overlap. A box may be empty
//! ([`Aabb::EMPTY`], `min > max`); the model's bounds are checked to have
//! `min < max` on every axis when they are lowered.

use super::vec3::{norm, sub};

/// A closed axis-aligned box `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    /// The box of no points (the identity of [`union`](Self::union) and of
    /// [`include`](Self::include)).
    pub const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// The box of `points` ([`Aabb::EMPTY`] for none), as a union of point
    /// boxes.
    pub fn of_points(points: &[[f64; 3]]) -> Aabb {
        points
            .iter()
            .fold(Aabb::EMPTY, |b, p| b.union(&Aabb { min: *p, max: *p }))
    }

    /// The smallest box holding all points, or `None` for no points.
    pub fn around(points: impl IntoIterator<Item = [f64; 3]>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let mut b = Aabb {
            min: first,
            max: first,
        };
        for p in it {
            for ((lo, hi), c) in b.min.iter_mut().zip(b.max.iter_mut()).zip(p) {
                *lo = lo.min(c);
                *hi = hi.max(c);
            }
        }
        Some(b)
    }

    /// Extends the box by `p`, with plain comparisons: faster than
    /// `f64::min` on the hot paths that run it per vertex (a body's samples,
    /// a clip's output), and a NaN coordinate leaves the box as it was.
    #[inline(always)]
    pub fn include(&mut self, p: [f64; 3]) {
        let lesser = |a: f64, b: f64| if b < a { b } else { a };
        let greater = |a: f64, b: f64| if b > a { b } else { a };
        let (lo, hi) = (self.min, self.max);
        self.min = [
            lesser(lo[0], p[0]),
            lesser(lo[1], p[1]),
            lesser(lo[2], p[2]),
        ];
        self.max = [
            greater(hi[0], p[0]),
            greater(hi[1], p[1]),
            greater(hi[2], p[2]),
        ];
    }

    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: [0, 1, 2].map(|k| self.min[k].min(o.min[k])),
            max: [0, 1, 2].map(|k| self.max[k].max(o.max[k])),
        }
    }

    /// The closed boxes share a point.
    pub fn overlaps(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.min[k] <= o.max[k] && o.min[k] <= self.max[k])
    }

    /// `o` lies in this closed box.
    pub fn contains(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.min[k] <= o.min[k] && o.max[k] <= self.max[k])
    }

    /// Squared distance between the boxes (0 if they overlap): a lower bound
    /// for the squared distance of anything inside them.
    pub fn distance2(&self, o: &Aabb) -> f64 {
        (0..3)
            .map(|k| {
                let g = (o.min[k] - self.max[k])
                    .max(self.min[k] - o.max[k])
                    .max(0.0);
                g * g
            })
            .sum()
    }

    pub fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.max[k] - self.min[k])
    }

    /// Half the surface area: the cost a tree traversal weighs boxes by.
    pub fn half_area(&self) -> f64 {
        let e = self.extent();
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }

    pub fn centre(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| (self.min[k] + self.max[k]) / 2.0)
    }

    /// Length of the diagonal: the model size that relative tolerances refer to.
    pub fn diagonal(&self) -> f64 {
        (0..3)
            .map(|k| (self.max[k] - self.min[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// The larger of the diagonal and the largest coordinate magnitude: the
    /// scale of relative tolerances on a body that may sit far from the
    /// origin (world coordinates).
    pub fn scale(&self) -> f64 {
        let (lo, hi) = (self.min, self.max);
        let magnitude = (0..3).fold(0.0f64, |m, k| m.max(lo[k].abs()).max(hi[k].abs()));
        norm(sub(hi, lo)).max(magnitude)
    }
}
