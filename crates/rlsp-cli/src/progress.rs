//! The library's progress (`rlsp::progress`) as an indicatif bar on
//! stderr, drawn only when stderr is a terminal and `--quiet` is not given.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rlsp::progress::Reporter;
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};

/// One bar per task, replaced when the next task starts.
#[derive(Default)]
struct Bar(Mutex<Option<ProgressBar>>);

impl Bar {
    fn bar(&self) -> Option<ProgressBar> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl Reporter for Bar {
    fn start(&self, label: &str, total: u64) {
        // A total of 0 is an open-ended task: a spinner and the count.
        let (length, template) = if total == 0 {
            (None, "{spinner} {msg}: {pos}  {elapsed}")
        } else {
            (
                Some(total),
                "{msg} [{bar:30}] {pos}/{len}  {elapsed} (eta {eta})",
            )
        };
        let bar = ProgressBar::with_draw_target(length, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(template)
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_message(label.to_string());
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar);
    }

    fn update(&self, done: u64) {
        if let Some(bar) = self.bar() {
            // Workers report their running counts out of order; keep the
            // largest.
            if done > bar.position() {
                bar.set_position(done);
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.0.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }
}

/// Runs `f` with a progress bar for the library's long tasks, unless
/// `quiet` or stderr is not a terminal (piped, redirected, CI).
pub fn with_bar<T>(quiet: bool, f: impl FnOnce() -> T) -> T {
    if quiet || !std::io::stderr().is_terminal() {
        return f();
    }
    rlsp::progress::with_reporter(Arc::new(Bar::default()), f)
}
