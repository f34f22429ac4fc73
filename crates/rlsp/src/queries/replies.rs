//! The person's replies: simulated from given reward parameters by the
//! answer model, or typed.

use crate::error::{invalid, Result};
use crate::inference::{AnswerModel, Question};
use crate::Opt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A person who answers by the answer model with given reward parameters
/// (theta_true, for simulated answers), her draws seeded: the same seed
/// gives the same replies on every front end.
#[derive(Clone, Debug)]
pub struct SimulatedPerson {
    theta: Vec<f64>,
    model: AnswerModel,
    rng: ChaCha8Rng,
}

impl SimulatedPerson {
    /// Answers with `theta` by `model`, seeded by `seed`.
    pub fn new(theta: Vec<f64>, model: AnswerModel, seed: u64) -> Self {
        // Its own stream, apart from the random acquisition's (same seed).
        let rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed0f_a115);
        Self { theta, model, rng }
    }

    /// Her reply to `question`.
    pub fn reply(&mut self, question: &Question) -> usize {
        simulated_reply(question, &self.theta, &self.model, &mut self.rng)
    }
}

/// A reply drawn from the answer model for a person answering with the
/// reward parameters `theta` (theta_true, for simulated answers).
pub(crate) fn simulated_reply(
    question: &Question,
    theta: &[f64],
    model: &AnswerModel,
    rng: &mut impl rand::Rng,
) -> usize {
    let mut p = [0.0; 3];
    question.probabilities(theta, model, &mut p);
    let n = question.replies().len();
    let u: f64 = rng.random();
    let mut cumulative = 0.0;
    for (a, &pa) in p.iter().take(n).enumerate() {
        cumulative += pa;
        if u < cumulative {
            return a;
        }
    }
    n - 1
}

/// Reads a typed reply: `A`/`B` (or `1`/`2`) to a comparison, `good`,
/// `bad` or `indifferent` (or `+`, `-`, `0`) to a feature question; case
/// and surrounding space ignored.
///
/// # Errors
/// [`crate::CoreError::BadOption`] on [`Opt::Answers`] naming the replies.
pub fn parse_reply(question: &Question, text: &str) -> Result<usize> {
    let t = text.trim().to_ascii_lowercase();
    let found = match question {
        Question::Compare { .. } => match t.as_str() {
            "a" | "1" => Some(0),
            "b" | "2" => Some(1),
            _ => None,
        },
        Question::Feature { .. } => match t.as_str() {
            "good" | "+" => Some(0),
            "bad" | "-" => Some(1),
            "indifferent" | "0" => Some(2),
            _ => None,
        },
    };
    found.ok_or_else(|| {
        invalid(
            Opt::Answers,
            format!("a reply: {}", reply_help(question)),
            format!("\"{text}\""),
        )
        .into()
    })
}

/// The replies [`parse_reply`] reads for `question`, in words: "A or B
/// (or 1 or 2)", for a person told her reply was not one of them.
pub fn reply_help(question: &Question) -> &'static str {
    match question {
        Question::Compare { .. } => "A or B (or 1 or 2)",
        Question::Feature { .. } => "good, bad or indifferent (or +, - or 0)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simulated_replies_follow_the_model_and_the_seed() {
        // R(A) - R(B) = ln 3: P(A) = 0.75.
        let q = Question::Compare {
            difference: vec![3f64.ln()],
        };
        let model = AnswerModel::default();
        let first: Vec<usize> = (0..400)
            .map(|seed| SimulatedPerson::new(vec![1.0], model, seed).reply(&q))
            .collect();
        let a = first.iter().filter(|&&r| r == 0).count() as f64 / 400.0;
        // Binomial(400, 0.75): sd 0.022.
        assert!((a - 0.75).abs() < 0.09, "{a}");
        let mut one = SimulatedPerson::new(vec![1.0], model, 7);
        let again: Vec<usize> = (0..400).map(|_| one.reply(&q)).collect();
        let a = again.iter().filter(|&&r| r == 0).count() as f64 / 400.0;
        assert!((a - 0.75).abs() < 0.09, "{a}");
        // The same seed, the same replies.
        let mut twin = SimulatedPerson::new(vec![1.0], model, 7);
        assert!(again.iter().all(|&r| r == twin.reply(&q)));
    }

    #[test]
    fn typed_replies_are_read_or_refused() {
        let c = Question::Compare {
            difference: vec![1.0],
        };
        let f = Question::Feature { feature: 0 };
        assert_eq!(parse_reply(&c, " b\n").unwrap(), 1);
        assert_eq!(parse_reply(&c, "1").unwrap(), 0);
        assert_eq!(parse_reply(&f, "Indifferent").unwrap(), 2);
        assert_eq!(parse_reply(&f, "-").unwrap(), 1);
        for (q, bad) in [(&c, "C"), (&c, ""), (&f, "yes")] {
            assert_eq!(
                parse_reply(q, bad).unwrap_err().option(),
                Some(Opt::Answers)
            );
        }
    }
}
