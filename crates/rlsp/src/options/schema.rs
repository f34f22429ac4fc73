//! Every option declared once: the kind of value it takes and its range,
//! the name of its value in help, what it does, and the commands that take
//! it.
//!
//! The front ends are built from these declarations: the command line
//! writes each flag's help and value name from [`Declaration`] and its
//! default from [`super::default_text`] (each stated once), and reads its
//! numbers with [`parse_count`] and [`parse_number`]; the Python package
//! range-checks its keywords with [`check_count`] and [`check_number`] and
//! lists the declarations as `rlsp.options()`. A test of each front end
//! compares its flags and keywords with [`Command::options`]. The range
//! declared here is the option's static range; rules between options
//! (a burn-in below the samples, a weight at least 0 for a penalty) stay
//! in the `resolve` methods.

use super::choices::{
    AuxiliaryKind, Choice, CombineKind, InferenceKind, InitKind, MethodKind, StartKind,
};
use crate::error::{invalid, Result};
use crate::inference::{PriorFamily, MAX_CHAINS, MAX_SAMPLES};
use crate::planning::MAX_HORIZON;
use crate::Opt;

/// The kind of value an option takes.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// A whole number in `min..=max`.
    Count {
        /// The least value.
        min: u64,
        /// The greatest value.
        max: u64,
    },
    /// A finite real number in a range.
    Number(Range),
    /// One of a named choice's values.
    Choice(fn() -> Vec<&'static str>),
    /// Text in its own syntax (a theta, a risk, a memory size, a path).
    Text,
}

/// The static range of a real-valued option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Any finite number.
    Finite,
    /// Finite and strictly positive.
    Positive,
    /// Finite and at least 0.
    NonNegative,
    /// Strictly between two bounds.
    Open(f64, f64),
    /// Above the first bound, at most the second.
    LeftOpen(f64, f64),
}

impl Range {
    /// Whether `v` lies in the range.
    pub fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Range::Finite => true,
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Open(lo, hi) => v > lo && v < hi,
                Range::LeftOpen(lo, hi) => v > lo && v <= hi,
            }
    }

    /// The range in words, as an error completes "must be ...".
    pub fn words(self) -> String {
        match self {
            Range::Finite => "finite".into(),
            Range::Positive => "positive and finite".into(),
            Range::NonNegative => "at least 0 and finite".into(),
            Range::Open(lo, hi) => format!("strictly between {lo} and {hi}"),
            Range::LeftOpen(lo, hi) => format!("in ({lo}, {hi}]"),
        }
    }
}

/// One option as the front ends present it.
#[derive(Clone, Copy, Debug)]
pub struct Declaration {
    /// The option.
    pub opt: Opt,
    /// Its kind of value and static range.
    pub kind: Kind,
    /// The name of its value in help (`N`, `STD`, `V1,..|NAME=V,..`).
    pub value_name: &'static str,
    /// What it does, in one or two sentences (no default: that is
    /// [`super::default_text`]'s).
    pub help: &'static str,
}

fn names<T: Choice>() -> Vec<&'static str> {
    T::VALUES.iter().map(|(n, _)| *n).collect()
}

const fn count(min: u64, max: u64) -> Kind {
    Kind::Count { min, max }
}

const SEED: Kind = count(0, u64::MAX);
const ANY_COUNT: Kind = count(0, u64::MAX);

macro_rules! declare {
    ($($opt:ident, $kind:expr, $value:literal, $help:literal;)*) => {
        /// Every option, in [`Opt::ALL`]'s order.
        pub const DECLARATIONS: [Declaration; Opt::ALL.len()] = [
            $(Declaration { opt: Opt::$opt, kind: $kind, value_name: $value, help: $help },)*
        ];
    };
}

