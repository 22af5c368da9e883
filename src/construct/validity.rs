//! The final validity check, on the parts as built (after the bounds clip):
//! the stage that makes what the back ends read safe to read and says where
//! the network is not consistent (docs/validity.md).
//!
//! In order:
//! 1. **Slivers**: a part with thickness whose volume is below the floor
//!    `tolerance x spacing^2 x` [`SLIVER_FACTOR`] (`spacing`: its fault's mean
//!    sample spacing) is dropped, listed in the manifest and noted (N0601).
//! 2. **f32 repair**: a part with thickness that is not a closed 2-manifold
//!    once its positions are narrowed to f32 relative to the origin the glb
//!    uses is repaired in f64 ([`weld::repair_for_f32`]), so that every output
//!    agrees on the repaired mesh; the manifest counts the parts closed in f32.
//! 3. **Overlaps** of closed parts of different faults
//!    ([`overlap::overlapping_parts`]): each pair overlapping by more than the
//!    tolerance times its contact area is a W0720 naming both parts, the
//!    deepest point, the volume and depth, and the relation that would fix it.
//! 4. **Crossings** (W0701, found on the bodies before the relations): kept
//!    only if the parts as built still meet, at the contact found on them; a
//!    pair of faults with a W0701 gets its overlapping parts as notes of that
//!    warning, not a W0720 of their own (one warning per pair of faults).

use rayon::prelude::*;

use super::consistency::{crossing_warning, Crossing};
use super::network::{DroppedPart, Network, Part, PartOverlap, Validity};
use crate::check::Checked;
use crate::diag::{codes, point, round, Diagnostic};
use crate::geometry::aabb::Aabb;
use crate::geometry::bvh::Bvh;
use crate::geometry::inside::distance_to_surface_beyond;
use crate::geometry::intersect::first_contact;
use crate::geometry::mesh::TriMesh;
use crate::geometry::overlap::{self, in_sweep, measure, part_pairs, NetworkOverlaps, Prepared};
use crate::geometry::sampled::SurfaceGrid;
use crate::geometry::weld::{f32_report, repair_for_f32};
use crate::model::{FaultId, PerFault, RelationKind};

/// The sliver floor, in units of `tolerance x spacing^2` (a film one
/// tolerance thick over one sample cell): ten such films. A part smaller
/// than that is below what the model resolves (the powerhouse's two slivers
/// of 0.14 and 0.37 m^3, inside another fault's zone, against a floor of
/// about 1 m^3 at its 10 m spacing).
pub const SLIVER_FACTOR: f64 = 10.0;

