//! RLSP on several observations (docs/model.md section 14): the joint
//! posterior over theta_frame and each person's task, and the robot's
//! reward from it.

use super::method::{
    Combination, Inference, InferenceOutcome, Method, RlspParams, TaskPriorFamily,
};
use super::{evaluate, Evaluation, EvaluationParams};
use crate::error::{CoreError, Result};
use crate::inference::{
    laplace, GradientAscent, InferenceProblem, JointPosterior, MetropolisHastings, Nuts, Posterior,
    Prior, PriorFamily, TaskPrior,
};
use crate::JointProblem;

/// What the joint inference found.
#[derive(Clone, Debug, PartialEq)]
pub struct JointOutcome {
    /// theta_frame, `[F]`: the mode or posterior mean, as the inference
    /// chooses.
    pub theta_frame: Vec<f64>,
    /// Each person's task, `[K][F]` (zeros when the tasks are shared).
    pub theta_task: Vec<Vec<f64>>,
    /// The inference's run over the stacked parameter vector (theta_frame,
    /// then the tasks; theta_frame alone when shared).
    pub inference: InferenceOutcome,
}

impl JointOutcome {
    /// Person k's reward, theta_frame + theta_task,k.
    ///
    /// # Panics
    /// If `k` is not an observation's index.
    pub fn person(&self, k: usize) -> Vec<f64> {
        self.theta_frame
            .iter()
            .zip(&self.theta_task[k])
            .map(|(a, b)| a + b)
            .collect()
    }

    /// What `combination` combines with theta_spec: theta_frame for the
    /// frame combination, else the reward of the person in the robot's
    /// observation of `jp`.
    pub fn alice(&self, jp: &JointProblem, combination: &Combination) -> Vec<f64> {
        match combination {
            Combination::Frame { .. } => self.theta_frame.clone(),
            _ => self.person(jp.robot_index()),
        }
    }

    /// Whether gradient ascent converged (`None` for the samplers).
    pub fn converged(&self) -> Option<bool> {
        self.inference
            .ascent()
            .map(|r| r.termination == crate::inference::Termination::Converged)
    }
}

/// The joint posterior RLSP explores: each observation's own start,
/// horizon and temperature; the frame's prior `params.prior` of width
/// `params.prior_std` (centred at the robot's theta_spec for the Bayesian
/// combination, else at 0); the tasks' `params.task_prior`.
///
/// # Errors
/// As [`JointPosterior::new`] and [`InferenceProblem::new`], naming the
/// observation.
pub fn joint_posterior(jp: &JointProblem, params: &RlspParams) -> Result<JointPosterior<'static>> {
    let f = jp.feature_names().len();
    let observations = jp
        .observations()
        .iter()
        .enumerate()
        .map(|(k, p)| {
            InferenceProblem::new(
                p.world.shared_mdp(),
                p.observed_state,
                &p.start,
                p.horizon,
                p.temperature,
                Prior::None,
            )
            .map_err(|e| CoreError::Observation {
                index: k,
                source: Box::new(e),
            })
        })
        .collect::<Result<Vec<_>, CoreError>>()?;
    let centre = match params.combination {
        Combination::Bayesian => jp.robot().theta_spec.clone(),
        _ => vec![0.0; f],
    };
    let frame = params.prior.prior(centre, params.prior_std);
    let family = match params.task_prior {
        TaskPriorFamily::Shared => None,
        TaskPriorFamily::Laplace => Some(PriorFamily::Laplace),
        TaskPriorFamily::Gaussian => Some(PriorFamily::Gaussian),
    };
    let tasks = family.map_or(TaskPrior::Shared, |p| {
        TaskPrior::Prior(p.prior(vec![0.0; f], params.task_prior_std))
    });
    Ok(JointPosterior::new(observations, frame, tasks)?)
}

/// Runs the joint inference: the mode by gradient ascent (proximal steps
/// for a Laplace prior), Laplace around it, the random walk or NUTS, as
/// `params.inference` says.
///
/// # Errors
/// As [`joint_posterior`], and any inference error.
pub fn infer_joint(jp: &JointProblem, params: &RlspParams) -> Result<JointOutcome> {
    let posterior = joint_posterior(jp, params)?;
    let inference = run(&posterior, params.inference)?;
    let (theta_frame, theta_task) = posterior.split(inference.theta())?;
    Ok(JointOutcome {
        theta_frame,
        theta_task,
        inference,
    })
}

