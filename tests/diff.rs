//! `faultline diff`: the changes between two models, from the models and from
//! their builds; equivalent models compare equal; the CLI's exit codes.

mod common;

use std::path::{Path, PathBuf};

use faultline::construct::{construct, Built, ConstructOptions};
use faultline::diff::{self, Change, Value};
use faultline::Checked;

fn input(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/inputs/diff")
        .join(format!("{name}.fault"))
}

fn checked_source(source: &str) -> Checked {
    let (checked, diags) = faultline::check(source);
    checked.unwrap_or_else(|| panic!("{diags:#?}"))
}

fn checked(name: &str) -> Checked {
    checked_source(&std::fs::read_to_string(input(name)).expect("input"))
}

fn built(c: &Checked) -> Built {
    construct(c, &ConstructOptions::default()).expect("builds")
}

/// The whole diff of two inputs (models and builds).
fn changes(old: &str, new: &str) -> Vec<Change> {
    diff::diff(&checked(old), &checked(new))
        .expect("both build")
        .changes
}

/// The model-level changes of two sources.
fn model_changes(old: &str, new: &str) -> Vec<Change> {
    diff::models(&checked_source(old), &checked_source(new))
}

/// The faults whose parts changed volume or area.
fn parts_changed(changes: &[Change]) -> Vec<&str> {
    let mut faults: Vec<&str> = changes
        .iter()
        .filter_map(|c| match c {
            Change::PartChanged { fault, .. } => Some(fault.as_str()),
            _ => None,
        })
        .collect();
    faults.dedup();
    faults
}

#[test]
fn identical_models_have_no_changes() {
    let d = diff::diff(&checked("base"), &checked("base")).unwrap();
    assert!(d.is_empty(), "{:#?}", d.changes);
    assert_eq!(d.text(), "no changes\n");
    assert_eq!(d.json_lines(), "");
}

#[test]
fn comments_layout_and_declaration_order_are_no_change() {
    let (a, b) = (checked("base"), checked("reformatted"));
    assert!(diff::diff(&a, &b).unwrap().is_empty());
    // The builds of the two compare equal too (diff does not build equal models).
    assert_eq!(diff::builds(&built(&a), &built(&b)), []);
}

#[test]
fn every_example_formatted_is_no_change() {
    for path in common::fault_files("examples") {
        let source = std::fs::read_to_string(&path).unwrap();
        let file = faultline::syntax::parse(&source).expect("parses");
        let formatted = faultline::fmt::format(&file, &source);
        let (a, b) = (checked_source(&source), checked_source(&formatted));
        let d = diff::diff(&a, &b).unwrap();
        assert!(d.is_empty(), "{}: {}", path.display(), d.text());
    }
}

#[test]
fn a_moved_fault_reports_its_largest_control_point_move() {
    let c = changes("base", "moved");
    assert_eq!(
        c[0],
        Change::FaultMoved {
            fault: "a".into(),
            net: "control",
            row: 2,
            point: 2,
            // (50, 50, 50) -> (53, 54, 50); the other move, (50, 100, 50) ->
            // (50, 100, 51), is 1.
            distance: 5.0,
            old: [50.0, 50.0, 50.0],
            new: [53.0, 54.0, 50.0],
            moved: 2,
        }
    );
    // Nothing else in the model changed; of the parts, a's did, and at most
    // those of c, which ends on a (`c abuts a`).
    assert!(c[1..]
        .iter()
        .all(|c| matches!(c, Change::PartChanged { .. })));
    let faults = parts_changed(&c);
    assert_eq!(faults[0], "a", "{c:#?}");
    assert!(faults.iter().all(|f| ["a", "c"].contains(f)), "{c:#?}");
}

#[test]
fn a_moved_pick_of_the_paper_network_reports_its_through_point() {
    let paper = std::fs::read_to_string(common::example("paper-network.fault")).unwrap();
    // f304's first pick, moved by (3, 4, 0).
    let block = paper.find("fault f304").unwrap();
    let open = block + paper[block..].find("through {").unwrap();
    let start = open + paper[open..].find('(').unwrap();
    let end = start + paper[start..].find(')').unwrap() + 1;
    let old: Vec<f64> = paper[start + 1..end - 1]
        .split(',')
        .map(|c| c.trim().parse().unwrap())
        .collect();
    let new = [old[0] + 3.0, old[1] + 4.0, old[2]];
    let moved = format!(
        "{}({}, {}, {}){}",
        &paper[..start],
        new[0],
        new[1],
        new[2],
        &paper[end..]
    );
    let changes = model_changes(&paper, &moved);
    assert_eq!(changes.len(), 1, "{changes:#?}");
    let Change::FaultMoved {
        fault,
        net,
        row,
        point,
        distance,
        moved,
        ..
    } = &changes[0]
    else {
        panic!("{changes:#?}");
    };
    assert_eq!(
        (fault.as_str(), *net, *row, *point, *moved),
        ("f304", "through", 1, 1, 1)
    );
    assert!((distance - 5.0).abs() < 1e-9, "moved {distance}");
}

