//! What `infer`, `sample` and `evaluate` return: plain attributes, arrays
//! as numpy.

use crate::convert::{array, index_array};
use crate::pickle::picklable;
use pyo3::prelude::*;
use rlsp::evaluation::Evaluation as LibEvaluation;
use rlsp::inference::{
    diagnostics, InferenceResult as LibInference, PosteriorSamples as LibSamples, Termination,
};
use rlsp::planning::Trajectory;

pub(crate) fn vec1(py: Python<'_>, v: Vec<f64>) -> PyResult<Py<PyAny>> {
    let n = v.len();
    Ok(array(py, v, &[n])?.unbind())
}

/// The result of gradient ascent on the log posterior (``Problem.infer``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct InferenceResult {
    /// theta_Alice, the final iterate, ``[F]``.
    pub theta: Py<PyAny>,
    /// log p(s_0 | theta) at ``theta`` (no prior term).
    pub log_likelihood: f64,
    /// Number of gradient steps taken.
    pub steps: usize,
    /// Whether a gradient norm fell below the tolerance.
    pub converged: bool,
    /// ``"converged"`` or ``"max_steps"``.
    pub termination: String,
    /// log posterior at each step, before the step, ``[steps]``.
    pub trace_log_posterior: Py<PyAny>,
    /// Gradient norm at each step, ``[steps]``.
    pub trace_gradient_norm: Py<PyAny>,
    /// Why the answer may not be the posterior mode (the command line's
    /// warnings): empty, or one sentence if the step limit stopped the
    /// ascent with a gradient norm above 10 times the tolerance.
    pub warnings: Vec<String>,
}

impl InferenceResult {
    pub fn new(py: Python<'_>, r: &LibInference, tolerance: f64) -> PyResult<Self> {
        let converged = r.termination == Termination::Converged;
        Ok(Self {
            theta: vec1(py, r.theta.clone())?,
            log_likelihood: r.log_likelihood,
            steps: r.trace.len(),
            converged,
            termination: if converged { "converged" } else { "max_steps" }.into(),
            trace_log_posterior: vec1(py, r.trace.iter().map(|s| s.log_posterior).collect())?,
            trace_gradient_norm: vec1(py, r.trace.iter().map(|s| s.gradient_norm).collect())?,
            warnings: crate::options::spelled(diagnostics::ascent_warnings(r, tolerance)),
        })
    }
}

#[pymethods]
impl InferenceResult {
    fn __repr__(&self) -> String {
        format!(
            "InferenceResult(steps={}, termination={:?}, log_likelihood={})",
            self.steps, self.termination, self.log_likelihood
        )
    }
}

/// Posterior samples of a Metropolis-Hastings chain (``Problem.sample``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct PosteriorSamples {
    /// The kept samples (burn-in dropped), ``[n, F]``.
    pub samples: Py<PyAny>,
    /// log p(s_0 | theta) + log p(theta) of each kept sample, ``[n]``.
    pub log_posteriors: Py<PyAny>,
    /// Posterior mean, ``[F]``.
    pub mean: Py<PyAny>,
    /// Posterior standard deviation, ``[F]``.
    pub std: Py<PyAny>,
    /// Effective sample size per feature, ``[F]``.
    pub ess: Py<PyAny>,
    /// Fraction of proposals accepted, burn-in included.
    pub acceptance_rate: f64,
    /// Why the posterior mean may not be reliable (the command line's
    /// warnings): features with an effective sample size below 100, an
    /// acceptance rate outside [0.1, 0.7].
    pub warnings: Vec<String>,
}

impl PosteriorSamples {
    pub fn new(py: Python<'_>, s: &LibSamples, feature_names: &[String]) -> PyResult<Self> {
        Ok(Self {
            samples: array(py, s.values.to_vec(), &[s.n_samples(), s.n_features])?.unbind(),
            log_posteriors: vec1(py, s.log_posteriors.to_vec())?,
            mean: vec1(py, s.mean())?,
            std: vec1(py, s.std())?,
            ess: vec1(py, s.effective_sample_size())?,
            acceptance_rate: s.acceptance_rate(),
            warnings: crate::options::spelled(diagnostics::sampling_warnings(s, feature_names)),
        })
    }
}

#[pymethods]
impl PosteriorSamples {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let n: usize = self.samples.bind(py).len()?;
        Ok(format!(
            "PosteriorSamples(n={n}, acceptance_rate={:.4})",
            self.acceptance_rate
        ))
    }
}

/// A method scored by the paper's protocol (``Problem.evaluate``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct Evaluation {
    /// The method's name.
    pub method: String,
    /// achieved / best: 1.0 matches planning with the true reward.
    pub score: f64,
    /// True return of the robot's policy, living reward included.
    pub achieved: f64,
    /// The same for the policy planned with theta_true.
    pub best: f64,
    /// The robot's theta (theta_spec, or theta_spec + w theta_Alice), ``[F]``.
    pub theta: Py<PyAny>,
    /// RLSP's inferred theta_Alice, or None for the other methods.
    pub theta_alice: Option<Py<PyAny>>,
    /// The robot's trajectory from s_0: states ``[T + 1]`` (int64).
    pub trajectory_states: Py<PyAny>,
    /// The robot's actions ``[T]`` (int64).
    pub trajectory_actions: Py<PyAny>,
    /// The robot's policy pi_t(a | s), ``[T, S, A]``.
    pub policy: Py<PyAny>,
}

impl Evaluation {
    pub fn new(py: Python<'_>, e: &LibEvaluation, trajectory: &Trajectory) -> PyResult<Self> {
        let p = &e.policy;
        Ok(Self {
            method: e.method.to_string(),
            score: e.score,
            achieved: e.achieved,
            best: e.best,
            theta: vec1(py, e.reward.theta.clone())?,
            theta_alice: match &e.reward.inference {
                Some(i) => Some(vec1(py, i.theta().to_vec())?),
                None => None,
            },
            trajectory_states: index_array(py, &trajectory.states).into_any().unbind(),
            trajectory_actions: index_array(py, &trajectory.actions).into_any().unbind(),
            policy: array(
                py,
                p.probs().into_owned(),
                &[p.horizon(), p.n_states(), p.n_actions()],
            )?
            .unbind(),
        })
    }
}

#[pymethods]
impl Evaluation {
    fn __repr__(&self) -> String {
        format!(
            "Evaluation(method={:?}, score={:.4}, achieved={:.4}, best={:.4})",
            self.method, self.score, self.achieved, self.best
        )
    }
}

picklable!(InferenceResult {
    theta: Py<PyAny>,
    log_likelihood: f64,
    steps: usize,
    converged: bool,
    termination: String,
    trace_log_posterior: Py<PyAny>,
    trace_gradient_norm: Py<PyAny>,
    warnings: Vec<String>,
});

picklable!(PosteriorSamples {
    samples: Py<PyAny>,
    log_posteriors: Py<PyAny>,
    mean: Py<PyAny>,
    std: Py<PyAny>,
    ess: Py<PyAny>,
    acceptance_rate: f64,
    warnings: Vec<String>,
});

picklable!(Evaluation {
    method: String,
    score: f64,
    achieved: f64,
    best: f64,
    theta: Py<PyAny>,
    theta_alice: Option<Py<PyAny>>,
    trajectory_states: Py<PyAny>,
    trajectory_actions: Py<PyAny>,
    policy: Py<PyAny>,
});
