//! The front end: what parses, where spans point, and how syntax errors read.

mod common;

use faultline::diag::{render_human, render_json, Diagnostic};
use faultline::syntax::ast::*;
use faultline::syntax::parse;

/// Every construct of the language (docs/language.md), with the elided rows filled in.
pub const DSL_SAMPLE: &str = r##"
model "Huizhou powerhouse" {
    units m;                              // m | ft; default m
    crs "EPSG:4547";                      // optional, carried into outputs
    bounds (0, 0, 0) to (400, 300, 400);  // clip box; default: bounding box of all faults
    resolution 160 x 80;                  // default samples along u x v for every fault
    tolerance 0.001;                      // geometric tolerance in model units; default 0.001
}

fault f304 {
    label "F304, NE master fault";        // optional display name
    degree 3 x 3;                         // default 3 x 3, lowered (with a note) if the net is smaller
    thickness 3.0;                        // fault-zone width; 0 = a bare surface (no body)
    slip (0, 0, -1.5);                    // default displacement this fault imposes on what it cuts
    color "#d62728";                      // optional; default from a fixed palette by order
    resolution 160 x 80;                  // optional override
    control {                             // control net: one row per statement, equal lengths
        (0, 0, 400) (0, 100, 410) (0, 200, 405) w 2.0 (0, 300, 400);
        (50, 0, 200) (50, 100, 210) (50, 200, 205) (50, 300, 200);
    }
    knots u 0 0 0 0 0.5 1 1 1 1;          // optional with `control`; default clamped uniform
    knots v 0 0 0 0 1 1 1 1;
}

fault f49 {
    thickness 1.5;
    through {                             // observed points (a grid of picks): the control
        (0, 0, 0) (1, 0, 0) (2, 0, 0) (3, 0, 0);          // net is back-calculated so that the surface
        (0, 1, 0) (1, 1, 0) (2, 1, 0) (3, 1, 0);          // passes through them (global interpolation,
    }                                     // in u, then in v)
}

f49 cuts f304 small;                      // f49 is younger and breaks f304
f31 cuts f304 large slip (0, 0, -12);     // per-relation slip overrides the fault's
f33 abuts f49;                            // f33 is younger and terminates at f49
f47 after f33;                            // younger, no geometric interaction asserted

profile EL135 { elevation 135; }          // horizontal plane section, drawn as a map
profile AA { section (0, 150) to (400, 150); }   // vertical section along a line
"##;

fn ok(src: &str) -> File {
    match parse(src) {
        Ok(f) => f,
        Err(d) => panic!("{}", render_human(&d, "input.fault", src, false)),
    }
}

fn errors(src: &str) -> Vec<Diagnostic> {
    match parse(src) {
        Ok(f) => panic!("expected errors, parsed {f:#?}"),
        Err(d) => d,
    }
}

fn text(src: &str, span: faultline::diag::Span) -> &str {
    &src[span.start..span.end]
}

fn fault<'f>(file: &'f File, name: &str) -> &'f FaultBlock {
    file.items
        .iter()
        .find_map(|i| match i {
            Item::Fault(f) if f.name.name == name => Some(f),
            _ => None,
        })
        .expect("fault present")
}

#[test]
fn every_example_parses() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).expect("examples dir") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "fault") {
            let src = std::fs::read_to_string(&path).expect("read example");
            ok(&src);
            n += 1;
        }
    }
    assert!(n > 0, "no examples found");
}

#[test]
fn dsl_sample_parses_every_item_kind() {
    let f = ok(DSL_SAMPLE);
    let kinds: Vec<&str> = f
        .items
        .iter()
        .map(|i| match i {
            Item::Model(_) => "model",
            Item::Fault(_) => "fault",
            Item::Relation(_) => "relation",
            Item::Profile(_) => "profile",
            Item::Excavation(_) => "excavation",
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "model", "fault", "fault", "relation", "relation", "relation", "relation", "profile",
            "profile"
        ]
    );
}

