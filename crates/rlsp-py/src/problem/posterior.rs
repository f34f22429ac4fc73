//! `rlsp.Problem`'s posteriors beyond the mode and the random walk: the
//! No-U-Turn sampler, the Laplace approximation, and the conflict report
//! built on either. Each releases the GIL around the library call.

use super::PyProblem;
use crate::conflict_results::ConflictReport;
use crate::convert::lib_error;
use crate::convert::{real, Given, Whole};
use crate::options::{InferenceArgs, PosteriorArgs};
use crate::posterior_results::{LaplaceApproximation, NutsSamples};
use pyo3::prelude::*;
use rlsp::evaluation;
use rlsp::options::ConflictOptions;

/// ``conflicts``' ``inference=`` (or ``method=``, its first name): the
/// posterior read (NUTS unless given).
fn conflict_method(method: Option<&str>, inference: Option<&str>) -> PyResult<&'static str> {
    use rlsp::options::{Choice, ConflictInference, InferenceKind};
    let (name, given) = match (method, inference) {
        (Some(_), Some(_)) => {
            return Err(crate::convert::invalid(
                "give inference= or method= (its older name), not both",
            ))
        }
        (Some(m), None) => ("method", Some(m)),
        (None, i) => ("inference", i),
    };
    let kind = match given {
        None => ConflictInference::default(),
        Some(m) => ConflictInference::parse(m).map_err(|_| {
            crate::convert::invalid(format!(
                "{name}= must be one of {}, got \"{m}\"",
                ConflictInference::names()
            ))
        })?,
    };
    Ok(InferenceKind::from(kind).name())
}

