//! The displacement field of one fault V: what V's slip does to everything
//! older than V (docs/language.md, "what moves").
//!
//! `d_V(x) = slip * w(x) * tau(x)`:
//!
//! - w is the share across V: a step (1 on V's hanging wall, 0 on its
//!   footwall), or the drag's smooth rise across V's zone and its reach
//!   ([`cut::drag_weight`]); a part V cuts is moved as a whole block
//!   ([`Motion::Block`], w = 1) before its hanging-wall piece is cut out of it.
//! - tau is the taper along V: 1 in V's interior, falling (quintic
//!   smoothstep) to 0 at V's tip lines over `band`: the edges of V inside the
//!   model bounds ([`tip_edges`]; an edge the bounds clip is none) and the
//!   faces of the faults V ends at ([`End`]: V abuts them), measured at the
//!   point itself, so nothing beyond such a fault moves.
//!
//! So d_V is continuous everywhere except across V itself, and two older
//! faults that meet where V does not cross them move alike. With
//! `band >= 4 |slip|` the gradient of `slip * tau` stays below a half and the
//! field cannot fold a part. Nothing here knows about relations.

use super::cut::{self, Zone};
use super::foot::Foot;
use super::junction::Bounds;
use super::mesh::TriMesh;
use super::sampled::SurfaceGrid;
use super::vec3::{add, cross, dist, dot, neg, norm, scale, sub, unit};

/// How a field moves the points of one part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Every point as V's hanging wall: `slip * tau` (a part V cuts, before
    /// its hanging-wall piece is cut).
    Block,
    /// `slip * tau` on V's hanging wall, nothing on its footwall.
    Step,
    /// The drag across V's zone and reach, times tau.
    Drag,
}

/// A fault V ends at (V abuts it): the field vanishes at its face on V's
/// side and beyond.
#[derive(Clone, Copy)]
pub struct End<'a> {
    pub zone: Zone<'a>,
    /// How that fault was displaced when V formed (its mid-surface is read
    /// at `p - shift`).
    pub shift: [f64; 3],
    /// +1 if V lies on that fault's hanging wall, -1 on its footwall.
    pub keep: f64,
}

/// One fault's displacement field.
#[derive(Clone)]
pub struct Field<'a> {
    pub zone: Zone<'a>,
    /// The slip, parallel to V's mean plane.
    pub slip: [f64; 3],
    /// The drag's reach beyond V's faces ([`Motion::Drag`]).
    pub reach: f64,
    /// The taper's width along V.
    pub band: f64,
    /// Which edges of V's domain are tip lines: u0, u1, v0, v1.
    pub tips: [bool; 4],
    pub ends: Vec<End<'a>>,
    /// V's extent along its mean normal and across it, for [`Field::reaches`].
    extent: Extent,
}

/// V's samples seen along its mean normal `n` from their centroid `c`:
/// the lowest `n·(s - c)`, the box of the in-plane coordinates along `a`
/// and `b`, and the sine of the largest angle between a sample's normal
/// and `n`.
#[derive(Clone, Copy)]
struct Extent {
    c: [f64; 3],
    n: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    low: f64,
    lo: [f64; 2],
    hi: [f64; 2],
    tilt: f64,
}

impl Extent {
    fn of(g: &SurfaceGrid, n: [f64; 3]) -> Extent {
        let k = g.positions.len().max(1) as f64;
        let c = scale(
            g.positions.iter().fold([0.0; 3], |s, &p| add(s, p)),
            1.0 / k,
        );
        let a = unit(cross(n, [1.0, 0.0, 0.0]))
            .or_else(|| unit(cross(n, [0.0, 1.0, 0.0])))
            .unwrap_or([1.0, 0.0, 0.0]);
        let b = cross(n, a);
        let mut e = Extent {
            c,
            n,
            a,
            b,
            low: f64::INFINITY,
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
            tilt: 0.0,
        };
        for (&p, &m) in g.positions.iter().zip(&g.normals) {
            let r = sub(p, c);
            e.low = e.low.min(dot(r, n));
            for (k, ax) in [a, b].into_iter().enumerate() {
                e.lo[k] = e.lo[k].min(dot(r, ax));
                e.hi[k] = e.hi[k].max(dot(r, ax));
            }
            let cos = dot(m, n).abs().min(1.0);
            e.tilt = e.tilt.max((1.0 - cos * cos).sqrt());
        }
        e
    }
}

