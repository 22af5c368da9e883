//! Point queries on a built network (`faultline where`): for each point, the
//! fault block it lies in (down the region tree, docs/blocks.md), the
//! nearest fault zone and the distance to it, and the zone it lies in, if
//! any.
//!
//! Distances are to the parts as built (displaced by the cuts, clipped to
//! the bounds), through one box tree over every part's triangles; a point
//! inside a zone is at distance 0 from it. Every answer is a pure function
//! of the point, so a batch gives the same answers on any number of threads.

use rayon::prelude::*;

use crate::construct::network::Network;
use crate::diag::codes;
use crate::geometry::aabb::Aabb;
use crate::geometry::bvh::Bvh;
use crate::geometry::foot::Projector;
use crate::geometry::inside::{closest_on_triangle, contains};
use crate::geometry::mesh::TriMesh;
use crate::geometry::region::side_of;
use crate::geometry::vec3::dist;
use crate::input::{fields, lines, number, DataError};

type P = [f64; 3];

/// What a point query answers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    /// The block (an index of `network.blocks.blocks`); `None` outside the
    /// bounds or in a network without blocks.
    pub block: Option<usize>,
    /// The nearest part (an index of `network.parts`) and the distance to
    /// its surface, 0 inside it; `None` in a network without triangles.
    pub nearest: Option<(usize, f64)>,
    /// The fault zone (closed part) the point lies inside, if any.
    pub zone: Option<usize>,
}

/// A closed part: its box and tree, for the inside test.
struct Zone {
    part: usize,
    bbox: Aabb,
    bvh: Bvh,
}

/// The search structures of one network, built once for many queries.
pub struct Locator<'a> {
    network: &'a Network,
    bounds: Aabb,
    splitters: Vec<Projector<'a>>,
    /// Every part's triangles in one mesh, and the part of each triangle.
    all: TriMesh,
    part_of: Vec<u32>,
    tree: Bvh,
    zones: Vec<Zone>,
}

