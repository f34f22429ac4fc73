//! Soft evaluation (docs/model.md section 6): the robot plans with soft value
//! iteration at a temperature, and the score's denominator is the soft
//! policy for theta_true at the same temperature.

use rlsp::evaluation::{
    evaluate, evaluate_temperatures, EvaluationParams, Method, RlspParams, SOFT_TEMPERATURES,
};
use rlsp::Problem;

#[test]
fn the_true_reward_scores_one_at_every_temperature() {
    // On batteries/easy theta_spec = theta_true, so "spec" plans exactly as
    // the reference does: a score of 1 at every temperature. Against the
    // hard-optimal policy a soft robot would score below 1.
    let p = Problem::by_name("batteries/easy").unwrap();
    assert_eq!(Some(&p.theta_spec), p.theta_true.as_ref());
    let params = EvaluationParams::default();
    let e = evaluate_temperatures(&p, &Method::Spec, &params, &SOFT_TEMPERATURES).unwrap();
    assert_eq!(e.len(), 6);
    for (e, t) in e.iter().zip(SOFT_TEMPERATURES) {
        assert!(
            (e.score - 1.0).abs() < 1e-12,
            "temperature {t}: {}",
            e.score
        );
    }
    let hard = &e[0];
    for soft in &e[1..] {
        assert!(
            soft.best < hard.best,
            "a soft robot collects less true reward"
        );
    }
}

#[test]
fn a_sweep_equals_one_evaluation_per_temperature() {
    let p = Problem::by_name("room/default").unwrap();
    let method = Method::Rlsp(RlspParams::default());
    let params = EvaluationParams::default();
    let temps = [0.0, 0.5, 5.0];
    let sweep = evaluate_temperatures(&p, &method, &params, &temps).unwrap();
    for (e, t) in sweep.iter().zip(temps) {
        let one = evaluate(
            &p,
            &method,
            &EvaluationParams {
                temperature: t,
                ..params
            },
        )
        .unwrap();
        assert_eq!(e.score, one.score, "temperature {t}");
    }
    // Temperature 0 is Table 1's RLSP score on room/default (1.000).
    assert!((sweep[0].score - 1.0).abs() < 0.005);
}

#[test]
fn bad_robot_temperatures_are_errors() {
    let p = Problem::by_name("room/default").unwrap();
    let at = |temperature| EvaluationParams {
        temperature,
        ..EvaluationParams::default()
    };
    // Each names the option to change.
    for t in [-1.0, f64::NAN, f64::INFINITY, 1e-310] {
        let e = evaluate(&p, &Method::Spec, &at(t)).unwrap_err();
        assert_eq!(e.option(), Some(rlsp::Opt::RobotTemperature), "{t}: {e}");
    }
    let e = evaluate_temperatures(
        &p,
        &Method::Spec,
        &EvaluationParams::default(),
        &[0.0, f64::INFINITY],
    )
    .unwrap_err();
    assert_eq!(e.option(), Some(rlsp::Opt::RobotTemperature), "{e}");
}
