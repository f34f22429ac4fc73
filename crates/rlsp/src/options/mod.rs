//! The options a user sets, their defaults and the rules for which apply
//! to which method, stated once for every front end.
//!
//! A front end translates its flags (`--prior-std 0.3`) or keyword
//! arguments (`prior_std=0.3`) into these structs, every field `None`
//! unless the user gave it, and calls `resolve`: the library fills in its
//! defaults and refuses an option that does nothing for the chosen method
//! or inference, with a [`crate::CoreError::BadOption`] that names the
//! option as an [`Opt`] (each front end spells it its own way, see
//! [`crate::option`]). Values are named once too ([`Choice`]): the
//! command line's names, with older Python spellings as aliases.
//!
//! ```
//! use rlsp::options::{Choice, InferenceKind, MethodKind, MethodOptions, RlspOptions};
//! let problem = rlsp::Problem::by_name("room/default")?;
//! // What `--method spec --steps 99` and `method="spec", steps=99` ask for:
//! let asked = MethodOptions {
//!     method: Some(MethodKind::Spec),
//!     rlsp: RlspOptions { steps: Some(99), ..Default::default() },
//!     ..Default::default()
//! };
//! let err = asked.resolve(&problem).unwrap_err();
//! assert_eq!(err.option(), Some(rlsp::Opt::Steps));
//! assert_eq!(InferenceKind::parse("gradient")?, InferenceKind::GradientAscent);
//! # Ok::<(), rlsp::RlspError>(())
//! ```

mod ask;
mod choices;
mod method;
mod posterior;
pub mod schema;

pub use crate::error::{invalid, not_applicable};
pub use ask::{AskOptions, ASK_INFERENCE, DEFAULT_QUERIES, MAX_QUERIES};
pub use choices::{
    AuxiliaryKind, Choice, CombineKind, ConflictInference, InferenceKind, InitKind, MethodKind,
    StartKind,
};
pub use method::{EvaluationOptions, ImpactOptions, MethodOptions, MAX_AUXILIARY_COUNT};
pub use posterior::{HorizonOption, Observed, RlspOptions, StartOption, MAX_STEPS};

use crate::error::Result;
use crate::evaluation::{
    ConflictParams, EvaluationParams, RlspParams, AUP_WEIGHT, DEVIATION_WEIGHT, REACHABILITY_WEIGHT,
};
use crate::inference::{GradientAscentParams, MetropolisHastingsParams, NutsParams};
use crate::penalties::{AUXILIARY_COUNT, AUXILIARY_DISCOUNT};
use crate::Opt;

/// How many of Alice's most likely start states an explanation lists.
pub const TOP: usize = 5;

/// The conflict report's options as given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConflictOptions {
    /// The probability a verdict needs (0.9).
    pub confidence: Option<f64>,
    /// The posterior read: its `inference` one of [`ConflictInference`]'s
    /// (NUTS), and the additive combination only.
    pub rlsp: RlspOptions,
}

impl ConflictOptions {
    /// RLSP's settings and the report's on the observations `on` (a
    /// `&Problem` for one), the defaults filled in; the seed also seeds the
    /// Laplace draws. On a joint problem the report reads theta_frame's
    /// posterior against the robot's theta_spec.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] for gradient ascent (the report needs
    /// the posterior's spread), the Bayesian combination, a confidence
    /// outside (0.5, 1), and as [`RlspOptions::resolve`].
    pub fn resolve<'a>(&self, on: impl Into<Observed<'a>>) -> Result<(RlspParams, ConflictParams)> {
        let kind = self
            .rlsp
            .inference
            .unwrap_or(ConflictInference::default().into());
        if ConflictInference::VALUES
            .iter()
            .all(|&(_, c)| InferenceKind::from(c) != kind)
        {
            return Err(invalid(
                Opt::Inference,
                format!(
                    "one of {} (the report needs the posterior's spread)",
                    ConflictInference::names()
                ),
                kind.name(),
            )
            .into());
        }
        if let Some(c @ (CombineKind::Bayesian | CombineKind::Frame)) = self.rlsp.combine {
            return Err(invalid(Opt::Combine, "additive for the report", c.name()).into());
        }
        let d = ConflictParams::default();
        let confidence = match self.confidence {
            None => d.confidence,
            Some(c) if c > 0.5 && c < 1.0 => c,
            Some(c) => return Err(invalid(Opt::Confidence, "strictly between 0.5 and 1", c).into()),
        };
        let rlsp = RlspOptions {
            inference: Some(kind),
            ..self.rlsp.clone()
        };
        let params = rlsp.resolve_with(on.into(), 1.0, true)?;
        Ok((params, ConflictParams { confidence, ..d }))
    }

    /// The seed of the Laplace draws (the inference's seed).
    pub fn seed(&self) -> u64 {
        self.rlsp.seed.unwrap_or(0)
    }
}

