//! Cutting a fault's part by a younger fault's zone (NURBS paper, section
//! 3.2): the part on the hanging-wall side and the part on the footwall side,
//! each ending on the zone's face on its side (On-To-Surface), the
//! hanging-wall one displaced by the slip (Vector-Link).
//!
//! - [`Zone`] is the cutting fault: its exact mid-surface (through a
//!   [`Projector`]) and half its thickness.
//! - [`sides`] keeps each side of a mesh beyond the zone's face on that
//!   side, capped on that face so a closed part stays closed; [`inside`] is
//!   what lies between the faces.
//! - [`drag`] is the small-displacement deformation: the mesh moved by
//!   `slip * w(d)`, w rising smoothly from 0 to 1 across the zone and its
//!   drag reach, normals carried through the deformation exactly.
//! - [`Zone::project_slip`] removes the slip's component normal to the zone,
//!   so the displaced side slides along it.
//!
//! Nothing here knows about relations or names; the build's interaction stage
//! decides what to cut, in which order, and what the pieces are called.

use super::foot::{Foot, Projector};
use super::halfspace::cut_by;
use super::mesh::TriMesh;
pub use super::triangulate::CapError;
use super::vec3::{add, dist, dot, norm, scale, sub, unit};
use super::zone::Face;
pub use super::zone::Feet;

/// The side of a fault zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// The side the oriented normal points to (docs/language.md).
    Hanging,
    Foot,
}

impl Side {
    /// `hw` or `fw`, as in part names.
    pub fn short(self) -> &'static str {
        match self {
            Side::Hanging => "hw",
            Side::Foot => "fw",
        }
    }
}

/// The cutting fault: its mid-surface and half thickness.
#[derive(Clone, Copy)]
pub struct Zone<'a> {
    pub proj: &'a Projector<'a>,
    pub half: f64,
    /// Vertices within this distance of a face are moved onto it.
    pub snap: f64,
}

/// One side of a mesh cut by a zone.
pub struct Piece {
    pub mesh: TriMesh,
    /// The vertices on the zone's face (the border of the cut), with the
    /// feet the cut found for them.
    pub border: Vec<([f64; 3], Foot)>,
}

/// Why a cut failed: the mesh is not a closed, consistently oriented surface
/// where the face crosses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CutError(pub CapError);

impl std::fmt::Display for CutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            CapError::Open(n) => write!(
                f,
                "the cut does not close ({n} open ends): the part is not a closed surface there"
            ),
            CapError::StrayHole => write!(
                f,
                "the cut has a hole outside any outline: the part is inside out or self-intersecting there"
            ),
        }
    }
}

impl std::error::Error for CutError {}

impl Zone<'_> {
    /// The face on `side`: its signed distance from the mid-surface.
    pub fn level(&self, side: Side) -> f64 {
        match side {
            Side::Hanging => self.half,
            Side::Foot => -self.half,
        }
    }

    /// `slip` without its component along `normal` (a unit vector).
    pub fn project_slip(slip: [f64; 3], normal: [f64; 3]) -> [f64; 3] {
        sub(slip, scale(normal, dot(slip, normal)))
    }
}

/// `mesh` beyond the level `d = level` of the zone (`above`: where
/// `d > level`, else where `d < level`), capped on that level when `closed`.
/// `feet` may be shared by the cuts of one mesh (or of several).
pub fn cut_at(
    mesh: &TriMesh,
    zone: &Zone,
    level: f64,
    above: bool,
    closed: bool,
    feet: &Feet,
) -> Result<Piece, CutError> {
    let face = Face::new(zone.proj, level, above, zone.snap, feet);
    let c = cut_by(mesh, &face, closed).map_err(CutError)?;
    let border = c.border.into_iter().map(|p| (p, face.foot(p))).collect();
    Ok(Piece {
        mesh: c.mesh,
        border,
    })
}

/// The hanging-wall piece of `hw_source` (beyond the upper face) and the
/// footwall piece of `fw_source` (beyond the lower face); they are the same
/// mesh unless the hanging wall was moved first.
///
/// The hanging-wall piece is cut from what lies above the lower face, which
/// is cut from the same edges as the footwall piece: so the footwall piece,
/// the zone's share ([`inside`]) and the hanging-wall piece of one mesh are
/// cut from the same edges face by face, their caps are the same triangles,
/// and their volumes add up to the mesh's to rounding (not just to the
/// caps' sag on a curved zone).
///
/// The two sides are cut in parallel (each with its own memo of feet; a
/// foot is a pure function of the point, so the results do not depend on
/// it).
pub fn sides(
    hw_source: &TriMesh,
    fw_source: &TriMesh,
    zone: &Zone,
    closed: bool,
) -> Result<(Piece, Piece), CutError> {
    let h = zone.half;
    let (fw, hw) = rayon::join(
        || cut_at(fw_source, zone, -h, false, closed, &Feet::default()),
        || {
            let feet = Feet::default();
            let rest = cut_at(hw_source, zone, -h, true, closed, &feet)?;
            cut_at(&rest.mesh, zone, h, true, closed, &feet)
        },
    );
    Ok((hw?, fw?))
}

/// The part of `mesh` inside the zone (between its faces), capped: what a
/// cut removes (cut as [`sides`] cuts, so the three fit exactly).
pub fn inside(mesh: &TriMesh, zone: &Zone, closed: bool, feet: &Feet) -> Result<TriMesh, CutError> {
    let h = zone.half;
    let rest = cut_at(mesh, zone, -h, true, closed, feet)?;
    Ok(cut_at(&rest.mesh, zone, h, false, closed, feet)?.mesh)
}

