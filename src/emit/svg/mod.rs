//! Profile drawings as SVG: one file per profile, the network cut by the
//! profile's plane (see [`crate::geometry::section`]).
//!
//! The drawing, the same bytes for the same network and profile:
//!
//! - **real units**: `width`/`height` in mm and a viewBox in mm, at a scale
//!   1:N of the model's units (`m`, or `ft`). By default N is the smallest
//!   "nice" scale (1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten)
//!   at which the frame is at most [`DEFAULT_WIDTH_MM`] wide; [`SvgOptions::scale`]
//!   sets N. Vertical sections are not exaggerated.
//! - **the frame** is the model's bounds: x by y for a plan (north, +y, up),
//!   distance 0..length along the line by the bounds' z range for a vertical
//!   section (elevation up, `from` on the left). Coordinate ticks at round
//!   steps in model units are labelled on the left and bottom edges.
//! - **each part's section**, in the network's order: for a body (thickness
//!   above 0) one `<path class="body">` per polygon (outer ring and holes,
//!   `fill-rule="evenodd"`) filled with the fault's colour and stroked darker;
//!   for an open surface one `<path class="trace">` per polyline, stroked in
//!   the fault's colour. Every element of a fault carries `data-fault` (and,
//!   for the section's paths, `data-part`), one element per line, so a change
//!   of one fault changes only its own lines.
//! - **one label per fault** that the profile cuts, beside its longest piece:
//!   greedy placement in construction order over candidate positions along the
//!   piece, keeping to the frame and off the labels already placed (bounding
//!   boxes from a conservative estimate of the text's width) and, among those,
//!   crossing the fewest section lines and covering the least of the fills;
//!   positions farther out, joined to the trace by a leader line, cost more.
//!   A fault with no free position gets no label in the drawing (the legend
//!   still names it). Since labels make way for each other and for the
//!   sections, moving one fault can move a neighbour's label, and nothing
//!   else of the neighbour.
//! - **the legend** lists every fault of `network.order`, so that all profiles
//!   of a network share it: a swatch in the fault's colour (a line for an open
//!   surface) and its name; faults this profile does not cut are listed in
//!   grey with a hollow swatch.
//! - a **title** (the profile's name) and a line saying the plane (elevation,
//!   or the line's ends, length and grid azimuth), the scale, the model's name
//!   and CRS; a **scale bar**; a **north arrow** (grid north, +y) on plans.
//!
//! Section coordinates are rounded to the model tolerance, then to 0.01 mm on
//! paper; attributes are written in a fixed order and text is escaped.
//! Fonts: `font-family="sans-serif"`, nothing external.
//!
//! The modules: [`layout`] (scale, frame, ticks, sections on paper),
//! [`labels`] (label placement), [`legend`], and [`writing`] (numbers, text
//! and one function per group of elements).

mod labels;
mod layout;
mod legend;
mod writing;

use crate::construct::network::Network;
use crate::geometry::section::{ProfileSpec, Section};
use crate::model::{FaultId, PerFault};

pub use labels::text_width;
pub use layout::{default_scale, mm_per_unit};

/// Default largest width of the frame on paper.
pub const DEFAULT_WIDTH_MM: f64 = 250.0;

/// How to draw a profile.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// The scale 1:N; `None` picks a nice one from `width_mm`.
    pub scale: Option<f64>,
    /// Largest frame width on paper, in mm, when `scale` is `None`.
    pub width_mm: f64,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions {
            scale: None,
            width_mm: DEFAULT_WIDTH_MM,
        }
    }
}

/// One SVG drawing of `profile` through `network`.
pub fn profile_svg(network: &Network, profile: &ProfileSpec, options: &SvgOptions) -> String {
    let sections = super::part_sections(network, &profile.kind);
    profile_svg_of(network, profile, &sections, options)
}

/// [`profile_svg`] from sections already computed, one per part in part order
/// ([`super::part_sections`]).
pub fn profile_svg_of(
    network: &Network,
    profile: &ProfileSpec,
    sections: &[Section],
    options: &SvgOptions,
) -> String {
    let page = layout::Page::new(&network.info, profile.kind, options);
    let parts = layout::paper_parts(sections, &page.view);
    let faults = faults(network);
    let names: Vec<&str> = faults.iter().map(|&f| network.fault_name(f)).collect();
    let labels = labels::place_labels(network, &faults, &parts, &page.frame);
    let legend = legend::Legend::new(&page, &names);
    let below = page.frame.y1 + 24.0;
    let width = layout::round2(legend.x + legend.width + layout::MARGIN);
    let height = layout::round2(below.max(legend.bottom) + layout::MARGIN);

    let mut s = String::new();
    writing::header(&mut s, &page, &profile.name, width, height);
    writing::sections(&mut s, network, &parts);
    writing::frame(&mut s, &page);
    writing::axes(&mut s, &page);
    writing::labels(&mut s, &labels);
    writing::scale_bar(&mut s, &page);
    if page.is_plan() {
        writing::north_arrow(&mut s, &page, legend.x);
    }
    legend.write(&mut s, network, &faults, &parts);
    writing::title(&mut s, &page, &profile.name, &network.info);
    s.push_str("</svg>\n");
    s
}

/// The faults: the construction order, then any the order does not name.
fn faults(network: &Network) -> Vec<FaultId> {
    let mut faults = network.order.clone();
    let mut listed = PerFault::filled(network.faults.len(), false);
    for &f in &faults {
        listed[f] = true;
    }
    for p in &network.parts {
        if !listed[p.fault] {
            listed[p.fault] = true;
            faults.push(p.fault);
        }
    }
    faults
}
