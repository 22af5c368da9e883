//! The checked models compared: frame, faults, construction order, profiles.

use super::{merge, ratio_differs, Change, Lengths, Value};
use crate::geometry::nurbs::clamped_uniform_knots;
use crate::model::{Fault, Frame, Grid, Model, Net, Profile, ProfileKind, Rgb};
use crate::Checked;

pub(super) fn changes(old: &Checked, new: &Checked) -> Vec<Change> {
    let (a, b) = (old.model(), new.model());
    let len = Lengths::new(a.frame.tolerance, b.frame.tolerance);
    let mut out = Vec::new();
    frame(&len, &a.frame, &b.frame, &mut out);
    let (colors_a, colors_b) = (colors(old), colors(new));
    merge(
        &a.faults,
        &b.faults,
        |x, y| x.name.cmp(&y.name),
        |fa, fb| match (fa, fb) {
            (Some(f), None) => out.push(Change::FaultRemoved {
                fault: f.name.clone(),
            }),
            (None, Some(f)) => out.push(Change::FaultAdded {
                fault: f.name.clone(),
            }),
            (Some(fa), Some(fb)) => {
                let side_a = Side {
                    fault: fa,
                    color: colors_a[index(a, fa)],
                    frame: &a.frame,
                };
                let side_b = Side {
                    fault: fb,
                    color: colors_b[index(b, fb)],
                    frame: &b.frame,
                };
                fault(&len, side_a, side_b, &mut out);
            }
            (None, None) => {}
        },
    );
    order(old, new, &mut out);
    profiles(&len, &a.profiles, &b.profiles, &mut out);
    super::excavations::changes(&len, &a.excavations, &b.excavations, &mut out);
    out
}

fn index(model: &Model, fault: &Fault) -> usize {
    model
        .fault_id(&fault.name)
        .expect("a fault of the model")
        .index()
}

/// Each fault's colour as built: its own, else the palette's by construction
/// rank (then `true`: it changes with the order).
fn colors(checked: &Checked) -> Vec<(Rgb, bool)> {
    let model = checked.model();
    let mut out = vec![(Rgb([0; 3]), false); model.faults.len()];
    for (rank, id) in checked.plan.order.iter().enumerate() {
        out[id.index()] = match model.fault(*id).color {
            Some(c) => (c, false),
            None => (Rgb::palette(rank), true),
        };
    }
    out
}

fn frame(len: &Lengths, a: &Frame, b: &Frame, out: &mut Vec<Change>) {
    let mut push = |property, old, new| out.push(Change::Model { property, old, new });
    let text = |s: &Option<String>| s.clone().map_or(Value::None, Value::Text);
    if a.name != b.name {
        push("name", text(&a.name), text(&b.name));
    }
    if a.units != b.units {
        push(
            "units",
            Value::Word(a.units.symbol().into()),
            Value::Word(b.units.symbol().into()),
        );
    }
    if a.crs != b.crs {
        push("crs", text(&a.crs), text(&b.crs));
    }
    let bounds_differ = match (&a.bounds, &b.bounds) {
        (Some(x), Some(y)) => {
            len.points_differ(&x.min, &y.min) || len.points_differ(&x.max, &y.max)
        }
        (x, y) => x.is_some() != y.is_some(),
    };
    if bounds_differ {
        let value = |f: &Frame| {
            f.bounds.map_or(Value::Word("default".into()), |x| {
                Value::Box([len.point(x.min), len.point(x.max)])
            })
        };
        push("bounds", value(a), value(b));
    }
    if a.resolution != b.resolution {
        push(
            "resolution",
            resolution(a.resolution),
            resolution(b.resolution),
        );
    }
    if ratio_differs(a.tolerance, b.tolerance) {
        push(
            "tolerance",
            Value::Number(a.tolerance),
            Value::Number(b.tolerance),
        );
    }
    // Without `origin` outputs are measured from the bounds' min corner.
    let origin = |f: &Frame| f.origin.or(f.bounds.map(|x| x.min));
    let origins_differ = match (origin(a), origin(b)) {
        (Some(x), Some(y)) => len.points_differ(&x, &y),
        (x, y) => x.is_some() != y.is_some(),
    };
    if origins_differ {
        let value = |f: &Frame| origin(f).map_or(Value::Word("default".into()), |p| len.value(&p));
        push("origin", value(a), value(b));
    }
}

