//! Inferring Alice's reward from the observed state (docs/model.md sections 2-3).
//!
//! An [`InferenceProblem`] holds what defines the posterior (MDP, observed
//! state, start distribution, horizon, temperature, prior) and evaluates
//! log p(s_0 | theta) + log p(theta) and its gradient. Solvers such as
//! [`GradientAscent`] (the posterior mode) and [`MetropolisHastings`]
//! (posterior samples, docs/model.md section 4) only decide how to explore it.

pub mod adjoint;
mod answers;
mod ascent;
mod convergence;
mod counts;
pub mod diagnostics;
mod evidence;
mod initial;
mod joint;
mod laplace;
mod layers;
pub mod likelihood;
mod nuts;
mod outcomes;
mod past;
mod posterior;
mod prior;
pub mod reachable;
mod reward;
mod sampling;
mod scales;
mod step;

pub use answers::{AnswerModel, Answered, Answers, Question, COMPARE_REPLIES, FEATURE_REPLIES};
pub use ascent::{
    GradientAscent, GradientAscentParams, InferenceResult, Init, StepRecord, Termination,
};
pub use convergence::{ess, ess_bulk, ess_tail, quantile, rhat, PosteriorSummary};
pub use counts::{FeatureCounts, MAX_COUNT_ENTRIES};
pub use initial::Initial;
pub use joint::{JointPosterior, TaskPrior, JOINT_PARALLEL_MIN};
pub use laplace::{hessian, laplace, laplace_log_evidence, LaplaceApproximation};
pub use nuts::{warm_tune, Nuts, NutsParams, NutsSamples, WarmStart, MAX_CHAINS, MAX_TREE_DEPTH};
pub use past::{Marginals, MostLikelyPast, Past, MAX_PAST_ENTRIES};
pub use posterior::Posterior;
pub use prior::{Prior, PriorFamily};
pub use reward::RewardGradient;
pub use sampling::{MetropolisHastings, MetropolisHastingsParams, PosteriorSamples, MAX_SAMPLES};

use crate::error::{CoreError, Result};
use crate::mdp::TabularMdp;
use crate::planning::{check_horizon, check_policy_size, value_iteration, Reward};
use std::sync::Arc;

/// Most numbers (H + 1) x |S| one table of the adjoint pass may hold: 2^28
/// f64, 2 GiB.
pub const MAX_VALUE_ENTRIES: usize = 1 << 28;

/// Checks that the adjoint pass's `[H + 1, |S|]` tables fit in memory.
fn check_value_size(mdp: &TabularMdp, horizon: usize) -> Result<()> {
    check_horizon(horizon)?;
    let n = mdp.n_states();
    if (horizon + 1).saturating_mul(n) > MAX_VALUE_ENTRIES {
        return Err(CoreError::OutOfRange {
            what: "horizon",
            bound: format!(
                "at most {} for {n} states (the gradient keeps (H + 1) x S = at most {MAX_VALUE_ENTRIES} numbers per table)",
                MAX_VALUE_ENTRIES / n - 1
            ),
            value: horizon as f64,
        });
    }
    Ok(())
}

/// Checks Alice's horizon and temperature as every likelihood needs them:
/// a horizon of at most [`crate::planning::MAX_HORIZON`], a temperature
/// that is finite, positive, and at least 1e-300 so that 1 / tau is
/// finite. A front end checks a problem's settings with it before any
/// table is built.
///
/// # Errors
/// [`CoreError::OutOfRange`] for the horizon, [`CoreError::BadOption`] on
/// [`crate::Opt::Temperature`] for the temperature.
pub fn check_likelihood_settings(horizon: usize, temperature: f64) -> Result<()> {
    check_horizon(horizon)?;
    check_temperature(temperature)
}

/// Checks Alice's temperature: finite, positive, and at least 1e-300 so
/// that 1 / tau is finite.
///
/// # Errors
/// [`CoreError::BadOption`] on [`crate::Opt::Temperature`].
fn check_temperature(temperature: f64) -> Result<()> {
    if !(temperature > 0.0 && temperature.is_finite() && (1.0 / temperature).is_finite()) {
        return Err(crate::error::invalid(
            crate::Opt::Temperature,
            "positive and finite (at least 1e-300)",
            temperature,
        ));
    }
    Ok(())
}

