//! How the next question is chosen: one value per candidate question from
//! the weighted posterior draws, the same interface for each rule.

use super::belief::{weighted_mean, Belief};
use crate::error::Result;
use crate::evaluation::Planner;
use crate::inference::{AnswerModel, Question};
use rayon::prelude::*;

/// A rule for the value of asking a question.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Acquisition {
    /// Expected value of information: the expected gain, over the replies,
    /// in the robot's posterior-expected return from planning after the
    /// reply instead of before.
    #[default]
    Evoi,
    /// Expected information gain: the mutual information between the
    /// reply and theta.
    Information,
    /// Volume removal (Sadigh et al. 2017): the expected posterior mass a
    /// reply rules out, 1 - sum_a P(a)^2.
    Volume,
    /// A question drawn uniformly (seeded).
    Random,
}

impl Acquisition {
    /// Every rule, in the order help and reports list them.
    pub const ALL: [Acquisition; 4] = [
        Acquisition::Evoi,
        Acquisition::Information,
        Acquisition::Volume,
        Acquisition::Random,
    ];
}

/// Each candidate's value under `rule` (higher is asked first). `random`
/// draws from `rng`; `evoi` plans twice or three times per candidate.
///
/// # Errors
/// Planning errors (EVOI).
pub fn values(
    rule: Acquisition,
    belief: &Belief,
    questions: &[Question],
    planner: &Planner<'_>,
    model: &AnswerModel,
    rng: &mut impl rand::Rng,
) -> Result<Vec<f64>> {
    if rule == Acquisition::Random {
        return Ok(questions.iter().map(|_| rng.random::<f64>()).collect());
    }
    let before = match rule {
        Acquisition::Evoi => planner.best_value(&belief.mean_person())?,
        _ => 0.0,
    };
    let scope = crate::memory::Scope::current();
    questions
        .par_iter()
        .map(|q| scope.run(|| value(rule, belief, q, planner, model, before)))
        .collect()
}

/// One question's value; `before` is the best posterior-expected return
/// before asking (EVOI's baseline).
fn value(
    rule: Acquisition,
    belief: &Belief,
    question: &Question,
    planner: &Planner<'_>,
    model: &AnswerModel,
    before: f64,
) -> Result<f64> {
    let k = question.replies().len();
    let p = belief.reply_probabilities(question, model);
    let w = belief.weights();
    // Predictive probability of each reply.
    let predictive: Vec<f64> = (0..k)
        .map(|a| w.iter().enumerate().map(|(i, w)| w * p[i * k + a]).sum())
        .collect();
    Ok(match rule {
        Acquisition::Evoi => {
            let d = belief.person().len() / belief.len();
            let mut after = 0.0;
            for (a, &pa) in predictive.iter().enumerate() {
                if pa <= 0.0 {
                    continue;
                }
                let posterior: Vec<f64> = (0..belief.len())
                    .map(|i| w[i] * p[i * k + a] / pa)
                    .collect();
                let mean = weighted_mean(belief.person(), &posterior, d);
                after += pa * planner.best_value(&mean)?;
            }
            // Never below zero but for rounding (Jensen: the best return
            // is convex in the reward); rounding alone is cut to 0, a
            // larger negative value is returned as it is, for the suite
            // to catch.
            let v = after - before;
            if v < 0.0 && v > -1e-9 * before.abs().max(1.0) {
                0.0
            } else {
                v
            }
        }
        Acquisition::Information => {
            let conditional: f64 = (0..belief.len())
                .map(|i| w[i] * entropy(&p[i * k..(i + 1) * k]))
                .sum();
            (entropy(&predictive) - conditional).max(0.0)
        }
        Acquisition::Volume => 1.0 - predictive.iter().map(|p| p * p).sum::<f64>(),
        Acquisition::Random => unreachable!("drawn in `values`"),
    })
}

/// Shannon entropy in nats.
fn entropy(p: &[f64]) -> f64 {
    -p.iter()
        .filter(|&&x| x > 0.0)
        .map(|&x| x * x.ln())
        .sum::<f64>()
}
