//! The likelihood gradient against finite differences and against the
//! paper's DP, on every paper problem.

use rlsp::inference::GradientAlgorithm;
use rlsp::{CoreError, InferenceProblem, Initial, Prior, Problem, PROBLEM_NAMES};
use rlsp_core::testing::{finite_difference, relative_error};

fn problem_for<'a>(p: &'a Problem, initial: &Initial, horizon: usize) -> InferenceProblem<'a> {
    InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        initial,
        horizon,
        1.0,
        Prior::None,
    )
    .unwrap()
}

/// Asserts `gradient` equals central differences of `ip`'s log-likelihood
/// at `theta` to 1e-5 relative.
fn assert_matches_finite_differences(ip: &InferenceProblem<'_>, theta: &[f64], gradient: &[f64]) {
    let fd = finite_difference(theta, 1e-5, |t| ip.log_likelihood(t).unwrap());
    assert!(
        relative_error(gradient, &fd, 1e-3) < 1e-5,
        "{gradient:?} vs {fd:?}"
    );
}

/// Checks the adjoint gradient against central differences of its
/// own log-likelihood and against the DP, at theta = 0 and theta_true.
fn check(name: &str, uniform: bool) {
    let p = Problem::by_name(name).unwrap();
    let initial = if uniform {
        Initial::Uniform
    } else {
        p.start.clone()
    };
    let ip = problem_for(&p, &initial, p.horizon);
    for theta in [
        vec![0.0; p.mdp().n_features()],
        p.true_theta().unwrap().to_vec(),
    ] {
        let fb = ip
            .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
            .unwrap();
        let dp = ip
            .log_likelihood_gradient(&theta, GradientAlgorithm::Dp)
            .unwrap();
        let fd = finite_difference(&theta, 1e-5, |t| ip.log_likelihood(t).unwrap());
        let err_fd = relative_error(&fb.gradient, &fd, 1e-3);
        let err_dp = relative_error(&fb.gradient, &dp.gradient, 1e-3);
        assert!(
            err_fd < 1e-5,
            "{name} uniform={uniform} theta={theta:?}: fd {fd:?} vs {:?} (rel {err_fd:e})",
            fb.gradient
        );
        assert!(
            err_dp < 1e-8,
            "{name} uniform={uniform}: dp differs by {err_dp:e}"
        );
        assert!(
            (fb.log_likelihood - dp.log_likelihood).abs() < 1e-9 * fb.log_likelihood.abs().max(1.0)
        );
        assert!(fb.log_likelihood <= 0.0 && fb.log_likelihood.is_finite());
    }
}

#[test]
fn gradient_matches_finite_differences_known_start() {
    for name in PROBLEM_NAMES {
        check(name, false);
    }
}

#[test]
fn gradient_matches_finite_differences_uniform_start() {
    for name in PROBLEM_NAMES {
        check(name, true);
    }
}

#[test]
fn gradient_at_a_random_theta_and_another_temperature() {
    // tau != 1 exercises the 1/tau factor the published code omits.
    let p = Problem::by_name("train/default").unwrap();
    let theta: Vec<f64> = (0..9).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
    let ip = InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        &Initial::Uniform,
        p.horizon,
        0.5,
        Prior::None,
    )
    .unwrap();
    let g = ip
        .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
        .unwrap();
    assert_matches_finite_differences(&ip, &theta, &g.gradient);
}

#[test]
fn horizon_zero_is_the_start_probability() {
    let p = Problem::by_name("room/default").unwrap();
    let n = p.mdp().n_states() as f64;
    let ip = problem_for(&p, &Initial::Uniform, 0);
    let g = ip
        .log_likelihood_gradient(&[0.0; 4], GradientAlgorithm::Adjoint)
        .unwrap();
    assert!((g.log_likelihood + n.ln()).abs() < 1e-12);
    assert_eq!(g.gradient, vec![0.0; 4]);
    // Known start different from s_0 with no time to move: unreachable.
    let ip = problem_for(&p, &p.start, 0);
    assert_eq!(
        ip.log_likelihood(&[0.0; 4]),
        Err(CoreError::Unreachable { horizon: 0 })
    );
}

