//! Gradient ascent on the log posterior (the paper's optimiser).

use super::Posterior;
use crate::error::{finite, CoreError, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Where gradient ascent starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Init {
    /// theta = 0.
    Zero,
    /// theta = 0.01 * N(0, I) from a ChaCha8 generator with this seed.
    Random {
        /// The seed.
        seed: u64,
    },
}

/// Settings of [`GradientAscent`]; `Default` is the paper's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientAscentParams {
    /// Step size (0.1).
    pub learning_rate: f64,
    /// Most steps (50).
    pub max_steps: usize,
    /// Stop after a step whose gradient norm is below this (1e-3).
    pub tolerance: f64,
    /// Starting point (random with seed 0).
    pub init: Init,
}

impl Default for GradientAscentParams {
    fn default() -> Self {
        Self {
            learning_rate: 0.1,
            max_steps: 50,
            tolerance: 1e-3,
            init: Init::Random { seed: 0 },
        }
    }
}

/// Why gradient ascent stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// A gradient norm fell below the tolerance.
    Converged,
    /// `max_steps` were taken.
    MaxSteps,
}

/// One step of the optimiser, recorded at the theta the gradient was taken.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    /// Step number, from 1.
    pub step: usize,
    /// log p(s_0 | theta) + log p(theta) before the step.
    pub log_posterior: f64,
    /// Euclidean norm of the gradient used.
    pub gradient_norm: f64,
}

/// The result of an inference run.
#[derive(Clone, Debug, PartialEq)]
pub struct InferenceResult {
    /// The inferred theta_Alice.
    pub theta: Vec<f64>,
    /// log p(s_0 | theta) at the final theta (no prior).
    pub log_likelihood: f64,
    /// One record per step taken.
    pub trace: Vec<StepRecord>,
    /// Why it stopped.
    pub termination: Termination,
}

/// Plain gradient ascent: theta <- theta + lr * grad, then stop if
/// |grad| < tolerance (docs/model.md section 3).
#[derive(Clone, Debug)]
pub struct GradientAscent {
    params: GradientAscentParams,
}

impl GradientAscent {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] / [`CoreError::NonFinite`] for a learning
    /// rate that is not positive, a negative tolerance or zero steps.
    pub fn new(params: GradientAscentParams) -> Result<Self> {
        finite("learning rate", params.learning_rate)?;
        finite("tolerance", params.tolerance)?;
        if params.learning_rate <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "learning rate",
                bound: "positive".into(),
                value: params.learning_rate,
            });
        }
        if params.tolerance < 0.0 {
            return Err(CoreError::OutOfRange {
                what: "tolerance",
                bound: "at least 0".into(),
                value: params.tolerance,
            });
        }
        if params.max_steps == 0 || params.max_steps > 1_000_000 {
            return Err(CoreError::OutOfRange {
                what: "steps",
                bound: "between 1 and 1000000".into(),
                value: params.max_steps as f64,
            });
        }
        Ok(Self { params })
    }

    /// The starting theta for `n_features` features.
    pub fn initial_theta(&self, n_features: usize) -> Vec<f64> {
        match self.params.init {
            Init::Zero => vec![0.0; n_features],
            Init::Random { seed } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (0..n_features)
                    .map(|_| 0.01 * Distribution::<f64>::sample(&StandardNormal, &mut rng))
                    .collect::<Vec<f64>>()
            }
        }
    }

    /// Runs gradient ascent on the log posterior (one observation's
    /// [`super::InferenceProblem`] or any other [`Posterior`]). Where the
    /// posterior takes part of its prior by a proximal step
    /// ([`Posterior::proximal`]) each step is a proximal-gradient step and
    /// the norm recorded and tested is that of the step divided by the
    /// learning rate (the gradient mapping's); otherwise it is the
    /// gradient's.
    ///
    /// `observer` sees every step as it is taken (for progress display).
    ///
    /// # Errors
    /// Any error of [`Posterior::log_posterior_gradient`], such as an
    /// unreachable observed state.
    pub fn run<P: Posterior>(
        &self,
        problem: &P,
        mut observer: impl FnMut(&StepRecord, &[f64]),
    ) -> Result<InferenceResult> {
        let mut theta = self.initial_theta(problem.dim());
        let lr = self.params.learning_rate;
        // Each coordinate's step: lr, or lr times the posterior's scale.
        let steps: Option<Vec<f64>> = problem
            .step_scales()
            .map(|c| c.iter().map(|c| lr * c).collect());
        let mut before = vec![0.0; theta.len()];
        let mut trace = Vec::new();
        let mut termination = Termination::MaxSteps;
        let task = crate::progress::Task::start(
            "gradient ascent (steps, at most)",
            self.params.max_steps as u64,
        );
        for step in 1..=self.params.max_steps {
            task.advance(1);
            let lg = problem
                .ascent_gradient(&theta)
                .map_err(|e| self.diverged(step - 1, &theta, e))?;
            before.copy_from_slice(&theta);
            match &steps {
                None => {
                    for (t, g) in theta.iter_mut().zip(&lg.gradient) {
                        *t += lr * g;
                    }
                }
                Some(steps) => {
                    for ((t, g), h) in theta.iter_mut().zip(&lg.gradient).zip(steps) {
                        *t += h * g;
                    }
                }
            }
            let step_at = |i: usize| steps.as_ref().map_or(lr, |s| s[i]);
            let gradient_norm = if problem.proximal(&mut theta, &step_at) {
                theta
                    .iter()
                    .zip(&before)
                    .enumerate()
                    .map(|(i, (a, b))| ((a - b) / step_at(i)).powi(2))
                    .sum::<f64>()
                    .sqrt()
            } else {
                lg.gradient.iter().map(|g| g * g).sum::<f64>().sqrt()
            };
            let record = StepRecord {
                step,
                log_posterior: lg.log_likelihood,
                gradient_norm,
            };
            observer(&record, &theta);
            trace.push(record);
            if gradient_norm < self.params.tolerance {
                termination = Termination::Converged;
                break;
            }
        }
        let log_likelihood = problem
            .log_likelihood(&theta)
            .map_err(|e| self.diverged(trace.len(), &theta, e))?;
        Ok(InferenceResult {
            theta,
            log_likelihood,
            trace,
            termination,
        })
    }

    /// `err`, raised at a theta reached after `steps` steps, as
    /// [`CoreError::Diverged`] when it is a numeric failure. The starting
    /// theta was evaluated without error, so a value that overflows later
    /// comes from steps that overshoot (theta grows each step until the
    /// reward, the value function or theta itself is no longer finite),
    /// and the fix is a smaller learning rate, not a finite theta.
    fn diverged(&self, steps: usize, theta: &[f64], err: CoreError) -> CoreError {
        match err {
            CoreError::NonFinite { .. } | CoreError::OutOfRange { .. } if steps > 0 => {
                CoreError::Diverged {
                    steps,
                    learning_rate: self.params.learning_rate,
                    norm: theta.iter().map(|t| t * t).sum::<f64>().sqrt(),
                }
            }
            other => other,
        }
    }
}
