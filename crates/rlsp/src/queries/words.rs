//! Questions a person reads: what a feature is, and what its count over
//! the robot's next steps means ("the vase is broken for 17 of the 20
//! steps", not "broken_vases 17.00").
//!
//! The words come from the world ([`crate::ProblemWorld::feature_meanings`],
//! which each environment gives next to its feature names); a feature the
//! world has no words for (a user's MDP) is described by its name and its
//! values: a 0/1 feature by the steps it is 1, any other by its total and
//! its average.

use crate::envs::FeatureMeaning;
use crate::evaluation::Outcome;
use crate::problems::Problem;

/// Two counts closer than this are the same: the comparison leaves the
/// feature out (as its likelihood, which sees only their difference, does
/// not weigh it).
pub(crate) const SAME: f64 = 1e-9;

/// One feature's count over an outcome, in words a person reads.
#[derive(Clone, Debug, PartialEq)]
pub struct CountWords {
    /// The feature's name.
    pub feature: String,
    /// Its count: the feature summed over the outcome's steps (expected,
    /// in a random world).
    pub value: f64,
    /// The count in words, a clause that stands alone ("the vase is
    /// broken for 17 of the 20 steps").
    pub words: String,
}

/// The counts of `outcome`'s features, in words: those that differ from
/// `other`'s (all of them when `other` is None).
///
/// # Examples
/// ```
/// use rlsp::evaluation::{EvaluationParams, Planner};
/// let p = rlsp::Problem::by_name("room/far-vase").unwrap();
/// let planner = Planner::new(&p, &EvaluationParams::default()).unwrap();
/// let o = planner.plan(p.true_theta().unwrap()).unwrap();
/// let words = rlsp::queries::outcome_words(&p, &o, None);
/// assert_eq!(words[0].words, "the vase is broken for 0 of the 20 steps");
/// assert_eq!(words.len(), p.mdp().n_features());
/// ```
pub fn outcome_words(
    problem: &Problem,
    outcome: &Outcome,
    other: Option<&Outcome>,
) -> Vec<CountWords> {
    Wording::new(problem).outcome(problem, outcome, other)
}

/// What feature `f` of `problem` is, in words (for a feature question).
///
/// # Panics
/// If `f` is not below the number of features.
///
/// # Examples
/// ```
/// let p = rlsp::Problem::by_name("apples/default").unwrap();
/// assert_eq!(
///     rlsp::queries::feature_meaning(&p, 0),
///     "`basket_apples` is the number of apples in the basket at each step"
/// );
/// ```
pub fn feature_meaning(problem: &Problem, f: usize) -> String {
    Wording::new(problem).meaning(problem, f)
}

/// What each feature of a problem is, worked out once for a session's many
/// candidate questions.
#[derive(Clone, Debug)]
pub(crate) struct Wording {
    kinds: Vec<Kind>,
    /// Whether the world is random: its counts are expectations.
    random: bool,
}

/// A feature as the words see it.
#[derive(Clone, Debug)]
enum Kind {
    /// The world's words for it.
    World(FeatureMeaning),
    /// A feature the world has no words for, 0 or 1 in every state.
    Indicator,
    /// A feature the world has no words for, from `low` to `high` over
    /// the states.
    Values { low: f64, high: f64 },
}

impl Wording {
    /// The words for `problem`'s features: the world's, and for the
    /// features it has none for, what their values over the states show.
    pub(crate) fn new(problem: &Problem) -> Self {
        let mdp = problem.mdp();
        let mut meanings = problem.world.feature_meanings().into_iter();
        let n = mdp.n_features();
        let mut ranges = None;
        let kinds = (0..n)
            .map(|f| match meanings.next() {
                Some(m) => Kind::World(m),
                None => {
                    let (low, high, indicator) =
                        &ranges.get_or_insert_with(|| value_ranges(problem))[f];
                    if *indicator {
                        Kind::Indicator
                    } else {
                        Kind::Values {
                            low: *low,
                            high: *high,
                        }
                    }
                }
            })
            .collect();
        Self {
            kinds,
            random: !mdp.is_deterministic(),
        }
    }

