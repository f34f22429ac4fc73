//! The scalable families and the parallel kernels: the adjoint gradient
//! agrees with the paper's DP and with finite differences, and any thread
//! count gives the same numbers.

use rlsp::inference::GradientAlgorithm;
use rlsp::{InferenceProblem, Initial, Prior, Problem};
use rlsp_core::testing::relative_error;

fn inference<'a>(p: &'a Problem, initial: &Initial) -> InferenceProblem<'a> {
    InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        initial,
        p.horizon,
        1.0,
        Prior::None,
    )
    .unwrap()
}

/// A theta with every feature non-zero, from a fixed formula.
fn theta(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.3 * ((i as f64 + 1.0) * 1.7).sin())
        .collect()
}

fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Central difference of log p along `direction`.
fn directional_difference(ip: &InferenceProblem<'_>, theta: &[f64], direction: &[f64]) -> f64 {
    let eps = 1e-5;
    let at = |sign: f64| {
        let t: Vec<f64> = theta
            .iter()
            .zip(direction)
            .map(|(x, d)| x + sign * eps * d)
            .collect();
        ip.log_likelihood(&t).unwrap()
    };
    (at(1.0) - at(-1.0)) / (2.0 * eps)
}

/// The adjoint gradient at `theta`, after checking it and log p against the
/// paper's DP.
fn adjoint_matching_dp(ip: &InferenceProblem<'_>, theta: &[f64], what: &str) -> Vec<f64> {
    let adjoint = ip
        .log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)
        .unwrap();
    let dp = ip
        .log_likelihood_gradient(theta, GradientAlgorithm::Dp)
        .unwrap();
    assert!(
        relative_error(&adjoint.gradient, &dp.gradient, 1e-3) < 1e-8,
        "{what}"
    );
    assert!(
        (adjoint.log_likelihood - dp.log_likelihood).abs()
            < 1e-10 * (1.0 + dp.log_likelihood.abs()),
        "{what}"
    );
    adjoint.gradient
}

#[test]
fn family_gradients_match_dp_and_finite_differences() {
    // One-hot room (F = 68), a stochastic orchard, each from both starts.
    for name in ["room/grid-8-2-onehot", "apples/grid-5-2"] {
        let p = Problem::by_name(name).unwrap();
        for initial in [p.start.clone(), Initial::Uniform] {
            let ip = inference(&p, &initial);
            let th = theta(p.mdp().n_features());
            let gradient = adjoint_matching_dp(&ip, &th, &format!("{name} {initial:?}"));
            let direction: Vec<f64> = (0..th.len()).map(|i| ((i * 7 % 5) as f64) - 2.0).collect();
            let along: f64 = gradient.iter().zip(&direction).map(|(g, d)| g * d).sum();
            let fd = directional_difference(&ip, &th, &direction);
            assert!(
                (along - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "{name} {initial:?}: {along} vs {fd}"
            );
        }
    }
}

#[test]
fn known_starts_run_on_the_reachable_part() {
    let p = Problem::by_name("room/grid-40-6").unwrap();
    let ip = inference(&p, &p.start);
    // Within 20 steps of (1, 1) lie at most 231 cells of the 1,600.
    assert!(ip.n_active_states() * 10 < p.mdp().n_states());
    adjoint_matching_dp(&ip, &theta(p.mdp().n_features()), "room/grid-40-6");
}

#[test]
fn thread_count_does_not_change_the_numbers() {
    // Sweeps and the reachability penalty split work across threads at
    // any size; the gradient's kernels only from 65,536 states, which the
    // unit test `parallel_blocks_give_identical_numbers` forces lower.
    for name in ["room/grid-20-4-onehot", "apples/grid-6-3"] {
        let p = Problem::by_name(name).unwrap();
        assert!(p.mdp().n_states() > 4096);
        let ip = inference(&p, &Initial::Uniform);
        let th = theta(p.mdp().n_features());
        let run = |threads| {
            with_threads(threads, || {
                (
                    ip.log_likelihood_gradient(&th, GradientAlgorithm::Adjoint)
                        .unwrap(),
                    rlsp::penalties::relative_reachability(p.mdp(), p.observed_state, 5).unwrap(),
                )
            })
        };
        let (serial, rr_serial) = run(1);
        let (parallel, rr_parallel) = run(2);
        // Every state's result depends only on the previous step and sums run
        // in fixed blocks, so the numbers are identical, not merely close.
        assert_eq!(serial, parallel, "{name}");
        assert_eq!(rr_serial, rr_parallel, "{name}");
    }
}