#[test]
fn changed_relations_report_mode_slip_and_kind() {
    let all = changes("base", "relations");
    // The relation changes, then what they do to the parts: a's hanging wall
    // now moves by the slip, and c (no longer abutting a) is whole.
    let c: Vec<Change> = all
        .iter()
        .filter(|c| !matches!(c, Change::PartChanged { .. }))
        .cloned()
        .collect();
    let faults = parts_changed(&all);
    assert!(faults.contains(&"a") && faults.contains(&"c"), "{all:#?}");
    let relation = |property: &'static str, old: Value, new: Value| Change::RelationChanged {
        younger: if property == "kind" { "c" } else { "b" }.into(),
        older: "a".into(),
        property,
        old,
        new,
    };
    assert_eq!(
        c,
        [
            relation(
                "mode",
                Value::Word("small".into()),
                Value::Word("large".into())
            ),
            relation(
                "slip",
                Value::Point(vec![0.0, 0.0, 0.0]),
                Value::Point(vec![0.0, 0.0, -3.0])
            ),
            relation(
                "kind",
                Value::Word("c abuts a".into()),
                Value::Word("c after a".into())
            ),
        ]
    );
    let text = diff::diff(&checked("base"), &checked("relations"))
        .unwrap()
        .text();
    assert!(
        text.starts_with(
            "relation b cuts a: mode small -> large\n\
             relation b cuts a: slip (0, 0, 0) -> (0, 0, -3)\n\
             relation c abuts a: now c after a\n"
        ),
        "{text}"
    );
}

#[test]
fn an_added_after_flips_the_order() {
    let c = changes("base", "order");
    assert!(c.contains(&Change::RelationAdded {
        younger: "b".into(),
        older: "c".into(),
        kind: "after",
        mode: None,
        slip: None,
    }));
    assert!(c.contains(&Change::OrderChanged {
        position: 2,
        old: vec!["a".into(), "b".into(), "c".into()],
        new: vec!["a".into(), "c".into(), "b".into()],
    }));
    // Palette colours follow the order: b and c swap theirs, and say so.
    assert!(c.contains(&Change::FaultProperty {
        fault: "b".into(),
        property: "color",
        old: Value::Word("#ff7f0e (palette)".into()),
        new: Value::Word("#2ca02c (palette)".into()),
    }));
    // `after` is order only: the parts are the same.
    assert_eq!(parts_changed(&c), Vec::<&str>::new());
}

