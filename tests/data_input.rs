//! Faults from interpretation data: inline points, CSV picks, sticks and
//! GOCAD TSurf files, read relative to the model file and fitted to control
//! nets; errors located in the data file.

mod common;

use std::path::Path;

use faultline::diag::{codes, Diagnostic};
use faultline::geometry::fit::closest;
use faultline::geometry::nurbs::Surface;
use faultline::geometry::vec3::dist;
use faultline::model::Net;

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).expect("write data file");
}

fn codes_of(diags: &[Diagnostic]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

/// Checks `source` with data files in `dir`; the model must pass.
fn checked(source: &str, dir: &Path) -> faultline::Checked {
    let (checked, diags) = faultline::check_in(source, dir);
    assert!(
        !faultline::diag::has_errors(&diags),
        "{:#?}",
        diags.iter().map(|d| &d.message).collect::<Vec<_>>()
    );
    checked.expect("checked")
}

/// Largest distance from `truth` points to the fitted surface of the only fault.
fn worst_distance(c: &faultline::Checked, truth: &[[f64; 3]]) -> f64 {
    // A fitted fault lowers to a plain control net with default knots
    // (with `extent full`; a hull samples that net's surface).
    let fault = &c.model().faults[0];
    let Net::Control {
        grid,
        knots_u: None,
        knots_v: None,
    } = &fault.net
    else {
        panic!("a fitted fault has a control net");
    };
    let (p, q) = fault.degree;
    let s = Surface::clamped_uniform(
        p,
        q,
        grid.rows,
        grid.cols,
        grid.points.clone(),
        vec![1.0; grid.points.len()],
    )
    .expect("surface");
    let mut worst: f64 = 0.0;
    for t in truth {
        let mut best = f64::INFINITY;
        for a in 0..=4 {
            for b in 0..=4 {
                let uv = closest(&s, *t, [a as f64 / 4.0, b as f64 / 4.0]);
                best = best.min(dist(s.point(uv[0], uv[1]), *t));
            }
        }
        worst = worst.max(best);
    }
    worst
}

fn plane(x: f64, y: f64) -> [f64; 3] {
    [x, y, 100.0 - 0.8 * x + 0.3 * y]
}

#[test]
fn inline_points_fit_to_a_control_net() {
    let mut pts = String::new();
    let mut truth = Vec::new();
    for i in 0..6 {
        for j in 0..5 {
            let p = plane(40.0 * i as f64 + 3.0 * j as f64, 50.0 * j as f64);
            pts.push_str(&format!("    ({}, {}, {})\n", p[0], p[1], p[2]));
            truth.push(p);
        }
    }
    let source = format!(
        "fault F {{\n  points {{\n{pts}  }}\n  fit 5 x 4;\n  sigma 0.5;\n  extent full;\n}}\n"
    );
    let c = faultline::check(&source)
        .0
        .expect("inline points need no files");
    let fault = &c.model().faults[0];
    assert!(matches!(&fault.net, Net::Control { grid, .. } if grid.rows == 5 && grid.cols == 4));
    assert!(worst_distance(&c, &truth) < 1e-6);
    let fit = &c.inputs.fits[0];
    assert_eq!((fit.fault.as_str(), fit.points, fit.net), ("F", 30, (5, 4)));
    assert!(fit.largest < 1e-6 && c.inputs.files.is_empty());
}

#[test]
fn sticks_reproduce_a_known_plane_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("# three sticks on a plane\n");
    let mut truth = Vec::new();
    for s in 0..3 {
        for k in 0..4 {
            let p = plane(200.0 * s as f64 + 10.0 * k as f64, 90.0 * k as f64);
            text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
            truth.push(p);
        }
        text.push('\n');
    }
    write(dir.path(), "f.sticks", &text);
    let c = checked("fault F { sticks \"f.sticks\"; extent full; }", dir.path());
    assert!(
        worst_distance(&c, &truth) < 1e-6,
        "{}",
        worst_distance(&c, &truth)
    );
    assert_eq!(c.inputs.files[0].path, "f.sticks");
    assert_eq!(c.inputs.files[0].sha256.len(), 64);
}

