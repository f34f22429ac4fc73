//! The return of a planned policy without storing the policy: value
//! iteration and policy evaluation both run backward in time, so each step
//! of the policy is evaluated as soon as it is planned and then dropped.

use super::{backup_step, check_inputs, evaluation_step, soft_probability, Reward};
use crate::error::Result;
use crate::mdp::TabularMdp;

/// E[sum_{t=0..=H} true_reward(s_t) | s_0 = start] for the policy
/// [`super::value_iteration`] plans for `reward`: the same number as
/// [`super::evaluate_policy`] on that policy (the same steps in the same
/// order), in O(|S| |A|) memory instead of the policy's H |S| |A|.
///
/// # Errors
/// As [`super::value_iteration`] and [`super::evaluate_policy`].
///
pub fn planned_return(
    mdp: &TabularMdp,
    reward: Reward<'_>,
    horizon: usize,
    temperature: f64,
    true_reward: &[f64],
    start: usize,
) -> Result<f64> {
    check_inputs(mdp, &reward, horizon, temperature)?;
    mdp.check_state("start state", start)?;
    let (n_states, n_actions) = (mdp.n_states(), mdp.n_actions());
    Reward::Stationary(true_reward).check(n_states, n_actions, horizon)?;
    let mut step = vec![0.0; n_states * n_actions];
    let mut probs = vec![0.0; n_states * n_actions];
    // Value iteration's V_{t+1} less its shift, exactly as it keeps them.
    let mut values = reward.at(horizon, n_states).to_vec();
    let mut next_values = vec![0.0; n_states];
    let mut evaluated = true_reward.to_vec();
    let mut evaluated_next = vec![0.0; n_states];
    let mut scratch = Vec::new();
    for t in (0..horizon).rev() {
        let r = reward.at(t, n_states);
        backup_step(
            mdp,
            (&reward, r),
            &values,
            temperature,
            &mut step,
            &mut next_values,
            &mut scratch,
        )?;
        // As `value_iteration` stores the step's policy.
        for (p, &entry) in probs.iter_mut().zip(&step) {
            *p = soft_probability(entry);
        }
        let row = |s: usize| &probs[s * n_actions..(s + 1) * n_actions];
        evaluation_step(
            mdp,
            row,
            true_reward,
            &evaluated,
            &mut evaluated_next,
            &mut scratch,
        );
        std::mem::swap(&mut evaluated, &mut evaluated_next);
        let min = next_values.iter().copied().fold(f64::INFINITY, f64::min);
        for (v, &n) in values.iter_mut().zip(&next_values) {
            *v = n - min;
        }
    }
    Ok(evaluated[start])
}

#[cfg(test)]
mod tests {
    //! The policy-free return is exactly the stored policy's, and hard
    //! policies stored as one action per step and state read as their
    //! one-hot rows.
    use super::planned_return;
    use crate::planning::{evaluate_policy, value_iteration, Reward};
    use crate::testing::random_mdp;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            // Fixed cases: every run tests the same ones.
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2019),
            ..ProptestConfig::default()
        })]

        #[test]
        fn planning_and_scoring_in_one_pass_matches_the_stored_policy(
            seed in 0u64..1000, n in 2usize..40, na in 1usize..5, k in 1usize..4,
            h in 0usize..12, temperature in prop::sample::select(vec![0.0, 0.1, 1.0, 5.0]),
            per_step in any::<bool>(),
        ) {
            let mdp = random_mdp(seed, n, na, 3, k);
            let theta = [0.7, -1.3, 0.4];
            let r = mdp.reward(&theta).unwrap();
            let truth = mdp.reward(&[1.0, 0.5, -0.25]).unwrap();
            let steps: Vec<f64> = (0..(h + 1) * n).map(|i| r[i % n] * (1.0 + (i / n) as f64)).collect();
            let reward = if per_step { Reward::PerStep(&steps) } else { Reward::Stationary(&r) };
            let start = seed as usize % n;
            let pi = value_iteration(&mdp, reward, h, temperature).unwrap();
            let stored = evaluate_policy(&mdp, &pi, &truth, start).unwrap();
            let fused = planned_return(&mdp, reward, h, temperature, &truth, start).unwrap();
            prop_assert_eq!(stored.to_bits(), fused.to_bits());
            if temperature == 0.0 && h > 0 {
                // One action per state and step, read back as one-hot rows.
                for s in 0..n {
                    let a = pi.action(0, s).unwrap();
                    prop_assert_eq!(pi.greedy_action(0, s), a);
                    prop_assert!(pi.row(0, s).iter().enumerate().all(|(b, &p)| p == f64::from(u8::from(a == b))));
                    prop_assert_eq!(pi.log_probs()[s * na + a], 0.0);
                }
                prop_assert!((pi.probs().iter().sum::<f64>() - (h * n) as f64).abs() < 1e-12);
            }
        }
    }
}
