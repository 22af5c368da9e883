//! Precedence cycles, reported so that the geologist can see every relation to
//! reconsider.
//!
//! A graph can hold exponentially many elementary cycles, so "every cycle" is
//! taken as: every relation that lies on a cycle appears in at least one
//! reported cycle. Per strongly connected component we take its relations in
//! order and, for each not yet covered, report the shortest cycle through it.

use std::collections::{BTreeSet, VecDeque};

use petgraph::algo::tarjan_scc;
use petgraph::graph::{EdgeIndex, NodeIndex};
use petgraph::visit::EdgeRef;

use super::PrecedenceGraph;
use crate::diag::{codes, Diagnostic};
use crate::model::{Model, SourceMap};

/// At most this many cycles are spelt out per tangle of faults; the rest are
/// counted in a note (a pasted file with a hundred reversed relations should
/// not print a thousand screens).
const MAX_CYCLES_PER_COMPONENT: usize = 16;

/// One diagnostic per reported cycle, sorted by the first fault on it.
pub(super) fn report(model: &Model, spans: &SourceMap, g: &PrecedenceGraph) -> Vec<Diagnostic> {
    let mut comps: Vec<Vec<NodeIndex>> =
        tarjan_scc(g).into_iter().filter(|c| c.len() > 1).collect();
    for c in &mut comps {
        c.sort();
    }
    comps.sort();
    let mut out = Vec::new();
    for comp in comps {
        let cycles = component_cycles(g, &comp);
        let total = cycles.len();
        for cycle in cycles.iter().take(MAX_CYCLES_PER_COMPONENT) {
            out.push(diagnostic(model, spans, g, cycle));
        }
        if total > MAX_CYCLES_PER_COMPONENT {
            if let Some(last) = out.last_mut() {
                last.notes.push(format!(
                    "{} more cycles among these faults are not shown",
                    total - MAX_CYCLES_PER_COMPONENT
                ));
            }
        }
    }
    out
}

/// Cycles covering every edge of one strongly connected component, each as its
/// list of edges, starting at the edge that leaves the smallest fault.
fn component_cycles(g: &PrecedenceGraph, comp: &[NodeIndex]) -> Vec<Vec<EdgeIndex>> {
    let members: BTreeSet<NodeIndex> = comp.iter().copied().collect();
    let mut edges: Vec<EdgeIndex> = g
        .edge_indices()
        .filter(|&e| {
            let (a, b) = g.edge_endpoints(e).expect("edge exists");
            members.contains(&a) && members.contains(&b)
        })
        .collect();
    edges.sort_by_key(|&e| g[e]);
    let mut covered = BTreeSet::new();
    let mut cycles = Vec::new();
    for e in edges {
        if covered.contains(&e) {
            continue;
        }
        let (from, to) = g.edge_endpoints(e).expect("edge exists");
        let Some(back) = shortest_path(g, &members, to, from) else {
            continue;
        };
        let mut cycle = vec![e];
        cycle.extend(back);
        covered.extend(cycle.iter().copied());
        cycles.push(canonical(g, cycle));
    }
    cycles.sort_by_key(|c| c.iter().map(|&e| g[e]).collect::<Vec<_>>());
    cycles.dedup();
    cycles
}

/// Breadth-first shortest path of edges from `start` to `goal` inside the
/// component, neighbours visited in node order for determinism.
fn shortest_path(
    g: &PrecedenceGraph,
    members: &BTreeSet<NodeIndex>,
    start: NodeIndex,
    goal: NodeIndex,
) -> Option<Vec<EdgeIndex>> {
    let mut prev: std::collections::BTreeMap<NodeIndex, EdgeIndex> = Default::default();
    let mut queue = VecDeque::from([start]);
    let mut seen = BTreeSet::from([start]);
    while let Some(n) = queue.pop_front() {
        if n == goal {
            let mut path = Vec::new();
            let mut at = goal;
            while at != start {
                let e = prev[&at];
                path.push(e);
                at = g.edge_endpoints(e).expect("edge exists").0;
            }
            path.reverse();
            return Some(path);
        }
        let mut next: Vec<_> = g.edges(n).map(|e| (e.target(), e.id())).collect();
        next.sort();
        for (t, e) in next {
            if members.contains(&t) && seen.insert(t) {
                prev.insert(t, e);
                queue.push_back(t);
            }
        }
    }
    None
}

/// Rotates a cycle so that it starts at its smallest fault.
fn canonical(g: &PrecedenceGraph, mut cycle: Vec<EdgeIndex>) -> Vec<EdgeIndex> {
    let start = (0..cycle.len())
        .min_by_key(|&i| g.edge_endpoints(cycle[i]).expect("edge exists").0)
        .unwrap_or(0);
    cycle.rotate_left(start);
    cycle
}

fn diagnostic(
    model: &Model,
    spans: &SourceMap,
    g: &PrecedenceGraph,
    cycle: &[EdgeIndex],
) -> Diagnostic {
    let name = |n: NodeIndex| model.faults[g[n].index()].name.as_str();
    let nodes: Vec<NodeIndex> = cycle
        .iter()
        .map(|&e| g.edge_endpoints(e).expect("edge exists").0)
        .collect();
    let mut path: Vec<&str> = nodes.iter().map(|&n| name(n)).collect();
    path.push(name(nodes[0]));
    let mut d = Diagnostic::error(
        codes::CYCLE,
        format!("precedence cycle: {}", path.join(" -> ")),
    );
    for (k, &e) in cycle.iter().enumerate() {
        let r = &model.relations[g[e]];
        let (older, younger) = (
            model.fault(r.older).name.as_str(),
            model.fault(r.younger).name.as_str(),
        );
        let msg = format!(
            "`{younger}` {} `{older}`, so `{older}` is older",
            r.kind.verb()
        );
        d = if k == 0 {
            d.primary(spans.relations[g[e]], msg)
        } else {
            d.secondary(spans.relations[g[e]], msg)
        };
    }
    for &n in &nodes {
        d = d.secondary(
            spans.faults[g[n].index()],
            format!("`{}` declared here", name(n)),
        );
    }
    d.with_note("every relation names the younger fault first; a fault cannot be older than itself")
        .with_help("reverse or remove one of these relations")
}
