//! The core's one error type: numerical faults and bad inputs to its
//! computations, nothing else.
//!
//! Errors about what the core never sees belong to the `rlsp` library's
//! own error type, which holds a [`CoreError`] for everything here, its
//! message unchanged.

use crate::option::{Opt, Spelling};
use std::fmt;
use thiserror::Error;

/// Everything that can go wrong in a computation of the core, one variant
/// per rule: a number out of range or not finite, an option that does not
/// fit, a state, distribution or MDP that is not one, a budget exceeded, a
/// posterior that cannot be computed or sampled.
///
/// Messages are lower case, name the offending parameter and say what was
/// expected, so the binary can print them as they are.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A parameter vector whose length does not match the number of features.
    #[error("theta has {got} entries but the problem has {expected} features ({})", names.join(", "))]
    ThetaLength {
        /// Number of features.
        expected: usize,
        /// Length that was given.
        got: usize,
        /// Feature names, in order.
        names: Vec<String>,
    },

    /// A number that must be finite was NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
        /// The value found.
        value: f64,
    },

    /// An option that does not fit the other settings, or a value it
    /// cannot take; `option` says which, for a front end to point at.
    #[error("{}", problem.message(*option))]
    BadOption {
        /// The option at fault.
        option: Opt,
        /// What is wrong with it.
        problem: OptionProblem,
    },

    /// A computation whose estimated memory exceeds the budget
    /// ([`crate::memory`]).
    #[error("{what} would need about {estimate}, more than {budget}; {advice}, or raise the budget ({})", Opt::MaxMemory)]
    MemoryBudget {
        /// What would be allocated ("a 100-step policy on 4096 states").
        what: String,
        /// The estimate, in words ("1.50 GB").
        estimate: String,
        /// The budget and where it comes from.
        budget: String,
        /// What to change.
        advice: String,
    },

    /// Text that does not read as the value it should be ("lots" for a
    /// memory size).
    #[error("{what} `{text}` cannot be read; give {expected}")]
    BadText {
        /// What the text should be ("memory size").
        what: &'static str,
        /// The text given.
        text: String,
        /// What is accepted, in words.
        expected: &'static str,
    },

    /// A number outside its allowed range.
    #[error("{what} must be {bound}, got {value}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The bound, in words ("positive", "at most 100000").
        bound: String,
        /// The value found.
        value: f64,
    },

    /// A fault in one of several observations (a joint posterior's),
    /// numbered from 0 in the order given.
    #[error("observation {index}: {source}")]
    Observation {
        /// Which observation, from 0.
        index: usize,
        /// What is wrong with it.
        source: Box<CoreError>,
    },

    /// No trajectory of the given length can end in the observed state.
    #[error(
        "s_0 is unreachable from the start distribution in {horizon} steps \
         (p(s_0 | theta) = 0); try another horizon or a uniform start"
    )]
    Unreachable {
        /// Alice's horizon, in actions.
        horizon: usize,
    },

    /// The plain-f64 reference gradient lost precision (a state probability
    /// fell below the smallest normal f64).
    #[error(
        "the dp gradient underflows at horizon {horizon} (a state probability fell below 2.2e-308); \
         use the adjoint algorithm, which works in log space"
    )]
    Underflow {
        /// Alice's horizon, in actions.
        horizon: usize,
    },

    /// A state index outside `0..n_states`.
    #[error("{what} {index} is not a state (the MDP has {n_states} states)")]
    StateIndex {
        /// Which state ("observed state", "initial state").
        what: &'static str,
        /// The index given.
        index: usize,
        /// Number of states.
        n_states: usize,
    },

    /// A distribution over states that is not one.
    #[error("{what} must be a probability distribution over {n_states} states: {reason}")]
    BadDistribution {
        /// Which distribution.
        what: &'static str,
        /// Number of states expected.
        n_states: usize,
        /// What is wrong with it.
        reason: String,
    },

    /// A combination of settings a computation cannot work with.
    #[error("{reason}")]
    Unsupported {
        /// What does not go together, and what to use instead.
        reason: String,
    },

    /// The compiled MDP broke an invariant (a row not summing to one, a
    /// successor that is not a state).
    #[error("malformed MDP: {0}")]
    MalformedMdp(String),
    /// A method compares with doing nothing and the MDP has no no-op action.
    #[error("{method} compares with doing nothing, and this MDP has no no-op action; give one (noop = action index) or use another method")]
    NoNoop {
        /// The method that needs it.
        method: &'static str,
    },

    /// Gradient ascent left the range where the posterior can be computed:
    /// each step overshot by more than the last (too large a learning rate).
    #[error(
        "gradient ascent diverged after {steps} steps: with learning rate {learning_rate} theta grew \
         to norm {norm:.3e} and the posterior can no longer be computed; use a smaller \
         learning rate (the default is 0.1)"
    )]
    Diverged {
        /// Steps taken before the posterior could not be computed.
        steps: usize,
        /// The learning rate used.
        learning_rate: f64,
        /// Euclidean norm of theta when it stopped (may be infinite).
        norm: f64,
    },

    /// A sampler chain that kept its first draw throughout: every
    /// trajectory diverged or was rejected, so its draws say nothing.
    #[error(
        "nuts chain {chain} never left its start in {draws} draws (every trajectory diverged); \
         the posterior is too narrow or too rough for the adapted step size: use more warm-up \
         draws ({}) or a wider prior ({})",
        Opt::Tune,
        Opt::PriorStd
    )]
    StuckChain {
        /// The chain's index, from 0.
        chain: usize,
        /// Kept draws it made.
        draws: usize,
    },

    /// A failure inside the `nuts-rs` sampler that is not the posterior's.
    #[error("the nuts sampler failed: {message}")]
    Sampler {
        /// Its message.
        message: String,
    },
}

