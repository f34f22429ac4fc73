//! The values that value iteration reports are the Bellman recursion's, on
//! random MDPs, checked against a direct recursion without the per-step
//! shift the implementation uses.

use rlsp::planning::{evaluate_policy, value_iteration, Reward};
use rlsp_core::testing::random_mdp;

/// V_t by the plain recursion: V_H = r, V_t = softmax_tau(r + P V_{t+1}).
fn direct_values(mdp: &rlsp::TabularMdp, r: &[f64], h: usize, tau: f64) -> Vec<f64> {
    let n = mdp.n_states();
    let mut v = vec![0.0; (h + 1) * n];
    v[h * n..].copy_from_slice(r);
    for t in (0..h).rev() {
        for s in 0..n {
            let q: Vec<f64> = (0..mdp.n_actions())
                .map(|a| {
                    r[s] + mdp
                        .successors(s, a)
                        .iter()
                        .map(|(s2, p)| p * v[(t + 1) * n + s2])
                        .sum::<f64>()
                })
                .collect();
            let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            v[t * n + s] = if tau == 0.0 {
                max
            } else {
                max + tau * q.iter().map(|x| ((x - max) / tau).exp()).sum::<f64>().ln()
            };
        }
    }
    v
}

#[test]
fn values_follow_the_bellman_recursion() {
    for seed in 0..20 {
        let mdp = random_mdp(seed, 12, 3, 2, 1 + (seed as usize % 3));
        let r = mdp.reward(&[3.0, -2.0]).unwrap();
        for tau in [0.0, 0.3, 1.0] {
            let h = 7;
            let policy = value_iteration(&mdp, Reward::Stationary(&r), h, tau).unwrap();
            let expected = direct_values(&mdp, &r, h, tau);
            for (i, (a, b)) in policy.values().iter().zip(&expected).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                    "seed {seed} tau {tau} entry {i}: {a} vs {b}"
                );
            }
            if tau == 0.0 {
                // The hard policy achieves its value exactly.
                for s in 0..mdp.n_states() {
                    let achieved = evaluate_policy(&mdp, &policy, &r, s).unwrap();
                    assert!(
                        (achieved - policy.values()[s]).abs() < 1e-9,
                        "seed {seed} state {s}"
                    );
                }
            }
        }
    }
}