/// A TSurf of a quarter cylinder (radius 2 km), depth positive, beside a
/// second object: `select` picks it and the fit is within a metre of the
/// true cylinder inside the data.
#[test]
fn a_tsurf_written_from_a_cylinder_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let (n, m) = (25, 15);
    let at = |i: usize, j: usize| {
        let a = -0.5 + i as f64 / (n - 1) as f64;
        [
            5000.0 + 2000.0 * a.sin(),
            3000.0 * j as f64 / (m - 1) as f64,
            2000.0 * a.cos() - 1000.0,
        ]
    };
    let mut ts = String::from("GOCAD TSurf 1\nHEADER {\nname:other\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n");
    ts.push_str("GOCAD TSurf 1\nHEADER {\nname:cylinder\n*solid*color:1 0 0 1\n}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nZPOSITIVE Depth\nEND_ORIGINAL_COORDINATE_SYSTEM\nTFACE\n");
    for i in 0..n {
        for j in 0..m {
            let p = at(i, j);
            ts.push_str(&format!(
                "PVRTX {} {:.5} {:.5} {:.5} 7.0\n",
                i * m + j + 1,
                p[0],
                p[1],
                p[2]
            ));
        }
    }
    ts.push_str("TFACE\n");
    for i in 0..n - 1 {
        for j in 0..m - 1 {
            let k = i * m + j + 1;
            ts.push_str(&format!(
                "TRGL {} {} {}\nTRGL {} {} {}\n",
                k,
                k + m,
                k + 1,
                k + 1,
                k + m,
                k + m + 1
            ));
        }
    }
    ts.push_str("END\n");
    write(dir.path(), "two.ts", &ts);
    let c = checked(
        "fault C { tsurf \"two.ts\"; select \"cylinder\"; sigma 0.2; extent full; }",
        dir.path(),
    );
    let truth: Vec<[f64; 3]> = (2..n - 2)
        .flat_map(|i| (2..m - 2).map(move |j| (i, j)))
        .map(|(i, j)| {
            let p = at(i, j);
            [p[0], p[1], -p[2]]
        })
        .collect();
    let worst = worst_distance(&c, &truth);
    assert!(worst < 1.0, "{worst}");
    let fit = &c.inputs.fits[0];
    assert_eq!(fit.object.as_deref(), Some("cylinder"));
    assert_eq!(fit.points, n * m);
    // Depth positive: the file's z was flipped, so the fault lies below 0.
    assert!(c.model().faults[0]
        .net
        .grid()
        .points
        .iter()
        .all(|p| p[2] < 0.0));
}

#[test]
fn csv_with_weights_and_a_fault_column_selects_rows_in_any_order() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = Vec::new();
    for i in 0..8 {
        for j in 0..6 {
            let p = plane(30.0 * i as f64, 40.0 * j as f64);
            rows.push(format!("{},{},{},1.5,F31", p[0], p[1], p[2]));
            rows.push(format!("{},{},{},1,F32", p[0], p[1], p[2] + 50.0));
        }
    }
    write(
        dir.path(),
        "a.csv",
        &format!("x,y,z,w,fault\n{}\n", rows.join("\n")),
    );
    rows.reverse();
    write(
        dir.path(),
        "b.csv",
        &format!(
            "fault,x,y,z,w\n{}\n",
            rows.iter()
                .map(|r| {
                    let f: Vec<&str> = r.split(',').collect();
                    format!("{},{},{},{},{}", f[4], f[0], f[1], f[2], f[3])
                })
                .collect::<Vec<_>>()
                .join("\n")
        ),
    );
    let a = checked(
        "fault F { points \"a.csv\"; select \"F31\"; fit 6 x 5; }",
        dir.path(),
    );
    let b = checked(
        "fault F { points \"b.csv\"; select \"F31\"; fit 6 x 5; }",
        dir.path(),
    );
    assert_eq!(
        a.model(),
        b.model(),
        "row order and column order do not matter"
    );
    assert_eq!(a.inputs.fits[0].points, 48);
    let (_, diags) = faultline::check_in("fault F { points \"a.csv\"; }", dir.path());
    assert_eq!(codes_of(&diags), [codes::DATA_SELECT]);
}

