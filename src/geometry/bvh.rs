//! A static bounding-volume hierarchy over a mesh's triangles.
//!
//! An axis-aligned box tree in one flat `Vec`: the root is node 0, an inner
//! node's two children are adjacent, and a leaf holds up to [`LEAF_SIZE`]
//! triangles (a range of [`Bvh::order`]). Built top-down by a median split on
//! the longest axis of the triangles' centroids, ties broken by triangle
//! index, so the same mesh always gives the same tree; the node boxes are then
//! fitted bottom-up in one pass (each triangle box read once). Triangles with an
//! out-of-range index or a non-finite corner are left out.
//!
//! Box tests are closed: boxes that only touch overlap.

use super::intersect::{clip_to_box, triangle_distance};
use super::mesh::TriMesh;

/// Most triangles in one leaf.
pub const LEAF_SIZE: usize = 4;

/// A closed axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

impl Aabb {
    /// The box of no points (the identity of [`union`](Self::union)).
    pub const EMPTY: Aabb = Aabb {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    pub fn of_points(points: &[[f64; 3]]) -> Aabb {
        points
            .iter()
            .fold(Aabb::EMPTY, |b, p| b.union(&Aabb { lo: *p, hi: *p }))
    }

    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            lo: [0, 1, 2].map(|k| self.lo[k].min(o.lo[k])),
            hi: [0, 1, 2].map(|k| self.hi[k].max(o.hi[k])),
        }
    }

    /// The closed boxes share a point.
    pub fn overlaps(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] && o.lo[k] <= self.hi[k])
    }

    /// Squared distance between the boxes (0 if they overlap): a lower bound
    /// for the squared distance of anything inside them.
    pub fn distance2(&self, o: &Aabb) -> f64 {
        (0..3)
            .map(|k| {
                let g = (o.lo[k] - self.hi[k]).max(self.lo[k] - o.hi[k]).max(0.0);
                g * g
            })
            .sum()
    }

    fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.hi[k] - self.lo[k])
    }

    fn half_area(&self) -> f64 {
        let e = self.extent();
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }
}

/// A triangle and its box's centre, while the tree is built.
#[derive(Clone, Copy)]
struct Item {
    c: [f64; 3],
    t: u32,
}

/// One node: a leaf if `count > 0` (triangles `order[first..first + count]`),
/// otherwise an inner node with children `first` and `first + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub bbox: Aabb,
    pub first: u32,
    pub count: u32,
}

impl Node {
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// The hierarchy of one mesh. It refers to the mesh's triangles by index and
/// holds their boxes, so box queries need no mesh; distance queries take the
/// mesh it was built from.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// Triangle indices, leaf by leaf.
    pub order: Vec<u32>,
    /// Bounding box of every triangle of the mesh, by triangle index
    /// ([`Aabb::EMPTY`] for those left out).
    pub boxes: Vec<Aabb>,
}

/// The closest pair found by [`Bvh::closest_pair`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    pub distance: f64,
    pub tri_a: u32,
    pub tri_b: u32,
    pub on_a: [f64; 3],
    pub on_b: [f64; 3],
}

impl Bvh {
    /// The triangles of a leaf.
    fn leaf(&self, n: &Node) -> &[u32] {
        &self.order[n.first as usize..(n.first + n.count) as usize]
    }

