//! The fault-blocks stage: the region tree of the sketch-based paper built
//! from the construction order, once the parts are final (it reads the
//! faults' mid-surfaces and the bounds, and changes no part).
//!
//! The root is the model's bounds. Each fault, in turn (the construction
//! order, but for the steps below), divides every block it reaches from side to side into its hanging-wall
//! and footwall sides ([`region::divide`]). A fault that ends inside a block
//! does not divide it: it is listed as lying inside the block, and each time
//! a later fault divides that block the earlier fault is tried again on the
//! two pieces, where it may now reach from side to side. A block is named by
//! its sides in construction order, like a part: `B[f1:hw,f2:fw]` (`B` for
//! a model no fault divides).
//!
//! Blocks are bounded by the faults as finally placed: each fault's
//! mid-surface moved by the displacement fields of the younger faults, in
//! construction order, as its parts are (`kinematics`). A younger V whose
//! field is a step (a large cut) leaves X in two pieces, X moved on V's
//! hanging wall and X where it was on its footwall, so V divides first and
//! X then divides the blocks on each side of V with its own surface there:
//! X moved as V's block on V's hanging wall, not moved on its footwall (a
//! block V does not divide is on one side of it, or V ends inside it and X
//! is dragged there, as a part V ends in is). A field that drags X moves
//! it as one smooth surface wherever it is. So the division order is the
//! construction order except that a fault comes after every younger fault
//! whose step moves it ([`division_order`]). A block is the rock on one
//! side of each fault, so half of a fault zone lies in the block on either
//! side of it.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, PoisonError};

use rayon::prelude::*;

use super::kinematics::{self, Kinematics};
use super::network::Network;
use crate::check::Checked;
use crate::diag::{codes, Diagnostic};
use crate::geometry::aabb::Aabb;
use crate::geometry::cut::Zone;
use crate::geometry::field::{Field, Motion};
use crate::geometry::foot::Projector;
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::region::{self, box_mesh, Division, Node, RegionTree};
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::vec3::norm;
use crate::model::{FaultId, Side};

/// Most blocks a network is divided into; beyond it the division stops
/// (W0631), so a dense network cannot take unbounded time and memory.
pub const MAX_BLOCKS: usize = 4096;

/// Squares per side of each face of the bounds box: the border of a cut by
/// a curved fault follows it at this spacing.
const BOX_DIVISIONS: usize = 12;

/// The fault blocks of a network.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Blocks {
    /// In name order.
    pub blocks: Vec<Block>,
    /// Leaves index [`Blocks::blocks`], inner nodes [`Blocks::splitters`].
    pub tree: RegionTree,
    /// The surfaces that divide some block, by fault in construction order
    /// (a fault a step moves has one for each side of it that it divides),
    /// the surface a point's side is asked of.
    pub splitters: Vec<Splitter>,
    /// False when [`MAX_BLOCKS`] stopped the division.
    pub complete: bool,
}

/// One fault block: a closed solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// `B[f1:hw,f2:fw]`.
    pub name: String,
    /// The side of each fault that divided it, in construction order.
    pub sides: Vec<(FaultId, Side)>,
    /// Faults that enter the block but end inside it, in construction order.
    pub inside: Vec<FaultId>,
    pub mesh: TriMesh,
}

/// A fault's surface as it divides some blocks: its mid-surface moved by
/// the younger faults' fields as it is placed there, and the samples the
/// point queries start from.
#[derive(Clone, Debug, PartialEq)]
pub struct Splitter {
    pub fault: FaultId,
    pub surface: Surface,
    pub grid: SurfaceGrid,
}

/// A block while the tree grows: its node in the tree, its sides, the
/// faults that end inside it (indices into the construction order).
struct Leaf {
    mesh: TriMesh,
    bbox: Aabb,
    sides: Vec<(usize, Side)>,
    inside: Vec<usize>,
    /// Faults whose division of this leaf failed (W0630).
    failed: Vec<usize>,
    /// Faults whose step moves an older fault that pass this block (or the
    /// one it was cut from) by, with the side of each it lies on.
    apart: Vec<(usize, Side)>,
}

/// A leaf's subtree after one fault's turn.
enum Grown {
    Leaf(Leaf),
    Split {
        key: Key,
        hanging: Box<Grown>,
        foot: Box<Grown>,
    },
}

/// How a younger field moves a fault's dividing surface in one block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Applied {
    /// The whole fault as the younger fault's block (the block is on its
    /// hanging wall).
    Block,
    /// The drag, smooth across the younger fault.
    Drag,
}