/// One error per bad file, with the file's line and column and the row.
#[test]
fn bad_data_files_are_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "malformed.csv", "x,y,z\n1,2,3\n4,five,6\n");
    write(d, "nan.xyz", "1 2 3\n4 5 NaN\n7 8 9\n");
    write(d, "line.xyz", "0 0 0\n1 1 1\n2 2 2\n3 3 3\n");
    write(d, "two.xyz", "0 0 0\n1 0 0\n");
    write(
        d,
        "tri.ts",
        "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 9\nEND\n",
    );
    write(d, "good.ts", "GOCAD TSurf 1\nHEADER {name:a}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n");
    write(d, "open.ts", "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0 0\n");
    write(d, "one.sticks", "0 0 0\n1 0 1\n");
    let cases = [
        (
            "points \"missing.csv\";",
            codes::DATA_UNREADABLE,
            "missing.csv",
        ),
        (
            "points \"malformed.csv\";",
            codes::DATA_MALFORMED,
            "malformed.csv:3:3",
        ),
        ("points \"nan.xyz\";", codes::DATA_NOT_FINITE, "nan.xyz:2:5"),
        ("points \"line.xyz\";", codes::DATA_COLLINEAR, "line"),
        ("points \"two.xyz\";", codes::DATA_TOO_FEW, "2 points"),
        (
            "tsurf \"tri.ts\";",
            codes::DATA_MISSING_VERTEX,
            "tri.ts:6:10",
        ),
        ("tsurf \"open.ts\";", codes::DATA_MALFORMED, "no `END`"),
        (
            "tsurf \"good.ts\"; select \"x\";",
            codes::DATA_SELECT,
            "no object \"x\" in the file (it holds a)",
        ),
        ("sticks \"one.sticks\";", codes::DATA_TOO_FEW, "stick"),
    ];
    for (stmt, code, text) in cases {
        let source = format!("fault F {{ {stmt} }}\n");
        let (checked, diags) = faultline::check_in(&source, d);
        assert!(checked.is_none(), "{stmt}");
        assert_eq!(codes_of(&diags), [code], "{stmt}: {diags:#?}");
        assert!(
            diags[0].message.contains(text),
            "{stmt}: {}",
            diags[0].message
        );
        // Located in the model too: on the file's path.
        let label = &diags[0].labels[0];
        assert!(
            source[label.span.start..label.span.end].contains('"') || code != codes::DATA_MALFORMED
        );
    }
    let (_, diags) = faultline::check_in("fault F { points \"malformed.csv\"; }", d);
    assert!(
        diags[0].notes.iter().any(|n| n.contains("4,five,6")),
        "{:?}",
        diags[0].notes
    );
}

#[test]
fn a_file_without_a_base_directory_is_a_located_error() {
    let source = "fault F { tsurf \"f.ts\"; }";
    let (checked, diags) = faultline::check(source);
    assert!(checked.is_none());
    assert_eq!(codes_of(&diags), [codes::DATA_UNREADABLE]);
    let span = diags[0].labels[0].span;
    assert_eq!(&source[span.start..span.end], "\"f.ts\"");
}

#[test]
fn data_statements_misplaced_or_out_of_range_are_errors() {
    let pts = "points { (0, 0, 0) (10, 0, 1) (0, 10, 2) (10, 10, 3) }";
    let cases = [
        (format!("fault F {{ {pts} sigma 0; }}"), codes::DATA_VALUE),
        (format!("fault F {{ {pts} fit 1 x 4; }}"), codes::DATA_VALUE),
        (
            format!("fault F {{ {pts} select \"a\"; }}"),
            codes::MISPLACED_PROPERTY,
        ),
        (
            format!("fault F {{ {pts} knots u 0 0 1 1; }}"),
            codes::MISPLACED_PROPERTY,
        ),
        (
            "fault F { control { (0,0,0) (1,0,0); (0,1,0) (1,1,1); } sigma 2; }".to_string(),
            codes::MISPLACED_PROPERTY,
        ),
        (
            format!("fault F {{ {pts} through {{ (0,0,0) (1,0,0); (0,1,0) (1,1,1); }} }}"),
            codes::BOTH_NETS,
        ),
        (
            format!("fault F {{ {pts} tsurf \"a.ts\"; }}"),
            codes::DUPLICATE_PROPERTY,
        ),
        (
            "fault F { points { (0, 0, 0) w 20 (1, 0, 0) (0, 1, 0) } }".to_string(),
            codes::DATA_VALUE,
        ),
        (format!("fault F {{ {pts} extent hull 0; }}"), codes::DATA_VALUE),
        (format!("fault F {{ {pts} extent hull -50; }}"), codes::DATA_VALUE),
        (
            format!("fault F {{ {pts} extent hull; extent full; }}"),
            codes::DUPLICATE_PROPERTY,
        ),
        (
            "fault F { control { (0,0,0) (1,0,0); (0,1,0) (1,1,1); } extent hull; }".to_string(),
            codes::MISPLACED_PROPERTY,
        ),
        (
            "model { bounds (0,0,-10) to (10,10,0); } fault F { trace { (0, 0) (5, 5) } dip 60 dipdir 90 to -5; extent full; }".to_string(),
            codes::MISPLACED_PROPERTY,
        ),
    ];
    for (source, code) in cases {
        let (_, diags) = faultline::check(&source);
        assert!(codes_of(&diags).contains(&code), "{source}: {diags:#?}");
    }
}

#[test]
fn fmt_of_data_statements_is_canonical_and_idempotent() {
    let source = "fault F{points{(0,0,0)(10,0,1) w 2\n(0,10,2)}fit 4x4;sigma 0.5;extent  hull   500 ;}\nfault G { tsurf \"a b.ts\" ; select \"X\"; extent full/* c */; }\n";
    let format = |s: &str| faultline::fmt::format(&faultline::syntax::parse(s).expect("parses"), s);
    let once = format(source);
    let twice = format(&once);
    assert_eq!(once, twice);
    assert!(
        once.contains(
            "    points {\n        (0, 0, 0)\n        (10, 0, 1) w 2\n        (0, 10, 2)\n    }\n"
        ),
        "{once}"
    );
    assert!(
        once.contains("    fit 4 x 4;\n    sigma 0.5;\n    extent hull 500;\n"),
        "{once}"
    );
    assert!(
        once.contains("    tsurf \"a b.ts\";\n    select \"X\";\n    extent full /* c */ ;\n"),
        "{once}"
    );
}

