//! The evaluation protocol (docs/model.md section 6) and the methods compared in
//! Table 1 (section 5).

use crate::error::{finite, Result, RlspError};
use crate::inference::{
    GradientAscent, GradientAscentParams, InferenceProblem, InferenceResult, Initial,
    MetropolisHastings, MetropolisHastingsParams, PosteriorSamples, Prior,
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
    /// The robot's planning temperature; 0 is hard value iteration (the
    /// paper's Table 1). A positive value is docs/model.md section 6's soft
    /// evaluation: both the method's policy and the reference policy for
    /// theta_true are soft at this temperature.
    pub temperature: f64,
}

/// The robot temperatures of the paper's soft evaluation (Appendix D).
pub const SOFT_TEMPERATURES: [f64; 6] = [0.0, 0.1, 0.5, 1.0, 5.0, 10.0];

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
        finite("robot temperature", self.temperature)?;
        if self.temperature < 0.0
            || (self.temperature > 0.0 && !(1.0 / self.temperature).is_finite())
        {
            return Err(RlspError::OutOfRange {
                what: "robot temperature",
                bound: "0 (hard) or positive (and at least 1e-300)".into(),
                value: self.temperature,
            });
        }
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
    /// RLSP's answer itself (the posterior mode or mean, as [`Inference`]
    /// chooses) with the prior centred at theta_spec.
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

/// How RLSP turns the posterior over theta_Alice into one theta.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inference {
    /// The posterior mode, by gradient ascent (the paper's Table 1).
    GradientAscent(GradientAscentParams),
    /// The posterior mean of a Metropolis-Hastings chain (docs/model.md section 4,
    /// the paper's Appendix C).
    Sampling(MetropolisHastingsParams),
}

impl Default for Inference {
    fn default() -> Self {
        Inference::GradientAscent(GradientAscentParams::default())
    }
}

/// What RLSP's inference produced.
#[derive(Clone, Debug, PartialEq)]
pub struct InferenceOutcome {
    /// theta_Alice: the final theta of gradient ascent, or the posterior mean
    /// of the kept samples.
    pub theta: Vec<f64>,
    /// The gradient-ascent run, if that was the method.
    pub ascent: Option<InferenceResult>,
    /// The posterior samples, if sampling was the method.
    pub samples: Option<PosteriorSamples>,
}

/// Settings of the RLSP method.
#[derive(Clone, Debug, PartialEq)]
pub struct RlspParams {
    /// Alice's start distribution; `None` means the problem's own.
    pub initial: Option<Initial>,
    /// Alice's horizon; `None` means the problem's own.
    pub horizon: Option<usize>,
    /// Alice's temperature; `None` means the problem's own (1 for the
    /// paper's problems).
    pub temperature: Option<f64>,
    /// Prior family (Gaussian).
    pub prior: PriorFamily,
    /// Standard deviation of the Gaussian prior, or the Laplace scale (0.5).
    pub prior_std: f64,
    /// How to combine (additive, lambda = 1).
    pub combination: Combination,
    /// Gradient ascent (the paper's defaults) or sampling.
    pub inference: Inference,
}

