//! Inputs that once crashed or were taken silently: each is now refused
//! with an error before anything large is allocated.

use rlsp::evaluation::{evaluate, EvaluationParams, Method};
use rlsp::inference::{Nuts, NutsParams};
use rlsp::mdp::{TabularMdp, Transitions};
use rlsp::{InferenceProblem, Prior, Problem};

#[test]
fn a_robot_horizon_whose_tables_do_not_fit_is_refused_before_allocating() {
    let p = Problem::by_name("room/default").unwrap();
    let params = EvaluationParams {
        horizon_states: 1_000_000_000,
        ..Default::default()
    };
    // This once allocated 232 GB for the H x S reward and aborted.
    let e = evaluate(&p, &Method::Spec, &params).unwrap_err();
    assert_eq!(e.option(), Some(rlsp::Opt::RobotHorizon), "{e}");
    assert!(e.to_string().contains("at most 100001"), "{e}");
}

#[test]
fn negative_penalty_weights_are_refused() {
    let p = Problem::by_name("room/default").unwrap();
    let params = EvaluationParams::default();
    for method in [
        Method::Deviation { weight: -1.0 },
        Method::Reachability {
            weight: -0.5,
            baseline: rlsp::penalties::Baseline::Inaction,
        },
    ] {
        let e = evaluate(&p, &method, &params).unwrap_err();
        assert!(e.to_string().contains("must be at least 0"), "{e}");
    }
}

#[test]
fn a_zero_byte_budget_is_refused() {
    let p = Problem::by_name("room/default").unwrap();
    let params = EvaluationParams {
        max_memory: Some(0),
        ..Default::default()
    };
    let e = evaluate(&p, &Method::Spec, &params).unwrap_err();
    assert!(e.to_string().contains("memory budget"), "{e}");
}

#[test]
fn duplicate_feature_names_are_refused() {
    let e = TabularMdp::new(
        2,
        1,
        None,
        Transitions::Deterministic { next: vec![1, 0] },
        vec![1.0, 0.0, 0.0, 1.0],
        vec!["vase".into(), "vase".into()],
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("features 0 and 1 are both `vase`"),
        "{e}"
    );
}

#[test]
fn nuts_with_one_draw_per_chain_reports_nan_rhat() {
    let p = Problem::by_name("room/default").unwrap();
    let ip = InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        &p.start,
        p.horizon,
        1.0,
        Prior::None,
    )
    .unwrap();
    let nuts = Nuts::new(NutsParams {
        draws: 1,
        tune: 20,
        chains: 2,
        ..Default::default()
    })
    .unwrap();
    let samples = nuts.run(&ip).unwrap();
    assert!(samples.summary().rhat.iter().all(|r| r.is_nan()));
}
