//! `Y abuts X extend;` and `resolution 250 m;` (docs/language.md): a fault
//! digitised short of the one it ends on is extended along its tangent
//! continuation and ends on that fault's face; a spacing gives counts from
//! the fault's length.

use faultline::construct::{construct, Built, ConstructOptions};
use faultline::diag::codes;

fn fault_id(b: &Built, name: &str) -> faultline::model::FaultId {
    b.network
        .faults
        .iter()
        .find(|(_, f)| f.name == name)
        .map(|(id, _)| id)
        .unwrap_or_else(|| panic!("no fault `{name}`"))
}

fn built(src: &str) -> Result<Built, Vec<faultline::diag::Diagnostic>> {
    let (checked, diags) = faultline::check(src);
    let checked = checked.unwrap_or_else(|| panic!("model has errors: {diags:#?}"));
    construct(&checked, &ConstructOptions::default())
}

/// B: the vertical plane x = 3000, 20 thick (faces at 2990 and 3010). A:
/// a plane dipping along x from x = 0 to x = 2000 (z from 0 to -500), 1000
/// short of B.
fn planar(relation: &str) -> String {
    format!(
        "model {{ bounds (-10, -10, -1500) to (4000, 2010, 10); resolution 41 x 11; }}\n\
         fault a {{ degree 1 x 1; thickness 4; control {{ (0, 0, 0) (0, 2000, 0); (2000, 0, -500) (2000, 2000, -500); }} }}\n\
         fault b {{ degree 1 x 1; thickness 20; control {{ (3000, -100, 100) (3000, 2100, 100); (3000, -100, -1600) (3000, 2100, -1600); }} }}\n\
         {relation}\n"
    )
}

/// The largest x of fault `a`'s parts, and the vertices near it.
fn far_end(b: &Built) -> (f64, Vec<[f64; 3]>) {
    let a = fault_id(b, "a");
    let points: Vec<[f64; 3]> = b
        .network
        .parts
        .iter()
        .filter(|p| p.fault == a)
        .flat_map(|p| p.mesh.positions.iter().copied())
        .collect();
    let max = points.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    let end = points.into_iter().filter(|p| p[0] > max - 1.0).collect();
    (max, end)
}

#[test]
fn an_extended_fault_ends_on_the_face_of_the_fault_it_abuts() {
    let b = built(&planar("a abuts b extend;")).expect("builds");
    let (max, end) = far_end(&b);
    // B's near face is x = 3000 - 20 / 2; the tolerance is 0.001.
    assert!((max - 2990.0).abs() < 1e-3, "a ends at x = {max}");
    assert!(end.len() >= 4, "an end face, not a point: {end:?}");
    for p in &end {
        assert!((p[0] - 2990.0).abs() < 1e-3, "{p:?} off B's face");
        // On A's plane continued: z = -x / 4 (within A's half-thickness).
        let off = (p[2] + p[0] / 4.0).abs() / (1.0f64 + 1.0 / 16.0).sqrt();
        assert!(off < 2.0 + 1e-3, "{p:?} is {off} off A's plane");
    }
    // Along A's dip line (2000, 0, -500) from its edge at x = 2000 to B's
    // mid-surface at x = 3000: 1000 / cos = sqrt(1000^2 + 250^2).
    let k = b
        .network
        .relations
        .iter()
        .position(|r| r.extended.is_some())
        .expect("the abut records its extension");
    let added = b.network.relations[k].extended.unwrap_or_default();
    assert!((added - 1000f64.hypot(250.0)).abs() < 1e-6, "{added}");
}