#[test]
fn added_and_removed_faults_relations_and_parts() {
    let c = changes("base", "added");
    let kinds: Vec<String> = c
        .iter()
        .map(|c| {
            serde_json::to_value(c).unwrap()["change"]
                .as_str()
                .unwrap()
                .to_owned()
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "fault-removed",
            "fault-added",
            "relation-removed",
            "relation-added",
            "order-changed",
            "part-removed",
            "part-added",
        ]
    );
    assert_eq!(c[0], Change::FaultRemoved { fault: "c".into() });
    assert_eq!(c[1], Change::FaultAdded { fault: "d".into() });
    match &c[6] {
        Change::PartAdded {
            part,
            fault,
            area,
            volume,
            ..
        } => {
            assert_eq!((part.as_str(), fault.as_str()), ("d", "d"));
            assert!(*area > 0.0 && volume.is_some_and(|v| v > 0.0));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_diff_is_deterministic_and_ordered_by_section_then_name() {
    let (a, b) = (checked("base"), checked("review"));
    let d = diff::diff(&a, &b).unwrap();
    assert_eq!(d, diff::diff(&a, &b).unwrap());
    let faults: Vec<&str> = d
        .changes
        .iter()
        .filter_map(|c| match c {
            Change::FaultMoved { fault, .. }
            | Change::FaultProperty { fault, .. }
            | Change::FaultAdded { fault }
            | Change::FaultRemoved { fault } => Some(fault.as_str()),
            _ => None,
        })
        .collect();
    let mut sorted = faults.clone();
    sorted.sort();
    assert_eq!(faults, sorted);
}

#[test]
fn the_review_diff_is_a_snapshot() {
    let d = diff::diff(&checked("base"), &checked("review")).unwrap();
    common::snapshots("diff", || {
        insta::assert_snapshot!("base-review", d.text());
        insta::assert_snapshot!("base-review.json", d.json_lines());
    });
}

const ONE: &str =
    "fault f { degree 1 x 1; control { (0, 0, 10) (0, 10, 10); (10, 0, 0) (10, 10, 0); } }\n";

#[test]
fn writing_out_a_default_is_no_change() {
    let explicit = "model { tolerance 0.001; units m; resolution 160 x 80; }\n\
        fault f { degree 1 x 1; slip (0, 0, 0); color \"#1f77b4\"; resolution 160 x 80;\n\
        control { (0, 0, 10) w 1 (0, 10, 10); (10, 0, 0) (10, 10, 0); }\n\
        knots u 0 0 1 1; knots v 0 0 1 1; }\n";
    assert_eq!(model_changes(ONE, explicit), []);
    // Below the tolerance is no change either.
    let nudged = ONE.replace("(10, 10, 0)", "(10, 10, 0.0004)");
    assert_eq!(model_changes(ONE, &nudged), []);
}

#[test]
fn model_frame_changes() {
    let new = format!(
        "model \"m\" {{ units ft; crs \"EPSG:4547\"; tolerance 0.01; resolution 20 x 20;\n\
         bounds (0, 0, 0) to (10, 10, 10); }}\n{ONE}"
    );
    let c = model_changes(ONE, &new);
    let properties: Vec<&str> = c
        .iter()
        .map(|c| match c {
            Change::Model { property, .. } => *property,
            other => panic!("{other:?}"),
        })
        .collect();
    // The fault's resolution follows the model's: reported once, for the model.
    assert_eq!(
        properties,
        [
            "name",
            "units",
            "crs",
            "bounds",
            "resolution",
            "tolerance",
            "origin"
        ]
    );
    let text = diff::Diff {
        units: "ft".into(),
        changes: c,
    }
    .text();
    assert!(
        text.contains("model: bounds default -> (0, 0, 0) to (10, 10, 10)\n"),
        "{text}"
    );
    assert!(text.contains("model: tolerance 0.001 -> 0.01\n"), "{text}");
}

#[test]
fn net_shape_kind_weights_knots_degree_resolution() {
    let shape = "fault f { degree 1 x 1; control { (0, 0, 10) (0, 5, 10) (0, 10, 10); (10, 0, 0) (10, 5, 0) (10, 10, 0); } }\n";
    assert_eq!(
        model_changes(ONE, shape),
        [Change::NetShape {
            fault: "f".into(),
            net: "control",
            old: [2, 2],
            new: [2, 3],
        }]
    );

    let through = ONE.replace("control", "through");
    assert_eq!(
        model_changes(ONE, &through),
        [Change::NetKind {
            fault: "f".into(),
            old: "control",
            new: "through",
        }]
    );

    let weighted = ONE
        .replace("(0, 10, 10);", "(0, 10, 10) w 3;")
        .replace("(10, 0, 0)", "(10, 0, 0) w 1.5");
    let c = model_changes(ONE, &weighted);
    let text = diff::Diff {
        units: "m".into(),
        changes: c.clone(),
    }
    .text();
    assert_eq!(
        text,
        "fault f: weight 1 -> 3 at `control` row 1 point 2; 2 weights changed\n"
    );
    assert_eq!(
        c,
        [Change::Weights {
            fault: "f".into(),
            net: "control",
            row: 1,
            point: 2,
            old: 1.0,
            new: 3.0,
            changed: 2,
        }]
    );

    let four = "fault f { degree 1 x 1; control { (0, 0, 10) (0, 10, 10); (5, 0, 5) (5, 10, 5); (7, 0, 2) (7, 10, 2); (10, 0, 0) (10, 10, 0); } }\n";
    let knots = four.replace(" } }\n", " } knots u 0 0 0.25 0.5 1 1; }\n");
    let c = model_changes(four, &knots);
    assert_eq!(c.len(), 1, "{c:?}");
    assert!(diff::Diff {
        units: "m".into(),
        changes: c
    }
    .text()
    .contains(
        "fault f: knots u 0 0 0.3333333333333333 0.6666666666666666 1 1 -> 0 0 0.25 0.5 1 1"
    ),);

    let degree = four.replace("degree 1 x 1", "degree 2 x 1");
    let c = model_changes(four, &degree);
    assert_eq!(
        c,
        [Change::FaultProperty {
            fault: "f".into(),
            property: "degree",
            old: Value::Pair([1, 1]),
            new: Value::Pair([2, 1]),
        }]
    );

    let resolution = ONE.replace("degree 1 x 1;", "degree 1 x 1; resolution 8 x 8;");
    assert_eq!(
        model_changes(ONE, &resolution),
        [Change::FaultProperty {
            fault: "f".into(),
            property: "resolution",
            old: Value::Pair([160, 80]),
            new: Value::Pair([8, 8]),
        }]
    );
}

#[test]
fn profiles_added_removed_changed() {
    let a = format!("{ONE}profile p {{ elevation 5; }}\nprofile q {{ elevation 1; }}\n");
    let b =
        format!("{ONE}profile p {{ section (0, 5) to (10, 5); }}\nprofile r {{ elevation 2; }}\n");
    assert_eq!(
        model_changes(&a, &b),
        [
            Change::ProfileChanged {
                profile: "p".into(),
                old: "elevation 5".into(),
                new: "section (0, 5) to (10, 5)".into(),
            },
            Change::ProfileRemoved {
                profile: "q".into(),
                plane: "elevation 1".into(),
            },
            Change::ProfileAdded {
                profile: "r".into(),
                plane: "elevation 2".into(),
            },
        ]
    );
}

// The command line.

fn faultline(args: &[&str]) -> std::process::Output {
    common::faultline(args, std::path::Path::new(env!("CARGO_MANIFEST_DIR")))
}

use common::code;

fn path(name: &str) -> String {
    input(name).display().to_string()
}

#[test]
fn cli_exits_0_for_equivalent_models_1_when_they_differ_2_on_io_errors() {
    let o = faultline(&["diff", &path("base"), &path("reformatted")]);
    assert_eq!(code(&o), 0);
    assert_eq!(String::from_utf8_lossy(&o.stdout), "no changes\n");

    let o = faultline(&["diff", &path("base"), &path("moved")]);
    assert_eq!(code(&o), 1);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("fault a: moved 5 m at `control` row 2 point 2"),
        "{out}"
    );

    assert_eq!(
        code(&faultline(&["diff", &path("base"), "missing.fault"])),
        2
    );
    assert_eq!(code(&faultline(&["diff", &path("base")])), 2);
}

#[test]
fn cli_reports_a_model_with_errors_like_check_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.fault");
    std::fs::write(&bad, "fault a { thickness -1; }\n").unwrap();
    let o = faultline(&["diff", &path("base"), &bad.display().to_string()]);
    assert_eq!(code(&o), 1);
    assert_eq!(String::from_utf8_lossy(&o.stdout), "", "nothing compared");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("error[E0303]") && err.contains("bad.fault:1:"),
        "{err}"
    );
    // The good model's notes and warnings are not printed.
    assert!(!err.contains("base.fault"), "{err}");
}

