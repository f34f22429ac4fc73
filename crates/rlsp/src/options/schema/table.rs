//! The declarations themselves: one line per option, in [`Opt::ALL`]'s
//! order, and the command line's spelling of each.

use super::{Declaration, Kind, Range};
use crate::inference::{PriorFamily, MAX_CHAINS, MAX_SAMPLES};
use crate::options::choices::{
    AuxiliaryKind, Choice, CombineKind, InferenceKind, InitKind, MethodKind, StartKind,
};
use crate::planning::MAX_HORIZON;
use crate::Opt;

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
    Steps, count(1, crate::options::MAX_STEPS as u64), "N",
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
    AuxiliaryCount, count(1, crate::options::MAX_AUXILIARY_COUNT as u64), "N",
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
    Queries, count(1, crate::options::MAX_QUERIES as u64), "K",
        "The questions to ask.";
    Acquisition, Kind::Choice(names::<crate::queries::Acquisition>), "ACQUISITION",
        "How each question is chosen: expected value of information, expected information gain, volume removal, or at random (drawn from the seed).";
    Questions, Kind::Choice(names::<crate::queries::QuestionKinds>), "QUESTIONS",
        "Which questions may be asked: comparisons of two of the robot's plans, questions about one feature's sign, or both.";
    Candidates, count(1, u64::MAX), "N",
        "The most candidate comparisons per round.";
    Answers, Kind::Choice(answer_names), "ANSWERS",
        "Who answers: theta_true by the answer model (drawn from the seed), the person at the terminal (interactive: one line per answer on standard input; in Python, a callback), or people in a web browser (browser: the page's URL is printed first).";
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
    Host, Kind::Text, "ADDRESS",
        "With browser answers: the address the study's page is served on (another than 127.0.0.1 lets other machines answer, with a warning).";
    Port, count(0, 65535), "PORT",
        "With browser answers: the port the page is served on (0: a free one, printed in the URL).";
    Log, Kind::Text, "FILE",
        "With browser answers: the JSON-lines file each answer is appended to (and flushed) before the next question is shown.";
    Resume, Kind::Switch, "",
        "With browser answers and a log: take the log's answers first (into each session's posterior) and ask the next question.";
    Sessions, count(1, 1000), "N",
        "With browser answers: how many people answer at once, each with their own page (URL and token), posterior and log lines.";
    AnswerLog, Kind::Text, "FILE",
        "A study's answer log (of `ask --answers browser --log`): its answers join the posterior as likelihood terms.";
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
pub const ANSWERS: [&str; 3] = ["simulated", "interactive", "browser"];

/// The gradient's algorithms, by name.
pub const ALGORITHMS: [&str; 2] = ["adjoint", "dp"];

fn answer_names() -> Vec<&'static str> {
    ANSWERS.to_vec()
}

fn algorithm_names() -> Vec<&'static str> {
    ALGORITHMS.to_vec()
}
