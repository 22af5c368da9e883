//! GOCAD TSurf (`.ts`), the exchange format of the SCEC Community Fault
//! Model: objects opening with `GOCAD TSurf`, a `HEADER` with the name,
//! `ZPOSITIVE Elevation|Depth`, faces (`TFACE`) of vertices (`VRTX`,
//! `PVRTX` with properties, `ATOM` reusing a vertex) and triangles (`TRGL`),
//! closed by `END`. A file with several objects takes `select "name"`.
//!
//! The vertices are the samples of the fit; triangles are checked (each
//! names three vertices of its object) and kept, by the samples' indices
//! (an `ATOM` is its vertex), for a fit parameterised by the mesh.

use std::collections::BTreeMap;

use super::{check_count, fields, lines, number, DataError, Line, PointSet};
use crate::diag::codes;
use crate::geometry::fit::Sample;

/// One object being read.
#[derive(Default)]
struct Object {
    name: Option<String>,
    depth_positive: bool,
    /// Each id's sample (an `ATOM`'s, the vertex it reuses).
    ids: BTreeMap<u64, usize>,
    samples: Vec<Sample>,
    lines: Vec<usize>,
    faces: usize,
    triangles: Vec<[usize; 3]>,
    /// Line of `GOCAD TSurf`, for errors about the object as a whole.
    start: usize,
}

/// Reads the one object of the file, or the one named `select`.
pub fn read(text: &str, select: Option<&str>) -> Result<PointSet, DataError> {
    let mut objects: Vec<Object> = Vec::new();
    let mut current: Option<Object> = None;
    let mut in_header = false;
    let mut total = 0usize;
    for line in lines(text) {
        let t = line.text.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if in_header {
            in_header = !header_line(t, current.as_mut());
            continue;
        }
        let f = fields(line.text);
        let keyword = f[0].1;
        if keyword == "GOCAD" {
            if current.is_some() {
                return Err(DataError::at(
                    codes::DATA_MALFORMED,
                    "a new object before the last one's `END`",
                    &line,
                    1,
                ));
            }
            if f.get(1).map(|s| s.1) != Some("TSurf") {
                return Err(DataError::at(
                    codes::DATA_MALFORMED,
                    "only `GOCAD TSurf` objects are read",
                    &line,
                    f.get(1).map_or(1, |s| s.0),
                ));
            }
            current = Some(Object {
                start: line.number,
                ..Object::default()
            });
            continue;
        }
        let Some(obj) = current.as_mut() else {
            return Err(DataError::at(
                codes::DATA_MALFORMED,
                "expected `GOCAD TSurf 1` to open an object",
                &line,
                1,
            ));
        };
        match keyword {
            "HEADER" => {
                let rest = t.trim_start_matches("HEADER").trim();
                let rest = rest.strip_prefix('{').unwrap_or(rest);
                in_header = !header_line(rest, Some(obj));
            }
            "ZPOSITIVE" => {
                obj.depth_positive = f.get(1).is_some_and(|s| s.1.eq_ignore_ascii_case("depth"));
            }
            "TFACE" => obj.faces += 1,
            "VRTX" | "PVRTX" => {
                check_count(total, &line)?;
                vertex(obj, &f, &line)?;
                total += 1;
            }
            "ATOM" | "PATOM" => {
                let id = id(&f, 1, &line)?;
                let target = id_field(&f, 2, &line)?;
                let sample = known(obj, target, &line, f[2].0)?;
                obj.ids.insert(id, sample);
            }
            "TRGL" => {
                let mut t = [0usize; 3];
                for (k, corner) in t.iter_mut().enumerate() {
                    let v = id_field(&f, k + 1, &line)?;
                    *corner = known(obj, v, &line, f[k + 1].0)?;
                }
                obj.triangles.push(t);
            }
            "END" => objects.push(current.take().expect("current object")),
            _ => {}
        }
    }
    if let Some(obj) = current {
        return Err(DataError::whole(
            codes::DATA_MALFORMED,
            format!("the object opened at line {} has no `END`", obj.start),
        ));
    }
    let obj = choose(objects, select)?;
    let flip = if obj.depth_positive { -1.0 } else { 1.0 };
    let samples = obj
        .samples
        .iter()
        .map(|s| Sample::at([s.point[0], s.point[1], flip * s.point[2]]))
        .collect();
    Ok(PointSet {
        samples,
        name: obj.name,
        groups: obj.faces.max(1),
        lines: obj.lines,
        triangles: obj.triangles,
    })
}

