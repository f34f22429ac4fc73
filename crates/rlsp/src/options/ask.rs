//! The options of a session of questions (`rlsp ask`, `Problem.ask`).

use super::choices::{Choice, InferenceKind};
use super::posterior::RlspOptions;
use crate::error::{invalid, Result};
use crate::evaluation::RlspParams;
use crate::queries::{Acquisition, AskParams, QuestionKinds};
use crate::{Opt, Problem};

/// The default number of questions.
pub const DEFAULT_QUERIES: usize = 3;

/// The inference a session reads the posterior with unless told: NUTS.
pub const ASK_INFERENCE: InferenceKind = InferenceKind::Nuts;

/// The most questions one session asks.
pub const MAX_QUERIES: usize = 1000;

/// The options of a session of questions as given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AskOptions {
    /// Questions to ask ([`DEFAULT_QUERIES`]).
    pub queries: Option<usize>,
    /// How each is chosen (evoi).
    pub acquisition: Option<Acquisition>,
    /// Which kinds may be asked (both).
    pub questions: Option<QuestionKinds>,
    /// The most candidate comparisons per round (50).
    pub candidates: Option<usize>,
    /// The posterior read: NUTS unless given (gradient ascent is refused:
    /// questions need draws). Its seed also seeds the random acquisition
    /// and the simulated answers.
    pub rlsp: RlspOptions,
}

impl AskOptions {
    /// RLSP's settings, the session's, and the number of questions. The
    /// session's seed is the seed of the chains, the random acquisition and
    /// the simulated answers (0 unless given).
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] for zero or too many queries, zero
    /// candidates, gradient ascent, and as [`RlspOptions::resolve`].
    pub fn resolve(&self, problem: &Problem) -> Result<(RlspParams, AskParams, usize)> {
        let queries = match self.queries {
            None => DEFAULT_QUERIES,
            Some(q) if (1..=MAX_QUERIES).contains(&q) => q,
            Some(q) => {
                return Err(invalid(Opt::Queries, format!("between 1 and {MAX_QUERIES}"), q).into())
            }
        };
        let kind = self.rlsp.inference.unwrap_or(ASK_INFERENCE);
        if kind == InferenceKind::GradientAscent {
            return Err(invalid(
                Opt::Inference,
                "nuts, laplace or sampling (questions need the posterior's draws)",
                "gradient-ascent",
            )
            .into());
        }
        let d = AskParams::default();
        let candidates = match self.candidates {
            None => d.candidates,
            Some(c) if c >= 1 => c,
            Some(c) => return Err(invalid(Opt::Candidates, "at least 1", c).into()),
        };
        let rlsp = RlspOptions {
            inference: Some(kind),
            ..self.rlsp.clone()
        };
        if let Some(c @ super::CombineKind::Frame) = self.rlsp.combine {
            return Err(invalid(
                Opt::Combine,
                "additive or bayesian for questions (a session reads one observation's posterior)",
                c.name(),
            )
            .into());
        }
        let params = rlsp.resolve_with(problem.into(), 1.0, true)?;
        let ask = AskParams {
            acquisition: self.acquisition.unwrap_or(d.acquisition),
            questions: self.questions.unwrap_or(d.questions),
            candidates,
            seed: self.rlsp.seed.unwrap_or(0),
            ..d
        };
        Ok((params, ask, queries))
    }
}
