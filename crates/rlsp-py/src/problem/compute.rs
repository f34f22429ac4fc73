//! `rlsp.Problem`'s computations: the likelihood and its gradient, RLSP's
//! inference by gradient ascent or sampling, the evaluation protocol and
//! value iteration. Each releases the GIL around the library call.

use super::PyProblem;
use crate::convert::{count, count_opt, invalid, seed as seed_arg, vector, OrRaise};
use crate::convert::{real, Given, Whole};
use crate::options::{self, InferenceArgs, PosteriorArgs};
use crate::results::{Evaluation, InferenceResult, PosteriorSamples};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::evaluation::Inference;
use rlsp::evaluation::{self, EvaluationParams, Method};
use rlsp::options::{AuxiliaryKind, EvaluationOptions, ImpactOptions, MethodKind, MethodOptions};
use rlsp::planning::{rollout_seeded, Trajectory};

#[pymethods]
impl PyProblem {
    /// Infers theta_Alice by gradient ascent on the log posterior (the
    /// paper's method and defaults). Every argument is keyword-only; None
    /// is the library's default (shown, as ``rlsp.defaults()`` has it).
    ///
    /// Args:
    ///     start: "known" (the problem's initial_state), "uniform", or a
    ///         distribution ``[S]`` (default: the problem's own).
    ///     horizon: Alice's horizon in actions, or "auto" (the horizon with
    ///         the largest Laplace evidence) (default: the problem's own).
    ///     temperature: Alice's temperature (default: the problem's own).
    ///     prior: "gaussian", "laplace" or "none" (default: gaussian).
    ///     prior_std: its standard deviation (Gaussian) or scale (default: 0.5).
    ///     combine: "additive" (prior centred at 0) or "bayesian" (centred
    ///         at theta_spec) (default: additive).
    ///     learning_rate: step size (default: 0.1).
    ///     steps: most steps (default: 50).
    ///     tolerance: stop when the gradient norm is below it (default: 0.001).
    ///     init: "random" (0.01 N(0, I) from ``seed``) or "zero" (default: random).
    ///     seed: seed of the random start (default: 0).
    ///     answer_log: a study's answer log (``rlsp ask --answers browser
    ///         --log``, or ``ask(answer="browser", log=...)``; str or
    ///         PathLike): its answers join the posterior as likelihood
    ///         terms, besides the observed state.
    ///     progress: show a progress bar on stderr while it runs (tqdm's
    ///         when tqdm is installed; default False).
    ///
    /// Returns:
    ///     InferenceResult with ``theta``, ``log_likelihood``, ``steps``,
    ///     ``converged``, ``termination`` and the trace arrays.
    #[pyo3(signature = (*, start=None, horizon=None, temperature=None, prior=None, prior_std=None, combine=None, learning_rate=None, steps=None, tolerance=None, init=None, seed=None, answer_log=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn infer(
        &self,
        py: Python<'_>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        combine: Option<&str>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        seed: Option<Whole>,
        answer_log: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<InferenceResult> {
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
        };
        let mut opts = posterior.options(&InferenceArgs {
            inference: Some("gradient-ascent"),
            learning_rate,
            steps,
            tolerance,
            init,
            seed,
            ..Default::default()
        })?;
        opts.answer_log = crate::convert::path_opt("answer_log", answer_log)?;
        let params = self.resolve_rlsp(py, &opts, 1.0, progress)?;
        let outcome = self.run(py, &params, progress)?;
        let Inference::GradientAscent(ascent) = params.inference else {
            unreachable!("gradient ascent was asked for");
        };
        let run = outcome.ascent().expect("gradient ascent ran");
        InferenceResult::new(py, run, ascent.tolerance)
    }

    /// Samples the posterior over theta_Alice with the paper's random-walk
    /// Metropolis-Hastings chain. Arguments after ``samples`` are
    /// keyword-only; None is the library's default.
    ///
    /// Args:
    ///     samples: proposals, burn-in included (default: 10000).
    ///     burn_in: leading samples dropped (default: 1000).
    ///     step_size: standard deviation of the move per coordinate (default: 0.01).
    ///     seed: the chain's seed (default: 0).
    ///     start, horizon, temperature, prior, prior_std, combine, progress:
    ///         as ``infer``.
    ///     answer_log: as ``infer``.
    ///
    /// Returns:
    ///     PosteriorSamples with ``samples [n, F]``, ``mean``, ``std``,
    ///     ``ess``, ``acceptance_rate`` and ``log_posteriors``.
    #[pyo3(signature = (samples=None, *, burn_in=None, step_size=None, seed=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, combine=None, answer_log=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        py: Python<'_>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        seed: Option<Whole>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        combine: Option<&str>,
        answer_log: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<PosteriorSamples> {
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
        };
        let mut opts = posterior.options(&InferenceArgs {
            inference: Some("sampling"),
            samples,
            burn_in,
            step_size,
            seed,
            ..Default::default()
        })?;
        opts.answer_log = crate::convert::path_opt("answer_log", answer_log)?;
        let params = self.resolve_rlsp(py, &opts, 1.0, progress)?;
        let outcome = self.run(py, &params, progress)?;
        let samples = outcome.samples().expect("sampling ran");
        PosteriorSamples::new(py, samples, self.inner.mdp().feature_names())
    }

    /// Scores a method by the paper's protocol: the robot plans from s_0
    /// over ``robot_horizon`` states with the method's reward and a living
    /// reward, and its true return is divided by that of planning with
    /// theta_true. Arguments after ``method`` are keyword-only; None is the
    /// library's default, and an argument the method does not use is
    /// refused (as on the command line).
    ///
    /// Args:
    ///     method: "spec", "deviation", "reachability", "aup" or "rlsp"
    ///         (default: rlsp).
    ///     theta: score this reward directly (instead of a method): an
    ///         array, a dict of feature name to weight, or text such as
    ///         "true", "spec" or "broken_vases=-1".
    ///     theta_alice: score a theta_Alice given instead of inferred,
    ///         combined with theta_spec as ``combine`` says, as ``rlsp
    ///         evaluate --theta-file`` takes it: the path of a saved
    ///         inference (the JSON of ``rlsp infer --json``; str or
    ///         PathLike), a dict of feature name to weight, "name=value"
    ///         text, or an array.
    ///     reward: score a reward given per state, ``[S]``, of any form (a
    ///         reward model's output): the robot plans with it as it is
    ///         (``rlsp evaluate --reward-file``).
    ///     weight: the penalty weight, or RLSP's additive combination
    ///         weight lambda (default: 0.5 for deviation, 1 for
    ///         reachability, 1 for aup, 1 for rlsp's lambda).
    ///     inference: RLSP's "gradient-ascent", "sampling", "nuts" or
    ///         "laplace" ("gradient" is an alias) (default: gradient-ascent).
    ///     robot_temperature: 0 plans hard (Table 1); > 0 is the soft
    ///         evaluation (default: 0).
    ///     robot_horizon: states the robot plans over, s_0 included (default: 20).
    ///     living_reward: reward per state (default: 1).
    ///     rollout_seed: seed of the trajectory drawn from the policy (default: 0).
    ///     baseline: what "reachability" and "aup" compare with: "start",
    ///         "inaction" or "stepwise" (default: inaction for
    ///         reachability, stepwise for aup).
    ///     auxiliary: AUP's auxiliary rewards, "random" or "features" (one
    ///         per feature) (default: random).
    ///     auxiliary_count: AUP, number of random auxiliary rewards (default: 10).
    ///     auxiliary_seed: AUP, seed of the random auxiliary rewards (default: 0).
    ///     auxiliary_discount: AUP, discount of their values, in (0, 0.999]
    ///         (default: 0.99).
    ///     draws, tune, chains: NUTS's settings (as ``nuts``).
    ///     risk: RLSP's planning against the posterior: for its "mean", or
    ///         cautiously among the plans for posterior draws,
    ///         "cvar:ALPHA" (the best mean of the worst ALPHA of returns)
    ///         or "quantile:ALPHA"; needs inference "nuts", "laplace" or
    ///         "sampling" (``rlsp evaluate --risk``) (default: mean).
    ///     max_memory: a memory budget for this evaluation, bytes or a
    ///         size such as "2G" (default: the machine's memory, or the
    ///         budget in force from ``set_max_memory`` or ``memory_budget``).
    ///     start, horizon, temperature, prior, prior_std, combine: as ``infer``.
    ///     answer_log: as ``infer``.
    ///     learning_rate, steps, tolerance, init, seed: as ``infer``.
    ///     samples, burn_in, step_size: as ``sample``.
    ///
    /// Returns:
    ///     Evaluation with ``score``, ``achieved``, ``best``, ``theta``,
    ///     ``theta_alice``, the trajectory and the robot's policy.
    #[pyo3(signature = (method=None, *, theta=None, theta_alice=None, reward=None, weight=None, inference=None, robot_temperature=None, robot_horizon=None, living_reward=None, rollout_seed=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, combine=None, learning_rate=None, steps=None, tolerance=None, init=None, seed=None, samples=None, burn_in=None, step_size=None, draws=None, tune=None, chains=None, baseline=None, auxiliary=None, auxiliary_count=None, auxiliary_seed=None, auxiliary_discount=None, risk=None, max_memory=None, answer_log=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        theta: Option<&Bound<'_, PyAny>>,
        theta_alice: Option<&Bound<'_, PyAny>>,
        reward: Option<&Bound<'_, PyAny>>,
        weight: Option<Given<f64>>,
        inference: Option<&str>,
        robot_temperature: Option<Given<f64>>,
        robot_horizon: Option<Whole>,
        living_reward: Option<Given<f64>>,
        rollout_seed: Option<Whole>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        combine: Option<&str>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        seed: Option<Whole>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
        baseline: Option<&str>,
        auxiliary: Option<&str>,
        auxiliary_count: Option<Whole>,
        auxiliary_seed: Option<Whole>,
        auxiliary_discount: Option<Given<f64>>,
        risk: Option<&str>,
        max_memory: Option<&Bound<'_, PyAny>>,
        answer_log: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<Evaluation> {
        let weight = real("weight", weight)?;
        let robot_temperature = real("robot_temperature", robot_temperature)?;
        let living_reward = real("living_reward", living_reward)?;
        let auxiliary_discount = real("auxiliary_discount", auxiliary_discount)?;
        let max_memory = crate::memory::size_arg("max_memory", max_memory)?;
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
        };
        let mut rlsp_options = posterior.options(&InferenceArgs {
            inference,
            learning_rate,
            steps,
            tolerance,
            init,
            seed,
            samples,
            burn_in,
            step_size,
            draws,
            tune,
            chains,
        })?;
        rlsp_options.answer_log = crate::convert::path_opt("answer_log", answer_log)?;
        rlsp_options.risk = crate::options::risk(risk)?;
        let impact = ImpactArgs {
            baseline,
            auxiliary,
            count: auxiliary_count,
            seed: auxiliary_seed,
            discount: auxiliary_discount,
        };
        let mut opts =
            self.method_options(method, theta, theta_alice, weight, &impact, rlsp_options)?;
        opts.reward = reward.map(|r| vector("reward", r)).transpose()?;
        let params = EvaluationOptions {
            robot_horizon: count_opt("robot_horizon", robot_horizon)?,
            robot_temperature,
            living_reward,
            max_memory,
        }
        .resolve();
        let rollout_seed = rollout_seed.map_or(Ok(0), |s| seed_arg("rollout_seed", s))?;
        let p = &self.inner;
        let method = opts.resolve(p).or_raise()?;
        // The horizon search is part of this evaluation: within its budget.
        let (method, _) = crate::progress::detach(py, progress, || {
            rlsp::memory::with_max_memory(params.max_memory, || opts.resolve_horizon(p, method))
        })?
        .or_raise()?;
        let (e, trajectory) =
            self.evaluate_and_roll_out(py, &method, &params, rollout_seed, progress)?;
        let mut result = Evaluation::new(py, &e, &trajectory)?;
        // A saved theta_Alice is reported as the command line reports it.
        if let (None, Some(alice)) = (&result.theta_alice, &opts.theta_alice) {
            result.theta_alice = Some(crate::results::vec1(py, alice.clone())?);
        }
        Ok(result)
    }

    /// Value iteration for reward theta over ``horizon`` actions (default:
    /// the problem's): soft at ``temperature`` > 0 (default: the problem's),
    /// hard at 0. Returns ``(values [H + 1, S], policy [H, S, A])``.
    #[pyo3(signature = (theta, horizon=None, temperature=None))]
    fn value_iteration<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        horizon: Option<Whole>,
        temperature: Option<Given<f64>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        // The robot's planning temperature, 0 (hard) included: not Alice's.
        let temperature = crate::convert::given("temperature", "a number", temperature)?;
        if let Some(t) = temperature.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(crate::convert::bad_value(
                "temperature",
                "at least 0 and finite (0 plans hard)",
                t,
            ));
        }
        let mdp = self.inner.mdp();
        let r = mdp.reward(&self.theta(theta)?).or_raise()?;
        let horizon = count_opt("horizon", horizon)?.unwrap_or(self.inner.horizon);
        let t = temperature.unwrap_or(self.inner.temperature);
        crate::mdp::plan(py, mdp, &r, false, horizon, t)
    }
}

