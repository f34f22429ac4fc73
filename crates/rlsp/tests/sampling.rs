//! The Metropolis-Hastings sampler (docs/model.md section 4): its posterior mean
//! against quadrature of the exact posterior, reproducibility, and its use as
//! RLSP's theta_Alice in the evaluation protocol.

use rlsp::evaluation::{evaluate, EvaluationParams, Inference, Method, RlspParams};
use rlsp::inference::{Nuts, NutsParams};
use rlsp::mdp::Transitions;
use rlsp::{
    CoreError, InferenceProblem, Initial, MetropolisHastings, MetropolisHastingsParams,
    PosteriorSamples, Prior, Problem, TabularMdp,
};

/// A three-cell corridor, cells 0 - 1 - 2, deterministic:
/// - action 0 (stay): s -> s;
/// - action 1 (right): 0 -> 1, 1 -> 2, 2 -> 2 (the wall);
/// - action 2 (left): 0 -> 0 (the wall), 1 -> 0, 2 -> 1.
///
/// Two features, [in cell 1, in cell 2]: a 2-D theta, small enough to
/// integrate the posterior on a grid.
fn corridor() -> TabularMdp {
    let next = vec![
        0, 1, 0, // from cell 0: stay, right, left
        1, 2, 0, // from cell 1
        2, 2, 1, // from cell 2
    ];
    let features = vec![
        0.0, 0.0, // cell 0
        1.0, 0.0, // cell 1
        0.0, 1.0, // cell 2
    ];
    TabularMdp::new(
        3,
        3,
        0,
        Transitions::Deterministic { next },
        features,
        vec!["in_1".into(), "in_2".into()],
    )
    .unwrap()
}

/// N(0, 1) on each coordinate.
fn corridor_prior() -> Prior {
    Prior::Gaussian {
        mean: vec![0.0, 0.0],
        std: 1.0,
    }
}

/// Alice started in cell 0, acted 3 times and was seen in cell 1; prior
/// [`corridor_prior`].
fn corridor_posterior(mdp: &TabularMdp) -> InferenceProblem<'_> {
    InferenceProblem::new(mdp, 1, &Initial::Known(0), 3, 1.0, corridor_prior()).unwrap()
}

/// Sample `i` of `samples` (its row of `values`, row-major `[i, f]`).
fn sample(samples: &PosteriorSamples, i: usize) -> &[f64] {
    let nf = samples.n_features;
    &samples.values[i * nf..(i + 1) * nf]
}

/// Posterior mean and standard deviation by the midpoint rule on
/// [-7, 7]^2 (7 prior standard deviations; the likelihood is at most 1, so
/// the mass left outside is below 1e-11).
fn quadrature(problem: &InferenceProblem<'_>) -> ([f64; 2], [f64; 2]) {
    let (lo, hi, n) = (-7.0, 7.0, 281);
    let h = (hi - lo) / n as f64;
    let mut points = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let theta = [lo + (i as f64 + 0.5) * h, lo + (j as f64 + 0.5) * h];
            points.push((theta, problem.log_posterior(&theta).unwrap()));
        }
    }
    let max = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let (mut z, mut m1, mut m2) = (0.0, [0.0; 2], [0.0; 2]);
    for (theta, lp) in &points {
        let w = (lp - max).exp();
        z += w;
        for k in 0..2 {
            m1[k] += w * theta[k];
            m2[k] += w * theta[k] * theta[k];
        }
    }
    let mean = [m1[0] / z, m1[1] / z];
    let std = [
        (m2[0] / z - mean[0] * mean[0]).sqrt(),
        (m2[1] / z - mean[1] * mean[1]).sqrt(),
    ];
    (mean, std)
}

fn run(problem: &InferenceProblem<'_>, params: MetropolisHastingsParams) -> PosteriorSamples {
    MetropolisHastings::new(params)
        .unwrap()
        .run(problem, |_| {})
        .unwrap()
}

