//! The library's one error type: the core's numerical and input errors
//! ([`CoreError`]), and those about what only the library knows (problem
//! names, environment specifications, written theta, a named problem's
//! true reward).

use rlsp_core::option::{Opt, Spelling};
use thiserror::Error;

pub use rlsp_core::error::{finite, invalid, not_applicable, CoreError, OptionProblem};

/// Everything that can go wrong in `rlsp`, one variant per rule.
///
/// A fault of a computation or of a value given to one is the core's
/// ([`RlspError::Core`]), with the core's message; the other variants are
/// the library's own. Messages are lower case, name the offending
/// parameter and say what was expected, so the binary can print them as
/// they are. A core error converts with `?` (`From<CoreError>`).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RlspError {
    /// A numerical or input error of the core, its message as the core
    /// writes it.
    #[error(transparent)]
    Core(#[from] CoreError),

    /// A problem name that is not one of the built-in problems.
    #[error(
        "unknown problem `{name}`{}; valid names: {}",
        suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")),
        valid.join(", ")
    )]
    UnknownProblem {
        /// The name that was asked for.
        name: String,
        /// The valid name nearest to it, if one is close.
        suggestion: Option<String>,
        /// Every valid name.
        valid: Vec<String>,
    },

    /// An environment specification that cannot be built.
    #[error("invalid {env} specification: {reason}")]
    InvalidSpec {
        /// Environment kind ("room", "apples").
        env: &'static str,
        /// What is wrong.
        reason: String,
    },

    /// A written theta that cannot be read (see
    /// [`crate::theta::parse_theta`]).
    #[error("{reason}")]
    BadTheta {
        /// What is wrong, and how to fix it.
        reason: String,
    },

    /// Evaluation needs theta_true and the problem has none.
    #[error("problem `{problem}` has no true reward theta_true; evaluation scores against it, so give one")]
    MissingTrueReward {
        /// The problem's name.
        problem: String,
    },
}

impl RlspError {
    /// The message with every option it names written in a front end's
    /// `spelling` (`--prior-std`, `prior_std=`): a core error's as
    /// [`CoreError::render`] writes it, the library's own as `Display`
    /// does (they name no option).
    pub fn render(&self, spelling: &Spelling) -> String {
        match self {
            RlspError::Core(e) => e.render(spelling),
            other => other.to_string(),
        }
    }

    /// The option at fault, for a front end to point at: a
    /// [`CoreError::BadOption`]'s; `None` for every other error.
    pub fn option(&self) -> Option<Opt> {
        match self {
            RlspError::Core(CoreError::BadOption { option, .. }) => Some(*option),
            _ => None,
        }
    }
}

/// A [`CoreError::BadOption`] whose words, which follow the option's name,
/// say what is wrong with its value, naming other options in backticks
/// ([`OptionProblem::Advice`]).
pub(crate) fn said(option: Opt, what: impl Into<String>) -> CoreError {
    CoreError::BadOption {
        option,
        problem: OptionProblem::Advice { what: what.into() },
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = RlspError> = std::result::Result<T, E>;
