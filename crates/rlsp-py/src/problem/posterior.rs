//! `rlsp.Problem`'s posteriors beyond the mode and the random walk: the
//! No-U-Turn sampler, the Laplace approximation, and the conflict report
//! built on either. Each releases the GIL around the library call.

use super::PyProblem;
use crate::convert::{count, invalid, lib_error, seed as seed_arg};
use crate::options::{self, Posterior};
use crate::posterior_results::{conflicts_dict, LaplaceApproximation, NutsSamples};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlsp::evaluation::{self, ConflictParams, Inference, RlspParams};
use rlsp::inference::NutsParams;

/// Draws taken from the Laplace Gaussian for ``conflicts``.
const LAPLACE_DRAWS: usize = 4000;

/// The posterior settings every method here shares (no start, horizon or
/// temperature override: the problem's own).
fn posterior<'a, 'py>(prior: &'a str, prior_std: f64) -> Posterior<'a, 'py> {
    Posterior {
        start: None,
        horizon: None,
        temperature: None,
        prior,
        prior_std,
        combine: "additive",
        weight: 1.0,
    }
}

fn nuts_params(draws: i64, tune: i64, chains: i64, seed: i64) -> PyResult<NutsParams> {
    let params = NutsParams {
        draws: count("draws", draws)?,
        tune: count("tune", tune)?,
        chains: count("chains", chains)?,
        seed: seed_arg("seed", seed)?,
        ..NutsParams::default()
    };
    rlsp::inference::Nuts::new(params).map_err(lib_error)?;
    Ok(params)
}

#[pymethods]
impl PyProblem {
    /// Samples the posterior over theta_Alice with the No-U-Turn sampler
    /// (``rlsp infer --method nuts``): ``chains`` chains in parallel, each
    /// ``tune`` warm-up draws (step size and diagonal mass matrix adapted)
    /// then ``draws`` kept draws; seeded, independent of the thread count.
    /// ``progress=True`` shows a bar on stderr.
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
    #[pyo3(signature = (draws=1000, tune=1000, chains=4, seed=0, prior="gaussian", prior_std=0.5, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn nuts(
        &self,
        py: Python<'_>,
        draws: i64,
        tune: i64,
        chains: i64,
        seed: i64,
        prior: &str,
        prior_std: f64,
        progress: bool,
    ) -> PyResult<NutsSamples> {
        let inference = Inference::Nuts(nuts_params(draws, tune, chains, seed)?);
        let params = posterior(prior, prior_std).params(&self.inner, inference)?;
        let outcome = self.run(py, &params, progress)?;
        let chains = outcome.nuts.as_ref().expect("nuts ran");
        NutsSamples::new(py, chains, self.inner.mdp().feature_names(), params.prior)
    }

    /// The Laplace approximation of the posterior (``rlsp infer --method
    /// laplace``): the mode by gradient ascent, the Hessian by central
    /// differences of the exact gradient. ``progress=True`` shows a bar on
    /// stderr.
    ///
    /// Returns:
    ///     LaplaceApproximation with ``mean`` (the mode), ``std``,
    ///     ``covariance``, ``correlations``, ``hessian`` and
    ///     ``log_evidence``.
    ///
    /// Raises:
    ///     InvalidInputError: bad settings, or a posterior that is not
    ///         concave at the mode found.
    #[pyo3(signature = (learning_rate=0.1, steps=50, tolerance=1e-3, init="random", seed=0, prior="gaussian", prior_std=0.5, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn laplace(
        &self,
        py: Python<'_>,
        learning_rate: f64,
        steps: i64,
        tolerance: f64,
        init: &str,
        seed: i64,
        prior: &str,
        prior_std: f64,
        progress: bool,
    ) -> PyResult<LaplaceApproximation> {
        let Inference::GradientAscent(ascent) = options::ascent(
            learning_rate,
            count("steps", steps)?,
            tolerance,
            init,
            seed_arg("seed", seed)?,
        )?
        else {
            unreachable!("options::ascent builds gradient ascent");
        };
        let params = posterior(prior, prior_std).params(&self.inner, Inference::Laplace(ascent))?;
        let outcome = self.run(py, &params, progress)?;
        LaplaceApproximation::new(py, outcome.laplace.as_ref().expect("laplace ran"))
    }

    /// Which of Alice's inferred preferences conflict with theta_spec,
    /// agree, are learned where it is 0, or are uncertain, and what the
    /// uncertainty does to the robot's plan (``rlsp conflicts``).
    ///
    /// Args:
    ///     method: the posterior read, "nuts" (default), "laplace" or
    ///         "sampling" (the paper's random walk at its settings).
    ///     confidence: probability a verdict needs, in (0.5, 1) (0.9).
    ///     draws, tune, chains, seed: NUTS's settings (seed also seeds the
    ///         Laplace draws and the random walk).
    ///     progress: show a progress bar on stderr while it runs (tqdm's
    ///         when tqdm is installed; default False).
    ///
    /// Returns:
    ///     A dict shaped like ``rlsp conflicts --json``: ``confidence``,
    ///     ``features`` (dicts with ``feature``, ``theta_spec``, ``mean``,
    ///     ``std``, ``lower``, ``upper``, ``p_opposite``, ``verdict``) and
    ///     ``plan`` (``stays_optimal``, ``expected_regret``,
    ///     ``most_plan_changing``, ...).
    ///
    /// Raises:
    ///     InvalidInputError: a confidence outside (0.5, 1), bad settings.
    #[pyo3(signature = (method="nuts", confidence=0.9, draws=1000, tune=1000, chains=4, seed=0, prior="gaussian", prior_std=0.5, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn conflicts<'py>(
        &self,
        py: Python<'py>,
        method: &str,
        confidence: f64,
        draws: i64,
        tune: i64,
        chains: i64,
        seed: i64,
        prior: &str,
        prior_std: f64,
        progress: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(confidence > 0.5 && confidence < 1.0) {
            return Err(invalid(format!(
                "confidence must be strictly between 0.5 and 1, got {confidence}"
            )));
        }
        let seed_value = seed_arg("seed", seed)?;
        let inference = match method {
            "nuts" => Inference::Nuts(nuts_params(draws, tune, chains, seed)?),
            "laplace" => match options::ascent(0.1, 50, 1e-3, "random", seed_value)? {
                Inference::GradientAscent(a) => Inference::Laplace(a),
                other => other,
            },
            "sampling" => options::sampling(10_000, 1_000, 0.01, seed_value),
            other => {
                return Err(invalid(format!(
                    "method must be \"nuts\", \"laplace\" or \"sampling\", got \"{other}\""
                )))
            }
        };
        let params: RlspParams = posterior(prior, prior_std).params(&self.inner, inference)?;
        let outcome = self.run(py, &params, progress)?;
        let p = &self.inner;
        let report = crate::progress::detach(py, progress, || {
            let draws = evaluation::posterior_draws(&outcome, LAPLACE_DRAWS, seed_value)
                .ok_or_else(|| rlsp::RlspError::Unsupported {
                    reason: "the inference returned no posterior draws".into(),
                })?;
            let c = ConflictParams {
                confidence,
                ..ConflictParams::default()
            };
            evaluation::conflicts(p, &draws, &c)
        })?
        .map_err(lib_error)?;
        conflicts_dict(py, &report, p.mdp().feature_names())
    }
}
