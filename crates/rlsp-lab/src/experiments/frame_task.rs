//! The frame-task experiment (docs/model.md section 14): on the shipped
//! problems of several observations, the robot's score with theta_spec
//! alone, with the paper's additive combination on its own observation,
//! on every observation pooled under one reward, and with the frame
//! combination; and the consistency of theta_frame as the number of people
//! grows.

use super::Scale;
use rand::{Rng, SeedableRng};
use rlsp::evaluation::{
    evaluate, evaluate_joint, infer_joint, Combination, EvaluationParams, Inference, Method,
    RlspParams, TaskPriorFamily,
};
use rlsp::inference::GradientAscentParams;
use rlsp::planning::{rollout, value_iteration, Reward};
use rlsp::{JointProblem, Problem, Result};
use std::sync::Arc;

/// The shipped problems of several observations, (path, text).
pub const FRAME_TASK_FILES: [(&str, &str); 3] = [
    (
        "problems/room-two-doors.toml",
        include_str!("../../../../problems/room-two-doors.toml"),
    ),
    (
        "problems/room-two-errands.toml",
        include_str!("../../../../problems/room-two-errands.toml"),
    ),
    (
        "problems/apples-two-people.toml",
        include_str!("../../../../problems/apples-two-people.toml"),
    ),
];

/// The numbers of people of the consistency table.
pub const CONSISTENCY_PEOPLE: [usize; 5] = [1, 2, 4, 8, 16];

/// Gradient-ascent steps of the experiment's inferences, single and joint
/// alike: the joint default ([`rlsp::evaluation::JOINT_STEPS`]), which a
/// joint posterior over (K + 1) F numbers needs to converge (each run
/// reports whether it did).
pub const FRAME_TASK_STEPS: usize = rlsp::evaluation::JOINT_STEPS;

/// The seeds of the consistency table at `scale`.
pub fn consistency_seeds(scale: Scale) -> std::ops::Range<u64> {
    match scale {
        Scale::Published => 0..10,
        Scale::Smoke => 0..2,
    }
}

/// One problem's row.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTaskRow {
    /// The problem's name.
    pub problem: String,
    /// K.
    pub observations: usize,
    /// Feature names.
    pub feature_names: Vec<String>,
    /// Score planning with theta_spec alone.
    pub spec: f64,
    /// Score of the paper's RLSP (additive) on the robot's observation
    /// alone (with the experiment's [`FRAME_TASK_STEPS`] steps, as every
    /// robot here).
    pub additive_one: f64,
    /// Score of the additive combination on every observation pooled under
    /// one reward (`--task-prior shared`).
    pub additive_pooled: f64,
    /// Score of the frame combination (theta_frame + theta_spec).
    pub frame: f64,
    /// The recovered theta_frame.
    pub theta_frame: Vec<f64>,
    /// The true frame.
    pub theta_frame_true: Vec<f64>,
    /// Whether the frame's gradient ascent converged.
    pub converged: bool,
}

fn ascent(scale: Scale) -> Inference {
    Inference::GradientAscent(GradientAscentParams {
        max_steps: match scale {
            Scale::Published => FRAME_TASK_STEPS,
            Scale::Smoke => 1,
        },
        ..Default::default()
    })
}

/// The experiment's RLSP settings: `tasks` and `combination`, the
/// library's defaults otherwise.
fn params(scale: Scale, tasks: TaskPriorFamily, combination: Combination) -> RlspParams {
    RlspParams {
        task_prior: tasks,
        combination,
        inference: ascent(scale),
        ..Default::default()
    }
}

/// The frame robot's settings: Laplace tasks, theta_frame + theta_spec.
fn frame_params(scale: Scale) -> RlspParams {
    params(
        scale,
        TaskPriorFamily::Laplace,
        Combination::Frame { weight: 1.0 },
    )
}

/// Scores the four robots on `jp` and reads its theta_frame.
///
/// # Errors
/// Any inference or evaluation error; a problem without a true frame.
pub fn frame_task_row(jp: &JointProblem, scale: Scale) -> Result<FrameTaskRow> {
    let ep = EvaluationParams::default();
    let robot = jp.robot();
    let additive = Combination::Additive { weight: 1.0 };
    let pooled = evaluate_joint(
        jp,
        &Method::Rlsp(params(scale, TaskPriorFamily::Shared, additive)),
        &ep,
    )?;
    let framed = evaluate_joint(jp, &Method::Rlsp(frame_params(scale)), &ep)?;
    let outcome = framed.joint.as_ref().expect("RLSP's joint evaluation");
    let one = evaluate(
        robot,
        &Method::Rlsp(RlspParams {
            inference: ascent(scale),
            ..Default::default()
        }),
        &ep,
    )?;
    Ok(FrameTaskRow {
        problem: jp.name.clone(),
        observations: jp.len(),
        feature_names: jp.feature_names().to_vec(),
        spec: evaluate(robot, &Method::Spec, &ep)?.score,
        additive_one: one.score,
        additive_pooled: pooled.evaluation.score,
        frame: framed.evaluation.score,
        theta_frame: outcome.theta_frame.clone(),
        theta_frame_true: jp.theta_frame_true.clone().ok_or_else(|| {
            rlsp::RlspError::MissingTrueReward {
                problem: jp.name.clone(),
            }
        })?,
        converged: outcome.converged() == Some(true),
    })
}

