//! A large cut along a curved cutting fault: the hanging-wall block slides
//! along the fault's surface instead of straight past it (docs/language.md,
//! "What moves").
//!
//! Moved rigidly by the slip s, a point on a curved fault Y's face leaves
//! that face by the sagitta, about the curvature times |s|^2 / 2: on the
//! convex side the cut then takes a sliver of the fault zone into the
//! hanging-wall part, on the concave side it drops a sliver of the part, and
//! the part's trace on Y moves by more or less than the slip. So each point
//! p of a part moved as Y's block (to p + s, s the field's share of the slip
//! at p) is carried along Y instead: its foot on Y's mid-surface, at signed
//! distance d, is moved by s turned into Y's tangent plane there (same
//! length) and brought back onto the mid-surface (the foot f' of that
//! point), and p is placed at distance d along the normal there, f' + d n'.
//! Near a circular cylinder with the slip around its axis this is the
//! rotation about the axis by atan(|s| / R) (lengths, volumes and distances
//! to Y kept); on a plane, or with the slip along a cylinder's straight
//! generators, it is the rigid move itself, and the part keeps the rigid
//! move's bits. Far from Y the carry blends into the rigid move (in full up
//! to `near` from the mid-surface, none past twice that), so the block
//! away from the fault moves by the slip.

use crate::geometry::cut::Zone;
use crate::geometry::mesh::TriMesh;
use crate::geometry::vec3::{add, cross, dist, dot, norm, scale, sub};

/// A part is carried only if some point moves off its rigid place by more
/// than this share of the cut's snap distance: below it Y is flat where the
/// part lies (rounding of the feet), and the rigid move's bits are kept.
const NEGLIGIBLE_SHARE: f64 = 1e-3;

/// Where one point goes: its place and the rotation of its normal (axis
/// times angle).
#[derive(Clone, Copy)]
struct Carry {
    to: [f64; 3],
    turn: [f64; 3],
}

/// `moved` (the points `before`, each moved rigidly as Y's block) carried
/// along Y's surface: `None` if no point moves off its rigid place by more
/// than a negligible distance (Y is flat there, or the slip runs along a
/// straight line of Y).
fn carries(y: &Zone, before: &[[f64; 3]], moved: &[[f64; 3]], near: f64) -> Option<Vec<Carry>> {
    let proj = y.proj;
    let mut hint = (0, 0);
    let mut apart: f64 = 0.0;
    let out: Vec<Carry> = before
        .iter()
        .zip(moved)
        .map(|(&p, &p1)| {
            let rigid = Carry {
                to: p1,
                turn: [0.0; 3],
            };
            let s = sub(p1, p);
            let quick = proj.side_hint(p, &mut hint);
            if norm(s) == 0.0 || quick.abs() - proj.hint_error(quick) > 2.0 * near {
                return rigid;
            }
            let f = proj.foot_near(p, &mut hint);
            let w = blend(f.distance.abs(), near);
            if w == 0.0 || !f.inside {
                return rigid;
            }
            // The slip along Y at the foot: in Y's tangent plane there, as
            // long as the slip (every foot moves by the same length).
            let t = sub(s, scale(f.normal, dot(s, f.normal)));
            let l = norm(t);
            if l == 0.0 {
                return rigid;
            }
            let t = scale(t, norm(s) / l);
            let g = proj.foot_near(add(f.point, t), &mut hint);
            if !g.inside {
                return rigid;
            }
            let along = add(g.point, scale(g.normal, f.distance));
            let to = add(p1, scale(sub(along, p1), w));
            apart = apart.max(dist(to, p1));
            Carry {
                to,
                turn: scale(rotation(f.normal, g.normal), w),
            }
        })
        .collect();
    (apart > NEGLIGIBLE_SHARE * y.snap).then_some(out)
}

/// `moved` (the vertices of `before` moved rigidly as Y's block) carried
/// along Y, normals turned with it; `None` where Y is flat there.
pub(super) fn carry_mesh(
    y: &Zone,
    before: &TriMesh,
    moved: &TriMesh,
    near: f64,
) -> Option<TriMesh> {
    let c = carries(y, &before.positions, &moved.positions, near)?;
    Some(TriMesh {
        positions: c.iter().map(|c| c.to).collect(),
        normals: moved
            .normals
            .iter()
            .zip(&c)
            .map(|(&n, c)| turned(n, c.turn))
            .collect(),
        triangles: moved.triangles.clone(),
    })
}

/// Points moved rigidly from `before` to `moved` as Y's block, carried
/// along Y as [`carry_mesh`] carries a mesh's vertices.
pub(super) fn carry_points(
    y: &Zone,
    before: &[[f64; 3]],
    moved: &[[f64; 3]],
    near: f64,
) -> Vec<[f64; 3]> {
    match carries(y, before, moved, near) {
        Some(c) => c.into_iter().map(|c| c.to).collect(),
        None => moved.to_vec(),
    }
}

/// The share of the carry at distance `d` from Y's mid-surface: 1 up to
/// `near`, falling (quintic smoothstep) to 0 at twice that.
fn blend(d: f64, near: f64) -> f64 {
    if d <= near {
        return 1.0;
    }
    let x = ((d - near) / near).min(1.0);
    1.0 - x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

/// The rotation taking unit vector `a` to unit vector `b`, as axis times
/// angle.
fn rotation(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let axis = cross(a, b);
    let sin = norm(axis);
    if sin == 0.0 {
        return [0.0; 3];
    }
    scale(axis, sin.atan2(dot(a, b)) / sin)
}

/// `n` turned by the rotation `turn` (axis times angle; Rodrigues).
fn turned(n: [f64; 3], turn: [f64; 3]) -> [f64; 3] {
    let angle = norm(turn);
    if angle == 0.0 {
        return n;
    }
    let k = scale(turn, 1.0 / angle);
    let (s, c) = angle.sin_cos();
    add(
        add(scale(n, c), scale(cross(k, n), s)),
        scale(k, dot(k, n) * (1.0 - c)),
    )
}