#[pymethods]
impl PyProblem {
    /// Samples the posterior over theta_Alice with the No-U-Turn sampler
    /// (``rlsp infer --method nuts``): ``chains`` chains in parallel, each
    /// ``tune`` warm-up draws (step size and diagonal mass matrix adapted)
    /// then ``draws`` kept draws; seeded, independent of the thread count.
    /// Arguments after ``draws`` are keyword-only; None is the library's
    /// default.
    ///
    /// Args:
    ///     draws: kept draws per chain (default: 1000).
    ///     tune: warm-up draws per chain (default: 1000).
    ///     chains: chains, run in parallel (default: 4).
    ///     seed: the chains' seed (default: 0).
    ///     start, horizon, temperature, prior, prior_std, combine, progress:
    ///         as ``infer``.
    ///     answer_log: as ``infer``.
    ///
    /// Returns:
    ///     NutsSamples with ``draws [chains, draws, F]``, ``mean``, ``std``,
    ///     ``quantiles [F, 3]``, ``ess_bulk``, ``ess_tail``, ``rhat``,
    ///     ``divergences``, ``tree_depths`` and ``gradient_evaluations``.
    ///
    /// Raises:
    ///     InvalidInputError: zero draws or chains, a bad prior.
    ///     InferenceError: s_0 unreachable at a start, a chain that never
    ///         leaves its start.
    #[pyo3(signature = (draws=None, *, tune=None, chains=None, seed=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, combine=None, answer_log=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn nuts(
        &self,
        py: Python<'_>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
        seed: Option<Whole>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        combine: Option<&str>,
        answer_log: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<NutsSamples> {
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
        };
        let mut opts = posterior.options(&InferenceArgs {
            inference: Some("nuts"),
            draws,
            tune,
            chains,
            seed,
            ..Default::default()
        })?;
        opts.answer_log = crate::convert::path_opt("answer_log", answer_log)?;
        let params = self.resolve_rlsp(py, &opts, 1.0, progress)?;
        let outcome = self.run(py, &params, progress)?;
        let chains = outcome.nuts().expect("nuts ran");
        NutsSamples::new(py, chains, self.inner.mdp().feature_names(), params.prior)
    }

    /// The Laplace approximation of the posterior (``rlsp infer --method
    /// laplace``): the mode by gradient ascent, the Hessian by central
    /// differences of the exact gradient. Every argument is keyword-only;
    /// None is the library's default.
    ///
    /// Args:
    ///     learning_rate, steps, tolerance, init, seed: gradient ascent's, as
    ///         ``infer`` (default: 0.1, 50, 0.001, random, 0).
    ///     start, horizon, temperature, prior, prior_std, combine, progress:
    ///         as ``infer``.
    ///     answer_log: as ``infer``.
    ///
    /// Returns:
    ///     LaplaceApproximation with ``mean`` (the mode), ``std``,
    ///     ``covariance``, ``correlations``, ``hessian`` and
    ///     ``log_evidence``.
    ///
    /// Raises:
    ///     InvalidInputError: bad settings, or a posterior that is not
    ///         concave at the mode found.
    #[pyo3(signature = (*, learning_rate=None, steps=None, tolerance=None, init=None, seed=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, combine=None, answer_log=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn laplace(
        &self,
        py: Python<'_>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        seed: Option<Whole>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        combine: Option<&str>,
        answer_log: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<LaplaceApproximation> {
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine,
        };
        let mut opts = posterior.options(&InferenceArgs {
            inference: Some("laplace"),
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
        LaplaceApproximation::new(py, outcome.laplace().expect("laplace ran"))
    }

    /// Which of Alice's inferred preferences conflict with theta_spec,
    /// agree, are learned where it is 0, or are uncertain, and what the
    /// uncertainty does to the robot's plan (``rlsp conflicts``).
    ///
    /// Args:
    ///     method: the posterior read, "nuts", "laplace" or "sampling" (the
    ///         paper's random walk) (default: nuts); ``inference=`` is the
    ///         same choice under the name the other methods use.
    ///     confidence: probability a verdict needs, in (0.5, 1) (default: 0.9).
    ///     draws, tune, chains: NUTS's settings, as ``nuts``.
    ///     learning_rate, steps, tolerance, init: the Laplace mode's, as
    ///         ``laplace``.
    ///     samples, burn_in, step_size: the random walk's, as ``sample``.
    ///     seed: the inference's seed, which also seeds the Laplace draws
    ///         (default: 0).
    ///     start, horizon, temperature, prior, prior_std: as ``infer``.
    ///     progress: show a progress bar on stderr while it runs (tqdm's
    ///         when tqdm is installed; default False).
    ///
    /// Returns:
    ///     ConflictReport with ``confidence``, ``features`` (a
    ///     FeatureConflict per feature: ``feature``, ``theta_spec``,
    ///     ``mean``, ``std``, ``lower``, ``upper``, ``p_opposite``,
    ///     ``verdict``) and ``plan`` (a PlanCheck: ``stays_optimal``,
    ///     ``expected_regret``, ``regret_by_feature``,
    ///     ``most_plan_changing``, ``samples``); ``to_dict()`` and
    ///     ``report["plan"]`` give the dicts of ``rlsp conflicts --json``.
    ///
    /// Raises:
    ///     InvalidInputError: a confidence outside (0.5, 1), bad settings.
    #[pyo3(signature = (method=None, *, inference=None, confidence=None, draws=None, tune=None, chains=None, seed=None, learning_rate=None, steps=None, tolerance=None, init=None, samples=None, burn_in=None, step_size=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn conflicts<'py>(
        &self,
        py: Python<'py>,
        method: Option<&str>,
        inference: Option<&str>,
        confidence: Option<Given<f64>>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
        seed: Option<Whole>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<&Bound<'_, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        progress: bool,
    ) -> PyResult<ConflictReport> {
        let confidence = real("confidence", confidence)?;
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine: None,
        };
        let opts = ConflictOptions {
            confidence,
            rlsp: posterior.options(&InferenceArgs {
                inference: Some(conflict_method(method, inference)?),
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
            })?,
        };
        let p = &self.inner;
        let (params, report_params) = opts.resolve(p).map_err(lib_error)?;
        let (params, _) =
            crate::progress::detach(py, progress, || opts.rlsp.resolve_horizon(p, params))?
                .map_err(lib_error)?;
        let seed_value = opts.seed();
        let outcome = self.run(py, &params, progress)?;
        let p = &self.inner;
        let report = crate::progress::detach(py, progress, || {
            let draws =
                evaluation::posterior_draws(&outcome, evaluation::LAPLACE_DRAWS, seed_value)
                    .ok_or_else(|| rlsp::CoreError::Unsupported {
                        reason: "the inference returned no posterior draws".into(),
                    })?;
            evaluation::conflicts(p, &draws, &report_params)
        })?
        .map_err(lib_error)?;
        ConflictReport::new(py, &report, p.mdp().feature_names())
    }
}
