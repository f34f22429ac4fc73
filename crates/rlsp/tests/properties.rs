//! Property tests of the numerical core on seeded random MDPs.
// The reference implementations below index like the formulas they restate.
#![allow(clippy::needless_range_loop)]

use proptest::prelude::*;
use rlsp::inference::likelihood::log_forward;
use rlsp::inference::GradientAlgorithm;
use rlsp::mdp::{TabularMdp, Transitions};
use rlsp::planning::{evaluate_policy, value_iteration, Reward};
use rlsp::{InferenceProblem, Initial, Prior};
use rlsp_core::testing::{finite_difference, random_mdp, relative_error};

fn theta_for(seed: u64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((seed as f64 + 1.0) * (i as f64 + 0.5)).sin())
        .collect()
}

/// The same deterministic dynamics stored as sparse rows with probability 1.
fn as_sparse(mdp: &TabularMdp) -> TabularMdp {
    let n_pairs = mdp.n_states() * mdp.n_actions();
    let successors: Vec<u32> = (0..n_pairs)
        .map(|sa| {
            mdp.successors(sa / mdp.n_actions(), sa % mdp.n_actions())
                .iter()
                .next()
                .unwrap()
                .0 as u32
        })
        .collect();
    TabularMdp::new(
        mdp.n_states(),
        mdp.n_actions(),
        mdp.noop(),
        Transitions::Stochastic {
            offsets: (0..=n_pairs as u32).collect(),
            successors,
            probs: vec![1.0; n_pairs],
        },
        mdp.features().to_dense_within_budget().unwrap(),
        mdp.feature_names().to_vec(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(crate::seeded::config(32))]

    /// A start spread over a window that contains s_0: only the starts that
    /// can end at s_0 in H steps may keep their mass in the restriction, or
    /// s_0's self-loop there (its successors leave the active states) would
    /// add paths that sit on s_0.
    #[test]
    fn spread_start_restriction_matches_full_dp(
        seed in 0u64..1000, n in 60usize..200, na in 1usize..4, k in 1usize..4, h in 1usize..6,
    ) {
        let mdp = rlsp_core::testing::random_mdp_within(seed, n, na, 3, k, 2);
        let start = n / 2;
        let mut observed = start;
        for _ in 0..h {
            observed = mdp.successors(observed, 0).iter().next().unwrap().0;
        }
        let window = observed.saturating_sub(4)..(observed + 5).min(n);
        let mut initial = vec![0.0; n];
        for s in window.clone().chain(start..start + 1) {
            initial[s] = 1.0;
        }
        let total: f64 = initial.iter().sum();
        initial.iter_mut().for_each(|p| *p /= total);
        let ip = InferenceProblem::new(&mdp, observed, &Initial::Distribution(initial), h, 1.0, Prior::None).unwrap();
        prop_assert!(ip.n_active_states() < n, "{} of {} states active", ip.n_active_states(), n);
        let theta = theta_for(seed, 3);
        let adjoint = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint).unwrap();
        let dp = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Dp).unwrap();
        prop_assert!((adjoint.log_likelihood - dp.log_likelihood).abs() < 1e-10 * (1.0 + dp.log_likelihood.abs()),
            "{} vs dp {}", adjoint.log_likelihood, dp.log_likelihood);
        prop_assert!(relative_error(&adjoint.gradient, &dp.gradient, 1e-3) < 1e-8, "{:?} vs dp {:?}", adjoint.gradient, dp.gradient);
    }
}

