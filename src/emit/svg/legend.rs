//! The legend in the right column: a swatch in the fault's colour (a line for
//! an open surface), its name and its label (in grey), one row per fault the profile shows, in
//! construction order; in columns when one would be taller than the drawing.

use std::fmt::Write;

use super::labels::text_width;
use super::layout::{round2, Page, PaperPart, FONT_LEGEND};
use super::writing::{darker, esc, hex, num};
use super::{Source, SourceFault};

/// Where the legend sits and how much room it takes.
pub(super) struct Legend {
    /// Left edge of the right column (the north arrow's too).
    pub x: f64,
    pub width: f64,
    pub top: f64,
    pub bottom: f64,
    /// The faults listed: those the profile shows, in construction order.
    shown: Vec<usize>,
    /// Rows per column, and the width of a column.
    rows: usize,
    column: f64,
}

/// Between a fault's name and its label in a row.
const LABEL_GAP: &str = " – ";

/// A row's text: the fault's name, then its label if it has one.
fn row_text(fault: &SourceFault) -> String {
    match fault.label {
        Some(label) => format!("{}{LABEL_GAP}{label}", fault.name),
        None => fault.name.to_string(),
    }
}

/// Height of a row and gap between columns, in mm.
const ROW: f64 = 5.0;
const GAP: f64 = 4.0;

impl Legend {
    /// The legend of the faults that `parts` shows, to the right of the
    /// page's frame (below the north arrow on a plan), in as many columns as
    /// it takes to stay within the drawing's height.
    pub fn new(page: &Page, source: &Source, parts: &[PaperPart]) -> Legend {
        let shown: Vec<usize> = (0..source.faults.len())
            .filter(|&f| source.faults[f].parts.iter().any(|&p| parts[p].is_drawn()))
            .collect();
        let x = round2(page.frame.x1 + 10.0);
        let column = shown
            .iter()
            .map(|&f| 8.0 + text_width(&row_text(&source.faults[f]), FONT_LEGEND))
            .fold(text_width("Faults", FONT_LEGEND + 0.5), f64::max);
        let top = page.oy + if page.is_plan() { 20.0 } else { 0.0 };
        // The drawing ends below the scale bar.
        let room = page.frame.y1 + 24.0 - top - 7.0;
        let rows = ((room / ROW).floor() as usize).clamp(1, shown.len().max(1));
        let columns = shown.len().div_ceil(rows).max(1);
        let width = columns as f64 * column + (columns - 1) as f64 * GAP;
        let bottom = top + 7.0 + ROW * shown.len().min(rows) as f64;
        Legend {
            x,
            width,
            top,
            bottom,
            shown,
            rows,
            column,
        }
    }

    /// Writes the legend's group.
    pub fn write(&self, w: &mut String, source: &Source) {
        let rx = self.x;
        let _ = writeln!(w, r#"<g class="legend" font-size="{}">"#, num(FONT_LEGEND));
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" font-size="{}" font-weight="bold" fill="#000000">Faults</text>"##,
            num(rx),
            num(self.top + 3.5),
            num(FONT_LEGEND + 0.5)
        );
        for (i, &f) in self.shown.iter().enumerate() {
            let fault = &source.faults[f];
            let rx = self.x + (i / self.rows) as f64 * (self.column + GAP);
            let y = self.top + 7.0 + ROW * (i % self.rows) as f64;
            let of_fault = &fault.parts;
            let color = of_fault
                .first()
                .map(|&p| source.parts[p].color)
                .unwrap_or([0.6; 3]);
            let surface = !of_fault.is_empty() && of_fault.iter().all(|&p| !source.parts[p].body);
            let fe = esc(fault.name);
            if surface {
                let _ = writeln!(
                    w,
                    r#"<path data-fault="{fe}" fill="none" stroke="{}" stroke-width="0.6" stroke-linecap="round" d="M{} {}H{}"/>"#,
                    hex(color),
                    num(rx),
                    num(y + 1.5),
                    num(rx + 5.0)
                );
            } else {
                let _ = writeln!(
                    w,
                    r#"<rect data-fault="{fe}" x="{}" y="{}" width="5" height="3" fill="{}" stroke="{}" stroke-width="0.25"/>"#,
                    num(rx),
                    num(y),
                    hex(color),
                    hex(darker(color, 0.6))
                );
            }
            let label = fault.label.map_or_else(String::new, |l| {
                format!(r##"<tspan fill="#555555">{LABEL_GAP}{}</tspan>"##, esc(l))
            });
            let _ = writeln!(
                w,
                r##"<text data-fault="{fe}" x="{}" y="{}" fill="#000000">{fe}{label}</text>"##,
                num(rx + 7.0),
                num(y + 2.6)
            );
        }
        let _ = writeln!(w, "</g>");
    }
}
