//! The evaluation protocol (PAPER.md section 6) and the methods compared in
//! Table 1 (section 5).

use crate::error::{finite, Result, RlspError};
use crate::inference::{
    GradientAscent, GradientAscentParams, InferenceProblem, InferenceResult, Initial, Prior,
};
use crate::mdp::TabularMdp;
use crate::penalties::{feature_deviation, relative_reachability};
use crate::planning::{evaluate_policy, value_iteration, Policy, Reward};
use crate::problems::Problem;

/// How the robot's evaluation is run; `Default` is the paper's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluationParams {
    /// Number of states the robot plans over, s_0 included (20).
    pub horizon_states: usize,
    /// Living reward added per state (1).
    pub living_reward: f64,
    /// Planning temperature; 0 is hard value iteration.
    pub temperature: f64,
}

impl Default for EvaluationParams {
    fn default() -> Self {
        Self {
            horizon_states: 20,
            living_reward: 1.0,
            temperature: 0.0,
        }
    }
}

impl EvaluationParams {
    fn check(&self) -> Result<()> {
        if self.horizon_states == 0 {
            return Err(RlspError::OutOfRange {
                what: "robot horizon (states)",
                bound: "at least 1".into(),
                value: 0.0,
            });
        }
        finite("living reward", self.living_reward)?;
        Ok(())
    }

    fn actions(&self) -> usize {
        self.horizon_states - 1
    }
}

/// How RLSP's inferred reward is combined with the specified one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Combination {
    /// theta_spec + lambda * theta_Alice, prior centred at zero.
    Additive {
        /// lambda (1 in the paper).
        weight: f64,
    },
    /// The posterior mode with the prior centred at theta_spec.
    Bayesian,
}

/// The family of RLSP's prior on theta_Alice; its centre is 0 (additive) or
/// theta_spec (Bayesian) and its width [`RlspParams::prior_std`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PriorFamily {
    /// Gaussian with standard deviation `prior_std` (the paper's).
    #[default]
    Gaussian,
    /// Laplace with scale `prior_std`.
    Laplace,
    /// No prior: maximum likelihood.
    None,
}

/// Settings of the RLSP method.
#[derive(Clone, Debug, PartialEq)]
pub struct RlspParams {
    /// Alice's start distribution; `None` means the problem's known s_{-T}.
    pub initial: Option<Initial>,
    /// Alice's horizon; `None` means the problem's own.
    pub horizon: Option<usize>,
    /// Alice's temperature (1).
    pub temperature: f64,
    /// Prior family (Gaussian).
    pub prior: PriorFamily,
    /// Standard deviation of the Gaussian prior, or the Laplace scale (0.5).
    pub prior_std: f64,
    /// How to combine (additive, lambda = 1).
    pub combination: Combination,
    /// The optimiser.
    pub ascent: GradientAscentParams,
}

impl Default for RlspParams {
    fn default() -> Self {
        Self {
            initial: None,
            horizon: None,
            temperature: 1.0,
            prior: PriorFamily::Gaussian,
            prior_std: 0.5,
            combination: Combination::Additive { weight: 1.0 },
            ascent: GradientAscentParams::default(),
        }
    }
}

/// A way to choose the robot's reward.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Plan with theta_spec alone.
    Spec,
    /// theta_spec . f(s) - w || f(s) - f(s_0) ||_2 (w = 0.5 in the paper).
    Deviation {
        /// Penalty weight.
        weight: f64,
    },
    /// theta_spec . f(s) - w * relative reachability_t(s) (w = 1).
    Reachability {
        /// Penalty weight.
        weight: f64,
    },
    /// Infer theta_Alice from s_0 and combine it with theta_spec.
    Rlsp(RlspParams),
}

impl Method {
    /// The four methods of Table 1 with the paper's settings.
    pub fn table1() -> [Method; 4] {
        [
            Method::Spec,
            Method::Deviation { weight: 0.5 },
            Method::Reachability { weight: 1.0 },
            Method::Rlsp(RlspParams::default()),
        ]
    }

    /// Short name ("spec", "deviation", "reachability", "rlsp").
    pub fn name(&self) -> &'static str {
        match self {
            Method::Spec => "spec",
            Method::Deviation { .. } => "deviation",
            Method::Reachability { .. } => "reachability",
            Method::Rlsp(_) => "rlsp",
        }
    }
}

/// The reward a method hands the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotReward {
    /// theta used for the linear part (theta_spec, or theta_final for RLSP).
    pub theta: Vec<f64>,
    /// The full reward, `[t, s]` over the robot's horizon.
    pub per_step: Vec<f64>,
    /// RLSP's inference run, if the method is RLSP.
    pub inference: Option<InferenceResult>,
}

/// What an evaluation measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Method name.
    pub method: &'static str,
    /// The robot's reward.
    pub reward: RobotReward,
    /// The robot's policy.
    pub policy: Policy,
    /// Expected true return of the policy plus the living reward.
    pub achieved: f64,
    /// The same for the policy planned with theta_true.
    pub best: f64,
    /// achieved / best: 1.0 matches knowing the true reward.
    pub score: f64,
}