/// A resolution or a degree, `u x v`.
fn pair((u, v): (usize, usize)) -> Value {
    Value::Pair([u, v])
}

fn resolution((u, v): (u32, u32)) -> Value {
    pair((u as usize, v as usize))
}

/// One fault and what it inherits from its model.
#[derive(Clone, Copy)]
struct Side<'a> {
    fault: &'a Fault,
    /// The colour as built, and whether it is the palette's.
    color: (Rgb, bool),
    frame: &'a Frame,
}

fn fault(len: &Lengths, a: Side, b: Side, out: &mut Vec<Change>) {
    let name = &a.fault.name;
    let (fa, fb) = (a.fault, b.fault);
    net(len, name, &fa.net, &fb.net, out);
    let mut push = |property, old, new| {
        out.push(Change::FaultProperty {
            fault: name.clone(),
            property,
            old,
            new,
        })
    };
    if let (
        Net::Control {
            grid: ga,
            knots_u: ua,
            knots_v: va,
        },
        Net::Control {
            grid: gb,
            knots_u: ub,
            knots_v: vb,
        },
    ) = (&fa.net, &fb.net)
    {
        let knots = [
            (
                "knots u",
                ua,
                ub,
                ga.rows,
                gb.rows,
                fa.degree.0,
                fb.degree.0,
            ),
            (
                "knots v",
                va,
                vb,
                ga.cols,
                gb.cols,
                fa.degree.1,
                fb.degree.1,
            ),
        ];
        for (property, ka, kb, na, nb, pa, pb) in knots {
            // Default knots follow the net and the degree, which are reported
            // on their own; compare knots only where one side gives them.
            if ka.is_none() && kb.is_none() {
                continue;
            }
            let ka = ka.clone().unwrap_or_else(|| clamped_uniform_knots(na, pa));
            let kb = kb.clone().unwrap_or_else(|| clamped_uniform_knots(nb, pb));
            let differ =
                ka.len() != kb.len() || ka.iter().zip(&kb).any(|(x, y)| ratio_differs(*x, *y));
            if differ {
                push(property, Value::Numbers(ka), Value::Numbers(kb));
            }
        }
    }
    if fa.degree != fb.degree {
        push("degree", pair(fa.degree), pair(fb.degree));
    }
    // A fault that takes the model's resolution on both sides changes with
    // it, and that is reported once, for the model.
    let inherited = fa.resolution == a.frame.resolution && fb.resolution == b.frame.resolution;
    if fa.resolution != fb.resolution && !inherited {
        push(
            "resolution",
            resolution(fa.resolution),
            resolution(fb.resolution),
        );
    }
    if len.differ(fa.thickness, fb.thickness) {
        push(
            "thickness",
            len.number(fa.thickness),
            len.number(fb.thickness),
        );
    }
    let (sa, sb) = (fa.slip.unwrap_or([0.0; 3]), fb.slip.unwrap_or([0.0; 3]));
    if len.points_differ(&sa, &sb) {
        push("slip", len.value(&sa), len.value(&sb));
    }
    if fa.label != fb.label {
        let text = |s: &Option<String>| s.clone().map_or(Value::None, Value::Text);
        push("label", text(&fa.label), text(&fb.label));
    }
    if a.color.0 != b.color.0 {
        let word = |(c, palette): (Rgb, bool)| {
            Value::Word(format!(
                "{}{}",
                c.hex(),
                if palette { " (palette)" } else { "" }
            ))
        };
        push("color", word(a.color), word(b.color));
    }
}

fn net_kind(net: &Net) -> &'static str {
    match net {
        Net::Control { .. } => "control",
        Net::Through { .. } => "through",
    }
}