/// Takes one header line (`name:...`, `}` closes); returns whether the
/// header is closed.
fn header_line(t: &str, obj: Option<&mut Object>) -> bool {
    let (body, closed) = match t.find('}') {
        Some(k) => (&t[..k], true),
        None => (t, false),
    };
    if let (Some(obj), Some(name)) = (obj, body.trim().strip_prefix("name:")) {
        obj.name = Some(name.trim().to_string());
    }
    closed
}

fn vertex(obj: &mut Object, f: &[(usize, &str)], line: &Line) -> Result<(), DataError> {
    let id = id(f, 1, line)?;
    if f.len() < 5 {
        return Err(DataError::at(
            codes::DATA_MALFORMED,
            "a vertex is `VRTX id x y z`",
            line,
            f.last().map_or(1, |l| l.0),
        ));
    }
    let point = [
        number(f[2], line, "x")?,
        number(f[3], line, "y")?,
        number(f[4], line, "z")?,
    ];
    if obj.ids.insert(id, obj.samples.len()).is_some() {
        return Err(DataError::at(
            codes::DATA_MALFORMED,
            format!("vertex {id} is defined twice"),
            line,
            f[1].0,
        ));
    }
    obj.samples.push(Sample::at(point));
    obj.lines.push(line.number);
    Ok(())
}

fn id_field(f: &[(usize, &str)], k: usize, line: &Line) -> Result<u64, DataError> {
    id(f, k, line)
}

fn id(f: &[(usize, &str)], k: usize, line: &Line) -> Result<u64, DataError> {
    let Some(&(col, s)) = f.get(k) else {
        return Err(DataError::at(
            codes::DATA_MALFORMED,
            "a vertex id is missing",
            line,
            line.text.len() + 1,
        ));
    };
    s.parse().map_err(|_| {
        DataError::at(
            codes::DATA_MALFORMED,
            format!("`{s}` is not a vertex id"),
            line,
            col,
        )
    })
}

/// The sample of vertex `id`, which must be defined before.
fn known(obj: &Object, id: u64, line: &Line, column: usize) -> Result<usize, DataError> {
    if let Some(&sample) = obj.ids.get(&id) {
        return Ok(sample);
    }
    Err(DataError::at(
        codes::DATA_MISSING_VERTEX,
        format!("vertex {id} is not defined (before this line, in this object)"),
        line,
        column,
    ))
}

fn choose(objects: Vec<Object>, select: Option<&str>) -> Result<Object, DataError> {
    let names: Vec<String> = objects
        .iter()
        .enumerate()
        .map(|(k, o)| o.name.clone().unwrap_or_else(|| format!("#{}", k + 1)))
        .collect();
    let index = match select {
        Some(s) => names.iter().position(|n| n == s).ok_or_else(|| {
            DataError::whole(
                codes::DATA_SELECT,
                format!(
                    "no object \"{s}\" in the file (it holds {})",
                    names.join(", ")
                ),
            )
        })?,
        None if objects.len() == 1 => 0,
        None if objects.is_empty() => {
            return Err(DataError::whole(
                codes::DATA_TOO_FEW,
                "the file holds no TSurf object",
            ))
        }
        None => {
            return Err(DataError::whole(
                codes::DATA_SELECT,
                format!(
                    "the file holds {} objects ({}); choose one with `select`",
                    objects.len(),
                    names.join(", ")
                ),
            ))
        }
    };
    Ok(objects.into_iter().nth(index).expect("index from the list"))
}