/// Runs RLSP on a problem: infers theta_Alice by gradient ascent.
///
/// # Errors
/// Any inference error (an unreachable observed state, bad parameters).
pub fn infer(problem: &Problem, params: &RlspParams) -> Result<InferenceResult> {
    let mdp = problem.mdp();
    let mean = match params.combination {
        Combination::Additive { .. } => vec![0.0; mdp.n_features()],
        Combination::Bayesian => problem.theta_spec.clone(),
    };
    let initial = params
        .initial
        .clone()
        .unwrap_or(Initial::Known(problem.initial_state));
    let inference = InferenceProblem::new(
        mdp,
        problem.observed_state,
        &initial,
        params.horizon.unwrap_or(problem.horizon),
        params.temperature,
        match params.prior {
            PriorFamily::Gaussian => Prior::Gaussian {
                mean,
                std: params.prior_std,
            },
            PriorFamily::Laplace => Prior::Laplace {
                mean,
                scale: params.prior_std,
            },
            PriorFamily::None => Prior::None,
        },
    )?;
    GradientAscent::new(params.ascent)?.run(&inference, |_, _| {})
}

/// The robot's reward for a method.
///
/// # Errors
/// RLSP's inference errors and bad weights.
pub fn robot_reward(
    problem: &Problem,
    method: &Method,
    params: &EvaluationParams,
) -> Result<RobotReward> {
    params.check()?;
    let mdp = problem.mdp();
    let n = mdp.n_states();
    let h = params.horizon_states;
    let stationary = |theta: &[f64], extra: Option<Vec<f64>>| -> Result<Vec<f64>> {
        let mut r = mdp.reward(theta)?;
        if let Some(e) = extra {
            r.iter_mut().zip(e).for_each(|(r, e)| *r -= e);
        }
        Ok(r.repeat(h))
    };
    let spec = problem.theta_spec.clone();
    let reward = match method {
        Method::Spec => RobotReward {
            per_step: stationary(&spec, None)?,
            theta: spec,
            inference: None,
        },
        Method::Deviation { weight } => {
            let w = finite("deviation weight", *weight)?;
            let dev = feature_deviation(mdp, problem.observed_state);
            RobotReward {
                per_step: stationary(&spec, Some(dev.iter().map(|d| w * d).collect()))?,
                theta: spec,
                inference: None,
            }
        }
        Method::Reachability { weight } => {
            let w = finite("reachability weight", *weight)?;
            let r = mdp.reward(&spec)?;
            let penalty = relative_reachability(mdp, problem.observed_state, h);
            let per_step = penalty
                .iter()
                .enumerate()
                .map(|(i, p)| r[i % n] - w * p)
                .collect();
            RobotReward {
                per_step,
                theta: spec,
                inference: None,
            }
        }
        Method::Rlsp(rp) => {
            let result = infer(problem, rp)?;
            let theta = match rp.combination {
                Combination::Additive { weight } => {
                    let w = finite("combination weight", weight)?;
                    spec.iter()
                        .zip(&result.theta)
                        .map(|(s, a)| s + w * a)
                        .collect()
                }
                Combination::Bayesian => result.theta.clone(),
            };
            RobotReward {
                per_step: stationary(&theta, None)?,
                theta,
                inference: Some(result),
            }
        }
    };
    if let Some(&r) = reward.per_step.iter().find(|r| !r.is_finite()) {
        return Err(RlspError::NonFinite {
            what: "the robot's reward (a weight is too large)",
            value: r,
        });
    }
    Ok(reward)
}

/// Plans with `per_step` over the robot's horizon and returns the policy and
/// its true return (living reward included).
fn plan_and_score(
    mdp: &TabularMdp,
    per_step: &[f64],
    true_reward: &[f64],
    start: usize,
    params: &EvaluationParams,
) -> Result<(Policy, f64)> {
    // The last step's reward is the horizon-th row of [t, s].
    let policy = value_iteration(
        mdp,
        Reward::PerStep(per_step),
        params.actions(),
        params.temperature,
    )?;
    let achieved = evaluate_policy(mdp, &policy, true_reward, start)?;
    Ok((
        policy,
        achieved + params.living_reward * params.horizon_states as f64,
    ))
}

/// Scores a method on a problem by the protocol of PAPER.md section 6.
///
/// # Errors
/// Bad parameters, and RLSP's inference errors.
///
/// # Examples
/// ```
/// use rlsp::evaluation::{evaluate, EvaluationParams, Method};
/// let p = rlsp::Problem::by_name("room/default").unwrap();
/// let e = evaluate(&p, &Method::Spec, &EvaluationParams::default()).unwrap();
/// assert!(e.score < 0.5); // the specified reward walks through the vase
/// ```
pub fn evaluate(
    problem: &Problem,
    method: &Method,
    params: &EvaluationParams,
) -> Result<Evaluation> {
    let reward = robot_reward(problem, method, params)?;
    let mdp = problem.mdp();
    let true_reward = mdp.reward(&problem.theta_true)?;
    let start = problem.observed_state;
    let (policy, achieved) = plan_and_score(mdp, &reward.per_step, &true_reward, start, params)?;
    let (_, best) = plan_and_score(
        mdp,
        &true_reward.repeat(params.horizon_states),
        &true_reward,
        start,
        params,
    )?;
    Ok(Evaluation {
        method: method.name(),
        reward,
        policy,
        achieved,
        best,
        score: achieved / best,
    })
}
