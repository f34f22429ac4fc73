//! A person's answers to questions about her reward, as likelihood terms on
//! theta (docs/model.md section 13): a comparison of two outcomes answered
//! Boltzmann-rationally, and a question about one feature's sign answered
//! with a stated noise rate. Each term is a smooth function of a linear
//! map of theta, so the posterior keeps its exact gradient.

use crate::error::{finite, CoreError, Result};

/// How the person answers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnswerModel {
    /// A comparison's rationality temperature beta (1): she prefers A with
    /// probability sigmoid((R(A) - R(B)) / beta).
    pub beta: f64,
    /// A feature question's noise rate epsilon (0.1), in (0, 1]: with
    /// probability epsilon she replies uniformly at random among the
    /// three replies (positive, so that no reply has probability 0).
    pub noise: f64,
    /// A feature question's margin (0.1): a weight within it of zero is
    /// "indifferent".
    pub margin: f64,
}

impl Default for AnswerModel {
    fn default() -> Self {
        Self {
            beta: 1.0,
            noise: 0.1,
            margin: 0.1,
        }
    }
}

impl AnswerModel {
    /// Checks the values: beta and the margin positive and finite, the
    /// noise rate in (0, 1].
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] naming the value.
    pub fn check(&self) -> Result<()> {
        for (what, v) in [
            ("answer temperature (beta)", self.beta),
            ("feature question margin", self.margin),
        ] {
            if finite(what, v)? <= 0.0 || !(1.0 / v).is_finite() {
                return Err(CoreError::OutOfRange {
                    what,
                    bound: "positive and finite".into(),
                    value: v,
                });
            }
        }
        let e = finite("answer noise rate", self.noise)?;
        if !(e > 0.0 && e <= 1.0) {
            return Err(CoreError::OutOfRange {
                what: "answer noise rate",
                bound: "in (0, 1] (a reply of probability 0 would end the posterior)".into(),
                value: e,
            });
        }
        Ok(())
    }

    /// The width over which a feature question's truthful reply changes
    /// (a tenth of the margin): narrow, so the reply is the sign to within
    /// 1e-4 at zero and beyond twice the margin, but smooth, so the
    /// likelihood has a gradient everywhere.
    fn softness(&self) -> f64 {
        self.margin / 10.0
    }
}

/// A question to the person.
#[derive(Clone, Debug, PartialEq)]
pub enum Question {
    /// Which of two outcomes does she prefer? `difference` is
    /// phi(A) - phi(B), the difference of their feature counts, so that
    /// R(A) - R(B) = theta . difference. Replies: 0 = A, 1 = B.
    Compare {
        /// phi(A) - phi(B), one entry per feature.
        difference: Vec<f64>,
    },
    /// Is more of feature `feature` good, bad or indifferent to her?
    /// Replies: 0 = good, 1 = bad, 2 = indifferent.
    Feature {
        /// The feature's index.
        feature: usize,
    },
}

/// The replies to a comparison, in reply order.
pub const COMPARE_REPLIES: [&str; 2] = ["A", "B"];

/// The replies to a feature question, in reply order.
pub const FEATURE_REPLIES: [&str; 3] = ["good", "bad", "indifferent"];

fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// log sigmoid(x), exact for large |x|.
fn log_sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

