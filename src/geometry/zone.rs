//! A face of a fault zone as a cutting surface: the level set `d(p) = level`
//! of the signed distance to the fault's mid-surface ([`Projector`]), so that
//! the upper face of a zone of thickness t is `level = t/2` and the lower one
//! `level = -t/2`, exactly the offsets the fault's body is built from.
//!
//! [`Face`] implements the clipper's [`Cutter`]: a cut by it keeps one side
//! and caps the cut with triangles whose vertices lie on the face, charted in
//! the fault's own (u, v) parameters (scaled to lengths), so a cut through a
//! curved fault is capped as easily as one through a plane.
//!
//! Exactness: classification and cut points come from the exact NURBS
//! surface (Newton to convergence), so every cut vertex lies on the face to
//! rounding; a vertex within `snap` of the face is moved onto it, so a face
//! through (or near) a vertex leaves no sliver. Every answer is a pure
//! function of the positions asked about (see [`Cutter`]).

use super::FastMap as HashMap;
use std::cell::{Cell, RefCell};

use super::foot::{Foot, Projector};
use super::halfspace::Cutter;
use super::vec3::{add, dist, dot, lex_cmp, scale, sub};

/// Feet by the bits of the point asked about, shared by the cuts of one
/// mesh by both faces of a zone (a foot is a pure function of the point).
pub type Feet = RefCell<HashMap<[u64; 3], Foot>>;

/// One face of a fault zone, keeping one side.
pub struct Face<'p, 's> {
    proj: &'p Projector<'s>,
    /// +1 keeps `d > level`, -1 keeps `d < level`.
    keep: f64,
    level: f64,
    snap: f64,
    lengths: (f64, f64),
    /// Chart `(v, u)` instead of `(u, v)`, so that it is counter-clockwise
    /// seen from outside the kept side.
    swap: bool,
    feet: &'p Feet,
    hint: Cell<(usize, usize)>,
    /// The last point classified from its hint, with its distance.
    last: Cell<Option<([f64; 3], f64)>>,
}

impl<'p, 's> Face<'p, 's> {
    /// The face `d = level` of the fault `proj` projects onto, keeping the
    /// side `d > level` (`beyond`) or `d < level`. Vertices within `snap` of
    /// the face are moved onto it.
    pub fn new(
        proj: &'p Projector<'s>,
        level: f64,
        beyond: bool,
        snap: f64,
        feet: &'p Feet,
    ) -> Face<'p, 's> {
        let keep = if beyond { 1.0 } else { -1.0 };
        // Outward from the kept side is -keep along the oriented normal,
        // i.e. -keep * orientation along S_u x S_v, to which (u, v) is
        // right-handed.
        let swap = -keep * proj.orientation() < 0.0;
        Face {
            proj,
            keep,
            level,
            snap,
            lengths: proj.lengths(),
            swap,
            feet,
            hint: Cell::new((0, 0)),
            last: Cell::new(None),
        }
    }

    /// The signed value whose positive side is kept, for a foot.
    fn value(&self, f: &Foot) -> f64 {
        self.keep * (f.distance - self.level)
    }

    /// The foot of `p`, remembered by its position's bits.
    pub fn foot(&self, p: [f64; 3]) -> Foot {
        let key = p.map(f64::to_bits);
        if let Some(f) = self.feet.borrow().get(&key) {
            return *f;
        }
        let f = self.proj.foot(p);
        self.feet.borrow_mut().insert(key, f);
        f
    }
}

impl Cutter for Face<'_, '_> {
    const CURVED: bool = true;

    fn classify(&self, p: [f64; 3]) -> (bool, bool) {
        // The signed distance changes by at most about the distance moved
        // (by twice that, allowing for the tangent continuation past the
        // fault's edges): a point near the last one classified far from the
        // face is on the same side, without a walk.
        if let Some((q, dq)) = self.last.get() {
            let reach = 2.0 * dist(p, q) + self.proj.margin();
            if (dq - self.level).abs() > reach {
                return (self.keep * (dq - self.level) > 0.0, false);
            }
        }
        let mut hint = self.hint.get();
        let d = self.proj.side_hint(p, &mut hint);
        self.hint.set(hint);
        if self.proj.sure(d, self.level) {
            self.last.set(Some((p, d)));
        }
        // Off the face by more than the snap distance and the hint's error.
        if self.proj.sure(d, self.level) && (d - self.level).abs() > 2.0 * self.snap {
            return (self.keep * (d - self.level) > 0.0, false);
        }
        let v = self.value(&self.foot(p));
        (v > self.snap, v.abs() <= self.snap)
    }

