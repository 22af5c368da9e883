//! The memory budget (E0313): the estimate against peaks measured on release
//! builds, how it grows, the resolution it proposes, and where the error points.

mod common;

use faultline::check::budget::{
    check, estimate, fitting_resolution, Limit, LimitSource, BASE_BYTES,
};
use faultline::diag::codes;
use faultline::model::Model;

const PAPER: &str = include_str!("../examples/paper-network.fault");

fn model(source: &str) -> Model {
    let (checked, diags) = faultline::check(source);
    checked
        .unwrap_or_else(|| panic!("{diags:#?}"))
        .lowered
        .model
}

fn paper(u: u32, v: u32) -> Model {
    let at = format!("resolution {u} x {v};");
    model(&PAPER.replacen("resolution 160 x 80;", &at, 1))
}

fn generated(faults: usize, resolution: (u32, u32)) -> Model {
    generated_with(faults, resolution, true)
}

fn generated_with(faults: usize, resolution: (u32, u32), relations: bool) -> Model {
    model(&common::generate::network(&common::generate::NetworkSpec {
        faults,
        resolution,
        seed: 1,
        relations,
    }))
}

/// Peak RSS (`/usr/bin/time -f %M`, kB) of `faultline build` in a release
/// build on the 2-core, 24 GB machine of 2026-12-18: examples/paper-network.fault
/// with its model resolution changed, and `gen_network N UxV 1` (with
/// relations). The paper network at 640 x 320 and 1024 x 1024, 200
/// generated faults at 160 x 80 and 1,000 at 40 x 30 were measured before
/// the interactions took the bodies over (peaks at least today's: 1,000 at
/// 40 x 30 reached 448 MB on today's build before it was stopped, against
/// 452 MB before); the others on the build that does. 1,000 generated
/// faults at 160 x 80 without relations (`gen_network 1000 160x80 1
/// --no-relations`) peaked in the validity check's overlap measurement (a
/// box tree for every part at once): 4.9 GB, the same before and after the
/// glb was streamed to its file; with those trees held per sweep batch, the
/// consistency sweep's groups of 256 faults reach the same peak (4.85 GB). Each point: the most the estimate may exceed
/// the peak by.
#[test]
fn the_estimate_bounds_the_measured_peaks() {
    let points: [(&str, Model, u64, u64); 9] = [
        ("paper 160 x 80", paper(160, 80), 60_828, 2),
        ("paper 320 x 160", paper(320, 160), 222_548, 2),
        ("paper 640 x 320", paper(640, 320), 1_006_320, 2),
        ("paper 1024 x 1024", paper(1024, 1024), 4_713_956, 2),
        ("gen 100 40x30", generated(100, (40, 30)), 84_476, 2),
        ("gen 100 160x80", generated(100, (160, 80)), 705_868, 2),
        ("gen 200 160x80", generated(200, (160, 80)), 1_449_780, 2),
        // The peak of many coarse faults is the consistency sweep front.
        ("gen 1000 40x30", generated(1000, (40, 30)), 462_544, 3),
        (
            "gen 1000 160x80 no relations",
            generated_with(1000, (160, 80), false),
            4_907_628,
            2,
        ),
    ];
    for (name, m, kb, within) in points {
        let measured = kb * 1024;
        let est = estimate(&m).bytes;
        assert!(est >= measured, "{name}: {est} < {measured}");
        assert!(
            est <= within * measured,
            "{name}: {est} > {within} x {measured}"
        );
    }
}

#[test]
fn a_fault_zone_and_its_cuts_cost_more_than_a_bare_surface() {
    let bare = model("fault a { control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }");
    let zone =
        model("fault a { thickness 1; control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }");
    assert!(estimate(&zone).bytes > estimate(&bare).bytes);
    let cut = paper(160, 80);
    let mut uncut = cut.clone();
    uncut.relations.clear();
    assert!(estimate(&cut).bytes > estimate(&uncut).bytes);
}

#[test]
fn the_fitting_resolution_fits_and_a_finer_one_does_not() {
    let m = paper(1024, 1024);
    let limit = 1 << 30;
    assert!(estimate(&m).bytes > limit);
    let (u, v) = fitting_resolution(&m, limit).expect("a resolution fits in 1 GB");
    assert!(u < 1024 && u == v, "{u} x {v}");
    let at = |n: u32| {
        let mut m = m.clone();
        m.faults.iter_mut().for_each(|f| f.resolution = (n, n));
        estimate(&m).bytes
    };
    assert!(at(u) <= limit && at(u + 1) > limit, "{u}");
    assert_eq!(fitting_resolution(&m, BASE_BYTES), None);
}

