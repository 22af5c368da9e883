//! `resolution 250 m;`: a sample spacing instead of a count, so that a 5 km
//! fault and a 55 km fault are sampled alike.
//!
//! The counts are chosen here, at lowering, from the fault's net, so that
//! the sample cap (E0305), the range check (E0304) and the memory budget
//! (E0313) see them before anything is built. The length along u is the
//! longest of the net's polylines along u (one per column), likewise along
//! v: for `through` grids these are the observed points, on the surface; for
//! a control net (given or fitted) the control polygon, which is a little
//! longer than its surface, so the spacing built is at most the one asked.

use super::lower::Cx;
use super::{Frame, Grid, SampleSpacing, MAX_COORDINATE, RESOLUTION_RANGE};
use crate::diag::{codes, Diagnostic, Span};
use crate::syntax::ast;

/// Relative slack when dividing a length by the spacing, so that a length
/// that is a whole number of spacings up to rounding gets no extra sample.
const DIVISION_SLACK: f64 = 1e-9;

/// The longest polyline of the net along u (down its columns) and along v
/// (along its rows).
pub fn lengths(grid: &Grid) -> (f64, f64) {
    let (rows, cols) = (grid.rows, grid.cols);
    if grid.points.len() != rows * cols {
        return (0.0, 0.0);
    }
    let at = |i: usize, j: usize| grid.points[i * cols + j];
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let along_u = (0..cols)
        .map(|j| (1..rows).map(|i| dist(at(i - 1, j), at(i, j))).sum::<f64>())
        .fold(0.0, f64::max);
    let along_v = (0..rows)
        .map(|i| (1..cols).map(|j| dist(at(i, j - 1), at(i, j))).sum::<f64>())
        .fold(0.0, f64::max);
    (along_u, along_v)
}

/// Samples along one length at `spacing`: the intervals rounded up, plus
/// one, at least 2. Not capped: the caller checks the range.
pub fn count(length: f64, spacing: f64) -> u64 {
    let intervals = (length / spacing * (1.0 - DIVISION_SLACK)).ceil();
    // Far above the range, so a message can say how many it would be.
    (intervals.clamp(1.0, 1e15) as u64 + 1).max(*RESOLUTION_RANGE.start())
}

/// The counts along u and v for `lengths` at `spacing`, uncapped.
pub fn counts(lengths: (f64, f64), spacing: f64) -> (u64, u64) {
    (count(lengths.0, spacing), count(lengths.1, spacing))
}

/// The finest spacing that keeps both counts within the range: the longer
/// length over the largest number of intervals, rounded up to three
/// significant digits.
pub fn finest(lengths: (f64, f64)) -> f64 {
    let intervals = (*RESOLUTION_RANGE.end() - 1) as f64;
    round_up(lengths.0.max(lengths.1) / intervals)
}

/// `x` rounded up to three significant digits (a spacing to write).
pub fn round_up(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(x.log10().floor() as i32 - 2);
    let up = (x / scale * (1.0 - DIVISION_SLACK)).ceil() * scale;
    // Printed with the digits that matter (0.30000000000000004 -> 0.3).
    format!("{up:.6e}").parse().unwrap_or(up)
}

impl Cx {
    /// A spacing as written: positive, finite, at most [`MAX_COORDINATE`],
    /// in the model's units. `None` after an error.
    pub(super) fn spacing(&mut self, s: &ast::Spacing, frame: &Frame) -> Option<f64> {
        let v = self.number(&s.value);
        let units = frame.units.symbol();
        if s.unit.name != units {
            self.push(
                Diagnostic::error(
                    codes::SPACING_UNITS,
                    format!(
                        "the spacing is in `{}`, the model in `{units}`",
                        s.unit.name
                    ),
                )
                .primary(s.unit.span, format!("the model's units are `{units}`"))
                .with_note("a spacing is in the model's units, like every length of the file")
                .with_help(format!(
                    "write `resolution {} {units};`",
                    convert(v, &s.unit.name, units)
                )),
            );
            return None;
        }
        if v > 0.0 && v <= MAX_COORDINATE {
            return Some(v);
        }
        if s.value.value.is_finite() {
            self.push(
                Diagnostic::error(codes::RESOLUTION_RANGE, "sample spacing out of range")
                    .primary(
                        s.value.span,
                        format!("a spacing must be above 0 and at most {MAX_COORDINATE:e}"),
                    )
                    .with_note(format!("found `{}`", s.value.text)),
            );
        }
        None
    }

    /// A fault's counts from `spacing`; an error at `at` (the statement that
    /// set the spacing) when a count exceeds the range, and the counts
    /// capped to it so that lowering goes on.
    pub(super) fn spaced(
        &mut self,
        fault: &str,
        grid: &Grid,
        spacing: f64,
        at: Span,
        units: &str,
    ) -> ((u32, u32), SampleSpacing) {
        let lengths = lengths(grid);
        let (u, v) = counts(lengths, spacing);
        let max = *RESOLUTION_RANGE.end();
        if u > max || v > max {
            let (n, dir, length) = if u >= v {
                (u, "u", lengths.0)
            } else {
                (v, "v", lengths.1)
            };
            self.push(
                Diagnostic::error(codes::RESOLUTION_RANGE, "sample spacing too fine")
                    .primary(
                        at,
                        format!("fault `{fault}` would get {n} samples along {dir}"),
                    )
                    .with_note(format!(
                        "fault `{fault}` is {} {units} long along {dir}; at most {max} samples per direction",
                        round_up(length)
                    ))
                    .with_help(format!(
                        "`resolution {} {units};` or coarser fits in fault `{fault}`",
                        finest(lengths),
                    )),
            );
        }
        let cap = |n: u64| n.min(max) as u32;
        ((cap(u), cap(v)), SampleSpacing { spacing, lengths })
    }
}

/// `v` in `from` expressed in `to` (metres and feet), three significant digits.
fn convert(v: f64, from: &str, to: &str) -> f64 {
    const FOOT: f64 = 0.3048;
    match (from, to) {
        ("m", "ft") => round_up(v / FOOT),
        ("ft", "m") => round_up(v * FOOT),
        _ => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_whole_number_of_spacings_gets_no_extra_sample() {
        assert_eq!(count(1000.0, 250.0), 5);
        assert_eq!(count(1000.0 * (1.0 + 1e-12), 250.0), 5);
        assert_eq!(count(1001.0, 250.0), 6);
        assert_eq!(count(0.0, 250.0), 2);
        assert_eq!(count(10.0, 250.0), 2);
    }

    #[test]
    fn finest_spacing_keeps_the_count_in_range() {
        let lengths = (55_000.0, 12_000.0);
        let s = finest(lengths);
        let (u, v) = counts(lengths, s);
        assert!(u <= *RESOLUTION_RANGE.end() && v <= u, "{u} x {v} at {s}");
        assert!(counts(lengths, s * 0.99).0 > *RESOLUTION_RANGE.end() - 50);
        assert_eq!(round_up(0.30000000000000004), 0.3);
        assert_eq!(round_up(13.431), 13.5);
    }
}