#[test]
fn unreachable_observed_state_is_an_error() {
    // room/default: from (2,2) to (2,0) around the intact vase at (2,1)
    // takes four moves.
    let p = Problem::by_name("room/default").unwrap();
    let ip = problem_for(&p, &p.start, 1);
    let err = ip
        .log_likelihood_gradient(&[0.0; 4], GradientAlgorithm::Adjoint)
        .unwrap_err();
    assert_eq!(err, CoreError::Unreachable { horizon: 1 });
    assert!(err
        .to_string()
        .contains("s_0 is unreachable from the start distribution in 1 steps"));
    for h in 2..4 {
        assert!(problem_for(&p, &p.start, h)
            .log_likelihood(&[0.0; 4])
            .is_err());
    }
    assert!(problem_for(&p, &p.start, 4)
        .log_likelihood(&[0.0; 4])
        .is_ok());
}

#[test]
fn long_horizons_stay_finite() {
    // A uniform start over 7840 states for 100 steps: p(s_0) is far below
    // the smallest f64, the log-space passes are not.
    let p = Problem::by_name("batteries/hard").unwrap();
    let ip = problem_for(&p, &Initial::Uniform, 100);
    let theta = p.true_theta().unwrap().to_vec();
    let g = ip
        .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
        .unwrap();
    assert!(g.log_likelihood.is_finite());
    assert_matches_finite_differences(&ip, &theta, &g.gradient);
}

#[test]
fn wrong_theta_length_names_the_features() {
    let p = Problem::by_name("room/default").unwrap();
    let ip = problem_for(&p, &Initial::Uniform, 2);
    let err = ip.log_likelihood(&[0.0; 3]).unwrap_err();
    assert!(
        err.to_string()
            .contains("theta has 3 entries but the problem has 4 features (broken_vases, on_carpet, at_goal(0,1), at_goal(2,0))"),
        "{err}"
    );
}

#[test]
fn absurd_horizons_are_refused() {
    let p = Problem::by_name("apples/default").unwrap();
    let err = InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        &Initial::Uniform,
        50_000,
        1.0,
        Prior::None,
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("horizon must be at most 34662"),
        "{err}"
    );
}

#[test]
fn rewards_that_underflow_pi_keep_the_likelihood_exact() {
    // theta = 1000 per broken vase: every path that keeps the vase, the only
    // way to s_0, needs actions whose pi is below 1e-308 in f64.
    let p = Problem::by_name("room/default").unwrap();
    let theta = [1000.0, 0.0, 0.0, 0.0];
    let initial = p.start.clone();
    let ip = problem_for(&p, &initial, p.horizon);
    let r = p.mdp().reward(&theta).unwrap();
    let pi = rlsp::planning::value_iteration(
        p.mdp(),
        rlsp::planning::Reward::Stationary(&r),
        p.horizon,
        1.0,
    )
    .unwrap();
    let log_init = initial.log_probabilities(p.mdp().n_states()).unwrap();
    let n = p.mdp().n_states();
    let reference =
        rlsp::inference::likelihood::log_forward(p.mdp(), &pi.log_probs(), p.horizon, &log_init)
            [p.horizon * n + p.observed_state];
    let g = ip
        .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
        .unwrap();
    assert!(reference < -1000.0, "{reference}");
    assert!((g.log_likelihood - reference).abs() < 1e-9 * reference.abs());
    let fd = finite_difference(&theta, 1e-3, |t| ip.log_likelihood(t).unwrap());
    assert!(
        relative_error(&g.gradient, &fd, 1e-2) < 1e-6,
        "{:?} vs {fd:?}",
        g.gradient
    );
}

#[test]
fn a_learning_rate_that_overshoots_is_reported_as_divergence() {
    let p = Problem::by_name("room/default").unwrap();
    let prior = Prior::Gaussian {
        mean: vec![0.0; 4],
        std: 0.5,
    };
    let ip =
        InferenceProblem::new(p.mdp(), p.observed_state, &p.start, p.horizon, 1.0, prior).unwrap();
    let params = rlsp::GradientAscentParams {
        learning_rate: 1e6,
        ..rlsp::GradientAscentParams::default()
    };
    let err = rlsp::GradientAscent::new(params)
        .unwrap()
        .run(&ip, |_, _| {})
        .unwrap_err();
    assert!(
        matches!(err, CoreError::Diverged { steps, .. } if steps >= 1),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(text.contains("use a smaller learning rate"), "{text}");
    // The paper's learning rate on the same problem converges.
    let ok = rlsp::GradientAscent::new(rlsp::GradientAscentParams::default())
        .unwrap()
        .run(&ip, |_, _| {});
    assert!(ok.is_ok());
}
