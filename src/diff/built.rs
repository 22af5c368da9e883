//! The builds compared: relations as the build applies them, and parts.

use super::{merge, Change, Lengths, Value, RELATIVE};
use crate::construct::network::{Applied, Network, Part};
use crate::construct::Built;

pub(super) fn changes(old: &Built, new: &Built) -> Vec<Change> {
    let len = Lengths::new(old.network.info.tolerance, new.network.info.tolerance);
    let mut out = Vec::new();
    let (ra, rb) = (
        relation_records(&old.network),
        relation_records(&new.network),
    );
    relations(&len, &ra, &rb, &mut out);
    parts(&len, &old.network, &new.network, &mut out);
    super::excavations::crossing_changes(&len, old, new, &mut out);
    out
}

/// A relation as applied, by fault name: two builds of different models are
/// compared by name, their fault ids need not agree.
struct RelationRecord<'a> {
    younger: &'a str,
    older: &'a str,
    kind: &'static str,
    mode: Option<&'static str>,
    slip: Option<[f64; 3]>,
}

fn relation_records(network: &Network) -> Vec<RelationRecord<'_>> {
    network
        .relations
        .iter()
        .map(|r| {
            let (mode, slip) = match &r.kind {
                Applied::Cuts { mode, slip, .. } => (Some(mode.keyword()), Some(*slip)),
                Applied::Abuts | Applied::After => (None, None),
            };
            RelationRecord {
                younger: network.fault_name(r.younger),
                older: network.fault_name(r.older),
                kind: r.kind.verb(),
                mode,
                slip,
            }
        })
        .collect()
}

fn sorted_by<T, K: Ord>(items: &[T], key: impl Fn(&T) -> K) -> Vec<&T> {
    let mut v: Vec<&T> = items.iter().collect();
    v.sort_by_key(|x| key(x));
    v
}

/// The relation as the DSL writes it, with the defaults applied.
fn statement(r: &RelationRecord, len: &Lengths) -> String {
    let slip = r.slip.map(|s| len.point(s));
    super::text::statement(r.younger, r.kind, r.older, r.mode, &slip)
}

fn relations(len: &Lengths, a: &[RelationRecord], b: &[RelationRecord], out: &mut Vec<Change>) {
    fn key<'a>(r: &RelationRecord<'a>) -> (&'a str, &'a str) {
        (r.younger, r.older)
    }
    let (a, b) = (sorted_by(a, |r| key(r)), sorted_by(b, |r| key(r)));
    merge(
        &a,
        &b,
        |x, y| key(x).cmp(&key(y)),
        |ra, rb| match (ra, rb) {
            (Some(r), None) => out.push(Change::RelationRemoved {
                younger: r.younger.to_string(),
                older: r.older.to_string(),
                kind: r.kind,
                mode: r.mode,
                slip: r.slip.map(|s| len.point(s)),
            }),
            (None, Some(r)) => out.push(Change::RelationAdded {
                younger: r.younger.to_string(),
                older: r.older.to_string(),
                kind: r.kind,
                mode: r.mode,
                slip: r.slip.map(|s| len.point(s)),
            }),
            (Some(ra), Some(rb)) => {
                let mut push = |property, old, new| {
                    out.push(Change::RelationChanged {
                        younger: ra.younger.to_string(),
                        older: ra.older.to_string(),
                        property,
                        old,
                        new,
                    })
                };
                if ra.kind != rb.kind {
                    push(
                        "kind",
                        Value::Word(statement(ra, len)),
                        Value::Word(statement(rb, len)),
                    );
                    return;
                }
                if ra.mode != rb.mode {
                    let word = |m: Option<&str>| m.map_or(Value::None, |m| Value::Word(m.into()));
                    push("mode", word(ra.mode), word(rb.mode));
                }
                let (sa, sb) = (ra.slip.unwrap_or([0.0; 3]), rb.slip.unwrap_or([0.0; 3]));
                if len.points_differ(&sa, &sb) {
                    push("slip", len.value(&sa), len.value(&sb));
                }
            }
            (None, None) => {}
        },
    );
}

/// A part's measures, as the manifest gives them: area, and volume for a body.
fn measures(p: &Part) -> (f64, Option<f64>) {
    let (area, volume) = p.mesh.area_and_volume();
    (area, (p.thickness > 0.0).then_some(volume))
}

fn parts(len: &Lengths, na: &Network, nb: &Network, out: &mut Vec<Change>) {
    let (a, b) = (
        sorted_by(&na.parts, |p| p.name.clone()),
        sorted_by(&nb.parts, |p| p.name.clone()),
    );
    merge(
        &a,
        &b,
        |x, y| x.name.cmp(&y.name),
        |pa, pb| match (pa, pb) {
            (Some(p), None) => {
                let (area, volume) = measures(p);
                out.push(Change::PartRemoved {
                    part: p.name.clone(),
                    fault: na.fault_name(p.fault).to_string(),
                    area: len.round(area),
                    volume: volume.map(|v| len.round(v)),
                });
            }
            (None, Some(p)) => {
                let (area, volume) = measures(p);
                out.push(Change::PartAdded {
                    part: p.name.clone(),
                    fault: nb.fault_name(p.fault).to_string(),
                    area: len.round(area),
                    volume: volume.map(|v| len.round(v)),
                });
            }
            (Some(pa), Some(pb)) => {
                let ((area_a, volume_a), (area_b, volume_b)) = (measures(pa), measures(pb));
                for (quantity, x, y) in [
                    ("volume", volume_a, volume_b),
                    ("area", Some(area_a), Some(area_b)),
                ] {
                    if let Some(c) = measure(len, (nb, pb), quantity, x, y) {
                        out.push(c);
                    }
                }
            }
            (None, None) => {}
        },
    );
}

/// A change of volume or area, unless the two round alike (as the manifest
/// rounds them) or differ by at most [`RELATIVE`].
fn measure(
    len: &Lengths,
    (network, part): (&Network, &Part),
    quantity: &'static str,
    old: Option<f64>,
    new: Option<f64>,
) -> Option<Change> {
    if let (Some(x), Some(y)) = (old, new) {
        let same = len.round(x) == len.round(y) || (x - y).abs() <= RELATIVE * x.abs().max(y.abs());
        if same {
            return None;
        }
    } else if old.is_none() && new.is_none() {
        return None;
    }
    let (old, new) = (old.map(|x| len.round(x)), new.map(|y| len.round(y)));
    let delta = old.zip(new).map(|(x, y)| len.round(y - x));
    let relative = old
        .zip(delta)
        .filter(|(x, _)| *x != 0.0)
        .map(|(x, d)| round_relative(d / x));
    Some(Change::PartChanged {
        part: part.name.clone(),
        fault: network.fault_name(part.fault).to_string(),
        quantity,
        old,
        new,
        delta,
        relative,
    })
}

/// A relative change kept to the digits that [`RELATIVE`] resolves.
fn round_relative(r: f64) -> f64 {
    crate::emit::manifest::Rounder::new(RELATIVE).round(r)
}
