//! Wall-clock time per stage, for `build --timings`.

use std::time::{Duration, Instant};

/// Wall-clock time per stage, in the order the stages ran.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub stages: Vec<(&'static str, Duration)>,
}

impl Timings {
    /// Runs `f`, recording its wall-clock time under `stage`.
    pub fn record<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.stages.push((stage, start.elapsed()));
        out
    }

    /// A stage timed by the caller (stages that run side by side).
    pub fn push(&mut self, stage: &'static str, took: Duration) {
        self.stages.push((stage, took));
    }
}

/// Runs `f`, returning its result and how long it took.
pub(super) fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let start = Instant::now();
    let out = f();
    (out, start.elapsed())
}