    /// As [`outcome_words`].
    pub(crate) fn outcome(
        &self,
        problem: &Problem,
        outcome: &Outcome,
        other: Option<&Outcome>,
    ) -> Vec<CountWords> {
        let names = problem.mdp().feature_names();
        (0..names.len())
            .filter(|&f| other.is_none_or(|o| (outcome.features[f] - o.features[f]).abs() > SAME))
            .map(|f| CountWords {
                feature: names[f].clone(),
                value: outcome.features[f],
                words: self.count(&names[f], f, outcome),
            })
            .collect()
    }

    /// Feature `f`'s count over `outcome`, in words.
    fn count(&self, name: &str, f: usize, outcome: &Outcome) -> String {
        let value = outcome.features[f];
        let h = outcome.trajectory.len();
        let steps = steps(h);
        // A random world's counts are expectations; say so, unless the
        // count is certain (none of the steps, or all of them).
        let certain = value.abs() <= SAME || (value - h as f64).abs() <= SAME;
        let expected = if self.random && !certain {
            "an expected "
        } else {
            ""
        };
        let average = value / h.max(1) as f64;
        match &self.kinds[f] {
            Kind::World(FeatureMeaning::Holds(clause)) => {
                format!("{clause} for {expected}{} of {steps}", number(value))
            }
            Kind::Indicator => format!("`{name}` is 1 for {expected}{} of {steps}", number(value)),
            Kind::World(FeatureMeaning::Counts(what)) if value.abs() <= SAME => {
                format!("no {what} at any of {steps}")
            }
            // An average over the steps, and in a random world over its
            // chances too: "on average" says both.
            Kind::World(FeatureMeaning::Counts(what)) => format!(
                "{} {what} on average over {steps} ({} summed over them)",
                number(average),
                number(value)
            ),
            Kind::Values { .. } => format!(
                "`{name}` totals {expected}{} over {steps} ({} a step)",
                number(value),
                number(average)
            ),
        }
    }

    /// As [`feature_meaning`].
    pub(crate) fn meaning(&self, problem: &Problem, f: usize) -> String {
        let name = &problem.mdp().feature_names()[f];
        match &self.kinds[f] {
            Kind::World(FeatureMeaning::Holds(clause)) => {
                format!("`{name}` is 1 at each step in which {clause}, else 0")
            }
            Kind::World(FeatureMeaning::Counts(what)) => {
                format!("`{name}` is the number of {what} at each step")
            }
            Kind::Indicator => format!("`{name}` is a feature of the MDP, 1 or 0 at each step"),
            Kind::Values { low, high } => format!(
                "`{name}` is a feature of the MDP, from {} to {} at each step",
                number(*low),
                number(*high)
            ),
        }
    }

    /// The question whether more of feature `f` is good, bad or
    /// indifferent to the person, with what the feature is.
    pub(crate) fn feature_question(&self, problem: &Problem, f: usize) -> String {
        let ask = match &self.kinds[f] {
            Kind::World(FeatureMeaning::Holds(clause)) => {
                format!("Is it good, bad or indifferent to you when {clause}?")
            }
            Kind::World(FeatureMeaning::Counts(what)) => {
                format!("Are more {what} good, bad or indifferent to you?")
            }
            Kind::Indicator | Kind::Values { .. } => format!(
                "Is more of `{}` good, bad or indifferent to you?",
                problem.mdp().feature_names()[f]
            ),
        };
        format!("{ask} ({}.)", self.meaning(problem, f))
    }

    /// The question which of two outcomes the person prefers: each one's
    /// counts of the features on which they differ, and those on which
    /// they agree said to be left out.
    pub(crate) fn comparison(&self, problem: &Problem, a: &Outcome, b: &Outcome) -> String {
        let clauses = |o: &Outcome, other: &Outcome| {
            self.outcome(problem, o, Some(other))
                .into_iter()
                .map(|w| w.words)
                .collect::<Vec<_>>()
                .join("; ")
        };
        let mut text = format!(
            "Which do you prefer over the robot's next {}? A: {}. B: {}.",
            plural(a.trajectory.len(), "step"),
            clauses(a, b),
            clauses(b, a)
        );
        let names = problem.mdp().feature_names();
        let same: Vec<usize> = (0..names.len())
            .filter(|&f| (a.features[f] - b.features[f]).abs() <= SAME)
            .collect();
        // A few are said in words; many (a grid's cells) only counted, so
        // that the question stays readable.
        match same.len() {
            0 => {}
            1..=3 => {
                let words: Vec<String> =
                    same.iter().map(|&f| self.count(&names[f], f, a)).collect();
                text.push_str(&format!(
                    " The same in both, so left out: {}.",
                    words.join("; ")
                ));
            }
            n => text.push_str(&format!(" {n} features the same in both are left out.")),
        }
        text
    }
}

