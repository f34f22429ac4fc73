//! Several observations: the joint posterior through the library's front
//! door (problem files, the frame combination, the consistency of
//! theta_frame).

use proptest::prelude::*;
use rlsp::evaluation::{
    evaluate_joint, infer, infer_joint, Combination, EvaluationParams, Method, RlspParams,
    TaskPriorFamily,
};
use rlsp::inference::{JointPosterior, Posterior, TaskPrior};
use rlsp::{InferenceProblem, Initial, JointProblem, Prior, Problem};
use rlsp_core::testing::{finite_difference, random_mdp, reachable_state, relative_error};

proptest! {
    #![proptest_config(crate::seeded::config(32))]

    /// On random MDPs (K of them, each its own size and dynamics), the
    /// joint posterior's gradient equals central differences of its value,
    /// with and without tasks, and its value is the sum of the
    /// observations' likelihoods and the priors.
    #[test]
    fn the_joint_gradient_is_exact_on_random_mdps(
        seed in 0u64..1000, k in 1usize..4, h in 1usize..5, gaussian_tasks in any::<bool>(),
    ) {
        let worlds: Vec<_> = (0..k)
            .map(|i| random_mdp(seed + 7 * i as u64, 5 + i, 2 + i % 2, 3, 2))
            .collect();
        let obs: Vec<_> = worlds
            .iter()
            .map(|m| {
                let s0 = reachable_state(m, 0, h);
                InferenceProblem::new(m, s0, &Initial::Known(0), h, 1.0, Prior::None).unwrap()
            })
            .collect();
        let frame = Prior::Gaussian { mean: vec![0.0; 3], std: 0.5 };
        let tasks = match gaussian_tasks {
            true => TaskPrior::Prior(Prior::Gaussian { mean: vec![0.0; 3], std: 0.8 }),
            false => TaskPrior::Shared,
        };
        let jp = JointPosterior::new(obs.clone(), frame.clone(), tasks.clone()).unwrap();
        let x: Vec<f64> = (0..jp.dim()).map(|i| ((seed + i as u64) as f64).sin() * 0.7).collect();
        let exact = jp.log_posterior_gradient(&x).unwrap();
        let fd = finite_difference(&x, 1e-5, |y| jp.log_posterior(y).unwrap());
        prop_assert!(relative_error(&exact.gradient, &fd, 1e-2) < 1e-5);
        let (f, t) = jp.split(&x).unwrap();
        let mut sum = frame.log_density(&f);
        for (ip, task) in obs.iter().zip(&t) {
            let theta: Vec<f64> = f.iter().zip(task).map(|(a, b)| a + b).collect();
            sum += ip.log_likelihood(&theta).unwrap();
            if let TaskPrior::Prior(p) = &tasks {
                sum += p.log_density(task);
            }
        }
        prop_assert!((sum - exact.log_likelihood).abs() < 1e-9 * sum.abs().max(1.0));
    }
}

/// The shipped problem files of several observations.
const FILES: [&str; 3] = [
    "room-two-doors.toml",
    "room-two-errands.toml",
    "apples-two-people.toml",
];

fn file(i: usize) -> rlsp::FileProblem {
    let path = format!("{}/../../problems/{}", env!("CARGO_MANIFEST_DIR"), FILES[i]);
    rlsp::problem_file::load(&path).unwrap()
}

#[test]
fn one_observation_pooled_is_todays_rlsp() {
    for name in ["room/default", "train/default", "batteries/easy"] {
        let p = Problem::by_name(name).unwrap();
        let params = RlspParams {
            task_prior: TaskPriorFamily::Shared,
            ..Default::default()
        };
        let today = infer(&p, &params).unwrap();
        let joint = infer_joint(&JointProblem::single(p), &params).unwrap();
        assert_eq!(today.theta(), joint.theta_frame.as_slice(), "{name}");
        assert_eq!(today, joint.inference, "{name}");
    }
}

#[test]
fn the_shipped_files_pose_several_observations() {
    for (i, want) in [(0, 2), (1, 2), (2, 2)] {
        let f = file(i);
        let jp = f.joint.as_ref().unwrap();
        assert_eq!(jp.len(), want);
        // The robot's problem is the last observation, scored with
        // theta_spec + theta_frame.
        let truth: Vec<f64> = f
            .problem
            .theta_spec
            .iter()
            .zip(jp.theta_frame_true.as_ref().unwrap())
            .map(|(a, b)| a + b)
            .collect();
        assert_eq!(f.problem.theta_true.as_ref().unwrap(), &truth);
        // Each person left the world in a state of her own.
        let ends: Vec<usize> = jp.observations().iter().map(|o| o.observed_state).collect();
        assert_ne!(ends[0], ends[1], "{}", jp.name);
    }
    // The second errand starts where the first left the world.
    let errands = file(1);
    let jp = errands.joint.unwrap();
    assert_eq!(
        jp.observations()[1].start,
        rlsp::Initial::Known(jp.observations()[0].observed_state)
    );
}

