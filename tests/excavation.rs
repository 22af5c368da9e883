//! Excavations: the language (parse, fmt, located errors), the solids, and
//! the crossings of fault zones with caverns and tunnels, checked against
//! planar faults whose answers are known exactly.

mod common;
use common::built;

use faultline::diag::{has_errors, Diagnostic, Severity};
use faultline::emit::crossings::{crossings, meetings, Crossing};
use faultline::emit::{outputs, SceneFormat};
use faultline::geometry::excavation::{Outline, Solid, Surface};

/// Rounding of the report (tolerance 0.001) plus the geometry's own error.
const EPS: f64 = 2e-3;

fn diagnostics(src: &str) -> Vec<Diagnostic> {
    faultline::check(src).1
}

fn codes(src: &str) -> Vec<(String, Severity)> {
    diagnostics(src)
        .into_iter()
        .map(|d| (d.code.to_string(), d.severity))
        .collect()
}

/// A 100 m cube with one planar fault of thickness 2 through `a`, `b`, `c`,
/// `d` (a 2 x 2 control net, degree 1), plus `items`.
fn model(net: &str, items: &str) -> String {
    format!(
        r#"model "x" {{ bounds (0, 0, 0) to (100, 100, 100); resolution 4 x 4; tolerance 0.001; }}
fault f1 {{ degree 1 x 1; thickness 2; control {{ {net} }} }}
{items}
"#
    )
}

/// The vertical plane x = 50 (strike north), well beyond the bounds.
const VERTICAL: &str = "(50, -50, -50) (50, -50, 150); (50, 150, -50) (50, 150, 150);";

fn rows(src: &str) -> Vec<Crossing> {
    let b = built(src);
    crossings(&b.network, &meetings(&b.network))
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= EPS, "{what}: {a} is not {b}");
}

#[test]
fn a_straight_tunnel_crosses_a_vertical_fault_at_its_angle() {
    // The axis runs 40 degrees east of north through (50, 50, 50): 40
    // degrees off the fault's strike, so the apparent width is 2 / sin 40.
    let a = 40f64.to_radians();
    let (dx, dy) = (a.sin() * 40.0, a.cos() * 40.0);
    let items = format!(
        "tunnel T1 {{ axis {{ ({}, {}, 50) ({}, {}, 50) }} section circle 6; }}",
        50.0 - dx,
        50.0 - dy,
        50.0 + dx,
        50.0 + dy
    );
    let r = rows(&model(VERTICAL, &items));
    assert_eq!(r.len(), 1, "{r:#?}");
    let c = &r[0];
    assert_eq!((c.excavation.as_str(), c.fault.as_str()), ("T1", "f1"));
    close(c.chainage, 40.0, "chainage");
    for k in 0..3 {
        close(c.point[k], 50.0, "crossing point");
    }
    close(c.dip, 90.0, "dip");
    close(c.strike_angle, 40.0, "strike angle");
    close(c.axis_angle, 40.0, "axis angle");
    close(c.true_width, 2.0, "true width");
    let apparent = c.apparent_width.expect("the axis crosses the zone");
    close(
        apparent,
        2.0 / a.sin(),
        "apparent width = true / sin(angle)",
    );
    assert_eq!(c.axis_crossings, 1);
    // The zone covers a band of the 48-gon's wall: perimeter times the
    // apparent width along the axis (the band's edges are ellipses whose
    // lengths along the axis cancel).
    let solid = Solid::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0]],
        Outline::Circle { diameter: 6.0 },
    )
    .unwrap();
    close(c.area, solid.perimeter_length() * 2.0 / a.sin(), "area");
}