#[test]
fn the_error_is_located_at_the_costliest_resolution() {
    let src = "model { resolution 16 x 16; }\n\
               fault a { control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }\n\
               fault b { resolution 4096 x 4096; control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }\n";
    let (checked, _) = faultline::check(src);
    let checked = checked.expect("checks");
    let file = faultline::syntax::parse(src).expect("parses");
    let limit = Limit {
        bytes: 1 << 30,
        source: LimitSource::Given,
    };
    let d = check(
        checked.model(),
        Some(&file),
        &checked.lowered.spans.faults,
        limit,
    )
    .expect_err("4096 x 4096 needs more than 1 GB");
    assert_eq!(d.code, codes::MEMORY_BUDGET);
    let span = d.primary_span().expect("located");
    assert_eq!(&src[span.start..span.end], "resolution 4096 x 4096;");
    let help = d.help.as_deref().unwrap_or_default();
    assert!(help.contains("in fault `b`"), "{help}");
    assert!(check(
        checked.model(),
        Some(&file),
        &[],
        Limit {
            bytes: u64::MAX,
            ..limit
        }
    )
    .is_ok());
}

/// `resolution 250 m;` on a 55 km fault: the counts come from its length
/// and the budget sees them at check time; the help gives a spacing.
#[test]
fn a_spacing_too_fine_for_the_budget_is_refused_with_a_spacing_that_fits() {
    let src = "model { resolution 5 m; }\n\
               fault long { control { (0, 0, 0) (0, 12000, 0); (55000, 0, 0) (55000, 12000, 0); } }\n";
    let (checked, diags) = faultline::check(src);
    // 55 km / 5 m = 11,000 intervals: more than 4096 per direction is E0304
    // at check time, so this model is refused before the budget...
    assert!(checked.is_none());
    assert!(diags.iter().any(|d| d.code == codes::RESOLUTION_RANGE));
    let src = src.replace("5 m", "20 m");
    let (checked, diags) = faultline::check(&src);
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let f = &checked.model().faults[0];
    assert_eq!(f.resolution, (2751, 601), "55 km and 12 km at 20 m");
    let file = faultline::syntax::parse(&src).expect("parses");
    let limit = Limit {
        bytes: 256 << 20,
        source: LimitSource::Given,
    };
    let spans = &checked.lowered.spans.faults;
    let d = check(checked.model(), Some(&file), spans, limit).expect_err("2751 x 601 > 256 MB");
    let span = d.primary_span().expect("located");
    assert_eq!(&src[span.start..span.end], "resolution 20 m;");
    let help = d.help.as_deref().unwrap_or_default();
    let spacing: f64 = help
        .strip_prefix("`resolution ")
        .and_then(|h| h.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a spacing in the help: {help}"));
    assert!(
        help.contains(&format!("resolution {spacing} m;` in the model")),
        "{help}"
    );
    // ...and the spacing proposed does fit.
    let fits = src.replace("20 m", &format!("{spacing} m"));
    let (checked, _) = faultline::check(&fits);
    let checked = checked.expect("checks");
    let file = faultline::syntax::parse(&fits).expect("parses");
    assert!(
        check(checked.model(), Some(&file), spans, limit).is_ok(),
        "{spacing}"
    );
}

/// An extended fault may have up to twice its samples per extension: the
/// budget counts them before anything is built.
#[test]
fn an_extended_fault_costs_what_its_extension_may_add() {
    let plain = "fault a { control { (0, 0, 0) (0, 1, 0); (1, 0, 0) (1, 1, 0); } }\n\
                 fault b { control { (2, 0, 0) (2, 1, 0); (2, 0, 1) (2, 1, 1); } }\n\
                 a abuts b;\n";
    let extended = plain.replace("a abuts b;", "a abuts b extend;");
    let (p, e) = (estimate(&model(plain)), estimate(&model(&extended)));
    let own = 160 * 80 * faultline::check::budget::BYTES_PER_SHEET_SAMPLE;
    assert_eq!(
        e.bytes - p.bytes,
        own,
        "one extension: the fault's samples once more"
    );
}