#[test]
fn posterior_mean_matches_quadrature() {
    let mdp = corridor();
    let problem = corridor_posterior(&mdp);
    let (exact_mean, exact_std) = quadrature(&problem);
    // A step near the posterior's width mixes well; 200,000 proposals give a
    // Monte-Carlo error of a few hundredths.
    let samples = run(
        &problem,
        MetropolisHastingsParams {
            samples: 200_000,
            burn_in: 2_000,
            step_size: 1.0,
            seed: 1,
        },
    );
    assert_eq!(samples.n_samples(), 198_000);
    assert_eq!(samples.n_features, 2);
    let (mean, std, ess) = (
        samples.mean(),
        samples.std(),
        samples.effective_sample_size(),
    );
    for k in 0..2 {
        let mc_error = std[k] / ess[k].sqrt();
        assert!(
            (mean[k] - exact_mean[k]).abs() < 4.0 * mc_error,
            "feature {k}: mean {} vs quadrature {} (MC error {mc_error}, ESS {})",
            mean[k],
            exact_mean[k],
            ess[k]
        );
        assert!(
            (std[k] - exact_std[k]).abs() < 0.05 * exact_std[k],
            "feature {k}: std {} vs quadrature {}",
            std[k],
            exact_std[k]
        );
        // Mixing is good, so the chain holds thousands of effective draws.
        assert!(ess[k] > 5_000.0 && ess[k] < 198_000.0, "ESS {}", ess[k]);
    }
    // Alice was seen in cell 1 after three steps: she liked cell 1 more
    // than the prior says, and cell 2 less than cell 1.
    assert!(exact_mean[0] > 0.0 && exact_mean[1] < exact_mean[0]);
    let rate = samples.acceptance_rate();
    assert!(rate > 0.2 && rate < 0.9, "{rate}");
}

#[test]
fn nuts_matches_quadrature() {
    // The same posterior through the No-U-Turn sampler at its defaults (4
    // chains of 1000 draws after 1000 of warm-up).
    let mdp = corridor();
    let problem = corridor_posterior(&mdp);
    let (exact_mean, exact_std) = quadrature(&problem);
    let s = Nuts::new(NutsParams::default())
        .unwrap()
        .run(&problem)
        .unwrap();
    assert_eq!((s.n_chains, s.n_draws, s.n_features), (4, 1000, 2));
    let sum = s.summary();
    for k in 0..2 {
        let mc_error = sum.std[k] / sum.ess_bulk[k].sqrt();
        assert!(
            (sum.mean[k] - exact_mean[k]).abs() < 4.0 * mc_error,
            "feature {k}: mean {} vs quadrature {} (MC error {mc_error})",
            sum.mean[k],
            exact_mean[k]
        );
        // The sd's Monte-Carlo error is about sd / sqrt(2 ESS): 4 of them.
        let sd_error = exact_std[k] / (2.0 * sum.ess_tail[k].min(sum.ess_bulk[k])).sqrt();
        assert!(
            (sum.std[k] - exact_std[k]).abs() < 4.0 * sd_error,
            "feature {k}: std {} vs quadrature {}",
            sum.std[k],
            exact_std[k]
        );
        assert!(sum.rhat[k] < 1.01, "{sum:?}");
        assert!(sum.ess_bulk[k] > 1000.0, "{sum:?}");
    }
    assert_eq!(s.divergences.iter().sum::<usize>(), 0);
}

