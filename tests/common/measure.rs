//! An independent measuring layer: reads the files a build emits, as a user
//! gets them (the `.glb` parsed by hand from its chunks, the manifest as a
//! generic `ron::Value`, SVGs as text), and measures them with its own code.
//! Nothing here calls faultline's geometry, so a number the manifest reports
//! and a number measured here agree only if the emitted geometry is right.

use sha2::{Digest, Sha256};

use super::vec3::{add, cross, dot, scale, sub, P};

/// One part's mesh as the glb holds it: f32 positions turned back into model
/// coordinates (plus the scene's origin), with its node's extras.
#[derive(Clone, Debug)]
pub struct Part {
    pub name: String,
    pub fault: String,
    pub thickness: f64,
    /// Relative to the origin, exactly the f32 values written.
    pub local: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub origin: P,
}

impl Part {
    /// A vertex in model coordinates.
    pub fn position(&self, v: u32) -> P {
        let p = self.local[v as usize];
        [0, 1, 2].map(|k| p[k] as f64 + self.origin[k])
    }

    /// The corners of triangle `t` in model coordinates.
    pub fn corners(&self, t: usize) -> [P; 3] {
        self.triangles[t].map(|v| self.position(v))
    }

    /// The sides `younger:hw|fw` in the part's name `fault[a:hw,b:fw]`.
    pub fn sides(&self) -> Vec<String> {
        match self.name.split_once('[') {
            Some((_, rest)) => rest
                .trim_end_matches(']')
                .split(',')
                .map(str::to_string)
                .collect(),
            None => Vec::new(),
        }
    }
}

/// A glb's scene: its parts (in node order) and the scene's extras.
#[derive(Clone, Debug)]
pub struct Scene {
    pub parts: Vec<Part>,
    pub origin: P,
    pub order: Vec<String>,
}

/// The little-endian u32 at `at`.
fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// Parses a glb by hand (header, JSON chunk, BIN chunk; glTF 2.0 section 4.4)
/// and reads every part node's accessors. Panics with a message on anything
/// a reader would reject.
pub fn read_glb(bytes: &[u8]) -> Scene {
    assert!(bytes.len() >= 20, "a glb has a header and a chunk");
    assert_eq!(&bytes[0..4], b"glTF", "magic");
    assert_eq!(u32_at(bytes, 4), 2, "container version");
    assert_eq!(
        u32_at(bytes, 8) as usize,
        bytes.len(),
        "length in the header"
    );
    let json_len = u32_at(bytes, 12) as usize;
    assert_eq!(&bytes[16..20], b"JSON", "first chunk is JSON");
    assert_eq!(json_len % 4, 0, "chunks are 4-byte aligned");
    let json: serde_json::Value =
        serde_json::from_slice(&bytes[20..20 + json_len]).expect("the JSON chunk parses");
    let mut bin: &[u8] = &[];
    let at = 20 + json_len;
    if at < bytes.len() {
        let len = u32_at(bytes, at) as usize;
        assert_eq!(&bytes[at + 4..at + 8], b"BIN\0", "second chunk is BIN");
        bin = &bytes[at + 8..at + 8 + len];
        assert_eq!(at + 8 + len, bytes.len(), "nothing after the BIN chunk");
    }
    scene_of(&json, bin)
}

