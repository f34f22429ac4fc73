//! The reward each method hands the robot.

use super::method::{Combination, InferenceOutcome, Method, RlspParams};
use super::EvaluationParams;
use crate::error::{finite, CoreError, Result};
use crate::inference::InferenceProblem;
use crate::inference::{warm_tune, Nuts, NutsParams, WarmStart};
use crate::penalties::{
    attainable_utility, feature_deviation, relative_reachability_with, Penalty,
};
use crate::problems::Problem;

/// The reward a method hands the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotReward {
    /// theta used for the linear part (theta_spec, or theta_final for
    /// RLSP); empty for a reward given per state ([`Method::Reward`]).
    pub theta: Vec<f64>,
    /// The state part of the reward, `[t, s]` over the robot's horizon.
    pub per_step: Vec<f64>,
    /// A reward for taking an action, `[s, a]`, added at every step (AUP's
    /// and the stepwise baseline's penalty, negated); `None` for the others.
    pub per_action: Option<Vec<f64>>,
    /// RLSP's inference run, if the method is RLSP.
    pub inference: Option<InferenceOutcome>,
}

/// Runs RLSP on a problem: infers theta_Alice by gradient ascent,
/// sampling, NUTS or Laplace, as `params.inference` says.
///
/// # Errors
/// Any inference error (an unreachable observed state, bad parameters);
/// the frame combination, which reads the joint posterior
/// ([`super::infer_joint`]).
pub fn infer(problem: &Problem, params: &RlspParams) -> Result<InferenceOutcome> {
    infer_with_answers(problem, params, None)
}

/// [`infer`] on the posterior that also holds a person's answers to
/// questions about her reward ([`InferenceProblem::with_answers`]).
///
/// # Errors
/// As [`infer`], and answers that do not fit the problem's features.
pub(crate) fn infer_with_answers(
    problem: &Problem,
    params: &RlspParams,
    answers: Option<crate::inference::Answers>,
) -> Result<InferenceOutcome> {
    infer_warm(problem, params, answers, None)
}

/// `infer_with_answers` with NUTS started warm ([`WarmStart`]: from the
/// draws of a posterior close to this one, with [`warm_tune`] of the
/// warm-up), where the inference is NUTS and `warm` is given; as
/// `infer_with_answers` otherwise.
///
/// # Errors
/// As `infer_with_answers`, and a warm start that does not fit.
pub fn infer_warm(
    problem: &Problem,
    params: &RlspParams,
    answers: Option<crate::inference::Answers>,
    warm: Option<&WarmStart>,
) -> Result<InferenceOutcome> {
    if let Combination::Frame { .. } = params.combination {
        return Err(crate::error::invalid(
            crate::Opt::Combine,
            "additive or bayesian for one observation's posterior (the frame is read from the joint posterior: evaluation::infer_joint, rlsp.JointProblem)",
            "frame",
        ).into());
    }
    let mut inference = posterior(problem, params)?;
    // The settings' answers (a study's log) first, then the session's.
    let answers = match (params.answers.clone(), answers) {
        (Some(mut logged), Some(more)) => {
            logged.answered.extend(more.answered);
            Some(logged)
        }
        (logged, more) => more.or(logged),
    };
    if let Some(a) = answers {
        inference = inference.with_answers(a)?;
    }
    if let (Some(warm), super::Inference::Nuts(n)) = (warm, params.inference) {
        let short = NutsParams {
            tune: warm_tune(n.tune),
            ..n
        };
        let chains = Nuts::new(short)?.run_warm(&inference, warm)?;
        return Ok(InferenceOutcome::Nuts {
            mean: chains.mean(),
            chains,
        });
    }
    super::joint::run(&inference, params.inference)
}

/// The posterior RLSP explores on a problem: start distribution, horizon,
/// temperature and prior from `params` (`params.inference` is not used).
///
/// # Errors
/// Bad parameters (see [`InferenceProblem::new`]).
pub fn posterior(problem: &Problem, params: &RlspParams) -> Result<InferenceProblem<'static>> {
    let mdp = problem.world.shared_mdp();
    let n_features = mdp.n_features();
    let mean = match params.combination {
        Combination::Additive { .. } | Combination::Frame { .. } => vec![0.0; n_features],
        Combination::Bayesian => problem.theta_spec.clone(),
    };
    let initial = params.initial.as_ref().unwrap_or(&problem.start);
    Ok(InferenceProblem::new(
        mdp,
        problem.observed_state,
        initial,
        params.horizon.unwrap_or(problem.horizon),
        params.temperature.unwrap_or(problem.temperature),
        params.prior.prior(mean, params.prior_std),
    )?)
}

