//! What the exchange formats (TSurf, VTK, OBJ, DXF) read of a built network:
//! a small view, built in one place ([`view`]), so that the writers do not
//! depend on how the network names its faults.
//!
//! **Vertices are welded.** A body's mesh duplicates its rim vertices (with
//! bit-identical positions) so that the glb's rim strips get their own
//! normals. The exchange formats carry no normals, and the programs that read
//! them (GOCAD, ParaView, Blender) decide whether a surface is closed by its
//! vertex ids, so each part's vertices are welded by exact position, in order
//! of first appearance: every body is then a closed surface by index.
//!
//! **Numbers** are written in full f64 model coordinates (no origin shift:
//! UTM-sized coordinates keep every digit), as the shortest decimal that reads
//! back to the same f64 (Rust's `Display` for `f64`), with -0 written as 0:
//! exact, and the same bytes on every machine.

use std::fmt::{self, Write};

use crate::construct::network::Network;

/// One part, as the exchange formats write it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportPart<'a> {
    /// The part's stable name (`f1[f2:hw]`).
    pub name: &'a str,
    /// The fault's name.
    pub fault: &'a str,
    /// The fault's index in the construction order.
    pub fault_index: usize,
    /// sRGB, 0..=1 per channel.
    pub color: [f64; 3],
    /// 0 for an open surface.
    pub thickness: f64,
    /// Welded positions, in order of first appearance in the mesh.
    pub positions: Vec<[f64; 3]>,
    /// Counter-clockwise (outward for a body) triangles over `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// One fault: its name and the colour of its parts (`None` if it has none).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportFault<'a> {
    pub name: &'a str,
    pub color: Option<[f64; 3]>,
}

/// One intersection line of a relation (a polyline where two faults meet).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportLine<'a> {
    /// The relation as written: `f2 cuts f1`.
    pub relation: String,
    pub younger: &'a str,
    pub older: &'a str,
    /// `abuts` or `cuts`.
    pub kind: &'static str,
    /// `fw` or `hw` for the two traces of a displacing cut.
    pub wall: Option<&'static str>,
    /// The line's index among all lines, from 0 (the VTK `line` array).
    pub index: usize,
    pub points: &'a [[f64; 3]],
}

impl ExportLine<'_> {
    /// The name the formats give it: the relation, then the wall
    /// (`f2 cuts f1 hw`).
    pub fn name(&self) -> String {
        match self.wall {
            Some(w) => format!("{} {w}", self.relation),
            None => self.relation.clone(),
        }
    }
}

/// The model as the exchange formats write it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportModel<'a> {
    /// The model's name, if it has one.
    pub name: Option<&'a str>,
    /// `m` or `ft`.
    pub units: &'a str,
    pub crs: Option<&'a str>,
    /// The model bounds `(min, max)`.
    pub bounds: ([f64; 3], [f64; 3]),
    /// Faults in construction order.
    pub faults: Vec<ExportFault<'a>>,
    /// Parts in the network's order (the glb's).
    pub parts: Vec<ExportPart<'a>>,
    /// Intersection lines, relation by relation in the model's order.
    pub lines: Vec<ExportLine<'a>>,
}

/// Why a network cannot be written in an exchange format.
#[derive(Clone, Debug, PartialEq)]
pub enum ExportError {
    /// A position has a NaN or infinite coordinate.
    NonFinite { part: String, vertex: usize },
    /// A triangle names a vertex the mesh does not have.
    IndexOutOfRange { part: String, triangle: usize },
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::NonFinite { part, vertex } => {
                write!(f, "position {vertex} of part `{part}` is not finite")
            }
            ExportError::IndexOutOfRange { part, triangle } => write!(
                f,
                "triangle {triangle} of part `{part}` uses a vertex the part does not have"
            ),
        }
    }
}

impl std::error::Error for ExportError {}