proptest! {
    #![proptest_config(crate::seeded::config(64))]

    /// Pairs sharing successor rows are grouped into one outcome by the
    /// adjoint pass (one expectation per outcome); the DP sees every pair.
    #[test]
    fn shared_successor_rows_match_dp(
        seed in 0u64..1000, n in 2usize..20, na in 1usize..5, outcomes in 1usize..12,
        k in 1usize..4, h in 1usize..8, tau in 0.3f64..2.0, uniform in any::<bool>(),
    ) {
        let mdp = rlsp_core::testing::random_shared_rows_mdp(seed, n, na, 3, outcomes, k);
        let theta = theta_for(seed, 3);
        let initial = if uniform { Initial::Uniform } else { Initial::Known(n / 2) };
        let ip = InferenceProblem::new(&mdp, 0, &initial, h, tau, Prior::None).unwrap();
        let dp = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Dp);
        match ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint) {
            Ok(adjoint) => {
                let dp = dp.unwrap();
                prop_assert!((adjoint.log_likelihood - dp.log_likelihood).abs() < 1e-10 * (1.0 + dp.log_likelihood.abs()),
                    "{} vs dp {}", adjoint.log_likelihood, dp.log_likelihood);
                prop_assert!(relative_error(&adjoint.gradient, &dp.gradient, 1e-3) < 1e-8,
                    "{:?} vs dp {:?}", adjoint.gradient, dp.gradient);
            }
            Err(rlsp::CoreError::Unreachable { .. }) => prop_assert!(dp.is_err()),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        }
    }
}

