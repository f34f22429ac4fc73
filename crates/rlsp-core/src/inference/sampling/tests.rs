//! Unit tests of the parent module.

use super::*;

fn params(samples: usize, burn_in: usize, step_size: f64) -> MetropolisHastingsParams {
    MetropolisHastingsParams {
        samples,
        burn_in,
        step_size,
        seed: 0,
    }
}

#[test]
fn defaults_are_the_papers() {
    // docs/model.md section 4: 10,000 samples, 1,000 burn-in, step 0.01.
    let p = MetropolisHastingsParams::default();
    assert_eq!(
        (p.samples, p.burn_in, p.step_size, p.seed),
        (10_000, 1_000, 0.01, 0)
    );
    assert!(MetropolisHastings::new(p).is_ok());
}

#[test]
fn zero_samples_are_rejected() {
    let e = MetropolisHastings::new(params(0, 0, 0.01)).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::OutOfRange {
                what: "number of samples",
                ..
            }
        ),
        "{e}"
    );
    let e = MetropolisHastings::new(params(MAX_SAMPLES + 1, 0, 0.01)).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::OutOfRange {
                what: "number of samples",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn burn_in_must_leave_samples() {
    let e = MetropolisHastings::new(params(100, 20_000, 0.01)).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::OutOfRange {
                what: "burn-in",
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("less than the number of samples (100)"),
        "{e}"
    );
    assert!(MetropolisHastings::new(params(100, 100, 0.01)).is_err());
    assert!(MetropolisHastings::new(params(100, 99, 0.01)).is_ok());
}

#[test]
fn step_size_must_be_positive() {
    for s in [0.0, -1.0] {
        let e = MetropolisHastings::new(params(10, 0, s)).unwrap_err();
        assert!(
            matches!(
                e,
                CoreError::OutOfRange {
                    what: "step size",
                    ..
                }
            ),
            "{e}"
        );
    }
}

#[test]
fn step_size_must_be_finite() {
    for s in [f64::NAN, f64::INFINITY] {
        let e = MetropolisHastings::new(params(10, 0, s)).unwrap_err();
        assert!(
            matches!(
                e,
                CoreError::NonFinite {
                    what: "step size",
                    ..
                }
            ),
            "{e}"
        );
    }
}

#[test]
fn the_chain_starts_at_a_tenth_of_a_prior_draw() {
    // Moments of 0.1 X: Gaussian(m, s): mean 0.1 m, variance 0.01 s^2;
    // Laplace(m, b): mean 0.1 m, variance 0.01 * 2 b^2.
    let n = 20_000;
    let moments = |prior: &Prior| {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let x: Vec<f64> = (0..n)
            .map(|_| initial_theta(prior, 1, &mut rng)[0])
            .collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        (mean, var)
    };
    let (m, v) = moments(&Prior::Gaussian {
        mean: vec![2.0],
        std: 0.5,
    });
    assert!(
        (m - 0.2).abs() < 0.002 && (v / 0.0025 - 1.0).abs() < 0.05,
        "{m} {v}"
    );
    let (m, v) = moments(&Prior::Laplace {
        mean: vec![2.0],
        scale: 0.5,
    });
    assert!(
        (m - 0.2).abs() < 0.002 && (v / 0.005 - 1.0).abs() < 0.08,
        "{m} {v}"
    );
    // No prior: the published code's 0.01 * N(0, I).
    let (m, v) = moments(&Prior::None);
    assert!(m.abs() < 0.0005 && (v / 1e-4 - 1.0).abs() < 0.05, "{m} {v}");
}

#[test]
fn ess_of_independent_draws_is_about_n() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x: Vec<f64> = (0..4000).map(|_| StandardNormal.sample(&mut rng)).collect();
    let ess = effective_sample_size(&x);
    assert!((3000.0..5000.0).contains(&ess), "{ess}");
    assert_eq!(effective_sample_size(&[2.0; 10]), 1.0);
}

#[test]
fn ess_of_an_ar1_chain_matches_its_closed_form() {
    // AR(1) with coefficient phi has integrated autocorrelation time
    // (1 + phi) / (1 - phi): 19 for phi = 0.9.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let phi: f64 = 0.9;
    let mut x = vec![0.0f64; 200_000];
    for i in 1..x.len() {
        let z: f64 = StandardNormal.sample(&mut rng);
        x[i] = phi * x[i - 1] + z;
    }
    let tau = x.len() as f64 / effective_sample_size(&x);
    assert!((tau - 19.0).abs() < 2.0, "tau = {tau}");
}