/// A fault's dividing surface in one block: the fault (construction order)
/// and each of its [`Mover`]s applied (by index; one missing is not).
type Key = (usize, Vec<(usize, Applied)>);

/// A younger fault's field as it moves one older fault.
struct Mover<'a> {
    /// The younger fault (construction order).
    by: usize,
    /// With the slip of the cut, if it cuts the older one.
    field: Field<'a>,
    /// A step across it (a large cut, or a large cutter's field): it moves
    /// the older fault's piece on its hanging wall and leaves the rest.
    step: bool,
}

/// One fault's surface in one setting, ready to divide.
struct Divider<'a> {
    surface: Cow<'a, Surface>,
    grid: Cow<'a, SurfaceGrid>,
    /// The samples' box, grown by the reach and the sample spacing.
    bbox: Aabb,
}

/// What the stage needs besides the network: per fault in construction
/// order, its mid-surface and the samples its body was built from.
pub(super) struct Input<'a> {
    pub surfaces: &'a [Surface],
    pub grids: &'a [SurfaceGrid],
    pub max_blocks: usize,
    pub snap: f64,
}

/// The blocks of `network`, with the warnings of the division.
pub(super) fn blocks(
    checked: &Checked,
    network: &Network,
    input: &Input<'_>,
) -> (Blocks, Vec<Diagnostic>) {
    let (lo, hi) = network.info.bounds;
    let bounds = Aabb { min: lo, max: hi };
    let widest = network
        .faults
        .iter()
        .map(|(_, f)| f.thickness)
        .fold(0.0, f64::max);
    // A fault reaches a block's side if it ends within a zone's width of it
    // (an abutting fault ends on the older one's face, not its mid-surface).
    let reach = network.info.tolerance + widest;
    // The younger fields as the interactions apply them to the parts.
    let n = input.surfaces.len();
    let projectors: Vec<Projector> = (0..n)
        .into_par_iter()
        .map(|k| Projector::new(&input.surfaces[k], &input.grids[k]))
        .collect();
    let zones: Vec<Zone> = (0..n)
        .map(|k| Zone {
            proj: &projectors[k],
            half: network.faults[network.order[k]].thickness / 2.0,
            snap: input.snap,
        })
        .collect();
    let (slips, _) = kinematics::block_slips(checked, &projectors);
    let grid_refs: Vec<&SurfaceGrid> = input.grids.iter().collect();
    let frame = checked.model().frame.bounds.map(|b| (b.min, b.max));
    let kin = kinematics::fields(checked, &zones, &grid_refs, &slips, frame);
    let movers: Vec<Vec<Mover>> = (0..n)
        .into_par_iter()
        .map(|x| movers_of(checked, &kin, &slips, &input.grids[x], x))
        .collect();
    let order = division_order(&movers);
    let mut position = vec![0; n];
    for (i, &k) in order.iter().enumerate() {
        position[k] = i;
    }
    let mut stepping = vec![false; n];
    for m in movers.iter().flatten().filter(|m| m.step) {
        stepping[m.by] = true;
    }
    let mut nodes = vec![Node::Block(0)];
    let mut leaves = vec![(
        0usize,
        Leaf {
            mesh: box_mesh(&bounds, BOX_DIVISIONS),
            bbox: bounds,
            sides: Vec::new(),
            inside: Vec::new(),
            failed: Vec::new(),
            apart: Vec::new(),
        },
    )];
    let mut warnings = Vec::new();
    let mut complete = true;
    let grow = Growth {
        surfaces: input.surfaces,
        grids: input.grids,
        movers: &movers,
        position: &position,
        stepping: &stepping,
        store: Mutex::new(BTreeMap::new()),
        snap: input.snap,
        reach,
    };
    let mut keys = BTreeMap::new();
    for &k in &order {
        if leaves.len() >= input.max_blocks {
            complete = false;
            warnings.push(capped(checked, network, k, input.max_blocks));
            break;
        }
        let grown: Vec<(usize, Grown)> = leaves
            .into_par_iter()
            .map(|(slot, leaf)| (slot, grow.try_faults(leaf, &[k])))
            .collect();
        leaves = Vec::with_capacity(grown.len());
        for (slot, g) in grown {
            place(g, slot, &mut nodes, &mut leaves, &mut keys);
        }
    }
    let mut failures: Vec<usize> = leaves
        .iter()
        .flat_map(|(_, l)| l.failed.iter().copied())
        .collect();
    failures.sort_unstable();
    failures.dedup();
    warnings.extend(failures.into_iter().map(|k| failed(checked, network, k)));
    warnings.sort_by_key(|w| w.primary_span().map(|s| s.start));
    let store = grow
        .store
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner);
    let tree = Tree {
        nodes,
        leaves,
        keys,
        store,
    };
    let blocks = finish(network, tree, complete);
    (blocks, warnings)
}

