//! The kept draws of a NUTS run, their summaries and the sampler's
//! statistics.

use super::*;

/// The kept draws of a [`Nuts`] run and its sampler statistics: data, read
/// from its fields; made only by a run.
#[derive(Clone, Debug, PartialEq)]
pub struct NutsSamples {
    /// Number of features.
    pub n_features: usize,
    /// Number of chains.
    pub n_chains: usize,
    /// Kept draws per chain.
    pub n_draws: usize,
    /// All kept draws, `[c, d, f]` (chain, draw, feature) row-major.
    pub values: Vec<f64>,
    /// Divergent transitions among each chain's kept draws.
    pub divergences: Vec<usize>,
    /// The tree depth of each kept draw, `[c, d]`.
    pub tree_depths: Vec<u8>,
    /// Each chain's adapted step size.
    pub step_sizes: Vec<f64>,
    /// Log-posterior gradients evaluated in all, warm-up included.
    pub gradient_evaluations: u64,
    pub(super) max_depth: u64,
}

impl NutsSamples {
    /// Kept draws whose tree reached the largest depth allowed (their
    /// trajectories were cut before they turned).
    pub fn max_depth_hits(&self) -> usize {
        self.tree_depths
            .iter()
            .filter(|&&d| u64::from(d) >= self.max_depth)
            .count()
    }

    /// Mean, sd, quantiles, ESS and R-hat per feature.
    pub fn summary(&self) -> PosteriorSummary {
        PosteriorSummary::from_draws(&self.values, self.n_chains, self.n_draws, self.n_features)
    }

    /// The posterior mean over every kept draw, per feature.
    pub fn mean(&self) -> Vec<f64> {
        let n = (self.n_chains * self.n_draws) as f64;
        let mut out = vec![0.0; self.n_features];
        for d in self.values.chunks(self.n_features) {
            for (o, x) in out.iter_mut().zip(d) {
                *o += x;
            }
        }
        out.iter().map(|s| s / n).collect()
    }
}
