//! The SVG profile back end: networks built by hand (sheared boxes as fault
//! zones, an annulus with a hole, an open sheet), drawn in plan and in
//! vertical section, checked as XML and against their sections.
//!
//! With FAULTLINE_SVG_OUT=DIR the drawings are also written to DIR, for
//! `scripts/render-svg.sh`.

mod common;
use common::part;

use faultline::construct::named::{ModelInfo, Network};
use faultline::emit::svg::{default_scale, text_width, SvgOptions};
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::section::{section_mesh, ProfileSpec, SectionPlane, Shape};

/// The drawing of a network built by hand, by fault name.
fn profile_svg(net: &Network, profile: &ProfileSpec, options: &SvgOptions) -> String {
    faultline::emit::svg::profile_svg(&net.typed(), profile, options)
}

// ---- meshes and networks --------------------------------------------------------

fn quad(mesh: &mut TriMesh, q: [[f64; 3]; 4]) {
    let base = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&q);
    mesh.normals.extend([[0.0, 0.0, 1.0]; 4]);
    mesh.triangles.push([base, base + 1, base + 2]);
    mesh.triangles.push([base, base + 2, base + 3]);
}

/// The unit cube, each face its own vertices, mapped by an affine `map` of
/// positive determinant: a closed body with planar faces.
fn body(map: impl Fn([f64; 3]) -> [f64; 3]) -> TriMesh {
    let mut mesh = TriMesh::default();
    for axis in 0..3 {
        for side in [false, true] {
            let (u, v) = if side {
                ((axis + 1) % 3, (axis + 2) % 3)
            } else {
                ((axis + 2) % 3, (axis + 1) % 3)
            };
            let at = |a: f64, b: f64| {
                let mut p = [0.0; 3];
                p[axis] = if side { 1.0 } else { 0.0 };
                p[u] = a;
                p[v] = b;
                map(p)
            };
            quad(
                &mut mesh,
                [at(0.0, 0.0), at(1.0, 0.0), at(1.0, 1.0), at(0.0, 1.0)],
            );
        }
    }
    mesh
}

/// A fault zone striking north, dipping east: x = x0 + k z, `thick` wide in x.
fn dipping_ns(x0: f64, k: f64, thick: f64, (y0, y1): (f64, f64), (z0, z1): (f64, f64)) -> TriMesh {
    body(|[s, t, r]| {
        let z = z0 + r * (z1 - z0);
        [x0 + k * z + (s - 0.5) * thick, y0 + t * (y1 - y0), z]
    })
}

/// A fault zone striking east: y = y0 + k z, `thick` wide in y, over x0..x1.
fn dipping_ew(y0: f64, k: f64, thick: f64, (x0, x1): (f64, f64), (z0, z1): (f64, f64)) -> TriMesh {
    body(|[s, t, r]| {
        let z = z0 + r * (z1 - z0);
        [x0 + s * (x1 - x0), y0 + k * z + (t - 0.5) * thick, z]
    })
}

/// A prism between two circles about `c`: a body with a hole in plan.
fn annulus(c: [f64; 2], r_out: f64, r_in: f64, z0: f64, z1: f64, n: usize) -> TriMesh {
    let ring = |r: f64| -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect()
    };
    let (outer, inner) = (ring(r_out), ring(r_in));
    let p = |q: [f64; 2], z: f64| [q[0], q[1], z];
    let mut mesh = TriMesh::default();
    for i in 0..n {
        let j = (i + 1) % n;
        let (o0, o1, i0, i1) = (outer[i], outer[j], inner[i], inner[j]);
        quad(&mut mesh, [p(o0, z1), p(o1, z1), p(i1, z1), p(i0, z1)]);
        quad(&mut mesh, [p(i0, z0), p(i1, z0), p(o1, z0), p(o0, z0)]);
        quad(&mut mesh, [p(o0, z0), p(o1, z0), p(o1, z1), p(o0, z1)]);
        quad(&mut mesh, [p(i1, z0), p(i0, z0), p(i0, z1), p(i1, z1)]);
    }
    mesh
}