#[test]
fn the_frame_removes_the_conflict_in_the_two_doors_room() {
    let jp = file(0).joint.unwrap();
    let ep = EvaluationParams::default();
    let with = |combination, task_prior| {
        let m = Method::Rlsp(RlspParams {
            combination,
            task_prior,
            ..Default::default()
        });
        evaluate_joint(&jp, &m, &ep).unwrap()
    };
    let frame = with(Combination::Frame { weight: 1.0 }, TaskPriorFamily::Laplace);
    let additive = with(
        Combination::Additive { weight: 1.0 },
        TaskPriorFamily::Laplace,
    );
    let one =
        rlsp::evaluation::evaluate(jp.robot(), &Method::Rlsp(RlspParams::default()), &ep).unwrap();
    assert!(frame.evaluation.score > 0.99, "{}", frame.evaluation.score);
    assert!(one.score < 0.7, "{}", one.score);
    assert!(
        additive.evaluation.score < 0.7,
        "{}",
        additive.evaluation.score
    );
    // The frame's vase weight is negative; each door is its person's task.
    let o = frame.joint.unwrap();
    assert!(o.theta_frame[0] < -0.1, "{:?}", o.theta_frame);
    assert!(
        o.theta_task[0][2] > 0.5 && o.theta_task[1][3] > 0.5,
        "{:?}",
        o.theta_task
    );
    assert_eq!(o.theta_task[0][3], 0.0);
    assert_eq!(o.theta_task[1][2], 0.0);
}

fn bad(text: &str) -> String {
    rlsp::problem_file::parse("x.toml", text)
        .unwrap_err()
        .to_string()
}

const ROOM: &str = "\n.  .  0\n.  V  .\nA  .  .\n";
const ROOM_AT: &str = "\n.  .  A0\n.  V  .\n.  .  .\n";

#[test]
fn bad_sets_of_observations_name_the_observation() {
    let head = "kind = \"room\"\n[theta]\nframe = { \"broken_vases\" = -1.0 }\n";
    let block = |init: &str, obs: &str, h: usize| {
        format!("[[observation]]\nhorizon = {h}\ninitial = \"\"\"{init}\"\"\"\nobserved = \"\"\"{obs}\"\"\"\n")
    };
    // Another room with a second goal: different features.
    let other = "\n0  .  1\n.  V  .\nA  .  .\n";
    let other_at = "\n0  .  A1\n.  V  .\n.  .  .\n";
    let text = format!(
        "{head}{}{}",
        block(ROOM, ROOM_AT, 4),
        block(other, other_at, 4)
    );
    let e = bad(&text);
    assert!(e.contains("observation 1: its features"), "{e}");
    // s_0 unreachable in 1 step.
    let text = format!(
        "{head}{}{}",
        block(ROOM, ROOM_AT, 4),
        block(ROOM, ROOM_AT, 1)
    );
    let e = bad(&text);
    assert!(e.contains("observation 1: "), "{e}");
    assert!(e.contains("reach"), "{e}");
    // No observation at all.
    let e = bad(&format!("observation = []\n{head}"));
    assert!(e.contains("between 1 and"), "{e}");
    // start = "previous" in the first block.
    let text = format!(
        "{head}[[observation]]\nhorizon = 2\nstart = \"previous\"\nobserved = \"\"\"{ROOM_AT}\"\"\"\n"
    );
    assert!(
        bad(&text).contains("observation 0: start = \"previous\" needs"),
        "{}",
        bad(&text)
    );
    // Top-level keys of one observation beside blocks.
    let text = format!("horizon = 3\n{head}{}", block(ROOM, ROOM_AT, 4));
    assert!(bad(&text).contains("`horizon` goes in each [[observation]] block"));
    // theta.frame in a file of one observation.
    let text = format!("kind = \"room\"\nhorizon = 4\ninitial = \"\"\"{ROOM}\"\"\"\nobserved = \"\"\"{ROOM_AT}\"\"\"\n[theta]\nframe = {{ \"broken_vases\" = -1.0 }}\n");
    assert!(bad(&text).contains("theta.frame applies to a file with [[observation]] blocks"));
    // JointProblem::new refuses none.
    assert!(JointProblem::new("x", Vec::new()).is_err());
}
