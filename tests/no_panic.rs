//! Robustness: `check`, `order` and `fmt` never panic, whatever the input.
//! Thousands of deterministic mutants of every example and test input go
//! through the whole front end; formatted mutants must still be idempotent and
//! mean the same. Crashes found by `fuzz/` are kept in `tests/inputs/crashes/`.

mod common;

use common::mutate::mutants;

fn corpus() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for dir in ["examples", "tests/inputs/fmt", "tests/inputs/crashes"] {
        for p in common::fault_files(dir) {
            let bytes = std::fs::read(&p).unwrap();
            out.push((
                p.display().to_string(),
                String::from_utf8_lossy(&bytes).into_owned(),
            ));
        }
    }
    out
}

/// Everything a user can run on a text without geometry, with the properties
/// that must hold for any input.
fn front_end(src: &str) {
    let (checked, diags) = faultline::check(src);
    let errors = faultline::diag::has_errors(&diags);
    assert_eq!(
        checked.is_some(),
        !errors,
        "a model is returned exactly when there is no error"
    );
    let _ = faultline::diag::render_human(&diags, "m.fault", src, false);
    let _ = faultline::diag::render_json(&diags, "m.fault", src);
    if let Some(c) = &checked {
        assert_eq!(c.plan.order.len(), c.model().faults.len());
    }
    if let Ok(file) = faultline::syntax::parse(src) {
        let once = faultline::fmt::format(&file, src);
        let reparsed = faultline::syntax::parse(&once).unwrap_or_else(|d| {
            panic!("fmt output does not parse: {d:?}\n--- input\n{src}\n--- output\n{once}")
        });
        let twice = faultline::fmt::format(&reparsed, &once);
        assert_eq!(once, twice, "fmt not idempotent\n--- input\n{src}");
        let (again, _) = faultline::check(&once);
        assert_eq!(
            checked.as_ref().map(|c| c.model()),
            again.as_ref().map(|c| c.model()),
            "fmt changed the model\n--- input\n{src}"
        );
    }
}

/// Every input as it is, the crash inputs above all: a mutant of a crash
/// input need not crash, the input itself must not.
#[test]
fn every_input_as_it_is_never_panics() {
    let corpus = corpus();
    for (name, src) in &corpus {
        if std::panic::catch_unwind(|| front_end(src)).is_err() {
            panic!("front end panicked on {name}");
        }
    }
    let crashes = corpus
        .iter()
        .filter(|(n, _)| n.contains("tests/inputs/crashes/"))
        .count();
    println!(
        "{} inputs replayed, {crashes} of them crash inputs",
        corpus.len()
    );
}

#[test]
fn mutants_of_every_input_never_panic() {
    let corpus = corpus();
    assert!(corpus.len() >= 4);
    let mut total = 0;
    for (i, (name, src)) in corpus.iter().enumerate() {
        // The cost of a mutant is the size of its file: powerhouse.fault is
        // 85% of the corpus's bytes and holds no construct the smaller
        // inputs lack (they get 1500 mutants each), so a tenth of the
        // mutants covers it; the test takes a fifth of the time.
        let count = if src.len() > 8192 { 150 } else { 1500 };
        for m in mutants(src, 0xfa17 + i as u64, count) {
            let text = String::from_utf8_lossy(&m);
            let result = std::panic::catch_unwind(|| front_end(&text));
            if result.is_err() {
                panic!("front end panicked on a mutant of {name}:\n{text}");
            }
            total += 1;
        }
    }
    assert!(total >= 6000, "only {total} mutants");
}
