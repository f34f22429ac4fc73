//! The joint posterior over several observations (docs/model.md section
//! 14): person k's reward is theta_k = theta_frame + theta_task,k, the frame
//! shared by everyone and the task each person's own.
//!
//! The parameter vector stacks theta_frame and then the K tasks, (K + 1) F
//! numbers; with [`TaskPrior::Shared`] there are no tasks and it is
//! theta_frame alone (F numbers), one reward for every observation. The log
//! likelihood is the sum of the observations' own, so its gradient is the
//! sum of their adjoint gradients: d/d theta_frame = sum_k g_k and
//! d/d theta_task,k = g_k, with g_k the gradient of observation k at
//! theta_k. The observations are independent given the parameters, so they
//! are evaluated in parallel and summed in a fixed order (any thread count
//! gives the same numbers).

use super::posterior::Posterior;
use super::{GradientAlgorithm, InferenceProblem, LikelihoodGradient, Prior};
use crate::error::{CoreError, Result};
use rayon::prelude::*;

/// Least work (steps x active states, summed over the observations) for
/// which the observations' gradients run in parallel: below it rayon's
/// hand-off to a second thread (microseconds) is more than the work saved
/// (`rlsp bench joint`).
pub const JOINT_PARALLEL_MIN: usize = 1 << 13;

/// The prior on each person's task.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskPrior {
    /// No tasks: every observation has the one reward theta_frame (the
    /// observations pooled).
    Shared,
    /// Each task independently under this prior (Laplace by default in
    /// `rlsp`: a sparse task).
    Prior(Prior),
}

/// The posterior over (theta_frame, theta_task,1..K) given K observations.
#[derive(Clone, Debug)]
pub struct JointPosterior<'a> {
    observations: Vec<InferenceProblem<'a>>,
    frame: Prior,
    tasks: TaskPrior,
    n_features: usize,
    /// Whether the observations' passes run in parallel: with several, and
    /// at least [`JOINT_PARALLEL_MIN`] steps x active states of work in
    /// all (below it handing observations to a second thread costs more
    /// than it saves).
    parallel: bool,
}

