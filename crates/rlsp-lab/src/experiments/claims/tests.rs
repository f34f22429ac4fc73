//! Unit tests of the parent module.

use super::*;

fn record(problem: &'static str, start: &'static str, theta: &[f64], score: f64) -> Record {
    Record {
        experiment: "uniform-prior",
        problem,
        method: "rlsp",
        start,
        horizon: 6,
        learning_rate: Some(0.1),
        steps: Some(50),
        prior_std: Some(0.5),
        combination: Some("additive"),
        seed: Some(0),
        weight: Some(1.0),
        robot_horizon: 20,
        living_reward: 1.0,
        robot_temperature: 0.0,
        steps_taken: Some(10),
        converged: Some(true),
        log_likelihood: Some(-1.0),
        acceptance_rate: None,
        ess_bulk_min: None,
        rhat_max: None,
        seconds: None,
        theta_alice: theta.to_vec(),
        theta_final: theta.to_vec(),
        achieved: score,
        best: 1.0,
        score,
        trajectory: Vec::new(),
    }
}

#[test]
fn missing_cells_are_not_measured() {
    for e in Experiment::ALL {
        let claims = check(e, &[]);
        assert!(!claims.is_empty(), "{e:?}");
        assert!(claims.iter().all(|c| c.supported.is_none()), "{e:?}");
    }
}

#[test]
fn the_far_vase_claim_reads_the_scores() {
    let far = |u: f64| {
        let records = [
            record("room/far-vase", "known", &[0.0; 4], 0.559),
            record("room/far-vase", "uniform", &[-0.5, 0.0, 0.0, 0.4], u),
        ];
        let claims = check(Experiment::UniformPrior, &records);
        claims
            .into_iter()
            .find(|c| c.text.starts_with("far-away vase"))
            .unwrap()
            .supported
    };
    assert_eq!(far(1.0), Some(true));
    assert_eq!(far(0.559), Some(false));
}

#[test]
fn a_smaller_negative_weight_is_supported_only_when_smaller() {
    let verdict = |known: f64, uniform: f64| {
        let records = [
            record("room/default", "known", &[known, 0.1, 0.0, 0.3], 1.0),
            record("room/default", "uniform", &[uniform, -0.05, 0.0, 0.4], 1.0),
        ];
        check(Experiment::UniformPrior, &records)[0].supported
    };
    assert_eq!(verdict(-0.26, -0.16), Some(true));
    assert_eq!(verdict(-0.16, -0.26), Some(false));
    assert_eq!(verdict(-0.16, 0.1), Some(false));
}