/// The mean distance between neighbouring samples of a fault's grid.
pub(super) fn sample_spacing(grid: &SurfaceGrid) -> f64 {
    let (nu, nv) = (grid.nu, grid.nv);
    let at = |i: usize, j: usize| grid.positions[j * nu + i];
    let (mut sum, mut count) = (0.0, 0usize);
    for j in 0..nv {
        for i in 0..nu {
            for (di, dj) in [(1, 0), (0, 1)] {
                let (i2, j2) = (i + di, j + dj);
                if i2 < nu && j2 < nv && grid.positions.len() == nu * nv {
                    let (p, q) = (at(i, j), at(i2, j2));
                    sum += (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
                    count += 1;
                }
            }
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// Runs the check on `network` (parts as built), returning its warnings and
/// notes, sorted; `spacing` is each fault's sample spacing.
pub(super) fn check(
    checked: &Checked,
    network: &mut Network,
    spacing: &PerFault<f64>,
    crossings: &[Crossing],
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut validity = Validity {
        dropped: drop_slivers(checked, network, spacing, &mut out),
        ..Validity::default()
    };
    let origin = network.info.origin;
    let repaired: Vec<Option<bool>> = network
        .parts
        .par_iter_mut()
        .map(|p| {
            if p.thickness <= 0.0 {
                return None;
            }
            if f32_report(&p.mesh, origin).is_closed_manifold() {
                return Some(true);
            }
            p.mesh = repair_for_f32(&p.mesh, origin);
            Some(f32_report(&p.mesh, origin).is_closed_manifold())
        })
        .collect();
    for (p, r) in network.parts.iter().zip(&repaired) {
        match r {
            Some(true) => validity.closed_in_f32 += 1,
            Some(false) => validity.open_in_f32.push(p.name.clone()),
            None => {}
        }
    }
    let (found, kept) = overlaps_and_crossings(checked, network, crossings);
    validity.pairs_checked = found.candidate_pairs;
    let pairs: Vec<(usize, usize, PartOverlap)> = found
        .overlaps
        .iter()
        .map(|o| {
            let (a, b) = (o.a, o.b);
            let v = o.overlap;
            let entry = PartOverlap {
                a: network.parts[a].name.clone(),
                b: network.parts[b].name.clone(),
                volume: v.volume,
                depth: v.depth,
                contact_area: v.contact_area,
                at: v.at,
            };
            (a, b, entry)
        })
        .collect();
    let mut crossing_warnings: Vec<(Crossing, Diagnostic)> = kept
        .into_iter()
        .map(|(c, at)| {
            let d = crossing_warning(checked.model(), &checked.lowered.spans, &c, at);
            (c, d)
        })
        .collect();
    for (a, b, o) in &pairs {
        let (fa, fb) = (network.parts[*a].fault, network.parts[*b].fault);
        let same =
            |c: &Crossing| (c.first, c.second) == (fa, fb) || (c.first, c.second) == (fb, fa);
        if let Some((_, d)) = crossing_warnings.iter_mut().find(|(c, _)| same(c)) {
            d.notes.push(format!(
                "as built, parts `{}` and `{}` overlap by {}",
                o.a,
                o.b,
                amount(o, units(checked))
            ));
        } else {
            out.push(overlap_warning(checked, network, *a, *b, o));
        }
    }
    out.extend(crossing_warnings.into_iter().map(|(_, d)| d));
    validity.overlapping = pairs.into_iter().map(|(_, _, o)| o).collect();
    network.validity = Some(validity);
    crate::diag::sort(&mut out);
    out
}

fn units(checked: &Checked) -> &'static str {
    checked.model().frame.units.symbol()
}

/// "V u³, D u deep at (x, y, z)".
fn amount(o: &PartOverlap, u: &str) -> String {
    format!(
        "{} {u}³, {} {u} deep at {}",
        round(o.volume),
        round(o.depth),
        point(o.at)
    )
}

/// Drops the sliver parts (N0601 each), returning them.
fn drop_slivers(
    checked: &Checked,
    network: &mut Network,
    spacing: &PerFault<f64>,
    out: &mut Vec<Diagnostic>,
) -> Vec<DroppedPart> {
    let tolerance = network.info.tolerance;
    let u = units(checked);
    let mut dropped = Vec::new();
    let volumes: Vec<Option<f64>> = network
        .parts
        .par_iter()
        .map(|p| (p.thickness > 0.0).then(|| p.mesh.volume()))
        .collect();
    let mut keep = Vec::with_capacity(network.parts.len());
    for (p, v) in std::mem::take(&mut network.parts).into_iter().zip(volumes) {
        let floor = SLIVER_FACTOR * tolerance * spacing[p.fault].powi(2);
        match v {
            Some(v) if v < floor && !p.mesh.triangles.is_empty() => {
                let fault = &checked.model().faults[p.fault.index()].name;
                out.push(
                    Diagnostic::note(
                        codes::SLIVER_DROPPED,
                        format!("part `{}` of fault `{fault}` is a sliver and is dropped", p.name),
                    )
                    .primary(
                        checked.lowered.spans.faults[p.fault.index()],
                        format!("{} {u}³ of this fault is left out", round(v)),
                    )
                    .with_note(format!(
                        "its volume is below the floor of {} {u}³ (tolerance x sample spacing² x {SLIVER_FACTOR})",
                        round(floor)
                    )),
                );
                dropped.push(DroppedPart {
                    name: p.name,
                    volume: v,
                    floor,
                });
            }
            _ => keep.push(p),
        }
    }
    network.parts = keep;
    dropped
}

/// One job of the swept check (indices into the network's parts): a pair of
/// closed parts of different faults whose boxes meet, or a crossing to
/// confirm (index into the crossings) with every part of its two faults.
enum Job {
    Pair([usize; 2]),
    Crossing(usize, Vec<usize>),
}

impl AsRef<[usize]> for Job {
    fn as_ref(&self) -> &[usize] {
        match self {
            Job::Pair(ab) => ab,
            Job::Crossing(_, parts) => parts,
        }
    }
}

/// What a job finds.
enum Found {
    Overlap(Option<overlap::PartOverlap>),
    Confirmed(Option<[f64; 3]>),
}

/// The overlaps of the closed parts (indices into the network's parts) and
/// the crossings whose faults' parts as built still meet, in one sweep over
/// the parts ([`in_sweep`]): a part's tree is built once, shared by its
/// pairs and crossings, and dropped after the last of them, so the trees of
/// the whole network are never held at once (they were most of the peak of
/// a large build).
fn overlaps_and_crossings(
    checked: &Checked,
    network: &Network,
    crossings: &[Crossing],
) -> (NetworkOverlaps, Vec<(Crossing, [f64; 3])>) {
    let tolerance = network.info.tolerance;
    let parts = &network.parts;
    let rank = &checked.plan.rank;
    let solid: Vec<usize> = (0..parts.len())
        .filter(|&i| parts[i].thickness > 0.0)
        .collect();
    let meshes: Vec<(usize, &TriMesh)> = solid
        .iter()
        .map(|&i| (rank[parts[i].fault], &parts[i].mesh))
        .collect();
    let pairs = part_pairs(&meshes);
    let mut measured = vec![false; parts.len()];
    let mut jobs: Vec<Job> = Vec::with_capacity(pairs.len() + crossings.len());
    for &(i, j) in &pairs {
        let (a, b) = (solid[i], solid[j]);
        measured[a] = true;
        measured[b] = true;
        jobs.push(Job::Pair([a, b]));
    }
    for (k, c) in crossings.iter().enumerate() {
        let of =
            (0..parts.len()).filter(|&i| parts[i].fault == c.first || parts[i].fault == c.second);
        jobs.push(Job::Crossing(k, of.collect()));
    }
    let lo_x: Vec<f64> = parts
        .iter()
        .map(|p| p.mesh.bounding_box().map_or(0.0, |b| b.0[0]))
        .collect();
    let swept = in_sweep(
        &jobs,
        &lo_x,
        |i| Prepared::new(&parts[i].mesh, measured[i]),
        |k, held| match &jobs[k] {
            Job::Pair([a, b]) => {
                let solid = |p: usize| held[p].as_ref()?.solid(&parts[p].mesh);
                Found::Overlap(match (solid(*a), solid(*b)) {
                    (Some(Ok(x)), Some(Ok(y))) => {
                        let overlap = measure(&x, &y);
                        overlap.exceeds(tolerance).then_some(overlap::PartOverlap {
                            a: *a,
                            b: *b,
                            overlap,
                        })
                    }
                    _ => None,
                })
            }
            Job::Crossing(c, of) => {
                let trees = of
                    .iter()
                    .filter_map(|&p| Some((&parts[p], &held[p].as_ref()?.tree)));
                Found::Confirmed(confirmed_at(&crossings[*c], trees.collect(), tolerance))
            }
        },
        |i, p| p.solid(&parts[i].mesh).and_then(Result::err),
    );
    let mut overlaps = Vec::new();
    let mut kept = Vec::new();
    for (job, found) in jobs.iter().zip(swept.results) {
        match (job, found) {
            (_, Found::Overlap(o)) => overlaps.extend(o),
            (Job::Crossing(c, _), Found::Confirmed(Some(at))) => {
                kept.push((crossings[*c].clone(), at))
            }
            _ => {}
        }
    }
    let found = NetworkOverlaps {
        overlaps: overlap::sorted(overlaps),
        not_closed: swept.noted,
        candidate_pairs: pairs.len(),
    };
    (found, kept)
}

/// Where the faults of crossing `c` still meet as built, if they do: the
/// body contact if it lies on a part of each fault (within the tolerance),
/// else the first contact of their parts. `parts`: every part of the two
/// faults, with its tree.
fn confirmed_at(c: &Crossing, parts: Vec<(&Part, &Bvh)>, tolerance: f64) -> Option<[f64; 3]> {
    let (a, b): (Vec<_>, Vec<_>) = parts.into_iter().partition(|(p, _)| p.fault == c.second);
    let on = |parts: &[(&Part, &Bvh)]| {
        parts.iter().any(|(p, t)| {
            distance_to_surface_beyond(&p.mesh, t, c.at, tolerance)
                .is_some_and(|(d, _)| d <= tolerance)
        })
    };
    if on(&a) && on(&b) {
        return Some(c.at);
    }
    a.iter().find_map(|(pa, ta)| {
        b.iter().find_map(|(pb, tb)| {
            let boxes = (ta.root()?, tb.root()?);
            if !Aabb::overlaps(&boxes.0, &boxes.1) {
                return None;
            }
            first_contact(&pa.mesh, ta, &pb.mesh, tb, |_, _| false).map(|x| x.2)
        })
    })
}

/// W0720 for two overlapping parts, with the relation that would fix it.
fn overlap_warning(
    checked: &Checked,
    network: &Network,
    a: usize,
    b: usize,
    o: &PartOverlap,
) -> Diagnostic {
    let model = checked.model();
    let spans = &checked.lowered.spans;
    let rank = &checked.plan.rank;
    let (pa, pb) = (&network.parts[a], &network.parts[b]);
    // The younger (later in construction order) first.
    let (py, po) = if rank[pa.fault] >= rank[pb.fault] {
        (pa, pb)
    } else {
        (pb, pa)
    };
    let name = |f: FaultId| network.fault_name(f);
    let relation = model.relations.iter().position(|r| {
        !matches!(r.kind, RelationKind::After)
            && ((r.younger, r.older) == (py.fault, po.fault)
                || (r.younger, r.older) == (po.fault, py.fault))
    });
    let u = units(checked);
    let mut d = Diagnostic::warning(
        codes::PARTS_OVERLAP,
        format!(
            "parts `{}` and `{}` of faults `{}` and `{}` overlap as built",
            o.a,
            o.b,
            name(pa.fault),
            name(pb.fault)
        ),
    );
    d = match relation {
        Some(k) => d.primary(
            spans.relations[k],
            "this relation does not seal their junction",
        ),
        None => d
            .primary(
                spans.faults[py.fault.index()],
                format!("`{}` runs into `{}`", name(py.fault), name(po.fault)),
            )
            .secondary(spans.faults[po.fault.index()], "here"),
    };
    d = d.with_note(format!(
        "they share {}, over a contact of {} {u}²",
        amount(o, u),
        round(o.contact_area)
    ));
    let help = match relation {
        None => format!(
            "add `{y} cuts {o};` or `{y} abuts {o};`",
            y = name(py.fault),
            o = name(po.fault)
        ),
        Some(_) => match moved_by(checked, pa, pb).or_else(|| moved_by(checked, pb, pa)) {
            Some((v, older)) => format!("add `{} cuts {};`", name(v), name(older)),
            None => "the parts meet across a junction the relations leave unsealed; \
                     check the slips of the faults that cut both"
                .to_string(),
        },
    };
    d.with_help(help)
}

/// A younger fault V that cut `moved` but not `other`'s fault (the two
/// parts' sides differ by V), with `other`'s fault: `V cuts` it would move
/// both alike.
fn moved_by(checked: &Checked, moved: &Part, other: &Part) -> Option<(FaultId, FaultId)> {
    let rank = &checked.plan.rank;
    moved
        .sides
        .iter()
        .map(|&(v, _)| v)
        .find(|&v| {
            v != other.fault
                && rank[v] > rank[other.fault]
                && !other.sides.iter().any(|&(w, _)| w == v)
        })
        .map(|v| (v, other.fault))
}