impl<'a> JointPosterior<'a> {
    /// The joint posterior of `observations` (their own priors and answers
    /// are not used: the frame's and the tasks' replace them).
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] for no observation;
    /// [`CoreError::Observation`] naming the first observation whose
    /// feature count differs from observation 0's or whose s_0 cannot be
    /// reached at all; a prior of the wrong dimension.
    pub fn new(
        observations: Vec<InferenceProblem<'a>>,
        frame: Prior,
        tasks: TaskPrior,
    ) -> Result<Self> {
        let Some(first) = observations.first() else {
            return Err(CoreError::OutOfRange {
                what: "number of observations",
                bound: "at least 1".into(),
                value: 0.0,
            });
        };
        let n_features = first.mdp().n_features();
        for (k, ip) in observations.iter().enumerate() {
            let at = |source| CoreError::Observation {
                index: k,
                source: Box::new(source),
            };
            if ip.mdp().n_features() != n_features {
                return Err(at(CoreError::OutOfRange {
                    what: "number of features",
                    bound: format!("{n_features} (observation 0's)"),
                    value: ip.mdp().n_features() as f64,
                }));
            }
            // Reachability does not depend on theta: one pass at theta = 0
            // says whether s_0 can be reached at all.
            ip.log_likelihood(&vec![0.0; n_features]).map_err(at)?;
        }
        frame.check(n_features)?;
        if let TaskPrior::Prior(p) = &tasks {
            p.check(n_features)?;
        }
        let work: usize = observations
            .iter()
            .map(|o| (o.horizon() + 1) * o.n_active_states())
            .sum();
        Ok(Self {
            parallel: observations.len() > 1 && work >= JOINT_PARALLEL_MIN,
            observations,
            frame,
            tasks,
            n_features,
        })
    }

    /// K, the number of observations.
    pub(crate) fn n_observations(&self) -> usize {
        self.observations.len()
    }

    /// Whether each person has a task of her own (not
    /// [`TaskPrior::Shared`]).
    pub(crate) fn has_tasks(&self) -> bool {
        !matches!(self.tasks, TaskPrior::Shared)
    }

    /// theta_frame and the K tasks (rows of F; zeros without tasks) of a
    /// parameter vector.
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] if `x` is not [`Posterior::dim`] long.
    pub fn split(&self, x: &[f64]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
        self.check_length(x)?;
        let f = self.n_features;
        let tasks = (0..self.n_observations())
            .map(|k| {
                self.task(x, k)
                    .map_or_else(|| vec![0.0; f], <[f64]>::to_vec)
            })
            .collect();
        Ok((x[..f].to_vec(), tasks))
    }

    /// The log likelihood of every observation and its gradient with
    /// respect to theta_frame (`[F]`) and each task (`[K * F]`, row k for
    /// observation k), person k's reward being `frame + tasks[k]`,
    /// whatever the task prior.
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] for parameters of the wrong length, and
    /// any observation's likelihood error.
    pub fn log_likelihood_gradient(
        &self,
        frame: &[f64],
        tasks: &[f64],
    ) -> Result<(f64, Vec<f64>, Vec<f64>)> {
        let (f, k) = (self.n_features, self.n_observations());
        for (what, got, want) in [
            ("theta_frame's length", frame.len(), f),
            (
                "the tasks' length (observations x features)",
                tasks.len(),
                k * f,
            ),
        ] {
            if got != want {
                return Err(CoreError::OutOfRange {
                    what,
                    bound: format!("{want}"),
                    value: got as f64,
                });
            }
        }
        let per = self.per_observation(frame, |k| &tasks[k * f..(k + 1) * f])?;
        let mut lg = Self::stack(&per, f, true);
        let grad_tasks = lg.gradient.split_off(f);
        Ok((lg.log_likelihood, lg.gradient, grad_tasks))
    }

    /// The observations' likelihoods summed, and their gradients stacked
    /// as the parameter vector is: d/d theta_frame = sum_k g_k, then (with
    /// `tasks`) d/d theta_task,k = g_k.
    fn stack(per: &[LikelihoodGradient], f: usize, tasks: bool) -> LikelihoodGradient {
        let mut out = LikelihoodGradient {
            log_likelihood: 0.0,
            gradient: vec![0.0; f],
        };
        for lg in per {
            out.log_likelihood += lg.log_likelihood;
            for (g, x) in out.gradient.iter_mut().zip(&lg.gradient) {
                *g += x;
            }
        }
        if tasks {
            for lg in per {
                out.gradient.extend_from_slice(&lg.gradient);
            }
        }
        out
    }

    /// Person k's task in a parameter vector (`None` when tasks are shared).
    fn task<'x>(&self, x: &'x [f64], k: usize) -> Option<&'x [f64]> {
        let f = self.n_features;
        self.has_tasks().then(|| &x[(k + 1) * f..(k + 2) * f])
    }

    /// Each observation's likelihood and gradient at frame + task(k), in
    /// observation order, in parallel when there are several.
    fn per_observation<'t>(
        &self,
        frame: &[f64],
        task: impl Fn(usize) -> &'t [f64] + Sync,
    ) -> Result<Vec<LikelihoodGradient>> {
        let one = |k: usize, ip: &InferenceProblem<'a>| {
            let theta: Vec<f64> = frame.iter().zip(task(k)).map(|(a, b)| a + b).collect();
            ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
        };
        if !self.parallel {
            return self
                .observations
                .iter()
                .enumerate()
                .map(|(k, ip)| one(k, ip))
                .collect();
        }
        let scope = crate::memory::Scope::current();
        self.observations
            .par_iter()
            .enumerate()
            .map(|(k, ip)| scope.run(|| one(k, ip)))
            .collect()
    }

    /// The log likelihood and its gradient over the parameter vector.
    fn likelihood_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient> {
        self.check_length(x)?;
        let f = self.n_features;
        let zeros = vec![0.0; f];
        let per = self.per_observation(&x[..f], |k| self.task(x, k).unwrap_or(&zeros))?;
        Ok(Self::stack(&per, f, self.has_tasks()))
    }

    fn check_length(&self, x: &[f64]) -> Result<()> {
        if x.len() != self.dim() {
            return Err(CoreError::OutOfRange {
                what: "the joint parameter vector's length",
                bound: format!(
                    "{} (theta_frame then one task per observation, {} features each)",
                    self.dim(),
                    self.n_features
                ),
                value: x.len() as f64,
            });
        }
        Ok(())
    }

    /// The blocks of the parameter vector with their priors.
    fn blocks(&self) -> Vec<(&Prior, std::ops::Range<usize>)> {
        let f = self.n_features;
        let mut out = vec![(&self.frame, 0..f)];
        if let TaskPrior::Prior(p) = &self.tasks {
            out.extend((1..=self.n_observations()).map(|k| (p, k * f..(k + 1) * f)));
        }
        out
    }

    /// The log prior and its gradient added to `lg`; `smooth_only` leaves
    /// out the Laplace blocks (taken by the proximal step instead).
    fn add_prior(&self, x: &[f64], lg: &mut LikelihoodGradient, smooth_only: bool) {
        for (prior, range) in self.blocks() {
            let block = &x[range.clone()];
            lg.log_likelihood += prior.log_density(block);
            if smooth_only && matches!(prior, Prior::Laplace { .. }) {
                continue;
            }
            for (g, p) in lg.gradient[range].iter_mut().zip(prior.gradient(block)) {
                *g += p;
            }
        }
    }
}