/// The edges of a sampled surface (u0, u1, v0, v1) with a sample strictly
/// inside the bounds: the fault ends there inside the model (every edge
/// without bounds).
pub fn tip_edges(g: &SurfaceGrid, bounds: Option<Bounds>) -> [bool; 4] {
    let Some((lo, hi)) = bounds else {
        return [true; 4];
    };
    let inside = |p: [f64; 3]| (0..3).all(|k| p[k] > lo[k] && p[k] < hi[k]);
    let row = |i: usize| (0..g.nv).any(|j| inside(g.positions[g.index(i, j)]));
    let col = |j: usize| (0..g.nu).any(|i| inside(g.positions[g.index(i, j)]));
    [row(0), row(g.nu - 1), col(0), col(g.nv - 1)]
}

/// The taper's value and its gradient at one point.
#[derive(Clone, Copy)]
struct Taper {
    tau: f64,
    grad: [f64; 3],
    /// How far the point is past the band (0 inside it): a point within
    /// this distance of it has tau = 1 too (the distances change by at most
    /// about twice the distance moved).
    clear: f64,
    /// How far the point is past a tip line or an end's face (0 where tau
    /// is not 0): a point within this distance of it has tau = 0 too.
    beyond: f64,
}

const FULL: Taper = Taper {
    tau: 1.0,
    grad: [0.0; 3],
    clear: f64::INFINITY,
    beyond: 0.0,
};

/// tau = 0, the point `beyond` past a tip line or an end's face.
fn stopped(beyond: f64) -> Taper {
    Taper {
        tau: 0.0,
        grad: [0.0; 3],
        clear: 0.0,
        beyond: beyond.max(0.0),
    }
}

/// Walk hints: V's, then each end's.
struct Hints(Vec<(usize, usize)>);

