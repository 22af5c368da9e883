//! The fault-blocks stage: the region tree of the sketch-based paper built
//! from the construction order, once the parts are final (it reads the
//! faults' mid-surfaces and the bounds, and changes no part).
//!
//! The root is the model's bounds. Each fault, in construction order,
//! divides every block it reaches from side to side into its hanging-wall
//! and footwall sides ([`region::divide`]). A fault that ends inside a block
//! does not divide it: it is listed as lying inside the block, and each time
//! a later fault divides that block the earlier fault is tried again on the
//! two pieces, where it may now reach from side to side. A block is named by
//! its sides in construction order, like a part: `B[f1:hw,f2:fw]` (`B` for
//! a model no fault divides).
//!
//! Blocks are bounded by the faults' mid-surfaces as modelled, before any
//! cut displaces a part: a block is the rock on one side of each fault, so
//! half of a fault zone lies in the block on either side of it.

use rayon::prelude::*;

use super::network::Network;
use crate::check::Checked;
use crate::diag::{codes, Diagnostic};
use crate::geometry::aabb::Aabb;
use crate::geometry::foot::Projector;
use crate::geometry::mesh::TriMesh;
use crate::geometry::nurbs::Surface;
use crate::geometry::region::{self, box_mesh, Division, Node, RegionTree};
use crate::geometry::sampled::SurfaceGrid;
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
    /// The faults that divide some block, in construction order, with the
    /// surface a point's side is asked of.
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

/// A fault that divides some block: its mid-surface and the samples the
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
}

/// A leaf's subtree after one fault's turn.
enum Grown {
    Leaf(Leaf),
    Split {
        fault: usize,
        hanging: Box<Grown>,
        foot: Box<Grown>,
    },
}

/// One fault in construction order, ready to divide.
struct Divider<'a> {
    proj: Projector<'a>,
    /// The mid-surface samples' box.
    bbox: Aabb,
    grid: &'a SurfaceGrid,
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
    let dividers: Vec<Divider> = (0..input.surfaces.len())
        .map(|k| {
            let (s, g) = dividing_surface(input, k);
            let proj = Projector::new(s, g);
            // The surface bulges past its samples by less than their spacing.
            let pad = reach + proj.margin();
            let bbox = Aabb::around(g.positions.iter().copied()).map(|b| Aabb {
                min: b.min.map(|c| c - pad),
                max: b.max.map(|c| c + pad),
            });
            Divider {
                proj,
                bbox: bbox.unwrap_or(Aabb::EMPTY),
                grid: g,
            }
        })
        .collect();
    let mut nodes = vec![Node::Block(0)];
    let mut leaves = vec![(
        0usize,
        Leaf {
            mesh: box_mesh(&bounds, BOX_DIVISIONS),
            bbox: bounds,
            sides: Vec::new(),
            inside: Vec::new(),
            failed: Vec::new(),
        },
    )];
    let mut warnings = Vec::new();
    let mut complete = true;
    let grow = Growth {
        dividers: &dividers,
        snap: input.snap,
        reach,
    };
    for k in 0..dividers.len() {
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
            place(g, slot, &mut nodes, &mut leaves);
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
    let blocks = finish(network, nodes, leaves, input, complete);
    (blocks, warnings)
}

/// The surface fault `k` (construction order) divides blocks by, and the
/// samples it is searched from: today its mid-surface as modelled, before
/// any cut displaces a part. The one place the blocks take a fault's
/// surface: a displacement model (each cutting fault's field moving the
/// blocks on its hanging wall) plugs in here by returning the displaced
/// surface and its samples, as must [`Splitter`]'s copy in [`finish`] so
/// that the point queries ask the same surface.
fn dividing_surface<'a>(input: &Input<'a>, k: usize) -> (&'a Surface, &'a SurfaceGrid) {
    (&input.surfaces[k], &input.grids[k])
}

