//! Metropolis-Hastings sampling of the posterior over theta (docs/model.md
//! section 4, the paper's Appendix C).
//!
//! The target is p(theta | s_0) ∝ p(s_0 | theta) p(theta), evaluated by
//! [`Posterior::log_posterior`]; the proposal is a Gaussian random walk.
//! Each log-posterior costs pass 1 of the adjoint gradient alone (soft value
//! iteration fused with the backward message): no second pass and no
//! gradient.
//!
//! Warm starts: Alice's finite-horizon soft value iteration is an exact
//! H-step backward recursion from V_H = r, not an iteration to a fixed point,
//! so the previous sample's values cannot shorten it; nothing is warm-started.

use super::{Posterior, Prior};
use crate::error::{finite, CoreError, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Most proposals one run may make: bounds the memory of the kept samples
/// (8 bytes per feature per sample, so 1.1 GB for 14 features).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Settings of [`MetropolisHastings`]; `Default` is the paper's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetropolisHastingsParams {
    /// Number of proposals, burn-in included (10,000). One sample is recorded
    /// per proposal.
    pub samples: usize,
    /// Leading samples discarded (1,000); `samples - burn_in` are kept.
    pub burn_in: usize,
    /// Standard deviation of the independent Gaussian move of each
    /// coordinate (0.01).
    pub step_size: f64,
    /// Seed of the ChaCha8 generator that draws the start, the moves and the
    /// acceptance tests (0).
    pub seed: u64,
}

impl Default for MetropolisHastingsParams {
    fn default() -> Self {
        Self {
            samples: 10_000,
            burn_in: 1_000,
            step_size: 0.01,
            seed: 0,
        }
    }
}

/// Random-walk Metropolis-Hastings on the log posterior (docs/model.md section 4).
///
/// - Start: 0.1 times one draw from the prior (for [`Prior::None`], as in the
///   published code, 0.01 * N(0, I)).
/// - Proposal: theta' = theta + `step_size` * N(0, I).
/// - Accept iff ln u < log p(theta' | s_0) - log p(theta | s_0), u ~ U[0, 1);
///   the difference is never exponentiated, so large jumps cannot overflow.
/// - A sample is recorded after every proposal; a rejection repeats the
///   current theta. The first `burn_in` samples are dropped.
/// - A proposal under which s_0 is unreachable (p(s_0 | theta') = 0,
///   [`CoreError::Unreachable`]) has log posterior -inf and is rejected; it
///   is not an error. If s_0 is unreachable at the *start*, the run fails
///   with that error, since no theta can then be compared with it.
///
/// The draws come from one ChaCha8 stream in a fixed order (start, then per
/// proposal the move's coordinates and the uniform), and the likelihood is
/// computed single-threaded, so a seed gives byte-identical samples on any
/// machine and any thread count.
#[derive(Clone, Debug)]
pub struct MetropolisHastings {
    params: MetropolisHastingsParams,
}

impl MetropolisHastings {
    /// Validates the parameters.
    ///
    /// # Errors
    /// - [`CoreError::OutOfRange`] for `samples` of 0 or above
    ///   [`MAX_SAMPLES`], for `burn_in >= samples` (nothing would be kept)
    ///   and for a step size that is not positive;
    /// - [`CoreError::NonFinite`] for a NaN or infinite step size.
    ///
    /// # Examples
    /// ```
    /// use rlsp_core::inference::{MetropolisHastings, MetropolisHastingsParams};
    /// assert!(MetropolisHastings::new(MetropolisHastingsParams::default()).is_ok());
    /// let bad = MetropolisHastingsParams { samples: 100, burn_in: 100, ..Default::default() };
    /// assert!(MetropolisHastings::new(bad).is_err());
    /// ```
    pub fn new(params: MetropolisHastingsParams) -> Result<Self> {
        if params.samples == 0 || params.samples > MAX_SAMPLES {
            return Err(CoreError::OutOfRange {
                what: "number of samples",
                bound: format!("between 1 and {MAX_SAMPLES}"),
                value: params.samples as f64,
            });
        }
        if params.burn_in >= params.samples {
            return Err(CoreError::OutOfRange {
                what: "burn-in",
                bound: format!(
                    "less than the number of samples ({}), so that some are kept",
                    params.samples
                ),
                value: params.burn_in as f64,
            });
        }
        finite("step size", params.step_size)?;
        if params.step_size <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "step size",
                bound: "positive".into(),
                value: params.step_size,
            });
        }
        Ok(Self { params })
    }

    /// Runs the chain.
    ///
    /// `observer` is called after every proposal with the number of samples
    /// recorded so far, burn-in included (1 to `samples`), for progress
    /// display.
    ///
    /// # Errors
    /// [`CoreError::Unreachable`] if s_0 is unreachable at the starting theta,
    /// and any other error of [`Posterior::log_posterior`] (such as a
    /// value function that overflows for an enormous theta).
    pub fn run(
        &self,
        problem: &impl Posterior,
        mut observer: impl FnMut(usize),
    ) -> Result<PosteriorSamples> {
        let p = &self.params;
        let n_features = problem.dim();
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let mut theta = Vec::with_capacity(n_features);
        for (prior, len) in problem.prior_blocks() {
            theta.extend(initial_theta(prior, len, &mut rng));
        }
        let mut current = problem.log_posterior(&theta)?;
        let kept = p.samples - p.burn_in;
        let mut values = Vec::with_capacity(kept * n_features);
        let mut log_posteriors = Vec::with_capacity(kept);
        let mut proposal = vec![0.0; n_features];
        let mut accepted = 0usize;
        let task = crate::progress::Task::start("metropolis-hastings samples", p.samples as u64);
        for i in 0..p.samples {
            task.advance(1);
            for (x, t) in proposal.iter_mut().zip(&theta) {
                let z: f64 = StandardNormal.sample(&mut rng);
                *x = t + p.step_size * z;
            }
            let u: f64 = rng.random();
            let candidate = match problem.log_posterior(&proposal) {
                Ok(lp) => lp,
                Err(CoreError::Unreachable { .. }) => f64::NEG_INFINITY,
                Err(e) => return Err(e),
            };
            // ln u < delta: the Metropolis rule for a symmetric proposal, in
            // log space (delta = -inf rejects, ln 0 = -inf accepts any finite
            // delta).
            if u.ln() < candidate - current {
                std::mem::swap(&mut theta, &mut proposal);
                current = candidate;
                accepted += 1;
            }
            if i >= p.burn_in {
                values.extend_from_slice(&theta);
                log_posteriors.push(current);
            }
            observer(i + 1);
        }
        Ok(PosteriorSamples {
            n_features,
            values,
            log_posteriors,
            accepted,
            proposals: p.samples,
        })
    }
}