/// The younger faults whose fields move fault `x` (construction order), in
/// construction order, as the interactions move its parts: each with the
/// slip of its cut of `x` if it cuts it. A field that does not cut `x` and
/// moves none of about 16 x 16 of its samples is left out: a step none of
/// them lies beyond moves only the continuation of `x`, which divides no
/// block the step does not divide itself.
fn movers_of<'a>(
    checked: &Checked,
    kin: &Kinematics<'a>,
    slips: &[Option<[f64; 3]>],
    grid: &SurfaceGrid,
    x: usize,
) -> Vec<Mover<'a>> {
    let Some(b) = Aabb::around(grid.positions.iter().copied()) else {
        return Vec::new();
    };
    // About 16 x 16 of the samples, the edges' included.
    let spread = |n: usize| {
        let step = n.div_ceil(16).max(1);
        (0..n)
            .step_by(step)
            .chain(std::iter::once(n.saturating_sub(1)))
    };
    let probe_at: Vec<[f64; 3]> = spread(grid.nu)
        .flat_map(|i| spread(grid.nv).map(move |j| (i, j)))
        .map(|(i, j)| grid.positions[grid.index(i, j)])
        .collect();
    kin.moves(x)
        .into_iter()
        .filter_map(|(w, cut)| {
            let m = kin.movers[w].as_ref()?;
            let field = match cut {
                Some(k) => m.field.with_slip(slips[k]?),
                None => m.field.clone(),
            };
            let probe = kin.motion(checked, w, cut);
            let step = probe == Motion::Step;
            if norm(field.slip) == 0.0 || !field.reaches((b.min, b.max), probe) {
                return None;
            }
            if cut.is_none() && field.displace_points(&probe_at, probe) == probe_at {
                return None;
            }
            Some(Mover { by: w, field, step })
        })
        .collect()
}

/// The order the faults divide in (construction order indices): the
/// construction order, except that a fault comes after every younger fault
/// whose step moves it, so that it divides each side of that fault with its
/// surface there.
fn division_order(movers: &[Vec<Mover<'_>>]) -> Vec<usize> {
    let n = movers.len();
    // The latest turn a fault can take: after its steps' turns.
    let mut turn = vec![0; n];
    for x in (0..n).rev() {
        turn[x] = movers[x]
            .iter()
            .filter(|m| m.step)
            .map(|m| turn[m.by])
            .fold(x, usize::max);
    }
    let mut order: Vec<usize> = (0..n).collect();
    // Within one turn, the younger first: a step before what it moves.
    order.sort_by_key(|&x| (turn[x], std::cmp::Reverse(x)));
    order
}

/// The faults, tolerances and dividing surfaces the division uses.
struct Growth<'a> {
    surfaces: &'a [Surface],
    grids: &'a [SurfaceGrid],
    movers: &'a [Vec<Mover<'a>>],
    /// Construction order index -> turn in [`division_order`].
    position: &'a [usize],
    /// Faults whose step moves an older fault: a block one passes by
    /// records its side.
    stepping: &'a [bool],
    /// Every dividing surface made so far.
    store: Mutex<BTreeMap<Key, Arc<Divider<'a>>>>,
    snap: f64,
    reach: f64,
}

