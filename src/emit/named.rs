//! Transitional (issue 11): the network with its faults by name, the shape
//! the SVG back end (`src/emit/svg.rs`, being split into `src/emit/svg/` on
//! another branch) still reads. The other back ends read the typed
//! [`Network`](crate::construct::network::Network); once the SVG back end
//! does too, this module and the `crate::build` alias in lib.rs go.

use crate::construct::network as typed;
use crate::geometry::mesh::TriMesh;

/// [`typed::ModelInfo`] with the units as their symbol.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub name: Option<String>,
    /// `"m"` or `"ft"`.
    pub units: String,
    pub crs: Option<String>,
    pub origin: [f64; 3],
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
}

/// [`typed::Part`] with its fault and sides by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub name: String,
    pub fault: String,
    /// `f49:hw`, `f31:fw`: the side of each fault that cut it.
    pub sides: Vec<String>,
    pub color: [f64; 3],
    pub thickness: f64,
    pub mesh: TriMesh,
}

/// [`typed::Network`] with fault names in construction order.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    pub info: ModelInfo,
    pub order: Vec<String>,
    pub parts: Vec<Part>,
}

impl Network {
    /// The named view of `network`; the meshes are copied only if
    /// `with_meshes` (the drawings of a build read sections computed from
    /// the typed network).
    pub fn of(network: &typed::Network, with_meshes: bool) -> Network {
        let info = &network.info;
        Network {
            info: ModelInfo {
                name: info.name.clone(),
                units: info.units.symbol().to_string(),
                crs: info.crs.clone(),
                origin: info.origin,
                bounds: info.bounds,
                tolerance: info.tolerance,
            },
            order: network
                .order_names()
                .into_iter()
                .map(str::to_string)
                .collect(),
            parts: network
                .parts
                .iter()
                .map(|p| Part {
                    name: p.name.clone(),
                    fault: network.fault_name(p.fault).to_string(),
                    sides: network.side_names(p),
                    color: p.color,
                    thickness: p.thickness,
                    mesh: if with_meshes {
                        p.mesh.clone()
                    } else {
                        TriMesh::default()
                    },
                })
                .collect(),
        }
    }
}

/// What [`super::part_sections`] cuts: each part's mesh and thickness.
pub trait PartMeshes {
    fn part_meshes(&self) -> Vec<(&TriMesh, f64)>;
}

impl PartMeshes for typed::Network {
    fn part_meshes(&self) -> Vec<(&TriMesh, f64)> {
        self.parts.iter().map(|p| (&p.mesh, p.thickness)).collect()
    }
}

impl PartMeshes for Network {
    fn part_meshes(&self) -> Vec<(&TriMesh, f64)> {
        self.parts.iter().map(|p| (&p.mesh, p.thickness)).collect()
    }
}