#[test]
fn cli_json_is_one_object_per_change_per_line() {
    let o = faultline(&[
        "--message-format",
        "json",
        "diff",
        &path("base"),
        &path("added"),
    ]);
    assert_eq!(code(&o), 1);
    let out = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert_eq!(lines.len(), 7, "{out}");
    assert_eq!(lines[0]["change"], "fault-removed");
    assert_eq!(lines[0]["fault"], "c");

    let o = faultline(&[
        "--message-format",
        "json",
        "diff",
        &path("base"),
        &path("base"),
    ]);
    assert_eq!(code(&o), 0);
    assert_eq!(String::from_utf8_lossy(&o.stdout), "");
}

/// A fault zone 2 thick at x = 40 (or 45), a tunnel along y = 50 and a
/// cavern: the model with excavations that the diff compares.
fn dig(fault_x: f64, excavations: &str) -> String {
    format!(
        r#"
model "dig" {{
    bounds (0, 0, 0) to (100, 100, 100);
    resolution 8 x 8;
}}

fault f {{
    degree 1 x 1;
    thickness 2;
    control {{
        ({fault_x}, -10, -10) ({fault_x}, 110, -10);
        ({fault_x}, -10, 110) ({fault_x}, 110, 110);
    }}
}}
{excavations}
"#
    )
}

const DIG_OLD: &str = r#"
tunnel t1 {
    axis { (10, 50, 50) (90, 50, 50) }
    section horseshoe 8 x 9;
}