/// The library's default of `opt`, in words, for a front end's help; `None`
/// for an option with no default (a given reward).
pub fn default_text(opt: Opt) -> Option<String> {
    let ascent = GradientAscentParams::default();
    let walk = MetropolisHastingsParams::default();
    let nuts = NutsParams::default();
    let rlsp = RlspParams::default();
    let eval = EvaluationParams::default();
    let ask_defaults = crate::queries::AskParams::default();
    let text = match opt {
        Opt::Method => MethodKind::default().name().to_string(),
        Opt::Theta | Opt::ThetaAlice | Opt::Reward => return None,
        Opt::Weight => format!(
            "{DEVIATION_WEIGHT} for deviation, {REACHABILITY_WEIGHT} for reachability, {AUP_WEIGHT} for aup, 1 for rlsp's lambda"
        ),
        Opt::Combine => CombineKind::default().name().to_string(),
        Opt::Inference => InferenceKind::default().name().to_string(),
        Opt::Start | Opt::Horizon | Opt::Temperature => "the problem's own".to_string(),
        Opt::Prior => rlsp.prior.name().to_string(),
        Opt::PriorStd => rlsp.prior_std.to_string(),
        Opt::LearningRate => ascent.learning_rate.to_string(),
        Opt::Steps => ascent.max_steps.to_string(),
        Opt::Tolerance => ascent.tolerance.to_string(),
        Opt::Init => InitKind::default().name().to_string(),
        Opt::Seed | Opt::AuxiliarySeed | Opt::RolloutSeed => "0".to_string(),
        Opt::Samples => walk.samples.to_string(),
        Opt::BurnIn => walk.burn_in.to_string(),
        Opt::StepSize => walk.step_size.to_string(),
        Opt::Draws => nuts.draws.to_string(),
        Opt::Tune => nuts.tune.to_string(),
        Opt::Chains => nuts.chains.to_string(),
        Opt::Baseline => "inaction for reachability, stepwise for aup".to_string(),
        Opt::Auxiliary => AuxiliaryKind::default().name().to_string(),
        Opt::AuxiliaryCount => AUXILIARY_COUNT.to_string(),
        Opt::AuxiliaryDiscount => AUXILIARY_DISCOUNT.to_string(),
        Opt::RobotTemperature => eval.temperature.to_string(),
        Opt::RobotHorizon => eval.horizon_states.to_string(),
        Opt::LivingReward => eval.living_reward.to_string(),
        Opt::MaxMemory => "the machine's memory".to_string(),
        Opt::Confidence => ConflictParams::default().confidence.to_string(),
        Opt::Risk => crate::evaluation::Risk::default().name(),
        Opt::Queries => DEFAULT_QUERIES.to_string(),
        Opt::Acquisition => ask_defaults.acquisition.name().to_string(),
        Opt::Questions => ask_defaults.questions.name().to_string(),
        Opt::Candidates => ask_defaults.candidates.to_string(),
        Opt::Answers => "simulated".to_string(),
        Opt::TaskPrior => rlsp.task_prior.name().to_string(),
        Opt::TaskPriorStd => rlsp.task_prior_std.to_string(),
        Opt::Top => TOP.to_string(),
        // Each command that takes it says its own (explain's curve, the
        // horizon choice's search).
        Opt::MaxHorizon => return None,
        Opt::Algorithm => schema::ALGORITHMS[0].to_string(),
        Opt::Methods => crate::table1::DEFAULT_METHODS.to_string(),
        Opt::Host => crate::queries::study::DEFAULT_HOST.to_string(),
        Opt::Port => crate::queries::study::DEFAULT_PORT.to_string(),
        Opt::Sessions => crate::queries::study::DEFAULT_SESSIONS.to_string(),
        _ => return None,
    };
    Some(text)
}

#[cfg(test)]
mod tests;