/// `extent hull` ends a fitted fault near the outline of its data, and the
/// margin used goes with the fit (the default); `extent full` keeps the
/// rectangle.
#[test]
fn extent_hull_trims_a_fitted_fault_to_its_data() {
    // Picks of the plane z = 0.1 x - 0.05 y over a triangle: the rectangle
    // around them (along strike and up dip) reaches 600 m beyond it.
    let mut pts = String::new();
    for i in 0..=10 {
        for j in 0..=(10 - i) {
            let (x, y) = (100.0 * i as f64, 100.0 * j as f64);
            pts.push_str(&format!("({x}, {y}, {}) ", 0.1 * x - 0.05 * y));
        }
    }
    let corner = |extent: &str| {
        let source = format!("fault F {{ points {{ {pts} }} fit 6 x 6; sigma 0.1; {extent} }}");
        let (checked, diags) = faultline::check(&source);
        assert!(!faultline::diag::has_errors(&diags), "{diags:#?}");
        let c = checked.expect("checked");
        let fit = &c.inputs.fits[0];
        // How far the surface's rim reaches beyond the triangle x + y <= 1000.
        let beyond = surface_samples(&c, 20)
            .iter()
            .map(|p| p[0] + p[1] - 1000.0)
            .fold(f64::NEG_INFINITY, f64::max);
        (fit.margin, beyond)
    };
    // By default a fitted fault ends at its data: the hull grown by one
    // sample spacing (66 points over 500,000 m^2).
    let (margin, beyond) = corner("");
    let m = margin.expect("a hull margin by default");
    assert!((80.0..95.0).contains(&m) && beyond < 250.0, "{m}, {beyond}");
    let (margin, beyond) = corner("extent full;");
    assert_eq!((margin, beyond > 500.0), (None, true));
    let (margin, beyond) = corner("extent hull 50;");
    assert_eq!(margin, Some(50.0));
    // The hull's rim: 50 m out along the hypotenuse's normal is 71 m in
    // x + y; a little more where the surface's square end meets it.
    assert!(beyond < 150.0, "the hull's rim reaches {beyond} beyond");
    // One sample spacing by default: 66 points over 500,000 m^2.
    let (margin, _) = corner("extent hull;");
    let m = margin.expect("a hull margin");
    assert!((80.0..95.0).contains(&m), "{m}");
}

/// The public-data example (kept out of `examples/*.fault`, which every
/// example test builds, because fitting its 27,600 vertices takes a minute
/// in a debug build): every fault fitted within a few sigma in rms, the
/// inputs hashed, every fault ending at its data, and no warning (the Red
/// Mountain south strand, which wraps round at its west end, fitted on the
/// plane its normals face).
#[test]
fn the_ventura_example_fits_its_eight_tsurf_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/ventura");
    let source = std::fs::read_to_string(dir.join("ventura.fault")).unwrap();
    let c = checked(&source, &dir);
    assert_eq!(c.inputs.files.len(), 8);
    assert_eq!(c.inputs.fits.len(), 8);
    for fit in &c.inputs.fits {
        assert!(
            fit.rms < 1.1 * fit.sigma.unwrap(),
            "{}: rms {}",
            fit.fault,
            fit.rms
        );
        assert!(fit.points > 900, "{}", fit.fault);
        assert!(fit.margin.is_some(), "{}: extent hull", fit.fault);
        let parameters = if fit.fault == "red_mountain_south" {
            "facing"
        } else {
            "plane"
        };
        assert_eq!(fit.parameters, parameters, "{}", fit.fault);
    }
    let (_, diags) = faultline::check_in(&source, &dir);
    let said: Vec<_> = diags.iter().map(|d| (d.code, &d.message)).collect();
    assert!(said.is_empty(), "{said:#?}");
}

/// A plane meshed as a TSurf at 500 m, `n` by `m` vertices, each off by
/// a fixed pseudo-random error of 10 m rms (a mesh's own noise), vertex `k`
/// (1-based) moved `off` metres up.
fn plane_mesh(n: usize, m: usize, k: usize, off: f64) -> String {
    let mut ts = String::from("GOCAD TSurf 1\nHEADER {\nname:plane\n}\nTFACE\n");
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for i in 0..n {
        for j in 0..m {
            let (x, y) = (500.0 * i as f64, 500.0 * j as f64);
            let id = i * m + j + 1;
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Uniform on +-17.3 m: 10 m rms.
            let noise = 34.64 * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
            let z = 0.3 * y - 5000.0 + noise + if id == k { off } else { 0.0 };
            ts.push_str(&format!("VRTX {id} {x} {y} {z}\n"));
        }
    }
    for i in 0..n - 1 {
        for j in 0..m - 1 {
            let k = i * m + j + 1;
            ts.push_str(&format!("TRGL {k} {} {}\n", k + m, k + 1));
            ts.push_str(&format!("TRGL {} {} {}\n", k + 1, k + m, k + m + 1));
        }
    }
    ts.push_str("END\n");
    ts
}