impl<'a> Field<'a> {
    /// V's field: `grid` is V's sampled mid-surface (the projector's).
    pub fn new(
        zone: Zone<'a>,
        grid: &SurfaceGrid,
        slip: [f64; 3],
        reach: f64,
        band: f64,
        tips: [bool; 4],
        ends: Vec<End<'a>>,
    ) -> Field<'a> {
        let extent = Extent::of(grid, zone.proj.mean_normal());
        Field {
            zone,
            slip,
            reach,
            band,
            tips,
            ends,
            extent,
        }
    }

    /// V's largest extent across its mean normal (from its samples).
    pub fn size(&self) -> f64 {
        let e = &self.extent;
        (e.hi[0] - e.lo[0]).max(e.hi[1] - e.lo[1]).max(0.0)
    }

    /// The same field with another slip.
    pub fn with_slip(&self, slip: [f64; 3]) -> Field<'a> {
        Field {
            slip,
            ends: self.ends.clone(),
            ..*self
        }
    }

    /// Whether the field can move a point of the box `(lo, hi)` under
    /// `motion` (false only where it certainly cannot): not where the box
    /// lies wholly below V's footwall side (the slab of V's samples along
    /// its mean normal, widened by their tilt over the box's size), nor,
    /// for a V ending inside the bounds on every side, where the box lies
    /// beside V's outline.
    pub fn reaches(&self, (lo, hi): Bounds, motion: Motion) -> bool {
        if norm(self.slip) == 0.0 {
            return false;
        }
        let e = &self.extent;
        let corners = (0..8).map(|k| {
            [
                if k & 1 == 0 { lo[0] } else { hi[0] },
                if k & 2 == 0 { lo[1] } else { hi[1] },
                if k & 4 == 0 { lo[2] } else { hi[2] },
            ]
        });
        let (mut top, mut blo, mut bhi) = (
            f64::NEG_INFINITY,
            [f64::INFINITY; 2],
            [f64::NEG_INFINITY; 2],
        );
        for p in corners {
            let r = sub(p, e.c);
            top = top.max(dot(r, e.n));
            for (k, ax) in [e.a, e.b].into_iter().enumerate() {
                blo[k] = blo[k].min(dot(r, ax));
                bhi[k] = bhi[k].max(dot(r, ax));
            }
        }
        let size = dist(lo, hi) + (0..2).map(|k| e.hi[k] - e.lo[k]).fold(0.0, f64::max);
        let slack = self.edge(motion) + 2.0 * self.zone.proj.margin() + e.tilt * size;
        if motion != Motion::Block && top < e.low - slack {
            return false;
        }
        if self.tips == [true; 4] {
            let apart = (0..2).any(|k| bhi[k] < e.lo[k] - slack || blo[k] > e.hi[k] + slack);
            if apart {
                return false;
            }
        }
        true
    }

    fn edge(&self, motion: Motion) -> f64 {
        match motion {
            Motion::Drag => self.zone.half + self.reach,
            _ => 0.0,
        }
    }

    /// The distance of `f` inside V's tip edges (negative beyond one), and
    /// the nearest edge's side (for [`Field::tip_gradient`]); `None` without
    /// tips.
    fn tip_distance(&self, f: &Foot) -> Option<(f64, usize)> {
        let proj = self.zone.proj;
        let ((u0, u1), (v0, v1)) = proj.domain();
        let (lu, lv) = proj.lengths();
        let [bu, bv] = f.beyond;
        let e = [
            (f.u - u0) * lu + bu,
            (u1 - f.u) * lu - bu,
            (f.v - v0) * lv + bv,
            (v1 - f.v) * lv - bv,
        ];
        let k = (0..4)
            .filter(|&k| self.tips[k])
            .min_by(|&a, &b| e[a].total_cmp(&e[b]))?;
        Some((e[k], k))
    }

    /// The gradient of [`Field::tip_distance`] at `f`, edge side `k`: the
    /// foot's unit tangents.
    fn tip_gradient(&self, f: &Foot, k: usize) -> [f64; 3] {
        let [tu, tv] = f.tangents;
        [tu, neg(tu), tv, neg(tv)][k]
    }

    /// The quick distance inside V's tip edges from the nearest sample's
    /// parameters (off by about a sample spacing).
    fn tip_hint(&self, hint: (usize, usize)) -> f64 {
        let proj = self.zone.proj;
        let (u, v) = proj.sample_params(hint);
        let ((u0, u1), (v0, v1)) = proj.domain();
        let (lu, lv) = proj.lengths();
        let e = [(u - u0) * lu, (u1 - u) * lu, (v - v0) * lv, (v1 - v) * lv];
        (0..4)
            .filter(|&k| self.tips[k])
            .map(|k| e[k])
            .fold(f64::INFINITY, f64::min)
    }

    /// tau at `p`, whose foot on V is `foot` (computed here if needed).
    fn taper(&self, p: [f64; 3], foot: &mut Option<Foot>, hints: &mut Hints) -> Taper {
        let mut e = f64::INFINITY;
        let mut grad = [0.0; 3];
        // The gradient is the tip edge's, made only if the taper needs it.
        let mut tip = None;
        let margin = 2.0 * self.zone.proj.margin();
        if self.tip_hint(hints.0[0]) <= self.band + margin {
            let f = *foot.get_or_insert_with(|| self.zone.proj.foot_near(p, &mut hints.0[0]));
            if let Some((ek, k)) = self.tip_distance(&f) {
                (e, tip) = (ek, Some((f, k)));
            }
        } else {
            e = self.tip_hint(hints.0[0]) - margin;
        }
        for (k, end) in self.ends.iter().enumerate() {
            let q = sub(p, end.shift);
            let proj = end.zone.proj;
            let quick = proj.side_hint(q, &mut hints.0[k + 1]);
            let err = proj.hint_error(quick) + proj.margin();
            let val = end.keep * quick - end.zone.half;
            if val - err > self.band {
                e = e.min(val - err);
                continue;
            }
            if val + err < 0.0 {
                return stopped(-(val + err));
            }
            let fz = proj.foot_near(q, &mut hints.0[k + 1]);
            let ek = end.keep * fz.distance - end.zone.half;
            if ek < e {
                (e, grad, tip) = (ek, scale(fz.normal, end.keep), None);
            }
        }
        if e >= self.band {
            return Taper {
                clear: e - self.band,
                ..FULL
            };
        }
        if e <= 0.0 {
            return stopped(-e);
        }
        let x = e / self.band;
        let dtau = 30.0 * x * x * (x - 1.0) * (x - 1.0) / self.band;
        if let Some((f, k)) = tip {
            grad = self.tip_gradient(&f, k);
        }
        Taper {
            tau: smoothstep(x),
            grad: scale(grad, dtau),
            clear: 0.0,
            beyond: 0.0,
        }
    }

    /// The share of the slip at `p` under `motion`, with its gradient.
    fn share(&self, p: [f64; 3], motion: Motion, hints: &mut Hints) -> Share {
        let proj = self.zone.proj;
        let edge = self.edge(motion);
        let quick = proj.side_hint(p, &mut hints.0[0]);
        let err = proj.hint_error(quick) + proj.margin();
        let none = Share {
            s: 0.0,
            grad: [0.0; 3],
            quick,
            clear: 0.0,
            beyond: 0.0,
        };
        let mut foot = None;
        let (w, dw) = match motion {
            Motion::Block => (1.0, [0.0; 3]),
            Motion::Step | Motion::Drag => {
                if quick + err < -edge {
                    return none;
                }
                let (d, n) = if quick - err > edge {
                    (quick, None)
                } else {
                    let f = proj.foot_near(p, &mut hints.0[0]);
                    foot = Some(f);
                    (f.distance, Some(f.normal))
                };
                match (motion, n) {
                    (Motion::Step, _) if d <= 0.0 => return none,
                    (Motion::Step, _) => (1.0, [0.0; 3]),
                    (_, Some(n)) if d.abs() < edge => {
                        let x = (d + edge) / (2.0 * edge);
                        let dw = 30.0 * x * x * (x - 1.0) * (x - 1.0) / (2.0 * edge);
                        (cut::drag_weight(&self.zone, d, self.reach), scale(n, dw))
                    }
                    _ => (cut::drag_weight(&self.zone, d, self.reach), [0.0; 3]),
                }
            }
        };
        if w == 0.0 {
            return none;
        }
        let t = self.taper(p, &mut foot, hints);
        Share {
            s: w * t.tau,
            grad: add(scale(dw, t.tau), scale(t.grad, w)),
            quick,
            clear: t.clear,
            beyond: t.beyond,
        }
    }

    fn hints(&self) -> Hints {
        Hints(vec![(0, 0); self.ends.len() + 1])
    }

    /// The share of the slip the field moves `p` by under `motion`.
    pub fn weight(&self, p: [f64; 3], motion: Motion) -> f64 {
        if norm(self.slip) == 0.0 {
            return 0.0;
        }
        self.share(p, motion, &mut self.hints()).s
    }

    /// How the field moves the points of the box `(lo, hi)` under `motion`,
    /// decided once at its centre as [`Field::displace`] decides for the
    /// points near one it evaluated: so a part beside V's tips, or on its
    /// hanging wall clear of every taper band, costs one foot, not one per
    /// vertex, and moves to the same bits.
    pub fn over(&self, (lo, hi): Bounds, motion: Motion) -> Reach {
        if !self.reaches((lo, hi), motion) {
            return Reach::None;
        }
        let centre = [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) / 2.0);
        let sh = self.share(centre, motion, &mut self.hints());
        if !sh.settled() {
            return Reach::Mixed;
        }
        // Every point of the box is within half its diagonal of the centre
        // (the centre's rounding is far below the spare sample spacing).
        self.alike(Near::of(centre, &sh), dist(lo, hi), motion)
    }

    /// Whether every point within `moved` / 2 of `near` moves as it does:
    /// not at all (on the footwall past V's zone, or past a tip line or an
    /// end's face) or by the whole slip (on the hanging wall past V's zone
    /// and every taper band). The distances change by at most about twice
    /// the distance moved; a sample spacing and the quick distance's error
    /// are spared on top.
    fn alike(&self, near: Near, moved: f64, motion: Motion) -> Reach {
        let edge = self.edge(motion);
        let moved = moved + self.zone.proj.margin() + self.zone.proj.hint_error(near.quick);
        if motion != Motion::Block && near.quick < -(edge + moved) || near.beyond > moved {
            return Reach::None;
        }
        if (motion == Motion::Block || near.quick > edge + moved) && near.clear > moved {
            return Reach::Whole;
        }
        Reach::Mixed
    }

    /// Every vertex of `mesh` moved by the field, normals carried through
    /// the deformation exactly: `n' ∝ F^-T n` with `F = I + slip ⊗ ∇s`.
    pub fn displace(&self, mesh: &mut TriMesh, motion: Motion) {
        if norm(self.slip) == 0.0 {
            return;
        }
        let slip = self.slip;
        let mut hints = self.hints();
        // The last point found far from V's zone (and, on the hanging wall,
        // from every taper band), with its quick distance from V and how far
        // past the bands it is: a point near it on the footwall stays, one
        // on the hanging wall moves by the whole slip, without a walk. (Not
        // past a tip: the walks skipped would move the hints, and with them
        // the bits of the next feet.)
        let mut last: Option<Near> = None;
        for (p, n) in mesh.positions.iter_mut().zip(mesh.normals.iter_mut()) {
            if let Some(near) = last {
                match self.alike(near, 2.0 * dist(*p, near.at), motion) {
                    Reach::None => continue,
                    Reach::Whole => {
                        *p = add(*p, slip);
                        continue;
                    }
                    Reach::Mixed => {}
                }
            }
            let sh = self.share(*p, motion, &mut hints);
            last =
                (sh.quick < 0.0 && sh.s == 0.0 || sh.s == 1.0 && sh.clear > 0.0).then_some(Near {
                    beyond: 0.0,
                    ..Near::of(*p, &sh)
                });
            if sh.s == 0.0 {
                continue;
            }
            if sh.s == 1.0 && sh.grad == [0.0; 3] {
                *p = add(*p, slip);
                continue;
            }
            *p = add(*p, scale(slip, sh.s));
            // F^-T n = n - ∇s (slip·n) / (1 + ∇s·slip).
            let denom = 1.0 + dot(sh.grad, slip);
            if denom > 0.0 {
                if let Some(m) = unit(sub(*n, scale(sh.grad, dot(slip, *n) / denom))) {
                    *n = m;
                }
            }
        }
    }

    /// `points` moved as [`Field::displace`] moves the vertices of a mesh.
    pub fn displace_points(&self, points: &[[f64; 3]], motion: Motion) -> Vec<[f64; 3]> {
        let mut m = TriMesh {
            positions: points.to_vec(),
            normals: vec![[0.0, 0.0, 1.0]; points.len()],
            triangles: Vec::new(),
        };
        self.displace(&mut m, motion);
        m.positions
    }

    /// Whether `mesh` has vertices clearly on both sides of V (its
    /// continuation past its edges included): a step would tear it.
    pub fn straddles(&self, mesh: &TriMesh) -> bool {
        let proj = self.zone.proj;
        let mut hint = (0, 0);
        let (mut above, mut below) = (false, false);
        let mut last: Option<([f64; 3], f64)> = None;
        for &p in &mesh.positions {
            let d = match last {
                Some((q, dq)) if dq.abs() > 2.0 * dist(p, q) + proj.margin() => dq,
                _ => {
                    let d = proj.side_hint(p, &mut hint);
                    last = Some((p, d));
                    d
                }
            };
            let err = proj.hint_error(d) + proj.margin();
            above |= d > err;
            below |= d < -err;
            if above && below {
                return true;
            }
        }
        false
    }
}

