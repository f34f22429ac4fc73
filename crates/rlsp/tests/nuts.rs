//! The No-U-Turn sampler and the Laplace approximation on the paper's
//! problems (docs/model.md sections 4b and 4c): convergence at the
//! defaults, agreement with a long random-walk chain, seeds that do not
//! depend on the thread count, and the Laplace mean and Hessian.

use rlsp::evaluation::{posterior, RlspParams};
use rlsp::inference::{
    hessian, laplace, GradientAscent, GradientAscentParams, Init, MetropolisHastings,
    MetropolisHastingsParams, Nuts, NutsParams, NutsSamples,
};
use rlsp::{InferenceProblem, Problem};

fn posterior_of(name: &str) -> InferenceProblem<'static> {
    let p = Problem::by_name(name).unwrap();
    posterior(&p, &RlspParams::default()).unwrap()
}

fn converges_at_the_defaults(name: &str) -> NutsSamples {
    let ip = posterior_of(name);
    let s = Nuts::new(NutsParams::default()).unwrap().run(&ip).unwrap();
    let sum = s.summary();
    for f in 0..s.n_features {
        assert!(
            sum.rhat[f] < 1.01,
            "{name} feature {f}: R-hat {}",
            sum.rhat[f]
        );
        assert!(
            sum.ess_bulk[f] >= 400.0,
            "{name} feature {f}: bulk ESS {}",
            sum.ess_bulk[f]
        );
    }
    s
}

#[test]
fn nuts_converges_on_room_default() {
    let s = converges_at_the_defaults("room/default");
    // A long random-walk chain (step 0.2, near its best for this
    // posterior; 200,000 proposals) agrees within both Monte-Carlo errors.
    let ip = posterior_of("room/default");
    let mh = MetropolisHastings::new(MetropolisHastingsParams {
        samples: 200_000,
        burn_in: 5_000,
        step_size: 0.2,
        seed: 3,
    })
    .unwrap()
    .run(&ip, |_| {})
    .unwrap();
    let (sum, mean, ess) = (s.summary(), mh.mean(), mh.effective_sample_size());
    let std = mh.std();
    for f in 0..4 {
        let error = (sum.std[f].powi(2) / sum.ess_bulk[f] + std[f].powi(2) / ess[f]).sqrt();
        assert!(
            (sum.mean[f] - mean[f]).abs() < 4.0 * error,
            "feature {f}: nuts {} vs random walk {} (joint MC error {error})",
            sum.mean[f],
            mean[f]
        );
    }
}

#[test]
fn nuts_converges_on_train_default() {
    converges_at_the_defaults("train/default");
}

#[test]
fn same_seed_same_bytes_on_one_or_two_threads() {
    let ip = posterior_of("room/default");
    let params = NutsParams {
        draws: 200,
        tune: 200,
        seed: 11,
        ..Default::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Nuts::new(params).unwrap().run(&ip).unwrap())
    };
    let (one, two) = (run(1), run(2));
    let bits = |s: &NutsSamples| s.values.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one.gradient_evaluations, two.gradient_evaluations);
    let other = Nuts::new(NutsParams { seed: 12, ..params })
        .unwrap()
        .run(&ip)
        .unwrap();
    assert_ne!(bits(&one), bits(&other));
}

#[test]
fn laplace_mean_is_the_map_and_its_hessian_the_gradients_differences() {
    let ip = posterior_of("room/default");
    let ascent = GradientAscent::new(GradientAscentParams {
        learning_rate: 0.1,
        max_steps: 5_000,
        tolerance: 1e-9,
        init: Init::Zero,
    })
    .unwrap();
    let map = ascent.run(&ip, |_, _| {}).unwrap().theta;
    let a = laplace(&ip, &map).unwrap();
    assert_eq!(a.mean, map);
    let h = hessian(&ip, &map).unwrap();
    assert_eq!(a.hessian, h);
    // Against central differences of the gradient with another step: the
    // two estimates agree to the differences' truncation error.
    let d = map.len();
    let eps = 1e-3;
    for j in 0..d {
        let mut up = map.clone();
        up[j] += eps;
        let mut down = map.clone();
        down[j] -= eps;
        let gu = ip.log_posterior_gradient(&up).unwrap().gradient;
        let gd = ip.log_posterior_gradient(&down).unwrap().gradient;
        for i in 0..d {
            let fd = (gu[i] - gd[i]) / (2.0 * eps);
            assert!(
                (fd - h[i * d + j]).abs() < 1e-5 * (1.0 + fd.abs()),
                "H[{i},{j}] {} vs {fd}",
                h[i * d + j]
            );
        }
    }
    // The covariance inverts -H and its diagonal gives the sds.
    for i in 0..d {
        for j in 0..d {
            let prod: f64 = (0..d)
                .map(|k| -h[i * d + k] * a.covariance[k * d + j])
                .sum();
            let id = if i == j { 1.0 } else { 0.0 };
            assert!((prod - id).abs() < 1e-9, "(-H C)[{i},{j}] = {prod}");
        }
        assert!((a.std[i] - a.covariance[i * d + i].sqrt()).abs() < 1e-15);
        assert!((a.correlations[i * d + i] - 1.0).abs() < 1e-12);
    }
    // The mode of the posterior: the gradient is zero there.
    let g = ip.log_posterior_gradient(&map).unwrap().gradient;
    assert!(g.iter().all(|x| x.abs() < 1e-8), "{g:?}");
}

/// Each chain holds a gradient workspace while the chains run in parallel:
/// a budget that fits one but not four refuses four chains on four threads.
#[test]
fn the_budget_counts_one_workspace_per_chain_in_flight() {
    let ip = posterior_of("apples/default");
    let one = ip.gradient_bytes() as u64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let params = NutsParams {
        draws: 5,
        tune: 5,
        ..NutsParams::default()
    };
    let run = |budget: u64| {
        pool.install(|| {
            rlsp::memory::with_max_memory(Some(budget), || Nuts::new(params).unwrap().run(&ip))
        })
    };
    let err = run(one * 3).unwrap_err();
    assert!(
        matches!(err, rlsp::CoreError::MemoryBudget { .. })
            && err.to_string().contains("4 NUTS chains"),
        "{err}"
    );
    assert!(run(one * 5).is_ok());
}