impl Question {
    /// The replies it takes, in order ([`COMPARE_REPLIES`] or
    /// [`FEATURE_REPLIES`]).
    pub fn replies(&self) -> &'static [&'static str] {
        match self {
            Question::Compare { .. } => &COMPARE_REPLIES,
            Question::Feature { .. } => &FEATURE_REPLIES,
        }
    }

    /// Checks it against `n_features`.
    ///
    /// # Errors
    /// A difference of the wrong length or not finite, a feature out of
    /// range.
    pub fn check(&self, n_features: usize) -> Result<()> {
        match self {
            Question::Compare { difference } => {
                if difference.len() != n_features {
                    return Err(CoreError::OutOfRange {
                        what: "a comparison's feature difference (its length)",
                        bound: format!("{n_features}, one per feature"),
                        value: difference.len() as f64,
                    });
                }
                for &d in difference {
                    finite("a comparison's feature difference", d)?;
                }
            }
            Question::Feature { feature } => {
                if *feature >= n_features {
                    return Err(CoreError::OutOfRange {
                        what: "a feature question's feature",
                        bound: format!("below {n_features}"),
                        value: *feature as f64,
                    });
                }
            }
        }
        Ok(())
    }

    /// P(reply | theta) for each reply, written to `out[..replies]`, for a
    /// person answering with reward parameters `theta`.
    pub fn probabilities(&self, theta: &[f64], model: &AnswerModel, out: &mut [f64]) {
        match self {
            Question::Compare { difference } => {
                let x = dot(theta, difference) / model.beta;
                out[0] = sigmoid(x);
                out[1] = sigmoid(-x);
            }
            Question::Feature { feature } => {
                let (good, bad, indifferent) = truthful(theta[*feature], model);
                let e = model.noise;
                out[0] = (1.0 - e) * good + e / 3.0;
                out[1] = (1.0 - e) * bad + e / 3.0;
                out[2] = (1.0 - e) * indifferent + e / 3.0;
            }
        }
    }

    /// log P(reply | theta), and its gradient in theta added to `gradient`
    /// (scaled by `scale`, the chain rule of an affine map into theta).
    fn log_probability(
        &self,
        theta: &[f64],
        reply: usize,
        model: &AnswerModel,
        scale: f64,
        gradient: Option<&mut [f64]>,
    ) -> f64 {
        match self {
            Question::Compare { difference } => {
                let sign = if reply == 0 { 1.0 } else { -1.0 };
                let x = sign * dot(theta, difference) / model.beta;
                if let Some(g) = gradient {
                    // d/dx log sigmoid(x) = sigmoid(-x).
                    let w = scale * sign * sigmoid(-x) / model.beta;
                    g.iter_mut().zip(difference).for_each(|(g, d)| *g += w * d);
                }
                log_sigmoid(x)
            }
            Question::Feature { feature } => {
                let x = theta[*feature];
                let s = model.softness();
                let (good, bad, indifferent) = truthful(x, model);
                let (q, dq) = match reply {
                    0 => (good, good * (1.0 - good) / s),
                    1 => (bad, -bad * (1.0 - bad) / s),
                    _ => {
                        // indifferent = K sigmoid(a) sigmoid(c) (see
                        // `truthful`): d/dx = indifferent (sigmoid(a) -
                        // sigmoid(c)) / s.
                        let (a, c) = ((model.margin - x) / s, (x + model.margin) / s);
                        (indifferent, indifferent * (sigmoid(a) - sigmoid(c)) / s)
                    }
                };
                let e = model.noise;
                let p = (1.0 - e) * q + e / 3.0;
                if let Some(g) = gradient {
                    g[*feature] += scale * (1.0 - e) * dq / p;
                }
                p.ln()
            }
        }
    }
}

