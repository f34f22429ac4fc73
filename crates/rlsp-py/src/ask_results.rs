//! What `Problem.ask` returns: a typed, picklable result whose fields are
//! also read by their names (`result["rounds"][0]["answer"]`), as the
//! dictionaries it returned before.

use crate::pickle::picklable;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

/// One question and its answer (``AskResult.rounds``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct AskRound {
    /// The question as a person reads it.
    pub question: String,
    /// The reply given (``"A"``, ``"B"``, ``"same"``, ``"yes"``, ...).
    pub answer: String,
    /// The robot's score after the answer (1 = as good as knowing the
    /// true reward; None without a true reward).
    pub score: Option<f64>,
    /// ``"comparison"`` or ``"feature"``.
    pub kind: String,
    /// The question's value to the acquisition rule.
    pub value: f64,
    /// The answer's probability under the posterior before it.
    pub probability: f64,
    /// The effective sample size of the reweighted draws.
    pub ess: f64,
    /// Whether the posterior was sampled again after the answer.
    pub resampled: bool,
    /// Each feature's posterior (mean, std) after the answer.
    pub posterior: Py<PyAny>,
}

/// The questions asked and the robot's score before and after
/// (``Problem.ask``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct AskResult {
    /// The rounds, in the order asked.
    pub rounds: Vec<Py<AskRound>>,
    /// The robot's score before any answer (None without a true reward).
    pub initial_score: Option<f64>,
    /// The robot's score after the last answer (None without a true
    /// reward).
    pub score: Option<f64>,
    /// The problem's feature names.
    pub feature_names: Vec<String>,
}

/// The field `key` of `fields`, or `KeyError`.
fn field(py: Python<'_>, fields: &[(&str, PyResult<Py<PyAny>>)], key: &str) -> PyResult<Py<PyAny>> {
    match fields.iter().find(|(k, _)| *k == key) {
        Some((_, v)) => v
            .as_ref()
            .map(|v| v.clone_ref(py))
            .map_err(|e| e.clone_ref(py)),
        None => Err(PyKeyError::new_err(key.to_string())),
    }
}

/// A round's field names, in the order of [`AskRound`].
const ROUND_KEYS: [&str; 9] = [
    "question",
    "answer",
    "score",
    "kind",
    "value",
    "probability",
    "ess",
    "resampled",
    "posterior",
];

/// A result's field names, in the order of [`AskResult`].
const RESULT_KEYS: [&str; 4] = ["rounds", "initial_score", "score", "feature_names"];

/// The field names as an iterator, so `set(round)` and `dict(...)` read
/// them as they read a dictionary's keys.
fn keys<'py>(py: Python<'py>, names: &[&str]) -> PyResult<Bound<'py, PyAny>> {
    Ok(pyo3::types::PyList::new(py, names)?.try_iter()?.into_any())
}

#[pymethods]
impl AskRound {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        keys(py, &ROUND_KEYS)
    }

    fn keys(&self) -> Vec<&'static str> {
        ROUND_KEYS.to_vec()
    }

    fn __getitem__(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let fields = [
            ("question", self.question.clone().into_py_any(py)),
            ("answer", self.answer.clone().into_py_any(py)),
            ("score", self.score.into_py_any(py)),
            ("kind", self.kind.clone().into_py_any(py)),
            ("value", self.value.into_py_any(py)),
            ("probability", self.probability.into_py_any(py)),
            ("ess", self.ess.into_py_any(py)),
            ("resampled", self.resampled.into_py_any(py)),
            ("posterior", Ok(self.posterior.clone_ref(py))),
        ];
        field(py, &fields, key)
    }

    fn __repr__(&self) -> String {
        format!(
            "AskRound(kind={:?}, answer={:?}, score={}, question={:?})",
            self.kind,
            self.answer,
            python_number(self.score),
            self.question
        )
    }
}

#[pymethods]
impl AskResult {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        keys(py, &RESULT_KEYS)
    }

    fn keys(&self) -> Vec<&'static str> {
        RESULT_KEYS.to_vec()
    }

    fn __getitem__(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let rounds: Vec<Py<AskRound>> = self.rounds.iter().map(|r| r.clone_ref(py)).collect();
        let fields = [
            ("rounds", rounds.into_py_any(py)),
            ("initial_score", self.initial_score.into_py_any(py)),
            ("score", self.score.into_py_any(py)),
            ("feature_names", self.feature_names.clone().into_py_any(py)),
        ];
        field(py, &fields, key)
    }

    fn __repr__(&self) -> String {
        format!(
            "AskResult({} rounds, initial_score={}, score={})",
            self.rounds.len(),
            python_number(self.initial_score),
            python_number(self.score)
        )
    }
}

/// A score as Python prints it: four decimals, or None.
fn python_number(v: Option<f64>) -> String {
    v.map_or("None".to_string(), |v| format!("{v:.4}"))
}

picklable!(AskRound {
    question: String,
    answer: String,
    score: Option<f64>,
    kind: String,
    value: f64,
    probability: f64,
    ess: f64,
    resampled: bool,
    posterior: Py<PyAny>,
});

picklable!(AskResult {
    rounds: Vec<Py<AskRound>>,
    initial_score: Option<f64>,
    score: Option<f64>,
    feature_names: Vec<String>,
});