/// B oblique to A's dip: x + y / 2 = 3000, so each line of A's net runs its
/// own length, and the end face lies on B's near face x + y / 2 = 3000 -
/// 10 sqrt(1.25).
#[test]
fn an_oblique_fault_is_reached_line_by_line() {
    let src = planar("a abuts b extend;").replace(
        "(3000, -100, 100) (3000, 2100, 100); (3000, -100, -1600) (3000, 2100, -1600);",
        "(3050, -100, 100) (1950, 2100, 100); (3050, -100, -1600) (1950, 2100, -1600);",
    );
    let b = built(&src).expect("builds");
    let a = fault_id(&b, "a");
    let face = 3000.0 - 10.0 * 1.25f64.sqrt();
    let points: Vec<[f64; 3]> = b
        .network
        .parts
        .iter()
        .filter(|p| p.fault == a)
        .flat_map(|p| p.mesh.positions.iter().copied())
        .collect();
    let at = |p: &[f64; 3]| p[0] + p[1] / 2.0;
    for p in &points {
        assert!(at(p) < face + 1e-3, "{p:?} is past B's face, at {}", at(p));
    }
    // The end face: on B's face across A's whole width (y from 0 to 2000).
    let on: Vec<&[f64; 3]> = points
        .iter()
        .filter(|p| (at(p) - face).abs() < 1e-3)
        .collect();
    let (lo, hi) = on.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p[1]), hi.max(p[1]))
    });
    assert!(
        on.len() >= 4 && lo < 1.0 && hi > 1999.0,
        "end face {lo}..{hi}: {on:?}"
    );
    // The line at y = 0 runs to x = 3000, the one at y = 2000 to x = 2000
    // (its edge point is on B already: not lengthened).
    let k = b
        .network
        .relations
        .iter()
        .position(|r| r.extended.is_some());
    let added = k
        .and_then(|k| b.network.relations[k].extended)
        .unwrap_or_default();
    assert!((added - 1000f64.hypot(250.0)).abs() < 1e-6, "{added}");
}

#[test]
fn without_extend_the_fault_stays_where_it_was_digitised() {
    let b = built(&planar("a abuts b;")).expect("builds");
    let (max, _) = far_end(&b);
    assert!((max - 2000.0).abs() < 1.0, "a ends at x = {max}");
    assert!(b.network.relations.iter().all(|r| r.extended.is_none()));
}

#[test]
fn the_same_model_gives_the_same_extension_whatever_the_declaration_order() {
    let src = planar("a abuts b extend;");
    let lines: Vec<&str> = src.lines().collect();
    let shuffled = [lines[3], lines[2], lines[0], lines[1]].join("\n");
    let (a, b) = (
        built(&src).expect("builds"),
        built(&shuffled).expect("builds"),
    );
    assert_eq!(a.network.parts, b.network.parts);
    assert_eq!(a.network.relations, b.network.relations);
}

#[test]
fn an_extension_that_cannot_reach_is_a_located_error() {
    // B is a horizontal plane 5 km below: A's dip line meets it 18 km on,
    // beyond the 10 km reach and outside the bounds.
    let src = "model { bounds (-10, -10, -6000) to (4000, 2010, 10); resolution 21 x 11; }\n\
               fault a { degree 1 x 1; control { (0, 0, 0) (0, 2000, 0); (2000, 0, -500) (2000, 2000, -500); } }\n\
               fault b { degree 1 x 1; control { (-100, -100, -5000) (-100, 2100, -5000); (4100, -100, -5000) (4100, 2100, -5000); } }\n\
               a abuts b extend;\n";
    let errors = built(src).expect_err("cannot reach");
    let e = errors
        .iter()
        .find(|d| d.code == codes::EXTEND_UNREACHED)
        .unwrap_or_else(|| panic!("{errors:#?}"));
    let span = e.primary_span().expect("located");
    assert_eq!(&src[span.start..span.end], "a abuts b extend;");
}

#[test]
fn a_spacing_gives_counts_from_the_fault_length() {
    let src = "model { bounds (0, 0, -3000) to (60000, 3000, 0); resolution 250 m; }\n\
               fault short { control { (0, 0, 0) (0, 2000, 0); (5000, 0, 0) (5000, 2000, 0); } }\n\
               fault long { control { (0, 0, -1000) (0, 2000, -1000); (55000, 0, -1000) (55000, 2000, -1000); } }\n\
               fault own { resolution 100 m; control { (0, 0, -2000) (0, 1000, -2000); (1000, 0, -2000) (1000, 1000, -2000); } }\n\
               fault count { resolution 8 x 9; control { (0, 0, -2500) (0, 1000, -2500); (1000, 0, -2500) (1000, 1000, -2500); } }\n";
    let (checked, diags) = faultline::check(src);
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let m = checked.model();
    let counts = |name: &str| m.fault(m.fault_id(name).expect("fault")).resolution;
    // 5 km / 250 m = 20 intervals, 21 samples; 2 km: 9 samples.
    assert_eq!(counts("short"), (21, 9));
    assert_eq!(counts("long"), (221, 9));
    assert_eq!(counts("own"), (11, 11));
    assert_eq!(counts("count"), (8, 9));
    let b = construct(&checked, &ConstructOptions::default()).expect("builds");
    let info = |name: &str| b.network.faults[fault_id(&b, name)].sampling;
    assert_eq!(info("long"), Some((250.0, (221, 9))));
    assert_eq!(info("count"), None);
}