#[test]
fn a_box_cavern_across_a_fault_has_its_traces_on_the_walls() {
    // Long axis east (azimuth 90) from x = 30 to 70, so the zone 49..51
    // crosses it at chainage 19..21; the right wall faces south (y = 25).
    let items = "excavation PH { box (50, 30, 50) size (40, 10, 20) azimuth 90; }";
    let b = built(&model(VERTICAL, items));
    let m = meetings(&b.network);
    assert_eq!(m.len(), 1);
    let (_, _, meeting) = &m[0];
    let r = crossings(&b.network, &m);
    let c = &r[0];
    close(c.chainage, 20.0, "chainage");
    close(c.point[0], 50.0, "x");
    close(c.point[1], 30.0, "y");
    close(
        c.apparent_width.unwrap(),
        2.0,
        "apparent width at 90 degrees",
    );
    close(c.strike_angle, 90.0, "strike angle");
    // Walls, roof and floor inside the zone: the perimeter times 2.
    close(c.area, 2.0 * (10.0 + 20.0) * 2.0, "area");
    let solid = &b.network.excavations[0].solid;
    let right: Vec<_> = meeting
        .traces
        .iter()
        .filter(|t| t.surface == Surface::RightWall)
        .collect();
    assert!(!right.is_empty(), "traces on the right wall");
    for t in &right {
        for q in [t.a, t.b] {
            assert!(
                (q[0] - 19.0).abs() < 1e-6 || (q[0] - 21.0).abs() < 1e-6,
                "a right-wall trace at chainage {}",
                q[0]
            );
        }
        // Vertical on the wall: the same chainage at both ends.
        assert!((t.a[0] - t.b[0]).abs() < 1e-6);
    }
    // Each face of the zone runs across the whole perimeter.
    for at in [19.0, 21.0] {
        let len: f64 = meeting
            .traces
            .iter()
            .filter(|t| (t.a[0] - at).abs() < 1e-6)
            .map(|t| (t.b[1] - t.a[1]).abs())
            .sum();
        close(
            len,
            solid.perimeter_length(),
            "trace length around the cavern",
        );
    }
}

#[test]
fn a_dipping_fault_reports_its_dip_and_dip_direction() {
    // A plane through (50, y, 50) dipping 60 degrees east: z = 50 - (x - 50) tan 60.
    let t = 60f64.to_radians().tan();
    let z = |x: f64| 50.0 - (x - 50.0) * t;
    let net = format!(
        "({x0}, -50, {z0}) ({x0}, 150, {z0}); ({x1}, -50, {z1}) ({x1}, 150, {z1});",
        x0 = -20.0,
        z0 = z(-20.0),
        x1 = 120.0,
        z1 = z(120.0)
    );
    let items = "tunnel T { axis { (5, 50, 50) (95, 50, 50) } section horseshoe 8 x 9; }";
    let r = rows(&model(&net, items));
    assert_eq!(r.len(), 1, "{r:#?}");
    let c = &r[0];
    close(c.chainage, 45.0, "chainage");
    close(c.dip, 60.0, "dip");
    close(c.dip_direction, 90.0, "dip direction");
    close(c.strike_angle, 90.0, "strike angle");
    close(c.axis_angle, 60.0, "axis angle");
    close(
        c.apparent_width.unwrap(),
        2.0 / 60f64.to_radians().sin(),
        "apparent width",
    );
}

#[test]
fn a_tunnel_that_misses_the_fault_has_no_crossing() {
    let items = "tunnel T { axis { (5, 50, 50) (40, 50, 50) } section rectangle 4 x 4; }";
    assert!(rows(&model(VERTICAL, items)).is_empty());
}

#[test]
fn the_solid_is_closed_and_outward() {
    for outline in [
        Outline::Circle { diameter: 6.0 },
        Outline::Horseshoe {
            width: 8.0,
            height: 9.0,
        },
        Outline::Rectangle {
            width: 8.0,
            height: 9.0,
        },
    ] {
        let axis = vec![[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [150.0, 60.0, 5.0]];
        let s = Solid::new(axis, outline).unwrap();
        let topo = s.mesh.topology_welded();
        assert!(topo.is_closed_manifold(), "{outline:?}: {topo:?}");
        assert!(s.mesh.volume() > 0.0, "{outline:?} is outward");
        // A straight prism's volume is the section's area times the length;
        // the mitred bend keeps it close to that along the axis.
        let section = faultline_area(&outline.points());
        let expect = section * s.length();
        assert!(
            (s.mesh.volume() - expect).abs() < 0.02 * expect,
            "{outline:?}: {} vs {expect}",
            s.mesh.volume()
        );
    }
}

fn faultline_area(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|k| ring[k][0] * ring[(k + 1) % n][1] - ring[(k + 1) % n][0] * ring[k][1])
        .sum::<f64>()
        / 2.0
}

