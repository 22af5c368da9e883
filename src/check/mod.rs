//! The check stage: the precedence graph of a model, its cycles, the
//! construction order, and every relation resolved with the language's defaults (docs/language.md)
//! (the [`Plan`] the construction follows).

mod cycles;
mod dot;
mod resolve;

pub use dot::to_dot;
pub use resolve::{resolve, small_cuts_with_large_slip, Resolved, SMALL_SLIP_FACTOR};

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::Direction;

use crate::diag::Diagnostic;
use crate::model::lower::Lowered;
use crate::model::{FaultId, Model, PerFault, RelationId, SourceMap};

/// A model that passed the front end: checked and ordered.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    pub lowered: Lowered,
    pub plan: Plan,
}

impl Checked {
    pub fn model(&self) -> &Model {
        &self.lowered.model
    }

    /// Where the model's items were written, for diagnostics.
    pub fn spans(&self) -> &SourceMap {
        &self.lowered.spans
    }
}

/// The precedence graph: a node per fault (node index == `FaultId`), an edge
/// older -> younger per relation, weighted with the relation's index.
pub type PrecedenceGraph = DiGraph<FaultId, usize>;

/// What the construction follows: the faults in construction order and
/// every relation resolved. It holds no spans, so reshuffling the source
/// gives an equal plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub order: Vec<FaultId>,
    /// Each fault's place in `order`.
    pub rank: PerFault<usize>,
    /// Indexed by [`RelationId`], in the model's (younger, older) order.
    pub relations: Vec<Resolved>,
}

impl Plan {
    pub fn relation(&self, id: RelationId) -> &Resolved {
        &self.relations[id.index()]
    }

    /// Every resolved relation with its id.
    pub fn relations(&self) -> impl ExactSizeIterator<Item = (RelationId, &Resolved)> {
        self.relations
            .iter()
            .enumerate()
            .map(|(k, r)| (RelationId(k as u32), r))
    }
}

/// Builds the precedence graph of a model.
pub fn graph(model: &Model) -> PrecedenceGraph {
    let mut g = DiGraph::with_capacity(model.faults.len(), model.relations.len());
    for i in 0..model.faults.len() {
        g.add_node(FaultId(i as u32));
    }
    for (i, r) in model.relations.iter().enumerate() {
        g.add_edge(node(r.older), node(r.younger), i);
    }
    g
}

fn node(f: FaultId) -> NodeIndex {
    NodeIndex::new(f.index())
}

/// Checks the graph and orders construction; errors name every cycle.
pub fn plan(model: &Model, spans: &SourceMap) -> Result<Plan, Vec<Diagnostic>> {
    let g = graph(model);
    let cycles = cycles::report(model, spans, &g);
    if !cycles.is_empty() {
        return Err(cycles);
    }
    let order = order(&g).expect("an acyclic graph has a topological order");
    let mut rank = PerFault::filled(model.faults.len(), 0);
    for (r, &id) in order.iter().enumerate() {
        rank[id] = r;
    }
    Ok(Plan {
        order,
        rank,
        relations: model.relations.iter().map(|r| resolve(model, r)).collect(),
    })
}

/// Kahn's algorithm with a min-heap: among the faults free at the same time,
/// the one whose name sorts first goes first. Since `FaultId`s are assigned in
/// name order, the order depends only on names and relations, never on the
/// order of declaration. `None` if the graph has a cycle.
pub fn order(g: &PrecedenceGraph) -> Option<Vec<FaultId>> {
    let mut indegree: Vec<usize> = g
        .node_indices()
        .map(|n| g.neighbors_directed(n, Direction::Incoming).count())
        .collect();
    let mut free: BinaryHeap<Reverse<usize>> = indegree
        .iter()
        .enumerate()
        .filter(|(_, &d)| d == 0)
        .map(|(i, _)| Reverse(i))
        .collect();
    let mut out = Vec::with_capacity(indegree.len());
    while let Some(Reverse(i)) = free.pop() {
        out.push(g[NodeIndex::new(i)]);
        for next in g.neighbors_directed(NodeIndex::new(i), Direction::Outgoing) {
            indegree[next.index()] -= 1;
            if indegree[next.index()] == 0 {
                free.push(Reverse(next.index()));
            }
        }
    }
    (out.len() == indegree.len()).then_some(out)
}
