//! Inferring Alice's reward from the observed state (PAPER.md sections 2-3).
//!
//! An [`InferenceProblem`] holds what defines the posterior (MDP, observed
//! state, start distribution, horizon, temperature, prior) and evaluates
//! log p(s_0 | theta) + log p(theta) and its gradient. Solvers such as
//! [`GradientAscent`] (the posterior mode) and [`MetropolisHastings`]
//! (posterior samples, PAPER.md section 4) only decide how to explore it.

mod ascent;
pub mod likelihood;
mod prior;
mod sampling;

pub use ascent::{
    GradientAscent, GradientAscentParams, InferenceResult, Init, StepRecord, Termination,
};
pub use prior::Prior;
pub use sampling::{MetropolisHastings, MetropolisHastingsParams, PosteriorSamples, MAX_SAMPLES};

use crate::error::{finite, Result, RlspError};
use crate::mdp::TabularMdp;
use crate::planning::{check_policy_size, value_iteration, Reward};

/// The distribution over Alice's first state s_{-T}.
#[derive(Clone, Debug, PartialEq)]
pub enum Initial {
    /// A known state (point mass).
    Known(usize),
    /// 1/|S| on every state of the enumeration.
    Uniform,
    /// Any distribution over states.
    Distribution(Vec<f64>),
}

impl Initial {
    /// log p(s_{-T} = s) for every state.
    ///
    /// # Errors
    /// [`RlspError::StateIndex`] for a bad known state and
    /// [`RlspError::BadDistribution`] for a vector of the wrong length, with
    /// negative or non-finite entries, or not summing to 1 (within 1e-9).
    pub fn log_probabilities(&self, n_states: usize) -> Result<Vec<f64>> {
        match self {
            Initial::Known(s) => {
                if *s >= n_states {
                    return Err(RlspError::StateIndex {
                        what: "initial state",
                        index: *s,
                        n_states,
                    });
                }
                let mut v = vec![f64::NEG_INFINITY; n_states];
                v[*s] = 0.0;
                Ok(v)
            }
            Initial::Uniform => Ok(vec![-(n_states as f64).ln(); n_states]),
            Initial::Distribution(p) => {
                let bad = |reason: String| RlspError::BadDistribution {
                    what: "initial distribution",
                    n_states,
                    reason,
                };
                if p.len() != n_states {
                    return Err(bad(format!("it has {} entries", p.len())));
                }
                if let Some(x) = p.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                    return Err(bad(format!("entry {x} is not a probability")));
                }
                let total: f64 = p.iter().sum();
                if (total - 1.0).abs() > 1e-9 {
                    return Err(bad(format!("it sums to {total}")));
                }
                Ok(p.iter().map(|x| x.ln()).collect())
            }
        }
    }
}

/// How to compute the gradient of log p(s_0 | theta).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GradientAlgorithm {
    /// The log-space forward-backward pass of PAPER.md section 3a.
    #[default]
    ForwardBackward,
    /// The paper's dynamic program (section 3), plain f64: a reference.
    Dp,
}

/// log p(s_0 | theta) and its gradient with respect to theta.
#[derive(Clone, Debug, PartialEq)]
pub struct LikelihoodGradient {
    /// log p(s_0 | theta) (no prior).
    pub log_likelihood: f64,
    /// Its gradient, one entry per feature.
    pub gradient: Vec<f64>,
}

/// The posterior over Alice's reward parameters given one observed state.
#[derive(Clone, Debug)]
pub struct InferenceProblem<'a> {
    mdp: &'a TabularMdp,
    observed_state: usize,
    log_initial: Vec<f64>,
    horizon: usize,
    temperature: f64,
    prior: Prior,
}

impl<'a> InferenceProblem<'a> {
    /// Defines the posterior p(theta | s_0) for Alice acting `horizon` steps
    /// at `temperature` (1/beta) from `initial`, with a prior on theta.
    ///
    /// # Errors
    /// Bad state indices or distributions, a horizon above
    /// [`crate::planning::MAX_HORIZON`], a non-positive or non-finite
    /// temperature, or a prior of the wrong dimension.
    pub fn new(
        mdp: &'a TabularMdp,
        observed_state: usize,
        initial: &Initial,
        horizon: usize,
        temperature: f64,
        prior: Prior,
    ) -> Result<Self> {
        mdp.check_state("observed state", observed_state)?;
        check_policy_size(mdp, horizon)?;
        finite("temperature", temperature)?;
        if temperature <= 0.0 || !(1.0 / temperature).is_finite() {
            return Err(RlspError::OutOfRange {
                what: "Alice's temperature",
                bound: "positive (and at least 1e-300)".into(),
                value: temperature,
            });
        }
        prior.check(mdp.n_features())?;
        Ok(Self {
            mdp,
            observed_state,
            log_initial: initial.log_probabilities(mdp.n_states())?,
            horizon,
            temperature,
            prior,
        })
    }