excavation cav {
    label "Cavern";
    box (70, 20, 50) size (20, 8, 10) azimuth 90;
}

tunnel gone {
    axis { (10, 90, 20) (30, 90, 20) }
    section circle 4;
}
"#;

/// t1: its end moved 10 north and its section now a circle; cav: longer,
/// turned and recoloured; gone removed, shaft added.
const DIG_NEW: &str = r##"
tunnel t1 {
    axis { (10, 50, 50) (90, 60, 50) }
    section circle 6;
}

excavation cav {
    label "Cavern";
    color "#aa3300";
    box (70, 20, 50) size (24, 8, 10) azimuth 80;
}

tunnel shaft {
    axis { (60, 80, 10) (60, 80, 90) }
    section circle 5;
}
"##;

#[test]
fn excavations_added_removed_moved_resized_and_their_crossings() {
    let old = checked_source(&dig(40.0, DIG_OLD));
    let new = checked_source(&dig(45.0, DIG_NEW));
    let d = diff::diff(&old, &new).unwrap();
    let c = &d.changes;
    let has = |want: &Change| c.contains(want);
    assert!(
        has(&Change::ExcavationRemoved {
            excavation: "gone".into(),
            kind: "tunnel",
            shape: "axis of 2 points, length 20; section circle 4".into(),
        }),
        "{c:#?}"
    );
    assert!(c.iter().any(|x| matches!(x,
        Change::ExcavationAdded { excavation, kind: "tunnel", .. } if excavation == "shaft")));
    // The largest axis move: point 2, 10 north.
    assert!(
        has(&Change::ExcavationMoved {
            excavation: "t1".into(),
            point: 2,
            distance: 10.0,
            old: [90.0, 50.0, 50.0],
            new: [90.0, 60.0, 50.0],
            moved: 1,
        }),
        "{c:#?}"
    );
    assert!(has(&Change::ExcavationChanged {
        excavation: "t1".into(),
        kind: "tunnel",
        property: "section",
        old: Value::Word("horseshoe 8 x 9".into()),
        new: Value::Word("circle 6".into()),
    }));
    assert!(has(&Change::ExcavationChanged {
        excavation: "cav".into(),
        kind: "cavern",
        property: "box",
        old: Value::Word("box (70, 20, 50) size (20, 8, 10) azimuth 90".into()),
        new: Value::Word("box (70, 20, 50) size (24, 8, 10) azimuth 80".into()),
    }));
    assert!(has(&Change::ExcavationChanged {
        excavation: "cav".into(),
        kind: "cavern",
        property: "color",
        old: Value::Word("#333333 (default)".into()),
        new: Value::Word("#aa3300".into()),
    }));
    // The zone moved 5 east along the tunnel: t1 meets it 5 further on
    // (along an axis turned by atan(10 / 80), so 5 / cos of that), still
    // the one part `f`.
    let chainage = c
        .iter()
        .find_map(|x| match x {
            Change::CrossingChanged {
                excavation,
                quantity: "chainage",
                old,
                new,
                ..
            } if excavation == "t1" => Some((old.unwrap(), new.unwrap())),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{c:#?}"));
    let along = (80f64.powi(2) + 10f64.powi(2)).sqrt() / 80.0;
    assert!((chainage.0 - 30.0).abs() < 1e-6, "{chainage:?}");
    assert!((chainage.1 - 35.0 * along).abs() < 1e-3, "{chainage:?}");
    // The removed tunnel took its crossing (if any) with it; the shaft at
    // x = 60 meets no zone; every change is in report order.
    let sections: Vec<u8> = c
        .iter()
        .map(|x| match x {
            Change::FaultMoved { .. } => 1,
            Change::ExcavationAdded { .. }
            | Change::ExcavationRemoved { .. }
            | Change::ExcavationChanged { .. }
            | Change::ExcavationMoved { .. } => 5,
            Change::PartChanged { .. } => 6,
            Change::CrossingAdded { .. }
            | Change::CrossingRemoved { .. }
            | Change::CrossingChanged { .. } => 7,
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    let mut sorted = sections.clone();
    sorted.sort();
    assert_eq!(sections, sorted);
    // The same models give the same report; equal models none.
    assert_eq!(diff::diff(&old, &new).unwrap(), d);
    assert!(diff::diff(&old, &old).unwrap().is_empty());
    common::snapshots("diff", || {
        insta::assert_snapshot!("excavations", d.text());
        insta::assert_snapshot!("excavations.json", d.json_lines());
    });
}
