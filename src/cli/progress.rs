//! The progress line of a long build: which stage runs and how many are done,
//! shown on a terminal only, and only once the build has taken about a second.
//!
//! Nothing of it reaches a pipe, a CI log (`CI` set), `--quiet` or
//! `--message-format json`: those readers want the result, not a spinner.

use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::construct::{StageEvent, StageWatcher};

/// How long a build runs before its progress is shown.
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// Whether a build shows progress: on a terminal, outside CI, in human mode
/// and not quiet.
pub fn wanted(stderr_is_terminal: bool, ci: bool, quiet: bool, json: bool) -> bool {
    stderr_is_terminal && !ci && !quiet && !json
}

/// The progress of one build, hidden until [`SHOW_AFTER`] has passed.
pub struct Progress {
    bar: ProgressBar,
    done: Option<mpsc::Sender<()>>,
    shower: Option<JoinHandle<()>>,
}

impl Progress {
    /// A progress line for building `name`; `None` when progress is not wanted.
    pub fn start(name: &str, show: bool) -> Option<Progress> {
        if !show {
            return None;
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        let style = ProgressStyle::with_template("{spinner} {prefix} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner());
        bar.set_style(style);
        bar.set_prefix(format!("building {name}:"));
        bar.set_message("check");
        let (tx, rx) = mpsc::channel::<()>();
        let shown = bar.clone();
        let shower = std::thread::spawn(move || {
            if let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(SHOW_AFTER) {
                shown.set_draw_target(ProgressDrawTarget::stderr());
                shown.enable_steady_tick(Duration::from_millis(120));
            }
        });
        Some(Progress {
            bar,
            done: Some(tx),
            shower: Some(shower),
        })
    }

    /// The watcher to hand the construction's timings: each stage that
    /// starts is named, each that ends is counted.
    pub fn watcher(&self) -> StageWatcher {
        let bar = self.bar.clone();
        Arc::new(move |event| match event {
            StageEvent::Started(stage) => bar.set_message(stage),
            StageEvent::Finished(stage) => {
                bar.inc(1);
                let n = bar.position();
                bar.set_message(format!("{stage} done ({n} stages done)"));
            }
        })
    }

    /// Runs `f` (which prints) with the progress line out of the way.
    pub fn suspend<T>(&self, f: impl FnOnce() -> T) -> T {
        self.bar.suspend(f)
    }
}

impl Drop for Progress {
    /// The line is removed when the build ends, whatever the outcome.
    fn drop(&mut self) {
        drop(self.done.take());
        if let Some(shower) = self.shower.take() {
            let _ = shower.join();
        }
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_only_on_a_terminal_outside_ci_in_human_mode() {
        assert!(wanted(true, false, false, false));
        assert!(!wanted(false, false, false, false), "a pipe");
        assert!(!wanted(true, true, false, false), "CI");
        assert!(!wanted(true, false, true, false), "--quiet");
        assert!(!wanted(true, false, false, true), "json");
        assert!(Progress::start("m", false).is_none());
    }

    #[test]
    fn a_quick_build_never_draws_and_the_watcher_counts_stages() {
        let p = Progress::start("m", true).expect("wanted");
        let w = p.watcher();
        w(StageEvent::Started("bodies"));
        w(StageEvent::Finished("bodies"));
        w(StageEvent::Finished("interact"));
        assert_eq!(p.bar.position(), 2);
        assert!(p.bar.is_hidden(), "hidden before a second has passed");
    }
}