#[test]
fn a_spacing_in_other_units_or_too_fine_is_a_located_error() {
    let src = "model { units ft; resolution 250 m; }\n\
               fault a { control { (0, 0, 0) (0, 2000, 0); (5000, 0, 0) (5000, 2000, 0); } }\n";
    let (_, diags) = faultline::check(src);
    let d = diags
        .iter()
        .find(|d| d.code == codes::SPACING_UNITS)
        .unwrap_or_else(|| panic!("{diags:#?}"));
    let span = d.primary_span().expect("located");
    assert_eq!(&src[span.start..span.end], "m");
    assert!(
        d.help
            .as_deref()
            .unwrap_or_default()
            .contains("resolution 821 ft;"),
        "{d:?}"
    );
    let fine = "fault a { resolution 1 m; control { (0, 0, 0) (0, 2000, 0); (5000, 0, 0) (5000, 2000, 0); } }\n";
    let (_, diags) = faultline::check(fine);
    let d = diags
        .iter()
        .find(|d| d.code == codes::RESOLUTION_RANGE)
        .unwrap_or_else(|| panic!("{diags:#?}"));
    let span = d.primary_span().expect("located");
    assert_eq!(&fine[span.start..span.end], "resolution 1 m;");
    assert!(
        d.help
            .as_deref()
            .unwrap_or_default()
            .contains("resolution 1.23 m;"),
        "{d:?}"
    );
}

#[test]
fn a_unit_other_than_the_models_is_explained_at_the_resolution() {
    let src =
        "fault a { resolution 2 km; control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }\n";
    let (_, diags) = faultline::check(src);
    let d = diags.first().expect("a syntax error");
    assert_eq!(d.code, codes::SYNTAX);
    let help = d.help.as_deref().unwrap_or_default();
    assert!(help.contains("`resolution 2000 m;`"), "{help}");
    assert!(!help.contains("carries no unit"), "{help}");
}

/// The extension is exact B-spline algebra: at every edge of a curved,
/// weighted bicubic net, the surface before the edge is unchanged and the
/// added strip is straight (its middle is the middle of its ends).
#[test]
fn extending_keeps_the_surface_and_adds_a_straight_strip_at_every_edge() {
    use faultline::geometry::extend::{extend, Edge};
    use faultline::geometry::nurbs::Surface;
    let (n, m) = (5, 6);
    let mut points = Vec::new();
    let mut weights = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (x, y) = (i as f64 * 100.0, j as f64 * 80.0);
            points.push([x, y, 0.002 * x * x - 0.001 * y * y + 0.0005 * x * y]);
            weights.push(1.0 + 0.1 * ((i * 7 + j * 3) % 5) as f64);
        }
    }
    let s = Surface::clamped_uniform(3, 3, n, m, points, weights).expect("a surface");
    let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-9 * 1000.0);
    for edge in Edge::ALL {
        let lines = if edge.along_u() { m } else { n };
        let lengths: Vec<f64> = (0..lines).map(|k| 150.0 + 10.0 * k as f64).collect();
        let e = extend(&s, edge, &lengths).expect("extends");
        let (du, dv) = (e.domain_u(), e.domain_v());
        for a in 0..=8 {
            for b in 0..=8 {
                let (u, v) = (a as f64 / 8.0, b as f64 / 8.0);
                assert!(
                    close(s.point(u, v), e.point(u, v)),
                    "{edge:?} changed S({u}, {v})"
                );
            }
        }
        // The strip: from the old edge (parameter 0 or 1) to the new one.
        for a in 0..=8 {
            let t = a as f64 / 8.0;
            let at = |x: f64| match edge {
                Edge::UStart => e.point(x * du.0, t),
                Edge::UEnd => e.point(1.0 + x * (du.1 - 1.0), t),
                Edge::VStart => e.point(t, x * dv.0),
                Edge::VEnd => e.point(t, 1.0 + x * (dv.1 - 1.0)),
            };
            let (p0, p1, mid) = (at(0.0), at(1.0), at(0.5));
            let half = [0, 1, 2].map(|k| 0.5 * (p0[k] + p1[k]));
            assert!(close(mid, half), "{edge:?}: the strip bends at {t}");
            let run = faultline::geometry::vec3::dist(p0, p1);
            assert!(
                run > 140.0 && run < 150.0 + 10.0 * lines as f64,
                "{edge:?}: {run}"
            );
        }
    }
}

