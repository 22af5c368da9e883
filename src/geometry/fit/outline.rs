//! The data's outline in the fit's plane, where a fault with `extent hull`
//! ends.
//!
//! The outline is the convex hull of the points' parameters (scaled to
//! model units), grown up and down dip by a margin. The surface is fitted
//! over the whole parameter rectangle as usual (well-posed, the smoothing
//! keeps it from folding), then sampled on a grid over the grown outline:
//! `s` along strike from the data's first point to its last, and at each `s`
//! `t` from the hull's lower chain less the margin to its upper chain plus the
//! margin, within the rectangle. Those samples become an observed-points
//! (`through`) grid, so every body, cut and abut downstream sees an ordinary
//! rectangular grid whose rim is the tip line, instead of a rectangle
//! overhanging the data by kilometres. (Warping the fit's own parameters
//! onto the outline was tried first: the smoothing, which favours surfaces
//! affine in the parameters, then folds them where the outline narrows.)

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

    /// The point at `(s, t)` in [0, 1]^2 of the outline grown up and down
    /// dip by `margin`, within `0..=height` across: `s` runs along strike
    /// from the first point to the last, `t` from the lower chain to the
    /// upper.
    pub fn at(&self, s: f64, t: f64, margin: f64, height: f64) -> P2 {
        let (a0, a1) = self.span();
        let a = a0 + s * (a1 - a0);
        let bottom = (along(&self.lower, a) - margin).max(0.0);
        let top = (along(&self.upper, a) + margin).min(height);
        [a, bottom + t * (top - bottom)]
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
    fn points_run_across_the_grown_outline() {
        // The triangle (0,0) (4,0) (0,2): at a = 2 it spans b in [0, 1].
        let o = Outline::of(&[[0.0, 0.0], [4.0, 0.0], [0.0, 2.0]]).expect("a hull");
        assert_eq!(o.at(0.5, 0.0, 0.5, 10.0), [2.0, 0.0]);
        assert_eq!(o.at(0.5, 1.0, 0.5, 10.0), [2.0, 1.5]);
        assert_eq!(o.at(0.0, 1.0, 0.5, 2.25), [0.0, 2.25]);
        assert_eq!(o.at(1.0, 0.5, 0.5, 10.0), [4.0, 0.25]);
    }
}
