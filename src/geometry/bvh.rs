//! A static bounding-volume hierarchy over a mesh's triangles.
//!
//! An axis-aligned box tree in one flat `Vec`: the root is node 0, an inner
//! node's two children are adjacent, and a leaf holds up to [`LEAF_SIZE`]
//! triangles (a range of [`Bvh::order`]). Built top-down by a median split on
//! the longest axis of the triangles' centroids, ties broken by triangle
//! index, so the same mesh always gives the same tree (the traversal orders,
//! and so which contact or closest pair a query reports, follow from it); the
//! centroids are ranked along each axis once (a radix sort) and the splits
//! compare ranks. The node boxes are then fitted bottom-up in one pass (each
//! triangle box read once). Triangles with an out-of-range index or a
//! non-finite corner are left out.
//!
//! Box tests are closed: boxes that only touch overlap.
//!
//! Distance queries also bound pairs from below by each node's slab (its
//! vertices between two planes along its mean normal) and each triangle's
//! own frame, much tighter than boxes for tilted sheets; they only skip pairs
//! that provably cannot replace the best so far, so the answer is the one the
//! boxes alone would give.

use std::sync::OnceLock;

use super::aabb::Aabb;
use super::mesh::TriMesh;
use super::triangle::{closest_on_triangle, part_in_box, triangle_distance};
use super::vec3::{cross, dot, sub};

/// Most triangles in one leaf.
pub const LEAF_SIZE: usize = 4;

/// The box of triangle `t` of `mesh`.
pub fn triangle_box(mesh: &TriMesh, t: u32) -> Aabb {
    Aabb::of_points(&mesh.corners(t))
}

/// A triangle while the tree is built: its rank along each axis (by its box
/// centre's coordinate, ties by triangle index) stands in for the coordinate.
/// Ranks order the triangles exactly as the coordinates do, so the splits are
/// the same, but a comparison is one integer compare and an item half the size.
/// `r[3]` is the triangle: four lanes, so that a node's extent is one
/// vector minimum and maximum per item.
#[derive(Clone, Copy)]
struct Item {
    r: [u32; 4],
}

/// The keys with their positions, sorted by key, ties in position order.
/// A least-significant-digit-first radix sort (stable) of the (key,
/// position) pairs on 11-bit digits of the keys' high bits only, skipping
/// the digits all keys share, then each run of keys that share those bits
/// sorted by the whole key (stably). The keys are centroid coordinates, and
/// those that agree in sign, exponent and 19 bits of mantissa (2e-6 apart,
/// relatively: a millimetre in a kilometre) are few, so the runs are short:
/// three passes fewer than a sort on every digit, for the same order, and
/// each pass reads its pairs in sequence. Several times cheaper than
/// comparison sorting the pairs.
fn radix_sort(keys: &[u64]) -> Vec<(u64, u32)> {
    const BITS: usize = 11;
    /// The low digits left to the runs' sort.
    const LOW: usize = 3;
    const PASSES: usize = 64_usize.div_ceil(BITS);
    let digit = |key: u64, p: usize| ((key >> (BITS * p)) & ((1 << BITS) - 1)) as usize;
    let n = keys.len();
    let mut counts = vec![[0usize; 1 << BITS]; PASSES];
    for &key in keys {
        for (p, c) in counts.iter_mut().enumerate().skip(LOW) {
            c[digit(key, p)] += 1;
        }
    }
    let mut cur: Vec<(u64, u32)> = keys
        .iter()
        .enumerate()
        .map(|(i, &k)| (k, i as u32))
        .collect();
    let mut next = vec![(0u64, 0u32); n];
    for (p, count) in counts.iter_mut().enumerate().skip(LOW) {
        if count.contains(&n) {
            continue;
        }
        let mut sum = 0;
        for c in count.iter_mut() {
            (*c, sum) = (sum, sum + *c);
        }
        for &(k, i) in &cur {
            let d = digit(k, p);
            next[count[d]] = (k, i);
            count[d] += 1;
        }
        std::mem::swap(&mut cur, &mut next);
    }
    for run in cur.chunk_by_mut(|a, b| a.0 >> (BITS * LOW) == b.0 >> (BITS * LOW)) {
        if run.len() > 1 {
            run.sort_by_key(|x| x.0);
        }
    }
    cur
}

