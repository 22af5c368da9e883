//! Wall-clock time per stage, for `build --timings`, and the stage events a
//! progress display follows.

use std::sync::Arc;
use std::time::{Duration, Instant};

/// What a watcher of the stages is told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageEvent {
    /// A stage timed by [`Timings::record`] starts.
    Started(&'static str),
    /// A stage is done (also the stages that ran side by side).
    Finished(&'static str),
}

/// Someone who follows the stages as they run (the CLI's progress bar).
pub type StageWatcher = Arc<dyn Fn(StageEvent) + Send + Sync>;

/// Wall-clock time per stage, in the order the stages ran.
#[derive(Clone, Default)]
pub struct Timings {
    pub stages: Vec<(&'static str, Duration)>,
    watcher: Option<StageWatcher>,
}

impl std::fmt::Debug for Timings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Timings")
            .field("stages", &self.stages)
            .field("watched", &self.watcher.is_some())
            .finish()
    }
}

impl Timings {
    /// Timings whose stages are also reported to `watcher` as they start and end.
    pub fn watched(watcher: StageWatcher) -> Self {
        Timings {
            stages: Vec::new(),
            watcher: Some(watcher),
        }
    }

    fn tell(&self, event: StageEvent) {
        if let Some(w) = &self.watcher {
            w(event);
        }
    }

    /// Runs `f`, recording its wall-clock time under `stage`.
    pub fn record<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        self.tell(StageEvent::Started(stage));
        let start = Instant::now();
        let out = f();
        self.stages.push((stage, start.elapsed()));
        self.tell(StageEvent::Finished(stage));
        out
    }

    /// A stage timed by the caller (stages that run side by side).
    pub fn push(&mut self, stage: &'static str, took: Duration) {
        self.stages.push((stage, took));
        self.tell(StageEvent::Finished(stage));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn a_watcher_sees_every_stage_start_and_end_in_order() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let log = Arc::clone(&seen);
        let mut t = Timings::watched(Arc::new(move |e| log.lock().unwrap().push(e)));
        t.record("bodies", || ());
        t.push("interact", Duration::from_millis(3));
        assert_eq!(
            *seen.lock().unwrap(),
            [
                StageEvent::Started("bodies"),
                StageEvent::Finished("bodies"),
                StageEvent::Finished("interact"),
            ]
        );
        assert_eq!(t.stages.len(), 2);
    }
}