/// The error for a value function that overflowed.
fn overflow(value: f64) -> CoreError {
    CoreError::NonFinite {
        what: "the value function (the reward is too large for this horizon)",
        value,
    }
}

/// How to compute the gradient of log p(s_0 | theta).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GradientAlgorithm {
    /// The adjoint (reverse-mode) pass of [`adjoint`] (docs/model.md section 3a),
    /// O(H nnz(P)) plus one O(|S| F) contraction, memory O(H |S|).
    #[default]
    Adjoint,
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
    mdp: MdpRef<'a>,
    observed_state: usize,
    log_initial: Vec<f64>,
    horizon: usize,
    temperature: f64,
    prior: Prior,
    /// A person's answers to questions, a likelihood term beside s_0's
    /// ([`InferenceProblem::with_answers`]).
    answers: Option<Arc<Answers>>,
    /// Where the adjoint pass runs.
    active: Active,
    /// Buffers reused from one evaluation to the next.
    workspace: adjoint::WorkspaceCell,
    /// Their size, estimated ([`InferenceProblem::gradient_bytes`]).
    gradient_bytes: u128,
}

/// The MDP an [`InferenceProblem`] is defined on: borrowed for the life
/// `'a`, or shared through an [`Arc`], which makes an
/// `InferenceProblem<'static>` that owns its MDP (what a front end such as
/// the Python package holds).
#[derive(Clone, Debug)]
pub enum MdpRef<'a> {
    /// Borrowed from the caller.
    Borrowed(&'a TabularMdp),
    /// Shared ownership.
    Shared(Arc<TabularMdp>),
}

impl std::ops::Deref for MdpRef<'_> {
    type Target = TabularMdp;
    fn deref(&self) -> &TabularMdp {
        match self {
            MdpRef::Borrowed(m) => m,
            MdpRef::Shared(m) => m,
        }
    }
}

impl<'a> From<&'a TabularMdp> for MdpRef<'a> {
    fn from(mdp: &'a TabularMdp) -> Self {
        MdpRef::Borrowed(mdp)
    }
}

impl From<Arc<TabularMdp>> for MdpRef<'static> {
    fn from(mdp: Arc<TabularMdp>) -> Self {
        MdpRef::Shared(mdp)
    }
}

/// The MDP the adjoint pass runs on, with its reachable layers.
#[derive(Clone, Debug)]
enum Active {
    /// The full MDP.
    Full(Box<Plan>),
    /// The part Alice can reach within the horizon.
    Restricted(Box<reachable::Restriction>),
}