#[test]
fn comments_are_collected_in_source_order() {
    let f = ok(DSL_SAMPLE);
    assert_eq!(f.comments.len(), 23);
    assert!(f
        .comments
        .windows(2)
        .all(|w| w[0].span.end <= w[1].span.start));
    for c in &f.comments {
        assert_eq!(text(DSL_SAMPLE, c.span), c.text);
    }
}

#[test]
fn name_spans_point_at_the_name() {
    let src = DSL_SAMPLE;
    let f = ok(src);
    let f304 = fault(&f, "f304");
    assert_eq!(text(src, f304.name.span), "f304");
    assert_eq!(text(src, f304.keyword), "fault");
    assert!(text(src, f304.span).starts_with("fault f304 {"));
    assert!(text(src, f304.span).ends_with('}'));
}

#[test]
fn statement_spans_include_the_semicolon() {
    let src = DSL_SAMPLE;
    let f304 = fault(&ok(src), "f304").clone();
    assert_eq!(text(src, f304.props[2].span), "thickness 3.0;");
    assert_eq!(text(src, f304.props[3].span), "slip (0, 0, -1.5);");
    let FaultPropKind::Slip(p) = &f304.props[3].kind else {
        panic!("slip expected")
    };
    assert_eq!(text(src, p.span), "(0, 0, -1.5)");
    assert_eq!(text(src, p.z.span), "-1.5");
    assert_eq!(p.z.value, -1.5);
}

#[test]
fn net_spans_cover_rows_points_and_weights() {
    let src = DSL_SAMPLE;
    let f304 = fault(&ok(src), "f304").clone();
    let FaultPropKind::Control(net) = &f304.props[6].kind else {
        panic!("control expected")
    };
    assert_eq!(text(src, net.keyword), "control");
    assert!(text(src, net.span).starts_with("control {") && text(src, net.span).ends_with('}'));
    assert_eq!(net.rows.len(), 2);
    let row = &net.rows[0];
    assert!(text(src, row.span).starts_with("(0, 0, 400)") && text(src, row.span).ends_with(';'));
    assert_eq!(text(src, row.points[2].span), "(0, 200, 405) w 2.0");
    assert_eq!(row.points[2].weight.as_ref().map(|w| w.value), Some(2.0));
}

#[test]
fn relation_spans_and_modes() {
    let src = DSL_SAMPLE;
    let f = ok(src);
    let rels: Vec<&Relation> = f
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Relation(r) => Some(r),
            _ => None,
        })
        .collect();
    let r = rels[1];
    assert_eq!(text(src, r.span), "f31 cuts f304 large slip (0, 0, -12);");
    assert_eq!(text(src, r.verb), "cuts");
    assert_eq!(
        (r.younger.name.as_str(), r.older.name.as_str()),
        ("f31", "f304")
    );
    let RelationKind::Cuts {
        mode: Some((mode, span)),
        slip: Some(_),
    } = &r.kind
    else {
        panic!("cuts with mode and slip expected")
    };
    assert_eq!((*mode, text(src, *span)), (CutMode::Large, "large"));
    assert_eq!(rels[2].kind, RelationKind::Abuts);
    assert_eq!(rels[3].kind, RelationKind::After);
}

#[test]
fn numbers_keep_their_text_and_overflow_to_infinity() {
    let src = "fault f { thickness 2.5E+2; slip (1e-3, +4, -12); resolution 3 x 1e999; }";
    let f = fault(&ok(src), "f").clone();
    let FaultPropKind::Thickness(t) = &f.props[0].kind else {
        panic!()
    };
    assert_eq!((t.text.as_str(), t.value), ("2.5E+2", 250.0));
    let FaultPropKind::Slip(p) = &f.props[1].kind else {
        panic!()
    };
    assert_eq!(
        (p.x.value, p.y.text.as_str(), p.z.value),
        (1e-3, "+4", -12.0)
    );
    let FaultPropKind::Resolution(r) = &f.props[2].kind else {
        panic!()
    };
    assert!(r.v.value.is_infinite());
}

