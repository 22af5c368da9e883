//! `faultline where`: the model built in memory, then for each point its
//! fault block, the nearest fault and the distance to it, and the fault
//! zone it lies in ([`crate::query`]). Tab-separated columns with a header
//! for a human, one JSON object per point with `--message-format json`.

use std::io::Write;
use std::path::Path;

use super::commands::{check_file, read, within_budget, FAILED, OK, USAGE};
use super::report::Reporter;
use crate::construct::network::Network;
use crate::diag::{codes, Diagnostic, Span};
use crate::emit::manifest::Rounder;
use crate::query::{read_points, Answer, Locator, QueryPoint};

/// Runs `where`: the points from `coords` (x y z) or the file `points`.
pub(super) fn run(r: &Reporter, file: &Path, coords: &[String], points: Option<&Path>) -> u8 {
    let started = std::time::Instant::now();
    let queries = match points {
        Some(p) => match from_file(r, p) {
            Ok(q) => q,
            Err(code) => return code,
        },
        None => match from_arguments(coords) {
            Ok(q) => vec![q],
            Err(d) => {
                let source = coords.join(" ");
                r.diagnostics("command line", &source, std::slice::from_ref(&d));
                return USAGE;
            }
        },
    };
    let source = match read(r, file) {
        Ok(source) => source,
        Err(e) => return e.exit(r),
    };
    let name = file.display().to_string();
    let (checked, diags) = check_file(&source, file);
    r.diagnostics(&name, &source, &diags);
    let Some(checked) = checked else {
        r.summary(&diags);
        return FAILED;
    };
    if let Err(e) = within_budget(&checked, &source, None) {
        r.diagnostics(&name, &source, std::slice::from_ref(&e));
        r.summary(&[e]);
        return FAILED;
    }
    let built = match crate::construct::construct(&checked, &Default::default()) {
        Ok(b) => b,
        Err(errors) => {
            r.diagnostics(&name, &source, &errors);
            r.summary(&errors);
            return FAILED;
        }
    };
    r.diagnostics(&name, &source, &built.warnings);
    let locator = Locator::new(&built.network);
    let at: Vec<[f64; 3]> = queries.iter().map(|q| q.point).collect();
    let answers = locator.locate_all(&at);
    let text = if r.json() {
        json_lines(&built.network, &queries, &answers, points.is_some())
    } else {
        table(&built.network, &queries, &answers)
    };
    let mut out = std::io::stdout().lock();
    if out
        .write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .is_err()
    {
        return USAGE;
    }
    let secs = started.elapsed().as_secs_f64();
    let n = queries.len();
    let plural = if n == 1 { "" } else { "s" };
    r.progress(&format!("located {n} point{plural} in {name}, {secs:.2} s"));
    OK
}

/// One point from the command line: exactly three finite numbers (E0811).
fn from_arguments(coords: &[String]) -> Result<QueryPoint, Diagnostic> {
    let text = coords.join(" ");
    let whole = Span::new(0, text.len());
    if coords.len() != 3 {
        let d = Diagnostic::error(
            codes::QUERY_POINT,
            format!(
                "a point needs x, y and z: {} coordinate{} given",
                coords.len(),
                if coords.len() == 1 { "" } else { "s" }
            ),
        )
        .with_help("faultline where FILE X Y Z, or faultline where FILE --points picks.csv");
        return Err(if text.is_empty() {
            d
        } else {
            d.primary(whole, "these")
        });
    }
    let mut point = [0.0; 3];
    let mut at = 0;
    for (k, c) in coords.iter().enumerate() {
        let span = Span::new(at, at + c.len());
        at += c.len() + 1;
        match c.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= crate::model::MAX_COORDINATE => point[k] = v,
            _ => {
                return Err(Diagnostic::error(
                    codes::QUERY_POINT,
                    format!("`{c}` is not a finite coordinate within ±1e9"),
                )
                .primary(span, ["x", "y", "z"][k]))
            }
        }
    }
    Ok(QueryPoint {
        point,
        line: 0,
        id: None,
    })
}