/// The scene of a glTF document whose one buffer is `bin`.
pub fn scene_of(json: &serde_json::Value, bin: &[u8]) -> Scene {
    let extras = &json["scenes"][0]["extras"];
    let origin: P = [0, 1, 2].map(|k| extras["origin"][k].as_f64().expect("origin"));
    let order = extras["order"]
        .as_array()
        .expect("order")
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let nodes = json["nodes"].as_array().expect("nodes");
    // The root turns z-up into y-up and nothing else: model coordinates are
    // the local positions plus the origin.
    let root: Vec<f64> = nodes[0]["matrix"]
        .as_array()
        .expect("root matrix")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let z_up_to_y_up = [
        1., 0., 0., 0., 0., 0., -1., 0., 0., 1., 0., 0., 0., 0., 0., 1.,
    ];
    assert_eq!(root, z_up_to_y_up, "the root's matrix");
    let children = nodes[0]["children"].as_array().cloned().unwrap_or_default();
    // The default scene's root holds the parts, the excavations and the
    // intersection lines (`extras.relation`), nodes 1..=n; the fault blocks'
    // scene (if any) follows them. Only the parts are fault parts.
    let n = children.len();
    let numbers: Vec<u64> = children.iter().map(|c| c.as_u64().unwrap()).collect();
    assert_eq!(
        numbers,
        (1..=n as u64).collect::<Vec<_>>(),
        "every part under the root"
    );
    let parts = nodes[1..=n]
        .iter()
        .filter(|node| node["extras"].get("relation").is_none())
        .filter(|node| node["extras"]["kind"] != "excavation")
        .map(|node| {
            assert!(
                node.get("matrix").is_none() && node.get("translation").is_none(),
                "parts carry no transform"
            );
            let (local, normals, triangles) = match node.get("mesh") {
                Some(m) => {
                    let prim = &json["meshes"][m.as_u64().unwrap() as usize]["primitives"][0];
                    let attr = &prim["attributes"];
                    let pos = read_vec3(json, bin, attr["POSITION"].as_u64().unwrap());
                    let nor = read_vec3(json, bin, attr["NORMAL"].as_u64().unwrap());
                    let idx = read_u32(json, bin, prim["indices"].as_u64().unwrap());
                    assert_eq!(idx.len() % 3, 0);
                    assert!(idx.iter().all(|&i| (i as usize) < pos.len()), "index range");
                    let tris = idx.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
                    (pos, nor, tris)
                }
                None => Default::default(),
            };
            Part {
                name: node["name"].as_str().expect("node name").to_string(),
                fault: node["extras"]["fault"].as_str().expect("fault").to_string(),
                thickness: node["extras"]["thickness"].as_f64().expect("thickness"),
                local,
                normals,
                triangles,
                origin,
            }
        })
        .collect();
    Scene {
        parts,
        origin,
        order,
    }
}

/// The bytes of accessor `i` (tightly packed, `size` bytes per element).
fn accessor_bytes<'a>(json: &serde_json::Value, bin: &'a [u8], i: u64, size: usize) -> &'a [u8] {
    let acc = &json["accessors"][i as usize];
    let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    assert!(view.get("byteStride").is_none(), "tightly packed");
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
    let count = acc["count"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    assert!(count * size <= len, "accessor fits its view");
    &bin[start..start + count * size]
}

fn read_vec3(json: &serde_json::Value, bin: &[u8], i: u64) -> Vec<[f32; 3]> {
    assert_eq!(json["accessors"][i as usize]["componentType"], 5126);
    accessor_bytes(json, bin, i, 12)
        .chunks(12)
        .map(|c| [0, 1, 2].map(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap())))
        .collect()
}