/// W0801 for a mesh judges a vertex against the mesh's own spacing: on a
/// mesh with noise of its sigma, a vertex a fifth of an edge off (a kink)
/// does not warn, where the rule for picks (the largest of n normal
/// residuals) would; one most of an edge off does; and a net too coarse
/// for a curved mesh warns for its rms.
#[test]
fn the_residual_warning_for_a_mesh_follows_its_spacing() {
    use faultline::geometry::fit::Residuals;
    use faultline::model::data::{misfit, Misfit};
    let dir = tempfile::tempdir().unwrap();
    let warns = |name: &str, ts: &str, extra: &str| {
        write(dir.path(), name, ts);
        let source = format!("fault F {{ tsurf \"{name}\"; sigma 10; {extra} }}");
        let (_, diags) = faultline::check_in(&source, dir.path());
        codes_of(&diags).contains(&codes::FIT_RESIDUAL)
    };
    // The centre vertex of a 21 x 21 mesh.
    let centre = 10 * 21 + 11;
    assert!(!warns("flat.ts", &plane_mesh(21, 21, 0, 0.0), ""));
    assert!(!warns("kink.ts", &plane_mesh(21, 21, centre, 100.0), ""));
    // A lone spike (400 m up on a 500 m mesh) on a net of one control point
    // per two spacings is an outlier: the robust fit ignores it and says so
    // (W0803), and the rest fits without W0801. (A net of a control point
    // per mesh spacing still follows it most of the way, 131 m of residual,
    // under both limits: not caught.)
    write(dir.path(), "bad.ts", &plane_mesh(21, 21, centre, 400.0));
    let source = "fault F { tsurf \"bad.ts\"; sigma 10; }";
    let (_, diags) = faultline::check_in(source, dir.path());
    let found = codes_of(&diags);
    assert!(found.contains(&codes::FIT_OUTLIERS), "{found:?}");
    assert!(!found.contains(&codes::FIT_RESIDUAL), "{found:?}");
    // The rule itself: 60 m on a 500 m mesh at sigma 10 is no defect of a
    // mesh, but is one of 441 picks; an rms of twice sigma is.
    let r = |rms: f64, largest: f64| Residuals {
        rms,
        largest,
        at: 0,
    };
    assert_eq!(misfit(true, &r(10.0, 60.0), 441, 10.0, 500.0), None);
    assert!(matches!(
        misfit(false, &r(10.0, 60.0), 441, 10.0, 500.0),
        Some(Misfit::Largest { .. })
    ));
    assert!(matches!(
        misfit(true, &r(20.0, 60.0), 441, 10.0, 500.0),
        Some(Misfit::Rms { .. })
    ));
    // Two waves 300 m high and 2 km long meshed at 250 m, fitted on a 4 x 4
    // net: the net cannot follow them.
    let mut ts = String::from("GOCAD TSurf 1\nHEADER {\nname:c\n}\nTFACE\n");
    let (n, m) = (17, 11);
    for i in 0..n {
        for j in 0..m {
            let (x, y) = (250.0 * i as f64, 250.0 * j as f64);
            let z = 300.0 * (std::f64::consts::TAU * x / 2000.0).sin() - 3000.0;
            ts.push_str(&format!("VRTX {} {x} {y} {z}\n", i * m + j + 1));
        }
    }
    for i in 0..n - 1 {
        for j in 0..m - 1 {
            let k = i * m + j + 1;
            ts.push_str(&format!("TRGL {k} {} {}\n", k + m, k + 1));
        }
    }
    ts.push_str("END\n");
    assert!(!warns("cyl.ts", &ts, ""));
    assert!(warns("coarse.ts", &ts, "fit 4 x 4;"));
}

