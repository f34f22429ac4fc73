//! The robot's plans as outcomes a reward can score: each plan's expected
//! feature counts phi = sum_t E[f(s_t)] over the robot's horizon, so that
//! its return under any linear reward theta is theta . phi (docs/model.md
//! section 13). The cautious robot and the questions to Alice both compare
//! a few plans under many posterior draws this way.

use super::EvaluationParams;
use crate::error::{CoreError, Result};
use crate::planning::{
    optimal_return, rollout_seeded, state_visits, value_iteration, Policy, Reward, StartLayers,
};
use crate::problems::Problem;

/// One plan of the robot and what it leads to.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The reward parameters the plan was made for.
    pub theta: Vec<f64>,
    /// Its expected feature counts over the robot's horizon, `[F]`.
    pub features: Vec<f64>,
    /// The plan itself.
    pub policy: Policy,
    /// One trajectory of it (seed 0), s_0 first: what a person is shown.
    pub trajectory: Vec<usize>,
}

impl Outcome {
    /// Its return under `theta` (living reward excluded).
    pub(crate) fn value(&self, theta: &[f64]) -> f64 {
        self.features.iter().zip(theta).map(|(f, t)| f * t).sum()
    }

    /// Whether another outcome has the same feature counts (within 1e-9
    /// relative): the same to every linear reward.
    pub(crate) fn same_as(&self, other: &Outcome) -> bool {
        self.features
            .iter()
            .zip(&other.features)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0))
    }
}

/// Plans the robot's way from s_0 over its horizon, and values the best
/// plan for a reward without building it.
#[derive(Clone, Debug)]
pub struct Planner<'p> {
    problem: &'p Problem,
    evaluation: EvaluationParams,
    layers: StartLayers,
}

impl<'p> Planner<'p> {
    /// The planner for `problem` under the robot's `evaluation` settings.
    ///
    /// # Errors
    /// Bad evaluation settings or a horizon too large to plan over.
    pub fn new(problem: &'p Problem, evaluation: &EvaluationParams) -> Result<Self> {
        evaluation.check()?;
        evaluation.check_size(problem.mdp())?;
        let layers = StartLayers::new(problem.mdp(), problem.observed_state, evaluation.actions())?;
        Ok(Self {
            problem,
            evaluation: *evaluation,
            layers,
        })
    }

    /// The problem planned on.
    pub(crate) fn problem(&self) -> &'p Problem {
        self.problem
    }

    /// The robot's plan for `theta` at its temperature, with its outcome.
    ///
    /// # Errors
    /// A theta of the wrong length or one whose values overflow.
    pub fn plan(&self, theta: &[f64]) -> Result<Outcome> {
        let mdp = self.problem.mdp();
        let reward = mdp.reward(theta)?;
        let policy = value_iteration(
            mdp,
            Reward::Stationary(&reward),
            self.evaluation.actions(),
            self.evaluation.temperature,
        )?;
        let start = self.problem.observed_state;
        let visits = state_visits(mdp, &policy, start)?;
        let mut features = vec![0.0; mdp.n_features()];
        for (s, &v) in visits.iter().enumerate() {
            if v != 0.0 {
                mdp.features().add_row_scaled(s, v, &mut features);
            }
        }
        let trajectory = rollout_seeded(mdp, &policy, start, 0)?.states;
        Ok(Outcome {
            theta: theta.to_vec(),
            features,
            policy,
            trajectory,
        })
    }

    /// The return of the best hard plan for `theta` (living reward
    /// excluded), by value iteration on the states reachable from s_0.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub(crate) fn best_value(&self, theta: &[f64]) -> Result<f64> {
        let reward = self.problem.mdp().reward(theta)?;
        Ok(optimal_return(self.problem.mdp(), &reward, &self.layers)?)
    }

    /// The distinct plans for `thetas` (row-major `[k, F]`), in order: a
    /// plan with the same outcome as an earlier one is dropped.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub(crate) fn distinct_plans(&self, thetas: &[Vec<f64>]) -> Result<Vec<Outcome>> {
        use rayon::prelude::*;
        let scope = crate::memory::Scope::current();
        let plans: Vec<Outcome> = thetas
            .par_iter()
            .map(|t| scope.run(|| self.plan(t)))
            .collect::<Result<_>>()?;
        let mut distinct: Vec<Outcome> = Vec::new();
        for p in plans {
            if !distinct.iter().any(|d| d.same_as(&p)) {
                distinct.push(p);
            }
        }
        Ok(distinct)
    }
}

/// `k` of the `n` rows of `weights` by systematic resampling (offset one
/// half): rows in proportion to their weight, deterministic, in row order.
pub(crate) fn systematic(weights: &[f64], k: usize) -> Vec<usize> {
    let total: f64 = weights.iter().sum();
    let mut out = Vec::with_capacity(k);
    let (mut i, mut cumulative) = (0, weights.first().copied().unwrap_or(0.0) / total);
    for j in 0..k {
        let u = (j as f64 + 0.5) / k as f64;
        while cumulative < u && i + 1 < weights.len() {
            i += 1;
            cumulative += weights[i] / total;
        }
        out.push(i);
    }
    out
}

/// offset + scale * theta for each row of `draws` (`[n, F]`, F = the
/// offset's length): posterior draws of theta_Alice as the robot's reward
/// parameters ([`super::Combination::as_affine`]).
pub(crate) fn person_draws(draws: &[f64], offset: &[f64], scale: f64) -> Vec<f64> {
    draws
        .chunks_exact(offset.len())
        .flat_map(|t| t.iter().zip(offset).map(move |(t, o)| o + scale * t))
        .collect()
}

/// Checks a row-major `[n, F]` table of draws.
pub(crate) fn check_draws(draws: &[f64], n_features: usize) -> Result<usize> {
    if draws.is_empty() || !draws.len().is_multiple_of(n_features) {
        return Err(CoreError::OutOfRange {
            what: "number of posterior draws' entries",
            bound: format!("a positive multiple of the {n_features} features"),
            value: draws.len() as f64,
        }
        .into());
    }
    if let Some(&v) = draws.iter().find(|v| !v.is_finite()) {
        return Err(CoreError::NonFinite {
            what: "a posterior draw",
            value: v,
        }
        .into());
    }
    Ok(draws.len() / n_features)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::evaluate_policy;

    #[test]
    fn an_outcome_scores_a_reward_as_evaluating_its_plan_does() {
        for name in ["room/default", "apples/default", "train/default"] {
            let p = Problem::by_name(name).unwrap();
            let planner = Planner::new(&p, &EvaluationParams::default()).unwrap();
            let o = planner.plan(&p.theta_spec).unwrap();
            let other = p.true_theta().unwrap();
            let reward = p.mdp().reward(other).unwrap();
            let direct = evaluate_policy(p.mdp(), &o.policy, &reward, p.observed_state).unwrap();
            assert!((o.value(other) - direct).abs() < 1e-9 * direct.abs().max(1.0));
            // The best plan for theta_true is worth best_value under it.
            let best = planner.plan(other).unwrap();
            let v = planner.best_value(other).unwrap();
            assert!(
                (best.value(other) - v).abs() < 1e-9 * v.abs().max(1.0),
                "{name}"
            );
        }
    }

    #[test]
    fn systematic_resampling_follows_the_weights() {
        assert_eq!(systematic(&[1.0, 1.0, 1.0, 1.0], 4), vec![0, 1, 2, 3]);
        assert_eq!(systematic(&[0.0, 1.0, 0.0, 3.0], 4), vec![1, 3, 3, 3]);
        assert_eq!(systematic(&[2.0], 3), vec![0, 0, 0]);
    }
}
