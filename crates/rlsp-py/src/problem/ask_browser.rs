//! `Problem.ask(answer="browser")`: the study's page served from Python,
//! as `rlsp ask --answers browser` serves it (rlsp-serve).

use super::ask::result;
use crate::convert::lib_error;
use pyo3::prelude::*;
use rlsp::queries::Asking;
use rlsp::Problem;

/// Whether `answer=` asks for the browser: the text "browser" (any other
/// text is refused; a callable or None is not the browser).
pub(super) fn is_browser(answer: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
    let Some(a) = answer else { return Ok(false) };
    if let Ok(text) = a.extract::<String>() {
        if text == "browser" {
            return Ok(true);
        }
        return Err(crate::convert::invalid(format!(
            "answer= takes a callable, None (simulated from theta_true) or \"browser\", got {text:?}"
        )));
    }
    if !a.is_callable() {
        return Err(crate::convert::invalid(
            "answer= takes a callable, None (simulated from theta_true) or \"browser\"",
        ));
    }
    Ok(false)
}

/// Serves the study without the GIL, printing each session's URL (through
/// Python's `print`, so a notebook shows it) once it listens; returns one
/// result, or a list of them for several sessions. Ctrl-C stops it: the
/// answers given are in the log, and `KeyboardInterrupt` is raised.
pub(super) fn serve<'p>(
    py: Python<'_>,
    p: &'p Problem,
    (queries, seed): (usize, u64),
    first: impl FnOnce() -> rlsp::Result<Asking<'p>> + Send,
    (options, on_ready): (&rlsp_serve::ServeOptions, Option<Py<PyAny>>),
    progress: bool,
) -> PyResult<Py<PyAny>> {
    // The interrupt, once Python has seen it (checking clears it).
    let interrupted = std::sync::atomic::AtomicBool::new(false);
    let finished = crate::progress::detach(py, progress, || {
        rlsp_serve::serve(
            p,
            queries,
            seed,
            options,
            first,
            |urls| {
                Python::attach(|py| {
                    for warning in options.warnings() {
                        let text = crate::options::KEYWORDS.respell(&warning);
                        let _ = py
                            .import("warnings")
                            .and_then(|w| w.call_method1("warn", (text,)));
                    }
                    if let Some(on_ready) = &on_ready {
                        // Its error would stop nothing: the study is
                        // served all the same; show it as Python would.
                        if let Err(e) = on_ready.call1(py, (urls.to_vec(),)) {
                            e.print(py);
                        }
                        return;
                    }
                    let print = py.import("builtins").and_then(|b| b.getattr("print"));
                    if let Ok(print) = print {
                        for url in urls {
                            let kwargs = pyo3::types::PyDict::new(py);
                            let _ = kwargs.set_item("flush", true);
                            let _ = print.call((url,), Some(&kwargs));
                        }
                    }
                });
            },
            || {
                let stop = Python::attach(|py| py.check_signals().is_err());
                if stop {
                    interrupted.store(true, std::sync::atomic::Ordering::Release);
                }
                stop
            },
        )
    })?
    .map_err(lib_error)?;
    if interrupted.load(std::sync::atomic::Ordering::Acquire) {
        let kept = match options.log {
            Some(_) => "the answers given are in its log (resume=True goes on from them)",
            None => "the answers given are lost (give log= to keep them)",
        };
        return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(format!(
            "the study was interrupted; {kept}"
        )));
    }
    let names = p.mdp().feature_names();
    let mut results = Vec::with_capacity(finished.len());
    for f in &finished {
        if let Some(e) = &f.error {
            return Err(lib_error(e.clone()));
        }
        results.push(Py::new(py, result(py, f.study.asking(), names)?)?.into_any());
    }
    match results.len() {
        1 => Ok(results.pop().expect("one")),
        _ => Ok(pyo3::types::PyList::new(py, results)?.into_any().unbind()),
    }
}
