//! `<stem>.crossings.csv`: where each fault zone meets each excavation, as
//! the built network has it (its parts, not the raw surfaces).
//!
//! One row per excavation and part that meet, sorted by excavation name,
//! chainage, then part name. Where the axis passes through the zone, the
//! row's place is the middle of the (first) stretch of axis inside it, and
//! the apparent width is the length of axis inside the zone; where the zone
//! only touches the walls, the place is the centroid of the wall area inside
//! it and the apparent width is empty. Angles in degrees, lengths and areas
//! in model units, all rounded to the model tolerance (docs/engineering.md).

use rayon::prelude::*;
use serde::Serialize;

use super::manifest::Rounder;
use crate::construct::network::Network;
use crate::geometry::excavation::crossing::{meet, Meeting};
use crate::geometry::vec3::dot;

/// How each excavation meets each part: `(excavation, part, meeting)`
/// indices into the network, in excavation then part order.
pub fn meetings(network: &Network) -> Vec<(usize, usize, Meeting)> {
    let pairs: Vec<(usize, usize)> = (0..network.excavations.len())
        .flat_map(|e| (0..network.parts.len()).map(move |p| (e, p)))
        .collect();
    pairs
        .par_iter()
        .filter_map(|&(e, p)| {
            let part = &network.parts[p];
            let solid = &network.excavations[e].solid;
            meet(solid, &part.mesh, part.thickness > 0.0).map(|m| (e, p, m))
        })
        .collect()
}

/// One row of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    pub excavation: String,
    pub fault: String,
    pub part: String,
    /// Along the axis from its first point.
    pub chainage: f64,
    pub point: [f64; 3],
    /// Of the zone there, degrees.
    pub dip: f64,
    /// Azimuth the zone dips towards, degrees clockwise from north (+y).
    pub dip_direction: f64,
    /// Between the zone's strike and the axis, in plan, 0 to 90 degrees
    /// (90 for a vertical axis).
    pub strike_angle: f64,
    /// Between the axis and the zone's plane, 0 to 90 degrees:
    /// apparent width = true width / sin(axis_angle).
    pub axis_angle: f64,
    /// The fault's thickness.
    pub true_width: f64,
    /// Length of the axis inside the zone; `None` when the axis misses it.
    pub apparent_width: Option<f64>,
    /// Of the excavation's surface inside the zone.
    pub area: f64,
    /// Stretches of the axis inside the zone (or hits, for an open surface).
    pub axis_crossings: usize,
}

/// The report's rows (see the module's doc), rounded, sorted.
pub fn crossings(network: &Network, meetings: &[(usize, usize, Meeting)]) -> Vec<Crossing> {
    let r = Rounder::new(network.info.tolerance);
    let mut rows: Vec<Crossing> = meetings
        .iter()
        .filter_map(|(e, p, m)| row(network, *e, *p, m, &r))
        .collect();
    rows.sort_by(|a, b| {
        a.excavation
            .cmp(&b.excavation)
            .then(a.chainage.total_cmp(&b.chainage))
            .then(a.part.cmp(&b.part))
    });
    rows
}

fn row(network: &Network, e: usize, p: usize, m: &Meeting, r: &Rounder) -> Option<Crossing> {
    let ex = &network.excavations[e];
    let part = &network.parts[p];
    let solid = &ex.solid;
    let (chainage, point, normal, apparent) = match m.axis.first() {
        Some(first) => {
            let c = (first.from + first.to) / 2.0;
            let inside: f64 = m.axis.iter().map(|a| a.to - a.from).sum();
            (c, solid.at_chainage(c).0, first.normal, Some(inside))
        }
        None => {
            let at = m.centroid.or_else(|| {
                m.traces.first().map(|t| {
                    let (q, _) = solid.at_chainage(t.a[0]);
                    q
                })
            })?;
            (solid.chainage_of(at), at, m.normal?, None)
        }
    };
    let (_, tangent) = solid.at_chainage(chainage);
    let dip = normal[2].clamp(-1.0, 1.0).acos().to_degrees();
    let dip_direction = azimuth(normal[0], normal[1]);
    let strike = (dip_direction + 270.0) % 360.0;
    let axis_az = azimuth(tangent[0], tangent[1]);
    let mut strike_angle = (axis_az - strike).rem_euclid(180.0);
    if strike_angle > 90.0 {
        strike_angle = 180.0 - strike_angle;
    }
    // A vertical axis (a shaft) is square to every horizontal line.
    if tangent[0].hypot(tangent[1]) < 1e-9 {
        strike_angle = 90.0;
    }
    let axis_angle = dot(tangent, normal)
        .abs()
        .clamp(0.0, 1.0)
        .asin()
        .to_degrees();
    Some(Crossing {
        excavation: ex.name.clone(),
        fault: network.fault_name(part.fault).to_string(),
        part: part.name.clone(),
        chainage: r.round(chainage),
        point: r.point(point),
        dip: r.round(dip),
        dip_direction: r.round(dip_direction),
        strike_angle: r.round(strike_angle),
        axis_angle: r.round(axis_angle),
        true_width: r.round(part.thickness),
        apparent_width: apparent.map(|a| r.round(a)),
        area: r.round(m.area),
        axis_crossings: m.axis.len(),
    })
}

/// Azimuth of the plan vector (x east, y north), degrees clockwise from
/// north in `0..360` (0 for a zero vector).
fn azimuth(x: f64, y: f64) -> f64 {
    if x == 0.0 && y == 0.0 {
        return 0.0;
    }
    let a = x.atan2(y).to_degrees().rem_euclid(360.0);
    if a >= 360.0 {
        0.0
    } else {
        a
    }
}

/// The CSV text: a header, then one line per row; text fields are quoted
/// when they hold a comma or a quote.
pub fn csv(rows: &[Crossing]) -> String {
    let mut s = String::from(
        "excavation,fault,part,chainage,x,y,z,dip,dip_direction,strike_angle,axis_angle,true_width,apparent_width,area,axis_crossings\n",
    );
    for c in rows {
        let apparent = c.apparent_width.map_or(String::new(), |a| a.to_string());
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            field(&c.excavation),
            field(&c.fault),
            field(&c.part),
            c.chainage,
            c.point[0],
            c.point[1],
            c.point[2],
            c.dip,
            c.dip_direction,
            c.strike_angle,
            c.axis_angle,
            c.true_width,
            apparent,
            c.area,
            c.axis_crossings
        ));
    }
    s
}

fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