/// Per feature, its lowest and highest value over the states and whether
/// it is 0 or 1 in every state.
fn value_ranges(problem: &Problem) -> Vec<(f64, f64, bool)> {
    let mdp = problem.mdp();
    let features = mdp.features();
    let mut ranges = vec![(f64::INFINITY, f64::NEG_INFINITY, true); mdp.n_features()];
    let mut seen = vec![0usize; mdp.n_features()];
    for s in 0..mdp.n_states() {
        for (f, v) in features.row(s).iter() {
            let r = &mut ranges[f];
            r.0 = r.0.min(v);
            r.1 = r.1.max(v);
            r.2 &= v == 0.0 || v == 1.0;
            seen[f] += 1;
        }
    }
    // A sparse row leaves its zeros out: a feature seen in fewer rows
    // than there are states is 0 in the others.
    for (r, &n) in ranges.iter_mut().zip(&seen) {
        if n < mdp.n_states() {
            r.0 = r.0.min(0.0);
            r.1 = r.1.max(0.0);
        }
    }
    ranges
}

/// "the 20 steps" ("the 1 step").
fn steps(h: usize) -> String {
    format!("the {}", plural(h, "step"))
}

fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// A count as a person reads it: whole numbers whole, others to one
/// decimal (two below 0.1, so that a small count does not read as 0).
fn number(v: f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        // `+ 0.0` turns -0 into 0.
        format!("{}", v.round() + 0.0)
    } else if v.abs() < 0.1 {
        format!("{v:.2}")
    } else {
        format!("{v:.1}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::{EvaluationParams, Planner};

    fn planned(p: &Problem, theta: &[f64]) -> Outcome {
        Planner::new(p, &EvaluationParams::default())
            .unwrap()
            .plan(theta)
            .unwrap()
    }

    #[test]
    fn counts_say_what_the_numbers_are() {
        let p = Problem::by_name("room/far-vase").unwrap();
        // Straight to the goal at (4,0) through the vase.
        let through = planned(&p, &[0.0, 0.0, 0.0, 1.0]);
        let words = outcome_words(&p, &through, None);
        let names: Vec<&str> = words.iter().map(|w| w.feature.as_str()).collect();
        assert_eq!(names, p.mdp().feature_names());
        let broken = through.features[0];
        assert!(broken > 0.0 && broken < 20.0, "{broken}");
        assert_eq!(
            words[0].words,
            format!("the vase is broken for {broken} of the 20 steps")
        );
        assert_eq!(words[0].value, broken);
        assert!(words[3]
            .words
            .starts_with("the robot is on the goal cell (4,0) for "));
        // Against staying at (0,0): only the features that differ.
        let stay = planned(&p, &[0.0, 0.0, 1.0, 0.0]);
        let differ = outcome_words(&p, &through, Some(&stay));
        assert!(
            differ.iter().all(|w| w.feature != "on_carpet"),
            "{differ:?}"
        );
        assert_eq!(differ.len(), 3, "{differ:?}");
    }

    #[test]
    fn a_comparison_stands_alone_and_says_what_is_left_out() {
        let p = Problem::by_name("room/far-vase").unwrap();
        let through = planned(&p, &[0.0, 0.0, 0.0, 1.0]);
        let stay = planned(&p, &[0.0, 0.0, 1.0, 0.0]);
        let text = Wording::new(&p).comparison(&p, &through, &stay);
        assert!(
            text.starts_with(
                "Which do you prefer over the robot's next 20 steps? A: the vase is broken for "
            ),
            "{text}"
        );
        assert!(
            text.contains(". B: the vase is broken for 0 of the 20 steps; "),
            "{text}"
        );
        assert!(
            text.ends_with(
                " The same in both, so left out: the robot is on a carpet for 0 of the 20 steps."
            ),
            "{text}"
        );
        assert!(!text.contains("broken_vases"), "{text}");
    }

    #[test]
    fn counts_of_many_things_give_the_total_and_the_average() {
        // Apples is random: its counts are expected, its basket holds many.
        let p = Problem::by_name("apples/default").unwrap();
        let o = planned(&p, p.true_theta().unwrap());
        let words = outcome_words(&p, &o, None);
        let basket = o.features[0];
        assert_eq!(
            words[0].words,
            format!(
                "{} apples in the basket on average over the 20 steps ({} summed over them)",
                number(basket / 20.0),
                number(basket)
            )
        );
        assert!(
            words[2]
                .words
                .starts_with("the robot carries an apple for an expected "),
            "{:?}",
            words[2]
        );
        let q = Wording::new(&p).feature_question(&p, 2);
        assert_eq!(
            q,
            "Is it good, bad or indifferent to you when the robot carries an apple? \
             (`carrying` is 1 at each step in which the robot carries an apple, else 0.)"
        );
    }

    #[test]
    fn every_world_has_words_for_every_feature_and_its_conditions_are_0_or_1() {
        let mut problems: Vec<Problem> = crate::problems::PROBLEM_NAMES
            .iter()
            .map(|n| Problem::by_name(n).unwrap())
            .collect();
        problems.push(Problem::by_name("room/grid-5-2-onehot").unwrap());
        problems.push(Problem::by_name("apples/grid-5-2").unwrap());
        for p in &problems {
            let meanings = p.world.feature_meanings();
            assert_eq!(meanings.len(), p.mdp().n_features(), "{}", p.name);
            let ranges = value_ranges(p);
            for (f, m) in meanings.iter().enumerate() {
                if let FeatureMeaning::Holds(_) = m {
                    assert!(ranges[f].2, "{} {}", p.name, p.mdp().feature_names()[f]);
                }
            }
        }
        // A problem file's room of two vases counts them.
        let p = crate::problem_file::load(&path_in_workspace("problems/two-vases.toml"))
            .unwrap()
            .problem;
        assert_eq!(
            p.world.feature_meanings()[0],
            FeatureMeaning::Counts("broken vases".into())
        );
        let planned = planned(&p, &p.theta_spec);
        // Counts of none and of many, on the plan's 20 steps.
        let counted = |broken: f64| Outcome {
            features: vec![broken, 0.0, 0.0, 0.0],
            ..planned.clone()
        };
        assert_eq!(
            outcome_words(&p, &counted(0.0), None)[0].words,
            "no broken vases at any of the 20 steps"
        );
        assert_eq!(
            outcome_words(&p, &counted(30.0), None)[0].words,
            "1.5 broken vases on average over the 20 steps (30 summed over them)"
        );
    }

    /// `problems/<file>`'s path from the workspace root.
    fn path_in_workspace(relative: &str) -> String {
        format!("{}/../../{relative}", env!("CARGO_MANIFEST_DIR"))
    }

    #[test]
    fn a_users_features_are_described_by_their_values() {
        use crate::mdp::TabularMdp;
        // Two states, one action that stays: `flag` is 0/1, `height` is not.
        let mdp = TabularMdp::new(
            2,
            1,
            None,
            crate::mdp::Transitions::Deterministic { next: vec![0, 1] },
            vec![1.0, 3.5, 0.0, 1.0],
            vec!["flag".into(), "height".into()],
        )
        .unwrap();
        let world = std::sync::Arc::new(crate::problem::TabularWorld::new(mdp));
        let p = Problem::new(
            "two",
            world,
            crate::inference::Initial::Known(0),
            0,
            vec![0.0; 2],
            None,
            1,
            1.0,
        )
        .unwrap();
        let o = planned(&p, &[0.0, 0.0]);
        let words = outcome_words(&p, &o, None);
        assert_eq!(words[0].words, "`flag` is 1 for 20 of the 20 steps");
        assert_eq!(
            words[1].words,
            "`height` totals 70 over the 20 steps (3.5 a step)"
        );
        assert_eq!(
            feature_meaning(&p, 1),
            "`height` is a feature of the MDP, from 1 to 3.5 at each step"
        );
        assert_eq!(
            feature_meaning(&p, 0),
            "`flag` is a feature of the MDP, 1 or 0 at each step"
        );
    }

    #[test]
    fn numbers_read_as_counts() {
        assert_eq!(number(17.0), "17");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(6.123), "6.1");
        assert_eq!(number(0.04), "0.04");
        assert_eq!(steps(1), "the 1 step");
    }
}
