//! The settings of a session of questions.

use super::Acquisition;
use crate::error::{invalid, CoreError, Result};
use crate::inference::AnswerModel;
use crate::Opt;

/// Which kinds of question may be asked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QuestionKinds {
    /// Comparisons of two of the robot's plans' outcomes.
    Comparisons,
    /// Questions about one feature's sign.
    Features,
    /// Both (the default).
    #[default]
    Both,
}

/// Settings of an [`super::Asking`] session; `Default` is the documented one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AskParams {
    /// How the next question is chosen (EVOI).
    pub acquisition: Acquisition,
    /// Which questions may be asked (both).
    pub questions: QuestionKinds,
    /// The most candidate comparisons per round (50).
    pub candidates: usize,
    /// Posterior draws the robot plans for to find its candidate outcomes,
    /// besides the mean (20).
    pub plan_draws: usize,
    /// How the person answers.
    pub model: AnswerModel,
    /// The least effective sample size, as a fraction of the draws, that
    /// reweighting may leave before the inference runs again (0.25).
    pub min_ess: f64,
    /// Seed of the random acquisition (0).
    pub seed: u64,
}

impl Default for AskParams {
    fn default() -> Self {
        Self {
            acquisition: Acquisition::Evoi,
            questions: QuestionKinds::Both,
            candidates: 50,
            plan_draws: 20,
            model: AnswerModel::default(),
            min_ess: 0.25,
            seed: 0,
        }
    }
}

/// Refuses settings out of range.
pub(super) fn check_params(p: &AskParams) -> Result<()> {
    p.model.check()?;
    if p.candidates == 0 {
        return Err(invalid(Opt::Candidates, "at least 1", 0).into());
    }
    if p.plan_draws == 0 {
        return Err(CoreError::OutOfRange {
            what: "posterior draws planned for",
            bound: "at least 1".into(),
            value: 0.0,
        }
        .into());
    }
    if !(p.min_ess > 0.0 && p.min_ess <= 1.0) {
        return Err(CoreError::OutOfRange {
            what: "least effective sample size (a fraction of the draws)",
            bound: "in (0, 1]".into(),
            value: p.min_ess,
        }
        .into());
    }
    Ok(())
}
