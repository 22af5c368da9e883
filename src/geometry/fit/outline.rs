//! The data's outline in the fit's plane, and the parameterisation that makes
//! a fitted surface end there (`extent hull`).
//!
//! The outline is the convex hull of the projected points, grown by a margin.
//! Rather than trimming a rectangular surface (every body, cut and abut
//! downstream is built on a rectangular parameter grid with four rim
//! strips), the parameters are warped so that the rectangle's edges follow
//! the outline: `u` runs along strike over the grown hull's extent, and at
//! each `u` the parameter `v` runs from the hull's lower chain to its upper
//! chain, each pushed out by the margin. The fitted surface is then a
//! rectangle in parameters whose rim lies on the grown outline: a finite
//! fault whose tip line follows its data, not a rectangle overhanging them
//! by kilometres. The ends along strike are cut square across the plane,
//! `margin` beyond the data's last point, where the surface is still at
//! least twice the margin wide (so no row of the net collapses).

type P2 = [f64; 2];

/// The convex hull as two chains from its leftmost to its rightmost point
/// (by the first coordinate): the lower and the upper, each strictly
/// increasing in the first coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    lower: Vec<P2>,
    upper: Vec<P2>,
}

impl Outline {
    /// The hull of `points` (Andrew's monotone chain on the points in
    /// coordinate order, so the same set gives the same hull whatever order
    /// it came in); `None` for fewer than three points not on a line.
    pub fn of(points: &[P2]) -> Option<Outline> {
        let mut pts = points.to_vec();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        pts.dedup();
        let lower = chain(pts.iter().copied());
        let mut upper = chain(pts.iter().rev().copied());
        upper.reverse();
        let (lower, upper) = (monotone(lower, f64::min), monotone(upper, f64::max));
        let outline = Outline { lower, upper };
        (outline.lower.len() >= 2 && outline.upper.len() >= 2 && outline.area() > 0.0)
            .then_some(outline)
    }

    /// The hull's area (the integral of the upper chain less the lower).
    pub fn area(&self) -> f64 {
        let integral = |c: &[P2]| {
            c.windows(2)
                .map(|w| 0.5 * (w[1][0] - w[0][0]) * (w[0][1] + w[1][1]))
                .sum::<f64>()
        };
        integral(&self.upper) - integral(&self.lower)
    }

    /// The first coordinate's range.
    fn span(&self) -> (f64, f64) {
        (self.lower[0][0], self.lower[self.lower.len() - 1][0])
    }

    /// Parameters in [0, 1]^2 of each point in the outline grown by
    /// `margin` (> 0): see the module docs.
    pub fn params(&self, points: &[P2], margin: f64) -> Vec<P2> {
        let (a0, a1) = self.span();
        let (lo, len) = (a0 - margin, a1 - a0 + 2.0 * margin);
        points
            .iter()
            .map(|p| {
                let a = p[0].clamp(a0, a1);
                let bottom = along(&self.lower, a) - margin;
                let top = along(&self.upper, a) + margin;
                let v = (p[1] - bottom) / (top - bottom);
                [((p[0] - lo) / len).clamp(0.0, 1.0), v.clamp(0.0, 1.0)]
            })
            .collect()
    }

    /// The extent of the grown outline along each direction.
    pub fn extent(&self, margin: f64) -> [f64; 2] {
        let (a0, a1) = self.span();
        let b = |c: &[P2], pick: fn(f64, f64) -> f64, start: f64| {
            c.iter().map(|p| p[1]).fold(start, pick)
        };
        let (b0, b1) = (
            b(&self.lower, f64::min, f64::INFINITY),
            b(&self.upper, f64::max, f64::NEG_INFINITY),
        );
        [a1 - a0 + 2.0 * margin, b1 - b0 + 2.0 * margin]
    }
}

/// One chain of the monotone-chain hull: points kept while they turn left.
fn chain(points: impl Iterator<Item = P2>) -> Vec<P2> {
    let turn = |o: P2, a: P2, b: P2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut out: Vec<P2> = Vec::new();
    for p in points {
        while out.len() >= 2 && turn(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
            out.pop();
        }
        out.push(p);
    }
    out
}

/// A chain with one point per first coordinate: of points above one another
/// (a side of the hull across the plane), the one `pick` prefers.
fn monotone(chain: Vec<P2>, pick: fn(f64, f64) -> f64) -> Vec<P2> {
    let mut out: Vec<P2> = Vec::with_capacity(chain.len());
    for p in chain {
        match out.last_mut() {
            Some(q) if q[0] == p[0] => q[1] = pick(q[1], p[1]),
            _ => out.push(p),
        }
    }
    out
}

/// The chain's second coordinate at first coordinate `a` (within its range).
fn along(chain: &[P2], a: f64) -> f64 {
    let k = chain.partition_point(|p| p[0] < a);
    if k == 0 {
        return chain[0][1];
    }
    if k == chain.len() {
        return chain[k - 1][1];
    }
    let (p, q) = (chain[k - 1], chain[k]);
    p[1] + (a - p[0]) / (q[0] - p[0]) * (q[1] - p[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_has_its_area_whatever_the_order_and_inner_points() {
        let mut pts = vec![[0.0, 0.0], [4.0, 0.0], [0.0, 2.0], [1.0, 0.5], [2.0, 0.0]];
        let o = Outline::of(&pts).expect("a hull");
        assert_eq!(o.area(), 4.0);
        pts.reverse();
        assert_eq!(Outline::of(&pts), Some(o));
        assert_eq!(Outline::of(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), None);
    }

    #[test]
    fn parameters_run_across_the_grown_outline() {
        // The triangle (0,0) (4,0) (0,2): at a = 2 it spans b in [0, 1].
        let o = Outline::of(&[[0.0, 0.0], [4.0, 0.0], [0.0, 2.0]]).expect("a hull");
        let uv = o.params(&[[2.0, 0.5], [0.0, 2.0], [4.0, 0.0], [0.0, 0.0]], 1.0);
        // u over [-1, 5]; v over [-1, 2] at a = 2, over [-1, 3] at a = 0,
        // over [-1, 1] at a = 4.
        assert_eq!(uv[0], [0.5, 0.5]);
        assert_eq!(uv[1], [1.0 / 6.0, 0.75]);
        assert_eq!(uv[2], [5.0 / 6.0, 0.5]);
        assert_eq!(uv[3], [1.0 / 6.0, 0.25]);
        assert_eq!(o.extent(1.0), [6.0, 4.0]);
    }
}