/// The faults and tolerances one fault's turn uses.
struct Growth<'a> {
    dividers: &'a [Divider<'a>],
    snap: f64,
    reach: f64,
}

impl Growth<'_> {
    /// `faults` (in construction order) tried on one leaf: a fault that
    /// divides it is followed, on both sides, by the faults that ended
    /// inside the leaf and the rest. A division that fails leaves the leaf
    /// as it is (and is remembered for W0630).
    fn try_faults(&self, mut leaf: Leaf, faults: &[usize]) -> Grown {
        for (i, &f) in faults.iter().enumerate() {
            let d = &self.dividers[f];
            if !d.bbox.overlaps(&leaf.bbox) {
                // The surface proper is far from the block (its tangent
                // continuation may cross it, but that divides nothing).
                continue;
            }
            let division = region::divide(&leaf.mesh, &d.proj, d.grid, self.snap, self.reach);
            match division {
                Err(_) => leaf.failed.push(f),
                Ok(Division::Apart) => {}
                Ok(Division::Inside) => leaf.inside.push(f),
                Ok(Division::Divided { hanging, foot }) => {
                    // The earlier faults inside the leaf, then the rest.
                    let mut again = std::mem::take(&mut leaf.inside);
                    again.extend_from_slice(&faults[i + 1..]);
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
                        }
                    };
                    let (h, w) = (side(hanging, Side::Hanging), side(foot, Side::Foot));
                    let (h, w) =
                        rayon::join(|| self.try_faults(h, &again), || self.try_faults(w, &again));
                    return Grown::Split {
                        fault: f,
                        hanging: Box::new(h),
                        foot: Box::new(w),
                    };
                }
            }
        }
        leaf.inside.sort_unstable();
        leaf.inside.dedup();
        Grown::Leaf(leaf)
    }
}

/// Puts a grown subtree into the tree at node `slot`, its leaves in order.
fn place(g: Grown, slot: usize, nodes: &mut Vec<Node>, leaves: &mut Vec<(usize, Leaf)>) {
    match g {
        Grown::Leaf(l) => {
            nodes[slot] = Node::Block(leaves.len() as u32);
            leaves.push((slot, l));
        }
        Grown::Split {
            fault,
            hanging,
            foot,
        } => {
            let (h, w) = (nodes.len(), nodes.len() + 1);
            nodes.push(Node::Block(0));
            nodes.push(Node::Block(0));
            nodes[slot] = Node::Split {
                splitter: fault as u32,
                hanging: h as u32,
                foot: w as u32,
            };
            place(*hanging, h, nodes, leaves);
            place(*foot, w, nodes, leaves);
        }
    }
}

/// Names the blocks, sorts them by name and renumbers the tree: leaves to
/// block indices, faults (construction order) to splitter indices.
fn finish(
    network: &Network,
    mut nodes: Vec<Node>,
    leaves: Vec<(usize, Leaf)>,
    input: &Input<'_>,
    complete: bool,
) -> Blocks {
    let name_of = |k: usize| network.fault_name(network.order[k]);
    let mut named: Vec<(usize, Block)> = leaves
        .into_iter()
        .map(|(slot, mut leaf)| {
            leaf.sides.sort_by_key(|&(k, _)| k);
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
    // Splitters: the faults that divide some block, in construction order.
    let mut used: Vec<usize> = nodes
        .iter()
        .filter_map(|n| match n {
            Node::Split { splitter, .. } => Some(*splitter as usize),
            Node::Block(_) => None,
        })
        .collect();
    used.sort_unstable();
    used.dedup();
    for n in &mut nodes {
        if let Node::Split { splitter, .. } = n {
            *splitter = used.binary_search(&(*splitter as usize)).unwrap_or(0) as u32;
        }
    }
    let splitters = used
        .iter()
        .map(|&k| {
            let (surface, grid) = dividing_surface(input, k);
            Splitter {
                fault: network.order[k],
                surface: surface.clone(),
                grid: grid.clone(),
            }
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