/// What is wrong with an option ([`CoreError::BadOption`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum OptionProblem {
    /// It does nothing with another option's setting: "applies to
    /// `applies`, not with `other` set to `value`" (`value` empty: with
    /// `other` given at all).
    NotApplicable {
        /// The setting it does not apply to.
        other: Opt,
        /// That setting's value (empty: any).
        value: String,
        /// What it applies to, in words ("gradient ascent").
        applies: &'static str,
    },
    /// It and another option say the same thing two ways.
    Exclusive {
        /// The other option.
        other: Opt,
    },
    /// What is wrong with the value given, in words that follow the
    /// option (after `` `seed` ``, "1.5: not a whole number").
    Said {
        /// The words.
        what: String,
    },
    /// What is wrong, in the library's own words that follow the option
    /// and name other options in backticks (`` `log` ``), which a front
    /// end writes in its own spelling ([`Spelling::respell`]).
    Advice {
        /// The words.
        what: String,
    },
    /// A value outside what it accepts.
    Invalid {
        /// What is accepted, in words ("at least 1", "one of gaussian,
        /// laplace, none").
        expected: String,
        /// The value given.
        got: String,
    },
}

impl OptionProblem {
    /// The message about `option`, in the library's own words.
    pub(crate) fn message(&self, option: Opt) -> String {
        self.message_in(option, &Spelling::LIBRARY)
    }

    /// The message about `option`, its options written in `spelling`.
    pub(crate) fn message_in(&self, option: Opt, spelling: &Spelling) -> String {
        let name = spelling.option;
        match self {
            OptionProblem::NotApplicable {
                other,
                value,
                applies,
            } => {
                let with = match value.is_empty() {
                    true => name(*other),
                    false => (spelling.setting)(*other, value),
                };
                format!(
                    "{} applies to {applies}, not with {with}; drop it",
                    name(option)
                )
            }
            OptionProblem::Exclusive { other } => {
                format!("give {} or {}, not both", name(option), name(*other))
            }
            OptionProblem::Said { what } => format!("{} {what}", name(option)),
            OptionProblem::Advice { what } => {
                format!("{} {}", name(option), spelling.respell(what))
            }
            OptionProblem::Invalid { expected, got } => {
                format!("{} must be {expected}, got {got}", name(option))
            }
        }
    }
}

impl CoreError {
    /// The message with every option it names written in a front end's
    /// `spelling` (`--prior-std`, `prior_std=`): a bad option's from its
    /// fields, the few whose advice names options by
    /// [`Spelling::respell`], and every other as `Display` writes it (the
    /// library's own words), so that a user's text quoted in a message (a
    /// feature named `steps`) stays as it was.
    pub fn render(&self, spelling: &Spelling) -> String {
        match self {
            CoreError::BadOption { option, problem } => problem.message_in(*option, spelling),
            CoreError::Observation { index, source } => {
                format!("observation {index}: {}", source.render(spelling))
            }
            CoreError::Unsupported { .. }
            | CoreError::StuckChain { .. }
            | CoreError::MemoryBudget { .. } => spelling.respell(&self.to_string()),
            other => other.to_string(),
        }
    }
}

/// A [`CoreError::BadOption`] for a value `option` cannot take.
pub fn invalid(option: Opt, expected: impl Into<String>, got: impl fmt::Display) -> CoreError {
    CoreError::BadOption {
        option,
        problem: OptionProblem::Invalid {
            expected: expected.into(),
            got: got.to_string(),
        },
    }
}

/// A [`CoreError::BadOption`] for `option` given with `other` set to
/// `value` (empty: given at all), where it does nothing.
pub fn not_applicable(option: Opt, other: Opt, value: &str, applies: &'static str) -> CoreError {
    CoreError::BadOption {
        option,
        problem: OptionProblem::NotApplicable {
            other,
            value: value.to_string(),
            applies,
        },
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = CoreError> = std::result::Result<T, E>;

/// Returns `value` if it is finite, otherwise a [`CoreError::NonFinite`].
pub fn finite(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::NonFinite { what, value })
    }
}