declare! {
    Method, Kind::Choice(names::<MethodKind>), "METHOD",
        "The method choosing the robot's reward: theta_spec alone, minus a penalty (deviation, reachability, aup), or with RLSP's inference.";
    Theta, Kind::Text, "V1,..|NAME=V,..|true|spec",
        "A reward given as it is, instead of one a method chooses or RLSP infers: one value per feature, name=value pairs (unnamed features 0), `true` or `spec`.";
    ThetaAlice, Kind::Text, "FILE|NAME=V,..",
        "A theta_Alice given instead of inferred, combined with theta_spec as the combination says: a saved inference (the JSON of `infer`, or of `evaluate --method rlsp`), or weights by feature name (the rest 0) or one per feature.";
    Reward, Kind::Text, "FILE",
        "A reward per state given as it is (a reward model's output): |S| numbers separated by commas, spaces or newlines, or a JSON array.";
    Weight, Kind::Number(Range::Finite), "W",
        "The penalty's weight, or RLSP's lambda (theta_spec + lambda theta_Alice).";
    Combine, Kind::Choice(names::<CombineKind>), "COMBINE",
        "How theta_Alice meets theta_spec: additive (prior centred at 0, the robot plans with theta_spec + lambda theta_Alice), bayesian (prior centred at theta_spec), or frame (several observations: a shared frame and a task per person).";
    Inference, Kind::Choice(names::<InferenceKind>), "INFERENCE",
        "How the posterior is explored: its mode (gradient ascent, laplace) or its mean (sampling, nuts).";
    Start, Kind::Choice(names::<StartKind>), "START",
        "Alice's start: the problem's known s_{-T}, or uniform over all states.";
    Horizon, count(0, MAX_HORIZON as u64), "N|auto",
        "Alice's horizon H_A in actions, or `auto` (the horizon in 1..=max(2 H, 20) with the largest Laplace evidence; an inference only).";
    Temperature, Kind::Number(Range::Positive), "TAU",
        "Alice's temperature (1 / beta).";
    Prior, Kind::Choice(names::<PriorFamily>), "PRIOR",
        "The prior on theta: Gaussian or Laplace (centred at 0, or at theta_spec with the bayesian combination), or none (maximum likelihood).";
    PriorStd, Kind::Number(Range::Positive), "STD",
        "The prior's standard deviation (Gaussian) or scale (Laplace); with several observations, theta_frame's.";
    LearningRate, Kind::Number(Range::Positive), "LR",
        "Gradient ascent: the learning rate.";
    Steps, count(1, super::MAX_STEPS as u64), "N",
        "Gradient ascent: the most steps.";
    Tolerance, Kind::Number(Range::NonNegative), "TOL",
        "Gradient ascent: stop once the gradient's norm is below this.";
    Init, Kind::Choice(names::<InitKind>), "INIT",
        "Gradient ascent's starting theta: 0, or 0.01 N(0, I) drawn from the seed.";
    Seed, SEED, "S",
        "The seed of the random start and of the samplers' chains.";
    Samples, count(1, MAX_SAMPLES as u64), "N",
        "Sampling: the proposals, burn-in included (one sample per proposal).";
    BurnIn, ANY_COUNT, "N",
        "Sampling: the leading samples discarded.";
    StepSize, Kind::Number(Range::Positive), "S",
        "Sampling: the standard deviation of the random-walk move per coordinate.";
    Draws, count(1, MAX_SAMPLES as u64), "N",
        "NUTS: the kept draws per chain.";
    Tune, count(0, MAX_SAMPLES as u64), "N",
        "NUTS: the warm-up draws per chain (step size and mass matrix adapted, then discarded).";
    Chains, count(1, MAX_CHAINS as u64), "N",
        "NUTS: the number of chains, run in parallel.";
    Baseline, Kind::Choice(names::<crate::penalties::Baseline>), "BASELINE",
        "What reachability and AUP compare with: s_0 (start), the state after t no-ops (inaction, the paper's for reachability), or one no-op after the robot's previous state (stepwise, AUP's).";
    Auxiliary, Kind::Choice(names::<AuxiliaryKind>), "AUXILIARY",
        "AUP's auxiliary rewards: random state rewards, or one per feature.";
    AuxiliaryCount, count(1, super::MAX_AUXILIARY_COUNT as u64), "N",
        "AUP: the number of random auxiliary rewards.";
    AuxiliarySeed, SEED, "S",
        "AUP: the seed of the random auxiliary rewards.";
    AuxiliaryDiscount, Kind::Number(Range::LeftOpen(0.0, crate::penalties::MAX_AUXILIARY_DISCOUNT)), "G",
        "AUP: the discount of the auxiliary rewards' values.";
    RobotTemperature, Kind::Number(Range::NonNegative), "T",
        "The robot's planning temperature (0 = hard); the reference policy for theta_true plans at the same temperature.";
    RobotHorizon, count(1, MAX_HORIZON as u64 + 1), "N",
        "The states the robot plans over, s_0 included.";
    LivingReward, Kind::Number(Range::Finite), "R",
        "The reward per state the robot is in.";
    RolloutSeed, SEED, "S",
        "The seed of the robot's drawn rollout (stochastic problems).";
    MaxMemory, Kind::Text, "SIZE",
        "Refuse work estimated to need more memory than SIZE (100M, 8G).";
    Confidence, Kind::Number(Range::Open(0.5, 1.0)), "C",
        "The probability a conflict verdict needs, and each interval's mass.";
    Risk, Kind::Text, "mean|cvar:A|quantile:A",
        "How the robot plans: for the posterior mean, or cautiously among the plans for posterior draws (`cvar:ALPHA`: the best mean of the worst ALPHA of returns; `quantile:ALPHA`); needs a posterior (nuts, laplace or sampling).";
    Queries, count(1, super::MAX_QUERIES as u64), "K",
        "The questions to ask.";
    Acquisition, Kind::Choice(names::<crate::queries::Acquisition>), "ACQUISITION",
        "How each question is chosen: expected value of information, expected information gain, volume removal, or at random (drawn from the seed).";
    Questions, Kind::Choice(names::<crate::queries::QuestionKinds>), "QUESTIONS",
        "Which questions may be asked: comparisons of two of the robot's plans, questions about one feature's sign, or both.";
    Candidates, count(1, u64::MAX), "N",
        "The most candidate comparisons per round.";
    Answers, Kind::Choice(answer_names), "ANSWERS",
        "Who answers: theta_true by the answer model (drawn from the seed), or the person at the terminal (interactive: one line per answer on standard input; in Python, a callback).";
    TaskPrior, Kind::Choice(names::<crate::evaluation::TaskPriorFamily>), "TASK_PRIOR",
        "Several observations (or the frame combination): the prior on each person's task, laplace or gaussian, or shared (no tasks: the observations pooled under one reward).";
    TaskPriorStd, Kind::Number(Range::Positive), "STD",
        "The task prior's scale (Laplace) or standard deviation (Gaussian).";
    Top, count(1, 1 << 20), "K",
        "How many of Alice's most likely start states to list.";
    MaxHorizon, count(0, MAX_HORIZON as u64), "M",
        "The longest horizon of the evidence curve.";
    Algorithm, Kind::Choice(algorithm_names), "ALGORITHM",
        "How the gradient is computed: the adjoint (reverse-mode) pass, O(H nnz(P)) time and O(H |S|) memory, or the paper's DP, O(H nnz(P) F) in plain f64.";
    Methods, Kind::Text, "M1,M2,..",
        "The methods (columns), comma-separated, any of spec,deviation,reachability,aup,rlsp; shown in that order.";
}

