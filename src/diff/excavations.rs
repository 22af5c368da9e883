//! The excavations compared: caverns and tunnels of the two checked models
//! (matched by name), and, from the builds, where each meets each fault part
//! (the rows of `<stem>.crossings.csv`, matched by excavation and part).
//!
//! A cavern is shown as the DSL writes it (`box (x, y, z) size (l, w, h)
//! azimuth a`, recovered from its lowered two-point axis), a tunnel by its
//! axis and section, so that a review reads what was edited.

use super::{merge, Change, Lengths, Value, RELATIVE};
use crate::construct::Built;
use crate::emit::crossings::{crossings, meetings, Crossing};
use crate::geometry::excavation::Outline;
use crate::model::{Excavation, ExcavationKind, Rgb};

/// The colour of an excavation that gives none (`EXCAVATION_COLOR`).
const DEFAULT_COLOR: Rgb = Rgb([0x33, 0x33, 0x33]);

/// The model-level changes: excavations added, removed, changed.
pub(super) fn changes(len: &Lengths, a: &[Excavation], b: &[Excavation], out: &mut Vec<Change>) {
    merge(
        a,
        b,
        |x, y| x.name.cmp(&y.name),
        |ea, eb| match (ea, eb) {
            (Some(e), None) => out.push(Change::ExcavationRemoved {
                excavation: e.name.clone(),
                kind: e.kind.word(),
                shape: shape(len, e),
            }),
            (None, Some(e)) => out.push(Change::ExcavationAdded {
                excavation: e.name.clone(),
                kind: e.kind.word(),
                shape: shape(len, e),
            }),
            (Some(ea), Some(eb)) => changed(len, ea, eb, out),
            (None, None) => {}
        },
    );
}

/// A cavern's box or a tunnel's axis, then its section, as the DSL writes
/// them.
fn shape(len: &Lengths, e: &Excavation) -> String {
    match e.kind {
        ExcavationKind::Cavern => cavern_box(len, e),
        ExcavationKind::Tunnel => format!("{}; section {}", axis(len, e), section(len, &e.outline)),
    }
}

/// `box (x, y, z) size (l, w, h) azimuth a` of a cavern: its centre is the
/// middle of its axis, its length the axis's, its azimuth the axis's
/// direction (clockwise from north, 0 to 180 as a box reads the same both
/// ways).
fn cavern_box(len: &Lengths, e: &Excavation) -> String {
    let (p, q) = (e.axis[0], e.axis[e.axis.len() - 1]);
    let centre: [f64; 3] = std::array::from_fn(|k| (p[k] + q[k]) / 2.0);
    let length = super::distance(&p, &q);
    let (width, height) = e.outline.extent();
    let azimuth = (q[0] - p[0])
        .atan2(q[1] - p[1])
        .to_degrees()
        .rem_euclid(180.0);
    // Rounded to 1e-6 degree: a turn of that size moves a 10 km box end by
    // 0.2 mm, below any tolerance.
    let azimuth = (azimuth * 1e6).round() / 1e6 % 180.0;
    format!(
        "box {} size {} azimuth {azimuth}",
        len.value(&centre),
        len.value(&[length, width, height])
    )
}

/// `axis of N points, length L` of a tunnel.
fn axis(len: &Lengths, e: &Excavation) -> String {
    let length: f64 = e
        .axis
        .windows(2)
        .map(|w| super::distance(&w[0], &w[1]))
        .sum();
    format!(
        "axis of {} points, length {}",
        e.axis.len(),
        len.round(length)
    )
}

/// `horseshoe 8 x 9`, `rectangle 4 x 3`, `circle 7`.
fn section(len: &Lengths, o: &Outline) -> String {
    match *o {
        Outline::Circle { diameter } => format!("circle {}", len.round(diameter)),
        Outline::Horseshoe { width, height } => {
            format!("horseshoe {} x {}", len.round(width), len.round(height))
        }
        Outline::Rectangle { width, height } => {
            format!("rectangle {} x {}", len.round(width), len.round(height))
        }
    }
}

/// Whether two sections differ: another shape, or a size by more than the
/// tolerance.
fn sections_differ(len: &Lengths, a: &Outline, b: &Outline) -> bool {
    let same_shape = std::mem::discriminant(a) == std::mem::discriminant(b);
    let ((wa, ha), (wb, hb)) = (a.extent(), b.extent());
    !same_shape || len.differ(wa, wb) || len.differ(ha, hb)
}