    /// Along the foot's normal: onto `foot + level * normal` where the foot
    /// is on the surface proper; beyond an edge, where the face continues as
    /// the tangent plane there, without losing the offset along it (the foot
    /// is on the edge, possibly far away).
    fn snap(&self, p: [f64; 3]) -> [f64; 3] {
        let f = self.foot(p);
        let q = if f.inside {
            add(f.point, scale(f.normal, self.level))
        } else {
            sub(p, scale(f.normal, f.distance - self.level))
        };
        // The snapped point is its own foot (to rounding): remember it so
        // that its chart is the foot's parameters.
        self.feet.borrow_mut().insert(q.map(f64::to_bits), f);
        q
    }

    /// Safeguarded Newton on the exact distance along the edge: the
    /// distance's derivative along the edge is the foot normal's component
    /// along it, so a step is one foot (started from the previous one); a
    /// step that leaves the bracket is replaced by regula falsi. The edge is
    /// walked from its lexicographically smaller end whichever side is kept,
    /// so the cut point of an edge depends on the edge and the face only: the
    /// two cuts made on one face from either side (a piece and the zone's
    /// share) meet at the same points.
    fn split(&self, pi: [f64; 3], po: [f64; 3]) -> ([f64; 3], f64) {
        let flip = lex_cmp(po, pi).is_lt();
        let (a, b) = if flip { (po, pi) } else { (pi, po) };
        let d = sub(b, a);
        let at = |t: f64| add(a, scale(d, t));
        let fa = self.foot(a);
        let fb = self.proj.foot_from(b, (fa.u, fa.v));
        // g = distance - level; g(0) and g(1) have opposite signs.
        let (mut t0, mut g0) = (0.0, fa.distance - self.level);
        let (mut t1, mut g1) = (1.0, fb.distance - self.level);
        let mut best = if g0.abs() <= g1.abs() {
            (t0, fa, g0.abs())
        } else {
            (t1, fb, g1.abs())
        };
        let (mut t, mut f, mut g) = if g0.abs() <= g1.abs() {
            (t0, fa, g0)
        } else {
            (t1, fb, g1)
        };
        for _ in 0..64 {
            if g0 * g1 >= 0.0 || (g0 * g1).is_nan() {
                break;
            }
            let slope = dot(f.normal, d);
            let newton = t - g / slope;
            let next = if slope != 0.0 && newton > t0 && newton < t1 {
                newton
            } else {
                (t0 - g0 * (t1 - t0) / (g1 - g0)).clamp(t0, t1)
            };
            f = self.proj.foot_from(at(next), (f.u, f.v));
            t = next;
            g = f.distance - self.level;
            if g.abs() < best.2 {
                best = (t, f, g.abs());
            }
            if g.abs() <= self.snap * 1e-6 || t1 - t0 <= 4.0 * f64::EPSILON {
                break;
            }
            if (g > 0.0) == (g0 > 0.0) {
                (t0, g0) = (t, g);
            } else {
                (t1, g1) = (t, g);
            }
        }
        let p = at(best.0);
        self.feet.borrow_mut().insert(p.map(f64::to_bits), best.1);
        (p, if flip { 1.0 - best.0 } else { best.0 })
    }

    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        let f = self.foot(p);
        // Beyond an edge the chart continues in the tangent plane there.
        let a = f.u * self.lengths.0 + f.beyond[0] + 0.0;
        let b = f.v * self.lengths.1 + f.beyond[1] + 0.0;
        if self.swap {
            [b, a]
        } else {
            [a, b]
        }
    }

    fn cap_normal(&self, p: [f64; 3]) -> [f64; 3] {
        scale(self.foot(p).normal, -self.keep)
    }
}