proptest! {
    #![proptest_config(crate::seeded::config(48))]

    #[test]
    fn policies_and_state_distributions_are_normalised(
        seed in 0u64..1000, n in 2usize..30, na in 1usize..5, k in 1usize..4, h in 0usize..12,
        tau in 0.1f64..3.0,
    ) {
        let mdp = random_mdp(seed, n, na, 3, k);
        let r = mdp.reward(&theta_for(seed, 3)).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), h, tau).unwrap();
        for t in 0..h {
            for s in 0..n {
                let total: f64 = pi.row(t, s).iter().sum();
                prop_assert!((total - 1.0).abs() < 1e-12);
            }
        }
        let log_init = Initial::Uniform.log_probabilities(n).unwrap();
        let alpha = log_forward(&mdp, &pi.log_probs(), h, &log_init);
        for t in 0..=h {
            let total: f64 = alpha[t * n..(t + 1) * n].iter().map(|x| x.exp()).sum();
            prop_assert!((total - 1.0).abs() < 1e-10, "step {} sums to {}", t, total);
        }
        // The adjoint pass gets p(s_H = s_0) from the backward message,
        // sum_s D_0(s) beta_0(s); it must equal the forward D_H(s_0).
        let ip = InferenceProblem::new(&mdp, 0, &Initial::Uniform, h, tau, Prior::None).unwrap();
        if alpha[h * n] > f64::NEG_INFINITY {
            let log_p = ip.log_likelihood(&theta_for(seed, 3)).unwrap();
            prop_assert!((log_p - alpha[h * n]).abs() <= 1e-10 * (1.0 + log_p.abs()));
        }
    }

    #[test]
    fn soft_value_iteration_approaches_hard(seed in 0u64..1000, n in 2usize..20, na in 2usize..5) {
        let mdp = random_mdp(seed, n, na, 2, 3);
        let r = mdp.reward(&theta_for(seed, 2)).unwrap();
        let hard = value_iteration(&mdp, Reward::Stationary(&r), 4, 0.0).unwrap();
        let soft = value_iteration(&mdp, Reward::Stationary(&r), 4, 1e-4).unwrap();
        // Hard VI is optimal; the soft policy at a low temperature loses at
        // most about H |A| tau of expected return against it.
        for s in 0..n {
            let v_hard = evaluate_policy(&mdp, &hard, &r, s).unwrap();
            let v_soft = evaluate_policy(&mdp, &soft, &r, s).unwrap();
            // exp((Q - V) / tau) amplifies rounding by 1/tau: allow 1e-9.
            prop_assert!(v_soft <= v_hard + 1e-9, "soft beats optimal at {}", s);
            prop_assert!(v_soft >= v_hard - 1e-2, "state {}: soft {} hard {}", s, v_soft, v_hard);
        }
        let warm = value_iteration(&mdp, Reward::Stationary(&r), 4, 5.0).unwrap();
        let worst = (0..n).map(|s| evaluate_policy(&mdp, &hard, &r, s).unwrap() - evaluate_policy(&mdp, &warm, &r, s).unwrap()).fold(0.0, f64::max);
        prop_assert!(worst >= -1e-12);
    }

    #[test]
    fn gradient_matches_finite_differences_and_dp(
        seed in 0u64..1000, n in 2usize..25, na in 1usize..4, k in 1usize..4, h in 1usize..8,
        tau in 0.3f64..2.0, uniform in any::<bool>(),
    ) {
        let mdp = random_mdp(seed, n, na, 3, k);
        let initial = if uniform { Initial::Uniform } else { Initial::Known(1) };
        let ip = InferenceProblem::new(&mdp, 0, &initial, h, tau, Prior::None).unwrap();
        let theta = theta_for(seed, 3);
        let fb = match ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint) {
            Ok(g) => g,
            // s_0 = 0 may be unreachable from state 1 in h steps.
            Err(rlsp::CoreError::Unreachable { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        };
        let dp = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Dp).unwrap();
        let fd = finite_difference(&theta, 1e-5, |t| ip.log_likelihood(t).unwrap());
        prop_assert!(relative_error(&fb.gradient, &fd, 1e-3) < 1e-5, "{:?} vs fd {:?}", fb.gradient, fd);
        prop_assert!(relative_error(&fb.gradient, &dp.gradient, 1e-3) < 1e-8, "{:?} vs dp {:?}", fb.gradient, dp.gradient);
    }

    #[test]
    fn dense_and_sparse_layouts_agree(seed in 0u64..1000, n in 2usize..25, na in 1usize..4, h in 1usize..8) {
        let dense = random_mdp(seed, n, na, 2, 1);
        prop_assert!(dense.is_deterministic());
        let sparse = as_sparse(&dense);
        prop_assert!(!sparse.is_deterministic());
        let theta = theta_for(seed, 2);
        let result = |mdp: &TabularMdp| {
            InferenceProblem::new(mdp, 0, &Initial::Uniform, h, 1.0, Prior::None)
                .unwrap()
                .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
        };
        match (result(&dense), result(&sparse)) {
            (Ok(a), Ok(b)) => {
                prop_assert!((a.log_likelihood - b.log_likelihood).abs() < 1e-12);
                prop_assert!(relative_error(&a.gradient, &b.gradient, 1e-3) < 1e-12);
            }
            (Err(a), Err(b)) => prop_assert_eq!(a, b),
            (a, b) => prop_assert!(false, "{:?} vs {:?}", a, b),
        }
        let pen_dense = rlsp::penalties::relative_reachability(&dense, 0, 5).unwrap();
        let pen_sparse = rlsp::penalties::relative_reachability(&sparse, 0, 5).unwrap();
        prop_assert!(relative_error(&pen_dense, &pen_sparse, 1.0) < 1e-12);
    }

    #[test]
    fn reachability_matches_dense_coverage(seed in 0u64..1000, n in 2usize..40, na in 1usize..4, k in 1usize..4, h in 1usize..6) {
        let mdp = random_mdp(seed, n, na, 1, k);
        let pen = rlsp::penalties::relative_reachability(&mdp, 0, h).unwrap();
        prop_assert_eq!(pen.len(), h * n);
        // Naive dense coverage, C(s, k), and the baselines.
        let mut cov = vec![0.0; n * n];
        for s in 0..n { cov[s * n + s] = 1.0; }
        for _ in 0..h {
            let mut new = vec![0.0; n * n];
            for s in 0..n {
                for a in 0..na {
                    for j in 0..n {
                        let x: f64 = mdp.successors(s, a).iter().map(|(s2, p)| p * cov[s2 * n + j]).sum();
                        new[s * n + j] = f64::max(new[s * n + j], x);
                    }
                }
            }
            cov = new;
        }
        let mut b = vec![0.0; n];
        b[0] = 1.0;
        let mut raw = Vec::new();
        for _ in 0..h {
            for s in 0..n {
                let mut v = 0.0;
                for u in 0..n {
                    if b[u] > 0.0 {
                        v += b[u] * (0..n).map(|j| (cov[u * n + j] - cov[s * n + j]).max(0.0)).sum::<f64>();
                    }
                }
                raw.push(v);
            }
            let mut nb = vec![0.0; n];
            for u in 0..n {
                for (s2, p) in mdp.successors(u, mdp.noop().unwrap()).iter() { nb[s2] += b[u] * p; }
            }
            b = nb;
        }
        let max = raw.iter().copied().fold(0.0, f64::max);
        if max > 0.0 { raw.iter_mut().for_each(|x| *x /= max); }
        prop_assert!(relative_error(&pen, &raw, 1.0) < 1e-12, "{:?} vs {:?}", pen, raw);
    }
}

