//! The half-space cutter: cuts a mesh by one surface, keeps one side and,
//! for a closed mesh, caps the cut so the kept part is closed again. What
//! the surface is comes from a [`Cutter`]: one face plane of the clipping
//! box (the layer above, `clip`), or one face of a fault zone (`zone`),
//! which is curved and charted in the fault's own parameters.
//!
//! Each triangle that crosses the surface is split along it (the new vertex
//! on an edge comes from the cutter, as a pure function of the edge's end
//! positions, so triangles that share the edge share the vertex bits) and
//! contributes one directed segment of the cut in the cutter's chart; those
//! segments bound the cap, which [`super::triangulate`] fills.

use super::FastMap as HashMap;

use super::aabb::Aabb;
use super::mesh::TriMesh;
use super::predicates::orient2d;
use super::triangulate::{triangulate, CapError};
use super::vec3::lex_cmp;

/// What a mesh is cut by: one plane of the clipping box (`clip`), one
/// face of a fault zone (`zone`). The cut keeps the side a cutter
/// classifies as kept, and caps it in the cutter's 2-D chart.
///
/// Every method must be a pure function of its arguments (the same bits in,
/// the same bits out): a position shared by several vertices (rim vertices
/// split for sharp normals) must be classified, cut and charted the same way
/// each time, or the cut would not close.
pub(crate) trait Cutter {
    /// `(keep, on)`: whether `p` is on the kept side, and whether it lies on
    /// the cutting surface (within the cutter's snap distance). An `on` point
    /// is kept or not as the cutter decides, the same for all on points.
    fn classify(&self, p: [f64; 3]) -> (bool, bool);
    /// An `on` point moved onto the cutting surface.
    fn snap(&self, p: [f64; 3]) -> [f64; 3];
    /// The cut point of the edge from kept `inside` to dropped `outside`, and
    /// where it lies along the edge (0 at `inside`, 1 at `outside`), by which
    /// the vertex normal is interpolated.
    fn split(&self, inside: [f64; 3], outside: [f64; 3]) -> ([f64; 3], f64);
    /// Coordinates of a point of the cutting surface in a 2-D chart that is
    /// counter-clockwise seen from outside the kept side.
    fn chart(&self, p: [f64; 3]) -> [f64; 2];
    /// The normal of a cap vertex at `p`: outward from the kept side.
    fn cap_normal(&self, p: [f64; 3]) -> [f64; 3];
    /// The cutting surface is curved: where a cap cannot have the
    /// constrained Delaunay triangulation, the ear-clipped fallback is still
    /// flipped toward it, to keep triangles short across the curvature.
    const CURVED: bool = false;
}

/// On the kept side.
const KEEP: u8 = 1;
/// On the cutting surface, or within the cutter's snap distance of it and
/// moved onto it.
const ON: u8 = 2;

/// Set on an [`ON`] vertex once a kept triangle uses it.
const USED: u8 = 4;

/// The output under construction.
struct Builder<'a, C> {
    src: &'a TriMesh,
    cutter: &'a C,
    closed: bool,
    flags: Vec<u8>,
    /// Output index of each input vertex, `u32::MAX` until it has one.
    remap: Vec<u32>,
    splits: HashMap<u64, u32>,
    out: TriMesh,
    bounds: Aabb,
    /// Cap boundary edges, counter-clockwise around the cap in the chart.
    rim: Vec<[[f64; 2]; 2]>,
    /// The position of each rim point, by the bits of its chart coordinates.
    rim_points: HashMap<[u64; 2], [f64; 3]>,
    /// Chart coordinates of output vertices, once computed.
    charts: HashMap<u32, [f64; 2]>,
    /// Output vertices on the cutting surface (cut points and vertices on it).
    border: Vec<u32>,
    /// Edges of kept triangles that lie in the plane: the body touches the
    /// plane along them from inside, and a cap diagonal along one would
    /// share it (a pinch the welded mesh cannot tell from a fold).
    seams: Vec<[[f64; 2]; 2]>,
}

