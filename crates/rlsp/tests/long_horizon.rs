//! Long horizons (docs/model.md sections 3a and 9 (item 3)): with a uniform start over
//! s_{-T}, log p(s_0 | theta) and its gradient stay finite and exact at
//! H_A = 99 (the longest horizon of the Section 5.4 sweep) and H_A = 1000.
//!
//! A full finite-difference gradient on apples at H_A = 1000 would take 28
//! likelihood evaluations of a few seconds each, so the gradient is checked
//! along one seeded random unit direction and along one coordinate (central
//! differences, step 1e-5): four likelihood evaluations per case.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rlsp::inference::GradientAlgorithm;
use rlsp::{InferenceProblem, Initial, Prior, Problem};

/// Central difference of `log_likelihood` along `direction` at `theta`.
fn directional_fd(problem: &InferenceProblem<'_>, theta: &[f64], direction: &[f64]) -> f64 {
    let eps = 1e-5;
    let at = |sign: f64| -> f64 {
        let point: Vec<f64> = theta
            .iter()
            .zip(direction)
            .map(|(t, d)| t + sign * eps * d)
            .collect();
        problem.log_likelihood(&point).unwrap()
    };
    (at(1.0) - at(-1.0)) / (2.0 * eps)
}

/// Seeded 0.1 * N(0, I) and a seeded random unit vector.
fn theta_and_direction(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let theta: Vec<f64> = (0..n).map(|_| 0.1 * normal()).collect();
    let d: Vec<f64> = (0..n).map(|_| normal()).collect();
    let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    (theta, d.iter().map(|x| x / norm).collect())
}

/// Checks one problem at one horizon; returns log p(s_0 | theta).
fn check(name: &str, horizon: usize, theta: &[f64], direction: &[f64]) -> f64 {
    let p = Problem::by_name(name).unwrap();
    let problem = InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        &Initial::Uniform,
        horizon,
        1.0,
        Prior::None,
    )
    .unwrap();
    let lg = problem
        .log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)
        .unwrap();
    let ll = lg.log_likelihood;
    assert!(ll.is_finite() && ll < 0.0, "{name} H={horizon}: {ll}");
    assert!(
        lg.gradient.iter().all(|g| g.is_finite()),
        "{name} H={horizon}: {:?}",
        lg.gradient
    );
    let norm = lg.gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
    assert!(norm > 1e-3, "{name} H={horizon}: a degenerate gradient");
    // Both checks are relative to |grad|_2, the scale of any directional
    // derivative along a unit vector.
    let along: f64 = lg.gradient.iter().zip(direction).map(|(g, d)| g * d).sum();
    let fd = directional_fd(&problem, theta, direction);
    let err = (fd - along).abs() / norm;
    assert!(
        err < 1e-6,
        "{name} H={horizon}: direction: fd {fd} vs {along} (rel {err:e})"
    );
    let mut e0 = vec![0.0; theta.len()];
    e0[0] = 1.0;
    let fd = directional_fd(&problem, theta, &e0);
    let err = (fd - lg.gradient[0]).abs() / norm;
    assert!(
        err < 1e-6,
        "{name} H={horizon}: feature 0: fd {fd} vs {} (rel {err:e})",
        lg.gradient[0]
    );
    ll
}

#[test]
#[ignore = "slow (H = 1000): ./test.sh runs it"]
fn apples_uniform_start_long_horizons() {
    // theta_true: Alice keeps harvesting, so s_0 (two apples in the basket,
    // nothing carried) grows less likely the longer she has acted.
    let p = Problem::by_name("apples/default").unwrap();
    let (_, direction) = theta_and_direction(14, 11);
    let short = check("apples/default", 99, p.true_theta().unwrap(), &direction);
    let long = check("apples/default", 1000, p.true_theta().unwrap(), &direction);
    // Measured here (and with `rlsp gradient apples/default --theta 1,0,..
    // --start uniform --horizon N`): -27.634 at H_A = 99, -307.504 at
    // H_A = 1000, so p(s_0 | theta) ~ 1e-134 at 1000. That is still above
    // the f64 underflow threshold (ln f64::MIN_POSITIVE = -708.4) at these
    // settings; the test pins that the log-space pass is finite and exact
    // there, and the CLI tests cover a horizon (room, 20,000) where p(s_0)
    // itself is below the smallest f64.
    assert!((short + 27.634).abs() < 1e-2, "{short}");
    assert!((long + 307.504).abs() < 1e-2, "{long}");
    assert!(long > f64::MIN_POSITIVE.ln());
}

#[test]
#[ignore = "slow (H = 1000): ./test.sh runs it"]
fn batteries_uniform_start_long_horizons() {
    let (theta, direction) = theta_and_direction(8, 12);
    let short = check("batteries/hard", 99, &theta, &direction);
    let long = check("batteries/hard", 1000, &theta, &direction);
    // Measured here: -24.759 at H_A = 99, -279.555 at H_A = 1000.
    assert!((short + 24.759).abs() < 1e-2, "{short}");
    assert!((long + 279.555).abs() < 1e-2, "{long}");
}
