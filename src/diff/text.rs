//! The diff as text: one line per change, subject first.

use std::fmt;

use super::{Change, Diff, Value};

/// How many names of an order a line shows from where it first differs.
const ORDER_WINDOW: usize = 5;

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::None => f.write_str("none"),
            Value::Number(x) => write!(f, "{x}"),
            Value::Point(p) => {
                let coords: Vec<String> = p.iter().map(|c| c.to_string()).collect();
                write!(f, "({})", coords.join(", "))
            }
            Value::Pair([u, v]) => write!(f, "{u} x {v}"),
            Value::Numbers(xs) => {
                let xs: Vec<String> = xs.iter().map(|x| x.to_string()).collect();
                f.write_str(&xs.join(" "))
            }
            Value::Word(w) => f.write_str(w),
            Value::Text(s) => write!(f, "\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")),
            Value::Box([lo, hi]) => write!(
                f,
                "{} to {}",
                Value::Point(lo.to_vec()),
                Value::Point(hi.to_vec())
            ),
        }
    }
}

pub(super) fn render(diff: &Diff) -> String {
    if diff.changes.is_empty() {
        return "no changes\n".into();
    }
    let mut out = String::new();
    for c in &diff.changes {
        out.push_str(&line(c, &diff.units));
        out.push('\n');
    }
    out
}

fn point(p: &[f64; 3]) -> Value {
    Value::Point(p.to_vec())
}

fn line(c: &Change, units: &str) -> String {
    match c {
        Change::Model { property, old, new } => format!("model: {property} {old} -> {new}"),
        Change::FaultAdded { fault } => format!("fault {fault}: added"),
        Change::FaultRemoved { fault } => format!("fault {fault}: removed"),
        Change::NetKind { fault, old, new } => {
            format!("fault {fault}: surface given by `{new}` instead of `{old}`")
        }
        Change::NetShape {
            fault,
            net,
            old,
            new,
        } => format!(
            "fault {fault}: `{net}` net changed shape, {} x {} -> {} x {} points",
            old[0], old[1], new[0], new[1]
        ),
        Change::FaultMoved {
            fault,
            net,
            row,
            point: k,
            distance,
            old,
            new,
            moved,
        } => format!(
            "fault {fault}: moved {distance} {units} at `{net}` row {row} point {k}, {} -> {}{}",
            point(old),
            point(new),
            of(*moved, "point", "moved")
        ),
        Change::Weights {
            fault,
            net,
            row,
            point: k,
            old,
            new,
            changed,
        } => format!(
            "fault {fault}: weight {old} -> {new} at `{net}` row {row} point {k}{}",
            of(*changed, "weight", "changed")
        ),
        Change::FaultProperty {
            fault,
            property,
            old,
            new,
        } => format!("fault {fault}: {property} {old} -> {new}"),
        Change::RelationAdded {
            younger,
            older,
            kind,
            mode,
            slip,
        } => format!(
            "relation {}: added",
            statement(younger, kind, older, *mode, slip)
        ),
        Change::RelationRemoved {
            younger,
            older,
            kind,
            mode,
            slip,
        } => format!(
            "relation {}: removed",
            statement(younger, kind, older, *mode, slip)
        ),
        Change::RelationChanged {
            younger,
            older,
            property,
            old,
            new,
        } => match *property {
            "kind" => format!("relation {old}: now {new}"),
            _ => format!("relation {younger} cuts {older}: {property} {old} -> {new}"),
        },
        Change::OrderChanged { position, old, new } => format!(
            "order: differs from position {position}: {} (was {})",
            window(new, *position),
            window(old, *position)
        ),
        Change::ProfileAdded { profile, plane } => format!("profile {profile}: added ({plane})"),
        Change::ProfileRemoved { profile, plane } => {
            format!("profile {profile}: removed ({plane})")
        }
        Change::ProfileChanged { profile, old, new } => {
            format!("profile {profile}: {old} -> {new}")
        }
        Change::ExcavationAdded {
            excavation,
            kind,
            shape,
        } => format!("{} {excavation}: added ({shape})", keyword(kind)),
        Change::ExcavationRemoved {
            excavation,
            kind,
            shape,
        } => format!("{} {excavation}: removed ({shape})", keyword(kind)),
        Change::ExcavationChanged {
            excavation,
            kind,
            property,
            old,
            new,
        } => {
            let subject = format!("{} {excavation}", keyword(kind));
            match *property {
                "kind" => format!("{subject}: now a {new} (was a {old})"),
                // The values name themselves (`box ...`, `axis of ...`).
                "box" | "axis" => format!("{subject}: {old} -> {new}"),
                _ => format!("{subject}: {property} {old} -> {new}"),
            }
        }
        Change::ExcavationMoved {
            excavation,
            point: k,
            distance,
            old,
            new,
            moved,
        } => format!(
            "tunnel {excavation}: moved {distance} {units} at axis point {k}, {} -> {}{}",
            point(old),
            point(new),
            of(*moved, "point", "moved")
        ),
        Change::CrossingAdded {
            excavation,
            part,
            chainage,
            apparent_width,
            area,
            ..
        } => format!(
            "crossing of {excavation} and {part}: added at chainage {chainage} {units} ({})",
            crossing(*apparent_width, *area, units)
        ),
        Change::CrossingRemoved {
            excavation,
            part,
            chainage,
            apparent_width,
            area,
            ..
        } => format!(
            "crossing of {excavation} and {part}: removed, was at chainage {chainage} {units} ({})",
            crossing(*apparent_width, *area, units)
        ),
        Change::CrossingChanged {
            excavation,
            part,
            quantity,
            old,
            new,
            delta,
            ..
        } => {
            let unit = match *quantity {
                "area" => squared(units),
                _ => units.to_string(),
            };
            let value = |x: &Option<f64>| x.map_or("none".to_string(), |x| format!("{x} {unit}"));
            let mut s = format!(
                "crossing of {excavation} and {part}: {quantity} {} -> {}",
                value(old),
                value(new)
            );
            if let Some(d) = delta {
                let sign = if *d > 0.0 { "+" } else { "" };
                s.push_str(&format!(" ({sign}{d} {unit})"));
            }
            s
        }
        Change::PartAdded {
            part, area, volume, ..
        } => format!("part {part}: added ({})", measures(*area, *volume, units)),
        Change::PartRemoved {
            part, area, volume, ..
        } => format!("part {part}: removed ({})", measures(*area, *volume, units)),
        Change::PartChanged {
            part,
            quantity,
            old,
            new,
            delta,
            relative,
            ..
        } => {
            let unit = match *quantity {
                "volume" => cubed(units),
                _ => squared(units),
            };
            let value = |x: &Option<f64>| x.map_or("none".to_string(), |x| format!("{x} {unit}"));
            let mut s = format!("part {part}: {quantity} {} -> {}", value(old), value(new));
            if let Some(d) = delta {
                let sign = if *d > 0.0 { "+" } else { "" };
                s.push_str(&format!(" ({sign}{d} {unit}"));
                if let Some(r) = relative {
                    s.push_str(&format!(", {}", percent(*r)));
                }
                s.push(')');
            }
            s
        }
    }
}