impl Posterior for JointPosterior<'_> {
    fn dim(&self) -> usize {
        match self.has_tasks() {
            true => (self.n_observations() + 1) * self.n_features,
            false => self.n_features,
        }
    }

    /// Pass 1 of each observation's adjoint alone (no gradient), as one
    /// observation's: what the random walk evaluates per proposal.
    fn log_likelihood(&self, x: &[f64]) -> Result<f64> {
        self.check_length(x)?;
        let f = self.n_features;
        let mut theta = x[..f].to_vec();
        let mut total = 0.0;
        for (k, ip) in self.observations.iter().enumerate() {
            if let Some(task) = self.task(x, k) {
                for ((t, a), b) in theta.iter_mut().zip(&x[..f]).zip(task) {
                    *t = a + b;
                }
            }
            total += ip.log_likelihood(&theta)?;
        }
        Ok(total)
    }

    fn log_posterior(&self, x: &[f64]) -> Result<f64> {
        let ll = self.log_likelihood(x)?;
        Ok(ll
            + self
                .blocks()
                .iter()
                .map(|(p, r)| p.log_density(&x[r.clone()]))
                .sum::<f64>())
    }

    fn log_posterior_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient> {
        let mut lg = self.likelihood_gradient(x)?;
        self.add_prior(x, &mut lg, false);
        Ok(lg)
    }

    fn prior_blocks(&self) -> Vec<(&Prior, usize)> {
        self.blocks()
            .into_iter()
            .map(|(p, r)| (p, r.len()))
            .collect()
    }

    fn gradient_bytes(&self) -> u128 {
        self.observations.iter().map(|o| o.gradient_bytes()).sum()
    }

    fn ascent_gradient(&self, x: &[f64]) -> Result<LikelihoodGradient> {
        let mut lg = self.likelihood_gradient(x)?;
        self.add_prior(x, &mut lg, true);
        Ok(lg)
    }

    fn step_scales(&self) -> Option<Vec<f64>> {
        let k = self.n_observations();
        (k > 1).then(|| {
            let mut c = vec![1.0 / k as f64; self.n_features];
            c.resize(self.dim(), 1.0);
            c
        })
    }

    /// Soft thresholding towards the Laplace blocks' centres: the exact
    /// proximal map of step x |theta - mean| / scale, so that a task the
    /// data do not ask for is exactly zero (plain gradient steps would
    /// jump across the kink at every step).
    fn proximal(&self, x: &mut [f64], step: &dyn Fn(usize) -> f64) -> bool {
        let mut any = false;
        for (prior, range) in self.blocks() {
            if let Prior::Laplace { mean, scale } = prior {
                let first = range.start;
                for (j, (v, m)) in x[range].iter_mut().zip(mean).enumerate() {
                    let t = step(first + j) / scale;
                    let d = *v - m;
                    *v = m + d.signum() * (d.abs() - t).max(0.0);
                }
                any = true;
            }
        }
        any
    }
}

#[cfg(test)]
mod tests;