fn read_u32(json: &serde_json::Value, bin: &[u8], i: u64) -> Vec<u32> {
    assert_eq!(json["accessors"][i as usize]["componentType"], 5125);
    accessor_bytes(json, bin, i, 4)
        .chunks(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// SHA-256 of a file's bytes, lowercase hex.
pub fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

// ---- areas, volumes, closedness ------------------------------------------------

/// Area and enclosed volume (divergence theorem, about the origin, on the f32
/// positions widened to f64, so that the measure sees what was written).
pub fn area_volume(part: &Part) -> (f64, f64) {
    let mut area = 0.0;
    let mut six_v = 0.0;
    for t in &part.triangles {
        let [a, b, c] = t.map(|v| part.local[v as usize].map(f64::from));
        let n = cross(sub(b, a), sub(c, a));
        area += 0.5 * dot(n, n).sqrt();
        six_v += dot(a, cross(b, c));
    }
    (area, six_v / 6.0)
}

/// What welding the f32 positions (equal bits, one vertex) shows.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Closedness {
    pub vertices: usize,
    pub edges: usize,
    pub faces: usize,
    /// Undirected edges used by other than exactly two triangles.
    pub unpaired_edges: usize,
    /// Directed edges used twice (neighbours turned opposite ways).
    pub misoriented_edges: usize,
    /// Triangles with zero area in f32 (two equal corners, or collinear).
    pub zero_area: usize,
    /// Connected pieces (through shared edges).
    pub components: usize,
}

impl Closedness {
    /// A closed, oriented 2-manifold without degenerate triangles, each
    /// piece a sphere (Euler characteristic 2 per piece): a slab of a fault
    /// clipped and cut stays a ball, so a handle or a hole is a defect.
    pub fn is_closed_spheres(&self) -> bool {
        self.unpaired_edges == 0
            && self.misoriented_edges == 0
            && self.zero_area == 0
            && self.faces > 0
            && self.vertices as i64 - self.edges as i64 + self.faces as i64
                == 2 * self.components as i64
    }
}

/// Welds equal f32 positions and counts what a closed body must not have.
pub fn closedness(part: &Part) -> Closedness {
    let mut ids: std::collections::BTreeMap<[u32; 3], u32> = Default::default();
    let weld: Vec<u32> = part
        .local
        .iter()
        .map(|p| {
            let n = ids.len() as u32;
            *ids.entry(p.map(f32::to_bits)).or_insert(n)
        })
        .collect();
    let mut directed: std::collections::BTreeMap<(u32, u32), u32> = Default::default();
    let mut zero_area = 0;
    let mut parent: Vec<u32> = (0..ids.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for t in &part.triangles {
        let w = t.map(|v| weld[v as usize]);
        let [a, b, c] = t.map(|v| part.local[v as usize].map(f64::from));
        let n = cross(sub(b, a), sub(c, a));
        if w[0] == w[1] || w[1] == w[2] || w[2] == w[0] || n == [0.0; 3] {
            zero_area += 1;
        }
        for k in 0..3 {
            *directed.entry((w[k], w[(k + 1) % 3])).or_default() += 1;
            let (x, y) = (find(&mut parent, w[k]), find(&mut parent, w[(k + 1) % 3]));
            parent[x as usize] = y;
        }
    }
    let mut undirected: std::collections::BTreeMap<(u32, u32), u32> = Default::default();
    let mut misoriented = 0;
    for (&(a, b), &n) in &directed {
        if n > 1 {
            misoriented += 1;
        }
        *undirected.entry((a.min(b), a.max(b))).or_default() += n;
    }
    let used: std::collections::BTreeSet<u32> = weld.iter().copied().collect();
    let components = used
        .iter()
        .map(|&v| find(&mut parent, v))
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    Closedness {
        vertices: used.len(),
        edges: undirected.len(),
        faces: part.triangles.len(),
        unpaired_edges: undirected.values().filter(|&&n| n != 2).count(),
        misoriented_edges: misoriented,
        zero_area,
        components,
    }
}

// ---- distances to emitted faces -------------------------------------------------

/// The point of triangle `abc` closest to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
pub fn closest_on_triangle(p: P, a: P, b: P, c: P) -> P {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return add(b, scale(sub(c, b), w));
    }
    let denom = 1.0 / (va + vb + vc);
    add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)))
}

/// The triangles of some parts in a uniform grid of cells, for distance
/// queries within a radius.
pub struct Surface {
    triangles: Vec<[P; 3]>,
    normals: Vec<P>,
    /// How far each triangle may lie from the curved face it is a chord of:
    /// L θ / 8 for its longest edge L and the largest angle θ between its
    /// vertices' emitted normals (a circle's sagitta, L² / 8R, with θ = L/R).
    sagittas: Vec<f64>,
    cell: f64,
    lo: P,
    // Only looked up, never iterated: a hash map is fine here.
    cells: std::collections::HashMap<[i64; 3], Vec<u32>>,
}