/// The DSL's keyword for an excavation of this kind.
fn keyword(kind: &str) -> &'static str {
    match kind {
        "tunnel" => "tunnel",
        _ => "excavation",
    }
}

/// `apparent width 2.3 m, area 40 m²`, or `walls only, area 12 m²` where the
/// axis misses the zone.
fn crossing(apparent_width: Option<f64>, area: f64, units: &str) -> String {
    let area = format!("area {area} {}", squared(units));
    match apparent_width {
        Some(w) => format!("apparent width {w} {units}, {area}"),
        None => format!("walls only, {area}"),
    }
}

/// `; 3 of 20 points moved`, nothing when it was the only one.
fn of(count: usize, noun: &str, verb: &str) -> String {
    if count == 1 {
        String::new()
    } else {
        format!("; {count} {noun}s {verb}")
    }
}

/// A relation as the DSL writes it.
pub(super) fn statement(
    younger: &str,
    kind: &str,
    older: &str,
    mode: Option<&str>,
    slip: &Option<[f64; 3]>,
) -> String {
    let mut s = format!("{younger} {kind} {older}");
    if let Some(m) = mode {
        s.push(' ');
        s.push_str(m);
    }
    if let Some(p) = slip {
        s.push_str(&format!(" slip {}", point(p)));
    }
    s
}

/// Up to [`ORDER_WINDOW`] names from `position` (from 1) on.
fn window(order: &[String], position: usize) -> String {
    let rest = order.get(position - 1..).unwrap_or_default();
    if rest.is_empty() {
        return "the end".into();
    }
    let mut s = rest
        .iter()
        .take(ORDER_WINDOW)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ");
    if rest.len() > ORDER_WINDOW {
        s.push_str(", ...");
    }
    s
}

fn measures(area: f64, volume: Option<f64>, units: &str) -> String {
    let area = format!("area {area} {}", squared(units));
    match volume {
        Some(v) => format!("volume {v} {}, {area}", cubed(units)),
        None => area,
    }
}

fn squared(units: &str) -> String {
    format!("{units}²")
}

fn cubed(units: &str) -> String {
    format!("{units}³")
}

/// A relative change as a percentage with three significant digits.
fn percent(r: f64) -> String {
    let p = r * 100.0;
    if p == 0.0 {
        return "0%".into();
    }
    let magnitude = p.abs().log10().floor();
    let decimals = (2.0 - magnitude).clamp(0.0, 9.0) as usize;
    format!("{p:+.decimals$}%")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentages_keep_three_significant_digits() {
        assert_eq!(percent(0.25), "+25.0%");
        assert_eq!(percent(-0.000018046), "-0.00180%");
        assert_eq!(percent(1.5), "+150%");
        assert_eq!(percent(0.0), "0%");
    }

    #[test]
    fn an_order_window_shows_a_few_names_from_the_difference() {
        let order: Vec<String> = (1..=8).map(|i| format!("f{i}")).collect();
        assert_eq!(window(&order, 2), "f2, f3, f4, f5, f6, ...");
        assert_eq!(window(&order, 7), "f7, f8");
        assert_eq!(window(&order, 9), "the end");
    }

    #[test]
    fn values_read_as_the_dsl_writes_them() {
        assert_eq!(
            Value::Point(vec![1.5, -2.0, 0.0]).to_string(),
            "(1.5, -2, 0)"
        );
        assert_eq!(Value::Pair([3, 2]).to_string(), "3 x 2");
        assert_eq!(Value::Text("a \"b\"".into()).to_string(), r#""a \"b\"""#);
        assert_eq!(Value::None.to_string(), "none");
    }
}
