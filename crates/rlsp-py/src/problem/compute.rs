//! `rlsp.Problem`'s computations: the likelihood and its gradient, RLSP's
//! inference by gradient ascent or sampling, the evaluation protocol and
//! value iteration. Each releases the GIL around the library call.

use super::methods::{method_arg, Impact};
use super::PyProblem;
use crate::convert::{array, count, count_opt, invalid, seed as seed_arg, OrRaise};
use crate::options::{self, Posterior};
use crate::results::{Evaluation, InferenceResult, PosteriorSamples};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::evaluation::{self, EvaluationParams, Method};
use rlsp::inference::GradientAlgorithm;
use rlsp::planning::{rollout_seeded, Trajectory};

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
    #[pyo3(signature = (theta, start=None, horizon=None, temperature=None))]
    fn log_likelihood(
        &self,
        py: Python<'_>,
        theta: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<i64>,
        temperature: Option<f64>,
    ) -> PyResult<f64> {
        let theta = self.theta(theta)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        py.detach(|| ip.log_likelihood(&theta)).or_raise()
    }

    /// ``(log p(s_0 | theta), gradient [F])``, exact. Arguments as
    /// ``log_likelihood``; ``algorithm`` is "adjoint" (default) or "dp",
    /// the paper's dynamic program (a slower reference).
    #[pyo3(signature = (theta, start=None, horizon=None, temperature=None, algorithm="adjoint"))]
    fn log_likelihood_gradient<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        start: Option<&Bound<'py, PyAny>>,
        horizon: Option<i64>,
        temperature: Option<f64>,
        algorithm: &str,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let algorithm = match algorithm {
            "adjoint" => GradientAlgorithm::Adjoint,
            "dp" => GradientAlgorithm::Dp,
            other => {
                return Err(invalid(format!(
                    "algorithm must be \"adjoint\" or \"dp\", got \"{other}\""
                )))
            }
        };
        let theta = self.theta(theta)?;
        let ip = self.likelihood(py, start, horizon, temperature)?;
        let lg = py
            .detach(|| ip.log_likelihood_gradient(&theta, algorithm))
            .or_raise()?;
        let n = lg.gradient.len();
        let g = array(py, lg.gradient, &[n])?;
        PyTuple::new(py, [lg.log_likelihood.into_pyobject(py)?.into_any(), g])
    }

    /// Infers theta_Alice by gradient ascent on the log posterior (the
    /// paper's method and defaults).
    ///
    /// Args:
    ///     start, horizon, temperature: as ``log_likelihood``.
    ///     prior: "gaussian" (default), "laplace" or "none".
    ///     prior_std: its standard deviation (Gaussian) or scale (0.5).
    ///     combine: "additive" (prior centred at 0, default) or "bayesian"
    ///         (centred at theta_spec).
    ///     learning_rate: step size (0.1).
    ///     steps: most steps (50).
    ///     tolerance: stop when the gradient norm is below it (1e-3).
    ///     init: "random" (0.01 N(0, I) from ``seed``, default) or "zero".
    ///     seed: seed of the random start (0).
    ///     progress: show a progress bar on stderr while it runs (tqdm's
    ///         when tqdm is installed; default False).
    ///
    /// Returns:
    ///     InferenceResult with ``theta``, ``log_likelihood``, ``steps``,
    ///     ``converged``, ``termination`` and the trace arrays.
    #[pyo3(signature = (start=None, horizon=None, temperature=None, prior="gaussian", prior_std=0.5, combine="additive", learning_rate=0.1, steps=50, tolerance=1e-3, init="random", seed=0, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn infer(
        &self,
        py: Python<'_>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<i64>,
        temperature: Option<f64>,
        prior: &str,
        prior_std: f64,
        combine: &str,
        learning_rate: f64,
        steps: i64,
        tolerance: f64,
        init: &str,
        seed: i64,
        progress: bool,
    ) -> PyResult<InferenceResult> {
        let horizon = count_opt("horizon", horizon)?;
        let steps = count("steps", steps)?;
        let seed = seed_arg("seed", seed)?;
        let posterior = Posterior {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
            weight: 1.0,
        };
        let params = posterior.params(
            &self.inner,
            options::ascent(learning_rate, steps, tolerance, init, seed)?,
        )?;
        let outcome = self.run(py, &params, progress)?;
        let ascent = outcome.ascent.as_ref().expect("gradient ascent ran");
        InferenceResult::new(py, ascent, tolerance)
    }

    /// Samples the posterior over theta_Alice with the paper's random-walk
    /// Metropolis-Hastings chain.
    ///
    /// Args:
    ///     samples: proposals, burn-in included (10000).
    ///     burn_in: leading samples dropped (1000).
    ///     step_size: standard deviation of the move per coordinate (0.01).
    ///     seed: the chain's seed (0).
    ///     start, horizon, temperature, prior, prior_std, combine, progress:
    ///         as ``infer``.
    ///
    /// Returns:
    ///     PosteriorSamples with ``samples [n, F]``, ``mean``, ``std``,
    ///     ``ess``, ``acceptance_rate`` and ``log_posteriors``.
    #[pyo3(signature = (samples=10000, burn_in=1000, step_size=0.01, seed=0, start=None, horizon=None, temperature=None, prior="gaussian", prior_std=0.5, combine="additive", progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        py: Python<'_>,
        samples: i64,
        burn_in: i64,
        step_size: f64,
        seed: i64,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<i64>,
        temperature: Option<f64>,
        prior: &str,
        prior_std: f64,
        combine: &str,
        progress: bool,
    ) -> PyResult<PosteriorSamples> {
        let horizon = count_opt("horizon", horizon)?;
        let (samples, burn_in) = (count("samples", samples)?, count("burn_in", burn_in)?);
        let seed = seed_arg("seed", seed)?;
        let posterior = Posterior {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
            weight: 1.0,
        };
        let params = posterior.params(
            &self.inner,
            options::sampling(samples, burn_in, step_size, seed),
        )?;
        let outcome = self.run(py, &params, progress)?;
        let samples = outcome.samples.as_ref().expect("sampling ran");
        PosteriorSamples::new(py, samples, self.inner.mdp().feature_names())
    }

    /// Scores a method by the paper's protocol: the robot plans from s_0
    /// over ``robot_horizon`` states with the method's reward and a living
    /// reward, and its true return is divided by that of planning with
    /// theta_true.
    ///
    /// Args:
    ///     method: "spec", "deviation", "reachability", "aup" or "rlsp"
    ///         (default; "theta" with ``theta=``).
    ///     weight: the deviation (0.5), reachability (1) or AUP (1) penalty
    ///         weight, or RLSP's additive combination weight lambda (1).
    ///     inference: RLSP's "gradient" ascent (default) or "sampling".
    ///     robot_temperature: 0 plans hard (Table 1); > 0 is the soft
    ///         evaluation.
    ///     robot_horizon: states the robot plans over, s_0 included (20).
    ///     living_reward: reward per state (1).
    ///     rollout_seed: seed of the trajectory drawn from the policy (0).
    ///     baseline: what "reachability" and "aup" compare with: "start",
    ///         "inaction" or "stepwise" (default: "inaction" for
    ///         reachability, the paper's; "stepwise" for aup, Turner et
    ///         al.'s).
    ///     auxiliary: AUP's auxiliary rewards, "random" (default) or
    ///         "features" (one per feature).
    ///     auxiliary_count: AUP, number of random auxiliary rewards (10).
    ///     auxiliary_seed: AUP, seed of the random auxiliary rewards (0).
    ///     auxiliary_discount: AUP, discount of their values, in (0, 0.999]
    ///         (0.99).
    ///     theta: score this reward directly (method "theta"): an array, a
    ///         dict of feature name to weight, or text such as "true",
    ///         "spec" or "broken_vases=-1".
    ///     max_memory: a memory budget for this evaluation (bytes or a
    ///         size such as "2G"; default: the one in force).
    ///     Other arguments: as ``infer`` and ``sample``.
    ///
    /// Returns:
    ///     Evaluation with ``score``, ``achieved``, ``best``, ``theta``,
    ///     ``theta_alice``, the trajectory and the robot's policy.
    #[pyo3(signature = (method=None, weight=None, inference="gradient", robot_temperature=0.0, robot_horizon=20, living_reward=1.0, rollout_seed=0, start=None, horizon=None, temperature=None, prior="gaussian", prior_std=0.5, combine="additive", learning_rate=0.1, steps=50, tolerance=1e-3, init="random", seed=0, samples=10000, burn_in=1000, step_size=0.01, baseline=None, auxiliary=None, auxiliary_count=None, auxiliary_seed=None, auxiliary_discount=None, theta=None, max_memory=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        weight: Option<f64>,
        inference: &str,
        robot_temperature: f64,
        robot_horizon: i64,
        living_reward: f64,
        rollout_seed: i64,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<i64>,
        temperature: Option<f64>,
        prior: &str,
        prior_std: f64,
        combine: &str,
        learning_rate: f64,
        steps: i64,
        tolerance: f64,
        init: &str,
        seed: i64,
        samples: i64,
        burn_in: i64,
        step_size: f64,
        baseline: Option<&str>,
        auxiliary: Option<&str>,
        auxiliary_count: Option<i64>,
        auxiliary_seed: Option<i64>,
        auxiliary_discount: Option<f64>,
        theta: Option<&Bound<'_, PyAny>>,
        max_memory: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<Evaluation> {
        let max_memory = crate::memory::size_arg("max_memory", max_memory)?;
        let method = match (method, theta) {
            (None | Some("theta"), Some(_)) => "theta",
            (Some("theta"), None) => {
                return Err(invalid(
                    "method=\"theta\" scores a given reward: pass theta=...",
                ))
            }
            (Some(m), Some(_)) => {
                return Err(invalid(format!(
                    "theta= is the reward the robot plans with; drop method=\"{m}\" (or theta=)"
                )))
            }
            (m, None) => m.unwrap_or("rlsp"),
        };
        let horizon = count_opt("horizon", horizon)?;
        let (steps, seed) = (count("steps", steps)?, seed_arg("seed", seed)?);
        let (samples, burn_in) = (count("samples", samples)?, count("burn_in", burn_in)?);
        let robot_horizon = count("robot_horizon", robot_horizon)?;
        let rollout_seed = seed_arg("rollout_seed", rollout_seed)?;
        // Every argument is checked, also those only RLSP uses.
        let solver = match inference {
            "gradient" => options::ascent(learning_rate, steps, tolerance, init, seed)?,
            "sampling" => options::sampling(samples, burn_in, step_size, seed),
            other => {
                return Err(invalid(format!(
                    "inference must be \"gradient\" or \"sampling\", got \"{other}\""
                )))
            }
        };
        let posterior = Posterior {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
            weight: weight.unwrap_or(1.0),
        };
        let rlsp_params = posterior.params(&self.inner, solver)?;
        let impact = Impact {
            baseline,
            auxiliary,
            count: auxiliary_count,
            seed: auxiliary_seed,
            discount: auxiliary_discount,
        };
        let method = match theta {
            Some(t) => {
                impact.check("theta")?;
                Method::Theta(self.theta(t)?)
            }
            None => method_arg(method, weight, &impact, rlsp_params)?,
        };
        let params = EvaluationParams {
            horizon_states: robot_horizon,
            living_reward,
            temperature: robot_temperature,
            max_memory,
        };
        let (e, trajectory) =
            self.evaluate_and_roll_out(py, &method, &params, rollout_seed, progress)?;
        Evaluation::new(py, &e, &trajectory)
    }

    /// Value iteration for reward theta over ``horizon`` actions (default:
    /// the problem's): soft at ``temperature`` > 0 (default: the problem's),
    /// hard at 0. Returns ``(values [H + 1, S], policy [H, S, A])``.
    #[pyo3(signature = (theta, horizon=None, temperature=None))]
    fn value_iteration<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        horizon: Option<i64>,
        temperature: Option<f64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mdp = self.inner.mdp();
        let r = mdp.reward(&self.theta(theta)?).or_raise()?;
        let horizon = count_opt("horizon", horizon)?.unwrap_or(self.inner.horizon);
        let t = temperature.unwrap_or(self.inner.temperature);
        crate::mdp::plan(py, mdp, &r, false, horizon, t)
    }
}

impl PyProblem {
    /// Scores `method` and draws the robot's trajectory from s_0, both
    /// without the GIL.
    fn evaluate_and_roll_out(
        &self,
        py: Python<'_>,
        method: &Method,
        params: &EvaluationParams,
        rollout_seed: u64,
        progress: bool,
    ) -> PyResult<(evaluation::Evaluation, Trajectory)> {
        let p = &self.inner;
        crate::progress::detach(py, progress, || -> rlsp::Result<_> {
            let e = evaluation::evaluate(p, method, params)?;
            let t = rollout_seeded(p.mdp(), &e.policy, p.observed_state, rollout_seed)?;
            Ok((e, t))
        })?
        .or_raise()
    }
}
