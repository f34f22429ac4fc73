//! Unit tests of the parent module.

use super::*;
use crate::testing::{random_mdp, random_shared_rows_mdp};

/// Pass 2 replays pass 1's linear-scale steps with per-state sums when
/// they fit in memory and recomputes them per pair otherwise; both must
/// give the same numbers up to rounding.
/// A state's sum y = sum_a E [N b] can underflow while mass = y / z
/// does not (E near e^-575, b near e^-160): that state must take the
/// log path, or the replay's q / y overflows. Found in review.
#[test]
fn a_subnormal_posterior_sum_takes_the_log_path() {
    let next = vec![2, 2, 3, 3, 4, 5, 4, 4, 4, 4, 5, 5];
    let rewards = [0.0, 0.0, 0.0, 7.35, 0.0, 1.6];
    let mdp = TabularMdp::new(
        6,
        2,
        0,
        crate::mdp::Transitions::Deterministic { next },
        rewards.to_vec(),
        vec!["r".into()],
    )
    .unwrap();
    let initial = Initial::Distribution(vec![1.0 - 1e-100, 1e-100, 0.0, 0.0, 0.0, 0.0]);
    let ip = InferenceProblem::new(&mdp, 4, &initial, 2, 0.01, Prior::None).unwrap();
    let adjoint = ip
        .log_likelihood_gradient(&[1.0], GradientAlgorithm::Adjoint)
        .unwrap();
    let dp = ip
        .log_likelihood_gradient(&[1.0], GradientAlgorithm::Dp)
        .unwrap();
    assert!((adjoint.log_likelihood - dp.log_likelihood).abs() < 1e-9 * dp.log_likelihood.abs());
    assert!(adjoint.gradient[0].is_finite());
    assert!((adjoint.gradient[0] - dp.gradient[0]).abs() < 1e-6 * dp.gradient[0].abs());
}

#[test]
fn moderate_rewards_replay_every_step() {
    // At moderate rewards every step stays in linear scale, so pass 2
    // must replay all of them: a broken replay check would only show as
    // lost speed. Shared rows (as apples), deterministic (as batteries),
    // stochastic rows of their own (as train's nature).
    let mdps = [
        ("shared rows", random_shared_rows_mdp(21, 300, 5, 4, 40, 3)),
        ("deterministic", random_mdp(22, 300, 5, 4, 1)),
        ("stochastic", random_mdp(23, 300, 5, 4, 3)),
    ];
    for (name, mdp) in &mdps {
        let ip = InferenceProblem::new(mdp, 9, &Initial::Uniform, 30, 1.0, Prior::None).unwrap();
        let theta = vec![0.1; mdp.n_features()];
        let reward = ip.active_mdp().reward(&theta).unwrap();
        let setup = ip.setup(&reward).unwrap();
        let mut workspace = adjoint::Workspace::default();
        adjoint::log_likelihood_adjoint(&setup, &mut workspace).unwrap();
        assert_eq!(workspace.replayed_steps, 30, "{name}");
    }
}

#[test]
fn replayed_and_recomputed_steps_agree() {
    // Small temperatures with large rewards push some steps out of
    // linear scale, so replayed and recomputed steps mix in one pass.
    for (seed, tau) in (0..40).map(|s| (s, 0.7)).chain((40..80).map(|s| (s, 0.02))) {
        let mdp = if seed % 2 == 0 {
            random_mdp(seed, 30, 3, 3, 1 + seed as usize % 3)
        } else {
            random_shared_rows_mdp(seed, 30, 4, 3, 12, 3)
        };
        let ip = InferenceProblem::new(&mdp, 0, &Initial::Uniform, 12, tau, Prior::None).unwrap();
        let theta = [0.4, -0.3, 0.2].map(|x| x * 0.7 / tau);
        let reward = ip.active_mdp().reward(&theta).unwrap();
        let Some(setup) = ip.setup(&reward) else {
            continue;
        };
        let mut replayed = adjoint::Workspace::default();
        let mut recomputed = adjoint::Workspace::default();
        recomputed.never_replay = true;
        let a = adjoint::log_likelihood_adjoint(&setup, &mut replayed).unwrap();
        let b = adjoint::log_likelihood_adjoint(&setup, &mut recomputed).unwrap();
        // Same likelihood (pass 1 is shared); the weights differ only by
        // the rounding of the factored sums.
        assert_eq!(a.0, b.0, "seed {seed}");
        if a.0 > f64::NEG_INFINITY {
            let scale = b.1.iter().fold(1e-3_f64, |m, x| m.max(x.abs()));
            for (x, y) in a.1.iter().zip(&b.1) {
                assert!((x - y).abs() <= 1e-12 * scale, "seed {seed}: {x} vs {y}");
            }
        }
    }
}

/// The past computed on the likelihood's restriction (the states of some
/// past that ends at s_0) equals the past computed on the whole MDP:
/// marginals, the most likely past and the feature counts, deterministic
/// and stochastic dynamics, known and uniform starts.
#[test]
fn the_past_on_the_restriction_equals_the_past_on_the_whole_mdp() {
    // Banded MDPs, as the large grids are: in a few steps Alice reaches
    // only states near her start, so the inference restricts itself.
    let deterministic = crate::testing::random_mdp_within(31, 2000, 5, 3, 1, 3);
    let stochastic = crate::testing::random_mdp_within(32, 2000, 5, 3, 3, 3);
    for (name, mdp, uniform) in [
        ("deterministic, known start", &deterministic, false),
        ("deterministic, uniform start", &deterministic, true),
        ("stochastic, known start", &stochastic, false),
        ("stochastic, uniform start", &stochastic, true),
    ] {
        let start = if uniform {
            Initial::Uniform
        } else {
            Initial::Known(1000)
        };
        let (h, observed) = (6, crate::testing::reachable_state(mdp, 1000, 6));
        let ip = InferenceProblem::new(mdp, observed, &start, h, 1.0, Prior::None).unwrap();
        assert!(
            matches!(ip.active, Active::Restricted(_)),
            "{name}: not restricted"
        );
        let theta = &[0.5, -0.3, 0.2][..];
        let restricted = ip.past(theta).unwrap();
        let full_view = past::View {
            mdp,
            log_initial: &ip.log_initial,
            observed,
            horizon: h,
            temperature: 1.0,
            states: None,
        };
        let full = ip.past_on(full_view, theta).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-10 * a.abs().max(1.0);
        assert!(
            close(restricted.log_likelihood(), full.log_likelihood()),
            "{name}"
        );
        let n = mdp.n_states();
        let (a, b) = (restricted.marginals().dense(n), full.marginals().dense(n));
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12),
            "{name}: marginals"
        );
        assert_eq!(
            restricted.most_likely_past().unwrap().states,
            full.most_likely_past().unwrap().states,
            "{name}"
        );
        let (ca, cb) = (
            restricted.feature_counts().unwrap(),
            full.feature_counts().unwrap(),
        );
        for (x, y) in [
            (&ca.past, &cb.past),
            (&ca.free, &cb.free),
            (&ca.correction, &cb.correction),
        ] {
            assert!(
                x.iter().zip(y).all(|(u, v)| (u - v).abs() < 1e-9),
                "{name}: {x:?} vs {y:?}"
            );
        }
        // The top starts come sorted from the posterior over the start.
        let top = restricted.marginals().most_likely(0, 3);
        assert!(top.windows(2).all(|w| w[0].1 >= w[1].1), "{name}");
        assert_eq!(
            top[0].1,
            a[..n].iter().copied().fold(0.0, f64::max),
            "{name}"
        );
    }
}