/// The share of the slip at a point.
struct Share {
    s: f64,
    /// Its gradient.
    grad: [f64; 3],
    /// The quick distance from V.
    quick: f64,
    /// How far past every taper band the point is.
    clear: f64,
    /// How far past a tip line or an end's face (tau = 0) the point is.
    beyond: f64,
}

impl Share {
    /// Whether the field is settled at the point: nothing on V's footwall
    /// or past a tip, or the whole slip clear of every band.
    fn settled(&self) -> bool {
        self.s == 0.0 && (self.quick < 0.0 || self.beyond > 0.0)
            || self.s == 1.0 && self.clear > 0.0
    }
}

/// A point where the field is settled ([`Share::settled`]), and by how much.
#[derive(Clone, Copy)]
struct Near {
    at: [f64; 3],
    quick: f64,
    clear: f64,
    beyond: f64,
}

impl Near {
    fn of(at: [f64; 3], sh: &Share) -> Near {
        Near {
            at,
            quick: sh.quick,
            clear: sh.clear,
            beyond: sh.beyond,
        }
    }
}

/// How a field moves the points of a box ([`Field::over`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reach {
    /// Not at all.
    None,
    /// Every point by the whole slip, as a translation.
    Whole,
    /// Some points by less: each point is moved on its own.
    Mixed,
}

/// C2 smoothstep on [0, 1]: 6x^5 - 15x^4 + 10x^3.
fn smoothstep(x: f64) -> f64 {
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}
