//! Profile drawings as SVG: one file per profile, the network cut by the
//! profile's plane (see [`crate::geometry::section`]).
//!
//! The drawing, the same bytes for the same network and profile:
//!
//! - **real units**: `width`/`height` in mm and a viewBox in mm, at a scale
//!   1:N of the model's units (`m`, or `ft`). By default N is the smallest
//!   "nice" scale (1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten)
//!   at which the frame is at most [`DEFAULT_WIDTH_MM`] wide; [`SvgOptions::scale`]
//!   sets N. A vertical section's elevations are drawn `exaggeration` times
//!   larger (the profile's `exaggeration`, 1 by default): the subtitle, the
//!   scale text and the elevation axis's caption say so.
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
//!   crossing the fewest section lines (never more than ten) and covering the
//!   least of the fills; a label right beside its trace keeps 1.5 mm from the
//!   lines of other faults, so that at an intersection it does not sit beside
//!   the wrong band; positions farther out, joined to the trace by a leader
//!   line, cost more. A fault with no free position gets no label in the
//!   drawing (the legend still names it). Since labels make way for each other
//!   and for the sections, moving one fault can move a neighbour's label, and
//!   nothing else of the neighbour. Candidates, lines and fills are found
//!   through a grid over the paper, so the time grows about linearly with
//!   the faults a profile shows.
//! - **hanging-wall ticks**: where a fault cuts another, a short tick on its
//!   trace towards its hanging wall ([`ticks`]).
//! - **the legend** lists the faults the profile shows, in construction
//!   order: a swatch in the fault's colour (a line for an open surface), its
//!   name and, in grey, its label; when the list is longer than the drawing is tall, it continues
//!   in further columns.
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

mod grid;
mod labels;
mod layout;
mod legend;
mod openings;
mod ticks;
pub mod wallmap;
mod writing;

use std::collections::BTreeMap;

use crate::construct::network::{Applied, Network};
use crate::geometry::cut::Side;
use crate::geometry::section::{ProfileSpec, Section};
use crate::model::{FaultId, PerFault, Units};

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
    let source = Source::of(network);
    let page = layout::Page::new(&source, profile.kind, profile.exaggeration, options);
    let parts = layout::paper_parts(sections, &page.view);
    let labels = labels::place_labels(&source, &parts, &page.frame);
    let legend = legend::Legend::new(&page, &source, &parts);
    let openings = openings::openings(network, &profile.kind, &page.view);
    let below = page.frame.y1 + 24.0;
    let openings_top = legend.bottom + 4.0;
    let (mut right, mut bottom) = (legend.width, legend.bottom);
    if !openings.is_empty() {
        bottom = openings_top + 7.0 + 5.0 * openings.len() as f64;
        for o in &openings {
            right = right.max(7.0 + text_width(o.name, layout::FONT_LEGEND));
        }
        right = right.max(text_width("Excavations", 3.5));
    }
    let width = layout::round2(legend.x + right + layout::MARGIN);
    let height = layout::round2(below.max(bottom) + layout::MARGIN);

    let mut s = String::new();
    writing::header(&mut s, &page, &profile.name, width, height);
    writing::sections(&mut s, &source, &parts);
    ticks::write(&mut s, &ticks::hanging_wall_ticks(&source, &parts));
    openings::write(&mut s, &openings);
    writing::frame(&mut s, &page);
    writing::axes(&mut s, &page);
    writing::labels(&mut s, &labels);
    writing::scale_bar(&mut s, &page);
    if page.is_plan() {
        writing::north_arrow(&mut s, &page, legend.x);
    }
    legend.write(&mut s, &source);
    openings::legend(&mut s, &openings, legend.x, openings_top);
    writing::title(&mut s, &page, &profile.name, &source);
    s.push_str("</svg>\n");
    s
}

/// What a drawing reads of the network. [`Source::of`] is the only place
/// that reads the network's fields, so a change of their types is made here.
pub(crate) struct Source<'a> {
    pub name: Option<&'a str>,
    pub crs: Option<&'a str>,
    /// The model's length units.
    pub units: Units,
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
    /// The construction order, then any fault of a part that it does not name.
    pub faults: Vec<SourceFault<'a>>,
    /// In the network's part order.
    pub parts: Vec<SourcePart<'a>>,
    /// The network's cuts, in relation order.
    pub cuts: Vec<SourceCut>,
}

/// A cut as drawn: the younger and the older fault (indices in
/// [`Source::faults`]) and the parts of the older one that lie in the
/// younger one's hanging wall.
pub(crate) struct SourceCut {
    pub younger: usize,
    pub older: usize,
    pub hanging: Vec<usize>,
}

/// A fault as drawn: its name, its label and its parts, in part order.
pub(crate) struct SourceFault<'a> {
    pub name: &'a str,
    pub label: Option<&'a str>,
    pub parts: Vec<usize>,
}

/// A part as drawn: its name, the index of its fault in [`Source::faults`],
/// its colour and whether it is a body (thickness above 0).
pub(crate) struct SourcePart<'a> {
    pub name: &'a str,
    pub fault: usize,
    pub color: [f64; 3],
    pub body: bool,
}

impl<'a> Source<'a> {
    pub fn of(network: &'a Network) -> Source<'a> {
        let info = &network.info;
        let mut index: PerFault<Option<usize>> = PerFault::filled(network.faults.len(), None);
        let mut faults: Vec<SourceFault> = Vec::new();
        let mut add = |id: FaultId, faults: &mut Vec<SourceFault<'a>>| {
            *index[id].get_or_insert_with(|| {
                faults.push(SourceFault {
                    name: network.fault_name(id),
                    label: network.faults[id].label.as_deref(),
                    parts: Vec::new(),
                });
                faults.len() - 1
            })
        };
        for &id in &network.order {
            add(id, &mut faults);
        }
        let mut parts = Vec::with_capacity(network.parts.len());
        for (i, p) in network.parts.iter().enumerate() {
            let fault = add(p.fault, &mut faults);
            faults[fault].parts.push(i);
            parts.push(SourcePart {
                name: &p.name,
                fault,
                color: p.color,
                body: p.thickness > 0.0,
            });
        }
        // (older, younger) -> the older fault's parts in the younger's
        // hanging wall, in part order.
        let mut in_hanging_wall: BTreeMap<(FaultId, FaultId), Vec<usize>> = BTreeMap::new();
        for (i, p) in network.parts.iter().enumerate() {
            for &(younger, side) in &p.sides {
                if side == Side::Hanging {
                    in_hanging_wall
                        .entry((p.fault, younger))
                        .or_default()
                        .push(i);
                }
            }
        }
        let cuts = network
            .relations
            .iter()
            .filter(|r| matches!(r.kind, Applied::Cuts { .. }))
            .filter_map(|r| {
                Some(SourceCut {
                    younger: index[r.younger]?,
                    older: index[r.older]?,
                    hanging: in_hanging_wall.remove(&(r.older, r.younger))?,
                })
            })
            .collect();
        Source {
            name: info.name.as_deref(),
            crs: info.crs.as_deref(),
            units: info.units,
            bounds: info.bounds,
            tolerance: info.tolerance,
            faults,
            parts,
            cuts,
        }
    }
}
