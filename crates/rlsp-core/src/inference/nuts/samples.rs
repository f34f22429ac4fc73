//! The kept draws of a NUTS run, their summaries and the sampler's
//! statistics.

use super::*;

/// The kept draws of a [`Nuts`] run and its sampler statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct NutsSamples {
    pub(super) n_features: usize,
    pub(super) n_chains: usize,
    pub(super) n_draws: usize,
    /// `[c, d, f]`: chain, draw, feature.
    pub(super) values: Vec<f64>,
    pub(super) divergences: Vec<usize>,
    /// `[c, d]`.
    pub(super) tree_depths: Vec<u8>,
    pub(super) step_sizes: Vec<f64>,
    pub(super) gradient_evaluations: u64,
    pub(super) max_depth: u64,
}

impl NutsSamples {
    /// Number of chains.
    pub fn n_chains(&self) -> usize {
        self.n_chains
    }

    /// Kept draws per chain.
    pub fn n_draws(&self) -> usize {
        self.n_draws
    }

    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// All kept draws, `[c, d, f]` (chain, draw, feature) row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Divergent transitions among each chain's kept draws.
    pub fn divergences(&self) -> &[usize] {
        &self.divergences
    }

    /// The tree depth of each kept draw, `[c, d]`.
    pub fn tree_depths(&self) -> &[u8] {
        &self.tree_depths
    }

    /// Kept draws whose tree reached the largest depth allowed (their
    /// trajectories were cut before they turned).
    pub fn max_depth_hits(&self) -> usize {
        self.tree_depths
            .iter()
            .filter(|&&d| u64::from(d) >= self.max_depth)
            .count()
    }

    /// Each chain's adapted step size.
    pub fn step_sizes(&self) -> &[f64] {
        &self.step_sizes
    }

    /// Log-posterior gradients evaluated in all, warm-up included.
    pub fn gradient_evaluations(&self) -> u64 {
        self.gradient_evaluations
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