/// The flag of an option on the command line: `--prior-std`; the few that
/// are spelled otherwise there by their own names.
pub fn flag(opt: Opt) -> String {
    match opt {
        Opt::LearningRate => "--lr".into(),
        Opt::ThetaAlice => "--theta-file".into(),
        Opt::Reward => "--reward-file".into(),
        other => format!("--{}", other.name().replace('_', "-")),
    }
}

/// The command line's spelling of options, as the flags a user types
/// (`--prior-std`, `--method spec`), for the command-line front ends.
pub const FLAGS: crate::option::Spelling = crate::option::Spelling {
    option: flag,
    setting: |opt, value| format!("{} {value}", flag(opt)),
};

/// Who may answer a question, by name.
pub const ANSWERS: [&str; 2] = ["simulated", "interactive"];

/// The gradient's algorithms, by name.
pub const ALGORITHMS: [&str; 2] = ["adjoint", "dp"];

fn answer_names() -> Vec<&'static str> {
    ANSWERS.to_vec()
}

fn algorithm_names() -> Vec<&'static str> {
    ALGORITHMS.to_vec()
}

/// The declaration of `opt`.
pub fn declaration(opt: Opt) -> &'static Declaration {
    let i = Opt::ALL
        .iter()
        .position(|&o| o == opt)
        .expect("every option is in Opt::ALL");
    &DECLARATIONS[i]
}