/// The model's spacing too fine for several faults: one error, for the
/// fault that needs the coarsest spacing, whose help then fits them all.
#[test]
fn a_model_spacing_too_fine_is_one_error_for_the_longest_fault() {
    let src = "model { resolution 2 m; }\n\
               fault a { degree 1 x 1; control { (0, 0, 0) (0, 10, 0); (9000, 0, 0) (9000, 10, 0); } }\n\
               fault b { degree 1 x 1; control { (0, 0, 1) (0, 10, 1); (55000, 0, 1) (55000, 10, 1); } }\n\
               fault c { degree 1 x 1; control { (0, 0, 2) (0, 10, 2); (20000, 0, 2) (20000, 10, 2); } }\n";
    let (_, diags) = faultline::check(src);
    let too_fine: Vec<_> = diags
        .iter()
        .filter(|d| d.code == codes::RESOLUTION_RANGE)
        .collect();
    assert_eq!(too_fine.len(), 1, "{diags:#?}");
    let help = too_fine[0].help.as_deref().unwrap_or_default();
    assert!(
        help.contains("resolution 13.5 m;") && help.contains("`b`"),
        "{help}"
    );
}

/// A: a plane dipping at atan(1/2) along x, its edge at x = 2000 (three
/// lines cross it, at y = 0, 1000, 2000); B: a vertical plane 20 thick
/// with control net `b`.
fn gap_pair(b: &str) -> String {
    format!(
        "model {{ bounds (-10, -10, -3000) to (6000, 2010, 10); resolution 41 x 11; }}\n\
         fault a {{ degree 1 x 1; thickness 4; control {{ (0, 0, 0) (0, 1000, 0) (0, 2000, 0); (2000, 0, -1000) (2000, 1000, -1000) (2000, 2000, -1000); }} }}\n\
         fault b {{ degree 1 x 1; thickness 20; control {b} }}\n\
         a abuts b extend;\n"
    )
}

fn extended(b: &Built) -> f64 {
    b.network
        .relations
        .iter()
        .find_map(|r| r.extended)
        .expect("an extension")
}

#[test]
fn an_extension_runs_across_the_closed_form_gap() {
    // B at x = 4000: A's edge is 2 km short of it horizontally, at an angle
    // to it; along A's dip the gap is 2000 / cos(atan(1/2)).
    let b = built(&gap_pair(
        "{ (4000, -100, 100) (4000, 2100, 100); (4000, -100, -3100) (4000, 2100, -3100); }",
    ))
    .expect("builds");
    let gap = 2000.0 * 1.25f64.sqrt();
    assert!(
        (extended(&b) - gap).abs() < 1e-6,
        "{} vs {gap}",
        extended(&b)
    );
    let (max, end) = far_end(&b);
    assert!((max - 3990.0).abs() < 1e-3, "a ends at x = {max}");
    assert!(end.len() >= 4);
}

#[test]
fn an_extension_goes_from_the_part_of_the_edge_nearest_the_target() {
    // B oblique, x + y / 2 = 4000: A's edge is 1 km short of it at y = 2000,
    // 1.5 km at y = 1000 and 2 km at y = 0. The nearer half of the edge
    // runs on to B; the far corner stops at the middle line's gap
    // (1500 / cos(atan(1/2))) instead of running the whole 2 km.
    let b = built(&gap_pair(
        "{ (4050, -100, 100) (2950, 2100, 100); (4050, -100, -3100) (2950, 2100, -3100); }",
    ))
    .expect("builds");
    let gap = 1500.0 * 1.25f64.sqrt();
    assert!(
        (extended(&b) - gap).abs() < 1e-6,
        "{} vs {gap}",
        extended(&b)
    );
    let a = fault_id(&b, "a");
    let points: Vec<[f64; 3]> = b
        .network
        .parts
        .iter()
        .filter(|p| p.fault == a)
        .flat_map(|p| p.mesh.positions.iter().copied())
        .collect();
    // Nothing past B's near face; the near corner (y = 2000) on it.
    let face = 4000.0 - 10.0 * 1.25f64.sqrt();
    let at = |p: &[f64; 3]| p[0] + p[1] / 2.0;
    assert!(points.iter().all(|p| at(p) < face + 1e-3));
    assert!(points
        .iter()
        .any(|p| (p[1] - 2000.0).abs() < 1e-6 && (at(p) - face).abs() < 1e-3));
    // The far corner stops short: at x = 2000 + 1500 and the crossing
    // margin (tens of metres), not at B (x = 4000).
    let far = points
        .iter()
        .filter(|p| p[1].abs() < 1e-6)
        .map(|p| p[0])
        .fold(f64::MIN, f64::max);
    assert!(far > 3500.0 && far < 3600.0, "far corner at x = {far}");
}
