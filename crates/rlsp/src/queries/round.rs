//! A question as the session asks it ([`Query`]) and one round of the
//! session: the question, the reply and what followed ([`Round`]).

use super::FeatureSummary;
use crate::evaluation::Outcome;
use crate::inference::Question;
use std::sync::Arc;

/// A question put to the person, with what the robot knows of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Query {
    /// The question as a likelihood sees it.
    pub question: Question,
    /// The question in words a person reads, standing alone: what the
    /// counts of a comparison's outcomes mean ([`super::words`]) and which are
    /// left out, or what a feature question's feature is.
    pub text: String,
    /// The two outcomes compared (a comparison only), shared with the
    /// round's other candidates that compare the same plans.
    pub outcomes: Option<[Arc<Outcome>; 2]>,
    /// Its value under the acquisition rule that chose it.
    pub value: f64,
}

impl Query {
    /// The replies it takes.
    pub fn replies(&self) -> &'static [&'static str] {
        self.question.replies()
    }
}

/// One question, its reply and what followed.
#[derive(Clone, Debug, PartialEq)]
pub struct Round {
    /// The question.
    pub query: Query,
    /// The reply's index in [`Query::replies`].
    pub reply: usize,
    /// The reply's predictive probability before it was given.
    pub probability: f64,
    /// The robot's score after the reply (`None` without theta_true).
    pub score: Option<f64>,
    /// The posterior after it.
    pub posterior: Vec<FeatureSummary>,
    /// The draws' effective sample size after it.
    pub ess: f64,
    /// Whether the inference ran again (the reweighted draws had too
    /// small an effective sample size).
    pub resampled: bool,
}

impl Round {
    /// The reply's name.
    pub fn answer(&self) -> &'static str {
        self.query.replies()[self.reply]
    }
}