/// The least and greatest rank along each axis among `items`: two
/// independent running extents over all four lanes (as i32: ranks and
/// triangle indices of a tree stay below 2^31), which the compiler turns
/// into vector minima and maxima. A node's extent is read at every level of
/// the build, so this loop was half of it.
fn rank_extent(items: &[Item]) -> ([u32; 3], [u32; 3]) {
    let (mut lo, mut hi) = ([[i32::MAX; 4]; 2], [[i32::MIN; 4]; 2]);
    let mut two = items.chunks_exact(2);
    for pair in &mut two {
        let (a, b) = (pair[0].r, pair[1].r);
        for k in 0..4 {
            lo[0][k] = lo[0][k].min(a[k] as i32);
            hi[0][k] = hi[0][k].max(a[k] as i32);
            lo[1][k] = lo[1][k].min(b[k] as i32);
            hi[1][k] = hi[1][k].max(b[k] as i32);
        }
    }
    for it in two.remainder() {
        for k in 0..4 {
            lo[0][k] = lo[0][k].min(it.r[k] as i32);
            hi[0][k] = hi[0][k].max(it.r[k] as i32);
        }
    }
    (
        [0, 1, 2].map(|k| lo[0][k].min(lo[1][k]) as u32),
        [0, 1, 2].map(|k| hi[0][k].max(hi[1][k]) as u32),
    )
}

/// A key whose integer order is [`f64::total_cmp`]'s.
fn total_key(x: f64) -> u64 {
    let b = x.to_bits() as i64;
    ((b ^ (((b >> 63) as u64) >> 1) as i64) as u64) ^ (1 << 63)
}

/// The number whose [`total_key`] is `k` (the same bits).
fn from_total_key(k: u64) -> f64 {
    let t = k ^ (1 << 63);
    f64::from_bits(if (t as i64) < 0 {
        t ^ (u64::MAX >> 1)
    } else {
        t
    })
}

/// A single-tree walk's pending nodes, held in the call's own frame rather
/// than a heap vector (point queries run by the hundred thousand). A median
/// split halves every node, so a tree of u32 triangle indices is at most 32
/// levels deep, and a depth-first walk holds at most one pending sibling per
/// level and the two children it pushes.
pub(crate) struct NodeStack {
    items: [u32; 66],
    len: usize,
}

impl NodeStack {
    /// The stack holding the root, or nothing for an empty tree.
    #[inline]
    pub(crate) fn of(tree: &Bvh) -> NodeStack {
        let mut s = NodeStack {
            items: [0; 66],
            len: 0,
        };
        if !tree.nodes.is_empty() {
            s.push(0);
        }
        s
    }

    #[inline]
    pub(crate) fn push(&mut self, node: u32) {
        self.items[self.len] = node;
        self.len += 1;
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<u32> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
    }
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

/// The hierarchy of one mesh. It refers to the mesh's triangles by index;
/// queries take the mesh it was built from, for the triangles' own boxes
/// ([`triangle_box`], recomputed where a leaf is reached: storing them would
/// double the tree's memory, the largest share of a network's checks).
#[derive(Clone, Debug)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// Triangle indices, leaf by leaf.
    pub order: Vec<u32>,
    /// Every node's [`Slab`], made by the first distance query (only those
    /// need them) and kept for the next.
    slabs: OnceLock<Vec<Slab>>,
}

