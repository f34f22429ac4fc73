//! What the solvers explore: any log posterior over a parameter vector with
//! its exact gradient. One observation's [`InferenceProblem`] is one; the
//! [`super::JointPosterior`] over several observations (a shared frame and
//! one task per person) is another, and gradient ascent, Laplace, the
//! random walk and NUTS run on either unchanged.

use super::{InferenceProblem, LikelihoodGradient, Prior};
use crate::error::Result;

/// A log posterior over a parameter vector of [`Posterior::dim`] numbers.
///
/// `Clone` because each NUTS chain evaluates gradients on its own copy (its
/// own workspace), in parallel.
pub trait Posterior: Clone + Send + Sync {
    /// The parameter vector's length.
    fn dim(&self) -> usize;

    /// The data's log likelihood alone (no prior) at `x`.
    ///
    /// # Errors
    /// A parameter vector of the wrong length or not finite, a value
    /// function that overflows, an unreachable observation.
    fn log_likelihood(&self, x: &[f64]) -> Result<f64>;

    /// The log posterior at `x`, up to a constant that does not depend on
    /// `x`.
    ///
    /// # Errors
    /// As [`Posterior::log_likelihood`].
    fn log_posterior(&self, x: &[f64]) -> Result<f64>;

    /// The log posterior and its exact gradient.
    ///
    /// # Errors
    /// As [`Posterior::log_likelihood`].
    fn log_posterior_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient>;

    /// The prior of each block of coordinates, in order, with the block's
    /// length: where the samplers draw their starting points.
    fn prior_blocks(&self) -> Vec<(&Prior, usize)>;

    /// What one gradient allocates beyond the posterior itself, in bytes.
    fn gradient_bytes(&self) -> u128;

    /// The log posterior and the gradient gradient ascent follows: by
    /// default the whole gradient. A posterior whose prior has kinks (a
    /// Laplace prior) may leave that part out here and take it by
    /// [`Posterior::proximal`] instead.
    ///
    /// # Errors
    /// As [`Posterior::log_likelihood`].
    fn ascent_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient> {
        self.log_posterior_gradient(x)
    }

    /// Per-coordinate multipliers of gradient ascent's learning rate (a
    /// diagonal preconditioner: the mode it converges to is the same), or
    /// `None` for the plain step. A joint posterior divides theta_frame's
    /// step by K, whose gradient is the sum of K observations' and whose
    /// curvature grows with K.
    fn step_scales(&self) -> Option<Vec<f64>> {
        None
    }

    /// The proximal step of the prior terms [`Posterior::ascent_gradient`]
    /// left out, applied after a gradient step whose size at coordinate i
    /// was `step(i)` (the learning rate times [`Posterior::step_scales`]);
    /// returns whether there were any (by default none).
    fn proximal(&self, _x: &mut [f64], _step: &dyn Fn(usize) -> f64) -> bool {
        false
    }
}

impl Posterior for InferenceProblem<'_> {
    fn dim(&self) -> usize {
        self.mdp().n_features()
    }

    fn log_likelihood(&self, x: &[f64]) -> Result<f64> {
        InferenceProblem::log_likelihood(self, x)
    }

    fn log_posterior(&self, x: &[f64]) -> Result<f64> {
        InferenceProblem::log_posterior(self, x)
    }

    fn log_posterior_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient> {
        InferenceProblem::log_posterior_gradient(self, x)
    }

    fn prior_blocks(&self) -> Vec<(&Prior, usize)> {
        vec![(self.prior(), self.mdp().n_features())]
    }

    fn gradient_bytes(&self) -> u128 {
        InferenceProblem::gradient_bytes(self)
    }
}
