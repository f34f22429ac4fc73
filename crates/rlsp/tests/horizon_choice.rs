//! The Laplace evidence against quadrature of the exact evidence, and the
//! choice of horizon it drives.

use rlsp::evaluation::{choose_horizon, laplace_log_evidence, Inference, PriorFamily, RlspParams};
use rlsp::inference::{GradientAscent, GradientAscentParams, Init};
use rlsp::mdp::Transitions;
use rlsp::{InferenceProblem, Initial, Prior, TabularMdp};

/// Three states in a line; action 0 stays, 1 moves right. One feature: 1 at
/// the right end.
fn line() -> TabularMdp {
    TabularMdp::new(
        3,
        2,
        0,
        Transitions::Deterministic {
            next: vec![0, 1, 1, 2, 2, 2],
        },
        vec![0.0, 0.0, 1.0],
        vec!["right".into()],
    )
    .unwrap()
}

#[test]
fn laplace_is_close_to_quadrature_on_a_smooth_posterior() {
    let mdp = line();
    // Where the prior is narrow next to the likelihood's curvature the
    // posterior is near Gaussian and Laplace is accurate; with a prior std
    // of 1 the likelihood's saturation skews it, and Laplace is 0.031 below
    // the quadrature at H = 3 (docs/model.md section 10).
    for (h, std) in [(2, 0.5), (3, 0.5), (5, 0.3), (4, 0.2)] {
        let ip = InferenceProblem::new(
            &mdp,
            2,
            &Initial::Known(0),
            h,
            1.0,
            Prior::Gaussian {
                mean: vec![0.0],
                std,
            },
        )
        .unwrap();
        let ascent = GradientAscent::new(GradientAscentParams {
            learning_rate: 0.05,
            max_steps: 20_000,
            tolerance: 1e-10,
            init: Init::Zero,
        })
        .unwrap();
        let mode = ascent.run(&ip, |_, _| {}).unwrap().theta;
        let laplace = laplace_log_evidence(&ip, &mode).unwrap().unwrap();
        // Trapezoid over +-12 sd of the prior, 24,001 points.
        let n = 24_000;
        let (a, b) = (-12.0 * std, 12.0 * std);
        let step = (b - a) / n as f64;
        let values: Vec<f64> = (0..=n)
            .map(|i| ip.log_posterior(&[a + i as f64 * step]).unwrap())
            .collect();
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * (v - max).exp()
            })
            .sum();
        let exact = max + (sum * step).ln();
        assert!(
            (laplace - exact).abs() < 0.02,
            "H {h}, std {std}: Laplace {laplace} vs quadrature {exact}"
        );
    }
}

#[test]
fn the_chosen_horizon_has_the_largest_evidence() {
    let p = rlsp::Problem::by_name("room/default").unwrap();
    let params = RlspParams::default();
    let choice = choose_horizon(&p, &params, 10).unwrap();
    assert_eq!(choice.log_evidence.len(), 10);
    // s_0 is 4 steps from the known start: shorter horizons cannot reach it.
    assert!(choice.log_evidence[..3].iter().all(Option::is_none));
    let best = choice.log_evidence[choice.horizon - 1].unwrap();
    assert!(choice.log_evidence.iter().flatten().all(|&e| e <= best));
    let none = RlspParams {
        prior: PriorFamily::None,
        ..RlspParams::default()
    };
    assert!(choose_horizon(&p, &none, 10)
        .unwrap_err()
        .to_string()
        .contains("needs the Gaussian prior"));
    let laplace = RlspParams {
        prior: PriorFamily::Laplace,
        ..RlspParams::default()
    };
    assert!(choose_horizon(&p, &laplace, 10).is_err());
    let sampling = RlspParams {
        inference: Inference::Sampling(Default::default()),
        ..RlspParams::default()
    };
    assert!(choose_horizon(&p, &sampling, 10)
        .unwrap_err()
        .to_string()
        .contains("posterior mode"));
    assert!(choose_horizon(&p, &params, 0).is_err());
}