impl<'a> Growth<'a> {
    /// `faults` (in division order) tried on one leaf: a fault that
    /// divides it is followed, on both sides, by the faults that ended
    /// inside the leaf and the rest. A division that fails leaves the leaf
    /// as it is (and is remembered for W0630).
    fn try_faults(&self, mut leaf: Leaf, faults: &[usize]) -> Grown {
        for (i, &f) in faults.iter().enumerate() {
            let key = self.key(f, &leaf);
            let d = self.divider(&key);
            if !d.bbox.overlaps(&leaf.bbox) {
                // The surface proper is far from the block (its tangent
                // continuation may cross it, but that divides nothing).
                self.pass_by(&mut leaf, f, &d);
                continue;
            }
            let proj = Projector::new(&d.surface, &d.grid);
            let division = region::divide(&leaf.mesh, &proj, &d.grid, self.snap, self.reach);
            match division {
                Err(_) => leaf.failed.push(f),
                Ok(Division::Apart) => self.pass_by(&mut leaf, f, &d),
                Ok(Division::Inside) => leaf.inside.push(f),
                Ok(Division::Divided { hanging, foot }) => {
                    // The earlier faults inside the leaf, then the rest.
                    let mut again = std::mem::take(&mut leaf.inside);
                    again.extend_from_slice(&faults[i + 1..]);
                    again.sort_by_key(|&g| self.position[g]);
                    again.dedup();
                    let side = |mesh: TriMesh, s: Side| {
                        let mut sides = leaf.sides.clone();
                        sides.push((f, s));
                        let bbox =
                            Aabb::around(mesh.positions.iter().copied()).unwrap_or(Aabb::EMPTY);
                        Leaf {
                            mesh,
                            bbox,
                            sides,
                            inside: Vec::new(),
                            failed: leaf.failed.clone(),
                            apart: leaf.apart.clone(),
                        }
                    };
                    let (h, w) = (side(hanging, Side::Hanging), side(foot, Side::Foot));
                    let (h, w) =
                        rayon::join(|| self.try_faults(h, &again), || self.try_faults(w, &again));
                    return Grown::Split {
                        key,
                        hanging: Box::new(h),
                        foot: Box::new(w),
                    };
                }
            }
        }
        leaf.inside.sort_by_key(|&g| self.position[g]);
        leaf.inside.dedup();
        Grown::Leaf(leaf)
    }

    /// Fault `f` passes the leaf by: where its step moves an older fault,
    /// the side of it the leaf lies on (of its vertex farthest from `f`).
    fn pass_by(&self, leaf: &mut Leaf, f: usize, d: &Divider<'_>) {
        if !self.stepping[f] {
            return;
        }
        let proj = Projector::new(&d.surface, &d.grid);
        let mut hint = (0, 0);
        let far = leaf
            .mesh
            .positions
            .iter()
            .map(|&p| proj.side_hint(p, &mut hint))
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(0.0);
        let side = if far > 0.0 { Side::Hanging } else { Side::Foot };
        leaf.apart.push((f, side));
    }

    /// Which surface fault `f` divides `leaf` by: each younger step moves
    /// it as a block if the leaf is on that fault's hanging wall, not at all
    /// on its footwall, and drags it where that fault ends inside the leaf
    /// (or could not divide it), as the parts such a fault ends in are; a
    /// drag moves it everywhere.
    fn key(&self, f: usize, leaf: &Leaf) -> Key {
        let applied = self.movers[f]
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                if !m.step {
                    return Some((i, Applied::Drag));
                }
                let side = leaf
                    .sides
                    .iter()
                    .chain(&leaf.apart)
                    .find(|s| s.0 == m.by)
                    .map(|s| s.1);
                match side {
                    Some(Side::Hanging) => Some((i, Applied::Block)),
                    Some(Side::Foot) => None,
                    None => Some((i, Applied::Drag)),
                }
            })
            .collect();
        (f, applied)
    }

    /// The dividing surface of `key`, made once (a pure function of the
    /// key, so which thread makes it does not matter).
    fn divider(&self, key: &Key) -> Arc<Divider<'a>> {
        let lock = || self.store.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(d) = lock().get(key) {
            return Arc::clone(d);
        }
        let made = Arc::new(self.make(key));
        Arc::clone(lock().entry(key.clone()).or_insert(made))
    }

    fn make(&self, (f, applied): &Key) -> Divider<'a> {
        let (s, g): (&'a Surface, &'a SurfaceGrid) = (&self.surfaces[*f], &self.grids[*f]);
        let moves: Vec<(&Field, Motion)> = applied
            .iter()
            .map(|&(i, a)| {
                let motion = match a {
                    Applied::Block => Motion::Block,
                    Applied::Drag => Motion::Drag,
                };
                (&self.movers[*f][i].field, motion)
            })
            .collect();
        let (surface, grid) = match region::displaced_surface(s, g, &moves) {
            Some((s, g)) => (Cow::Owned(s), Cow::Owned(g)),
            None => (Cow::Borrowed(s), Cow::Borrowed(g)),
        };
        // The surface bulges past its samples by less than their spacing.
        let pad = self.reach + Projector::new(&surface, &grid).margin();
        let bbox = Aabb::around(grid.positions.iter().copied()).map(|b| Aabb {
            min: b.min.map(|c| c - pad),
            max: b.max.map(|c| c + pad),
        });
        Divider {
            surface,
            grid,
            bbox: bbox.unwrap_or(Aabb::EMPTY),
        }
    }
}