/// The manifest records each data file's SHA-256, and `build --check` names
/// a data file changed since the outputs were built.
#[test]
fn the_manifest_hashes_inputs_and_build_check_names_a_changed_one() {
    use common::{code, faultline};
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::new();
    for s in 0..3 {
        for k in 0..4 {
            let p = plane(200.0 * s as f64 + 10.0 * k as f64, 90.0 * k as f64);
            text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
        }
        text.push('\n');
    }
    write(dir.path(), "f.sticks", &text);
    write(
        dir.path(),
        "m.fault",
        "model { bounds (-10, -10, -500) to (700, 300, 500); resolution 8 x 8; }\n\
         fault F { sticks \"f.sticks\"; }\n",
    );
    assert_eq!(
        code(&faultline(&["build", "m.fault", "-o", "out"], dir.path())),
        0
    );
    let manifest = std::fs::read_to_string(dir.path().join("out/m.manifest.ron")).unwrap();
    let sha = common::measure::sha256(text.as_bytes());
    assert!(
        manifest.contains("path: \"f.sticks\"") && manifest.contains(&sha),
        "{manifest}"
    );
    assert!(manifest.contains("source: \"sticks\""), "{manifest}");
    let check = ["build", "--check", "m.fault", "-o", "out"];
    assert_eq!(code(&faultline(&check, dir.path())), 0);

    // One pick moved by a metre: the input is named, the check fails.
    let moved = text.replacen(' ', "1 ", 1);
    write(dir.path(), "f.sticks", &moved);
    let o = faultline(&check, dir.path());
    assert_eq!(code(&o), 1);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("input changed: f.sticks"), "{out}");
}

/// The mid-surface of the only fault, sampled on an `n x n` parameter grid.
fn surface_samples(c: &faultline::Checked, n: usize) -> Vec<[f64; 3]> {
    let fault = &c.model().faults[0];
    let s = faultline::construct::surface::surface(fault).expect("surface");
    let mut out = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            out.push(s.point(i as f64 / n as f64, j as f64 / n as f64));
        }
    }
    out
}

/// A straight map trace at the top of the bounds, dip 65 towards 120
/// (clockwise from north): the swept fault is that plane, exactly, from the
/// top of the bounds down to `to`; the same with `(x, y, z)` vertices of a
/// trace bent within the plane.
#[test]
fn a_straight_trace_with_a_dip_reproduces_its_plane() {
    let (dip, dipdir) = (65f64.to_radians(), 120f64.to_radians());
    // The upward normal of a plane dipping towards `dipdir`.
    let n = [
        dip.sin() * dipdir.sin(),
        dip.sin() * dipdir.cos(),
        dip.cos(),
    ];
    // Strike 30 degrees clockwise from north, across the dip direction.
    let strike = [30f64.to_radians().sin(), 30f64.to_radians().cos()];
    let (sx, sy) = (strike[0] * 5000.0, strike[1] * 5000.0);
    let map = format!(
        "model {{ bounds (-10000, -10000, -12000) to (10000, 10000, 0); }}\n\
         fault F {{ trace {{ (0, 0) ({sx}, {sy}) }} dip 65 dipdir 120 to -12000; }}\n"
    );
    let c = faultline::check(&map).0.expect("a trace needs no files");
    let fault = &c.model().faults[0];
    assert!(matches!(&fault.net, Net::Through { grid } if grid.rows == 2 && grid.cols == 2));
    let samples = surface_samples(&c, 8);
    let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    for p in &samples {
        let off = p[0] * n[0] + p[1] * n[1] + p[2] * n[2];
        assert!(off.abs() < 1e-6, "{p:?} is {off} off the plane");
        top = top.max(p[2]);
        bottom = bottom.min(p[2]);
    }
    assert!(top.abs() < 1e-9 && (bottom + 12000.0).abs() < 1e-9);

    // Vertices with elevations, on the plane but not on one line.
    let on_plane = |x: f64, y: f64| [x, y, -(n[0] * x + n[1] * y) / n[2]];
    let pts: Vec<[f64; 3]> = [(0.0, 0.0), (sx, sy), (2.0 * sx + 300.0, 2.0 * sy - 200.0)]
        .iter()
        .map(|&(x, y)| on_plane(x, y))
        .collect();
    let text: Vec<String> = pts
        .iter()
        .map(|p| format!("({}, {}, {})", p[0], p[1], p[2]))
        .collect();
    let src = format!(
        "fault F {{ degree 1 x 1; trace {{ {} }} dip 65 dipdir 120 to -9000; }}\n",
        text.join(" ")
    );
    let c = faultline::check(&src)
        .0
        .expect("3-D trace points need no bounds");
    for p in surface_samples(&c, 8) {
        let off = p[0] * n[0] + p[1] * n[1] + p[2] * n[2];
        assert!(off.abs() < 1e-6, "{p:?} is {off} off the plane");
    }
}