/// The truthful replies' probabilities (good, bad, indifferent) at weight
/// `x`: good and bad each a logistic step at the margin m, of width s =
/// [`AnswerModel::softness`]; indifferent the rest, 1 - good - bad,
/// written without the cancellation: with a = (m - x) / s and c = (x + m)
/// / s, it is sigmoid(a) sigmoid(c) (1 - e^(-2m/s)).
fn truthful(x: f64, model: &AnswerModel) -> (f64, f64, f64) {
    let (m, s) = (model.margin, model.softness());
    let (a, c) = ((m - x) / s, (x + m) / s);
    let k = -(-2.0 * m / s).exp_m1();
    (sigmoid(-a), sigmoid(-c), sigmoid(a) * sigmoid(c) * k)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// One question with the reply it got.
#[derive(Clone, Debug, PartialEq)]
pub struct Answered {
    /// The question.
    pub question: Question,
    /// The reply's index in [`Question::replies`].
    pub reply: usize,
}

/// Answers given by a person whose reward parameters are the affine map
/// `offset + scale * theta` of the posterior's theta (the robot's
/// combination of theta_spec and theta_Alice: offset theta_spec and scale
/// lambda for the additive one, 0 and 1 for the Bayesian).
#[derive(Clone, Debug, PartialEq)]
pub struct Answers {
    /// The map's offset, one entry per feature.
    pub offset: Vec<f64>,
    /// The map's scale.
    pub scale: f64,
    /// How she answers.
    pub model: AnswerModel,
    /// What she was asked and replied.
    pub answered: Vec<Answered>,
}

impl Answers {
    /// Checks every part against `n_features`.
    ///
    /// # Errors
    /// A bad model, offset, scale, question or reply index.
    pub(crate) fn check(&self, n_features: usize) -> Result<()> {
        self.model.check()?;
        if self.offset.len() != n_features {
            return Err(CoreError::OutOfRange {
                what: "the answers' offset (its length)",
                bound: format!("{n_features}, one per feature"),
                value: self.offset.len() as f64,
            });
        }
        for &o in &self.offset {
            finite("the answers' offset", o)?;
        }
        finite("the answers' scale", self.scale)?;
        for a in &self.answered {
            a.question.check(n_features)?;
            let n = a.question.replies().len();
            if a.reply >= n {
                return Err(CoreError::OutOfRange {
                    what: "a reply's index",
                    bound: format!("below {n}"),
                    value: a.reply as f64,
                });
            }
        }
        Ok(())
    }

    /// The person's reward parameters for the posterior's `theta`.
    pub(crate) fn person(&self, theta: &[f64]) -> Vec<f64> {
        self.offset
            .iter()
            .zip(theta)
            .map(|(o, t)| o + self.scale * t)
            .collect()
    }

    /// sum over answers of log P(reply | theta).
    pub(crate) fn log_likelihood(&self, theta: &[f64]) -> f64 {
        let person = self.person(theta);
        self.answered
            .iter()
            .map(|a| {
                a.question
                    .log_probability(&person, a.reply, &self.model, self.scale, None)
            })
            .sum()
    }

    /// The same, with its gradient in theta added to `gradient`.
    pub(crate) fn add_gradient(&self, theta: &[f64], gradient: &mut [f64]) -> f64 {
        let person = self.person(theta);
        self.answered
            .iter()
            .map(|a| {
                a.question.log_probability(
                    &person,
                    a.reply,
                    &self.model,
                    self.scale,
                    Some(gradient),
                )
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn answers() -> Answers {
        Answers {
            offset: vec![0.0, 1.0, -0.5],
            scale: 0.7,
            model: AnswerModel::default(),
            answered: vec![
                Answered {
                    question: Question::Compare {
                        difference: vec![3.0, -2.0, 0.5],
                    },
                    reply: 1,
                },
                Answered {
                    question: Question::Compare {
                        difference: vec![-1.0, 0.0, 4.0],
                    },
                    reply: 0,
                },
                Answered {
                    question: Question::Feature { feature: 0 },
                    reply: 1,
                },
                Answered {
                    question: Question::Feature { feature: 2 },
                    reply: 2,
                },
                Answered {
                    question: Question::Feature { feature: 1 },
                    reply: 0,
                },
            ],
        }
    }

    #[test]
    fn the_gradient_equals_central_differences() {
        let a = answers();
        a.check(3).unwrap();
        for theta in [[0.1, -0.3, 0.2], [-0.2, 0.05, 0.9], [1.5, -2.0, 0.0]] {
            let mut g = vec![0.0; 3];
            let lp = a.add_gradient(&theta, &mut g);
            assert!((lp - a.log_likelihood(&theta)).abs() < 1e-12);
            for f in 0..3 {
                let h = 1e-6;
                let (mut up, mut down) = (theta, theta);
                up[f] += h;
                down[f] -= h;
                let fd = (a.log_likelihood(&up) - a.log_likelihood(&down)) / (2.0 * h);
                assert!(
                    (fd - g[f]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{theta:?} f={f}: {fd} vs {}",
                    g[f]
                );
            }
        }
    }

    #[test]
    fn replies_are_distributions_that_follow_the_reward() {
        let m = AnswerModel::default();
        let mut p = [0.0; 3];
        let q = Question::Compare {
            difference: vec![1.0, 0.0],
        };
        q.probabilities(&[2.0, 5.0], &m, &mut p);
        assert!((p[0] + p[1] - 1.0).abs() < 1e-15);
        assert!((p[0] - 1.0 / (1.0 + (-2.0f64).exp())).abs() < 1e-15);
        let q = Question::Feature { feature: 1 };
        for (x, likely) in [(1.0, 0), (-1.0, 1), (0.0, 2)] {
            q.probabilities(&[0.0, x], &m, &mut p);
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            // The truthful reply has 1 - 2 epsilon / 3, to within 1e-4.
            assert!((p[likely] - (1.0 - 0.2 / 3.0)).abs() < 1e-4, "{x}: {p:?}");
        }
    }

    #[test]
    fn bad_answers_are_refused() {
        let mut a = answers();
        a.answered[0].reply = 2;
        assert!(a.check(3).is_err());
        for noise in [1.5, 0.0, -0.1] {
            let mut a = answers();
            a.model.noise = noise;
            assert!(a.check(3).is_err(), "{noise}");
        }
        assert!(answers().check(4).is_err());
    }
}