/// Trees are equal if their structure is: the slabs follow from it.
impl PartialEq for Bvh {
    fn eq(&self, o: &Bvh) -> bool {
        self.nodes == o.nodes && self.order == o.order
    }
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
            let b = triangle_box(mesh, i as u32);
            centroids.push([0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k])));
            boxes.push(b);
            order.push(i as u32);
        }
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * order.len() / LEAF_SIZE + 1),
            order,
            slabs: OnceLock::new(),
        };
        if !bvh.order.is_empty() {
            bvh.nodes.push(Node {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            let m = bvh.order.len();
            let mut items: Vec<Item> = bvh
                .order
                .iter()
                .map(|&t| Item { r: [0, 0, 0, t] })
                .collect();
            // By rank along each axis, the centre coordinate.
            let mut at: [Vec<f64>; 3] = Default::default();
            let mut keys: Vec<u64> = Vec::with_capacity(m);
            for k in 0..3 {
                keys.clear();
                keys.extend((0..m).map(|i| total_key(centroids[bvh.order[i] as usize][k])));
                // `order` is by triangle index, so ties by position are ties by index.
                let sorted = radix_sort(&keys);
                at[k] = sorted.iter().map(|&(key, _)| from_total_key(key)).collect();
                for (rank, &(_, i)) in sorted.iter().enumerate() {
                    items[i as usize].r[k] = rank as u32;
                }
            }
            bvh.build(0, 0, &mut items, &at);
            for (o, it) in bvh.order.iter_mut().zip(&items) {
                *o = it.r[3];
            }
            bvh.fit_boxes(&boxes);
            // Median splits leave some leaves short, so the node count can
            // pass the estimate and the vector double.
            bvh.nodes.shrink_to_fit();
        }
        bvh
    }

    /// Splits `items` (those of `order[lo..lo + items.len()]`) under `node`:
    /// topology only, the boxes are filled in bottom-up by
    /// [`fit_boxes`](Self::fit_boxes), so each triangle box is read once
    /// rather than once per level. The ranks travel with their triangles, so
    /// each level reads contiguous memory; `at[k][r]` is the centre coordinate
    /// of rank `r` along axis `k`.
    fn build(&mut self, node: usize, lo: usize, items: &mut [Item], at: &[Vec<f64>; 3]) {
        if items.len() <= LEAF_SIZE {
            self.nodes[node] = Node {
                bbox: Aabb::EMPTY,
                first: lo as u32,
                count: items.len() as u32,
            };
            return;
        }
        let (rlo, rhi) = rank_extent(items);
        // The extent of the centres: the extreme ranks hold the extreme coordinates.
        let e = [0, 1, 2].map(|k| at[k][rhi[k] as usize] - at[k][rlo[k] as usize]);
        let axis = if e[0] >= e[1] && e[0] >= e[2] {
            0
        } else if e[1] >= e[2] {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by_key(mid, |x| x.r[axis]);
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
        self.build(first, lo, left, at);
        self.build(first + 1, lo + mid, right, at);
    }

    /// Every node's box, bottom-up: children are always stored after their
    /// parent, so one reverse pass sees both children before the parent.
    fn fit_boxes(&mut self, boxes: &[Aabb]) {
        for i in (0..self.nodes.len()).rev() {
            let n = self.nodes[i];
            let bbox = if n.is_leaf() {
                self.leaf(&n)
                    .iter()
                    .fold(Aabb::EMPTY, |b, &t| b.union(&boxes[t as usize]))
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

    /// The distance from `p` to the nearest point of `mesh` (which `self`
    /// was built from): branch and bound, nearer child first, a subtree
    /// dropped when its box is no nearer than the best so far. Infinite for
    /// a tree without triangles.
    pub fn nearest_distance(&self, mesh: &TriMesh, p: [f64; 3]) -> f64 {
        let at = Aabb { min: p, max: p };
        let mut best2 = f64::INFINITY;
        let mut stack = NodeStack::of(self);
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if n.bbox.distance2(&at) >= best2 {
                continue;
            }
            if n.is_leaf() {
                for &t in self.leaf(n) {
                    let c = mesh.corners(t);
                    best2 = best2.min(super::vec3::dist2(p, closest_on_triangle(p, c)));
                }
                continue;
            }
            let (a, b) = (n.first, n.first + 1);
            let (da, db) = (
                self.nodes[a as usize].bbox.distance2(&at),
                self.nodes[b as usize].bbox.distance2(&at),
            );
            // The nearer child is popped first.
            if da <= db {
                stack.push(b);
                stack.push(a);
            } else {
                stack.push(a);
                stack.push(b);
            }
        }
        best2.sqrt()
    }

    /// Every pair (triangle of `mesh`, which `self` was built from, triangle
    /// of `other_mesh`, `other`'s) whose bounding boxes overlap, each once,
    /// in a fixed order.
    pub fn overlapping_pairs(
        &self,
        mesh: &TriMesh,
        other: &Bvh,
        other_mesh: &TriMesh,
        visit: impl FnMut(u32, u32),
    ) {
        self.overlapping_pairs_within(mesh, other, other_mesh, None, visit)
    }

    /// [`overlapping_pairs`](Self::overlapping_pairs) restricted to triangles
    /// whose boxes also overlap `within`.
    pub fn overlapping_pairs_within(
        &self,
        mesh: &TriMesh,
        other: &Bvh,
        other_mesh: &TriMesh,
        within: Option<Aabb>,
        mut visit: impl FnMut(u32, u32),
    ) {
        self.overlapping_pairs_until(mesh, other, other_mesh, within, |i, j| {
            visit(i, j);
            false
        });
    }

    /// The triangles of `mesh` (which `self` was built from) whose boxes lie
    /// wholly in `region`, in increasing order: what of a part can lie
    /// inside another part whose box is `region`.
    pub fn triangles_within(&self, mesh: &TriMesh, region: &Aabb) -> Vec<u32> {
        let mut out = Vec::new();
        self.for_each_within(mesh, region, |t| out.push(t));
        out.sort_unstable();
        out
    }

    /// Calls `visit` on each triangle of
    /// [`triangles_within`](Self::triangles_within), in the tree's order (a
    /// caller that marks them needs no sorted list).
    pub fn for_each_within(&self, mesh: &TriMesh, region: &Aabb, mut visit: impl FnMut(u32)) {
        let mut stack = NodeStack::of(self);
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if !region.overlaps(&n.bbox) {
                continue;
            }
            if n.is_leaf() {
                let leaf = self.leaf(n);
                if region.contains(&n.bbox) {
                    leaf.iter().for_each(|&t| visit(t));
                } else {
                    leaf.iter()
                        .copied()
                        .filter(|&t| region.contains(&triangle_box(mesh, t)))
                        .for_each(&mut visit);
                }
            } else {
                stack.push(n.first + 1);
                stack.push(n.first);
            }
        }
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
        mesh: &TriMesh,
        other: &Bvh,
        other_mesh: &TriMesh,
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
                    let mut boxes_b = [Aabb::EMPTY; LEAF_SIZE];
                    for (b, &y) in boxes_b.iter_mut().zip(tb) {
                        *b = triangle_box(other_mesh, y);
                    }
                    for &x in ta {
                        let bx = triangle_box(mesh, x);
                        if !inside(&bx) {
                            continue;
                        }
                        for (by, &y) in boxes_b.iter().zip(tb) {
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
    /// visiting all of them. Pairs whose slabs or triangle frames prove them
    /// farther than the best so far are skipped too; that changes nothing
    /// but the cost (see the module docs).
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
        let mut best = Best {
            found: None,
            bound2: f64::INFINITY,
            slack,
            relative,
        };
        let sa = self.slabs.get_or_init(|| self.make_slabs(mesh));
        let sb = other.slabs.get_or_init(|| other.make_slabs(other_mesh));
        let (mut fa, mut fb) = (Frames::new(mesh), Frames::new(other_mesh));
        // Rounding of the slabs' and frames' projections, which are in
        // world coordinates.
        let reach = [self.nodes[0].bbox, other.nodes[0].bbox]
            .iter()
            .flat_map(|b| b.min.iter().chain(&b.max))
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let mut stack = vec![(
            0u32,
            0u32,
            self.nodes[0].bbox.distance2(&other.nodes[0].bbox),
        )];
        while let Some((i, j, lb)) = stack.pop() {
            if lb > best.bound2 {
                continue;
            }
            let (na, nb) = (&self.nodes[i as usize], &other.nodes[j as usize]);
            if !inside(&na.bbox) || !inside(&nb.bbox) {
                continue;
            }
            // Nothing in a pair provably farther than the best so far can
            // replace it: skipping the pair changes nothing.
            if let Some(limit) = best.limit(reach) {
                let (a, c) = (&sa[i as usize], &sb[j as usize]);
                let sep = a.separation(c, &nb.bbox).max(c.separation(a, &na.bbox));
                if sep > limit {
                    continue;
                }
            }
            let split_a = match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    let ta = self.leaf(na);
                    let tb = other.leaf(nb);
                    let mut boxes_b = [Aabb::EMPTY; LEAF_SIZE];
                    for (b, &y) in boxes_b.iter_mut().zip(tb) {
                        *b = triangle_box(other_mesh, y);
                    }
                    for &x in ta {
                        let bx = triangle_box(mesh, x);
                        if !inside(&bx) {
                            continue;
                        }
                        let cx = mesh.corners(x);
                        for (by, &y) in boxes_b.iter().zip(tb) {
                            if !inside(by) || bx.distance2(by) > best.bound2 {
                                continue;
                            }
                            let cy = other_mesh.corners(y);
                            // A pair provably farther than the best cannot
                            // replace it: skipping it changes nothing.
                            if let Some(limit) = best.limit(reach) {
                                if fa.get(x).separation(&cy) > limit
                                    || fb.get(y).separation(&cx) > limit
                                {
                                    continue;
                                }
                            }
                            let d = match &within {
                                None => Some(triangle_distance(cx, cy)),
                                Some(w) => {
                                    pieces_distance(&part_in_box(cx, w), &part_in_box(cy, w))
                                }
                            };
                            let Some((d, p, q)) = d else { continue };
                            best.offer(Closest {
                                distance: d,
                                tri_a: x,
                                tri_b: y,
                                on_a: p,
                                on_b: q,
                            });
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
            self.push_nearer_last(other, kids, &mut stack);
        }
        best.found
    }

    /// Pushes the two child pairs `kids` with their box distances, the nearer
    /// last so that it is popped first (on a tie, the first child).
    fn push_nearer_last(
        &self,
        other: &Bvh,
        kids: [(u32, u32); 2],
        stack: &mut Vec<(u32, u32, f64)>,
    ) {
        let bound = |(x, y): (u32, u32)| {
            self.nodes[x as usize]
                .bbox
                .distance2(&other.nodes[y as usize].bbox)
        };
        let (l0, l1) = (bound(kids[0]), bound(kids[1]));
        if l1 < l0 {
            stack.push((kids[0].0, kids[0].1, l0));
            stack.push((kids[1].0, kids[1].1, l1));
        } else {
            stack.push((kids[1].0, kids[1].1, l1));
            stack.push((kids[0].0, kids[0].1, l0));
        }
    }
}

/// The best pair so far of [`Bvh::closest_pair_within`], and the squared
/// distance a pair must get below to be worth visiting (the best's, less the
/// slack the caller allows).
struct Best {
    found: Option<Closest>,
    bound2: f64,
    slack: f64,
    relative: f64,
}

impl Best {
    /// The distance beyond which a pair provably cannot replace the best,
    /// with room for the rounding of projections in world coordinates
    /// (`reach`, the largest coordinate magnitude); `None` before a first pair.
    #[inline]
    fn limit(&self, reach: f64) -> Option<f64> {
        self.found
            .as_ref()
            .map(|b| b.distance + 1e-9 * (b.distance + reach))
    }

    /// Keeps `c` if it is strictly nearer than the best so far.
    #[inline]
    fn offer(&mut self, c: Closest) {
        if self.found.is_none_or(|b| c.distance < b.distance) {
            let d = c.distance;
            self.bound2 = (d - self.slack.max(self.relative * d)).max(0.0).powi(2);
            self.found = Some(c);
        }
    }
}

/// A node's geometry between two parallel planes: every vertex `x` below it
/// has `lo <= n . x <= hi` (`n` unit, or zero when it has no normal). For a
/// sheet, much tighter than its box where the sheet is tilted.
#[derive(Clone, Copy, Debug)]
struct Slab {
    n: [f64; 3],
    lo: f64,
    hi: f64,
}

impl Slab {
    /// Along `m` (an area-weighted normal, unnormalised), empty.
    fn with_normal(m: [f64; 3]) -> Slab {
        let len = dot(m, m).sqrt();
        let n = if len > 0.0 && len.is_finite() {
            m.map(|c| c / len)
        } else {
            [0.0; 3]
        };
        Slab {
            n,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }

    /// Bounds of `n . x` over `x` below `other` (in `bbox`, its box): the
    /// part along `other.n` from its slab, the rest from the box.
    fn range_of(&self, other: &Slab, bbox: &Aabb) -> (f64, f64) {
        let a = dot(self.n, other.n);
        let r = [0, 1, 2].map(|k| self.n[k] - a * other.n[k]);
        let (mut lo, mut hi) = if a >= 0.0 {
            (a * other.lo, a * other.hi)
        } else {
            (a * other.hi, a * other.lo)
        };
        for ((&rk, &l), &h) in r.iter().zip(&bbox.min).zip(&bbox.max) {
            let (p, q) = (rk * l, rk * h);
            lo += p.min(q);
            hi += p.max(q);
        }
        (lo, hi)
    }

    /// A lower bound of the distance between this node and `other` (in
    /// `bbox`): their gap along `n`.
    fn separation(&self, other: &Slab, bbox: &Aabb) -> f64 {
        // A zero normal makes this 0, or bounds `other` by its box alone.
        let (lo, hi) = self.range_of(other, bbox);
        (lo - self.hi).max(self.lo - hi).max(0.0)
    }
}

impl Bvh {
    /// Every node's [`Slab`], bottom-up: a leaf's from its vertices, an inner
    /// node's normal from its children's and its interval from their slabs
    /// and boxes.
    fn make_slabs(&self, mesh: &TriMesh) -> Vec<Slab> {
        let aligned = |m: [f64; 3], n: [f64; 3]| {
            let s = if dot(m, n) < 0.0 { -1.0 } else { 1.0 };
            [0, 1, 2].map(|k| m[k] + s * n[k])
        };
        let mut out = vec![Slab::with_normal([0.0; 3]); self.nodes.len()];
        // Each node's area-weighted normal, signs aligned (unnormalised):
        // only the build needs them, so they are not kept in the slabs.
        let mut normals = vec![[0.0; 3]; self.nodes.len()];
        for i in (0..self.nodes.len()).rev() {
            let node = &self.nodes[i];
            out[i] = if node.is_leaf() {
                let tris = self.leaf(node);
                let m = tris.iter().fold([0.0; 3], |m, &t| {
                    let c = mesh.corners(t);
                    aligned(m, cross(sub(c[1], c[0]), sub(c[2], c[0])))
                });
                normals[i] = m;
                let mut s = Slab::with_normal(m);
                for &t in tris {
                    for p in mesh.corners(t) {
                        let d = dot(s.n, p);
                        s.lo = s.lo.min(d);
                        s.hi = s.hi.max(d);
                    }
                }
                s
            } else {
                let (a, b) = (node.first as usize, node.first as usize + 1);
                normals[i] = aligned(normals[a], normals[b]);
                let mut s = Slab::with_normal(normals[i]);
                for c in [a, b] {
                    let (lo, hi) = s.range_of(&out[c], &self.nodes[c].bbox);
                    s.lo = s.lo.min(lo);
                    s.hi = s.hi.max(hi);
                }
                s
            };
        }
        out
    }
}

/// A triangle's orthonormal frame (its unit normal, its first edge, their
/// cross product; all zero if it has no normal) and the extent of its
/// corners along each axis: in that frame, the distance to another triangle
/// is at least the root of the summed squared gaps between the projections
/// ([`Frame::separation`]). Rounding of the frame only weakens the bound.
#[derive(Clone, Copy)]
struct Frame {
    axes: [[f64; 3]; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Frame {
    fn new(t: &[[f64; 3]; 3]) -> Frame {
        let unit = |v: [f64; 3]| {
            let len = dot(v, v).sqrt();
            (len > 0.0 && len.is_finite()).then(|| v.map(|c| c / len))
        };
        let e = sub(t[1], t[0]);
        let axes = unit(cross(e, sub(t[2], t[0])))
            .and_then(|n| {
                let u = unit(sub(e, n.map(|c| c * dot(e, n))))?;
                Some([n, u, cross(n, u)])
            })
            .unwrap_or([[0.0; 3]; 3]);
        let (lo, hi) = extent(&axes, t);
        Frame { axes, lo, hi }
    }

    /// A lower bound of the distance from this frame's triangle to `t`.
    fn separation(&self, t: &[[f64; 3]; 3]) -> f64 {
        let (lo, hi) = extent(&self.axes, t);
        (0..3)
            .map(|k| {
                let g = (lo[k] - self.hi[k]).max(self.lo[k] - hi[k]).max(0.0);
                g * g
            })
            .sum::<f64>()
            .sqrt()
    }
}

/// The range of `t`'s corners along each of `axes`.
fn extent(axes: &[[f64; 3]; 3], t: &[[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for k in 0..3 {
        let p = t.map(|c| dot(axes[k], c));
        lo[k] = p[0].min(p[1]).min(p[2]);
        hi[k] = p[0].max(p[1]).max(p[2]);
    }
    (lo, hi)
}

/// Triangle frames of one mesh, made when first asked for. A search asks
/// for few of a mesh's triangles: the index is zeroed memory (pages never
/// touched cost nothing), the frames are kept densely in the order made.
struct Frames<'a> {
    mesh: &'a TriMesh,
    /// Per triangle: 0, or 1 + its frame's index in `made`.
    index: Vec<u32>,
    made: Vec<Frame>,
}

impl<'a> Frames<'a> {
    fn new(mesh: &'a TriMesh) -> Self {
        Frames {
            mesh,
            index: vec![0; mesh.triangles.len()],
            made: Vec::new(),
        }
    }

    fn get(&mut self, t: u32) -> &Frame {
        let k = self.index[t as usize];
        if k == 0 {
            let m = self.mesh;
            self.made.push(Frame::new(
                &m.triangles[t as usize].map(|v| m.positions[v as usize]),
            ));
            self.index[t as usize] = self.made.len() as u32;
            return &self.made[self.made.len() - 1];
        }
        &self.made[k as usize - 1]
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The order of a plain comparison sort by (key, position).
    fn by_comparison(keys: &[u64]) -> Vec<(u64, u32)> {
        let mut idx: Vec<u32> = (0..keys.len() as u32).collect();
        idx.sort_by_key(|&i| (keys[i as usize], i));
        idx.into_iter().map(|i| (keys[i as usize], i)).collect()
    }

    #[test]
    fn the_radix_order_is_the_comparison_order_with_near_and_equal_keys() {
        // Coordinates around 1e3 with exact repeats (caps on a face of the
        // bounds), neighbours 1e-12 apart (sharing the high bits the radix
        // passes look at), negatives and zeros of both signs.
        let mut xs = Vec::new();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for i in 0..5000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = (state % 1_000_000) as f64 / 1000.0 - 300.0;
            xs.push(match i % 7 {
                0 => 1000.0,
                1 => x + 1e-12,
                2 => -0.0,
                3 => 0.0,
                _ => x,
            });
        }
        xs.extend(xs.clone().iter().map(|x| x * (1.0 + f64::EPSILON)));
        // A centimetre's worth of coordinates near 500: long runs that share
        // every digit the radix passes look at, in no order.
        for _ in 0..2000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            xs.push(500.0 + (state % 10_000) as f64 * 1e-6);
        }
        let keys: Vec<u64> = xs.iter().map(|&x| total_key(x)).collect();
        assert_eq!(radix_sort(&keys), by_comparison(&keys));
        // The keys order as the coordinates do.
        let order = radix_sort(&keys);
        for w in order.windows(2) {
            let (a, b) = (xs[w[0].1 as usize], xs[w[1].1 as usize]);
            assert!(a.total_cmp(&b).is_le());
        }
        // And give back the very numbers.
        for &x in &xs {
            assert_eq!(from_total_key(total_key(x)).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn all_equal_keys_keep_their_positions() {
        let keys = vec![total_key(42.5); 300];
        let positions: Vec<u32> = radix_sort(&keys).iter().map(|x| x.1).collect();
        assert_eq!(positions, (0..300).collect::<Vec<u32>>());
    }
}