/// The one adapter from the built network to the exchange formats' view.
pub fn view(network: &Network) -> Result<ExportModel<'_>, ExportError> {
    let mut parts = Vec::with_capacity(network.parts.len());
    for part in &network.parts {
        let mesh = &part.mesh;
        if let Some(vertex) = mesh
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(ExportError::NonFinite {
                part: part.name.clone(),
                vertex,
            });
        }
        let n = mesh.positions.len();
        if let Some(triangle) = mesh
            .triangles
            .iter()
            .position(|t| t.iter().any(|&v| v as usize >= n))
        {
            return Err(ExportError::IndexOutOfRange {
                part: part.name.clone(),
                triangle,
            });
        }
        let (positions, triangles) = weld(&mesh.positions, &mesh.triangles);
        parts.push(ExportPart {
            name: &part.name,
            fault: network.fault_name(part.fault),
            fault_index: network
                .order
                .iter()
                .position(|&f| f == part.fault)
                .unwrap_or(network.order.len()),
            color: part.color,
            thickness: part.thickness,
            positions,
            triangles,
        });
    }
    let faults = network
        .order
        .iter()
        .map(|&id| ExportFault {
            name: network.fault_name(id),
            color: network
                .parts
                .iter()
                .find(|p| p.fault == id)
                .map(|p| p.color),
        })
        .collect();
    let info = &network.info;
    let mut lines = Vec::new();
    for rel in &network.relations {
        for line in &rel.lines {
            if let Some(vertex) = line
                .points
                .iter()
                .position(|p| !p.iter().all(|c| c.is_finite()))
            {
                return Err(ExportError::NonFinite {
                    part: network.relation_name(rel),
                    vertex,
                });
            }
            lines.push(ExportLine {
                relation: network.relation_name(rel),
                younger: network.fault_name(rel.younger),
                older: network.fault_name(rel.older),
                kind: rel.kind.verb(),
                wall: line.wall.map(|s| s.short()),
                index: lines.len(),
                points: &line.points,
            });
        }
    }
    Ok(ExportModel {
        name: info.name.as_deref(),
        units: info.units.symbol(),
        crs: info.crs.as_deref(),
        bounds: info.bounds,
        faults,
        parts,
        lines,
    })
}

/// Welds vertices with bit-identical positions (+0 and -0 alike), keeping the
/// first of each in order, and renumbers the triangles; vertices no triangle
/// uses are kept (a mesh from the build has none).
pub fn weld(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let key = |p: &[f64; 3]| p.map(|c| (c + 0.0).to_bits());
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&v| (key(&positions[v as usize]), v));
    // Each vertex's first copy (in mesh order) stands for all its copies.
    let mut first = vec![0u32; positions.len()];
    for run in order.chunk_by(|&a, &b| key(&positions[a as usize]) == key(&positions[b as usize])) {
        for &v in run {
            first[v as usize] = run[0];
        }
    }
    let mut id = vec![u32::MAX; positions.len()];
    let mut welded = Vec::new();
    for v in 0..positions.len() {
        let f = first[v] as usize;
        if id[f] == u32::MAX {
            id[f] = welded.len() as u32;
            welded.push(positions[f].map(|c| c + 0.0));
        }
        id[v] = id[f];
    }
    let triangles = triangles
        .iter()
        .map(|t| t.map(|v| id[v as usize]))
        .collect();
    (welded, triangles)
}

/// Appends `x` as the shortest decimal that reads back to it, -0 as 0.
pub fn push_num(out: &mut String, x: f64) {
    let _ = write!(out, "{}", x + 0.0);
}

/// Appends the three coordinates of `p`, separated by `sep`.
pub fn push_point(out: &mut String, p: [f64; 3], sep: &str) {
    push_num(out, p[0]);
    out.push_str(sep);
    push_num(out, p[1]);
    out.push_str(sep);
    push_num(out, p[2]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welding_joins_exact_copies_and_keeps_first_appearance_order() {
        let positions = [
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [1.0, -0.0, 0.0],
            [2.0, 0.0, 0.0],
        ];
        let (p, t) = weld(&positions, &[[0, 1, 3], [2, 3, 1]]);
        assert_eq!(p, vec![[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 1]]);
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [431_250.123_456_789_1, -0.0, 1e-7, 2_500_000.5, 0.1 + 0.2] {
            let mut s = String::new();
            push_num(&mut s, x);
            assert_eq!(s.parse::<f64>().unwrap(), x + 0.0, "{s}");
            assert!(!s.contains('e') && !s.starts_with("-0"), "{s}");
        }
    }
}
