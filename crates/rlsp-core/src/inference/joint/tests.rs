//! Unit tests of the joint posterior.

use super::*;
use crate::inference::{GradientAscent, GradientAscentParams, Initial, Nuts, NutsParams};
use crate::testing::{finite_difference, random_mdp, reachable_state, relative_error};
use crate::TabularMdp;

const F: usize = 3;

fn mdps(k: usize) -> Vec<TabularMdp> {
    (0..k)
        .map(|i| random_mdp(10 + i as u64, 9 + i, 3, F, 2))
        .collect()
}

fn observation(mdp: &TabularMdp, horizon: usize) -> InferenceProblem<'_> {
    let observed = reachable_state(mdp, 0, horizon);
    InferenceProblem::new(mdp, observed, &Initial::Known(0), horizon, 1.0, Prior::None).unwrap()
}

fn gaussian(std: f64) -> Prior {
    Prior::Gaussian {
        mean: vec![0.0; F],
        std,
    }
}

#[test]
fn the_joint_gradient_equals_central_differences() {
    let worlds = mdps(3);
    let obs: Vec<_> = worlds.iter().map(|m| observation(m, 4)).collect();
    for tasks in [TaskPrior::Shared, TaskPrior::Prior(gaussian(0.3))] {
        let jp = JointPosterior::new(obs.clone(), gaussian(0.5), tasks).unwrap();
        let x: Vec<f64> = (0..jp.dim()).map(|i| 0.3 * (i as f64).sin()).collect();
        let exact = jp.log_posterior_gradient(&x).unwrap();
        let fd = finite_difference(&x, 1e-5, |y| jp.log_posterior(y).unwrap());
        let err = relative_error(&exact.gradient, &fd, 1e-3);
        assert!(err < 1e-6, "relative error {err}");
        assert!((exact.log_likelihood - jp.log_posterior(&x).unwrap()).abs() < 1e-12);
    }
}

#[test]
fn the_split_gradient_is_each_observations_own() {
    let worlds = mdps(2);
    let obs: Vec<_> = worlds.iter().map(|m| observation(m, 3)).collect();
    let jp = JointPosterior::new(obs.clone(), gaussian(0.5), TaskPrior::Shared).unwrap();
    let frame = [0.2, -0.4, 0.1];
    let tasks = [0.5, 0.0, 0.0, 0.0, -0.3, 0.7];
    let (log_p, g_frame, g_tasks) = jp.log_likelihood_gradient(&frame, &tasks).unwrap();
    let mut sum = 0.0;
    for (k, ip) in obs.iter().enumerate() {
        let theta: Vec<f64> = (0..F).map(|i| frame[i] + tasks[k * F + i]).collect();
        let one = ip
            .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
            .unwrap();
        sum += one.log_likelihood;
        assert_eq!(&g_tasks[k * F..(k + 1) * F], one.gradient.as_slice());
    }
    assert!((log_p - sum).abs() < 1e-12);
    let fd = finite_difference(&frame, 1e-5, |y| {
        jp.log_likelihood_gradient(y, &tasks).unwrap().0
    });
    assert!(relative_error(&g_frame, &fd, 1e-3) < 1e-6);
    assert!(jp.log_likelihood_gradient(&frame, &tasks[..F]).is_err());
}

#[test]
fn one_observation_with_the_frame_prior_alone_is_todays_posterior() {
    let mdp = random_mdp(3, 12, 3, F, 2);
    let observed = reachable_state(&mdp, 0, 5);
    let single =
        InferenceProblem::new(&mdp, observed, &Initial::Known(0), 5, 1.0, gaussian(0.5)).unwrap();
    let jp =
        JointPosterior::new(vec![observation(&mdp, 5)], gaussian(0.5), TaskPrior::Shared).unwrap();
    let ascent = GradientAscent::new(GradientAscentParams::default()).unwrap();
    let a = ascent.run(&single, |_, _| {}).unwrap();
    let b = ascent.run(&jp, |_, _| {}).unwrap();
    assert_eq!(a, b);
    let nuts = Nuts::new(NutsParams {
        draws: 50,
        tune: 50,
        chains: 2,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(nuts.run(&single).unwrap(), nuts.run(&jp).unwrap());
}

#[test]
fn a_task_the_data_do_not_ask_for_is_exactly_zero() {
    // Two observations of the same world and the same state: whatever
    // they share is the frame's; Laplace tasks of a small scale stay at 0
    // under the proximal steps.
    let mdp = random_mdp(5, 10, 3, F, 2);
    let obs = vec![observation(&mdp, 4), observation(&mdp, 4)];
    let laplace = Prior::Laplace {
        mean: vec![0.0; F],
        scale: 0.05,
    };
    let jp = JointPosterior::new(obs, gaussian(0.5), TaskPrior::Prior(laplace)).unwrap();
    let params = GradientAscentParams {
        max_steps: 400,
        ..Default::default()
    };
    let run = GradientAscent::new(params)
        .unwrap()
        .run(&jp, |_, _| {})
        .unwrap();
    let (frame, tasks) = jp.split(&run.theta).unwrap();
    assert!(tasks.iter().flatten().all(|&t| t == 0.0), "{tasks:?}");
    assert!(frame.iter().any(|&f| f.abs() > 0.01), "{frame:?}");
    assert_eq!(run.termination, crate::inference::Termination::Converged);
}

#[test]
fn bad_sets_of_observations_name_the_observation() {
    let err = JointPosterior::new(Vec::new(), gaussian(0.5), TaskPrior::Shared).unwrap_err();
    assert!(err.to_string().contains("number of observations"), "{err}");
    let a = random_mdp(1, 8, 2, F, 2);
    let b = random_mdp(2, 8, 2, F + 1, 2);
    let ob = InferenceProblem::new(&b, 1, &Initial::Known(0), 1, 1.0, Prior::None).unwrap();
    let err = JointPosterior::new(
        vec![observation(&a, 2), ob],
        gaussian(0.5),
        TaskPrior::Shared,
    )
    .unwrap_err();
    assert!(
        matches!(err, CoreError::Observation { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().starts_with("observation 1: "), "{err}");
    // State 2 of a chain 0 -> 1 -> 1 is never reached.
    let chain = TabularMdp::new(
        3,
        1,
        0,
        crate::mdp::Transitions::Deterministic {
            next: vec![1, 1, 1],
        },
        vec![0.0, 1.0, 2.0],
        vec!["x".into()],
    )
    .unwrap();
    let at = |s| InferenceProblem::new(&chain, s, &Initial::Known(0), 1, 1.0, Prior::None).unwrap();
    let flat = Prior::Gaussian {
        mean: vec![0.0],
        std: 1.0,
    };
    let err = JointPosterior::new(vec![at(1), at(2)], flat, TaskPrior::Shared).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("observation 1: s_0 is unreachable"),
        "{err}"
    );
}
