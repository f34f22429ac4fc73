//! What `nuts`, `laplace` and `conflicts` return: plain attributes, arrays
//! as numpy.

use crate::convert::array;
use crate::pickle::picklable;
use pyo3::prelude::*;
use rlsp::evaluation::PriorFamily;
use rlsp::inference::{diagnostics, LaplaceApproximation as LibLaplace, NutsSamples as LibNuts};

/// The No-U-Turn sampler's chains (``Problem.nuts``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct NutsSamples {
    /// The kept draws, ``[chains, draws, F]``.
    pub draws: Py<PyAny>,
    /// Posterior mean, ``[F]``.
    pub mean: Py<PyAny>,
    /// Posterior standard deviation, ``[F]``.
    pub std: Py<PyAny>,
    /// The 5%, 50% and 95% quantiles, ``[F, 3]``.
    pub quantiles: Py<PyAny>,
    /// Bulk effective sample size, ``[F]``.
    pub ess_bulk: Py<PyAny>,
    /// Tail effective sample size, ``[F]``.
    pub ess_tail: Py<PyAny>,
    /// Rank-normalised split R-hat, ``[F]``.
    pub rhat: Py<PyAny>,
    /// Divergent transitions among each chain's kept draws.
    pub divergences: Vec<usize>,
    /// Tree depth of each kept draw, ``[chains, draws]``.
    pub tree_depths: Py<PyAny>,
    /// Log-posterior gradients evaluated, warm-up included.
    pub gradient_evaluations: u64,
    /// The command line's warnings (divergences, R-hat, ESS, tree depth).
    pub warnings: Vec<String>,
}

impl NutsSamples {
    pub fn new(
        py: Python<'_>,
        s: &LibNuts,
        feature_names: &[String],
        prior: PriorFamily,
    ) -> PyResult<Self> {
        let (c, d, f) = (s.n_chains, s.n_draws, s.n_features);
        let sum = s.summary();
        let v = |x: Vec<f64>| -> PyResult<Py<PyAny>> { Ok(array(py, x, &[f])?.unbind()) };
        let depths: Vec<f64> = s.tree_depths.iter().map(|&x| f64::from(x)).collect();
        Ok(Self {
            draws: array(py, s.values.to_vec(), &[c, d, f])?.unbind(),
            mean: v(sum.mean)?,
            std: v(sum.std)?,
            quantiles: array(py, sum.quantiles.concat(), &[f, 3])?.unbind(),
            ess_bulk: v(sum.ess_bulk)?,
            ess_tail: v(sum.ess_tail)?,
            rhat: v(sum.rhat)?,
            divergences: s.divergences.to_vec(),
            tree_depths: array(py, depths, &[c, d])?.unbind(),
            gradient_evaluations: s.gradient_evaluations,
            warnings: crate::options::spelled(diagnostics::nuts_warnings(s, feature_names, prior)),
        })
    }
}

#[pymethods]
impl NutsSamples {
    fn __repr__(&self) -> String {
        format!(
            "NutsSamples(chains={}, divergences={}, gradient_evaluations={})",
            self.divergences.len(),
            self.divergences.iter().sum::<usize>(),
            self.gradient_evaluations
        )
    }
}

/// The Laplace approximation at the posterior mode (``Problem.laplace``).
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct LaplaceApproximation {
    /// The mode (the MAP), ``[F]``.
    pub mean: Py<PyAny>,
    /// Marginal standard deviations, ``[F]``.
    pub std: Py<PyAny>,
    /// Covariance (-H)^-1, ``[F, F]``.
    pub covariance: Py<PyAny>,
    /// Correlations, ``[F, F]``.
    pub correlations: Py<PyAny>,
    /// Hessian of the log posterior at the mode, ``[F, F]``.
    pub hessian: Py<PyAny>,
    /// ln p(s_0) by Laplace.
    pub log_evidence: f64,
}

impl LaplaceApproximation {
    pub fn new(py: Python<'_>, a: &LibLaplace) -> PyResult<Self> {
        let f = a.mean.len();
        let m = |x: &[f64]| -> PyResult<Py<PyAny>> { Ok(array(py, x.to_vec(), &[f, f])?.unbind()) };
        Ok(Self {
            mean: array(py, a.mean.clone(), &[f])?.unbind(),
            std: array(py, a.std.clone(), &[f])?.unbind(),
            covariance: m(&a.covariance)?,
            correlations: m(&a.correlations)?,
            hessian: m(&a.hessian)?,
            log_evidence: a.log_evidence,
        })
    }
}

#[pymethods]
impl LaplaceApproximation {
    fn __repr__(&self) -> String {
        format!("LaplaceApproximation(log_evidence={})", self.log_evidence)
    }
}

picklable!(NutsSamples {
    draws: Py<PyAny>,
    mean: Py<PyAny>,
    std: Py<PyAny>,
    quantiles: Py<PyAny>,
    ess_bulk: Py<PyAny>,
    ess_tail: Py<PyAny>,
    rhat: Py<PyAny>,
    divergences: Vec<usize>,
    tree_depths: Py<PyAny>,
    gradient_evaluations: u64,
    warnings: Vec<String>,
});

picklable!(LaplaceApproximation {
    mean: Py<PyAny>,
    std: Py<PyAny>,
    covariance: Py<PyAny>,
    correlations: Py<PyAny>,
    hessian: Py<PyAny>,
    log_evidence: f64,
});