/// One excavation in both models: its shape (a cavern's box, a tunnel's
/// axis: the largest point move, or its shape when the number of points
/// changed), section, label and colour.
fn changed(len: &Lengths, a: &Excavation, b: &Excavation, out: &mut Vec<Change>) {
    let mut push = |property, old, new| {
        out.push(Change::ExcavationChanged {
            excavation: b.name.clone(),
            kind: b.kind.word(),
            property,
            old,
            new,
        })
    };
    match (a.kind, b.kind) {
        (ExcavationKind::Cavern, ExcavationKind::Cavern) => {
            let (sa, sb) = (cavern_box(len, a), cavern_box(len, b));
            let moved = a.axis.len() != b.axis.len()
                || a.axis
                    .iter()
                    .zip(&b.axis)
                    .any(|(p, q)| len.points_differ(p, q))
                || sections_differ(len, &a.outline, &b.outline);
            if moved && sa != sb {
                push("box", Value::Word(sa), Value::Word(sb));
            }
        }
        (ExcavationKind::Tunnel, ExcavationKind::Tunnel) => {
            if a.axis.len() != b.axis.len() {
                push("axis", Value::Word(axis(len, a)), Value::Word(axis(len, b)));
            } else {
                axis_moved(len, a, b, out);
            }
            if sections_differ(len, &a.outline, &b.outline) {
                out.push(Change::ExcavationChanged {
                    excavation: b.name.clone(),
                    kind: b.kind.word(),
                    property: "section",
                    old: Value::Word(section(len, &a.outline)),
                    new: Value::Word(section(len, &b.outline)),
                });
            }
        }
        _ => push(
            "kind",
            Value::Word(format!("{} {}", a.kind.word(), shape(len, a))),
            Value::Word(format!("{} {}", b.kind.word(), shape(len, b))),
        ),
    }
    if a.label != b.label {
        let text = |s: &Option<String>| s.clone().map_or(Value::None, Value::Text);
        out.push(Change::ExcavationChanged {
            excavation: b.name.clone(),
            kind: b.kind.word(),
            property: "label",
            old: text(&a.label),
            new: text(&b.label),
        });
    }
    let color = |e: &Excavation| e.color.unwrap_or(DEFAULT_COLOR);
    if color(a) != color(b) {
        let word = |e: &Excavation| {
            let c = color(e).hex();
            Value::Word(if e.color.is_some() {
                c
            } else {
                format!("{c} (default)")
            })
        };
        out.push(Change::ExcavationChanged {
            excavation: b.name.clone(),
            kind: b.kind.word(),
            property: "color",
            old: word(a),
            new: word(b),
        });
    }
}

/// The largest move of a tunnel's axis point (of axes of as many points),
/// and how many moved.
fn axis_moved(len: &Lengths, a: &Excavation, b: &Excavation, out: &mut Vec<Change>) {
    if let Some((k, d, count)) = len.largest_move(&a.axis, &b.axis) {
        out.push(Change::ExcavationMoved {
            excavation: b.name.clone(),
            point: k + 1,
            distance: len.round(d),
            old: len.point(a.axis[k]),
            new: len.point(b.axis[k]),
            moved: count,
        });
    }
}

/// The build-level changes: crossings added, removed, or moved along the
/// axis, widened or narrowed, or covering more or less wall, matched by
/// excavation and part. Nothing is computed for builds without
/// excavations.
pub(super) fn crossing_changes(len: &Lengths, old: &Built, new: &Built, out: &mut Vec<Change>) {
    if old.network.excavations.is_empty() && new.network.excavations.is_empty() {
        return;
    }
    let rows = |b: &Built| {
        let mut rows = crossings(&b.network, &meetings(&b.network));
        rows.sort_by(|x, y| key(x).cmp(&key(y)));
        rows
    };
    let (a, b) = (rows(old), rows(new));
    merge(
        &a,
        &b,
        |x, y| key(x).cmp(&key(y)),
        |ca, cb| match (ca, cb) {
            (Some(c), None) => out.push(Change::CrossingRemoved {
                excavation: c.excavation.clone(),
                part: c.part.clone(),
                fault: c.fault.clone(),
                chainage: c.chainage,
                apparent_width: c.apparent_width,
                area: c.area,
            }),
            (None, Some(c)) => out.push(Change::CrossingAdded {
                excavation: c.excavation.clone(),
                part: c.part.clone(),
                fault: c.fault.clone(),
                chainage: c.chainage,
                apparent_width: c.apparent_width,
                area: c.area,
            }),
            (Some(ca), Some(cb)) => crossing_changed(len, ca, cb, out),
            (None, None) => {}
        },
    );
}

fn key(c: &Crossing) -> (&str, &str) {
    (&c.excavation, &c.part)
}

/// The chainage, apparent width and wall area of one crossing in both builds
/// (the rows are rounded to each model's tolerance already).
fn crossing_changed(len: &Lengths, a: &Crossing, b: &Crossing, out: &mut Vec<Change>) {
    let mut push = |quantity, old: Option<f64>, new: Option<f64>| {
        let delta = old.zip(new).map(|(x, y)| len.round(y - x));
        out.push(Change::CrossingChanged {
            excavation: b.excavation.clone(),
            part: b.part.clone(),
            fault: b.fault.clone(),
            quantity,
            old,
            new,
            delta,
        })
    };
    if len.differ(a.chainage, b.chainage) {
        push("chainage", Some(a.chainage), Some(b.chainage));
    }
    let widths_differ = match (a.apparent_width, b.apparent_width) {
        (Some(x), Some(y)) => len.differ(x, y),
        (x, y) => x.is_some() != y.is_some(),
    };
    if widths_differ {
        push("apparent width", a.apparent_width, b.apparent_width);
    }
    let same_area = len.round(a.area) == len.round(b.area)
        || (a.area - b.area).abs() <= RELATIVE * a.area.abs().max(b.area.abs());
    if !same_area {
        push("area", Some(a.area), Some(b.area));
    }
}