/// One inference on any posterior.
pub(crate) fn run(posterior: &impl Posterior, inference: Inference) -> Result<InferenceOutcome> {
    Ok(match inference {
        Inference::GradientAscent(a) => {
            InferenceOutcome::Ascent(GradientAscent::new(a)?.run(posterior, |_, _| {})?)
        }
        Inference::Nuts(n) => {
            let chains = Nuts::new(n)?.run(posterior)?;
            InferenceOutcome::Nuts {
                mean: chains.mean(),
                chains,
            }
        }
        Inference::Laplace(a) => {
            let run = GradientAscent::new(a)?.run(posterior, |_, _| {})?;
            let approximation = laplace(posterior, &run.theta)?;
            InferenceOutcome::Laplace { run, approximation }
        }
        Inference::Sampling(m) => {
            let samples = MetropolisHastings::new(m)?.run(posterior, |_| {})?;
            InferenceOutcome::Sampling {
                mean: samples.mean(),
                samples,
            }
        }
    })
}

/// The robot's theta from a joint outcome: theta_spec plus lambda times
/// the reward of the person in the robot's observation (theta_frame plus
/// her task) for the additive combination, that reward itself for the
/// Bayesian one, and theta_frame plus lambda theta_spec for the frame
/// combination.
///
/// # Errors
/// A non-finite lambda.
pub(crate) fn joint_robot_theta(
    jp: &JointProblem,
    combination: &Combination,
    outcome: &JointOutcome,
) -> Result<Vec<f64>> {
    combination.combine(&jp.robot().theta_spec, &outcome.alice(jp, combination))
}

/// Posterior draws of theta_frame, row-major `[i, f]` (the frame's
/// columns of [`super::posterior_draws`]'s), for the conflict report;
/// `None` for gradient ascent.
pub fn frame_draws(outcome: &JointOutcome, laplace_draws: usize, seed: u64) -> Option<Vec<f64>> {
    let all = super::posterior_draws(&outcome.inference, laplace_draws, seed)?;
    let f = outcome.theta_frame.len();
    let dim = outcome.inference.theta().len();
    Some(
        all.chunks(dim)
            .flat_map(|row| row[..f].iter().copied())
            .collect(),
    )
}

/// An evaluation on a joint problem, with the joint inference when the
/// method is RLSP.
#[derive(Clone, Debug, PartialEq)]
pub struct JointEvaluation {
    /// The robot's evaluation in its observation's world.
    pub evaluation: Evaluation,
    /// RLSP's joint inference.
    pub joint: Option<JointOutcome>,
}

/// Whether RLSP with `params` reads `k` observations through the joint
/// posterior: with several observations, or with the frame combination
/// (which needs the frame even of one).
pub fn is_joint(k: usize, params: &RlspParams) -> bool {
    k > 1 || matches!(params.combination, Combination::Frame { .. })
}

/// Scores a method on a joint problem: the robot acts in the last
/// observation's world; RLSP reads every observation through the joint
/// posterior (even one: see [`is_joint`] for when a front end reads a
/// problem jointly) and plans with `joint_robot_theta`; the other
/// methods see the robot's observation alone.
///
/// # Errors
/// As [`evaluate`] and [`infer_joint`]; a risk other than the mean (the
/// cautious robot reads one observation's posterior).
pub fn evaluate_joint(
    jp: &JointProblem,
    method: &Method,
    params: &EvaluationParams,
) -> Result<JointEvaluation> {
    let robot = jp.robot();
    let Method::Rlsp(rp) = method else {
        return Ok(JointEvaluation {
            evaluation: evaluate(robot, method, params)?,
            joint: None,
        });
    };
    if rp.risk != super::Risk::Mean {
        return Err(crate::error::invalid(
            crate::Opt::Risk,
            "mean when observations are read jointly (the cautious robot reads one observation's posterior)",
            rp.risk.name(),
        ).into());
    }
    crate::memory::with_max_memory(params.max_memory, || {
        robot.true_theta()?;
        let outcome = infer_joint(jp, rp)?;
        let theta = joint_robot_theta(jp, &rp.combination, &outcome)?;
        let mut evaluation = evaluate(robot, &Method::Theta(theta), params)?;
        evaluation.method = method.name();
        Ok(JointEvaluation {
            evaluation,
            joint: Some(outcome),
        })
    })
}