/// The points of a file: I/O problems are usage errors (exit 2), a row
/// that does not read a located error in the file (exit 1).
fn from_file(r: &Reporter, path: &Path) -> Result<Vec<QueryPoint>, u8> {
    let name = path.display().to_string();
    let text = read(r, path).map_err(|e| e.exit(r))?;
    read_points(&text).map_err(|e| {
        let d = if e.line == 0 {
            Diagnostic::error(e.code, format!("{name}: {}", e.message))
        } else {
            let start = offset(&text, e.line, e.column);
            let end = text[start..]
                .find([',', ';', ' ', '\t', '\r', '\n'])
                .map_or(text.len(), |k| start + k);
            Diagnostic::error(e.code, e.message.clone()).primary(Span::new(start, end), "here")
        };
        r.diagnostics(&name, &text, std::slice::from_ref(&d));
        FAILED
    })
}

/// The byte offset of 1-based `line` and `column` in `text`.
fn offset(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1)).min(text.len())
}

/// The answers as names: block, nearest fault, its part, the distance
/// (rounded to the tolerance), the zone.
struct Named<'a> {
    block: &'a str,
    fault: Option<&'a str>,
    part: Option<&'a str>,
    distance: Option<f64>,
    zone: Option<&'a str>,
}

fn named<'a>(network: &'a Network, a: &Answer, r: &Rounder) -> Named<'a> {
    let part = |i: usize| &network.parts[i];
    Named {
        block: a
            .block
            .map_or("outside", |b| network.blocks.blocks[b].name.as_str()),
        fault: a.nearest.map(|(p, _)| network.fault_name(part(p).fault)),
        part: a.nearest.map(|(p, _)| part(p).name.as_str()),
        distance: a.nearest.map(|(_, d)| r.round(d)),
        zone: a.zone.map(|p| part(p).name.as_str()),
    }
}

fn table(network: &Network, queries: &[QueryPoint], answers: &[Answer]) -> String {
    let r = Rounder::new(network.info.tolerance);
    let ids = queries.iter().any(|q| q.id.is_some());
    let mut out = String::with_capacity(64 * (queries.len() + 1));
    if ids {
        out.push_str("id\t");
    }
    out.push_str("x\ty\tz\tblock\tnearest fault\tpart\tdistance\tzone\n");
    for (q, a) in queries.iter().zip(answers) {
        let n = named(network, a, &r);
        if ids {
            out.push_str(q.id.as_deref().unwrap_or(""));
            out.push('\t');
        }
        let [x, y, z] = q.point;
        let dash = |s: Option<&str>| s.unwrap_or("-").to_string();
        let distance = n.distance.map_or("-".to_string(), |d| d.to_string());
        out.push_str(&format!(
            "{x}\t{y}\t{z}\t{}\t{}\t{}\t{distance}\t{}\n",
            n.block,
            dash(n.fault),
            dash(n.part),
            dash(n.zone)
        ));
    }
    out
}

fn json_lines(
    network: &Network,
    queries: &[QueryPoint],
    answers: &[Answer],
    from_file: bool,
) -> String {
    let r = Rounder::new(network.info.tolerance);
    let mut out = String::with_capacity(160 * queries.len());
    for (q, a) in queries.iter().zip(answers) {
        let n = named(network, a, &r);
        let mut obj = serde_json::json!({
            "point": q.point,
            "block": a.block.map(|_| n.block),
            "nearest": n.fault.map(|f| serde_json::json!({
                "fault": f,
                "part": n.part,
                "distance": n.distance,
            })),
            "zone": n.zone,
        });
        if from_file {
            obj["line"] = q.line.into();
        }
        if let Some(id) = &q.id {
            obj["id"] = id.as_str().into();
        }
        out.push_str(&obj.to_string());
        out.push('\n');
    }
    out
}