impl FrameTaskRow {
    /// ||theta_frame - true frame||_2.
    pub fn frame_error(&self) -> f64 {
        distance(&self.theta_frame, &self.theta_frame_true)
    }
}

/// The Euclidean distance between two thetas.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// One cell of the consistency table.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistencyRow {
    /// The number of people.
    pub people: usize,
    /// The seed of their tasks and trajectories.
    pub seed: u64,
    /// ||theta_frame - true frame||_2.
    pub error: f64,
    /// Whether the joint gradient ascent converged.
    pub converged: bool,
}

/// The world of the consistency table: the first room of
/// `problems/room-two-doors.toml`, its start and horizon, and its true
/// frame (vases are bad).
fn consistency_world() -> Result<(Problem, Vec<f64>)> {
    let (path, text) = FRAME_TASK_FILES[0];
    let file = rlsp::problem_file::parse(path, text).map_err(|e| rlsp::CoreError::Unsupported {
        reason: e.to_string(),
    })?;
    let jp = file.joint.expect("a file of observations");
    let frame = jp.theta_frame_true.clone().expect("a true frame");
    Ok((jp.observations()[0].clone(), frame))
}

/// K people sharing the true frame, each with a random sparse task (one
/// goal, weight +2 or -2, drawn by `seed`), each observed at the end of a
/// trajectory drawn from Alice's own model (soft value iteration at her
/// temperature) from the room's start, with the true frame and tasks.
///
/// # Errors
/// Planning errors.
pub fn sampled_people(people: usize, seed: u64) -> Result<JointProblem> {
    let (base, frame) = consistency_world()?;
    let mdp = base.world.shared_mdp();
    let goals: Vec<usize> = (0..mdp.n_features())
        .filter(|&i| mdp.feature_names()[i].starts_with("at_goal"))
        .collect();
    let start = base.initial_state().expect("a known start");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut observations = Vec::with_capacity(people);
    let mut tasks = Vec::with_capacity(people);
    for k in 0..people {
        let mut task = vec![0.0; mdp.n_features()];
        // A zero-mean task (the model's: tasks scatter around nothing), so
        // that what all people share is the frame alone.
        let sign = if rng.random::<bool>() { 2.0 } else { -2.0 };
        task[goals[rng.random_range(0..goals.len())]] = sign;
        let theta: Vec<f64> = frame.iter().zip(&task).map(|(a, b)| a + b).collect();
        let reward = mdp.reward(&theta)?;
        let policy = value_iteration(
            &mdp,
            Reward::Stationary(&reward),
            base.horizon,
            base.temperature,
        )?;
        let path = rollout(&mdp, &policy, start, &mut rng)?;
        observations.push(Problem {
            name: format!("person {k}"),
            world: Arc::clone(&base.world),
            observed_state: *path.states.last().expect("a trajectory has a state"),
            ..base.clone()
        });
        tasks.push(task);
    }
    let mut jp = JointProblem::new(format!("{people} people, seed {seed}"), observations)?;
    jp.theta_frame_true = Some(frame);
    jp.theta_task_true = Some(tasks);
    Ok(jp)
}

/// The consistency table: for each K and seed, the error of theta_frame
/// (the joint MAP, Laplace tasks) against the truth.
///
/// # Errors
/// Any inference error.
pub fn consistency(people: &[usize], scale: Scale) -> Result<Vec<ConsistencyRow>> {
    let mut out = Vec::new();
    let task = rlsp::progress::Task::start(
        "frame-task: consistency cells",
        (people.len() * consistency_seeds(scale).count()) as u64,
    );
    for &k in people {
        for seed in consistency_seeds(scale) {
            let jp = sampled_people(k, seed)?;
            let outcome = infer_joint(&jp, &frame_params(scale))?;
            let frame = jp.theta_frame_true.as_deref().expect("a true frame");
            out.push(ConsistencyRow {
                people: k,
                seed,
                error: distance(&outcome.theta_frame, frame),
                converged: outcome.converged() == Some(true),
            });
            task.advance(1);
        }
    }
    Ok(out)
}

/// The mean error per number of people, in the order of `rows`.
pub fn mean_errors(rows: &[ConsistencyRow]) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64, usize)> = Vec::new();
    for r in rows {
        match out.iter_mut().find(|(k, _, _)| *k == r.people) {
            Some(e) => {
                e.1 += r.error;
                e.2 += 1;
            }
            None => out.push((r.people, r.error, 1)),
        }
    }
    out.into_iter().map(|(k, s, n)| (k, s / n as f64)).collect()
}
