//! The options a user sets, named once for every front end.
//!
//! The library's errors and warnings say what to change as an [`Opt`], not
//! as a front end's text: they write an option as its [`Opt::name`] in
//! backticks (`` `prior_std` ``, `` `method = spec` ``), and each front end
//! renders them in its own [`Spelling`] (the command line's `--prior-std`,
//! the Python package's `prior_std=`): [`crate::CoreError::render`] for an
//! error, [`Spelling::respell`] for a warning. No process-wide setting
//! decides the wording.

use std::fmt;

/// One option a user can set, on any front end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Opt {
    /// The method that chooses the robot's reward.
    Method,
    /// A reward the robot plans with as it is.
    Theta,
    /// A saved inference's theta_Alice, combined with theta_spec.
    ThetaAlice,
    /// A reward per state the robot plans with as it is (a reward model's).
    Reward,
    /// A penalty's weight, or the additive combination's lambda.
    Weight,
    /// How RLSP's answer meets theta_spec.
    Combine,
    /// How RLSP explores the posterior.
    Inference,
    /// Alice's start.
    Start,
    /// Alice's horizon, in actions.
    Horizon,
    /// Alice's temperature.
    Temperature,
    /// The prior's family.
    Prior,
    /// The prior's standard deviation (Gaussian) or scale (Laplace).
    PriorStd,
    /// Gradient ascent's learning rate.
    LearningRate,
    /// Gradient ascent's most steps.
    Steps,
    /// Gradient ascent's stopping gradient norm.
    Tolerance,
    /// Gradient ascent's starting theta.
    Init,
    /// The seed of the random start and of the samplers' chains.
    Seed,
    /// The random walk's proposals, burn-in included.
    Samples,
    /// The random walk's leading samples dropped.
    BurnIn,
    /// The random walk's move per coordinate.
    StepSize,
    /// NUTS's kept draws per chain.
    Draws,
    /// NUTS's warm-up draws per chain.
    Tune,
    /// NUTS's number of chains.
    Chains,
    /// What an impact penalty compares with.
    Baseline,
    /// AUP's auxiliary rewards.
    Auxiliary,
    /// AUP's number of random auxiliary rewards.
    AuxiliaryCount,
    /// AUP's seed of the random auxiliary rewards.
    AuxiliarySeed,
    /// AUP's discount of the auxiliary values.
    AuxiliaryDiscount,
    /// The robot's planning temperature.
    RobotTemperature,
    /// The states the robot plans over, s_0 included.
    RobotHorizon,
    /// The reward per state of the evaluation.
    LivingReward,
    /// The seed of the robot's drawn trajectory.
    RolloutSeed,
    /// The memory budget.
    MaxMemory,
    /// The probability a conflict verdict needs.
    Confidence,
    /// How the robot weighs its uncertainty (`mean`, `cvar:ALPHA`).
    Risk,
    /// The number of questions to ask.
    Queries,
    /// How the next question is chosen.
    Acquisition,
    /// Which kinds of question may be asked.
    Questions,
    /// The most candidate comparisons per round.
    Candidates,
    /// Who answers the questions.
    Answers,
    /// The prior on each person's task (several observations).
    TaskPrior,
    /// The task prior's scale.
    TaskPriorStd,
    /// How many of the most likely states to list.
    Top,
    /// The longest horizon an evidence curve or a horizon choice reaches.
    MaxHorizon,
    /// How the likelihood's gradient is computed (adjoint, the paper's DP).
    Algorithm,
    /// The methods Table 1 scores (its columns).
    Methods,
    /// The address a study's server listens on.
    Host,
    /// The port a study's server listens on (0: any free one).
    Port,
    /// The file a study appends each answer to.
    Log,
    /// Whether a study goes on from its log's answers.
    Resume,
    /// How many people a study serves at once.
    Sessions,
    /// A study's log whose answers an inference takes as likelihood terms.
    AnswerLog,
}

impl Opt {
    /// Every option, in the order of the enum.
    pub const ALL: [Opt; 52] = [
        Opt::Method,
        Opt::Theta,
        Opt::ThetaAlice,
        Opt::Reward,
        Opt::Weight,
        Opt::Combine,
        Opt::Inference,
        Opt::Start,
        Opt::Horizon,
        Opt::Temperature,
        Opt::Prior,
        Opt::PriorStd,
        Opt::LearningRate,
        Opt::Steps,
        Opt::Tolerance,
        Opt::Init,
        Opt::Seed,
        Opt::Samples,
        Opt::BurnIn,
        Opt::StepSize,
        Opt::Draws,
        Opt::Tune,
        Opt::Chains,
        Opt::Baseline,
        Opt::Auxiliary,
        Opt::AuxiliaryCount,
        Opt::AuxiliarySeed,
        Opt::AuxiliaryDiscount,
        Opt::RobotTemperature,
        Opt::RobotHorizon,
        Opt::LivingReward,
        Opt::RolloutSeed,
        Opt::MaxMemory,
        Opt::Confidence,
        Opt::Risk,
        Opt::Queries,
        Opt::Acquisition,
        Opt::Questions,
        Opt::Candidates,
        Opt::Answers,
        Opt::TaskPrior,
        Opt::TaskPriorStd,
        Opt::Top,
        Opt::MaxHorizon,
        Opt::Algorithm,
        Opt::Methods,
        Opt::Host,
        Opt::Port,
        Opt::Log,
        Opt::Resume,
        Opt::Sessions,
        Opt::AnswerLog,
    ];

