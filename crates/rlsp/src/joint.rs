//! Several observations of one world's people (docs/model.md section 14):
//! each observation is a [`Problem`] of its own (its MDP, start, horizon,
//! s_0), all with the same features; what everyone keeps (the frame) is
//! inferred apart from what each person wanted (the task) by
//! [`crate::evaluation::infer_joint`].

use crate::error::{CoreError, Result};
use crate::Problem;

/// K observations and the robot's place among them.
///
/// The robot acts in the last observation's world, from its s_0 (in a
/// sequence of observations of one world, the latest), with that
/// problem's theta_spec, and is scored with its theta_true.
#[derive(Clone, Debug)]
pub struct JointProblem {
    /// The name in output.
    pub name: String,
    /// The observations, in order (at least one); the robot acts in the
    /// last.
    observations: Vec<Problem>,
    /// The true frame, where known (a problem file's `[theta] frame`).
    pub theta_frame_true: Option<Vec<f64>>,
    /// Each person's true task, where known (an observation's `task`).
    pub theta_task_true: Option<Vec<Vec<f64>>>,
}

impl JointProblem {
    /// Checks that there is at least one observation and that every
    /// observation has observation 0's feature names, in its order.
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] for none; [`CoreError::Observation`]
    /// naming the first observation whose features differ.
    pub fn new(name: impl Into<String>, observations: Vec<Problem>) -> Result<Self> {
        let Some(first) = observations.first() else {
            return Err(CoreError::OutOfRange {
                what: "number of observations",
                bound: "at least 1".into(),
                value: 0.0,
            }
            .into());
        };
        let names = first.mdp().feature_names();
        for (k, p) in observations.iter().enumerate().skip(1) {
            let own = p.mdp().feature_names();
            if own != names {
                return Err(CoreError::Observation {
                    index: k,
                    source: Box::new(CoreError::Unsupported {
                        reason: format!(
                            "its features [{}] are not observation 0's [{}]; every observation needs the same feature names in the same order",
                            own.join(", "),
                            names.join(", ")
                        ),
                    }),
                }.into());
            }
        }
        Ok(Self {
            name: name.into(),
            observations,
            theta_frame_true: None,
            theta_task_true: None,
        })
    }

    /// One observation, as a joint problem of K = 1.
    pub fn single(problem: Problem) -> Self {
        Self {
            name: problem.name.clone(),
            observations: vec![problem],
            theta_frame_true: None,
            theta_task_true: None,
        }
    }

    /// K.
    pub fn len(&self) -> usize {
        self.observations.len()
    }

    /// Never true: [`JointProblem::new`] refuses none.
    pub fn is_empty(&self) -> bool {
        self.observations.is_empty()
    }

    /// The observations, in order.
    pub fn observations(&self) -> &[Problem] {
        &self.observations
    }

    /// The same observations with `theta_true` as the robot's true reward
    /// (its observation's).
    ///
    /// # Errors
    /// A theta of the wrong length or not finite.
    pub fn with_robot_truth(mut self, theta_true: Vec<f64>) -> Result<Self> {
        let robot = self
            .observations
            .last_mut()
            .expect("a joint problem has at least one observation");
        robot.mdp().check_theta(&theta_true)?;
        robot.theta_true = Some(theta_true);
        Ok(self)
    }

    /// The problem the robot acts in: the last observation.
    pub fn robot(&self) -> &Problem {
        self.observations
            .last()
            .expect("a joint problem has at least one observation")
    }

    /// The robot's index among the observations (the last).
    pub fn robot_index(&self) -> usize {
        self.observations.len() - 1
    }

    /// The feature names every observation shares.
    pub fn feature_names(&self) -> &[String] {
        self.observations[0].mdp().feature_names()
    }
}
