//! The legend in the right column: a swatch in the fault's colour (a line for
//! an open surface) and its name, one row per fault in construction order;
//! faults this profile does not cut are listed in grey with a hollow swatch.

use std::fmt::Write;

use super::labels::text_width;
use super::layout::{round2, Page, PaperPart, FONT_LEGEND};
use super::writing::{darker, esc, hex, num};
use crate::construct::network::Network;
use crate::model::FaultId;

/// Where the legend sits and how much room it takes.
pub(super) struct Legend {
    /// Left edge of the right column (the north arrow's too).
    pub x: f64,
    pub width: f64,
    pub top: f64,
    pub bottom: f64,
}

impl Legend {
    /// The legend of `faults` to the right of the page's frame, below the
    /// north arrow on a plan.
    pub fn new(page: &Page, faults: &[&str]) -> Legend {
        let x = round2(page.frame.x1 + 10.0);
        let width = faults
            .iter()
            .map(|f| 8.0 + text_width(f, FONT_LEGEND))
            .fold(text_width("Faults", FONT_LEGEND + 0.5), f64::max);
        let top = page.oy + if page.is_plan() { 20.0 } else { 0.0 };
        let bottom = top + 7.0 + 5.0 * faults.len() as f64;
        Legend {
            x,
            width,
            top,
            bottom,
        }
    }

    /// Writes the legend's group.
    pub fn write(
        &self,
        w: &mut String,
        network: &Network,
        faults: &[FaultId],
        parts: &[PaperPart],
    ) {
        let rx = self.x;
        let _ = writeln!(w, r#"<g class="legend" font-size="{}">"#, num(FONT_LEGEND));
        let _ = writeln!(
            w,
            r##"<text x="{}" y="{}" font-size="{}" font-weight="bold" fill="#000000">Faults</text>"##,
            num(rx),
            num(self.top + 3.5),
            num(FONT_LEGEND + 0.5)
        );
        for (i, &fault) in faults.iter().enumerate() {
            let y = self.top + 7.0 + 5.0 * i as f64;
            let of_fault: Vec<usize> = (0..network.parts.len())
                .filter(|&p| network.parts[p].fault == fault)
                .collect();
            let color = of_fault
                .first()
                .map(|&p| network.parts[p].color)
                .unwrap_or([0.6; 3]);
            let present = of_fault.iter().any(|&p| parts[p].is_drawn());
            let surface =
                !of_fault.is_empty() && of_fault.iter().all(|&p| network.parts[p].thickness <= 0.0);
            let fe = esc(network.fault_name(fault));
            if surface {
                let stroke = if present {
                    hex(color)
                } else {
                    "#aaaaaa".to_string()
                };
                let _ = writeln!(
                    w,
                    r#"<path data-fault="{fe}" fill="none" stroke="{stroke}" stroke-width="0.6" stroke-linecap="round" d="M{} {}H{}"/>"#,
                    num(rx),
                    num(y + 1.5),
                    num(rx + 5.0)
                );
            } else if present {
                let _ = writeln!(
                    w,
                    r#"<rect data-fault="{fe}" x="{}" y="{}" width="5" height="3" fill="{}" stroke="{}" stroke-width="0.25"/>"#,
                    num(rx),
                    num(y),
                    hex(color),
                    hex(darker(color, 0.6))
                );
            } else {
                let _ = writeln!(
                    w,
                    r##"<rect data-fault="{fe}" x="{}" y="{}" width="5" height="3" fill="none" stroke="#aaaaaa" stroke-width="0.25"/>"##,
                    num(rx),
                    num(y)
                );
            }
            let _ = writeln!(
                w,
                r#"<text data-fault="{fe}" x="{}" y="{}" fill="{}">{fe}</text>"#,
                num(rx + 7.0),
                num(y + 2.6),
                if present { "#000000" } else { "#999999" }
            );
        }
        let _ = writeln!(w, "</g>");
    }
}