/// The full MDP's layers and outcomes.
#[derive(Clone, Debug)]
struct Plan {
    layers: adjoint::Layers,
    outcomes: adjoint::Outcomes,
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
        mdp: impl Into<MdpRef<'a>>,
        observed_state: usize,
        initial: &Initial,
        horizon: usize,
        temperature: f64,
        prior: Prior,
    ) -> Result<Self> {
        let mdp = mdp.into();
        mdp.check_state("observed state", observed_state)?;
        check_value_size(&mdp, horizon)?;
        check_temperature(temperature)?;
        prior.check(mdp.n_features())?;
        let log_initial = initial.log_probabilities(mdp.n_states())?;
        let layers = adjoint::Layers::new(&mdp, &log_initial, horizon, Some(observed_state));
        let active =
            match reachable::restrict(&mdp, &layers, &log_initial, horizon, observed_state)? {
                Some(r) => Active::Restricted(Box::new(r)),
                None => {
                    let outcomes = adjoint::Outcomes::new(&mdp);
                    Active::Full(Box::new(Plan {
                        layers: layers.with_outcomes(&mdp, &outcomes),
                        outcomes,
                    }))
                }
            };
        let (n_active, gradient_bytes) = match &active {
            Active::Full(plan) => (
                mdp.n_states(),
                adjoint::workspace_bytes(&mdp, &plan.outcomes, horizon),
            ),
            Active::Restricted(r) => (
                r.mdp.n_states(),
                adjoint::workspace_bytes(&r.mdp, &r.outcomes, horizon),
            ),
        };
        crate::memory::check(
            &format!("the gradient's tables ({horizon} steps x {n_active} states)"),
            gradient_bytes,
            "use a shorter horizon, a known start or a smaller problem",
        )?;
        Ok(Self {
            mdp,
            observed_state,
            active,
            workspace: adjoint::WorkspaceCell::default(),
            log_initial,
            horizon,
            temperature,
            prior,
            answers: None,
            gradient_bytes,
        })
    }

    /// The same posterior with a person's answers as a further likelihood
    /// term: [`InferenceProblem::log_posterior`] and its gradient (and so
    /// gradient ascent, Laplace and both samplers) then read
    /// log p(s_0 | theta) + log p(answers | theta) + log p(theta);
    /// [`InferenceProblem::log_likelihood`] stays s_0's alone.
    ///
    /// # Errors
    /// Answers that do not fit the features (`Answers::check`).
    pub fn with_answers(mut self, answers: Answers) -> Result<Self> {
        answers.check(self.mdp.n_features())?;
        self.answers = (!answers.answered.is_empty()).then(|| Arc::new(answers));
        Ok(self)
    }

    /// The bytes the gradient's workspace takes (estimated before it is
    /// allocated, and checked against the memory budget when the problem
    /// is built): what one [`InferenceProblem::log_likelihood_gradient`]
    /// allocates beyond the problem itself.
    pub fn gradient_bytes(&self) -> u128 {
        self.gradient_bytes
    }

    /// The MDP.
    pub fn mdp(&self) -> &TabularMdp {
        &self.mdp
    }

    /// The prior on theta.
    pub(crate) fn prior(&self) -> &Prior {
        &self.prior
    }

    /// Alice's horizon, in actions.
    pub(crate) fn horizon(&self) -> usize {
        self.horizon
    }

    /// log p(s_0 | theta), in log space throughout (never underflows), by
    /// one backward pass (soft value iteration fused with the backward
    /// message; memory O(|S|)).
    ///
    /// # Errors
    /// A theta of the wrong length or with non-finite entries, a value
    /// function that overflows, and [`CoreError::Unreachable`] if
    /// p(s_0 | theta) = 0.
    pub fn log_likelihood(&self, theta: &[f64]) -> Result<f64> {
        self.log_likelihood_on(&self.active_mdp().reward(theta)?)
    }

    /// log p(s_0 | theta) and its exact gradient (no prior term).
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`]; with
    /// [`GradientAlgorithm::Dp`] also [`CoreError::Underflow`] where plain
    /// f64 runs out of range and [`CoreError::OutOfRange`] if its H x |S| x
    /// |A| policy does not fit in memory.
    pub fn log_likelihood_gradient(
        &self,
        theta: &[f64],
        algorithm: GradientAlgorithm,
    ) -> Result<LikelihoodGradient> {
        match algorithm {
            GradientAlgorithm::Adjoint => {
                let (log_likelihood, weights) =
                    self.adjoint_on(&self.active_mdp().reward(theta)?)?;
                Ok(LikelihoodGradient {
                    log_likelihood,
                    gradient: adjoint::contract(self.active_mdp(), &weights, self.temperature),
                })
            }
            GradientAlgorithm::Dp => {
                let mdp = self.mdp();
                let reward = mdp.reward(theta)?;
                check_policy_size(mdp, self.horizon)?;
                let policy = value_iteration(
                    mdp,
                    Reward::Stationary(&reward),
                    self.horizon,
                    self.temperature,
                )?;
                let initial: Vec<f64> = self.log_initial.iter().map(|x| x.exp()).collect();
                let (p, gradient) = likelihood::gradient_dp(
                    mdp,
                    &policy,
                    &initial,
                    self.observed_state,
                    self.temperature,
                )
                .ok_or(CoreError::Underflow {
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

    /// log p(s_0 | theta) + log p(theta) (+ log p(answers | theta) with
    /// [`InferenceProblem::with_answers`]), in log space throughout.
    ///
    /// Costs pass 1 of the adjoint gradient alone (soft value iteration
    /// fused with the backward message; no second pass, no gradient): this
    /// is what [`MetropolisHastings`] evaluates per proposal. [`Prior::None`] contributes 0.
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`].
    ///
    /// # Examples
    /// ```
    /// use rlsp_core::inference::{InferenceProblem, Initial, Prior};
    /// let mdp = rlsp_core::testing::random_mdp(3, 12, 3, 4, 2);
    /// let prior = Prior::Gaussian { mean: vec![0.0; 4], std: 0.5 };
    /// let observed = rlsp_core::testing::reachable_state(&mdp, 0, 5);
    /// let ip = InferenceProblem::new(&mdp, observed, &Initial::Known(0), 5, 1.0, prior.clone())?;
    /// let theta = [-1.0, 0.0, 1.0, 0.0];
    /// let lp = ip.log_posterior(&theta)?;
    /// assert!((lp - ip.log_likelihood(&theta)? - prior.log_density(&theta)).abs() < 1e-12);
    /// # Ok::<(), rlsp_core::CoreError>(())
    /// ```
    pub fn log_posterior(&self, theta: &[f64]) -> Result<f64> {
        let answers = self
            .answers
            .as_ref()
            .map_or(0.0, |a| a.log_likelihood(theta));
        Ok(self.log_likelihood(theta)? + answers + self.prior.log_density(theta))
    }

    /// log p(s_0 | theta) + log p(theta) and its gradient.
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood`].
    pub fn log_posterior_gradient(&self, theta: &[f64]) -> Result<LikelihoodGradient> {
        let mut lg = self.log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)?;
        lg.log_likelihood += self.prior.log_density(theta);
        for (g, p) in lg.gradient.iter_mut().zip(self.prior.gradient(theta)) {
            *g += p;
        }
        if let Some(a) = &self.answers {
            lg.log_likelihood += a.add_gradient(theta, &mut lg.gradient);
        }
        Ok(lg)
    }

    /// Number of states the adjoint pass works on: those Alice can reach
    /// within the horizon when that restriction pays, else all.
    pub fn n_active_states(&self) -> usize {
        self.active_mdp().n_states()
    }

    /// The MDP the adjoint pass runs on: the states Alice can reach within
    /// the horizon ([`reachable`]) when that restriction pays, else the full
    /// MDP.
    pub fn active_mdp(&self) -> &TabularMdp {
        match &self.active {
            Active::Full(_) => self.mdp(),
            Active::Restricted(r) => &r.mdp,
        }
    }

    /// log p(s_0) for a reward on the active states (pass 1 alone).
    fn log_likelihood_on(&self, reward: &[f64]) -> Result<f64> {
        let Some(setup) = self.setup(reward) else {
            return self.reachable(f64::NEG_INFINITY);
        };
        let log_p = self
            .workspace
            .with(|ws| adjoint::log_likelihood(&setup, ws))
            .map_err(overflow)?;
        self.reachable(log_p)
    }

    /// log p(s_0) and the value adjoint summed over steps, per active
    /// state, for a reward on the active states (both passes).
    fn adjoint_on(&self, reward: &[f64]) -> Result<(f64, Vec<f64>)> {
        let Some(setup) = self.setup(reward) else {
            return Err(self.reachable(f64::NEG_INFINITY).unwrap_err());
        };
        let (log_p, weights) = self
            .workspace
            .with(|ws| adjoint::log_likelihood_adjoint(&setup, ws))
            .map_err(overflow)?;
        Ok((self.reachable(log_p)?, weights))
    }

    /// The adjoint pass's inputs, or `None` if s_0 is not even reachable.
    fn setup<'b>(&'b self, reward: &'b [f64]) -> Option<adjoint::Setup<'b>> {
        Some(match &self.active {
            Active::Full(plan) => adjoint::Setup {
                mdp: self.mdp(),
                outcomes: &plan.outcomes,
                reward,
                log_initial: &self.log_initial,
                layers: &plan.layers,
                horizon: self.horizon,
                temperature: self.temperature,
                observed: self.observed_state,
            },
            Active::Restricted(r) => adjoint::Setup {
                mdp: &r.mdp,
                outcomes: &r.outcomes,
                reward,
                log_initial: &r.log_initial,
                layers: &r.layers,
                horizon: self.horizon,
                temperature: self.temperature,
                observed: r.observed?,
            },
        })
    }

    fn reachable(&self, log_p: f64) -> Result<f64> {
        if log_p == f64::NEG_INFINITY || log_p.is_nan() {
            Err(CoreError::Unreachable {
                horizon: self.horizon,
            })
        } else {
            Ok(log_p)
        }
    }
}

#[cfg(test)]
mod tests;
