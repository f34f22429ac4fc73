//! `progress=True`: the library's progress (`rlsp::progress`) shown by the
//! Python object `rlsp._progress.Bar` (tqdm when installed, else a line of
//! text on stderr). Updates are throttled here, so Python is called at most
//! about ten times a second whatever the workers report.

use pyo3::prelude::*;
use rlsp::progress::Reporter;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Forwards to a Python bar, taking the GIL for each call.
struct PyBar {
    bar: Py<PyAny>,
    /// When Python was last told, and the total of the task.
    last: Mutex<(Instant, u64)>,
}

impl PyBar {
    /// Calls the bar's `method`; a bar that fails (a closed stderr) must not
    /// fail the computation it watches, so its error is only reported.
    fn call(&self, method: &str, args: Args<'_>) {
        Python::attach(|py| {
            let result = match args {
                Args::Start(label, total) => self.bar.call_method1(py, method, (label, total)),
                Args::Done(done) => self.bar.call_method1(py, method, (done,)),
                Args::None => self.bar.call_method0(py, method),
            };
            if let Err(e) = result {
                e.write_unraisable(py, None);
            }
        });
    }
}

/// The arguments of the bar's three methods.
enum Args<'a> {
    Start(&'a str, u64),
    Done(u64),
    None,
}

impl Reporter for PyBar {
    fn start(&self, label: &str, total: u64) {
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) = (Instant::now(), total);
        self.call("start", Args::Start(label, total));
    }

    fn update(&self, done: u64) {
        {
            let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
            if done < last.1 && last.0.elapsed() < Duration::from_millis(100) {
                return;
            }
            last.0 = Instant::now();
        }
        self.call("update", Args::Done(done));
    }

    fn finish(&self) {
        self.call("close", Args::None);
    }
}

/// Runs `f` without the GIL, showing its progress when `progress` is true.
///
/// # Errors
/// If `rlsp._progress` cannot be imported.
pub(crate) fn detach<T: Send>(
    py: Python<'_>,
    progress: bool,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    if !progress {
        return Ok(py.detach(f));
    }
    let bar = py.import("rlsp._progress")?.call_method0("Bar")?.unbind();
    let reporter = Arc::new(PyBar {
        bar,
        last: Mutex::new((Instant::now(), 0)),
    });
    Ok(py.detach(|| rlsp::progress::with_reporter(reporter, f)))
}
