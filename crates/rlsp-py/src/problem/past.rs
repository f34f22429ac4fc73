//! `rlsp.Problem`'s view of Alice's past: the evidence for every horizon,
//! the smoothed marginals over states, and the most likely past.

use super::PyProblem;
use crate::convert::{array, count, index_array, OrRaise};
use crate::convert::{real, Given, Whole};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

#[pymethods]
impl PyProblem {
    /// log p(s_0 | theta, H) for every horizon H = 0..=``max_horizon`` from
    /// one pass, ``[max_horizon + 1]``, ``-inf`` where s_0 cannot be reached
    /// in exactly H steps: the evidence curve over Alice's horizon. Entry H
    /// equals ``log_likelihood(theta, horizon=H)``.
    ///
    /// Args:
    ///     theta: reward weights (as ``log_likelihood``).
    ///     max_horizon: the longest horizon, in actions.
    ///     start, temperature: as ``log_likelihood``.
    #[pyo3(signature = (theta, max_horizon, start=None, temperature=None))]
    fn horizon_evidence<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'_, PyAny>,
        max_horizon: Whole,
        start: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let temperature = real("temperature", temperature)?;
        let theta = self.theta(theta)?;
        let max_horizon = count("max_horizon", max_horizon)?;
        let ip = self.likelihood(py, start, None, temperature)?;
        let e = py
            .detach(|| ip.horizon_evidence(&theta, max_horizon))
            .or_raise()?;
        let n = e.len();
        array(py, e, &[n])
    }

    /// p(s_t = s | s_0, theta), ``[H + 1, S]``: where Alice probably was at
    /// each step, row 0 her start, row H the observed state; rows sum to 1.
    /// Arguments as ``log_likelihood``.
    #[pyo3(signature = (theta, start=None, horizon=None, temperature=None))]
    fn posterior_marginals<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let temperature = real("temperature", temperature)?;
        let theta = self.theta(theta)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let m = py.detach(|| ip.posterior_marginals(&theta)).or_raise()?;
        let n = self.inner.mdp().n_states();
        let rows = m.len() / n;
        array(py, m, &[rows, n])
    }

    /// The posterior over Alice's start p(s_{-H} | s_0, theta), its ``top``
    /// most probable states: ``(states [k], probabilities [k])``, most
    /// probable first (lower index on ties), k = min(top, the number of
    /// possible starts). Arguments as ``log_likelihood``.
    #[pyo3(
        signature = (theta, top=Whole::Int(5), start=None, horizon=None, temperature=None),
        text_signature = "($self, theta, top=5, start=None, horizon=None, temperature=None)"
    )]
    fn start_posterior<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'_, PyAny>,
        top: Whole,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let temperature = real("temperature", temperature)?;
        let theta = self.theta(theta)?;
        let top = count("top", top)?;
        if top == 0 {
            let expected = "at least 1 (the number of start states to list)";
            return Err(crate::convert::bad_value("top", expected, 0));
        }
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let best = py
            .detach(|| ip.past(&theta).map(|p| p.marginals().most_likely(0, top)))
            .or_raise()?;
        let states: Vec<usize> = best.iter().map(|b| b.0).collect();
        let k = best.len();
        PyTuple::new(
            py,
            [
                index_array(py, &states).into_any(),
                array(py, best.into_iter().map(|b| b.1).collect(), &[k])?,
            ],
        )
    }

    /// The single most probable past ending at s_0: ``(states [H + 1],
    /// actions [H], log_probability)``, the log of its joint probability
    /// (start, policy and dynamics; not conditioned on s_0). Arguments as
    /// ``log_likelihood``.
    #[pyo3(signature = (theta, start=None, horizon=None, temperature=None))]
    fn most_likely_past<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let temperature = real("temperature", temperature)?;
        let theta = self.theta(theta)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let past = py.detach(|| ip.most_likely_past(&theta)).or_raise()?;
        PyTuple::new(
            py,
            [
                index_array(py, &past.states).into_any(),
                index_array(py, &past.actions).into_any(),
                past.log_probability.into_pyobject(py)?.into_any(),
            ],
        )
    }

    /// The feature counts behind the gradient, as a dict of ``[F]`` arrays:
    /// ``past`` (E[sum_t f(s_t) | s_0], what Alice's likely pasts did),
    /// ``free`` (her policy's expected counts from the same starts, not
    /// conditioned on s_0) and ``correction`` (nature's luck; zero for
    /// deterministic dynamics); ``(past - free + correction) / temperature``
    /// is the gradient of ``log_likelihood``. Arguments as
    /// ``log_likelihood``.
    #[pyo3(signature = (theta, start=None, horizon=None, temperature=None))]
    fn feature_counts<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let temperature = real("temperature", temperature)?;
        let theta = self.theta(theta)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let c = py.detach(|| ip.feature_counts(&theta)).or_raise()?;
        let out = PyDict::new(py);
        let f = c.past.len();
        out.set_item("past", array(py, c.past, &[f])?)?;
        out.set_item("free", array(py, c.free, &[f])?)?;
        out.set_item("correction", array(py, c.correction, &[f])?)?;
        Ok(out)
    }

    /// Chooses Alice's horizon: the H in 1..=``max_horizon`` whose Laplace
    /// approximation of the evidence p(s_0 | H) (theta integrated over the
    /// prior, around each horizon's posterior mode found by gradient ascent
    /// with ``infer``'s defaults) is largest. Returns ``(horizon,
    /// log_evidence [max_horizon])`` with entry H - 1 for horizon H, NaN
    /// where s_0 is unreachable or the posterior is not concave at the mode.
    /// Without ``max_horizon`` it searches as ``horizon="auto"`` does, up to
    /// max(2 H, 20) for the problem's own H.
    #[pyo3(signature = (max_horizon=None, *, start=None, temperature=None, prior=None, prior_std=None))]
    fn choose_horizon<'py>(
        &self,
        py: Python<'py>,
        max_horizon: Option<Whole>,
        start: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let max_horizon = match max_horizon {
            Some(m) => count("max_horizon", m)?,
            None => rlsp::evaluation::horizon_search_limit(self.inner.horizon),
        };
        let posterior = crate::options::PosteriorArgs {
            start,
            temperature,
            prior,
            prior_std,
            ..Default::default()
        };
        let opts = posterior.options(&Default::default())?;
        let params = opts.resolve(&self.inner, 1.0).or_raise()?;
        let problem = &self.inner;
        let choice = py
            .detach(|| rlsp::evaluation::choose_horizon(problem, &params, max_horizon))
            .or_raise()?;
        let evidence: Vec<f64> = choice
            .log_evidence
            .iter()
            .map(|e| e.unwrap_or(f64::NAN))
            .collect();
        let n = evidence.len();
        PyTuple::new(
            py,
            [
                choice.horizon.into_pyobject(py)?.into_any(),
                array(py, evidence, &[n])?,
            ],
        )
    }
}