/// Puts a grown subtree into the tree at node `slot`, its leaves in order;
/// `keys` numbers the dividing surfaces as they are first met.
fn place(
    g: Grown,
    slot: usize,
    nodes: &mut Vec<Node>,
    leaves: &mut Vec<(usize, Leaf)>,
    keys: &mut BTreeMap<Key, u32>,
) {
    match g {
        Grown::Leaf(l) => {
            nodes[slot] = Node::Block(leaves.len() as u32);
            leaves.push((slot, l));
        }
        Grown::Split { key, hanging, foot } => {
            let (h, w) = (nodes.len(), nodes.len() + 1);
            nodes.push(Node::Block(0));
            nodes.push(Node::Block(0));
            let next = keys.len() as u32;
            nodes[slot] = Node::Split {
                splitter: *keys.entry(key).or_insert(next),
                hanging: h as u32,
                foot: w as u32,
            };
            place(*hanging, h, nodes, leaves, keys);
            place(*foot, w, nodes, leaves, keys);
        }
    }
}

/// The grown tree: its nodes, its leaves with their nodes, the dividing
/// surfaces its splits use (numbered as met) and every one made.
struct Tree<'a> {
    nodes: Vec<Node>,
    leaves: Vec<(usize, Leaf)>,
    keys: BTreeMap<Key, u32>,
    store: BTreeMap<Key, Arc<Divider<'a>>>,
}

/// Names the blocks, sorts them by name and renumbers the tree: leaves to
/// block indices, dividing surfaces to splitter indices (by fault in
/// construction order, then by how the younger fields move it).
fn finish(network: &Network, tree: Tree<'_>, complete: bool) -> Blocks {
    let Tree {
        mut nodes,
        leaves,
        keys,
        store,
    } = tree;
    let name_of = |k: usize| network.fault_name(network.order[k]);
    let mut named: Vec<(usize, Block)> = leaves
        .into_iter()
        .map(|(slot, mut leaf)| {
            leaf.sides.sort_by_key(|&(k, _)| k);
            leaf.inside.sort_unstable();
            let sides: Vec<String> = leaf
                .sides
                .iter()
                .map(|&(k, s)| format!("{}:{}", name_of(k), s.short()))
                .collect();
            let name = if sides.is_empty() {
                "B".to_string()
            } else {
                format!("B[{}]", sides.join(","))
            };
            let block = Block {
                name,
                sides: leaf
                    .sides
                    .iter()
                    .map(|&(k, s)| (network.order[k], s))
                    .collect(),
                inside: leaf.inside.iter().map(|&k| network.order[k]).collect(),
                mesh: leaf.mesh,
            };
            (slot, block)
        })
        .collect();
    named.sort_by(|a, b| a.1.name.cmp(&b.1.name));
    for (i, (slot, _)) in named.iter().enumerate() {
        nodes[*slot] = Node::Block(i as u32);
    }
    // Splitters in key order.
    let mut renumber = vec![0u32; keys.len()];
    for (i, met) in keys.values().enumerate() {
        renumber[*met as usize] = i as u32;
    }
    for n in &mut nodes {
        if let Node::Split { splitter, .. } = n {
            *splitter = renumber[*splitter as usize];
        }
    }
    let splitters = keys
        .keys()
        .filter_map(|key| {
            let d = store.get(key)?;
            Some(Splitter {
                fault: network.order[key.0],
                surface: Surface::clone(&d.surface),
                grid: SurfaceGrid::clone(&d.grid),
            })
        })
        .collect();
    Blocks {
        blocks: named.into_iter().map(|(_, b)| b).collect(),
        tree: RegionTree { nodes },
        splitters,
        complete,
    }
}

/// W0631: the division stopped at the cap, before fault `k`.
fn capped(checked: &Checked, network: &Network, k: usize, max: usize) -> Diagnostic {
    let id = network.order[k];
    let span = checked.spans().faults[id.index()];
    Diagnostic::warning(
        codes::BLOCKS_CAPPED,
        format!(
            "the network is divided into {max} fault blocks or more: `{}` and the faults after it divide none",
            network.fault_name(id)
        ),
    )
    .primary(span, "the division stops here")
    .with_note("the manifest's blocks are those made before this fault")
}

/// W0630: a block could not be cut by fault `k` (its cap would not close).
fn failed(checked: &Checked, network: &Network, k: usize) -> Diagnostic {
    let id = network.order[k];
    let span = checked.spans().faults[id.index()];
    Diagnostic::warning(
        codes::BLOCK_CUT_FAILED,
        format!(
            "a fault block cannot be divided by `{}`: the block is kept whole",
            network.fault_name(id)
        ),
    )
    .primary(span, "this fault")
    .with_note("the cut of the block by the fault's mid-surface does not close")
}