/// `mesh` moved by `slip` (rigidly).
pub fn translate(mesh: &TriMesh, slip: [f64; 3]) -> TriMesh {
    TriMesh {
        positions: mesh.positions.iter().map(|&p| add(p, slip)).collect(),
        normals: mesh.normals.clone(),
        triangles: mesh.triangles.clone(),
    }
}

/// Small displacement: every point p of `mesh` moved by `slip * w(d(p))`,
/// where d is the signed distance to the zone's mid-surface and w rises from
/// 0 at `d = -(half + reach)` to 1 at `d = half + reach` (quintic smoothstep,
/// so the surface stays C2 across the zone). `slip` must be parallel to the
/// zone (see [`Zone::project_slip`]). Normals follow the deformation
/// gradient `F = I + slip ⊗ w'(d) n`, exactly: `n' ∝ n - w'(d) (slip·n) n_Y`.
///
/// With `taper = Some(len)` (a slit: the zone ends inside the mesh), the slip
/// is also scaled by a smoothstep of the foot's distance from the zone's
/// edge over `len`, so it vanishes at the edge and beyond (normals then
/// follow only the across-zone part of the gradient).
pub fn drag(mesh: &mut TriMesh, zone: &Zone, slip: [f64; 3], reach: f64, taper: Option<f64>) {
    let edge = zone.half + reach;
    if edge.is_nan() || edge <= 0.0 || norm(slip) == 0.0 {
        return;
    }
    let mut hint = (0, 0);
    let taper_at = |len: f64, (u, v): (f64, f64)| {
        smoothstep((zone.proj.edge_distance(u, v) / len).clamp(0.0, 1.0))
    };
    // The last point found beyond the drag, and its quick distance: the
    // distance changes by at most about twice the distance moved (allowing
    // for the tangent continuation past the zone's edges), so a point near
    // it is beyond the drag on the same side, without a walk.
    let mut last: Option<([f64; 3], f64)> = None;
    for (p, n) in mesh.positions.iter_mut().zip(mesh.normals.iter_mut()) {
        if let Some((q, dq)) = last {
            let reach = 2.0 * dist(*p, q) + zone.proj.margin() + zone.proj.hint_error(dq);
            if dq.abs() > edge + reach {
                if dq < 0.0 {
                    continue;
                }
                if taper.is_none() {
                    *p = add(*p, slip);
                    continue;
                }
            }
        }
        let quick = zone.proj.side_hint(*p, &mut hint);
        let (d, ny, along) = if quick.abs() > edge + zone.proj.margin() {
            last = Some((*p, quick));
            // Outside the drag: fixed (footwall) or moved by the whole slip,
            // tapered for a slit by where the exact foot is (the nearest
            // sample's parameters would step the taper from sample to
            // sample and tear the surface, or fold it).
            if quick < 0.0 {
                continue;
            }
            let along = taper.map_or(1.0, |len| {
                let f = zone.proj.foot_near(*p, &mut hint);
                taper_at(len, (f.u, f.v))
            });
            (quick, None, along)
        } else {
            let f = zone.proj.foot_near(*p, &mut hint);
            let along = match taper {
                Some(len) if f.inside => taper_at(len, (f.u, f.v)),
                Some(_) => 0.0,
                None => 1.0,
            };
            (f.distance, Some(f.normal), along)
        };
        let x = ((d + edge) / (2.0 * edge)).clamp(0.0, 1.0);
        let w = smoothstep(x) * along;
        if w == 0.0 {
            continue;
        }
        let slip = scale(slip, along);
        *p = add(*p, scale(slip, smoothstep(x)));
        if let (Some(ny), true) = (ny, x > 0.0 && x < 1.0) {
            let dw = 30.0 * x * x * (x - 1.0) * (x - 1.0) / (2.0 * edge);
            let m = sub(*n, scale(ny, dw * dot(slip, *n)));
            if let Some(m) = unit(m) {
                *n = m;
            }
        }
    }
}

/// The share of the slip [`drag`] moves a point at signed distance `d` from
/// the zone's mid-surface by (without a taper): 0 on the footwall beyond the
/// reach, 1 on the hanging wall beyond it.
pub fn drag_weight(zone: &Zone, d: f64, reach: f64) -> f64 {
    let edge = zone.half + reach;
    if edge.is_nan() || edge <= 0.0 {
        return if d > 0.0 { 1.0 } else { 0.0 };
    }
    smoothstep(((d + edge) / (2.0 * edge)).clamp(0.0, 1.0))
}

/// `points` moved as [`drag`] moves the vertices of a mesh.
pub fn drag_points(
    points: &[[f64; 3]],
    zone: &Zone,
    slip: [f64; 3],
    reach: f64,
    taper: Option<f64>,
) -> Vec<[f64; 3]> {
    let mut m = TriMesh {
        positions: points.to_vec(),
        normals: vec![[0.0, 0.0, 1.0]; points.len()],
        triangles: Vec::new(),
    };
    drag(&mut m, zone, slip, reach, taper);
    m.positions
}

/// C2 smoothstep on [0, 1]: 6x^5 - 15x^4 + 10x^3.
fn smoothstep(x: f64) -> f64 {
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}
