//! Uncertain and conflicting preferences (docs/model.md section 11): per
//! feature, whether the posterior over theta_Alice agrees with theta_spec,
//! conflicts with it, adds a preference it lacks, or cannot tell; and what
//! that uncertainty does to the robot's plan.

use super::method::{Combination, InferenceOutcome};
use super::EvaluationParams;
use crate::error::{finite, CoreError, Result};
use crate::inference::quantile;
use crate::planning::{optimal_return, state_visits, value_iteration, Policy, Reward, StartLayers};
use crate::problems::Problem;
use rayon::prelude::*;

/// Settings of [`conflicts`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConflictParams {
    /// Probability a verdict needs, and the mass of each central interval
    /// (0.9); in (0.5, 1).
    pub confidence: f64,
    /// Most posterior draws the plan check replans for (100), evenly
    /// spaced through the draws: each costs one value iteration per feature.
    pub plan_samples: usize,
    /// How theta_Alice meets theta_spec in the robot's reward (additive,
    /// lambda = 1).
    pub combination: Combination,
    /// The robot's planning (the paper's: 20 states, hard).
    pub evaluation: EvaluationParams,
}

impl Default for ConflictParams {
    fn default() -> Self {
        Self {
            confidence: 0.9,
            plan_samples: 100,
            combination: Combination::Additive { weight: 1.0 },
            evaluation: EvaluationParams::default(),
        }
    }
}

/// What the posterior says about one feature against theta_spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// theta_spec,f != 0 and P(opposite sign) >= confidence.
    Conflict,
    /// theta_spec,f != 0 and P(same sign) >= confidence.
    Agrees,
    /// theta_spec,f = 0 and one sign has probability >= confidence: a
    /// preference the specification lacks.
    Learned,
    /// Neither.
    Uncertain,
}

impl Verdict {
    /// Its name in reports: `conflict`, `agrees`, `learned`, `uncertain`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Conflict => "conflict",
            Verdict::Agrees => "agrees",
            Verdict::Learned => "learned",
            Verdict::Uncertain => "uncertain",
        }
    }
}

/// One feature's row of a [`ConflictReport`].
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureConflict {
    /// The feature's name.
    pub feature: String,
    /// theta_spec,f.
    pub theta_spec: f64,
    /// Posterior mean of theta_Alice,f.
    pub mean: f64,
    /// Posterior sd.
    pub std: f64,
    /// Lower end of the central `confidence` interval.
    pub lower: f64,
    /// Upper end.
    pub upper: f64,
    /// P(sign theta_Alice,f = -sign theta_spec,f); `None` when theta_spec,f = 0.
    pub p_opposite: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
}

/// What the posterior's uncertainty does to the robot's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanCheck {
    /// Draws the check replanned for.
    pub samples: usize,
    /// Fraction of them under which the plan for theta_spec + mean
    /// theta_Alice stays optimal (its regret is within 1e-9 relative).
    pub stays_optimal: f64,
    /// Mean over them of V*(s_0) - V^plan(s_0) under each draw's reward
    /// (living reward excluded, it cancels).
    pub expected_regret: f64,
    /// Per feature, the expected regret when only that feature takes the
    /// draw's value and the others stay at the mean.
    pub regret_by_feature: Vec<f64>,
    /// The feature with the largest of those (the question to ask Alice);
    /// `None` if no feature's uncertainty changes the plan.
    pub most_plan_changing: Option<usize>,
}

/// The result of [`conflicts`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConflictReport {
    /// The confidence used.
    pub confidence: f64,
    /// One row per feature.
    pub features: Vec<FeatureConflict>,
    /// The plan section.
    pub plan: PlanCheck,
}

/// Draws taken from a Laplace approximation where a posterior's draws are
/// needed (as many as NUTS keeps by default: 4 chains of 1000).
pub const LAPLACE_DRAWS: usize = 4000;

/// Posterior draws of theta_Alice from an inference, row-major `[i, f]`:
/// the NUTS chains' or the random walk's kept draws, or `laplace_draws`
/// seeded draws from the Laplace Gaussian; `None` for gradient ascent.
pub fn posterior_draws(
    outcome: &InferenceOutcome,
    laplace_draws: usize,
    seed: u64,
) -> Option<Vec<f64>> {
    if let Some(n) = outcome.nuts() {
        return Some(n.values.to_vec());
    }
    if let Some(s) = outcome.samples() {
        return Some(s.values.to_vec());
    }
    outcome.laplace().map(|a| a.draws(laplace_draws, seed))
}