proptest! {
    #![proptest_config(crate::seeded::config(32))]

    /// A known start on a large banded MDP reaches a small part of it, so the
    /// adjoint pass runs on the restricted MDP; the DP runs on the full one.
    #[test]
    fn restricted_adjoint_matches_full_dp(
        seed in 0u64..1000, n in 60usize..200, na in 1usize..4, k in 1usize..4, h in 1usize..6,
        tau in 0.3f64..2.0,
    ) {
        let mdp = rlsp_core::testing::random_mdp_within(seed, n, na, 3, k, 2);
        let start = n / 2;
        let theta = theta_for(seed, 3);
        // Observe whatever state the first action path reaches, so s_0 is reachable.
        let mut observed = start;
        for _ in 0..h {
            observed = mdp.successors(observed, 0).iter().next().unwrap().0;
        }
        let ip = InferenceProblem::new(&mdp, observed, &Initial::Known(start), h, tau, Prior::None).unwrap();
        prop_assert!(ip.n_active_states() < n, "{} of {} states active", ip.n_active_states(), n);
        let adjoint = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint).unwrap();
        let dp = ip.log_likelihood_gradient(&theta, GradientAlgorithm::Dp).unwrap();
        prop_assert!((adjoint.log_likelihood - dp.log_likelihood).abs() < 1e-10 * (1.0 + dp.log_likelihood.abs()));
        prop_assert!(relative_error(&adjoint.gradient, &dp.gradient, 1e-3) < 1e-8, "{:?} vs dp {:?}", adjoint.gradient, dp.gradient);
    }
}

proptest! {
    #![proptest_config(crate::seeded::config(48))]

    /// Large rewards make pi underflow to 0 in f64 on the only paths to s_0;
    /// the likelihood must still equal the log-space forward pass over the
    /// stored ln pi, and the gradient its finite differences.
    #[test]
    fn extreme_rewards_keep_the_likelihood_exact(
        seed in 0u64..1000, n in 2usize..20, na in 2usize..4, k in 1usize..3, h in 1usize..6,
        scale in 1.0f64..2000.0, uniform in any::<bool>(),
    ) {
        let mdp = random_mdp(seed, n, na, 3, k);
        let theta: Vec<f64> = theta_for(seed, 3).iter().map(|t| t * scale).collect();
        let initial = if uniform { Initial::Uniform } else { Initial::Known(1) };
        let ip = InferenceProblem::new(&mdp, 0, &initial, h, 1.0, Prior::None).unwrap();
        let r = mdp.reward(&theta).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), h, 1.0).unwrap();
        let log_init = initial.log_probabilities(n).unwrap();
        let reference = log_forward(&mdp, &pi.log_probs(), h, &log_init)[h * n];
        match ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint) {
            Ok(g) => {
                prop_assert!((g.log_likelihood - reference).abs() <= 1e-9 * (1.0 + reference.abs()),
                    "{} vs forward {}", g.log_likelihood, reference);
                let fd = finite_difference(&theta, 1e-6 * scale, |t| ip.log_likelihood(t).unwrap());
                prop_assert!(relative_error(&g.gradient, &fd, 1e-2) < 1e-4, "{:?} vs fd {:?}", g.gradient, fd);
            }
            Err(rlsp::CoreError::Unreachable { .. }) => prop_assert_eq!(reference, f64::NEG_INFINITY),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        }
    }
}