    /// The option's name in snake case (`prior_std`), the library's own
    /// and the Python keyword's.
    pub fn name(self) -> &'static str {
        match self {
            Opt::Method => "method",
            Opt::Theta => "theta",
            Opt::ThetaAlice => "theta_alice",
            Opt::Reward => "reward",
            Opt::Weight => "weight",
            Opt::Combine => "combine",
            Opt::Inference => "inference",
            Opt::Start => "start",
            Opt::Horizon => "horizon",
            Opt::Temperature => "temperature",
            Opt::Prior => "prior",
            Opt::PriorStd => "prior_std",
            Opt::LearningRate => "learning_rate",
            Opt::Steps => "steps",
            Opt::Tolerance => "tolerance",
            Opt::Init => "init",
            Opt::Seed => "seed",
            Opt::Samples => "samples",
            Opt::BurnIn => "burn_in",
            Opt::StepSize => "step_size",
            Opt::Draws => "draws",
            Opt::Tune => "tune",
            Opt::Chains => "chains",
            Opt::Baseline => "baseline",
            Opt::Auxiliary => "auxiliary",
            Opt::AuxiliaryCount => "auxiliary_count",
            Opt::AuxiliarySeed => "auxiliary_seed",
            Opt::AuxiliaryDiscount => "auxiliary_discount",
            Opt::RobotTemperature => "robot_temperature",
            Opt::RobotHorizon => "robot_horizon",
            Opt::LivingReward => "living_reward",
            Opt::RolloutSeed => "rollout_seed",
            Opt::MaxMemory => "max_memory",
            Opt::Confidence => "confidence",
            Opt::Risk => "risk",
            Opt::Queries => "queries",
            Opt::Acquisition => "acquisition",
            Opt::Questions => "questions",
            Opt::Candidates => "candidates",
            Opt::Answers => "answers",
            Opt::TaskPrior => "task_prior",
            Opt::TaskPriorStd => "task_prior_std",
            Opt::Top => "top",
            Opt::MaxHorizon => "max_horizon",
            Opt::Algorithm => "algorithm",
            Opt::Methods => "methods",
            Opt::Host => "host",
            Opt::Port => "port",
            Opt::Log => "log",
            Opt::Resume => "resume",
            Opt::Sessions => "sessions",
            Opt::AnswerLog => "answer_log",
        }
    }

    /// The option named `name` ([`Opt::name`]).
    pub fn from_name(name: &str) -> Option<Opt> {
        Opt::ALL.into_iter().find(|o| o.name() == name)
    }

    /// The option set to `value`, in the library's own words (`` `method
    /// = spec` ``), which a front end's [`Spelling::respell`] rewrites.
    pub fn set_to(self, value: &str) -> String {
        format!("`{} = {value}`", self.name())
    }
}

/// The option in the library's own words (`` `prior_std` ``), which a front
/// end's [`Spelling::respell`] rewrites.
impl fmt::Display for Opt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`", self.name())
    }
}

/// How a front end writes options in the messages it shows.
#[derive(Clone, Copy, Debug)]
pub struct Spelling {
    /// An option alone: `--prior-std`, `prior_std=`.
    pub option: fn(Opt) -> String,
    /// An option with a value: `--method spec`, `method="spec"`.
    pub setting: fn(Opt, &str) -> String,
}

impl Spelling {
    /// The library's own: an option's name in backticks, as [`Opt`]'s
    /// `Display` writes it.
    pub const LIBRARY: Spelling = Spelling {
        option: |opt| format!("`{}`", opt.name()),
        setting: |opt, value| format!("`{} = {value}`", opt.name()),
    };

    /// A library message (an error's, a warning's) with every option it
    /// names, `` `name` `` or `` `name = value` ``, written in this
    /// spelling; other quoted text stays as it is.
    pub fn respell(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(open) = rest.find('`') {
            out.push_str(&rest[..open]);
            let after = &rest[open + 1..];
            let Some(close) = after.find('`') else {
                out.push_str(&rest[open..]);
                return out;
            };
            let quoted = &after[..close];
            match self.spell(quoted) {
                Some(spelled) => out.push_str(&spelled),
                None => {
                    out.push('`');
                    out.push_str(quoted);
                    out.push('`');
                }
            }
            rest = &after[close + 1..];
        }
        out.push_str(rest);
        out
    }

    /// `quoted` in this spelling if it names an option (`name`, or `name =
    /// value`).
    fn spell(&self, quoted: &str) -> Option<String> {
        if let Some(opt) = Opt::from_name(quoted) {
            return Some((self.option)(opt));
        }
        let (name, value) = quoted.split_once(" = ")?;
        Opt::from_name(name).map(|opt| (self.setting)(opt, value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FLAGS: Spelling = Spelling {
        option: |opt| format!("--{}", opt.name().replace('_', "-")),
        setting: |opt, value| format!("--{} {value}", opt.name().replace('_', "-")),
    };

    #[test]
    fn a_message_is_respelled_option_by_option() {
        let text = format!(
            "{} applies to NUTS, not with {}; the file's `horizon_states` stays, and `true`",
            Opt::Draws,
            Opt::Inference.set_to("gradient-ascent")
        );
        assert_eq!(
            FLAGS.respell(&text),
            "--draws applies to NUTS, not with --inference gradient-ascent; the file's `horizon_states` stays, and `true`"
        );
        assert_eq!(Spelling::LIBRARY.respell(&text), text);
        // An unclosed quote is left as it is.
        assert_eq!(FLAGS.respell("a ` b `seed"), "a ` b `seed");
        assert_eq!(FLAGS.respell("`seed` `x"), "--seed `x");
    }
}