#[test]
fn bad_traces_are_located_errors() {
    let cases = [
        // A dip of 0 sweeps nowhere.
        ("model { bounds (0, 0, -10) to (10, 10, 0); }\nfault F { trace { (0, 0) (5, 5) } dip 0 dipdir 90 to -10; }", codes::DATA_VALUE, "0"),
        ("model { bounds (0, 0, -10) to (10, 10, 0); }\nfault F { trace { (0, 0) (5, 5) } dip 60 dipdir 400 to -10; }", codes::DATA_VALUE, "400"),
        // Swept up, not down.
        ("model { bounds (0, 0, -10) to (10, 10, 0); }\nfault F { trace { (0, 0) (5, 5) } dip 60 dipdir 90 to 5; }", codes::DATA_VALUE, "(0, 0)"),
        // A map point needs the top of the bounds.
        ("fault F { trace { (0, 0) (5, 5) } dip 60 dipdir 90 to -10; }", codes::DATA_VALUE, "(0, 0)"),
        ("fault F { trace { (0, 0, 0) } dip 60 dipdir 90 to -10; }", codes::DATA_TOO_FEW, "{ (0, 0, 0) }"),
        ("fault F { trace { (0, 0, 0) (0, 0, 0) } dip 60 dipdir 90 to -10; }", codes::DATA_VALUE, "(0, 0, 0)"),
        ("fault F { trace { (0, 0, 0) (1, 0, 0) } dip 60 dipdir 90 to -10; sigma 2; }", codes::MISPLACED_PROPERTY, "2"),
    ];
    for (src, code, at) in cases {
        let (c, diags) = faultline::check(src);
        assert!(c.is_none(), "{src}");
        let d = diags
            .iter()
            .find(|d| d.code == code)
            .unwrap_or_else(|| panic!("{src}: {:?}", codes_of(&diags)));
        let span = d.labels[0].span;
        assert_eq!(&src[span.start..span.end], at, "{src}: {}", d.message);
    }
}

/// Strokes drawn on three vertical sections of a known plane: the HRBF
/// surface is the plane (its linear part alone interpolates the strokes).
#[test]
fn strokes_on_a_plane_reproduce_it() {
    let z = |x: f64, y: f64| -200.0 + 0.5 * x - 0.3 * y;
    let mut rows = String::new();
    for x in [0.0, 300.0, 600.0] {
        let pts: Vec<String> = (0..5)
            .map(|k| {
                let y = 200.0 * k as f64;
                format!("({x}, {y}, {})", z(x, y))
            })
            .collect();
        rows.push_str(&format!("    {};\n", pts.join(" ")));
    }
    let src = format!("fault F {{\n  strokes {{\n{rows}  }}\n  fit 6 x 5;\n}}\n");
    let c = faultline::check(&src).0.expect("strokes need no files");
    let fault = &c.model().faults[0];
    assert!(matches!(&fault.net, Net::Through { grid } if grid.rows == 6 && grid.cols == 5));
    for p in surface_samples(&c, 10) {
        let off = p[2] - z(p[0], p[1]);
        assert!(off.abs() < 1e-6, "{p:?} is {off} off the plane");
    }
    let fit = &c.inputs.fits[0];
    assert_eq!((fit.source, fit.points, fit.net), ("strokes", 15, (6, 5)));
    assert!(fit.largest < 1e-6 && fit.sigma.is_none());
}

/// Arcs of a cylinder (radius 1 km, axis along x) drawn on five sections
/// across the axis: the sampled surface lies within 0.5 % of the radius of
/// the true cylinder, between the sections too.
#[test]
fn strokes_on_a_cylinder_reproduce_it_within_tolerance() {
    let r = 1000.0;
    let mut rows = String::new();
    for x in [0.0, 250.0, 500.0, 750.0, 1000.0] {
        let pts: Vec<String> = (0..8)
            .map(|k| {
                let t = (200.0 + 20.0 * k as f64).to_radians();
                format!("({x}, {}, {})", r * t.cos(), r * t.sin())
            })
            .collect();
        rows.push_str(&format!("    {};\n", pts.join(" ")));
    }
    let src = format!("fault F {{\n  strokes {{\n{rows}  }}\n}}\n");
    let c = faultline::check(&src).0.expect("strokes need no files");
    let mut worst: f64 = 0.0;
    for p in surface_samples(&c, 24) {
        worst = worst.max(((p[1] * p[1] + p[2] * p[2]).sqrt() - r).abs());
    }
    assert!(worst < 5.0, "{worst} m off the cylinder");
    let fit = &c.inputs.fits[0];
    assert_eq!((fit.points, fit.net), (40, (16, 16)));
    assert!(fit.largest < 5.0, "{}", fit.largest);
}

