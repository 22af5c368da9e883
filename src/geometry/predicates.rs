//! Exact orientation predicates, all through the `robust` crate (Shewchuk's
//! adaptive-precision `orient2d`, `incircle` and `orient3d`: a floating-point filter,
//! then exact expansion arithmetic when the filter cannot decide). Every
//! geometric decision of the core that must not be rounded (which side of
//! a plane or line a point is on, whether triangles meet, whether a cap's
//! ear is convex) is the sign of one of these.

use robust::{Coord, Coord3D};

type P = [f64; 3];

/// Positive when `c` is to the left of the line `a -> b` (the three turn
/// counter-clockwise), negative to the right, zero on it. The sign is exact.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let c2 = |p: [f64; 2]| Coord { x: p[0], y: p[1] };
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// Positive when `d` lies inside the circle through `a`, `b`, `c` (taken
/// counter-clockwise), negative outside, zero on it. The sign is exact.
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let c2 = |p: [f64; 2]| Coord { x: p[0], y: p[1] };
    robust::incircle(c2(a), c2(b), c2(c), c2(d))
}

/// [`orient2d`] of the projections of `a`, `b`, `c` that drop axis `ax`
/// (onto the coordinates `ax + 1`, `ax + 2`, cyclically, so each projection
/// keeps the handedness of the axis it looks along).
#[inline]
pub fn orient2d_dropping(a: P, b: P, c: P, ax: usize) -> f64 {
    let (i, j) = ((ax + 1) % 3, (ax + 2) % 3);
    let c2 = |p: P| Coord { x: p[i], y: p[j] };
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// Orientation of `d` relative to the plane through `a`, `b`, `c`: zero when
/// the four are coplanar, and otherwise of the sign of `(a - d) . ((b - d) x
/// (c - d))`. The sign is exact.
#[inline]
pub fn orient3d(a: P, b: P, c: P, d: P) -> f64 {
    let c3 = |p: P| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}
