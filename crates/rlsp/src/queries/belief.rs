//! The robot's belief about the reward: weighted posterior draws of
//! theta_Alice and, beside each, the reward parameters it gives the robot
//! (theta_spec combined with it), which is what the person answers with.

use crate::error::Result;
use crate::evaluation::plans::check_draws;
use crate::inference::{AnswerModel, Question};

/// Weighted posterior draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Belief {
    n_features: usize,
    /// theta_Alice, `[n, F]`.
    alice: Vec<f64>,
    /// offset + scale * theta_Alice, `[n, F]`.
    person: Vec<f64>,
    /// Normalised weights, `[n]`.
    weights: Vec<f64>,
}

/// One feature's posterior summary.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureSummary {
    /// The feature's name.
    pub feature: String,
    /// Weighted mean of theta_Alice,f.
    pub mean: f64,
    /// Weighted standard deviation.
    pub std: f64,
}

impl Belief {
    /// Equally weighted draws of theta_Alice (`[n, F]`), with the map
    /// (offset, scale) into the robot's reward parameters.
    ///
    /// # Errors
    /// No draws, draws of the wrong width or not finite.
    pub(crate) fn new(draws: Vec<f64>, offset: &[f64], scale: f64) -> Result<Self> {
        let d = offset.len();
        let n = check_draws(&draws, d)?;
        let person = crate::evaluation::plans::person_draws(&draws, offset, scale);
        Ok(Self {
            n_features: d,
            alice: draws,
            person,
            weights: vec![1.0 / n as f64; n],
        })
    }

    /// Number of draws.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are none (never, once built).
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// The robot's reward parameters per draw, `[n, F]`.
    pub(crate) fn person(&self) -> &[f64] {
        &self.person
    }

    /// The draws' weights (summing to 1).
    pub(crate) fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Draw `i`'s robot reward parameters.
    pub(crate) fn person_row(&self, i: usize) -> &[f64] {
        &self.person[i * self.n_features..(i + 1) * self.n_features]
    }

    /// Kish's effective sample size, (sum w)^2 / sum w^2.
    pub(crate) fn ess(&self) -> f64 {
        1.0 / self.weights.iter().map(|w| w * w).sum::<f64>()
    }

    /// The weighted mean of the robot's reward parameters.
    pub(crate) fn mean_person(&self) -> Vec<f64> {
        weighted_mean(&self.person, &self.weights, self.n_features)
    }

    /// Per feature, the weighted mean and sd of theta_Alice.
    pub fn summary(&self, names: &[String]) -> Vec<FeatureSummary> {
        let d = self.n_features;
        let mean = weighted_mean(&self.alice, &self.weights, d);
        (0..d)
            .map(|f| {
                let var: f64 = self
                    .alice
                    .chunks_exact(d)
                    .zip(&self.weights)
                    .map(|(t, w)| w * (t[f] - mean[f]).powi(2))
                    .sum();
                FeatureSummary {
                    feature: names[f].clone(),
                    mean: mean[f],
                    std: var.sqrt(),
                }
            })
            .collect()
    }

    /// P(reply | draw) for every draw, `[n, replies]`.
    pub(crate) fn reply_probabilities(&self, question: &Question, model: &AnswerModel) -> Vec<f64> {
        let k = question.replies().len();
        let mut out = vec![0.0; self.len() * k];
        for (i, row) in out.chunks_exact_mut(k).enumerate() {
            question.probabilities(self.person_row(i), model, row);
        }
        out
    }

    /// Multiplies each weight by P(reply | draw) and renormalises.
    /// Returns the reply's predictive probability; when it is 0 (no draw
    /// allows the reply) the weights are left as they were.
    pub(crate) fn reweight(
        &mut self,
        question: &Question,
        reply: usize,
        model: &AnswerModel,
    ) -> f64 {
        let p = self.reply_probabilities(question, model);
        let k = question.replies().len();
        let new: Vec<f64> = self
            .weights
            .iter()
            .enumerate()
            .map(|(i, w)| w * p[i * k + reply])
            .collect();
        let total: f64 = new.iter().sum();
        if total > 0.0 && total.is_finite() {
            self.weights = new.into_iter().map(|w| w / total).collect();
            total
        } else {
            0.0
        }
    }
}

impl Belief {
    /// Where NUTS may rerun from on a posterior near this belief (after a
    /// reply reweighted it): the weighted centre and spread of theta's
    /// draws, and `chains` draws picked by weight to start the chains at.
    /// `None` when no draw keeps any weight.
    pub fn warm_start(&self, chains: usize) -> Option<crate::inference::WarmStart> {
        let d = self.n_features;
        let total: f64 = self.weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        let w: Vec<f64> = self.weights.iter().map(|x| x / total).collect();
        let centre = weighted_mean(&self.alice, &w, d);
        let mut var = vec![0.0; d];
        for (row, wi) in self.alice.chunks_exact(d).zip(&w) {
            for ((v, x), c) in var.iter_mut().zip(row).zip(&centre) {
                *v += wi * (x - c) * (x - c);
            }
        }
        // A coordinate the weighted draws hardly spread along (a few
        // draws keep most of the weight) keeps a tenth of the draws' own
        // spread: the scale must not squeeze it to nothing.
        let even = vec![1.0 / self.len() as f64; self.len()];
        let plain = weighted_mean(&self.alice, &even, d);
        let mut plain_var = vec![0.0; d];
        for row in self.alice.chunks_exact(d) {
            for ((v, x), c) in plain_var.iter_mut().zip(row).zip(&plain) {
                *v += (x - c) * (x - c) / self.len() as f64;
            }
        }
        let scale = var
            .iter()
            .zip(&plain_var)
            .map(|(v, p)| v.sqrt().max(0.1 * p.sqrt()).max(1e-3))
            .collect();
        let starts = crate::evaluation::plans::systematic(&w, chains.max(1))
            .into_iter()
            .map(|i| self.alice[i * d..(i + 1) * d].to_vec())
            .collect();
        Some(crate::inference::WarmStart {
            centre,
            scale,
            starts,
            step_size: None,
        })
    }
}

/// sum_i w_i rows_i over `[n, d]` rows.
pub(crate) fn weighted_mean(rows: &[f64], weights: &[f64], d: usize) -> Vec<f64> {
    let mut mean = vec![0.0; d];
    for (row, w) in rows.chunks_exact(d).zip(weights) {
        mean.iter_mut().zip(row).for_each(|(m, x)| *m += w * x);
    }
    mean
}