impl Default for RlspParams {
    fn default() -> Self {
        Self {
            initial: None,
            horizon: None,
            temperature: None,
            prior: PriorFamily::Gaussian,
            prior_std: 0.5,
            combination: Combination::Additive { weight: 1.0 },
            inference: Inference::default(),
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

/// The deviation penalty's default weight (the paper's Table 1).
pub const DEVIATION_WEIGHT: f64 = 0.5;

/// The relative-reachability penalty's default weight (the paper's Table 1).
pub const REACHABILITY_WEIGHT: f64 = 1.0;

impl Method {
    /// The four methods of Table 1 with the paper's settings.
    pub fn table1() -> [Method; 4] {
        [
            Method::Spec,
            Method::Deviation {
                weight: DEVIATION_WEIGHT,
            },
            Method::Reachability {
                weight: REACHABILITY_WEIGHT,
            },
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
    pub inference: Option<InferenceOutcome>,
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

/// Runs RLSP on a problem: infers theta_Alice by gradient ascent or
/// sampling, as `params.inference` says.
///
/// # Errors
/// Any inference error (an unreachable observed state, bad parameters).
pub fn infer(problem: &Problem, params: &RlspParams) -> Result<InferenceOutcome> {
    let inference = posterior(problem, params)?;
    Ok(match params.inference {
        Inference::GradientAscent(a) => {
            let run = GradientAscent::new(a)?.run(&inference, |_, _| {})?;
            InferenceOutcome {
                theta: run.theta.clone(),
                ascent: Some(run),
                samples: None,
            }
        }
        Inference::Sampling(m) => {
            let samples = MetropolisHastings::new(m)?.run(&inference, |_| {})?;
            InferenceOutcome {
                theta: samples.mean(),
                ascent: None,
                samples: Some(samples),
            }
        }
    })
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
        Combination::Additive { .. } => vec![0.0; n_features],
        Combination::Bayesian => problem.theta_spec.clone(),
    };
    let initial = params.initial.as_ref().unwrap_or(&problem.start);
    InferenceProblem::new(
        mdp,
        problem.observed_state,
        initial,
        params.horizon.unwrap_or(problem.horizon),
        params.temperature.unwrap_or(problem.temperature),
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
    )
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
            let penalty = relative_reachability(mdp, problem.observed_state, h)?;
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
            let alice = result.theta.clone();
            let theta = match rp.combination {
                Combination::Additive { weight } => {
                    let w = finite("combination weight", weight)?;
                    spec.iter().zip(&alice).map(|(s, a)| s + w * a).collect()
                }
                Combination::Bayesian => alice,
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

/// Scores a method on a problem by the protocol of docs/model.md section 6.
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
    // What scoring needs is checked before the inference it would follow.
    params.check()?;
    problem.true_theta()?;
    let reward = robot_reward(problem, method, params)?;
    score(problem, method.name(), reward, params)
}

/// Scores one method at several robot temperatures (the soft evaluation of
/// docs/model.md section 6), choosing the robot's reward once: RLSP's inference
/// runs once, not once per temperature. `params.temperature` is replaced by
/// each of `temperatures` in turn (see [`SOFT_TEMPERATURES`]).
///
/// # Errors
/// As [`evaluate`], and a negative or non-finite temperature.
///
/// # Examples
/// ```
/// use rlsp::evaluation::{evaluate_temperatures, EvaluationParams, Method, SOFT_TEMPERATURES};
/// let p = rlsp::Problem::by_name("room/default").unwrap();
/// let params = EvaluationParams::default();
/// let e = evaluate_temperatures(&p, &Method::Spec, &params, &SOFT_TEMPERATURES).unwrap();
/// assert_eq!(e.len(), 6);
/// assert!((e[0].score - 0.486).abs() < 0.005); // temperature 0 is Table 1's score
/// ```
pub fn evaluate_temperatures(
    problem: &Problem,
    method: &Method,
    params: &EvaluationParams,
    temperatures: &[f64],
) -> Result<Vec<Evaluation>> {
    let with = |temperature: f64| EvaluationParams {
        temperature,
        ..*params
    };
    for &t in temperatures {
        with(t).check()?;
    }
    problem.true_theta()?;
    let reward = robot_reward(problem, method, params)?;
    temperatures
        .iter()
        .map(|&t| score(problem, method.name(), reward.clone(), &with(t)))
        .collect()
}

/// Plans with a chosen reward and scores the policy against the one planned
/// with theta_true at the same temperature.
fn score(
    problem: &Problem,
    method: &'static str,
    reward: RobotReward,
    params: &EvaluationParams,
) -> Result<Evaluation> {
    params.check()?;
    let mdp = problem.mdp();
    let true_reward = mdp.reward(problem.true_theta()?)?;
    let start = problem.observed_state;
    let (policy, achieved) = plan_and_score(mdp, &reward.per_step, &true_reward, start, params)?;
    let (_, best) = plan_and_score(
        mdp,
        &true_reward.repeat(params.horizon_states),
        &true_reward,
        start,
        params,
    )?;
    if best.is_nan() || best <= 0.0 {
        return Err(RlspError::OutOfRange {
            what: "the true return of the policy planned with theta_true (the score is achieved / best, meaningful only when best > 0; raise the living reward)",
            bound: "positive".into(),
            value: best,
        });
    }
    Ok(Evaluation {
        method,
        reward,
        policy,
        achieved,
        best,
        score: achieved / best,
    })
}