/// 0.1 times one draw from the prior; 0.01 * N(0, I) without one.
fn initial_theta(prior: &Prior, n_features: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    match prior {
        Prior::None => (0..n_features)
            .map(|_| {
                let z: f64 = StandardNormal.sample(rng);
                0.01 * z
            })
            .collect(),
        Prior::Gaussian { mean, std } => mean
            .iter()
            .map(|m| {
                let z: f64 = StandardNormal.sample(rng);
                0.1 * (m + std * z)
            })
            .collect(),
        Prior::Laplace { mean, scale } => mean
            .iter()
            .map(|m| {
                // Inverse CDF: for v ~ U(-1/2, 1/2),
                // m - b sgn(v) ln(1 - 2|v|) ~ Laplace(m, b).
                let v: f64 = rng.random::<f64>() - 0.5;
                0.1 * (m - scale * v.signum() * (1.0 - 2.0 * v.abs()).ln())
            })
            .collect(),
    }
}

/// The samples a [`MetropolisHastings`] run kept, after burn-in: data, read
/// from its fields; made only by a run.
#[derive(Clone, Debug, PartialEq)]
pub struct PosteriorSamples {
    /// Number of features (the length of each sample).
    pub n_features: usize,
    /// All kept samples, row-major `[i, f]`.
    pub values: Vec<f64>,
    /// log p(s_0 | theta_i) + log p(theta_i) of each kept sample.
    pub log_posteriors: Vec<f64>,
    accepted: usize,
    proposals: usize,
}

impl PosteriorSamples {
    /// Number of kept samples (`samples - burn_in`).
    pub fn n_samples(&self) -> usize {
        self.log_posteriors.len()
    }

    /// The kept samples of feature `f`, in chain order.
    fn column(&self, f: usize) -> impl Iterator<Item = f64> + '_ {
        self.values.iter().skip(f).step_by(self.n_features).copied()
    }

    /// The posterior mean over the kept samples, per feature (the paper's
    /// theta_Alice).
    pub fn mean(&self) -> Vec<f64> {
        let n = self.n_samples() as f64;
        (0..self.n_features)
            .map(|f| self.column(f).sum::<f64>() / n)
            .collect()
    }

    /// The sample standard deviation over the kept samples, per feature
    /// (denominator n - 1; 0 for a single sample).
    pub fn std(&self) -> Vec<f64> {
        let n = self.n_samples();
        if n < 2 {
            return vec![0.0; self.n_features];
        }
        self.mean()
            .iter()
            .enumerate()
            .map(|(f, m)| {
                let ss: f64 = self.column(f).map(|x| (x - m) * (x - m)).sum();
                (ss / (n - 1) as f64).sqrt()
            })
            .collect()
    }

    /// Accepted proposals / all proposals, burn-in included.
    pub fn acceptance_rate(&self) -> f64 {
        self.accepted as f64 / self.proposals as f64
    }

    /// The effective sample size of each feature's kept chain, by Geyer's
    /// (1992) initial monotone sequence estimator.
    ///
    /// With the autocovariances gamma_k (denominator n) and the pair sums
    /// Gamma_m = gamma_{2m} + gamma_{2m+1}, the sum stops before the first
    /// m with Gamma_m <= 0 (initial positive sequence), each Gamma_m is
    /// lowered to the minimum of those before it (monotone), and
    /// ESS = n / tau with tau = (2 sum_m Gamma_m - gamma_0) / gamma_0. Not
    /// capped: an anticorrelated chain can exceed n. A feature that never
    /// moved (gamma_0 = 0) reports 1: the chain holds one value.
    pub fn effective_sample_size(&self) -> Vec<f64> {
        (0..self.n_features)
            .map(|f| {
                let x: Vec<f64> = self.column(f).collect();
                effective_sample_size(&x)
            })
            .collect()
    }
}

/// Geyer's initial monotone sequence ESS of one chain (see
/// [`PosteriorSamples::effective_sample_size`]).
fn effective_sample_size(x: &[f64]) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let autocov = |k: usize| -> f64 {
        d[..n - k]
            .iter()
            .zip(&d[k..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / n as f64
    };
    let gamma0 = autocov(0);
    if gamma0 <= 0.0 || n < 2 {
        return 1.0;
    }
    let mut sum = 0.0;
    let mut previous = f64::INFINITY;
    let mut m = 0;
    while 2 * m + 1 < n {
        let pair = if m == 0 { gamma0 } else { autocov(2 * m) } + autocov(2 * m + 1);
        if pair <= 0.0 {
            break;
        }
        previous = previous.min(pair);
        sum += previous;
        m += 1;
    }
    let tau = (2.0 * sum - gamma0) / gamma0;
    n as f64 / tau
}

#[cfg(test)]
mod tests;