#[test]
fn bad_strokes_are_located_errors() {
    let many: String = (0..2)
        .map(|s| {
            let pts: Vec<String> = (0..201)
                .map(|k| format!("({}, {k}, {})", 100 * s, -k))
                .collect();
            format!("{};\n", pts.join(" "))
        })
        .collect();
    let too_many = format!("fault F {{ strokes {{ {many} }} }}");
    let cases = [
        (
            "fault F { strokes { (0, 0, 0) (0, 10, -10); } }",
            codes::DATA_TOO_FEW,
            "strokes",
        ),
        (
            "fault F { strokes { (0, 0, 0) (0, 10, -10); (5, 0, 0); } }",
            codes::DATA_TOO_FEW,
            "(5, 0, 0);",
        ),
        (
            "fault F { strokes { (0, 0, 0) (0, 0, 0); (5, 0, 0) (5, 9, 9); } }",
            codes::DATA_VALUE,
            "(0, 0, 0)",
        ),
        (
            "fault F { strokes { (0, 0, 0) (0, 10, -10) w 2; (5, 0, 0) (5, 9, 9); } }",
            codes::MISPLACED_PROPERTY,
            "2",
        ),
        (too_many.as_str(), codes::DATA_TOO_LARGE, "strokes"),
    ];
    for (src, code, at) in cases {
        let (c, diags) = faultline::check(src);
        assert!(c.is_none(), "{src}");
        let d = diags
            .iter()
            .find(|d| d.code == code)
            .unwrap_or_else(|| panic!("{src}: {:?}", codes_of(&diags)));
        let span = d.labels[0].span;
        assert_eq!(&src[span.start..span.end], at, "{src}: {}", d.message);
    }
}

#[test]
fn fmt_of_traces_and_strokes_is_canonical_and_idempotent() {
    let source = "fault F{trace{(0,0)(10,5,-1)}dip 60 dipdir 90 to -100;}\nfault G{strokes{(0,0,0)(0,1,-1);(5,0,0)(5,1,-1);}fit 4x4;}\n";
    let format = |s: &str| faultline::fmt::format(&faultline::syntax::parse(s).expect("parses"), s);
    let once = format(source);
    assert_eq!(once, format(&once));
    assert!(
        once.contains(
            "    trace {\n        (0, 0)\n        (10, 5, -1)\n    } dip 60 dipdir 90 to -100;\n"
        ),
        "{once}"
    );
    assert!(
        once.contains(
            "    strokes {\n        (0, 0, 0) (0, 1, -1);\n        (5, 0, 0) (5, 1, -1);\n    }\n"
        ),
        "{once}"
    );
}

/// A TSurf's HEADER name, no identifier, becomes the label of a fault that
/// gives none; a fault's own label wins.
#[test]
fn a_data_name_that_is_no_identifier_is_kept_as_the_label() {
    let dir = tempfile::tempdir().unwrap();
    let ts = "GOCAD TSurf 1\nHEADER {\nname:ETRA-PMFZ-MULT-Test_fault-CFM5\n}\nTFACE\n\
              VRTX 1 0 0 0\nVRTX 2 100 0 -10\nVRTX 3 0 100 -5\nVRTX 4 100 100 -15\n\
              TRGL 1 2 3\nTRGL 2 4 3\nEND\n";
    write(dir.path(), "t.ts", ts);
    let c = checked(
        "fault a { tsurf \"t.ts\"; }\nfault b { label \"Mine\"; tsurf \"t.ts\"; }\n",
        dir.path(),
    );
    let labels: Vec<Option<&str>> = c
        .model()
        .faults
        .iter()
        .map(|f| f.label.as_deref())
        .collect();
    assert_eq!(
        labels,
        [Some("ETRA-PMFZ-MULT-Test_fault-CFM5"), Some("Mine")]
    );
}

/// W0801's threshold grows with the number of points like the largest of
/// that many normal deviates, so that a dense, well-fitted surface does not
/// warn for its largest residual while a few points still warn at 3 sigma.
#[test]
fn the_residual_warning_threshold_grows_with_the_point_count() {
    use faultline::model::data::residual_sigmas;
    assert_eq!(residual_sigmas(3), 3.0);
    assert!((residual_sigmas(100) - 4.03).abs() < 0.01);
    assert!((residual_sigmas(100_000) - 5.80).abs() < 0.01);
    // Noise of sigma 1 on 2,500 points of a plane: the largest residual is
    // near 3.5 sigma, which a fixed 3 sigma would flag.
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut normal = || {
        // Box-Muller from a xorshift.
        let mut uniform = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (a, b) = (uniform().max(1e-300), uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    };
    let mut pts = String::new();
    for i in 0..50 {
        for j in 0..50 {
            let (x, y) = (20.0 * i as f64, 20.0 * j as f64);
            pts.push_str(&format!("({x}, {y}, {})\n", 0.2 * x + normal()));
        }
    }
    let src = format!("fault F {{ points {{\n{pts}}} fit 6 x 6; sigma 1; }}\n");
    let (c, diags) = faultline::check(&src);
    let fit = &c.expect("checks").inputs.fits[0];
    assert!(fit.largest > 3.0, "largest {}", fit.largest);
    assert!(
        !codes_of(&diags).contains(&codes::FIT_RESIDUAL),
        "{:?}",
        codes_of(&diags)
    );
}
