//! Counts and features in words a person reads (placeholder until the
//! words land).

use crate::evaluation::Outcome;
use crate::Problem;

/// One feature's count over an outcome, in words a person reads.
#[derive(Clone, Debug, PartialEq)]
pub struct CountWords {
    /// The feature's name.
    pub feature: String,
    /// Its count.
    pub value: f64,
    /// The count in words.
    pub words: String,
}

/// The counts of `outcome`'s features, in words: those that differ from
/// `other`'s (all of them when `other` is None).
pub fn outcome_words(
    problem: &Problem,
    outcome: &Outcome,
    other: Option<&Outcome>,
) -> Vec<CountWords> {
    let names = problem.mdp().feature_names();
    (0..names.len())
        .filter(|&f| other.is_none_or(|o| (o.features[f] - outcome.features[f]).abs() > 1e-9))
        .map(|f| CountWords {
            feature: names[f].clone(),
            value: outcome.features[f],
            words: format!("{} {:.2}", names[f], outcome.features[f]),
        })
        .collect()
}

/// What feature `f` of `problem` is, in words (for a feature question).
pub fn feature_meaning(problem: &Problem, f: usize) -> String {
    problem.mdp().feature_names()[f].clone()
}