/// Verdicts per feature and the plan check, from posterior draws of
/// theta_Alice (row-major `[i, f]`).
///
/// # Errors
/// [`CoreError::OutOfRange`] for a confidence outside (0.5, 1), no draws,
/// draws whose length is not a multiple of the number of features, or a
/// zero `plan_samples`; planning errors.
pub fn conflicts(
    problem: &Problem,
    draws: &[f64],
    params: &ConflictParams,
) -> Result<ConflictReport> {
    let c = finite("confidence", params.confidence)?;
    if !(c > 0.5 && c < 1.0) {
        return Err(CoreError::OutOfRange {
            what: "confidence",
            bound: "strictly between 0.5 and 1".into(),
            value: c,
        }
        .into());
    }
    let mdp = problem.mdp();
    let d = mdp.n_features();
    if draws.is_empty() || !draws.len().is_multiple_of(d) {
        return Err(CoreError::OutOfRange {
            what: "number of posterior draws' entries",
            bound: format!("a positive multiple of the {d} features"),
            value: draws.len() as f64,
        }
        .into());
    }
    if params.plan_samples == 0 {
        return Err(CoreError::OutOfRange {
            what: "plan samples",
            bound: "at least 1".into(),
            value: 0.0,
        }
        .into());
    }
    let n = draws.len() / d;
    let features = (0..d)
        .map(|f| {
            let column: Vec<f64> = draws.iter().skip(f).step_by(d).copied().collect();
            feature_row(&mdp.feature_names()[f], problem.theta_spec[f], column, c)
        })
        .collect();
    let thinned: Vec<&[f64]> = (0..params.plan_samples.min(n))
        .map(|k| {
            let i = k * n / params.plan_samples.min(n);
            &draws[i * d..(i + 1) * d]
        })
        .collect();
    let mean: Vec<f64> = (0..d)
        .map(|f| draws.iter().skip(f).step_by(d).sum::<f64>() / n as f64)
        .collect();
    let plan = plan_check(problem, &mean, &thinned, params)?;
    Ok(ConflictReport {
        confidence: c,
        features,
        plan,
    })
}