#[test]
fn same_seed_same_chain_other_seed_other_chain() {
    let p = Problem::by_name("room/default").unwrap();
    let prior = Prior::Gaussian {
        mean: vec![0.0; 4],
        std: 0.5,
    };
    let problem =
        InferenceProblem::new(p.mdp(), p.observed_state, &p.start, p.horizon, 1.0, prior).unwrap();
    let params = |seed| MetropolisHastingsParams {
        samples: 600,
        burn_in: 100,
        step_size: 0.05,
        seed,
    };
    let a = run(&problem, params(7));
    let b = run(&problem, params(7));
    assert_eq!(a, b, "identical to the bit");
    // And on another thread: nothing depends on the thread or the pool.
    let c = std::thread::scope(|s| s.spawn(|| run(&problem, params(7))).join().unwrap());
    assert_eq!(a, c);
    let d = run(&problem, params(8));
    assert_ne!(sample(&a, 0), sample(&d, 0));
    assert_ne!(a.mean(), d.mean());
    assert_eq!(a.n_samples(), 500);
    let rate = a.acceptance_rate();
    assert!(rate > 0.0 && rate < 1.0, "{rate}");
    // A rejection repeats the current theta: with an acceptance rate below
    // one, some consecutive samples are equal.
    assert!((1..a.n_samples()).any(|i| sample(&a, i) == sample(&a, i - 1)));
}

#[test]
fn observer_sees_every_proposal() {
    let mdp = corridor();
    let problem = corridor_posterior(&mdp);
    let mut seen = Vec::new();
    MetropolisHastings::new(MetropolisHastingsParams {
        samples: 50,
        burn_in: 10,
        step_size: 0.5,
        seed: 0,
    })
    .unwrap()
    .run(&problem, |i| seen.push(i))
    .unwrap();
    assert_eq!(seen, (1..=50).collect::<Vec<_>>());
}

#[test]
fn log_posterior_is_likelihood_plus_prior() {
    let mdp = corridor();
    let problem = corridor_posterior(&mdp);
    let theta = [0.3, -0.4];
    let prior = corridor_prior().log_density(&theta);
    let lp = problem.log_posterior(&theta).unwrap();
    assert!((lp - problem.log_likelihood(&theta).unwrap() - prior).abs() < 1e-14);
    // And its gradient is the one gradient ascent follows.
    let g = problem.log_posterior_gradient(&theta).unwrap();
    assert!((g.log_likelihood - lp).abs() < 1e-12);
}

#[test]
fn an_unreachable_start_is_an_error() {
    // room/default: s_0 is 4 moves from s_{-T}, so 2 steps cannot reach it.
    let p = Problem::by_name("room/default").unwrap();
    let problem =
        InferenceProblem::new(p.mdp(), p.observed_state, &p.start, 2, 1.0, Prior::None).unwrap();
    let err = MetropolisHastings::new(MetropolisHastingsParams::default())
        .unwrap()
        .run(&problem, |_| {})
        .unwrap_err();
    assert_eq!(err, CoreError::Unreachable { horizon: 2 });
}

#[test]
fn rlsp_can_use_the_posterior_mean() {
    // Appendix C: the posterior mean of the paper's chain (10,000 steps of
    // 0.01 from seed 0) as theta_Alice on room/default.
    let p = Problem::by_name("room/default").unwrap();
    let params = RlspParams {
        inference: Inference::Sampling(MetropolisHastingsParams::default()),
        ..RlspParams::default()
    };
    let e = evaluate(&p, &Method::Rlsp(params), &EvaluationParams::default()).unwrap();
    let inference = e.reward.inference.as_ref().unwrap();
    let samples = inference.samples().unwrap();
    assert!(inference.ascent().is_none());
    assert_eq!(samples.n_samples(), 9_000);
    assert_eq!(inference.theta(), samples.mean());
    // theta_final = theta_spec + theta_Alice (additive, lambda = 1).
    for ((f, s), a) in e
        .reward
        .theta
        .iter()
        .zip(&p.theta_spec)
        .zip(inference.theta())
    {
        assert!((f - (s + a)).abs() < 1e-15);
    }
    assert!(e.score > 0.0 && e.score <= 1.0 + 1e-12, "{}", e.score);
    let rate = samples.acceptance_rate();
    assert!(rate > 0.0 && rate < 1.0, "{rate}");
}