/// The impact penalties' keyword arguments of ``evaluate``, as given.
struct ImpactArgs<'a> {
    baseline: Option<&'a str>,
    auxiliary: Option<&'a str>,
    count: Option<Whole>,
    seed: Option<Whole>,
    discount: Option<f64>,
}

impl PyProblem {
    /// ``evaluate``'s method options from its keyword arguments.
    fn method_options(
        &self,
        method: Option<&str>,
        theta: Option<&Bound<'_, PyAny>>,
        theta_alice: Option<&Bound<'_, PyAny>>,
        weight: Option<f64>,
        impact: &ImpactArgs<'_>,
        rlsp_options: rlsp::options::RlspOptions,
    ) -> PyResult<MethodOptions> {
        Ok(MethodOptions {
            // The old spelling `method="theta"` with `theta=` still works.
            method: match (method, theta) {
                (Some("theta"), Some(_)) => None,
                (Some("theta"), None) => {
                    return Err(invalid(
                        "method=\"theta\" scores a given reward: pass theta=...",
                    ))
                }
                (m, _) => options::choice::<MethodKind>(m)?,
            },
            theta: theta.map(|t| self.theta(t)).transpose()?,
            theta_alice: theta_alice.map(|t| self.theta_alice(t)).transpose()?,
            reward: None,
            weight,
            impact: ImpactOptions {
                baseline: options::choice(impact.baseline)?,
                auxiliary: options::choice::<AuxiliaryKind>(impact.auxiliary)?,
                auxiliary_count: impact
                    .count
                    .as_ref()
                    .map(|c| count("auxiliary_count", c))
                    .transpose()?,
                auxiliary_seed: impact
                    .seed
                    .as_ref()
                    .map(|s| seed_arg("auxiliary_seed", s))
                    .transpose()?,
                auxiliary_discount: impact.discount,
            },
            rlsp: rlsp_options,
        })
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