impl<C: Cutter> Builder<'_, C> {
    /// A source position, snapped onto the plane when flagged [`ON`].
    fn pos(&self, i: u32) -> [f64; 3] {
        let p = self.src.positions[i as usize];
        if self.flags[i as usize] & ON != 0 {
            self.cutter.snap(p)
        } else {
            p
        }
    }

    fn push(&mut self, p: [f64; 3], n: [f64; 3]) -> u32 {
        let r = self.out.positions.len() as u32;
        self.out.positions.push(p);
        self.out.normals.push(n);
        self.bounds.include(p);
        r
    }

    /// The output index of input vertex `i` (kept, or on the plane).
    fn vertex(&mut self, i: u32) -> u32 {
        let f = &mut self.flags[i as usize];
        if *f & ON != 0 {
            *f |= USED;
        }
        let r = self.remap[i as usize];
        if r != u32::MAX {
            return r;
        }
        let r = self.push(self.pos(i), self.src.normals[i as usize]);
        self.remap[i as usize] = r;
        if self.flags[i as usize] & ON != 0 {
            self.border.push(r);
        }
        r
    }

    /// The cut point of the edge from kept vertex `vin` to dropped vertex
    /// `vout`: one of them when it lies on the plane, else a new vertex shared
    /// by both triangles on the edge.
    fn split(&mut self, vin: u32, vout: u32) -> u32 {
        let (fin, fout) = (self.flags[vin as usize], self.flags[vout as usize]);
        if fin & ON != 0 {
            return self.vertex(vin);
        }
        if fout & ON != 0 {
            return self.vertex(vout);
        }
        let key = (u64::from(vin.min(vout)) << 32) | u64::from(vin.max(vout));
        if let Some(&r) = self.splits.get(&key) {
            return r;
        }
        let (pi, po) = (
            self.src.positions[vin as usize],
            self.src.positions[vout as usize],
        );
        let (p, t) = self.cutter.split(pi, po);
        let (ni, no) = (
            self.src.normals[vin as usize],
            self.src.normals[vout as usize],
        );
        let mut n = [0.0; 3];
        for k in 0..3 {
            n[k] = ni[k] + t * (no[k] - ni[k]);
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = if len > 0.0 && len.is_finite() {
            [n[0] / len, n[1] / len, n[2] / len]
        } else {
            ni
        };
        let r = self.push(p, n);
        self.splits.insert(key, r);
        self.border.push(r);
        r
    }

    fn at(&self, r: u32) -> [f64; 3] {
        self.out.positions[r as usize]
    }

    /// The chart coordinates of output vertex `r` (computed once).
    fn uv(&mut self, r: u32) -> [f64; 2] {
        if let Some(&uv) = self.charts.get(&r) {
            return uv;
        }
        let uv = self.cutter.chart(self.at(r));
        self.charts.insert(r, uv);
        uv
    }

    /// Records a cap boundary edge from output vertex `a` to `b`.
    fn rim_edge(&mut self, a: u32, b: u32) {
        let (ua, ub) = (self.uv(a), self.uv(b));
        if ua != ub {
            self.rim_points.insert(bits(ua), self.at(a));
            self.rim_points.insert(bits(ub), self.at(b));
            self.rim.push([ua, ub]);
        }
    }

    /// A triangle with a corner on the plane, or crossing it.
    #[inline(never)]
    fn triangle(&mut self, t: [u32; 3], f: [u8; 3]) {
        let kept = (f[0] & KEEP) + (f[1] & KEEP) + (f[2] & KEEP);
        if kept == 3 {
            // A triangle lying in a max plane (on-plane points count as inside)
            // that faces into the body: the body is outside here, and in the
            // limit the triangle and the cap over it cancel. Drop it and let
            // its edges cancel against the cap's.
            if self.closed && (f[0] & f[1] & f[2] & ON) != 0 {
                let x = t.map(|i| self.pos(i));
                let p = x.map(|x| self.cutter.chart(x));
                if orient2d(p[0], p[1], p[2]) <= 0.0 {
                    for k in 0..3 {
                        self.rim_points.insert(bits(p[k]), x[k]);
                        self.rim.push([p[k], p[(k + 1) % 3]]);
                    }
                    return;
                }
            }
            let o = t.map(|i| self.vertex(i));
            // Snapping can move two corners onto the same point.
            let [p, q, r] = o.map(|i| self.at(i));
            if p != q && q != r && r != p {
                self.out.triangles.push(o);
                if self.closed {
                    for k in 0..3 {
                        if f[k] & f[(k + 1) % 3] & ON != 0 {
                            let seam = [self.uv(o[k]), self.uv(o[(k + 1) % 3])];
                            self.seams.push(seam);
                        }
                    }
                }
            }
            return;
        }
        let mut poly = [0u32; 4];
        let mut len = 0;
        let (mut exit, mut entry) = (0, 0);
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            let (ki, kj) = (f[k] & KEEP != 0, f[(k + 1) % 3] & KEEP != 0);
            if ki {
                poly[len] = self.vertex(i);
                len += 1;
            }
            if ki != kj {
                let r = if ki {
                    self.split(i, j)
                } else {
                    self.split(j, i)
                };
                poly[len] = r;
                len += 1;
                if ki {
                    exit = r;
                } else {
                    entry = r;
                }
            }
        }
        // Drop repeated points: a cut through a vertex repeats it, and two cut
        // points can round to the same position (the triangle between them
        // would be degenerate once positions are welded).
        let mut q = [0u32; 4];
        let mut m = 0;
        for &r in &poly[..len] {
            if m == 0 || self.at(q[m - 1]) != self.at(r) {
                q[m] = r;
                m += 1;
            }
        }
        while m > 1 && self.at(q[m - 1]) == self.at(q[0]) {
            m -= 1;
        }
        if m >= 3 {
            self.out.triangles.push([q[0], q[1], q[2]]);
            if m == 4 {
                self.out.triangles.push([q[0], q[2], q[3]]);
            }
        }
        // The kept part's boundary runs exit -> entry along the plane; the cap
        // runs the other way.
        if self.closed {
            self.rim_edge(entry, exit);
        }
    }
}