    pub fn new(mesh: &TriMesh) -> Bvh {
        let n = mesh.positions.len();
        let mut boxes = Vec::with_capacity(mesh.triangles.len());
        let mut centroids = Vec::with_capacity(mesh.triangles.len());
        let mut order = Vec::with_capacity(mesh.triangles.len());
        for (i, t) in mesh.triangles.iter().enumerate() {
            let ok = t.iter().all(|&v| (v as usize) < n)
                && t.iter()
                    .all(|&v| mesh.positions[v as usize].iter().all(|x| x.is_finite()));
            if !ok {
                boxes.push(Aabb::EMPTY);
                centroids.push([0.0; 3]);
                continue;
            }
            let b = Aabb::of_points(&t.map(|v| mesh.positions[v as usize]));
            centroids.push([0, 1, 2].map(|k| 0.5 * (b.lo[k] + b.hi[k])));
            boxes.push(b);
            order.push(i as u32);
        }
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * order.len() / LEAF_SIZE + 1),
            order,
            boxes,
        };
        if !bvh.order.is_empty() {
            bvh.nodes.push(Node {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            let mut items: Vec<Item> = bvh
                .order
                .iter()
                .map(|&t| Item {
                    c: centroids[t as usize],
                    t,
                })
                .collect();
            bvh.build(0, 0, &mut items);
            for (o, it) in bvh.order.iter_mut().zip(&items) {
                *o = it.t;
            }
            bvh.fit_boxes();
        }
        bvh
    }

    /// Splits `items` (those of `order[lo..lo + items.len()]`) under `node`:
    /// topology only, the boxes are filled in bottom-up by
    /// [`fit_boxes`](Self::fit_boxes), so each triangle box is read once
    /// rather than once per level. The centroids travel with their triangles,
    /// so each level reads contiguous memory.
    fn build(&mut self, node: usize, lo: usize, items: &mut [Item]) {
        if items.len() <= LEAF_SIZE {
            self.nodes[node] = Node {
                bbox: Aabb::EMPTY,
                first: lo as u32,
                count: items.len() as u32,
            };
            return;
        }
        let (mut clo, mut chi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for it in items.iter() {
            for k in 0..3 {
                clo[k] = clo[k].min(it.c[k]);
                chi[k] = chi[k].max(it.c[k]);
            }
        }
        let e = [0, 1, 2].map(|k| chi[k] - clo[k]);
        let axis = if e[0] >= e[1] && e[0] >= e[2] {
            0
        } else if e[1] >= e[2] {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |x, y| {
            x.c[axis].total_cmp(&y.c[axis]).then(x.t.cmp(&y.t))
        });
        let first = self.nodes.len();
        let child = Node {
            bbox: Aabb::EMPTY,
            first: 0,
            count: 0,
        };
        self.nodes.push(child);
        self.nodes.push(child);
        self.nodes[node] = Node {
            bbox: Aabb::EMPTY,
            first: first as u32,
            count: 0,
        };
        let (left, right) = items.split_at_mut(mid);
        self.build(first, lo, left);
        self.build(first + 1, lo + mid, right);
    }

    /// Every node's box, bottom-up: children are always stored after their
    /// parent, so one reverse pass sees both children before the parent.
    fn fit_boxes(&mut self) {
        for i in (0..self.nodes.len()).rev() {
            let n = self.nodes[i];
            let bbox = if n.is_leaf() {
                self.leaf(&n)
                    .iter()
                    .fold(Aabb::EMPTY, |b, &t| b.union(&self.boxes[t as usize]))
            } else {
                let (a, b) = (n.first as usize, n.first as usize + 1);
                self.nodes[a].bbox.union(&self.nodes[b].bbox)
            };
            self.nodes[i].bbox = bbox;
        }
    }

    /// Box of all (finite, valid) triangles; `None` if there are none.
    pub fn root(&self) -> Option<Aabb> {
        self.nodes.first().map(|n| n.bbox)
    }

    /// Every pair (triangle of `self`, triangle of `other`) whose bounding
    /// boxes overlap, each once, in a fixed order.
    pub fn overlapping_pairs(&self, other: &Bvh, visit: impl FnMut(u32, u32)) {
        self.overlapping_pairs_within(other, None, visit)
    }

    /// [`overlapping_pairs`](Self::overlapping_pairs) restricted to triangles
    /// whose boxes also overlap `within`.
    pub fn overlapping_pairs_within(
        &self,
        other: &Bvh,
        within: Option<Aabb>,
        mut visit: impl FnMut(u32, u32),
    ) {
        self.overlapping_pairs_until(other, within, |i, j| {
            visit(i, j);
            false
        });
    }

    /// Every pair of leaves (of `self`, of `other`) whose boxes overlap, as
    /// their triangles, each once, in a fixed order: the neighbourhood of a
    /// contact without a test per triangle pair.
    pub fn overlapping_leaves(&self, other: &Bvh, mut visit: impl FnMut(&[u32], &[u32])) {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return;
        }
        let mut stack = vec![(0u32, 0u32)];
        while let Some((i, j)) = stack.pop() {
            let (na, nb) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if !na.bbox.overlaps(&nb.bbox) {
                continue;
            }
            let split_a = match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    visit(self.leaf(na), other.leaf(nb));
                    continue;
                }
                (false, true) => true,
                (true, false) => false,
                (false, false) => na.bbox.half_area() >= nb.bbox.half_area(),
            };
            if split_a {
                stack.push((na.first + 1, j));
                stack.push((na.first, j));
            } else {
                stack.push((i, nb.first + 1));
                stack.push((i, nb.first));
            }
        }
    }

    /// The pairs of [`overlapping_pairs_within`](Self::overlapping_pairs_within)
    /// in the same fixed order, until `visit` returns `true`; returns whether
    /// it did (the traversal stopped early).
    pub fn overlapping_pairs_until(
        &self,
        other: &Bvh,
        within: Option<Aabb>,
        mut visit: impl FnMut(u32, u32) -> bool,
    ) -> bool {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return false;
        }
        let inside = |b: &Aabb| within.is_none_or(|w| w.overlaps(b));
        let mut stack = vec![(0u32, 0u32)];
        while let Some((i, j)) = stack.pop() {
            let (na, nb) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if !na.bbox.overlaps(&nb.bbox) || !inside(&na.bbox) || !inside(&nb.bbox) {
                continue;
            }
            match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    let ta = self.leaf(na);
                    let tb = other.leaf(nb);
                    for &x in ta {
                        let bx = &self.boxes[x as usize];
                        if !inside(bx) {
                            continue;
                        }
                        for &y in tb {
                            let by = &other.boxes[y as usize];
                            if bx.overlaps(by) && inside(by) && visit(x, y) {
                                return true;
                            }
                        }
                    }
                }
                (false, true) => {
                    stack.push((na.first + 1, j));
                    stack.push((na.first, j));
                }
                (true, false) => {
                    stack.push((i, nb.first + 1));
                    stack.push((i, nb.first));
                }
                (false, false) => {
                    if na.bbox.half_area() >= nb.bbox.half_area() {
                        stack.push((na.first + 1, j));
                        stack.push((na.first, j));
                    } else {
                        stack.push((i, nb.first + 1));
                        stack.push((i, nb.first));
                    }
                }
            }
        }
        false
    }

    /// The closest pair of points between `mesh` (which `self` was built
    /// from) and `other_mesh` (`other`'s), by branch and bound: box-box
    /// distances bound subtrees from below, leaves compare triangles exactly
    /// with [`triangle_distance`]. With `within`, the meshes' parts inside
    /// that closed box ([`clip_to_box`]). `None` if either side has nothing
    /// there. Ties
    /// go to the first pair found in a fixed traversal order.
    pub fn closest_pair(
        &self,
        mesh: &TriMesh,
        other: &Bvh,
        other_mesh: &TriMesh,
        within: Option<Aabb>,
    ) -> Option<Closest> {
        self.closest_pair_within(mesh, other, other_mesh, within, 0.0, 0.0)
    }

    /// [`closest_pair`](Self::closest_pair) to within a slack: a pair of
    /// subtrees is dropped unless it could beat the best distance `d` so far
    /// by more than `max(slack, relative * d)`, so the distance found exceeds
    /// the smallest by at most that (exactly the smallest for both 0). Where
    /// many pairs are nearly equidistant (parallel bodies), a slack saves
    /// visiting all of them.
    pub fn closest_pair_within(
        &self,
        mesh: &TriMesh,
        other: &Bvh,
        other_mesh: &TriMesh,
        within: Option<Aabb>,
        slack: f64,
        relative: f64,
    ) -> Option<Closest> {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return None;
        }
        let inside = |b: &Aabb| within.is_none_or(|w| w.overlaps(b));
        let corners =
            |m: &TriMesh, t: u32| m.triangles[t as usize].map(|v| m.positions[v as usize]);
        let mut best: Option<Closest> = None;
        // The squared distance a pair must get below to be worth visiting.
        let mut best2 = f64::INFINITY;
        let mut stack = vec![(
            0u32,
            0u32,
            self.nodes[0].bbox.distance2(&other.nodes[0].bbox),
        )];
        while let Some((i, j, lb)) = stack.pop() {
            if lb > best2 {
                continue;
            }
            let (na, nb) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if !inside(&na.bbox) || !inside(&nb.bbox) {
                continue;
            }
            let split_a = match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    let ta = self.leaf(na);
                    let tb = other.leaf(nb);
                    for &x in ta {
                        let bx = &self.boxes[x as usize];
                        if !inside(bx) {
                            continue;
                        }
                        for &y in tb {
                            let by = &other.boxes[y as usize];
                            if !inside(by) || bx.distance2(by) > best2 {
                                continue;
                            }
                            let d = match &within {
                                None => Some(triangle_distance(
                                    corners(mesh, x),
                                    corners(other_mesh, y),
                                )),
                                Some(w) => pieces_distance(
                                    &clip_to_box(corners(mesh, x), w),
                                    &clip_to_box(corners(other_mesh, y), w),
                                ),
                            };
                            let Some((d, p, q)) = d else { continue };
                            let better = best.is_none_or(|b: Closest| d < b.distance);
                            if better {
                                best2 = (d - slack.max(relative * d)).max(0.0).powi(2);
                                best = Some(Closest {
                                    distance: d,
                                    tri_a: x,
                                    tri_b: y,
                                    on_a: p,
                                    on_b: q,
                                });
                            }
                        }
                    }
                    continue;
                }
                (false, true) => true,
                (true, false) => false,
                (false, false) => na.bbox.half_area() >= nb.bbox.half_area(),
            };
            let kids = if split_a {
                [(na.first, j), (na.first + 1, j)]
            } else {
                [(i, nb.first), (i, nb.first + 1)]
            };
            let bound = |(x, y): (u32, u32)| {
                self.nodes[x as usize]
                    .bbox
                    .distance2(&other.nodes[y as usize].bbox)
            };
            let (l0, l1) = (bound(kids[0]), bound(kids[1]));
            // Nearer child popped first; on a tie, the first child.
            if l1 < l0 {
                stack.push((kids[0].0, kids[0].1, l0));
                stack.push((kids[1].0, kids[1].1, l1));
            } else {
                stack.push((kids[1].0, kids[1].1, l1));
                stack.push((kids[0].0, kids[0].1, l0));
            }
        }
        best
    }
}

/// Closest pair between two sets of triangle pieces; `None` if either is empty.
fn pieces_distance(a: &[[[f64; 3]; 3]], b: &[[[f64; 3]; 3]]) -> Option<(f64, [f64; 3], [f64; 3])> {
    let mut best: Option<(f64, [f64; 3], [f64; 3])> = None;
    for &x in a {
        for &y in b {
            let r = triangle_distance(x, y);
            if best.is_none_or(|b| r.0 < b.0) {
                best = Some(r);
            }
        }
    }
    best
}
