//! A slit cut out: where a cutting fault Y ends inside the fault X it cuts,
//! X is not divided, but Y's zone is removed from X where Y exists, leaving
//! one part with a notch (still closed).
//!
//! The notch is the region `|d| < t/2` (d: signed distance to Y's
//! mid-surface) on Y's side of the edge that ends inside X: `e > 0`, e the
//! distance inside that edge along Y. [`Notch`] cuts by the level set
//! `phi = max(|d| - t/2, -e) = 0`, keeping `phi > 0`: its cap is a U-shaped
//! ribbon (Y's upper face, its end across the zone, its lower face), charted
//! by unfolding it: along the edge, and around the U (`t/2 + e` on the upper
//! face, `d` across the end, `-(t/2 + e)` on the lower face).

use std::cell::RefCell;

use super::cut::{cut_at, CutError, Piece, Zone};
use super::foot::Foot;
use super::halfspace::{cut_by, Cutter};
use super::mesh::TriMesh;
use super::vec3::{add, cross, dot, lex_cmp, neg, scale, sub, unit};
use super::zone::Feet;

/// The edge of Y's parameter domain that ends inside X.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    U0,
    U1,
    V0,
    V1,
}

impl Edge {
    /// The edge a foot beyond Y's domain lies past (the larger overshoot).
    pub fn of(f: &Foot) -> Edge {
        if f.beyond[0].abs() >= f.beyond[1].abs() {
            if f.beyond[0] > 0.0 {
                Edge::U1
            } else {
                Edge::U0
            }
        } else if f.beyond[1] > 0.0 {
            Edge::V1
        } else {
            Edge::V0
        }
    }
}

/// What a [`Notch`] cuts by.
#[derive(Clone, Copy, PartialEq)]
enum Level {
    /// phi = 0, keeping phi > 0.
    Notch,
    /// The end plane e = 0 (only to give the mesh vertices there), keeping
    /// e < 0 (`sign` +1) or e > 0 (-1).
    End { sign: f64 },
}

/// The cutter of a notch.
struct Notch<'z> {
    zone: &'z Zone<'z>,
    edge: Edge,
    level: Level,
    /// Chart as (b, a) instead of (a, b), to be counter-clockwise seen from
    /// outside the kept side.
    swap: bool,
    feet: &'z Feet,
}

impl<'z> Notch<'z> {
    fn new(zone: &'z Zone<'z>, edge: Edge, level: Level, feet: &'z Feet) -> Notch<'z> {
        let ((u0, u1), (v0, v1)) = zone.proj.domain();
        let [tu, tv] = zone.proj.tangents((u0 + u1) / 2.0, (v0 + v1) / 2.0);
        let n = scale(cross(tu, tv), zone.proj.orientation());
        let (along, out) = Self::axes(edge, tu, tv);
        // On the upper face the chart's axes are `along` and `-out` (into
        // Y), and the cap's outward normal is `-n`.
        let swap = dot(cross(along, neg(out)), neg(n)) < 0.0;
        Notch {
            zone,
            edge,
            level,
            swap,
            feet,
        }
    }

    /// The direction along the edge and the outward one across it.
    fn axes(edge: Edge, tu: [f64; 3], tv: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        match edge {
            Edge::U0 => (tv, neg(tu)),
            Edge::U1 => (tv, tu),
            Edge::V0 => (tu, neg(tv)),
            Edge::V1 => (tu, tv),
        }
    }

    fn foot(&self, p: [f64; 3]) -> Foot {
        let key = p.map(f64::to_bits);
        if let Some(f) = self.feet.borrow().get(&key) {
            return *f;
        }
        let f = self.zone.proj.foot(p);
        self.feet.borrow_mut().insert(key, f);
        f
    }

    /// (e, a): the distance inside the edge, and the position along it.
    fn edge_coordinates(&self, f: &Foot) -> (f64, f64) {
        let ((u0, u1), (v0, v1)) = self.zone.proj.domain();
        let (lu, lv) = self.zone.proj.lengths();
        let (bu, bv) = (f.beyond[0], f.beyond[1]);
        match self.edge {
            Edge::U0 => ((f.u - u0) * lu + bu, f.v * lv + bv),
            Edge::U1 => ((u1 - f.u) * lu - bu, f.v * lv + bv),
            Edge::V0 => ((f.v - v0) * lv + bv, f.u * lu + bu),
            Edge::V1 => ((v1 - f.v) * lv - bv, f.u * lu + bu),
        }
    }

    /// phi: positive outside the notch (or the end plane's signed value).
    fn value(&self, f: &Foot) -> f64 {
        let (e, _) = self.edge_coordinates(f);
        match self.level {
            Level::Notch => (f.distance.abs() - self.zone.half).max(-e),
            Level::End { sign } => -sign * e,
        }
    }

    /// On one of Y's faces (not across the end).
    fn on_face(&self, f: &Foot) -> bool {
        let (e, _) = self.edge_coordinates(f);
        f.distance.abs() - self.zone.half >= -e
    }
}

impl Cutter for Notch<'_> {
    const CURVED: bool = true;

    fn classify(&self, p: [f64; 3]) -> (bool, bool) {
        let mut hint = (0, 0);
        let quick = self.zone.proj.side_hint(p, &mut hint);
        let clear = self.zone.half + 2.0 * self.zone.snap + self.zone.proj.hint_error(quick);
        if self.level == Level::Notch && quick.abs() > clear {
            return (true, false);
        }
        let v = self.value(&self.foot(p));
        (v > self.zone.snap, v.abs() <= self.zone.snap)
    }