/// What [`cut_by`] returns.
pub(crate) struct Cut {
    pub mesh: TriMesh,
    pub bounds: Aabb,
    /// Positions of the cut's border on the cutting surface: the cut points
    /// and the vertices that lay on it, each once.
    pub border: Vec<[f64; 3]>,
}

/// Cuts `mesh` by `cutter`, keeping the side it keeps, and for a closed mesh
/// caps the cut in the cutter's chart. Returns the mesh and its bounds.
pub(crate) fn cut_by<C: Cutter>(mesh: &TriMesh, cutter: &C, closed: bool) -> Result<Cut, CapError> {
    let n = mesh.positions.len();
    let mut b = Builder {
        src: mesh,
        cutter,
        closed,
        flags: Vec::with_capacity(n),
        remap: Vec::with_capacity(n),
        splits: HashMap::with_capacity_and_hasher(256, Default::default()),
        out: TriMesh {
            positions: Vec::with_capacity(n),
            normals: Vec::with_capacity(n),
            triangles: Vec::with_capacity(mesh.triangles.len()),
        },
        bounds: Aabb::EMPTY,
        rim: Vec::new(),
        rim_points: HashMap::default(),
        charts: HashMap::default(),
        border: Vec::new(),
        seams: Vec::new(),
    };
    // Classify the vertices and copy the kept ones, in order.
    let mut kept_on = 0usize;
    for (p, nrm) in mesh.positions.iter().zip(&mesh.normals) {
        let (keep, on) = cutter.classify(*p);
        b.flags.push(u8::from(keep) * KEEP + u8::from(on) * ON);
        if keep {
            let p = if on {
                kept_on += 1;
                cutter.snap(*p)
            } else {
                *p
            };
            let r = b.push(p, *nrm);
            b.remap.push(r);
        } else {
            b.remap.push(u32::MAX);
        }
    }
    for &t in &mesh.triangles {
        let f = t.map(|i| b.flags[i as usize]);
        let (any, all) = (f[0] | f[1] | f[2], f[0] & f[1] & f[2]);
        if all & KEEP != 0 && any & ON == 0 {
            let o = t.map(|i| b.remap[i as usize]);
            b.out.triangles.push(o);
        } else if any & KEEP != 0 {
            b.triangle(t, f);
        }
    }
    let bounds = b.bounds;
    let mut border: Vec<[f64; 3]> = b
        .border
        .iter()
        .map(|&r| b.out.positions[r as usize])
        .collect();
    border.sort_unstable_by(|p, q| lex_cmp(*p, *q));
    border.dedup();
    let (mut out, rim, seams, rim_points) = (b.out, b.rim, b.seams, b.rim_points);
    if kept_on > 0 {
        // Kept vertices on the surface are copied up front; drop those that no
        // kept triangle uses (where the body only touches it from outside).
        let unused = |i: usize| b.flags[i] & (KEEP | ON | USED) == KEEP | ON;
        if (0..n).any(unused) {
            let mut keep = vec![true; out.positions.len()];
            for i in (0..n).filter(|&i| unused(i)) {
                keep[b.remap[i] as usize] = false;
            }
            compact(&mut out, &keep);
        }
    }
    if closed && !rim.is_empty() {
        let cap = triangulate(&rim, &seams, C::CURVED)?;
        let mut ids = vec![u32::MAX; cap.points.len()];
        for t in &cap.triangles {
            let o = t.map(|i| {
                let r = &mut ids[i as usize];
                if *r == u32::MAX {
                    *r = out.positions.len() as u32;
                    let p = rim_points[&bits(cap.points[i as usize])];
                    out.positions.push(p);
                    out.normals.push(cutter.cap_normal(p));
                }
                *r
            });
            out.triangles.push(o);
        }
    }
    // Sized for the input and grown by the cut points and the cap: give
    // back what the part does not use, since parts are kept.
    out.positions.shrink_to_fit();
    out.normals.shrink_to_fit();
    out.triangles.shrink_to_fit();
    Ok(Cut {
        mesh: out,
        bounds,
        border,
    })
}

/// The bits of chart coordinates, as a map key.
fn bits(uv: [f64; 2]) -> [u64; 2] {
    [uv[0].to_bits(), uv[1].to_bits()]
}

/// Removes the vertices not marked in `keep` (which no triangle uses).
fn compact(m: &mut TriMesh, keep: &[bool]) {
    let mut remap = vec![u32::MAX; keep.len()];
    let mut next = 0usize;
    for i in 0..keep.len() {
        if keep[i] {
            remap[i] = next as u32;
            m.positions[next] = m.positions[i];
            m.normals[next] = m.normals[i];
            next += 1;
        }
    }
    m.positions.truncate(next);
    m.normals.truncate(next);
    for t in &mut m.triangles {
        *t = t.map(|i| remap[i as usize]);
    }
}
