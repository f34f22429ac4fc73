//! Returns at one start state when many rewards are scored against few
//! plans (the conflict report's plan check): the optimal return by hard
//! value iteration alone, and a plan's expected state visits, whose dot
//! product with any reward is the plan's return under it.

use super::{backup_step, check_inputs, Policy, Reward};
use crate::error::Result;
use crate::mdp::TabularMdp;

/// max over policies of E[sum_{t=0..=H} reward(s_t) | s_0 = start]: V_0 of
/// hard value iteration at `start`, one backward pass keeping two value
/// vectors. Within rounding it is the return of the plan
/// [`super::value_iteration`] makes at temperature 0, evaluated under the
/// same reward ([`super::planned_return`]), at about a third of the work
/// (no evaluation pass, no policy).
///
/// # Errors
/// As [`super::value_iteration`], and a start that is not a state.
pub fn optimal_return(
    mdp: &TabularMdp,
    reward: &[f64],
    horizon: usize,
    start: usize,
) -> Result<f64> {
    let stationary = Reward::Stationary(reward);
    check_inputs(mdp, &stationary, horizon, 0.0)?;
    mdp.check_state("start state", start)?;
    let mut log_step = vec![f64::NEG_INFINITY; mdp.n_states() * mdp.n_actions()];
    let mut values = reward.to_vec();
    let mut next = vec![0.0; mdp.n_states()];
    let mut scratch = Vec::new();
    for _ in 0..horizon {
        backup_step(
            mdp,
            (&stationary, reward),
            &values,
            0.0,
            &mut log_step,
            &mut next,
            &mut scratch,
        )?;
        std::mem::swap(&mut values, &mut next);
    }
    Ok(values[start])
}

/// sum_{t=0..=H} P(s_t = s | s_0 = start) under `policy`, `[S]`: the
/// expected visits of each state. For any reward r, visits . r is
/// [`super::evaluate_policy`]`(policy, r, start)` within rounding, so a
/// plan is scored against many rewards by one O(|S|) product each.
///
/// # Errors
/// A start that is not a state, or a policy of another MDP's size.
pub fn state_visits(mdp: &TabularMdp, policy: &Policy, start: usize) -> Result<Vec<f64>> {
    mdp.check_state("start state", start)?;
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    if policy.n_states() != n || policy.n_actions() != na {
        return Err(crate::error::RlspError::MalformedMdp(format!(
            "the policy is for {} states and {} actions, the MDP has {n} and {na}",
            policy.n_states(),
            policy.n_actions()
        )));
    }
    let mut here = vec![0.0; n];
    here[start] = 1.0;
    let mut visits = here.clone();
    let mut next = vec![0.0; n];
    for t in 0..policy.horizon() {
        next.fill(0.0);
        for (s, &d) in here.iter().enumerate() {
            if d == 0.0 {
                continue;
            }
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                if p > 0.0 {
                    for (s2, q) in mdp.successors_of_pair(s * na + a).iter() {
                        next[s2] += d * p * q;
                    }
                }
            }
        }
        std::mem::swap(&mut here, &mut next);
        for (v, &d) in visits.iter_mut().zip(&here) {
            *v += d;
        }
    }
    Ok(visits)
}

#[cfg(test)]
mod tests {
    use super::{optimal_return, state_visits};
    use crate::planning::{evaluate_policy, planned_return, value_iteration, Reward};
    use crate::testing::random_mdp;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2019),
            ..ProptestConfig::default()
        })]

        #[test]
        fn the_optimal_return_is_the_hard_plans_and_visits_score_any_reward(
            seed in 0u64..1000, n in 2usize..40, na in 1usize..5, k in 1usize..4, h in 0usize..12,
            temperature in prop::sample::select(vec![0.0, 0.5]),
        ) {
            let mdp = random_mdp(seed, n, na, 3, k);
            let r = mdp.reward(&[0.7, -1.3, 0.4]).unwrap();
            let start = seed as usize % n;
            let planned = planned_return(&mdp, Reward::Stationary(&r), h, 0.0, &r, start).unwrap();
            let optimal = optimal_return(&mdp, &r, h, start).unwrap();
            prop_assert!((planned - optimal).abs() <= 1e-9 * planned.abs().max(1.0), "{planned} vs {optimal}");
            // Any plan (hard or soft), scored against another reward.
            let policy = value_iteration(&mdp, Reward::Stationary(&r), h, temperature).unwrap();
            let other = mdp.reward(&[-0.2, 0.9, 1.1]).unwrap();
            let visits = state_visits(&mdp, &policy, start).unwrap();
            let by_visits: f64 = visits.iter().zip(&other).map(|(v, x)| v * x).sum();
            let evaluated = evaluate_policy(&mdp, &policy, &other, start).unwrap();
            prop_assert!((by_visits - evaluated).abs() <= 1e-9 * evaluated.abs().max(1.0));
            prop_assert!((visits.iter().sum::<f64>() - (h + 1) as f64).abs() < 1e-9);
        }
    }
}
