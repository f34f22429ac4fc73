//! The evaluation protocol (docs/model.md section 6) and the methods compared in
//! Table 1 (section 5).

use crate::error::{invalid, CoreError, Result};
use crate::mdp::TabularMdp;
use crate::planning::{evaluate_policy, planned_return, value_iteration, Policy, Reward};
use crate::problems::Problem;
use crate::Opt;

mod conflicts;
mod horizon;
mod joint;
mod method;
pub mod plans;
mod reward;
pub(crate) mod risk;

pub use crate::inference::{laplace_log_evidence, PriorFamily};
pub use conflicts::{
    conflicts, posterior_draws, ConflictParams, ConflictReport, FeatureConflict, PlanCheck,
    Verdict, LAPLACE_DRAWS,
};
pub use horizon::{choose_horizon, horizon_search_limit, HorizonChoice};
pub use joint::{
    evaluate_joint, frame_draws, infer_joint, is_joint, joint_posterior, JointEvaluation,
    JointOutcome,
};

pub use method::{
    AupParams, Combination, Inference, InferenceOutcome, Method, RlspParams, TaskPriorFamily,
    AUP_WEIGHT, DEVIATION_WEIGHT, JOINT_STEPS, METHOD_NAMES, REACHABILITY_WEIGHT, TASK_PRIOR_STD,
};
pub use plans::{Outcome, Planner};
#[cfg(test)]
pub(crate) use reward::infer_with_answers;
pub(crate) use reward::robot_reward;
pub use reward::{infer, infer_warm, posterior, RobotReward};
pub use risk::{cautious_plan, CautiousChoice, Risk, RISK_PLAN_DRAWS};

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
    /// A memory budget in bytes for this evaluation's tables (the
    /// inference, the impact penalties, the policies); `None` (the
    /// default) keeps the budget in force (`rlsp::memory`).
    pub max_memory: Option<u64>,
}

/// The robot temperatures of the paper's soft evaluation (Appendix D).
pub const SOFT_TEMPERATURES: [f64; 6] = [0.0, 0.1, 0.5, 1.0, 5.0, 10.0];

impl Default for EvaluationParams {
    fn default() -> Self {
        Self {
            horizon_states: 20,
            living_reward: 1.0,
            temperature: 0.0,
            max_memory: None,
        }
    }
}

impl EvaluationParams {
    fn check(&self) -> Result<()> {
        if self.horizon_states == 0 {
            return Err(invalid(Opt::RobotHorizon, "at least 1 state", 0).into());
        }
        if let Some(bytes) = self.max_memory {
            crate::memory::check_budget(bytes)?;
        }
        if !self.living_reward.is_finite() {
            return Err(invalid(Opt::LivingReward, "finite", self.living_reward).into());
        }
        let t = self.temperature;
        if !(t == 0.0 || (t > 0.0 && t.is_finite() && (1.0 / t).is_finite())) {
            let expected = "0 (hard) or positive and finite (at least 1e-300)";
            return Err(invalid(Opt::RobotTemperature, expected, t).into());
        }
        Ok(())
    }

    /// Refuses a robot horizon whose tables do not fit: the policy's
    /// H x S x A entries past [`crate::planning::MAX_POLICY_ENTRIES`] (the
    /// planner's own limit, checked here before the reward table of
    /// H x S numbers is built), and that table against the memory budget.
    fn check_size(&self, mdp: &TabularMdp) -> Result<()> {
        // In states, as the robot's horizon is given (actions + 1).
        // The planner's longest horizon: its policy within MAX_POLICY_ENTRIES.
        let fits = crate::planning::MAX_POLICY_ENTRIES / (mdp.n_states() * mdp.n_actions());
        let most = fits.min(crate::planning::MAX_HORIZON) + 1;
        if self.horizon_states > most {
            let expected = format!(
                "at most {most} states on {} states x {} actions (the robot's policy keeps H x S x A numbers)",
                mdp.n_states(),
                mdp.n_actions()
            );
            return Err(invalid(Opt::RobotHorizon, expected, self.horizon_states).into());
        }
        crate::memory::check(
            &format!(
                "the robot's reward over {} states on {} states",
                self.horizon_states,
                mdp.n_states()
            ),
            8 * self.horizon_states as u128 * mdp.n_states() as u128,
            "use a shorter robot horizon",
        )?;
        Ok(())
    }

    fn actions(&self) -> usize {
        self.horizon_states - 1
    }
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
    /// The cautious robot's choice (RLSP with a risk other than the mean);
    /// `reward` is then the reward of the draw whose plan it chose.
    pub cautious: Option<CautiousChoice>,
}

/// Plans with `reward` over the robot's horizon and returns the policy and
/// its true return (living reward included).
fn plan_and_score(
    mdp: &TabularMdp,
    reward: Reward<'_>,
    true_reward: &[f64],
    start: usize,
    params: &EvaluationParams,
) -> Result<(Policy, f64)> {
    let policy = value_iteration(mdp, reward, params.actions(), params.temperature)?;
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
    crate::memory::with_max_memory(params.max_memory, || {
        // What scoring needs is checked before the inference it would follow.
        params.check()?;
        problem.true_theta()?;
        let reward = robot_reward(problem, method, params)?;
        score(problem, method, reward, params)
    })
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
    crate::memory::with_max_memory(params.max_memory, || {
        for &t in temperatures {
            with(t).check()?;
        }
        problem.true_theta()?;
        let reward = robot_reward(problem, method, params)?;
        temperatures
            .iter()
            .map(|&t| score(problem, method, reward.clone(), &with(t)))
            .collect()
    })
}

