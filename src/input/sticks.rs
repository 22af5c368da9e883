//! Fault sticks as interpreters export them: `x y z` rows, a new stick at
//! each blank line, or a CSV with a `stick` column (and optionally `fault`
//! with `select`). A stick is a polyline on one seismic line; for the fit its
//! vertices are picks like any other.

use super::points::read_rows;
use super::{DataError, PointSet};
use crate::diag::codes;

/// Reads sticks; every stick needs two points, and a surface two sticks
/// (one stick is a line, not a surface).
pub fn read(text: &str, select: Option<&str>) -> Result<PointSet, DataError> {
    let rows = read_rows(text, select)?;
    let mut counts = std::collections::BTreeMap::new();
    for g in &rows.groups {
        *counts.entry(g.as_str()).or_insert(0usize) += 1;
    }
    if let Some((name, _)) = counts.iter().find(|(_, &n)| n < 2) {
        let at = rows.groups.iter().position(|g| g == name).unwrap_or(0);
        let line = rows.set.lines.get(at).copied().unwrap_or(0);
        return Err(DataError {
            code: codes::DATA_TOO_FEW,
            message: format!("stick `{name}` has one point; a stick needs two"),
            line,
            column: 1,
            row: text
                .split('\n')
                .nth(line.saturating_sub(1))
                .unwrap_or("")
                .trim_end_matches('\r')
                .to_string(),
        });
    }
    if counts.len() < 2 {
        return Err(DataError::whole(
            codes::DATA_TOO_FEW,
            format!("{} stick; a surface needs at least two", counts.len()),
        ));
    }
    Ok(rows.set)
}
