//! The policy-free return (`planned_return`) is exactly the stored
//! policy's (`value_iteration` then `evaluate_policy`), and hard policies
//! stored as one action per step and state read as their one-hot rows.

use proptest::prelude::*;
use rlsp::planning::{evaluate_policy, planned_return, value_iteration, Reward};
use rlsp::testing::random_mdp;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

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