impl<'a> Locator<'a> {
    pub fn new(network: &'a Network) -> Locator<'a> {
        let (lo, hi) = network.info.bounds;
        let splitters = network
            .blocks
            .splitters
            .iter()
            .map(|s| Projector::new(&s.surface, &s.grid))
            .collect();
        let mut all = TriMesh::default();
        let mut part_of = Vec::new();
        for (i, p) in network.parts.iter().enumerate() {
            let first = all.positions.len() as u32;
            all.positions.extend_from_slice(&p.mesh.positions);
            all.triangles
                .extend(p.mesh.triangles.iter().map(|t| t.map(|v| v + first)));
            part_of.extend(std::iter::repeat_n(i as u32, p.mesh.triangles.len()));
        }
        let tree = Bvh::new(&all);
        let zones = network
            .parts
            .par_iter()
            .enumerate()
            .filter(|(_, p)| p.thickness > 0.0 && !p.mesh.triangles.is_empty())
            .map(|(i, p)| Zone {
                part: i,
                bbox: Aabb::around(p.mesh.positions.iter().copied()).unwrap_or(Aabb::EMPTY),
                bvh: Bvh::new(&p.mesh),
            })
            .collect();
        Locator {
            network,
            bounds: Aabb { min: lo, max: hi },
            splitters,
            all,
            part_of,
            tree,
            zones,
        }
    }

    /// The answers for `points`, in their order (in parallel).
    pub fn locate_all(&self, points: &[P]) -> Vec<Answer> {
        points
            .par_chunks(4096)
            .flat_map_iter(|chunk| {
                let mut hints = vec![(0, 0); self.splitters.len()];
                chunk
                    .iter()
                    .map(|&p| self.locate_with(p, &mut hints))
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// The answer for one point.
    pub fn locate(&self, p: P) -> Answer {
        self.locate_with(p, &mut vec![(0, 0); self.splitters.len()])
    }

    /// [`Locator::locate`] with one walk start per splitting fault (the
    /// answer does not depend on them, only its cost).
    fn locate_with(&self, p: P, hints: &mut [(usize, usize)]) -> Answer {
        let point = Aabb { min: p, max: p };
        let block = if self.bounds.overlaps(&point) {
            self.network
                .blocks
                .tree
                .locate(|s| side_of(&self.splitters[s as usize], p, &mut hints[s as usize]))
                .map(|b| b as usize)
        } else {
            None
        };
        let zone = self
            .zones
            .iter()
            .filter(|z| z.bbox.overlaps(&point))
            .find(|z| contains(&self.network.parts[z.part].mesh, &z.bvh, p))
            .map(|z| z.part);
        let nearest = match zone {
            Some(part) => Some((part, 0.0)),
            None => self.nearest(p),
        };
        Answer {
            block,
            nearest,
            zone,
        }
    }

    /// The part whose surface is nearest to `p`, and the distance: branch
    /// and bound over the tree, nearer child first, ties to the lower
    /// triangle (so the same point always names the same part).
    fn nearest(&self, p: P) -> Option<(usize, f64)> {
        self.tree.root()?;
        let point = Aabb { min: p, max: p };
        let mut best: (f64, u32) = (f64::INFINITY, u32::MAX);
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &self.tree.nodes[i];
            if n.bbox.distance2(&point) > best.0 * best.0 {
                continue;
            }
            if n.is_leaf() {
                for &t in &self.tree.order[n.first as usize..(n.first + n.count) as usize] {
                    let d = dist(p, closest_on_triangle(p, self.all.corners(t)));
                    if d < best.0 || (d == best.0 && t < best.1) {
                        best = (d, t);
                    }
                }
            } else {
                let (a, b) = (n.first as usize, n.first as usize + 1);
                let da = self.tree.nodes[a].bbox.distance2(&point);
                let db = self.tree.nodes[b].bbox.distance2(&point);
                if da <= db {
                    stack.extend([b, a]);
                } else {
                    stack.extend([a, b]);
                }
            }
        }
        (best.1 != u32::MAX).then(|| (self.part_of[best.1 as usize] as usize, best.0))
    }
}

/// A point to ask about, as read from a points file.
#[derive(Clone, Debug, PartialEq)]
pub struct QueryPoint {
    pub point: P,
    /// The 1-based line it came from.
    pub line: usize,
    /// The row's `id` (or `name`, `label`) column, if the header has one.
    pub id: Option<String>,
}

/// Most points one points file may hold (bounded memory).
pub const MAX_QUERY_POINTS: usize = 20_000_000;

/// Reads a points file: `#` comment lines and blank lines skipped; either a
/// header naming the columns (`x`, `y`, `z` or `easting`, `northing`,
/// `elevation`, optionally `id`, `name` or `label`; other columns are
/// ignored) or headerless `x y z` rows, separated by commas, semicolons or
/// white space. Errors are located (line, column): a row with too few
/// fields E0811, a field that is not a number E0802, a coordinate that is
/// not finite E0803.
pub fn read_points(text: &str) -> Result<Vec<QueryPoint>, DataError> {
    let mut columns: Option<([usize; 3], Option<usize>, usize)> = None;
    let mut out = Vec::new();
    for line in lines(text) {
        let trimmed = line.text.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let f = fields(line.text);
        let (xyz, id, needed) = match columns {
            Some(c) => c,
            None => {
                let c = if f.iter().any(|(_, s)| s.parse::<f64>().is_err()) {
                    let c = query_header(&f, &line)?;
                    columns = Some(c);
                    continue;
                } else {
                    ([0, 1, 2], None, 3)
                };
                columns = Some(c);
                c
            }
        };
        if f.len() < needed {
            let end = line.text.trim_end().len() + 1;
            return Err(DataError::at(
                codes::QUERY_POINT,
                format!("{} fields; x, y and z need {needed}", f.len()),
                &line,
                end,
            ));
        }
        if out.len() >= MAX_QUERY_POINTS {
            return Err(DataError::at(
                codes::DATA_TOO_LARGE,
                format!("more than {MAX_QUERY_POINTS} points"),
                &line,
                1,
            ));
        }
        let point = [
            number(f[xyz[0]], &line, "x")?,
            number(f[xyz[1]], &line, "y")?,
            number(f[xyz[2]], &line, "z")?,
        ];
        out.push(QueryPoint {
            point,
            line: line.number,
            id: id.and_then(|k| f.get(k)).map(|(_, s)| s.to_string()),
        });
    }
    Ok(out)
}

/// The header's x, y, z and id columns, and how many fields a row needs.
fn query_header(
    f: &[(usize, &str)],
    line: &crate::input::Line<'_>,
) -> Result<([usize; 3], Option<usize>, usize), DataError> {
    let mut xyz = [None; 3];
    let mut id = None;
    for (k, (col, name)) in f.iter().enumerate() {
        let slot = match name.to_ascii_lowercase().as_str() {
            "x" | "easting" => &mut xyz[0],
            "y" | "northing" => &mut xyz[1],
            "z" | "elevation" => &mut xyz[2],
            "id" | "name" | "label" => &mut id,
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
    match xyz {
        [Some(x), Some(y), Some(z)] => {
            let needed = [Some(x), Some(y), Some(z), id]
                .into_iter()
                .flatten()
                .max()
                .unwrap_or(2)
                + 1;
            Ok(([x, y, z], id, needed))
        }
        _ => Err(DataError::at(
            codes::DATA_MALFORMED,
            "the header needs columns `x`, `y` and `z`",
            line,
            1,
        )),
    }
}