/// What `opt` takes, in words, as an error completes "must be ...".
pub fn expected(opt: Opt) -> String {
    match declaration(opt).kind {
        Kind::Count { min, max } => count_words(min, max.min(usize::MAX as u64)),
        Kind::Number(r) => r.words(),
        Kind::Choice(names) => format!("one of {}", names().join(", ")),
        Kind::Text => declaration(opt).value_name.to_string(),
    }
}

/// A whole number given for `opt` (any integer, negative or beyond 64
/// bits included), checked against its declared range.
///
/// # Errors
/// [`crate::RlspError::BadOption`] naming `opt` outside the range.
pub fn check_count(opt: Opt, value: i128) -> Result<usize> {
    let Kind::Count { min, max } = declaration(opt).kind else {
        return Err(invalid(opt, "not a whole number", value));
    };
    let max = max.min(usize::MAX as u64);
    if value < i128::from(min) || value > i128::from(max) {
        return Err(invalid(opt, count_words(min, max), value));
    }
    Ok(value as usize)
}

/// A real number given for `opt`, checked against its declared range.
///
/// # Errors
/// [`crate::RlspError::BadOption`] naming `opt` outside the range.
pub fn check_number(opt: Opt, value: f64) -> Result<f64> {
    let Kind::Number(range) = declaration(opt).kind else {
        return Err(invalid(opt, "not a number", value));
    };
    match range.contains(value) {
        true => Ok(value),
        false => Err(invalid(opt, range.words(), value)),
    }
}

/// As [`check_count`], for the written number (a flag's value).
///
/// # Errors
/// [`crate::RlspError::BadOption`] naming `opt` for text that is not a
/// whole number or one outside the range.
pub fn parse_count(opt: Opt, text: &str) -> Result<usize> {
    let t = text.trim();
    let Kind::Count { min, max } = declaration(opt).kind else {
        return Err(invalid(opt, "not a whole number", format!("`{text}`")));
    };
    let words = count_words(min, max.min(usize::MAX as u64));
    match t.parse::<i128>() {
        Ok(v) => check_count(opt, v),
        // Digits beyond i128 are out of every range; anything else is not
        // a number.
        Err(_)
            if !t.is_empty()
                && t.trim_start_matches(['-', '+'])
                    .bytes()
                    .all(|b| b.is_ascii_digit()) =>
        {
            Err(invalid(opt, words, t))
        }
        Err(_) => Err(invalid(opt, words, shown(text))),
    }
}

/// As [`check_number`], for the written number (a flag's value).
///
/// # Errors
/// [`crate::RlspError::BadOption`] naming `opt` for text that is not a
/// number or one outside the range.
pub fn parse_number(opt: Opt, text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(v) => check_number(opt, v),
        Err(_) => {
            let words = match declaration(opt).kind {
                Kind::Number(r) => r.words(),
                _ => "a number".into(),
            };
            Err(invalid(opt, format!("a number ({words})"), shown(text)))
        }
    }
}

/// Text as an error shows what was given: in backticks, or "nothing".
fn shown(text: &str) -> String {
    match text.trim().is_empty() {
        true => "nothing".into(),
        false => format!("`{text}`"),
    }
}

fn count_words(min: u64, max: u64) -> String {
    let unbounded = max >= usize::MAX as u64;
    match (min, unbounded) {
        (0, true) => "a non-negative whole number below 2**64".into(),
        (0, false) => format!("a non-negative whole number at most {max}"),
        (lo, true) => format!("a whole number at least {lo}"),
        (lo, false) => format!("a whole number between {lo} and {max}"),
    }
}

/// A command of the library, as every front end offers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Command {
    /// The likelihood and its gradient at a given theta.
    Gradient,
    /// An inference of theta_Alice.
    Infer,
    /// A method scored by the paper's protocol.
    Evaluate,
    /// Why RLSP inferred what it did.
    Explain,
    /// The conflict report.
    Conflicts,
    /// The questions worth most, answered.
    Ask,
    /// The paper's Table 1.
    Table1,
}