    /// The MDP.
    pub fn mdp(&self) -> &TabularMdp {
        self.mdp
    }

    /// The prior on theta.
    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    /// Alice's horizon, in actions.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// log p(s_0 | theta), in log space throughout (never underflows).
    ///
    /// # Errors
    /// A theta of the wrong length or with non-finite entries, and
    /// [`RlspError::Unreachable`] if p(s_0 | theta) = 0.
    pub fn log_likelihood(&self, theta: &[f64]) -> Result<f64> {
        let policy = self.policy(theta)?;
        let alpha = likelihood::log_forward(
            self.mdp,
            policy.log_probs(),
            self.horizon,
            &self.log_initial,
        );
        self.reachable(alpha[self.horizon * self.mdp.n_states() + self.observed_state])
    }

    /// log p(s_0 | theta) and its exact gradient (no prior term).
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`].
    pub fn log_likelihood_gradient(
        &self,
        theta: &[f64],
        algorithm: GradientAlgorithm,
    ) -> Result<LikelihoodGradient> {
        let policy = self.policy(theta)?;
        let log_pi = policy.log_probs();
        let n = self.mdp.n_states();
        match algorithm {
            GradientAlgorithm::ForwardBackward => {
                let alpha =
                    likelihood::log_forward(self.mdp, log_pi, self.horizon, &self.log_initial);
                let log_likelihood =
                    self.reachable(alpha[self.horizon * n + self.observed_state])?;
                let gradient = if self.horizon == 0 {
                    vec![0.0; self.mdp.n_features()]
                } else {
                    let backward = likelihood::log_backward(
                        self.mdp,
                        log_pi,
                        self.horizon,
                        self.observed_state,
                    );
                    likelihood::gradient_forward_backward(
                        self.mdp,
                        &policy,
                        &alpha,
                        &backward,
                        self.observed_state,
                        self.temperature,
                    )
                };
                Ok(LikelihoodGradient {
                    log_likelihood,
                    gradient,
                })
            }
            GradientAlgorithm::Dp => {
                let initial: Vec<f64> = self.log_initial.iter().map(|x| x.exp()).collect();
                let (p, gradient) = likelihood::gradient_dp(
                    self.mdp,
                    &policy,
                    &initial,
                    self.observed_state,
                    self.temperature,
                )
                .ok_or(RlspError::Underflow {
                    horizon: self.horizon,
                })?;
                let log_likelihood = self.reachable(p.ln())?;
                Ok(LikelihoodGradient {
                    log_likelihood,
                    gradient,
                })
            }
        }
    }

    /// log p(s_0 | theta) + log p(theta), in log space throughout.
    ///
    /// Costs one soft value iteration and one forward pass (no backward pass,
    /// no gradient): this is what [`MetropolisHastings`] evaluates per
    /// proposal. [`Prior::None`] contributes 0.
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`].
    ///
    /// # Examples
    /// ```
    /// use rlsp::{InferenceProblem, Initial, Prior, Problem};
    /// let p = Problem::by_name("room/default")?;
    /// let prior = Prior::Gaussian { mean: vec![0.0; 4], std: 0.5 };
    /// let ip = InferenceProblem::new(
    ///     p.mdp(), p.observed_state, &Initial::Known(p.initial_state), p.horizon, 1.0, prior.clone())?;
    /// let theta = [-1.0, 0.0, 1.0, 0.0];
    /// let lp = ip.log_posterior(&theta)?;
    /// assert!((lp - ip.log_likelihood(&theta)? - prior.log_density(&theta)).abs() < 1e-12);
    /// # Ok::<(), rlsp::RlspError>(())
    /// ```
    pub fn log_posterior(&self, theta: &[f64]) -> Result<f64> {
        Ok(self.log_likelihood(theta)? + self.prior.log_density(theta))
    }

    /// log p(s_0 | theta) + log p(theta) and its gradient.
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`].
    pub fn log_posterior_gradient(&self, theta: &[f64]) -> Result<LikelihoodGradient> {
        let mut lg = self.log_likelihood_gradient(theta, GradientAlgorithm::ForwardBackward)?;
        lg.log_likelihood += self.prior.log_density(theta);
        for (g, p) in lg.gradient.iter_mut().zip(self.prior.gradient(theta)) {
            *g += p;
        }
        Ok(lg)
    }

    /// Alice's soft-optimal policy for theta.
    fn policy(&self, theta: &[f64]) -> Result<crate::planning::Policy> {
        let reward = self.mdp.reward(theta)?;
        let policy = value_iteration(
            self.mdp,
            Reward::Stationary(&reward),
            self.horizon,
            self.temperature,
        )?;
        Ok(policy)
    }

    fn reachable(&self, log_p: f64) -> Result<f64> {
        if log_p == f64::NEG_INFINITY || log_p.is_nan() {
            Err(RlspError::Unreachable {
                horizon: self.horizon,
            })
        } else {
            Ok(log_p)
        }
    }
}