impl Surface {
    /// Every triangle of `parts`, in model coordinates (relative to the
    /// origin, to keep f64 precision), in cells of `cell`.
    pub fn new<'a>(parts: impl IntoIterator<Item = &'a Part>, cell: f64) -> Self {
        let mut triangles = Vec::new();
        let mut sagittas = Vec::new();
        for p in parts {
            for t in &p.triangles {
                let c = t.map(|v| p.local[v as usize].map(f64::from));
                let n = t.map(|v| p.normals[v as usize].map(f64::from));
                let longest = (0..3)
                    .map(|k| dot(sub(c[k], c[(k + 1) % 3]), sub(c[k], c[(k + 1) % 3])).sqrt())
                    .fold(0.0, f64::max);
                let angle = (0..3)
                    .map(|k| dot(n[k], n[(k + 1) % 3]).clamp(-1.0, 1.0).acos())
                    .fold(0.0, f64::max);
                sagittas.push(longest * angle / 8.0);
                triangles.push(c);
            }
        }
        let lo = triangles
            .iter()
            .flatten()
            .fold([f64::INFINITY; 3], |m, p| [0, 1, 2].map(|k| m[k].min(p[k])));
        let mut s = Surface {
            normals: triangles
                .iter()
                .map(|[a, b, c]| {
                    let n = cross(sub(*b, *a), sub(*c, *a));
                    let l = dot(n, n).sqrt();
                    if l > 0.0 {
                        scale(n, 1.0 / l)
                    } else {
                        n
                    }
                })
                .collect(),
            triangles,
            sagittas,
            cell,
            lo,
            cells: Default::default(),
        };
        for (i, t) in s.triangles.iter().enumerate() {
            let (a, b) = (s.key(bbox_lo(t)), s.key(bbox_hi(t)));
            for x in a[0]..=b[0] {
                for y in a[1]..=b[1] {
                    for z in a[2]..=b[2] {
                        s.cells.entry([x, y, z]).or_default().push(i as u32);
                    }
                }
            }
        }
        s
    }

    fn key(&self, p: P) -> [i64; 3] {
        [0, 1, 2].map(|k| ((p[k] - self.lo[k]) / self.cell).floor() as i64)
    }

    /// The distance from `p` (relative to the origin) to the nearest
    /// triangle within one cell, with that triangle's unit normal and its
    /// sagitta.
    pub fn nearest(&self, p: P) -> Option<(f64, P, f64)> {
        let k = self.key(p);
        let mut best: Option<(f64, P, f64)> = None;
        for x in k[0] - 1..=k[0] + 1 {
            for y in k[1] - 1..=k[1] + 1 {
                for z in k[2] - 1..=k[2] + 1 {
                    for &i in self.cells.get(&[x, y, z]).into_iter().flatten() {
                        let [a, b, c] = self.triangles[i as usize];
                        let q = closest_on_triangle(p, a, b, c);
                        let d = dot(sub(p, q), sub(p, q)).sqrt();
                        if d <= self.cell && best.is_none_or(|(bd, _, _)| d < bd) {
                            let i = i as usize;
                            best = Some((d, self.normals[i], self.sagittas[i]));
                        }
                    }
                }
            }
        }
        best
    }
}

fn bbox_lo(t: &[P; 3]) -> P {
    [0, 1, 2].map(|k| t[0][k].min(t[1][k]).min(t[2][k]))
}

fn bbox_hi(t: &[P; 3]) -> P {
    [0, 1, 2].map(|k| t[0][k].max(t[1][k]).max(t[2][k]))
}

/// The border of a part cut by a younger fault, as the emitted files show it:
/// the vertices of its cap, which lie on a face of the younger fault. A cap
/// vertex is within `near` of the younger fault's emitted triangles (and
/// within a cell) and its emitted normal is that face's normal (to 3°,
/// either way: the cap faces out of the cut part, the younger fault's face
/// out of the younger fault; a later drag turns both a little), which the
/// older fault's own sheets and sides, crossing at an angle, are not.
/// Returns each border vertex's distance to the younger fault's faces, less
/// the sagitta of the nearest face triangle (the distance the emitted chord
/// can add to a point on the exact face), not below zero.
///
/// An open surface (thickness 0) has no cap: its border is its rim where it
/// meets the younger fault, the vertices on edges of one triangle only.
pub fn border_distances(part: &Part, younger: &Surface, near: f64) -> Vec<f64> {
    let rim = (part.thickness == 0.0).then(|| rim_vertices(part));
    let mut out = Vec::new();
    for (v, p) in part.local.iter().enumerate() {
        let p = p.map(f64::from);
        let Some((d, n, sagitta)) = younger.nearest(p) else {
            continue;
        };
        let m = part.normals[v].map(f64::from);
        let candidate = match &rim {
            Some(rim) => rim.contains(&part.local[v].map(f32::to_bits)),
            None => dot(m, n).abs() >= 3f64.to_radians().cos(),
        };
        if d <= near && candidate {
            out.push((d - sagitta).max(0.0));
        }
    }
    out
}