/// The net's kind, shape, largest point move and weights.
fn net(len: &Lengths, name: &str, a: &Net, b: &Net, out: &mut Vec<Change>) {
    let (ka, kb) = (net_kind(a), net_kind(b));
    if ka != kb {
        out.push(Change::NetKind {
            fault: name.into(),
            old: ka,
            new: kb,
        });
        return;
    }
    let (ga, gb) = (a.grid(), b.grid());
    if (ga.rows, ga.cols) != (gb.rows, gb.cols) {
        out.push(Change::NetShape {
            fault: name.into(),
            net: ka,
            old: [ga.rows, ga.cols],
            new: [gb.rows, gb.cols],
        });
        return;
    }
    moved(len, name, ka, ga, gb, out);
    weights(name, ka, ga, gb, out);
}

fn moved(len: &Lengths, name: &str, net: &'static str, a: &Grid, b: &Grid, out: &mut Vec<Change>) {
    if let Some((k, d, count)) = len.largest_move(&a.points, &b.points) {
        out.push(Change::FaultMoved {
            fault: name.into(),
            net,
            row: k / a.cols + 1,
            point: k % a.cols + 1,
            distance: len.round(d),
            old: len.point(a.points[k]),
            new: len.point(b.points[k]),
            moved: count,
        });
    }
}

fn weights(name: &str, net: &'static str, a: &Grid, b: &Grid, out: &mut Vec<Change>) {
    let mut count = 0;
    let mut largest: Option<(usize, f64)> = None;
    for (k, (p, q)) in a.weights.iter().zip(&b.weights).enumerate() {
        let (p, q) = (p.unwrap_or(1.0), q.unwrap_or(1.0));
        if !ratio_differs(p, q) {
            continue;
        }
        count += 1;
        let d = (p - q).abs();
        if largest.is_none_or(|(_, m)| d > m) {
            largest = Some((k, d));
        }
    }
    if let Some((k, _)) = largest {
        out.push(Change::Weights {
            fault: name.into(),
            net,
            row: k / a.cols + 1,
            point: k % a.cols + 1,
            old: a.weights[k].unwrap_or(1.0),
            new: b.weights[k].unwrap_or(1.0),
            changed: count,
        });
    }
}

/// The construction orders, by name: where they first differ.
fn order(old: &Checked, new: &Checked, out: &mut Vec<Change>) {
    let names = |c: &Checked| -> Vec<String> {
        c.plan
            .order
            .iter()
            .map(|id| c.model().fault(*id).name.clone())
            .collect()
    };
    let (a, b) = (names(old), names(new));
    if a == b {
        return;
    }
    let first = a
        .iter()
        .zip(&b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    out.push(Change::OrderChanged {
        position: first + 1,
        old: a,
        new: b,
    });
}

fn profiles(len: &Lengths, a: &[Profile], b: &[Profile], out: &mut Vec<Change>) {
    merge(
        a,
        b,
        |x, y| x.name.cmp(&y.name),
        |pa, pb| match (pa, pb) {
            (Some(p), None) => out.push(Change::ProfileRemoved {
                profile: p.name.clone(),
                plane: plane(len, p),
            }),
            (None, Some(p)) => out.push(Change::ProfileAdded {
                profile: p.name.clone(),
                plane: plane(len, p),
            }),
            (Some(pa), Some(pb)) => {
                let differ = match (&pa.kind, &pb.kind) {
                    (ProfileKind::Elevation(x), ProfileKind::Elevation(y)) => len.differ(*x, *y),
                    (
                        ProfileKind::Section { from: f0, to: t0 },
                        ProfileKind::Section { from: f1, to: t1 },
                    ) => len.points_differ(f0, f1) || len.points_differ(t0, t1),
                    _ => true,
                } || pa.exaggeration != pb.exaggeration;
                if differ {
                    out.push(Change::ProfileChanged {
                        profile: pa.name.clone(),
                        old: plane(len, pa),
                        new: plane(len, pb),
                    });
                }
            }
            (None, None) => {}
        },
    );
}

/// The profile's plane as the DSL writes it (and the manifest shows it),
/// with its vertical exaggeration when there is one.
fn plane(len: &Lengths, p: &Profile) -> String {
    let plane = match &p.kind {
        ProfileKind::Elevation(z) => format!("elevation {}", len.round(*z)),
        ProfileKind::Section { from, to } => {
            format!("section {} to {}", len.value(from), len.value(to))
        }
    };
    if p.exaggeration == 1.0 {
        plane
    } else {
        format!("{plane}; exaggeration {}", p.exaggeration)
    }
}
