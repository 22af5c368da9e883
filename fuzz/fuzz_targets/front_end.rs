//! Any bytes through the whole front end: parse, check, order, fmt. Crashes it
//! finds go into `tests/inputs/crashes/` so that `tests/no_panic.rs` keeps them.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else { return };
    let (checked, diags) = faultline::check(src);
    let _ = faultline::diag::render_human(&diags, "f.fault", src, false);
    let _ = faultline::diag::render_json(&diags, "f.fault", src);
    if let Some(c) = checked {
        assert_eq!(c.plan.order.len(), c.model().faults.len());
    }
    if let Ok(file) = faultline::syntax::parse(src) {
        let once = faultline::fmt::format(&file, src);
        let again = faultline::syntax::parse(&once).expect("fmt output parses");
        assert_eq!(faultline::fmt::format(&again, &once), once, "fmt is idempotent");
    }
});