/// An open, curved, steep sheet x = x0 + 0.15 y + 20 sin(z / 60), on a grid.
fn sheet(x0: f64, (y0, y1): (f64, f64), (z0, z1): (f64, f64)) -> TriMesh {
    let (ny, nz) = (12, 8);
    let mut mesh = TriMesh::default();
    for i in 0..=ny {
        for j in 0..=nz {
            let y = y0 + (y1 - y0) * i as f64 / ny as f64;
            let z = z0 + (z1 - z0) * j as f64 / nz as f64;
            mesh.positions
                .push([x0 + 0.15 * y + 20.0 * (z / 60.0).sin(), y, z]);
            mesh.normals.push([1.0, 0.0, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (i * (nz + 1) + j) as u32;
    for i in 0..ny {
        for j in 0..nz {
            mesh.triangles
                .push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            mesh.triangles
                .push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    mesh
}

fn translated(mut mesh: TriMesh, d: [f64; 3]) -> TriMesh {
    for p in &mut mesh.positions {
        for k in 0..3 {
            p[k] += d[k];
        }
    }
    mesh
}

/// Five faults in a 1000 x 600 x 300 m block: F1 a zone dipping east, F2
/// cut into two parts by it, F3 an open sheet, F4 a ring (a hole in plan),
/// F5 a small deep body that the plan at z = 150 misses.
fn network() -> Network {
    Network {
        info: ModelInfo {
            name: Some("Demo".to_string()),
            units: "m".to_string(),
            crs: Some("EPSG:32633".to_string()),
            origin: [0.0, 0.0, 0.0],
            bounds: ([0.0, 0.0, 0.0], [1000.0, 600.0, 300.0]),
            tolerance: 0.01,
        },
        order: ["F1", "F2", "F3", "F4", "F5"].map(String::from).to_vec(),
        parts: vec![
            part(
                "F1",
                "F1",
                [0.85, 0.2, 0.15],
                20.0,
                dipping_ns(250.0, 0.4, 20.0, (0.0, 600.0), (0.0, 300.0)),
            ),
            part(
                "F2/west",
                "F2",
                [0.2, 0.4, 0.85],
                16.0,
                dipping_ew(300.0, 0.3, 16.0, (0.0, 240.0), (0.0, 300.0)),
            ),
            part(
                "F2/east",
                "F2",
                [0.2, 0.4, 0.85],
                16.0,
                dipping_ew(330.0, 0.3, 16.0, (380.0, 1000.0), (0.0, 300.0)),
            ),
            part(
                "F3",
                "F3",
                [0.1, 0.6, 0.3],
                0.0,
                sheet(620.0, (0.0, 600.0), (0.0, 300.0)),
            ),
            part(
                "F4",
                "F4",
                [0.95, 0.65, 0.1],
                40.0,
                annulus([820.0, 470.0], 90.0, 45.0, 60.0, 280.0, 24),
            ),
            part(
                "F5",
                "F5",
                [0.55, 0.3, 0.7],
                30.0,
                body(|[s, t, r]| [480.0 + 50.0 * s, 260.0 + 40.0 * t, 10.0 + 60.0 * r]),
            ),
        ],
    }
}

fn plan() -> ProfileSpec {
    ProfileSpec {
        name: "Plan 150".to_string(),
        exaggeration: 1.0,
        kind: SectionPlane::Elevation(150.0),
    }
}

fn vertical() -> ProfileSpec {
    ProfileSpec {
        name: "A-A'".to_string(),
        exaggeration: 1.0,
        kind: SectionPlane::Vertical {
            from: [50.0, 60.0],
            to: [950.0, 460.0],
        },
    }
}

/// Draws, and writes the drawing to `$FAULTLINE_SVG_OUT/<tag>-<profile>.svg`
/// when that is set.
fn draw(tag: &str, net: &Network, profile: &ProfileSpec, options: &SvgOptions) -> String {
    let svg = profile_svg(net, profile, options);
    if let Ok(dir) = std::env::var("FAULTLINE_SVG_OUT") {
        let name: String = format!("{tag}-{}", profile.name)
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let _ = std::fs::create_dir_all(&dir);
        let _ = std::fs::write(format!("{dir}/{name}.svg"), &svg);
    }
    svg
}

// ---- a small XML reader ---------------------------------------------------------

#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    /// Text content directly inside (entities decoded).
    text: String,
    /// Attributes of the enclosing elements, innermost last.
    parents: Vec<Vec<(String, String)>>,
}

impl Element {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
    /// The attribute here or on the nearest enclosing element.
    fn inherited(&self, name: &str) -> Option<&str> {
        self.attr(name).or_else(|| {
            self.parents
                .iter()
                .rev()
                .find_map(|a| a.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str()))
        })
    }
    fn num(&self, name: &str) -> f64 {
        self.inherited(name)
            .unwrap_or_else(|| panic!("no {name} on {self:?}"))
            .parse()
            .unwrap()
    }
}

fn decode(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').ok_or("unterminated entity")? + i;
        out.push_str(match &rest[i + 1..end] {
            "amp" => "&",
            "lt" => "<",
            "gt" => ">",
            "quot" => "\"",
            "apos" => "'",
            e => return Err(format!("unknown entity &{e};")),
        });
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses the subset of XML the writer uses (a declaration, elements,
/// attributes, text, the five entities), checking that it is well formed:
/// one root, tags balanced, attributes quoted and unique, no raw `<` or `&`.
fn parse_xml(s: &str) -> Result<Vec<Element>, String> {
    let mut rest = s;
    if let Some(r) = rest.strip_prefix("<?xml") {
        let end = r.find("?>").ok_or("unterminated declaration")?;
        rest = &r[end + 2..];
    }
    let mut elements: Vec<Element> = Vec::new();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut roots = 0;
    while !rest.is_empty() {
        let lt = rest.find('<').unwrap_or(rest.len());
        let text = &rest[..lt];
        if text.contains('>') {
            return Err(format!("raw > in text {text:?}"));
        }
        let text = decode(text)?;
        match stack.last() {
            Some(&(_, i)) => elements[i].text.push_str(&text),
            None if text.trim().is_empty() => {}
            None => return Err(format!("text outside the root: {text:?}")),
        }
        rest = &rest[lt..];
        if rest.is_empty() {
            break;
        }
        let gt = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let (open, _) = stack.pop().ok_or("close without open")?;
            if open != name {
                return Err(format!("</{name}> closes <{open}>"));
            }
            continue;
        }
        let (tag, empty) = match tag.strip_suffix('/') {
            Some(t) => (t, true),
            None => (tag, false),
        };
        let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
        let name = &tag[..name_end];
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') {
            return Err(format!("bad tag name {name:?}"));
        }
        let mut attrs = Vec::new();
        let mut a = tag[name_end..].trim_start();
        while !a.is_empty() {
            let eq = a
                .find('=')
                .ok_or(format!("attribute without value in <{name}>"))?;
            let an = a[..eq].trim();
            if !an
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':')
            {
                return Err(format!("bad attribute name {an:?}"));
            }
            let v = a[eq + 1..]
                .strip_prefix('"')
                .ok_or(format!("unquoted attribute {an}"))?;
            let close = v.find('"').ok_or("unterminated attribute")?;
            let value = &v[..close];
            if value.contains('<') {
                return Err(format!("raw < in attribute {an}"));
            }
            if attrs.iter().any(|(n, _): &(String, String)| n == an) {
                return Err(format!("duplicate attribute {an} in <{name}>"));
            }
            attrs.push((an.to_string(), decode(value)?));
            a = v[close + 1..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        let parents = stack
            .iter()
            .map(|&(_, i)| elements[i].attrs.clone())
            .collect();
        elements.push(Element {
            name: name.to_string(),
            attrs,
            text: String::new(),
            parents,
        });
        if !empty {
            stack.push((name.to_string(), elements.len() - 1));
        }
    }
    if let Some((open, _)) = stack.pop() {
        return Err(format!("<{open}> not closed"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(elements)
}

fn hex(c: [f64; 3]) -> String {
    let b = c.map(|v| (v * 255.0).round() as u8);
    format!("#{:02x}{:02x}{:02x}", b[0], b[1], b[2])
}

fn with_class<'a>(els: &'a [Element], class: &str) -> Vec<&'a Element> {
    els.iter()
        .filter(|e| e.attr("class") == Some(class))
        .collect()
}

/// The box of a label as the writer estimates it.
fn label_box(e: &Element) -> [f64; 4] {
    let (x, y, size) = (e.num("x"), e.num("y"), e.num("font-size"));
    let w = text_width(&e.text, size);
    [x, y - 0.8 * size, x + w, y + 0.25 * size]
}

// ---- tests ------------------------------------------------------------------------

#[test]
fn drawings_are_well_formed_xml_in_real_units() {
    let net = network();
    for profile in [plan(), vertical()] {
        let svg = draw("xml", &net, &profile, &SvgOptions::default());
        let els = parse_xml(&svg).unwrap_or_else(|e| panic!("{}: {e}\n{svg}", profile.name));
        let root = &els[0];
        assert_eq!(root.name, "svg");
        assert_eq!(root.attr("xmlns"), Some("http://www.w3.org/2000/svg"));
        let w = root.attr("width").unwrap();
        let h = root.attr("height").unwrap();
        assert!(w.ends_with("mm") && h.ends_with("mm"), "{w} {h}");
        let vb: Vec<f64> = root
            .attr("viewBox")
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(vb[2], w.trim_end_matches("mm").parse::<f64>().unwrap());
        assert_eq!(vb[3], h.trim_end_matches("mm").parse::<f64>().unwrap());
        // The default scale: the 1000 m frame (plan) at 1:4000 is 250 mm wide.
        let frame = with_class(&els, "frame");
        assert_eq!(frame.len(), 1);
        if profile.kind == plan().kind {
            assert_eq!(frame[0].num("width"), 250.0);
            assert_eq!(frame[0].num("height"), 150.0);
        }
        assert!(svg.contains(&format!("<title>{}</title>", "A-A&apos;")) || profile.name != "A-A'");
        let title = with_class(&els, "title");
        assert_eq!(title[0].text, profile.name);
        // Every number in the drawing has at most two decimals.
        for e in &els {
            for (n, v) in &e.attrs {
                if ["x", "y", "width", "height"].contains(&n.as_str()) && e.name != "svg" {
                    let dec = v.split('.').nth(1).map_or(0, str::len);
                    assert!(dec <= 2, "{n}={v}");
                }
            }
        }
    }
}

#[test]
fn a_path_per_polygon_in_the_part_colour() {
    let net = network();
    for profile in [plan(), vertical()] {
        let svg = draw("paths", &net, &profile, &SvgOptions::default());
        let els = parse_xml(&svg).unwrap();
        let bodies = with_class(&els, "body");
        let traces = with_class(&els, "trace");
        for p in &net.parts {
            let shape = if p.thickness > 0.0 {
                Shape::Body
            } else {
                Shape::Surface
            };
            let s = section_mesh(&p.mesh, &profile.kind, shape);
            let mine: Vec<_> = bodies
                .iter()
                .filter(|e| e.attr("data-part") == Some(&p.name))
                .collect();
            assert_eq!(mine.len(), s.polygons.len(), "{} {}", profile.name, p.name);
            for (e, poly) in mine.iter().zip(&s.polygons) {
                assert_eq!(e.attr("fill"), Some(hex(p.color).as_str()));
                assert_eq!(e.attr("fill-rule"), Some("evenodd"));
                assert_eq!(e.attr("data-fault"), Some(p.fault.as_str()));
                let d = e.attr("d").unwrap();
                assert_eq!(d.matches('M').count(), 1 + poly.holes.len());
                assert_eq!(d.matches('Z').count(), 1 + poly.holes.len());
            }
            let lines = traces
                .iter()
                .filter(|e| e.attr("data-part") == Some(&p.name))
                .count();
            assert_eq!(lines, s.polylines.len(), "{} {}", profile.name, p.name);
        }
        // The plan cuts F1, both parts of F2, F3 and F4 (with its hole), not F5.
        if profile.name == plan().name {
            let names: Vec<&str> = bodies.iter().filter_map(|e| e.attr("data-part")).collect();
            assert_eq!(names, ["F1", "F2/west", "F2/east", "F4"]);
            assert_eq!(traces.len(), 1);
            let ring = bodies
                .iter()
                .find(|e| e.attr("data-fault") == Some("F4"))
                .unwrap();
            assert_eq!(ring.attr("d").unwrap().matches('M').count(), 2);
        }
    }
}

#[test]
fn labels_do_not_overlap_and_stay_in_the_frame() {
    let net = network();
    for profile in [plan(), vertical()] {
        let svg = draw("labels", &net, &profile, &SvgOptions::default());
        let els = parse_xml(&svg).unwrap();
        let frame = with_class(&els, "frame")[0];
        let (fx, fy) = (frame.num("x"), frame.num("y"));
        let (fx1, fy1) = (fx + frame.num("width"), fy + frame.num("height"));
        let labels = with_class(&els, "label");
        let boxes: Vec<[f64; 4]> = labels.iter().map(|e| label_box(e)).collect();
        for (i, a) in boxes.iter().enumerate() {
            assert!(a[0] >= fx && a[2] <= fx1 && a[1] >= fy && a[3] <= fy1);
            for b in &boxes[..i] {
                let overlap = a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
                assert!(!overlap, "{}: {a:?} overlaps {b:?}", profile.name);
            }
        }
        // One label per fault the profile cuts, in construction order.
        let faults: Vec<&str> = labels.iter().map(|e| e.text.as_str()).collect();
        let want: &[&str] = if profile.name == plan().name {
            &["F1", "F2", "F3", "F4"]
        } else {
            &["F1", "F2", "F3", "F4", "F5"]
        };
        assert_eq!(faults, want, "{}", profile.name);
    }
}

#[test]
fn crowded_labels_never_overlap() {
    // Twenty thin parallel zones 12 m apart: their labels cannot all sit by them.
    let mut net = network();
    net.order.clear();
    net.parts.clear();
    for i in 0..20 {
        let name = format!("Fault number {i}");
        net.order.push(name.clone());
        net.parts.push(part(
            &name,
            &name,
            [0.1 * (i % 10) as f64, 0.5, 0.5],
            4.0,
            dipping_ns(
                300.0 + 12.0 * i as f64,
                0.0,
                4.0,
                (100.0, 500.0),
                (0.0, 300.0),
            ),
        ));
    }
    for profile in [plan(), vertical()] {
        let svg = draw("crowded", &net, &profile, &SvgOptions::default());
        let els = parse_xml(&svg).unwrap();
        let boxes: Vec<[f64; 4]> = with_class(&els, "label")
            .iter()
            .map(|e| label_box(e))
            .collect();
        assert!(boxes.len() >= 5, "{}", boxes.len());
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[..i] {
                assert!(!(a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]));
            }
        }
    }
}

/// The legend's name texts, in document order.
fn legend_texts(els: &[Element]) -> Vec<&Element> {
    els.iter()
        .filter(|e| {
            e.name == "text"
                && e.parents
                    .iter()
                    .any(|p| p.iter().any(|(n, v)| n == "class" && v == "legend"))
                && e.attr("data-fault").is_some()
        })
        .collect()
}

#[test]
fn legend_lists_the_faults_shown_in_construction_order() {
    let mut net = network();
    // Construction order differs from the parts' and the names' order.
    net.order = ["F3", "F1", "F5", "F2", "F4"].map(String::from).to_vec();
    let svg = draw("legend", &net, &plan(), &SvgOptions::default());
    let els = parse_xml(&svg).unwrap();
    let names: Vec<&str> = legend_texts(&els).iter().map(|e| e.text.as_str()).collect();
    // F5 is not in the plan at z = 150: not listed.
    assert_eq!(names, ["F3", "F1", "F2", "F4"]);
    let svg = draw("legend", &net, &vertical(), &SvgOptions::default());
    let els = parse_xml(&svg).unwrap();
    let names: Vec<&str> = legend_texts(&els).iter().map(|e| e.text.as_str()).collect();
    assert_eq!(names, ["F3", "F1", "F5", "F2", "F4"]);
}

#[test]
fn a_long_legend_goes_in_columns_within_the_drawing() {
    // Ninety thin zones across the plan: one column would be 450 mm tall.
    let mut net = network();
    net.order.clear();
    net.parts.clear();
    for i in 0..90 {
        let name = format!("F{i:02}");
        net.order.push(name.clone());
        net.parts.push(part(
            &name,
            &name,
            [0.01 * i as f64, 0.5, 0.5],
            2.0,
            dipping_ns(
                100.0 + 9.0 * i as f64,
                0.0,
                2.0,
                (50.0, 550.0),
                (0.0, 300.0),
            ),
        ));
    }
    let svg = draw("columns", &net, &plan(), &SvgOptions::default());
    let els = parse_xml(&svg).unwrap();
    let texts = legend_texts(&els);
    let names: Vec<&str> = texts.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(names, net.order);
    // Nothing of the legend below the scale bar's row, no entries overlapping.
    let frame = with_class(&els, "frame")[0];
    let bottom = frame.num("y") + frame.num("height") + 24.0;
    let svg_el = els.iter().find(|e| e.name == "svg").unwrap();
    let height: f64 = svg_el
        .attr("viewBox")
        .unwrap()
        .split(' ')
        .nth(3)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        height <= bottom + 8.0 + 1e-9,
        "{height} > {bottom} + margin"
    );
    let boxes: Vec<[f64; 4]> = texts
        .iter()
        .map(|e| {
            let (x, y) = (e.num("x"), e.num("y"));
            [x - 7.0, y - 2.5, x + text_width(&e.text, 3.0), y + 2.3]
        })
        .collect();
    for (i, a) in boxes.iter().enumerate() {
        assert!(a[3] <= bottom, "{:?} below {bottom}", a);
        for b in &boxes[..i] {
            assert!(!(a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]));
        }
    }
    let mut columns: Vec<i64> = boxes.iter().map(|b| (b[0] * 100.0) as i64).collect();
    columns.dedup();
    assert!(columns.len() >= 2, "{columns:?}");
}

/// A segment on paper.
type Segment = ([f64; 2], [f64; 2]);

/// The segments of a path's data ("M x yL x y ... Z").
fn path_segments(d: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for piece in d.split('M').filter(|p| !p.is_empty()) {
        let closed = piece.ends_with('Z');
        let pts: Vec<[f64; 2]> = piece
            .trim_end_matches('Z')
            .split('L')
            .map(|xy| {
                let mut it = xy.split(' ').map(|v| v.parse::<f64>().unwrap());
                [it.next().unwrap(), it.next().unwrap()]
            })
            .collect();
        for w in pts.windows(2) {
            out.push((w[0], w[1]));
        }
        if closed && pts.len() > 2 {
            out.push((pts[pts.len() - 1], pts[0]));
        }
    }
    out
}

/// Whether segment a-b comes into the box (x0, y0, x1, y1), sampled every
/// 0.05 mm.
fn segment_meets_box(a: [f64; 2], b: [f64; 2], r: [f64; 4]) -> bool {
    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.05).ceil().max(1.0) as usize;
    (0..=n).any(|i| {
        let t = i as f64 / n as f64;
        let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        p[0] >= r[0] && p[0] <= r[2] && p[1] >= r[1] && p[1] <= r[3]
    })
}

#[test]
fn a_label_beside_its_trace_is_clear_of_other_faults_lines() {
    // A north-south trace crossing an east-west zone at the trace's middle,
    // where its label is tried first; and the demo network's crossings.
    let mut cross = network();
    cross.order = vec!["NS".to_string(), "EW".to_string()];
    cross.parts = vec![
        // A trace through (500, 300) at z = 150, the middle of its length.
        part(
            "NS",
            "NS",
            [0.8, 0.2, 0.2],
            0.0,
            sheet(
                500.0 - 45.0 - 20.0 * 2.5f64.sin(),
                (0.0, 600.0),
                (0.0, 300.0),
            ),
        ),
        part(
            "EW",
            "EW",
            [0.2, 0.2, 0.8],
            4.0,
            dipping_ew(300.0, 0.0, 4.0, (0.0, 1000.0), (0.0, 300.0)),
        ),
    ];
    let demo = network();
    for (tag, net, profile) in [
        ("own-band-cross", &cross, plan()),
        ("own-band", &demo, plan()),
        ("own-band", &demo, vertical()),
    ] {
        let svg = draw(tag, net, &profile, &SvgOptions::default());
        let els = parse_xml(&svg).unwrap();
        let lines: Vec<(&str, Segment)> = els
            .iter()
            .filter(|e| matches!(e.attr("class"), Some("body" | "trace")))
            .flat_map(|e| {
                let f = e.attr("data-fault").unwrap();
                path_segments(e.attr("d").unwrap())
                    .into_iter()
                    .map(move |s| (f, s))
            })
            .collect();
        let leaders: Vec<&str> = els
            .iter()
            .filter(|e| {
                e.name == "path"
                    && e.parents
                        .iter()
                        .any(|p| p.iter().any(|(n, v)| n == "class" && v == "leaders"))
            })
            .filter_map(|e| e.attr("data-fault"))
            .collect();
        let labels = with_class(&els, "label");
        assert!(!labels.is_empty());
        for l in labels {
            let fault = l.attr("data-fault").unwrap();
            if leaders.contains(&fault) {
                continue;
            }
            let b = label_box(l);
            let near = [b[0] - 1.4, b[1] - 1.4, b[2] + 1.4, b[3] + 1.4];
            for (f, (p, q)) in &lines {
                assert!(
                    *f == fault || !segment_meets_box(*p, *q, near),
                    "{}: the label of {fault} is by a line of {f}",
                    profile.name
                );
            }
        }
    }
}

#[test]
fn drawings_are_deterministic() {
    let net = network();
    for profile in [plan(), vertical()] {
        let a = profile_svg(&net, &profile, &SvgOptions::default());
        let b = profile_svg(&net.clone(), &profile.clone(), &SvgOptions::default());
        assert_eq!(a, b);
    }
}

/// Moving F4 changes F4's lines; another fault's only as far as its label
/// makes way for F4's new position (labels avoid other faults' fills and
/// lines), and in the plan, where F4 is far from the other labels, nothing else.
#[test]
fn moving_one_part_changes_only_its_fault_lines() {
    let net = network();
    let mut moved = net.clone();
    let f4 = moved.parts.iter_mut().find(|p| p.name == "F4").unwrap();
    f4.mesh = translated(f4.mesh.clone(), [-25.0, -10.0, 5.0]);
    for profile in [plan(), vertical()] {
        let a = profile_svg(&net, &profile, &SvgOptions::default());
        let b = profile_svg(&moved, &profile, &SvgOptions::default());
        assert_ne!(a, b);
        let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
        assert_eq!(la.len(), lb.len());
        let mut others = 0;
        for (x, y) in la.iter().zip(&lb) {
            if x == y {
                continue;
            }
            let f4 = x.contains(r#"data-fault="F4""#) && y.contains(r#"data-fault="F4""#);
            let label = x.starts_with(r#"<text class="label""#)
                && y.starts_with(r#"<text class="label""#)
                && x[..x.find(" x=").unwrap()] == y[..y.find(" x=").unwrap()];
            assert!(
                f4 || label,
                "{}: a line of another fault changed:\n{x}\n{y}",
                profile.name
            );
            if !f4 {
                others += 1;
            }
        }
        if profile.name == plan().name {
            assert_eq!(others, 0);
        }
    }
    // Moving a part far from everything else's labels, by a whole box: only its lines.
    let mut far = net.clone();
    let f5 = far.parts.iter_mut().find(|p| p.name == "F5").unwrap();
    f5.mesh = translated(f5.mesh.clone(), [0.0, 0.0, 100.0]);
    let (a, b) = (
        profile_svg(&net, &plan(), &SvgOptions::default()),
        profile_svg(&far, &plan(), &SvgOptions::default()),
    );
    let not_f5 = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| !l.contains(r#"data-fault="F5""#))
            .map(String::from)
            .collect()
    };
    assert_eq!(not_f5(&a), not_f5(&b));
    assert_ne!(a, b, "F5 now reaches z = 150");
}

#[test]
fn scale_option_and_default_scale() {
    let net = network();
    let svg = draw(
        "scale",
        &net,
        &plan(),
        &SvgOptions {
            scale: Some(2000.0),
            ..SvgOptions::default()
        },
    );
    let els = parse_xml(&svg).unwrap();
    let frame = with_class(&els, "frame")[0];
    assert_eq!(frame.num("width"), 500.0);
    assert_eq!(frame.num("height"), 300.0);
    assert!(svg.contains("1:2000"));
    assert_eq!(default_scale(1000.0, 1000.0, 250.0), 4000.0);
    assert_eq!(default_scale(1100.0, 1000.0, 250.0), 5000.0);
    assert_eq!(default_scale(700.0, 1000.0, 250.0), 3000.0);
    assert_eq!(default_scale(3.0, 1000.0, 250.0), 12.5);
    // Feet: 1000 ft = 304.8 m.
    assert_eq!(default_scale(1000.0, 304.8, 250.0), 1250.0);
}

#[test]
fn text_is_escaped() {
    let mut net = network();
    let odd = "F<1> & \"Ω's\"";
    net.order[0] = odd.to_string();
    net.parts[0].fault = odd.to_string();
    net.parts[0].name = format!("{odd}/\u{1}part");
    net.info.name = Some("<model> & co".to_string());
    let profile = ProfileSpec {
        name: "x < y & \"z\"".to_string(),
        exaggeration: 1.0,
        kind: SectionPlane::Elevation(150.0),
    };
    let svg = draw("escaped", &net, &profile, &SvgOptions::default());
    let els = parse_xml(&svg).unwrap_or_else(|e| panic!("{e}\n{svg}"));
    let label = with_class(&els, "label")
        .into_iter()
        .find(|e| e.attr("data-fault") == Some(odd))
        .unwrap();
    assert_eq!(label.text, odd);
    assert_eq!(with_class(&els, "title")[0].text, profile.name);
    assert!(!svg.contains('\u{1}'));
}

#[test]
fn empty_and_degenerate_networks_still_draw() {
    let mut net = network();
    net.parts.clear();
    net.order.clear();
    for profile in [plan(), vertical()] {
        let svg = draw("empty", &net, &profile, &SvgOptions::default());
        parse_xml(&svg).unwrap();
    }
    net.info.bounds = ([5.0, 5.0, 5.0], [5.0, 5.0, 5.0]);
    net.info.tolerance = 0.0;
    let svg = profile_svg(
        &net,
        &ProfileSpec {
            name: "point".to_string(),
            exaggeration: 1.0,
            kind: SectionPlane::Vertical {
                from: [1.0, 1.0],
                to: [1.0, 1.0],
            },
        },
        &SvgOptions {
            scale: Some(f64::NAN),
            width_mm: -3.0,
        },
    );
    parse_xml(&svg).unwrap();
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
}

#[test]
fn snapshots_of_a_small_network() {
    let net = network();
    common::snapshots("svg", || {
        insta::assert_snapshot!(
            "plan",
            draw("snapshot", &net, &plan(), &SvgOptions::default())
        );
        insta::assert_snapshot!(
            "vertical",
            draw("snapshot", &net, &vertical(), &SvgOptions::default())
        );
    });
}

/// The x and y extents on paper of every section path of `els`.
fn drawn_extent(els: &[Element]) -> [f64; 4] {
    let mut r = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for e in els.iter().filter(|e| e.attr("data-part").is_some()) {
        let d = e.attr("d").unwrap_or_default();
        let nums: Vec<f64> = d
            .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        for p in nums.chunks(2) {
            r = [
                r[0].min(p[0]),
                r[1].min(p[1]),
                r[2].max(p[0]),
                r[3].max(p[1]),
            ];
        }
    }
    r
}

#[test]
fn an_exaggerated_section_stretches_elevations_and_says_so() {
    let net = network();
    let options = SvgOptions {
        scale: Some(2000.0),
        ..SvgOptions::default()
    };
    let flat = draw("true-scale", &net, &vertical(), &options);
    let tall = draw(
        "exaggerated",
        &net,
        &ProfileSpec {
            exaggeration: 2.0,
            ..vertical()
        },
        &options,
    );
    let (a, b) = (parse_xml(&flat).unwrap(), parse_xml(&tall).unwrap());
    let (fa, fb) = (with_class(&a, "frame")[0], with_class(&b, "frame")[0]);
    assert_eq!(fa.num("width"), fb.num("width"));
    assert!((fb.num("height") - 2.0 * fa.num("height")).abs() < 0.02);
    let top = fa.num("y");
    assert_eq!(top, fb.num("y"));
    let (ea, eb) = (drawn_extent(&a), drawn_extent(&b));
    assert!(ea[0].is_finite(), "the section shows something");
    assert!((ea[0] - eb[0]).abs() < 0.02 && (ea[2] - eb[2]).abs() < 0.02);
    for k in [1, 3] {
        let (da, db) = (ea[k] - top, eb[k] - top);
        assert!((db - 2.0 * da).abs() < 0.05, "{da} x 2 vs {db}");
    }
    assert!(tall.contains("H 1:2000, V 1:1000 (vertical exaggeration 2\u{d7})"));
    assert!(tall.contains("(m, 2\u{d7} exaggerated)</text>"));
    assert!(!flat.contains("exaggerat"));

    // A plan is never exaggerated.
    let plan_svg = profile_svg(
        &net,
        &ProfileSpec {
            exaggeration: 2.0,
            ..plan()
        },
        &options,
    );
    assert_eq!(plan_svg, profile_svg(&net, &plan(), &options));
}