#[test]
fn strings_are_unescaped() {
    let src = r#"fault f { label "a \"b\" \\ c"; }"#;
    let f = fault(&ok(src), "f").clone();
    let FaultPropKind::Label(l) = &f.props[0].kind else {
        panic!()
    };
    assert_eq!(l.value, r#"a "b" \ c"#);
    assert_eq!(text(src, l.span), r#""a \"b\" \\ c""#);
}

#[test]
fn pairs_accept_x_without_spaces_and_upper_case() {
    let src = "model { resolution 160x80; } fault f { degree 3 X 3; resolution 4 x5; }";
    let f = ok(src);
    let Item::Model(m) = &f.items[0] else {
        panic!()
    };
    let ModelPropKind::Resolution(r) = &m.props[0].kind else {
        panic!()
    };
    assert_eq!((r.u.value, r.v.value), (160.0, 80.0));
    assert_eq!(text(src, r.span), "160x80");
    assert_eq!(fault(&f, "f").props.len(), 2);
}

#[test]
fn keywords_are_contextual() {
    let src = "fault model {} fault cuts {} fault small {} fault slip {}\n\
               slip cuts small large slip (0, 0, 1);\nmodel abuts cuts;\nfault after model;";
    let f = ok(src);
    assert_eq!(f.items.len(), 7);
    let Item::Relation(r) = &f.items[4] else {
        panic!()
    };
    assert_eq!(
        (r.younger.name.as_str(), r.older.name.as_str()),
        ("slip", "small")
    );
}

#[test]
fn properties_repeat_and_keep_source_order() {
    let f = ok("fault f { thickness 1; label \"a\"; thickness 2; }");
    let f = fault(&f, "f");
    assert_eq!(f.props.len(), 3);
    assert!(matches!(&f.props[2].kind, FaultPropKind::Thickness(t) if t.text == "2"));
}

#[test]
fn model_origin_and_unnamed_model() {
    let f = ok("model { origin (500000, 2500000, 0); units ft; }");
    let Item::Model(m) = &f.items[0] else {
        panic!()
    };
    assert!(m.name.is_none());
    assert!(matches!(&m.props[0].kind, ModelPropKind::Origin(p) if p.y.text == "2500000"));
}

#[test]
fn empty_and_comment_only_files_parse() {
    assert!(ok("").items.is_empty());
    let f = ok("// only\n/* comments */\n");
    assert_eq!(f.comments.len(), 2);
    assert_eq!(f.comments[1].kind, CommentKind::Block);
}

#[test]
fn block_comments_do_not_nest() {
    let src = "/* a /* b */ fault f {}";
    let f = ok(src);
    assert_eq!(f.comments[0].text, "/* a /* b */");
    assert_eq!(f.items.len(), 1);
}

/// Snapshot of both renderings of the errors of `src`.
fn snapshot_errors(name: &str, src: &str) {
    let diags = errors(src);
    let human = render_human(&diags, "input.fault", src, false);
    let json = render_json(&diags, "input.fault", src);
    for d in &diags {
        assert!(
            !d.message.contains("_stmt") && !d.message.contains("kw_"),
            "{}",
            d.message
        );
    }
    common::snapshots("syntax", || {
        insta::assert_snapshot!(
            name,
            format!("{src}\n---- human ----\n{human}---- json ----\n{json}")
        );
    });
}

#[test]
fn error_missing_semicolon() {
    snapshot_errors(
        "missing_semicolon",
        "fault f1 {\n    thickness 3\n    label \"x\";\n}\n",
    );
}

#[test]
fn error_missing_closing_brace() {
    snapshot_errors(
        "missing_brace",
        "fault f1 {\n    thickness 3;\n\nfault f2 {\n    thickness 1;\n}\n",
    );
}

#[test]
fn error_missing_closing_brace_at_end_of_file() {
    snapshot_errors(
        "missing_brace_eof",
        "fault f1 {\n    control {\n        (0, 0, 0) (1, 0, 0);\n",
    );
}

#[test]
fn error_unterminated_string() {
    snapshot_errors(
        "unterminated_string",
        "fault f1 {\n    label \"F1, master;\n}\n",
    );
}

#[test]
fn error_bad_escape() {
    snapshot_errors("bad_escape", "fault f1 {\n    label \"tab\\there\";\n}\n");
}

#[test]
fn error_unterminated_block_comment() {
    snapshot_errors(
        "unterminated_block_comment",
        "fault f1 {}\n/* never closed\nfault f2 {}\n",
    );
}

#[test]
fn error_garbage_at_top_level() {
    snapshot_errors("garbage_top_level", "fault f1 {}\n@@ 12\nfault f2 {}\n");
}

#[test]
fn error_point_with_two_coordinates() {
    snapshot_errors(
        "point_two_coordinates",
        "fault f1 {\n    slip (0, -1.5);\n}\n",
    );
}

#[test]
fn error_unknown_relation_verb() {
    snapshot_errors("unknown_verb", "f2 crosses f1;\n");
}

#[test]
fn error_misspelt_property_suggests_the_keyword() {
    snapshot_errors("misspelt_property", "fault f1 {\n    thicknes 3;\n}\n");
}

#[test]
fn error_two_broken_items_give_two_errors() {
    let src = "fault f1 {\n    thickness 3\n}\n\nfault ok {}\n\nfault f2 {\n    slip (0, 0);\n}\nf2 cuts f1;\n";
    assert_eq!(errors(src).len(), 2);
    snapshot_errors("two_broken_items", src);
}

#[test]
fn error_at_end_of_unfinished_relation() {
    snapshot_errors("unfinished_relation", "f2 cuts f1 small");
}

#[test]
fn a_spacing_and_an_extend_parse_with_their_spans() {
    let src = "model { resolution 250 m; }\nfault a { resolution 2.5e2ft; }\nfault b { resolution 8x9; }\na abuts b extend;\nb abuts a;\n";
    let f = ok(src);
    let Item::Model(m) = &f.items[0] else {
        panic!("a model first")
    };
    let ModelPropKind::Spacing(s) = &m.props[0].kind else {
        panic!("a spacing: {:?}", m.props[0])
    };
    assert_eq!((s.value.value, text(src, s.unit.span)), (250.0, "m"));
    assert_eq!(text(src, s.span), "250 m");
    let FaultPropKind::Spacing(s) = &fault(&f, "a").props[0].kind else {
        panic!("a fault spacing")
    };
    assert_eq!(
        (s.value.text.as_str(), s.unit.name.as_str()),
        ("2.5e2", "ft")
    );
    assert!(matches!(
        fault(&f, "b").props[0].kind,
        FaultPropKind::Resolution(_)
    ));
    let Item::Relation(r) = &f.items[3] else {
        panic!("a relation")
    };
    let RelationKind::AbutsExtend(kw) = r.kind else {
        panic!("abuts extend: {:?}", r.kind)
    };
    assert_eq!(text(src, kw), "extend");
    assert_eq!(text(src, r.span), "a abuts b extend;");
    let Item::Relation(r) = &f.items[4] else {
        panic!("a relation")
    };
    assert_eq!(r.kind, RelationKind::Abuts);
    // Not units: `mm`, `m2`; `extended` is no keyword.
    for bad in [
        "fault a { resolution 2 mm; }",
        "fault a { resolution 2 m2; }",
        "a abuts b extended;",
    ] {
        assert!(!errors(bad).is_empty(), "{bad}");
    }
}
