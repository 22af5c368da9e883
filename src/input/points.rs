//! Scattered picks: CSV with a header naming the columns (`x,y,z` and
//! optionally `w` or `weight`, `sigma`, `fault` to choose rows with
//! `select`, `stick` for sticks), or headerless whitespace or comma
//! separated `x y z` rows. `#` starts a comment line.

use super::{check_count, fields, lines, number, DataError, Line, PointSet};
use crate::diag::codes;
use crate::geometry::fit::Sample;

/// Where each known column sits in a row (0-based field index).
#[derive(Default)]
struct Columns {
    x: usize,
    y: usize,
    z: usize,
    w: Option<usize>,
    sigma: Option<usize>,
    fault: Option<usize>,
    stick: Option<usize>,
    count: usize,
}

/// A row's group for sticks: the `stick` column's value, or the number of
/// the blank-line separated block.
pub(crate) struct Rows {
    pub set: PointSet,
    pub groups: Vec<String>,
}

/// Reads picks; `select` keeps the rows whose `fault` column equals it.
pub fn read(text: &str, select: Option<&str>) -> Result<PointSet, DataError> {
    Ok(read_rows(text, select)?.set)
}

pub(crate) fn read_rows(text: &str, select: Option<&str>) -> Result<Rows, DataError> {
    let mut cols: Option<Columns> = None;
    let mut samples = Vec::new();
    let mut line_of = Vec::new();
    let mut groups = Vec::new();
    let mut block = 0usize;
    let mut in_block = false;
    let mut names = std::collections::BTreeSet::new();
    for line in lines(text) {
        let trimmed = line.text.trim();
        if trimmed.is_empty() {
            if in_block {
                block += 1;
                in_block = false;
            }
            continue;
        }
        if trimmed.starts_with('#') {
            continue;
        }
        let f = fields(line.text);
        let c = match &cols {
            Some(c) => c,
            None => {
                let is_header = f.iter().any(|(_, s)| s.parse::<f64>().is_err());
                let c = if is_header {
                    header(&f, &line)?
                } else {
                    headerless(&f, &line)?
                };
                let header_row = is_header;
                cols = Some(c);
                if header_row {
                    continue;
                }
                cols.as_ref().expect("just set")
            }
        };
        if f.len() != c.count {
            return Err(DataError::at(
                codes::DATA_MALFORMED,
                format!("{} fields, the header has {}", f.len(), c.count),
                &line,
                f.last().map_or(1, |l| l.0),
            ));
        }
        if let Some(k) = c.fault {
            names.insert(f[k].1.to_string());
            if select.is_some_and(|s| s != f[k].1) {
                continue;
            }
        }
        check_count(samples.len(), &line)?;
        samples.push(sample(&f, c, &line)?);
        line_of.push(line.number);
        in_block = true;
        groups.push(match c.stick {
            Some(k) => f[k].1.to_string(),
            None => format!("block {block}"),
        });
    }
    let cols =
        cols.ok_or_else(|| DataError::whole(codes::DATA_TOO_FEW, "the file holds no points"))?;
    check_select(&cols, select, &names)?;
    let distinct: std::collections::BTreeSet<&String> = groups.iter().collect();
    let set = PointSet {
        groups: distinct.len(),
        samples,
        name: select.map(str::to_string),
        lines: line_of,
        triangles: Vec::new(),
    };
    Ok(Rows { set, groups })
}

fn check_select(
    cols: &Columns,
    select: Option<&str>,
    names: &std::collections::BTreeSet<String>,
) -> Result<(), DataError> {
    match (cols.fault, select) {
        (None, Some(s)) => Err(DataError::whole(
            codes::DATA_SELECT,
            format!("`select \"{s}\"` but the file has no `fault` column"),
        )),
        (Some(_), None) if names.len() > 1 => Err(DataError::whole(
            codes::DATA_SELECT,
            format!(
                "the file holds {} faults ({}); choose one with `select`",
                names.len(),
                list(names)
            ),
        )),
        (Some(_), Some(s)) if !names.contains(s) => Err(DataError::whole(
            codes::DATA_SELECT,
            format!("no fault \"{s}\" in the file (it holds {})", list(names)),
        )),
        _ => Ok(()),
    }
}

fn list(names: &std::collections::BTreeSet<String>) -> String {
    let shown: Vec<&str> = names.iter().take(6).map(String::as_str).collect();
    let more = if names.len() > 6 { ", ..." } else { "" };
    format!("{}{more}", shown.join(", "))
}

fn header(f: &[(usize, &str)], line: &Line) -> Result<Columns, DataError> {
    let mut c = Columns {
        count: f.len(),
        ..Columns::default()
    };
    let (mut x, mut y, mut z) = (None, None, None);
    for (k, (col, name)) in f.iter().enumerate() {
        let slot = match name.to_ascii_lowercase().as_str() {
            "x" | "easting" => &mut x,
            "y" | "northing" => &mut y,
            "z" | "elevation" => &mut z,
            "w" | "weight" => &mut c.w,
            "sigma" => &mut c.sigma,
            "fault" | "fault_name" | "name" => &mut c.fault,
            "stick" | "stick_id" => &mut c.stick,
            _ => continue,
        };
        if slot.is_some() {
            return Err(DataError::at(
                codes::DATA_MALFORMED,
                format!("column `{name}` given twice"),
                line,
                *col,
            ));
        }
        *slot = Some(k);
    }
    match (x, y, z) {
        (Some(x), Some(y), Some(z)) => {
            c.x = x;
            c.y = y;
            c.z = z;
            Ok(c)
        }
        _ => Err(DataError::at(
            codes::DATA_MALFORMED,
            "the header needs columns `x`, `y` and `z`",
            line,
            1,
        )),
    }
}

fn headerless(f: &[(usize, &str)], line: &Line) -> Result<Columns, DataError> {
    if f.len() != 3 {
        return Err(DataError::at(
            codes::DATA_MALFORMED,
            format!("{} fields; rows without a header are `x y z`", f.len()),
            line,
            1,
        ));
    }
    Ok(Columns {
        x: 0,
        y: 1,
        z: 2,
        count: 3,
        ..Columns::default()
    })
}

fn sample(f: &[(usize, &str)], c: &Columns, line: &Line) -> Result<Sample, DataError> {
    let point = [
        number(f[c.x], line, "x")?,
        number(f[c.y], line, "y")?,
        number(f[c.z], line, "z")?,
    ];
    let weight = match c.w {
        Some(k) => {
            let w = number(f[k], line, "weight")?;
            let (lo, hi) = crate::geometry::fit::WEIGHT_RANGE;
            if !(lo..=hi).contains(&w) {
                return Err(DataError::at(
                    codes::DATA_VALUE,
                    format!("weight {w} is outside {lo} to {hi}"),
                    line,
                    f[k].0,
                ));
            }
            w
        }
        None => 1.0,
    };
    let sigma = match c.sigma {
        Some(k) => {
            let s = number(f[k], line, "sigma")?;
            if s <= 0.0 {
                return Err(DataError::at(
                    codes::DATA_VALUE,
                    format!("sigma {s} is not > 0"),
                    line,
                    f[k].0,
                ));
            }
            Some(s)
        }
        None => None,
    };
    Ok(Sample {
        point,
        weight,
        sigma,
    })
}