/// The positions (as f32 bits) on edges used by one triangle only.
fn rim_vertices(part: &Part) -> std::collections::BTreeSet<[u32; 3]> {
    let key = |v: u32| part.local[v as usize].map(f32::to_bits);
    let mut edges: std::collections::BTreeMap<([u32; 3], [u32; 3]), u32> = Default::default();
    for t in &part.triangles {
        for k in 0..3 {
            let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    edges
        .into_iter()
        .filter(|&(_, n)| n == 1)
        .flat_map(|((a, b), _)| [a, b])
        .collect()
}

// ---- the manifest as a generic RON value ------------------------------------------

/// A field of a RON struct (parsed generically: a map keyed by field name).
pub fn field<'a>(v: &'a ron::Value, name: &str) -> &'a ron::Value {
    match v {
        ron::Value::Map(m) => m
            .get(&ron::Value::String(name.to_string()))
            .unwrap_or_else(|| panic!("no field `{name}` in {v:?}")),
        _ => panic!("not a struct: {v:?}"),
    }
}

/// The value inside `Some(..)`, or `None`.
pub fn some(v: &ron::Value) -> Option<&ron::Value> {
    match v {
        ron::Value::Option(o) => o.as_deref(),
        _ => panic!("not an option: {v:?}"),
    }
}

pub fn num(v: &ron::Value) -> f64 {
    match v {
        ron::Value::Number(n) => n.into_f64(),
        _ => panic!("not a number: {v:?}"),
    }
}

pub fn string(v: &ron::Value) -> &str {
    match v {
        ron::Value::String(s) => s,
        _ => panic!("not a string: {v:?}"),
    }
}

pub fn seq(v: &ron::Value) -> &[ron::Value] {
    match v {
        ron::Value::Seq(s) => s,
        _ => panic!("not a sequence: {v:?}"),
    }
}

/// A manifest's text parsed as a generic value.
pub fn read_manifest(bytes: &[u8]) -> ron::Value {
    ron::from_str(std::str::from_utf8(bytes).expect("UTF-8")).expect("the manifest parses")
}

// ---- the offset across a cut ----------------------------------------------------

/// A plane fitted to points by least squares: a point on it (the centroid)
/// and its unit normal (the covariance's smallest eigenvector), with the
/// largest distance of a point from it.
pub struct Plane {
    pub point: P,
    pub normal: P,
    pub residual: f64,
}

pub fn fit_plane(points: &[P]) -> Option<Plane> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let c = scale(points.iter().fold([0.0; 3], |s, &p| add(s, p)), 1.0 / n);
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    for &p in points {
        let d = nalgebra::Vector3::from(sub(p, c));
        m += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(m);
    let k = eig.eigenvalues.imin();
    let e = eig.eigenvectors.column(k);
    let normal = [e[0], e[1], e[2]];
    let residual = points
        .iter()
        .map(|&p| dot(sub(p, c), normal).abs())
        .fold(0.0, f64::max);
    Some(Plane {
        point: c,
        normal,
        residual,
    })
}