/// The options of every command that infers theta_Alice: the posterior's
/// and each inference's.
const POSTERIOR: [Opt; 18] = [
    Opt::Start,
    Opt::Horizon,
    Opt::Temperature,
    Opt::Prior,
    Opt::PriorStd,
    Opt::TaskPrior,
    Opt::TaskPriorStd,
    Opt::Init,
    Opt::Seed,
    Opt::Steps,
    Opt::LearningRate,
    Opt::Tolerance,
    Opt::Samples,
    Opt::BurnIn,
    Opt::StepSize,
    Opt::Draws,
    Opt::Tune,
    Opt::Chains,
];

impl Command {
    /// Every command.
    pub const ALL: [Command; 7] = [
        Command::Gradient,
        Command::Infer,
        Command::Evaluate,
        Command::Explain,
        Command::Conflicts,
        Command::Ask,
        Command::Table1,
    ];

    /// The command's name (the command line's subcommand).
    pub fn name(self) -> &'static str {
        match self {
            Command::Gradient => "gradient",
            Command::Infer => "infer",
            Command::Evaluate => "evaluate",
            Command::Explain => "explain",
            Command::Conflicts => "conflicts",
            Command::Ask => "ask",
            Command::Table1 => "table1",
        }
    }

    /// The library's default of `opt` in this command, in words (the
    /// conflict report and the questions read a posterior by default;
    /// explain's evidence curve has its own longest horizon).
    pub fn default_text(self, opt: Opt) -> Option<String> {
        match (self, opt) {
            (Command::Conflicts, Opt::Inference) => {
                Some(super::ConflictInference::default().name().to_string())
            }
            (Command::Ask, Opt::Inference) => Some(super::ASK_INFERENCE.name().to_string()),
            (Command::Explain, Opt::MaxHorizon) => Some("the larger of 2 H and H + 5".into()),
            _ => super::default_text(opt),
        }
    }

    /// Where a command takes an option in its own way: its own value name
    /// and words (the gradient's theta is where the gradient is taken;
    /// evaluate's robot temperature may be a list).
    fn own(self, opt: Opt) -> Option<(&'static str, &'static str)> {
        Some(match (self, opt) {
            (Command::Gradient, Opt::Theta) => (
                "V1,..|NAME=V,..|true|spec",
                "The theta at which to take the likelihood and its gradient: one value per feature, name=value pairs (unnamed features 0), `true` or `spec`.",
            ),
            (Command::Gradient, Opt::Reward) => (
                "FILE",
                "Instead of theta, a reward per state (|S| numbers separated by commas, spaces or newlines, or a JSON array): prints d log p / d r per state, for a reward model of any form.",
            ),
            (Command::Gradient, Opt::Horizon) => ("N", "Alice's horizon H_A in actions."),
            (Command::Evaluate, Opt::RobotTemperature) => (
                "T|T1,T2,..|sweep",
                "The robot's planning temperature (0 = hard), a comma-separated list, or `sweep` for 0,0.1,0.5,1,5,10; the reference policy for theta_true plans at the same temperature.",
            ),
            (Command::Conflicts | Command::Ask, Opt::Inference) => (
                "INFERENCE",
                "The posterior read: NUTS draws, the Laplace Gaussian's, or the random walk's (nuts, laplace or sampling).",
            ),
            (Command::Explain, Opt::Theta) => (
                "V1,..|NAME=V,..|true|spec",
                "Explain this reward instead of inferring theta_Alice: one value per feature, name=value pairs (unnamed features 0), `true` or `spec`.",
            ),
            _ => return None,
        })
    }

    /// The name of `opt`'s value in this command's help.
    pub fn value_name(self, opt: Opt) -> &'static str {
        self.own(opt)
            .map_or(declaration(opt).value_name, |(v, _)| v)
    }

    /// The help the command line shows for `opt` in this command: the
    /// declaration's words, or the command's own (without the closing full
    /// stop, as clap writes help), then the default once (`[default:
    /// 0.1]`).
    pub fn help(self, opt: Opt) -> String {
        let words = self.own(opt).map_or(declaration(opt).help, |(_, h)| h);
        let help = words.trim_end_matches('.');
        match self.default_text(opt) {
            Some(d) => format!("{help} [default: {d}]"),
            None => help.to_string(),
        }
    }

    /// Every option the command takes, the memory budget included.
    pub fn options(self) -> Vec<Opt> {
        use Opt::*;
        let own: &[Opt] = match self {
            Command::Gradient => &[Theta, Reward, Start, Horizon, Temperature, Algorithm],
            Command::Infer => &[Inference, Combine],
            Command::Evaluate => &[
                Method,
                Theta,
                ThetaAlice,
                Reward,
                Combine,
                Weight,
                Inference,
                RobotTemperature,
                RobotHorizon,
                LivingReward,
                Baseline,
                Auxiliary,
                AuxiliaryCount,
                AuxiliarySeed,
                AuxiliaryDiscount,
                RolloutSeed,
                Risk,
            ],
            Command::Explain => &[Theta, MaxHorizon, Top, Inference],
            Command::Conflicts => &[Inference, Confidence],
            Command::Ask => &[
                Queries,
                Acquisition,
                Questions,
                Candidates,
                Answers,
                Risk,
                Inference,
            ],
            Command::Table1 => &[Methods],
        };
        let posterior: &[Opt] = match self {
            Command::Gradient | Command::Table1 => &[],
            _ => &POSTERIOR,
        };
        let mut all: Vec<Opt> = own.iter().chain(posterior).copied().collect();
        all.push(MaxMemory);
        all.dedup();
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_option_is_declared_in_order() {
        for (d, opt) in DECLARATIONS.iter().zip(Opt::ALL) {
            assert_eq!(d.opt, opt);
            assert!(!d.help.is_empty() && !d.value_name.is_empty(), "{opt:?}");
            // A default is stated once: by default_text, not in the help.
            if super::super::default_text(opt).is_some() {
                assert!(!d.help.contains("[default"), "{opt:?}");
            }
        }
    }

    #[test]
    fn counts_are_range_checked_as_declared() {
        assert_eq!(check_count(Opt::Steps, 7).unwrap(), 7);
        for bad in [-1, super::super::MAX_STEPS as i128 + 1, i128::MAX] {
            let err = check_count(Opt::Steps, bad).unwrap_err();
            assert!(matches!(
                err,
                crate::RlspError::BadOption {
                    option: Opt::Steps,
                    ..
                }
            ));
        }
        assert!(check_count(Opt::Draws, 0).is_err());
        assert_eq!(
            check_count(Opt::Seed, u64::MAX as i128).unwrap() as u64,
            u64::MAX
        );
        assert!(check_count(Opt::Seed, u64::MAX as i128 + 1).is_err());
        assert_eq!(parse_count(Opt::Chains, " 4 ").unwrap(), 4);
        for text in [
            "",
            "x",
            "1.5",
            "-3",
            "99999999999999999999999999999999999999999",
        ] {
            assert!(parse_count(Opt::Chains, text).is_err(), "{text}");
        }
        // Not a count.
        assert!(check_count(Opt::Temperature, 1).is_err());
    }

    #[test]
    fn numbers_are_range_checked_as_declared() {
        assert_eq!(check_number(Opt::Confidence, 0.9).unwrap(), 0.9);
        for bad in [0.5, 1.0, f64::NAN, f64::INFINITY] {
            assert!(check_number(Opt::Confidence, bad).is_err());
        }
        assert!(check_number(Opt::AuxiliaryDiscount, 0.999).is_ok());
        assert!(check_number(Opt::AuxiliaryDiscount, 0.0).is_err());
        assert!(check_number(Opt::Tolerance, 0.0).is_ok());
        assert!(check_number(Opt::Temperature, 0.0).is_err());
        assert_eq!(parse_number(Opt::Weight, "-2.5").unwrap(), -2.5);
        for text in ["", "wide", "inf", "nan"] {
            assert!(parse_number(Opt::Weight, text).is_err(), "{text}");
        }
    }

    #[test]
    fn each_command_lists_each_option_once() {
        for c in Command::ALL {
            let opts = c.options();
            for o in &opts {
                assert_eq!(opts.iter().filter(|x| *x == o).count(), 1, "{c:?} {o:?}");
            }
            assert!(opts.contains(&Opt::MaxMemory));
        }
        // Every declared option serves some command.
        for opt in Opt::ALL {
            assert!(
                Command::ALL.iter().any(|c| c.options().contains(&opt)),
                "{opt:?}"
            );
        }
    }
}