/// One feature's summary and verdict from its draws.
fn feature_row(name: &str, spec: f64, mut column: Vec<f64>, c: f64) -> FeatureConflict {
    let n = column.len() as f64;
    let mean = column.iter().sum::<f64>() / n;
    let ss: f64 = column.iter().map(|x| (x - mean) * (x - mean)).sum();
    let std = if column.len() > 1 {
        (ss / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let positive = column.iter().filter(|&&x| x > 0.0).count() as f64 / n;
    let negative = column.iter().filter(|&&x| x < 0.0).count() as f64 / n;
    column.sort_by(f64::total_cmp);
    let (lower, upper) = (
        quantile(&column, (1.0 - c) / 2.0),
        quantile(&column, (1.0 + c) / 2.0),
    );
    let (p_opposite, verdict) = if spec == 0.0 {
        let v = if positive.max(negative) >= c {
            Verdict::Learned
        } else {
            Verdict::Uncertain
        };
        (None, v)
    } else {
        let (same, opposite) = if spec > 0.0 {
            (positive, negative)
        } else {
            (negative, positive)
        };
        let v = if opposite >= c {
            Verdict::Conflict
        } else if same >= c {
            Verdict::Agrees
        } else {
            Verdict::Uncertain
        };
        (Some(opposite), v)
    };
    FeatureConflict {
        feature: name.to_string(),
        theta_spec: spec,
        mean,
        std,
        lower,
        upper,
        p_opposite,
        verdict,
    }
}

/// The robot's hard plan for theta_Alice = `alice`.
fn plan(problem: &Problem, alice: &[f64], params: &ConflictParams) -> Result<Policy> {
    let theta = params.combination.combine(&problem.theta_spec, alice)?;
    let reward = problem.mdp().reward(&theta)?;
    let horizon = params.evaluation.horizon_states.saturating_sub(1);
    Ok(value_iteration(
        problem.mdp(),
        Reward::Stationary(&reward),
        horizon,
        0.0,
    )?)
}

/// Regret at s_0 of the plan whose expected state visits are `visits`
/// (`planning::state_visits`) under theta_Alice = `alice`.
fn regret(
    problem: &Problem,
    visits: &[f64],
    layers: &StartLayers,
    alice: &[f64],
    params: &ConflictParams,
) -> Result<f64> {
    let theta = params.combination.combine(&problem.theta_spec, alice)?;
    let reward = problem.mdp().reward(&theta)?;
    let mdp = problem.mdp();
    // Only V*(s_0) is needed: hard value iteration's value on the states
    // reachable from s_0, without a policy or its evaluation. The plan's
    // return is linear in the reward: its visits dotted with it (both
    // within rounding of evaluating the plans, which the tie threshold
    // below absorbs).
    let optimal = optimal_return(mdp, &reward, layers)?;
    let achieved: f64 = visits.iter().zip(&reward).map(|(v, r)| v * r).sum();
    // Ties between optimal plans leave rounding-level differences.
    let r = optimal - achieved;
    Ok(if r <= 1e-9 * optimal.abs().max(1.0) {
        0.0
    } else {
        r
    })
}

fn plan_check(
    problem: &Problem,
    mean: &[f64],
    draws: &[&[f64]],
    params: &ConflictParams,
) -> Result<PlanCheck> {
    let policy = plan(problem, mean, params)?;
    let layers = StartLayers::new(problem.mdp(), problem.observed_state, policy.horizon())?;
    let visits = state_visits(problem.mdp(), &policy, problem.observed_state)?;
    // In parallel over draws; collect keeps their order, and each sum runs
    // in that order, so the result does not depend on the thread count.
    // Every draw's regret, then each feature's alone: (F + 1) x draws.
    let task = crate::progress::Task::start(
        "plan check (regrets over posterior draws)",
        ((mean.len() + 1) * draws.len()) as u64,
    );
    let scope = crate::memory::Scope::current();
    let regrets: Vec<f64> = draws
        .par_iter()
        .map(|d| {
            let r = scope.run(|| regret(problem, &visits, &layers, d, params));
            task.advance(1);
            r
        })
        .collect::<Result<_>>()?;
    let n = draws.len() as f64;
    let mut regret_by_feature = Vec::with_capacity(mean.len());
    for f in 0..mean.len() {
        let alone: Vec<f64> = draws
            .par_iter()
            .map(|d| {
                let mut alice = mean.to_vec();
                alice[f] = d[f];
                let r = scope.run(|| regret(problem, &visits, &layers, &alice, params));
                task.advance(1);
                r
            })
            .collect::<Result<_>>()?;
        regret_by_feature.push(alone.iter().sum::<f64>() / n);
    }
    let most_plan_changing = regret_by_feature
        .iter()
        .enumerate()
        .filter(|(_, &r)| r > 0.0)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(f, _)| f);
    Ok(PlanCheck {
        samples: draws.len(),
        stays_optimal: regrets.iter().filter(|&&r| r == 0.0).count() as f64 / n,
        expected_regret: regrets.iter().sum::<f64>() / n,
        regret_by_feature,
        most_plan_changing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_follow_the_signs() {
        let c = 0.9;
        // 95 of 100 draws negative against a positive spec: conflict.
        let mostly_negative: Vec<f64> = (0..100).map(|i| if i < 95 { -1.0 } else { 1.0 }).collect();
        let r = feature_row("x", 1.0, mostly_negative.clone(), c);
        assert_eq!((r.verdict, r.p_opposite), (Verdict::Conflict, Some(0.95)));
        let r = feature_row("x", -2.0, mostly_negative.clone(), c);
        assert_eq!((r.verdict, r.p_opposite), (Verdict::Agrees, Some(0.05)));
        let r = feature_row("x", 0.0, mostly_negative, c);
        assert_eq!((r.verdict, r.p_opposite), (Verdict::Learned, None));
        let even: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { -1.0 } else { 1.0 })
            .collect();
        assert_eq!(
            feature_row("x", 0.0, even.clone(), c).verdict,
            Verdict::Uncertain
        );
        assert_eq!(feature_row("x", 1.0, even, c).verdict, Verdict::Uncertain);
    }

    #[test]
    fn confidence_must_lie_in_half_to_one() {
        let p = Problem::by_name("room/default").unwrap();
        let draws = vec![0.0; 4];
        for c in [0.5, 1.0, 0.2, f64::NAN] {
            let params = ConflictParams {
                confidence: c,
                ..Default::default()
            };
            assert!(conflicts(&p, &draws, &params).is_err(), "{c}");
        }
    }

    #[test]
    fn a_posterior_at_one_point_never_changes_the_plan() {
        let p = Problem::by_name("room/default").unwrap();
        let draws = [-1.0, 0.0, 0.0, 0.0].repeat(10);
        let r = conflicts(&p, &draws, &ConflictParams::default()).unwrap();
        assert_eq!(r.plan.stays_optimal, 1.0);
        assert_eq!(r.plan.expected_regret, 0.0);
        assert_eq!(r.plan.most_plan_changing, None);
        // broken_vases: spec 0, every draw -1: a preference learned.
        assert_eq!(r.features[0].verdict, Verdict::Learned);
        assert_eq!(r.features[0].p_opposite, None);
        // at_goal(0,1): spec 1, every draw exactly 0: neither sign.
        assert_eq!(r.features[2].verdict, Verdict::Uncertain);
        assert_eq!(r.features[2].p_opposite, Some(0.0));
    }
}