/// The mid-plane of a planar fault body's part from its two sheets: the
/// vertices whose emitted normal is within 2° of the body's normal either
/// way, `keep` choosing among them; the body normal is the principal axis
/// of the emitted normals. Returns the mid-plane with the larger residual of
/// the two sheets' fits.
pub fn mid_plane(part: &Part, keep: impl Fn(P) -> bool) -> Option<Plane> {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    for n in &part.normals {
        let n = nalgebra::Vector3::new(n[0] as f64, n[1] as f64, n[2] as f64);
        m += n * n.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(m);
    let e = eig.eigenvectors.column(eig.eigenvalues.imax());
    let mut axis = [e[0], e[1], e[2]];
    // The caps and sides tilt the principal axis by a few degrees: refine it
    // as the mean normal of the vertices within 15° of it, either way.
    let rough = 15f64.to_radians().cos();
    let mut sum = [0.0; 3];
    for n in &part.normals {
        let n = n.map(f64::from);
        let c = dot(n, axis);
        if c.abs() >= rough {
            sum = add(sum, scale(n, c.signum()));
        }
    }
    axis = scale(sum, 1.0 / dot(sum, sum).sqrt());
    let cos = 2f64.to_radians().cos();
    let sheet = |sign: f64| -> Vec<P> {
        (0..part.local.len())
            .filter(|&v| sign * dot(part.normals[v].map(f64::from), axis) >= cos)
            .map(|v| part.local[v].map(f64::from))
            .filter(|&p| keep(p))
            .collect()
    };
    let (upper, lower) = (fit_plane(&sheet(1.0))?, fit_plane(&sheet(-1.0))?);
    let normal = if dot(upper.normal, axis) < 0.0 {
        scale(upper.normal, -1.0)
    } else {
        upper.normal
    };
    Some(Plane {
        point: scale(add(upper.point, lower.point), 0.5),
        normal,
        residual: upper.residual.max(lower.residual),
    })
}

/// The offset a cut made, measured on the emitted parts of planar faults:
/// the older fault's hanging-wall and footwall parts (`hw`, `fw`: the same
/// sides of every other fault) each give a mid-plane, fitted where the drag
/// cannot reach (`beyond` from the younger fault's mid-plane `y`, up to
/// `window` further); their traces on `y` are parallel lines, whose distance
/// is the displacement normal to the older fault over the sine of the angle
/// between the faults. Returns the offset and the fits' largest residual.
pub fn planar_offset(
    hw: &Part,
    fw: &Part,
    y: &Plane,
    beyond: f64,
    window: f64,
) -> Option<(f64, f64)> {
    let band = |p: P| {
        let d = dot(sub(p, y.point), y.normal).abs();
        d >= beyond && d <= beyond + window
    };
    let (h, f) = (mid_plane(hw, band)?, mid_plane(fw, band)?);
    let n = f.normal;
    let shift = dot(sub(h.point, f.point), n);
    let cos = dot(n, y.normal);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    Some((shift.abs() / sin, h.residual.max(f.residual)))
}

/// Connected pieces of a mesh through shared edges, vertices welded by
/// exact position (the f64 mesh of the library, before any glb).
pub fn pieces(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> usize {
    let mut ids: std::collections::BTreeMap<[u64; 3], usize> = Default::default();
    let weld: Vec<usize> = positions
        .iter()
        .map(|p| {
            let n = ids.len();
            *ids.entry(p.map(f64::to_bits)).or_insert(n)
        })
        .collect();
    let mut parent: Vec<usize> = (0..ids.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut used = std::collections::BTreeSet::new();
    for t in triangles {
        let w = t.map(|v| weld[v as usize]);
        used.extend(w);
        for k in 0..3 {
            let (a, b) = (find(&mut parent, w[k]), find(&mut parent, w[(k + 1) % 3]));
            parent[a] = b;
        }
    }
    used.into_iter()
        .map(|v| find(&mut parent, v))
        .collect::<std::collections::BTreeSet<_>>()
        .len()
}

/// A closed, consistently oriented torus (`nu` x `nv` quads, radii `big`
/// and `small`): a closed manifold with Euler characteristic 0, the broken
/// input for a check that only asks for an even one.
pub fn torus(nu: usize, nv: usize, big: f64, small: f64) -> faultline::geometry::mesh::TriMesh {
    let mut m = faultline::geometry::mesh::TriMesh::default();
    for i in 0..nu {
        for j in 0..nv {
            let (a, b) = (
                std::f64::consts::TAU * i as f64 / nu as f64,
                std::f64::consts::TAU * j as f64 / nv as f64,
            );
            let r = big + small * b.cos();
            m.positions
                .push([r * a.cos(), r * a.sin(), small * b.sin()]);
            m.normals
                .push([b.cos() * a.cos(), b.cos() * a.sin(), b.sin()]);
        }
    }
    let at = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    for i in 0..nu {
        for j in 0..nv {
            let (p, q, r, s) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            m.triangles.push([p, q, r]);
            m.triangles.push([p, r, s]);
        }
    }
    m
}
