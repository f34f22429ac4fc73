//! Warnings about answers that should not be trusted: a sampler that has
//! not mixed, gradient ascent stopped far from a stationary point. The
//! inference still returns its answer; these say why it may be wrong.

use super::PriorFamily;
use super::{InferenceResult, NutsSamples, PosteriorSamples, Termination};

/// Largest rank-normalised split R-hat without a warning (Vehtari et al.
/// 2021 recommend 1.01).
pub const MAX_RHAT: f64 = 1.01;

/// Smallest per-feature effective sample size without a warning. With ESS
/// n, the Monte-Carlo standard error of a posterior mean is sd / sqrt(n):
/// below 100 samples it is more than a tenth of the posterior's own spread.
pub const MIN_ESS: f64 = 100.0;

/// Acceptance rates of the random-walk sampler outside this band get a
/// warning: the optimal rate for a Gaussian random walk is 0.234 in many
/// dimensions (0.44 in one; Roberts, Gelman and Gilks 1997), and far
/// outside it the chain either barely moves (steps too large) or moves by
/// tiny steps (too small).
pub const ACCEPTANCE_BAND: (f64, f64) = (0.1, 0.7);

/// Gradient ascent that stops on its step limit with a last gradient norm
/// above this many times its tolerance gets a warning.
pub const FAR_FROM_CONVERGED: f64 = 10.0;

/// The warnings about a chain: features with ESS below [`MIN_ESS`] and an
/// acceptance rate outside [`ACCEPTANCE_BAND`], one sentence each.
pub fn sampling_warnings(samples: &PosteriorSamples, feature_names: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let ess = samples.effective_sample_size();
    let low: Vec<String> = feature_names
        .iter()
        .zip(&ess)
        .filter(|(_, &e)| e < MIN_ESS)
        .map(|(n, e)| format!("{n} {e:.1}"))
        .collect();
    if !low.is_empty() {
        out.push(format!(
            "effective sample size below {MIN_ESS} for {} of {} features ({}): the posterior mean is not reliable; run more samples or tune the step size",
            low.len(),
            feature_names.len(),
            low.join(", ")
        ));
    }
    let rate = samples.acceptance_rate();
    let (lo, hi) = ACCEPTANCE_BAND;
    if rate < lo {
        out.push(format!(
            "acceptance rate {rate:.4} is below {lo}: the chain barely moves; use a smaller step size"
        ));
    } else if rate > hi {
        out.push(format!(
            "acceptance rate {rate:.4} is above {hi}: the chain moves by tiny steps; use a larger step size"
        ));
    }
    out
}