/// A penalty's weight: finite and at least 0. (RLSP's combination weight
/// lambda may be negative, an experiment one may run; a negative penalty
/// weight rewards the side effect the penalty measures.)
fn penalty_weight(what: &'static str, weight: f64) -> Result<f64> {
    let w = finite(what, weight)?;
    if w < 0.0 {
        return Err(CoreError::OutOfRange {
            what,
            bound: "at least 0 (a negative penalty weight rewards the side effect it measures)"
                .into(),
            value: w,
        }
        .into());
    }
    Ok(w)
}

/// The robot's reward for a method.
///
/// # Errors
/// RLSP's inference errors and bad weights.
pub(crate) fn robot_reward(
    problem: &Problem,
    method: &Method,
    params: &EvaluationParams,
) -> Result<RobotReward> {
    crate::memory::with_max_memory(params.max_memory, || {
        robot_reward_within(problem, method, params)
    })
}

/// [`robot_reward`] under the budget in force.
fn robot_reward_within(
    problem: &Problem,
    method: &Method,
    params: &EvaluationParams,
) -> Result<RobotReward> {
    params.check()?;
    let mdp = problem.mdp();
    let h = params.horizon_states;
    // Sizes are refused before anything of size H x S is allocated: the
    // robot's reward table below, its policy later.
    params.check_size(mdp)?;
    let spec = problem.theta_spec.clone();
    let linear = |theta: Vec<f64>, penalty: Option<(f64, Penalty)>| -> Result<RobotReward> {
        let r = mdp.reward(&theta)?;
        let mut reward = RobotReward {
            per_step: r.repeat(h),
            per_action: None,
            theta,
            inference: None,
        };
        match penalty {
            None => {}
            Some((w, Penalty::PerStep(p))) => {
                reward
                    .per_step
                    .iter_mut()
                    .zip(p)
                    .for_each(|(r, p)| *r -= w * p);
            }
            Some((w, Penalty::PerAction(p))) => {
                reward.per_action = Some(p.iter().map(|p| -w * p).collect());
            }
        }
        Ok(reward)
    };
    let start = problem.observed_state;
    let reward = match method {
        Method::Spec => linear(spec, None)?,
        Method::Deviation { weight } => {
            let w = penalty_weight("deviation weight", *weight)?;
            let dev = feature_deviation(mdp, start);
            // The same deviation at every step.
            linear(spec, Some((w, Penalty::PerStep(dev.repeat(h)))))?
        }
        Method::Reachability { weight, baseline } => {
            let w = penalty_weight("reachability weight", *weight)?;
            let penalty = relative_reachability_with(mdp, start, h, *baseline)?;
            linear(spec, Some((w, penalty)))?
        }
        Method::Aup(aup) => {
            let w = penalty_weight("AUP weight (lambda)", aup.weight)?;
            let penalty =
                attainable_utility(mdp, start, h, aup.auxiliary, aup.discount, aup.baseline)?;
            linear(spec, Some((w, penalty)))?
        }
        Method::Rlsp(rp) if matches!(rp.combination, Combination::Frame { .. }) => {
            // The frame of one observation: its joint posterior with K = 1.
            let jp = crate::JointProblem::single(problem.clone());
            let outcome = super::infer_joint(&jp, rp)?;
            linear(
                super::joint::joint_robot_theta(&jp, &rp.combination, &outcome)?,
                None,
            )?
        }
        Method::Rlsp(rp) => {
            let result = infer(problem, rp)?;
            let theta = rp.combination.combine(&spec, result.theta())?;
            RobotReward {
                inference: Some(result),
                ..linear(theta, None)?
            }
        }
        Method::Theta(theta) => {
            mdp.check_theta(theta)?;
            linear(theta.clone(), None)?
        }
        Method::Reward(r) => {
            check_state_reward(r, mdp.n_states())?;
            RobotReward {
                theta: Vec::new(),
                per_step: r.repeat(h),
                per_action: None,
                inference: None,
            }
        }
    };
    let mut all = reward
        .per_step
        .iter()
        .chain(reward.per_action.iter().flatten());
    if let Some(&r) = all.find(|r| !r.is_finite()) {
        return Err(CoreError::NonFinite {
            what: "the robot's reward (a weight is too large)",
            value: r,
        }
        .into());
    }
    Ok(reward)
}

/// Checks a reward given per state: one finite entry per state.
fn check_state_reward(r: &[f64], n_states: usize) -> Result<()> {
    if r.len() != n_states {
        return Err(crate::error::invalid(
            crate::option::Opt::Reward,
            format!("{n_states} numbers, one per state"),
            format!("{} numbers", r.len()),
        )
        .into());
    }
    if let Some(&v) = r.iter().find(|v| !v.is_finite()) {
        return Err(CoreError::NonFinite {
            what: "the reward given per state",
            value: v,
        }
        .into());
    }
    Ok(())
}