#[test]
fn outputs_draw_and_report_the_excavations() {
    let items =
        "excavation PH { box (50, 30, 50) size (40, 10, 20) azimuth 90; color \"#8b0000\"; }\n\
                 tunnel T1 { axis { (10, 70, 50) (90, 70, 50) } section circle 6; }\n\
                 profile P { elevation 50; }";
    let b = built(&model(VERTICAL, items));
    let files = outputs(&b, "m", SceneFormat::Glb).unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    for want in [
        "m.glb",
        "m.P.svg",
        "m.PH.wallmap.svg",
        "m.T1.wallmap.svg",
        "m.crossings.csv",
        "m.manifest.ron",
    ] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    let text = |n: &str| {
        String::from_utf8(files.iter().find(|f| f.name == n).unwrap().bytes.clone()).unwrap()
    };
    let plan = text("m.P.svg");
    assert!(
        plan.contains(r##"class="excavation" data-excavation="PH" fill="#8b0000""##),
        "{plan}"
    );
    assert!(plan.contains(r#"data-excavation="T1""#));
    assert!(plan.contains(">Excavations</text>"));
    let csv = text("m.crossings.csv");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(
        csv.lines()
            .nth(1)
            .unwrap()
            .starts_with("PH,f1,f1,20,50,30,50,"),
        "{csv}"
    );
    let manifest = text("m.manifest.ron");
    assert!(manifest.contains("crossings: ["), "{manifest}");
    assert!(manifest.contains("\"m.crossings.csv\""));
    let wall = text("m.PH.wallmap.svg");
    assert!(wall.contains(r#"class="trace" data-part="f1""#));
    assert!(wall.contains(">roof</text>"));
    let json = faultline::emit::gltf::json_chunk(&b.network).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let nodes = doc["nodes"].as_array().unwrap();
    let t1 = nodes
        .iter()
        .find(|n| n["name"] == "T1")
        .expect("a node for T1");
    assert_eq!(t1["extras"]["kind"], "excavation");
    assert_eq!(t1["extras"]["excavation"], "tunnel");
    assert!(t1.get("mesh").is_some());
    if common::validator_available() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.glb");
        std::fs::write(&path, &files[0].bytes).unwrap();
        common::validate_gltf(&[path]);
    }
}

#[test]
fn the_report_does_not_depend_on_declaration_order() {
    let a = "excavation A { box (50, 30, 50) size (40, 10, 20) azimuth 90; }";
    let t = "tunnel T { axis { (10, 70, 50) (90, 72, 50) } section horseshoe 8 x 9; }";
    let one = rows(&model(VERTICAL, &format!("{a}\n{t}")));
    let two = rows(&model(VERTICAL, &format!("{t}\n{a}")));
    assert_eq!(one, two);
    assert_eq!(one.len(), 2);
}

#[test]
fn bad_excavations_get_located_errors() {
    let cases = [
        ("tunnel T { axis { (1, 1, 1) } section circle 6; }", "E0331"),
        ("tunnel T { axis { (1, 1, 1) (1, 1, 1) (5, 1, 1) } section circle 6; }", "E0331"),
        ("tunnel T { axis { (1, 1, 1) (50, 1, 1) (1, 1.5, 1) } section circle 6; }", "E0331"),
        ("tunnel T { axis { (1, 1, 1) (50, 1, 1) } section circle 0; }", "E0330"),
        ("tunnel T { axis { (1, 1, 1) (50, 1, 1) } section rectangle 8 x 0; }", "E0330"),
        ("tunnel T { axis { (1, 1, 1) (50, 1, 1) } section horseshoe 8 x 3; }", "E0330"),
        ("excavation C { box (50, 50, 50) size (0, 10, 10); }", "E0330"),
        ("tunnel T { section circle 6; }", "E0332"),
        ("excavation C { label \"x\"; }", "E0332"),
        (
            "excavation C { box (1, 1, 1) size (2, 2, 2); }\ntunnel C { axis { (1, 1, 1) (5, 1, 1) } section circle 2; }",
            "E0230",
        ),
    ];
    for (items, code) in cases {
        let src = model(VERTICAL, items);
        let diags = diagnostics(&src);
        let d = diags
            .iter()
            .find(|d| d.code == code)
            .unwrap_or_else(|| panic!("{code} for {items}: {diags:#?}"));
        assert_eq!(d.severity, Severity::Error, "{items}");
        let span = d.labels.first().expect("a located error").span;
        assert!(
            span.start >= src.find(items.lines().next().unwrap()).unwrap(),
            "{items}: {span:?}"
        );
    }
}

#[test]
fn an_excavation_outside_the_bounds_is_a_warning() {
    let src = model(
        VERTICAL,
        "excavation far { box (500, 500, 50) size (40, 10, 20); }",
    );
    let c = codes(&src);
    assert!(
        c.contains(&("W0330".to_string(), Severity::Warning)),
        "{c:?}"
    );
    assert!(!has_errors(&diagnostics(&src)));
    // Inside, no warning.
    let inside = model(
        VERTICAL,
        "excavation near { box (50, 50, 50) size (40, 10, 20); }",
    );
    assert!(codes(&inside).iter().all(|(c, _)| c != "W0330"));
}

#[test]
fn excavations_format_canonically() {
    let src = "tunnel   T1{axis{(0,0,0)\n(10, 0,0)}section horseshoe 8x9;label \"access\";}\nexcavation PH{box (1,2,3) size(152,21.5,49.4) azimuth 35;}\n";
    let file = faultline::syntax::parse(src).unwrap();
    let out = faultline::fmt::format(&file, src);
    assert_eq!(
        out,
        "tunnel T1 {\n    axis {\n        (0, 0, 0)\n        (10, 0, 0)\n    }\n    section horseshoe 8 x 9;\n    label \"access\";\n}\n\nexcavation PH {\n    box (1, 2, 3) size (152, 21.5, 49.4) azimuth 35;\n}\n"
    );
    let again = faultline::fmt::format(&faultline::syntax::parse(&out).unwrap(), &out);
    assert_eq!(again, out);
}

#[test]
fn a_misspelt_shape_is_a_syntax_error_with_a_suggestion() {
    let src = model(
        VERTICAL,
        "tunnel T { axis { (1, 1, 1) (5, 1, 1) } section horseshoo 8 x 9; }",
    );
    let diags = diagnostics(&src);
    assert_eq!(diags[0].code, "E0101", "{diags:#?}");
    let text = format!("{:?}", diags[0]);
    assert!(text.contains("horseshoe"), "{text}");
}

#[test]
fn an_axis_of_too_many_points_is_refused_before_anything_is_swept() {
    let points: Vec<String> = (0..10_001)
        .map(|k| format!("({}, 50, 50)", k as f64 * 0.01))
        .collect();
    let items = format!(
        "tunnel T {{ axis {{ {} }} section circle 1; }}",
        points.join(" ")
    );
    let c = codes(&model(VERTICAL, &items));
    assert!(c.contains(&("E0331".to_string(), Severity::Error)), "{c:?}");
}

/// The viewer page carries what it shows of each excavation on pick: a
/// cavern's size and azimuth, a tunnel's section and chainage range (its
/// axis length), in name order; and the excavations' own script.
#[test]
fn the_viewer_page_describes_each_excavation() {
    use faultline::emit::{outputs_of, Format};
    let src = model(
        VERTICAL,
        r#"excavation cav { label "Cavern <A>"; box (30, 50, 50) size (20, 8, 10) azimuth 125; }
tunnel t1 { axis { (10, 20, 50) (40, 60, 50) (80, 60, 50) } section horseshoe 8 x 9; }"#,
    );
    let b = built(&src);
    let files = outputs_of(&b, "x", SceneFormat::Glb, &[Format::Html]).unwrap();
    let page = String::from_utf8(files[0].bytes.clone()).unwrap();
    let json = page
        .split("<script id=\"excavations\" type=\"application/json\">")
        .nth(1)
        .and_then(|rest| rest.split("</script>").next())
        .expect("the excavations' block");
    assert!(!json.contains("</"), "nothing that ends the script early");
    let cards: serde_json::Value = serde_json::from_str(json).unwrap();
    let cards = cards.as_array().unwrap();
    assert_eq!(cards.len(), 2);
    let cav = &cards[0];
    assert_eq!(cav["name"], "cav");
    assert_eq!(cav["kind"], "cavern");
    assert_eq!(cav["label"], "Cavern <A>");
    let size: Vec<f64> = cav["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(size, [20.0, 8.0, 10.0]);
    close(cav["azimuth"].as_f64().unwrap(), 125.0, "azimuth");
    close(cav["length"].as_f64().unwrap(), 20.0, "cavern length");
    let t1 = &cards[1];
    assert_eq!(t1["kind"], "tunnel");
    assert_eq!(t1["section"], "horseshoe 8 x 9");
    assert_eq!(t1["points"], 3);
    // 50 (a 30-40-50 triangle) then 40.
    close(t1["length"].as_f64().unwrap(), 90.0, "tunnel length");
    assert!(t1.get("size").is_none());
    assert!(page.contains("id=\"xray\""), "the x-ray toggle");
    assert!(page.contains("\"faultline/excavations\":\"data:text/javascript;base64,"));
}
