//! `rlsp.Problem`'s likelihood and its gradient, in theta or in a reward
//! per state. Each releases the GIL around the library call.

use super::PyProblem;
use crate::convert::{array, invalid, vector, OrRaise};
use crate::convert::{real, Given as Keyword, Whole};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::inference::GradientAlgorithm;

/// What a likelihood call was given: reward weights or a reward per state.
enum Given {
    Theta(Vec<f64>),
    Reward(Vec<f64>),
}

impl PyProblem {
    /// Exactly one of `theta` and `reward`, read.
    fn theta_or_reward(
        &self,
        theta: Option<&Bound<'_, PyAny>>,
        reward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Given> {
        match (theta, reward) {
            (Some(t), None) => Ok(Given::Theta(self.theta(t)?)),
            (None, Some(r)) => Ok(Given::Reward(vector("reward", r)?)),
            (Some(_), Some(_)) => Err(invalid(
                "give theta (reward weights [F]) or reward (a reward per state [S]), not both",
            )),
            (None, None) => Err(invalid(
                "give theta (reward weights [F]) or reward= (a reward per state [S])",
            )),
        }
    }
}

#[pymethods]
impl PyProblem {
    /// log p(s_0 | theta): the probability that Alice, Boltzmann-rational
    /// for reward theta at ``temperature``, ends in s_0 after ``horizon``
    /// actions from ``start``.
    ///
    /// Args:
    ///     theta: reward weights, ``[F]``.
    ///     start: None (the problem's own start), "known" (its
    ///         initial_state), "uniform", or a distribution ``[S]``.
    ///     horizon: Alice's horizon in actions (default: the problem's).
    ///     temperature: Alice's temperature (default: the problem's, 1).
    ///     reward: instead of theta, a reward per state ``[S]`` of any form
    ///         (a reward model's output); keyword-only.
    #[pyo3(signature = (theta=None, start=None, horizon=None, temperature=None, *, reward=None))]
    fn log_likelihood(
        &self,
        py: Python<'_>,
        theta: Option<&Bound<'_, PyAny>>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Keyword<f64>>,
        reward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let temperature = real("temperature", temperature)?;
        let given = self.theta_or_reward(theta, reward)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        match given {
            Given::Theta(theta) => py.detach(|| ip.log_likelihood(&theta)).or_raise(),
            Given::Reward(reward) => py
                .detach(|| ip.log_likelihood_of_reward(&reward))
                .or_raise(),
        }
    }

    /// ``(log p(s_0 | theta), gradient [F])``, exact. Arguments as
    /// ``log_likelihood``; ``algorithm`` is "adjoint" (default) or "dp",
    /// the paper's dynamic program (a slower reference). With ``reward=``
    /// (a reward per state, ``[S]``) instead of theta: ``(log p(s_0 | r),
    /// d log p / d r [S])``, the adjoint pass before its contraction with
    /// the features, for training any differentiable reward model by the
    /// chain rule (``rlsp.jax``, ``rlsp.torch``).
    #[pyo3(signature = (theta=None, start=None, horizon=None, temperature=None, algorithm="adjoint", *, reward=None))]
    #[allow(clippy::too_many_arguments)]
    fn log_likelihood_gradient<'py>(
        &self,
        py: Python<'py>,
        theta: Option<&Bound<'py, PyAny>>,
        start: Option<&Bound<'py, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<Keyword<f64>>,
        algorithm: &str,
        reward: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let temperature = real("temperature", temperature)?;
        let algorithm = match algorithm {
            "adjoint" => GradientAlgorithm::Adjoint,
            "dp" => GradientAlgorithm::Dp,
            other => {
                return Err(invalid(format!(
                    "algorithm must be \"adjoint\" or \"dp\", got \"{other}\""
                )))
            }
        };
        let given = self.theta_or_reward(theta, reward)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let (log_likelihood, gradient) = match given {
            Given::Theta(theta) => {
                let lg = py
                    .detach(|| ip.log_likelihood_gradient(&theta, algorithm))
                    .or_raise()?;
                (lg.log_likelihood, lg.gradient)
            }
            Given::Reward(reward) => {
                if algorithm != GradientAlgorithm::Adjoint {
                    return Err(invalid(
                        "algorithm=\"dp\" differentiates in theta only; drop it to differentiate in the reward",
                    ));
                }
                let rg = py.detach(|| ip.reward_gradient(&reward)).or_raise()?;
                (rg.log_likelihood, rg.gradient)
            }
        };
        let n = gradient.len();
        let g = array(py, gradient, &[n])?;
        PyTuple::new(py, [log_likelihood.into_pyobject(py)?.into_any(), g])
    }
}