    /// Onto the face along the foot's normal; a point across the end stays.
    fn snap(&self, p: [f64; 3]) -> [f64; 3] {
        let f = self.foot(p);
        if self.level != Level::Notch || !self.on_face(&f) {
            return p;
        }
        let level = self.zone.half * f.distance.signum();
        let q = if f.inside {
            add(f.point, scale(f.normal, level))
        } else {
            sub(p, scale(f.normal, f.distance - level))
        };
        self.feet.borrow_mut().insert(q.map(f64::to_bits), f);
        q
    }

    /// Regula falsi alternating with bisection on phi along the edge,
    /// walked from its lexicographically smaller end (so the cut point
    /// depends on the edge only).
    fn split(&self, pi: [f64; 3], po: [f64; 3]) -> ([f64; 3], f64) {
        let flip = lex_cmp(po, pi).is_lt();
        let (a, b) = if flip { (po, pi) } else { (pi, po) };
        let d = sub(b, a);
        let at = |t: f64| add(a, scale(d, t));
        let (mut t0, mut g0) = (0.0, self.value(&self.foot(a)));
        let (mut t1, mut g1) = (1.0, self.value(&self.foot(b)));
        let mut best = if g0.abs() <= g1.abs() {
            (t0, g0.abs())
        } else {
            (t1, g1.abs())
        };
        for k in 0..80 {
            if g0 * g1 >= 0.0 || (g0 * g1).is_nan() || t1 - t0 <= 4.0 * f64::EPSILON {
                break;
            }
            let t = if k % 2 == 0 && g1 != g0 {
                (t0 - g0 * (t1 - t0) / (g1 - g0)).clamp(t0, t1)
            } else {
                0.5 * (t0 + t1)
            };
            let g = self.value(&self.foot(at(t)));
            if g.abs() < best.1 {
                best = (t, g.abs());
            }
            if g.abs() <= self.zone.snap * 1e-6 {
                break;
            }
            if (g > 0.0) == (g0 > 0.0) {
                (t0, g0) = (t, g);
            } else {
                (t1, g1) = (t, g);
            }
        }
        (at(best.0), if flip { 1.0 - best.0 } else { best.0 })
    }

    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        let f = self.foot(p);
        let (e, a) = self.edge_coordinates(&f);
        let h = self.zone.half;
        let b = if self.on_face(&f) {
            f.distance.signum() * (h + e.max(0.0))
        } else {
            f.distance
        };
        if self.swap {
            [b + 0.0, a + 0.0]
        } else {
            [a + 0.0, b + 0.0]
        }
    }

    fn cap_normal(&self, p: [f64; 3]) -> [f64; 3] {
        let f = self.foot(p);
        if self.on_face(&f) {
            return scale(f.normal, -f.distance.signum());
        }
        let [tu, tv] = self.zone.proj.tangents(f.u, f.v);
        let (_, out) = Notch::axes(self.edge, tu, tv);
        unit(neg(out)).unwrap_or(f.normal)
    }
}

/// `mesh` without the part of Y's zone (`zone`) on Y's side of `edge`,
/// capped on the notch's faces when `closed`.
///
/// phi is positive at both ends of an edge that crosses the whole notch, and
/// the notch has corners, so the mesh is first given vertices on Y's faces,
/// its mid-surface (where phi is negative inside the notch) and the end
/// plane: its two sides cut open at each, whose cut points depend on the
/// edge only, and put back together.
pub fn cut_out(mesh: &TriMesh, zone: &Zone, edge: Edge, closed: bool) -> Result<Piece, CutError> {
    let feet: Feet = RefCell::default();
    let mut refined = mesh.clone();
    for d in [-zone.half, 0.0, zone.half] {
        let above = cut_at(&refined, zone, d, true, false, &feet)?.mesh;
        let below = cut_at(&refined, zone, d, false, false, &feet)?.mesh;
        refined = joined(above, below);
    }
    // Vertices on the end plane too, so that the notch's corners (where
    // the end meets Y's faces) are vertices.
    let beyond = Notch::new(zone, edge, Level::End { sign: 1.0 }, &feet);
    let within = Notch::new(zone, edge, Level::End { sign: -1.0 }, &feet);
    let a = cut_by(&refined, &beyond, false).map_err(CutError)?.mesh;
    let b = cut_by(&refined, &within, false).map_err(CutError)?.mesh;
    let refined = joined(a, b);
    let notch = Notch::new(zone, edge, Level::Notch, &feet);
    let c = cut_by(&refined, &notch, closed).map_err(CutError)?;
    let border = c.border.into_iter().map(|p| (p, notch.foot(p))).collect();
    Ok(Piece {
        mesh: c.mesh,
        border,
    })
}

/// Two meshes as one (the second's indices shifted).
fn joined(mut a: TriMesh, b: TriMesh) -> TriMesh {
    let n = a.positions.len() as u32;
    a.positions.extend(b.positions);
    a.normals.extend(b.normals);
    a.triangles
        .extend(b.triangles.into_iter().map(|t| t.map(|i| i + n)));
    a
}

/// Every triangle of `mesh` turned the way its vertices' normals point (a
/// needle, narrower than 1e-6 of its length, either way): the surface does
/// not fold over.
pub fn follows_normals(mesh: &TriMesh) -> bool {
    mesh.triangles.iter().all(|t| {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let longest = super::vec3::dist(a, b)
            .max(super::vec3::dist(b, c))
            .max(super::vec3::dist(c, a));
        let sum = t
            .iter()
            .fold([0.0; 3], |acc, &v| add(acc, mesh.normals[v as usize]));
        super::vec3::norm(n) <= 1e-6 * longest * longest || dot(n, sum) >= 0.0
    })
}
