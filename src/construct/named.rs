//! A network described by fault name, for networks built by hand (back-end
//! tests, tools that make their own meshes): [`Network::typed`] turns it
//! into the typed [`network::Network`](super::network::Network) the back ends
//! read, giving each fault an id.

use super::network as typed;
use crate::geometry::mesh::TriMesh;
use crate::model::{FaultId, Side, Units};

/// [`typed::ModelInfo`] with the units as their symbol (`m` or `ft`).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub name: Option<String>,
    pub units: String,
    pub crs: Option<String>,
    pub origin: [f64; 3],
    pub bounds: ([f64; 3], [f64; 3]),
    pub tolerance: f64,
}

/// [`typed::Part`] with its fault, and the faults of its sides, by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub name: String,
    pub fault: String,
    pub sides: Vec<(String, Side)>,
    pub color: [f64; 3],
    pub thickness: f64,
    pub mesh: TriMesh,
}

/// Faults by name in construction order, and the parts.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    pub info: ModelInfo,
    pub order: Vec<String>,
    pub parts: Vec<Part>,
}

impl Network {
    /// The typed network: the faults of `order` in that order, then any
    /// other fault a part names, each fault's colour and thickness those of
    /// its first part. No relations.
    pub fn typed(&self) -> typed::Network {
        let mut names = self.order.clone();
        let mut add = |name: &String| {
            if !names.contains(name) {
                names.push(name.clone());
            }
        };
        for p in &self.parts {
            add(&p.fault);
            p.sides.iter().for_each(|(f, _)| add(f));
        }
        let id = |name: &str| FaultId(names.iter().position(|f| f == name).unwrap_or(0) as u32);
        let faults = names
            .iter()
            .map(|name| {
                let first = self.parts.iter().find(|p| &p.fault == name);
                typed::FaultInfo {
                    name: name.clone(),
                    label: None,
                    thickness: first.map_or(0.0, |p| p.thickness),
                    color: first.map_or([0.6; 3], |p| p.color),
                    sampling: None,
                }
            })
            .collect();
        let info = &self.info;
        let info = typed::ModelInfo {
            name: info.name.clone(),
            units: if info.units == "ft" {
                Units::Feet
            } else {
                Units::Metres
            },
            crs: info.crs.clone(),
            origin: info.origin,
            bounds: info.bounds,
            tolerance: info.tolerance,
        };
        let order = self.order.iter().map(|f| id(f)).collect();
        let mut network = typed::Network::new(info, faults, order);
        network.parts = self
            .parts
            .iter()
            .map(|p| typed::Part {
                name: p.name.clone(),
                fault: id(&p.fault),
                sides: p.sides.iter().map(|(f, s)| (id(f), *s)).collect(),
                color: p.color,
                thickness: p.thickness,
                mesh: p.mesh.clone(),
            })
            .collect();
        network
    }
}