/// Plans with a chosen reward (or, for a cautious RLSP robot, chooses its
/// plan against the posterior draws) and scores the policy against the one
/// planned with theta_true at the same temperature.
fn score(
    problem: &Problem,
    method: &Method,
    reward: RobotReward,
    params: &EvaluationParams,
) -> Result<Evaluation> {
    let name = method.name();
    params.check()?;
    let mdp = problem.mdp();
    let true_reward = mdp.reward(problem.true_theta()?)?;
    let start = problem.observed_state;
    // The last step's reward is the horizon-th row of [t, s].
    let robot = match &reward.per_action {
        None => Reward::PerStep(&reward.per_step),
        Some(per_action) => Reward::WithActions {
            per_step: &reward.per_step,
            per_action,
        },
    };
    let (policy, achieved, cautious) = match cautious_choice(problem, method, &reward, params)? {
        None => {
            let (policy, achieved) = plan_and_score(mdp, robot, &true_reward, start, params)?;
            (policy, achieved, None)
        }
        Some(choice) => {
            let policy = choice.outcome.policy.clone();
            let achieved = evaluate_policy(mdp, &policy, &true_reward, start)?
                + params.living_reward * params.horizon_states as f64;
            (policy, achieved, Some(choice))
        }
    };
    // The reference policy is only scored, so it is planned and evaluated
    // step by step and never stored.
    let best = planned_return(
        mdp,
        Reward::Stationary(&true_reward),
        params.actions(),
        params.temperature,
        &true_reward,
        start,
    )? + params.living_reward * params.horizon_states as f64;
    if best.is_nan() || best <= 0.0 {
        return Err(CoreError::OutOfRange {
            what: "the true return of the policy planned with theta_true (the score is achieved / best, meaningful only when best > 0; raise the living reward)",
            bound: "positive".into(),
            value: best,
        }.into());
    }
    // The cautious robot follows the plan for one posterior draw's reward:
    // that is the reward it is reported to plan with.
    let reward = match &cautious {
        None => reward,
        Some(choice) => RobotReward {
            theta: choice.outcome.theta.clone(),
            per_step: mdp
                .reward(&choice.outcome.theta)?
                .repeat(params.horizon_states),
            per_action: None,
            inference: reward.inference,
        },
    };
    Ok(Evaluation {
        method: name,
        reward,
        policy,
        achieved,
        best,
        score: achieved / best,
        cautious,
    })
}

/// The cautious robot's choice when the method is RLSP with a risk other
/// than the mean, from its inference's posterior draws.
fn cautious_choice(
    problem: &Problem,
    method: &Method,
    reward: &RobotReward,
    params: &EvaluationParams,
) -> Result<Option<CautiousChoice>> {
    let Method::Rlsp(rp) = method else {
        return Ok(None);
    };
    if rp.risk == Risk::Mean {
        return Ok(None);
    }
    let Some(outcome) = reward.inference.as_ref() else {
        // The frame combination's reward comes from the joint posterior.
        return Err(crate::error::invalid(
            crate::Opt::Risk,
            "mean with the frame combination (the cautious robot reads one observation's posterior)",
            rp.risk.name(),
        ).into());
    };
    let draws = posterior_draws(outcome, LAPLACE_DRAWS, 0).ok_or_else(|| {
        crate::error::not_applicable(
            crate::Opt::Risk,
            crate::Opt::Inference,
            "gradient",
            "an inference with posterior draws (nuts, laplace or sampling)",
        )
    })?;
    let (offset, scale) = rp.combination.as_affine(&problem.theta_spec);
    let person = plans::person_draws(&draws, &offset, scale);
    let planner = Planner::new(problem, params)?;
    cautious_plan(&planner, &person, rp.risk).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_evaluation_keeps_to_its_own_memory_budget() {
        let p = Problem::by_name("room/grid-16-3").unwrap();
        let small = EvaluationParams {
            max_memory: Some(1 << 10),
            ..EvaluationParams::default()
        };
        for method in [Method::Spec, Method::table1()[3].clone()] {
            let err = evaluate(&p, &method, &small).unwrap_err();
            assert!(
                matches!(err, crate::RlspError::Core(CoreError::MemoryBudget { .. })),
                "{err}"
            );
            assert!(
                err.to_string().contains("1.00 KB (the memory budget)"),
                "{err}"
            );
            let err = evaluate_temperatures(&p, &method, &small, &[0.0, 1.0]).unwrap_err();
            assert!(
                matches!(err, crate::RlspError::Core(CoreError::MemoryBudget { .. })),
                "{err}"
            );
        }
        // The budget ends with the call, and a large one changes nothing.
        let large = EvaluationParams {
            max_memory: Some(1 << 40),
            ..EvaluationParams::default()
        };
        let (a, b) = (
            evaluate(&p, &Method::Spec, &large).unwrap(),
            evaluate(&p, &Method::Spec, &EvaluationParams::default()).unwrap(),
        );
        assert_eq!(a.score, b.score);
    }
}