/// The warnings about NUTS chains: divergent transitions (with what the
/// Laplace prior's kink has to do with them), features with R-hat above
/// [`MAX_RHAT`] or bulk ESS below [`MIN_ESS`], and trajectories cut at the
/// largest tree depth.
pub fn nuts_warnings(
    chains: &NutsSamples,
    feature_names: &[String],
    prior: PriorFamily,
) -> Vec<String> {
    let mut out = Vec::new();
    let divergences: usize = chains.divergences.iter().sum();
    if divergences > 0 {
        let kink = if prior == PriorFamily::Laplace {
            format!(" the Laplace prior's log density has a kink at theta_f = 0 (its gradient jumps by 2/b there), where the leapfrog integrator's energy error grows, so divergences there are expected; the draws near 0 may be biased: compare with {}", crate::Opt::Prior.set_to("gaussian"))
        } else {
            " the posterior has regions of high curvature that the adapted step size cannot follow; the draws may be biased there".to_string()
        };
        out.push(format!(
            "{divergences} of {} kept draws ended in a divergent transition ({}):{kink}",
            chains.n_chains * chains.n_draws,
            chains
                .divergences
                .iter()
                .enumerate()
                .map(|(c, d)| format!("chain {c}: {d}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let summary = chains.summary();
    let bad: Vec<String> = feature_names
        .iter()
        .enumerate()
        .filter(|&(f, _)| {
            summary.rhat[f].is_nan() || summary.rhat[f] > MAX_RHAT || summary.ess_bulk[f] < MIN_ESS
        })
        .map(|(f, n)| {
            format!(
                "{n} (R-hat {:.3}, bulk ESS {:.0})",
                summary.rhat[f], summary.ess_bulk[f]
            )
        })
        .collect();
    if !bad.is_empty() {
        out.push(format!(
            "{} of {} features have R-hat above {MAX_RHAT} or bulk ESS below {MIN_ESS}: {}; the chains have not converged: use more {} and {}",
            bad.len(),
            feature_names.len(),
            bad.join(", "),
            crate::Opt::Tune,
            crate::Opt::Draws
        ));
    }
    let hits = chains.max_depth_hits();
    if hits > 0 {
        out.push(format!(
            "{hits} kept draws reached the largest tree depth: their trajectories were cut before turning, so the chains explore slowly"
        ));
    }
    out
}

/// The warning about a gradient-ascent run that used all its steps while
/// the last gradient norm was more than [`FAR_FROM_CONVERGED`] times the
/// tolerance.
pub fn ascent_warnings(result: &InferenceResult, tolerance: f64) -> Vec<String> {
    let last = result.trace.last().map_or(0.0, |r| r.gradient_norm);
    if result.termination == Termination::MaxSteps && last > FAR_FROM_CONVERGED * tolerance {
        vec![format!(
            "gradient ascent stopped on its step limit ({} steps) with gradient norm {last:.3e}, {:.0} times the tolerance {tolerance:e}: theta is not the posterior mode; allow more steps",
            result.trace.len(),
            last / tolerance
        )]
    } else {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inference::StepRecord;

    #[test]
    fn a_run_cut_short_far_from_converged_is_flagged() {
        let run = |norm: f64, termination| InferenceResult {
            theta: vec![0.0],
            log_likelihood: 0.0,
            trace: vec![StepRecord {
                step: 1,
                log_posterior: 0.0,
                gradient_norm: norm,
            }],
            termination,
        };
        assert_eq!(
            ascent_warnings(&run(0.5, Termination::MaxSteps), 1e-3).len(),
            1
        );
        assert!(ascent_warnings(&run(0.005, Termination::MaxSteps), 1e-3).is_empty());
        assert!(ascent_warnings(&run(0.5, Termination::Converged), 1e-3).is_empty());
    }

    #[test]
    fn a_chain_that_never_moves_is_flagged() {
        use crate::inference::{InferenceProblem, MetropolisHastings, MetropolisHastingsParams};
        use crate::inference::{Initial, Prior};
        let mdp = crate::testing::random_mdp(3, 6, 2, 2, 1);
        let names = mdp.feature_names().to_vec();
        let prior = Prior::Gaussian {
            mean: vec![0.0; 2],
            std: 0.5,
        };
        let problem = InferenceProblem::new(&mdp, 0, &Initial::Uniform, 2, 1.0, prior).unwrap();
        let chain = |step_size: f64| {
            let params = MetropolisHastingsParams {
                samples: 2000,
                burn_in: 100,
                step_size,
                seed: 0,
            };
            let samples = MetropolisHastings::new(params)
                .unwrap()
                .run(&problem, |_| {});
            sampling_warnings(&samples.unwrap(), &names)
        };
        let stuck = chain(1e9);
        assert_eq!(stuck.len(), 2, "{stuck:?}");
        assert!(
            stuck[0].contains("effective sample size below 100 for 2 of 2"),
            "{stuck:?}"
        );
        assert!(
            stuck[1].contains("acceptance rate 0.0000 is below 0.1"),
            "{stuck:?}"
        );
        let timid = chain(1e-4);
        assert!(
            timid.iter().any(|w| w.contains("is above 0.7")),
            "{timid:?}"
        );
    }
}
