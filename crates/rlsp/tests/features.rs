//! Dense and sparse feature matrices give the same rewards, gradients,
//! feature counts and evaluations (seeded random MDPs, both starts, both
//! gradient algorithms).

use proptest::prelude::*;
use rlsp::inference::GradientAlgorithm;
use rlsp::mdp::{FeatureLayout, FeatureMatrix, FeatureRows, TabularMdp};
use rlsp::{InferenceProblem, Initial, Prior};
use rlsp_core::testing::{random_mdp, relative_error};

/// `mdp`'s dynamics with features that are mostly zero: each state keeps
/// one in `keep` of its random features, in the given layout.
fn with_sparse_features(mdp: &TabularMdp, keep: usize, layout: FeatureLayout) -> TabularMdp {
    let nf = mdp.n_features();
    let mut rows = FeatureRows::new(nf);
    for s in 0..mdp.n_states() {
        let row: Vec<(u32, f64)> = mdp
            .state_features(s)
            .to_vec(nf)
            .into_iter()
            .enumerate()
            .filter(|&(f, x)| (s + f) % keep == 0 && x != 0.0)
            .map(|(f, x)| (f as u32, x))
            .collect();
        rows.push_sparse(&row);
    }
    let features: FeatureMatrix = rows.finish(layout).unwrap();
    assert_eq!(features.layout(), layout);
    TabularMdp::with_features(
        mdp.n_states(),
        mdp.n_actions(),
        mdp.noop(),
        mdp.transitions(),
        features,
        mdp.feature_names().to_vec(),
    )
    .unwrap()
}

fn theta_for(seed: u64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((seed as f64 + 2.0) * (i as f64 + 0.25)).cos())
        .collect()
}

proptest! {
    #![proptest_config(crate::seeded::config(48))]

    #[test]
    fn dense_and_sparse_features_give_the_same_gradients(
        seed in 0u64..1000, n in 5usize..60, na in 1usize..4, nf in 1usize..40,
        k in 1usize..4, h in 1usize..8, keep in 1usize..6, uniform in any::<bool>(),
    ) {
        let base = random_mdp(seed, n, na, nf, k);
        let dense = with_sparse_features(&base, keep, FeatureLayout::Dense);
        let sparse = with_sparse_features(&base, keep, FeatureLayout::Sparse);
        let theta = theta_for(seed, nf);
        prop_assert_eq!(dense.reward(&theta).unwrap(), sparse.reward(&theta).unwrap());
        let initial = if uniform { Initial::Uniform } else { Initial::Known(0) };
        let observed = (seed as usize * 7) % n;
        let problem = |m| InferenceProblem::new(m, observed, &initial, h, 1.0, Prior::None);
        let (Ok(pd), Ok(ps)) = (problem(&dense), problem(&sparse)) else {
            return Ok(());
        };
        for algorithm in [GradientAlgorithm::Adjoint, GradientAlgorithm::Dp] {
            let (gd, gs) = match (
                pd.log_likelihood_gradient(&theta, algorithm),
                ps.log_likelihood_gradient(&theta, algorithm),
            ) {
                (Ok(a), Ok(b)) => (a, b),
                (a, b) => {
                    // Unreachable s_0 (or an underflowing DP) on both.
                    prop_assert_eq!(a.is_err(), b.is_err());
                    continue;
                }
            };
            prop_assert!((gd.log_likelihood - gs.log_likelihood).abs() <= 1e-12 * (1.0 + gd.log_likelihood.abs()));
            prop_assert!(relative_error(&gd.gradient, &gs.gradient, 1.0) <= 1e-12,
                "{:?} vs {:?}", gd.gradient, gs.gradient);
        }
        if let (Ok(cd), Ok(cs)) = (pd.feature_counts(&theta), ps.feature_counts(&theta)) {
            prop_assert!(relative_error(&cd.past, &cs.past, 1.0) <= 1e-12);
            prop_assert!(relative_error(&cd.correction, &cs.correction, 1.0) <= 1e-12);
        }
    }
}

#[test]
fn the_one_hot_room_is_sparse_and_matches_its_dense_copy() {
    let p = rlsp::Problem::by_name("room/grid-10-2-onehot").unwrap();
    let mdp = p.mdp();
    assert_eq!(mdp.features().layout(), FeatureLayout::Sparse);
    let dense = TabularMdp::with_features(
        mdp.n_states(),
        mdp.n_actions(),
        mdp.noop(),
        mdp.transitions(),
        FeatureMatrix::dense(
            mdp.n_states(),
            mdp.n_features(),
            mdp.features().to_dense_within_budget().unwrap(),
        )
        .unwrap(),
        mdp.feature_names().to_vec(),
    )
    .unwrap();
    let theta = p.true_theta().unwrap();
    for initial in [p.start.clone(), Initial::Uniform] {
        let grad = |m| {
            InferenceProblem::new(m, p.observed_state, &initial, p.horizon, 1.0, Prior::None)
                .unwrap()
                .log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)
                .unwrap()
        };
        let (gs, gd) = (grad(mdp), grad(&dense));
        assert!(relative_error(&gs.gradient, &gd.gradient, 1.0) <= 1e-12);
    }
    // The feature-distance penalty reads rows of either layout alike.
    let a = rlsp::penalties::feature_deviation(mdp, p.observed_state);
    let b = rlsp::penalties::feature_deviation(&dense, p.observed_state);
    assert_eq!(a, b);
}
