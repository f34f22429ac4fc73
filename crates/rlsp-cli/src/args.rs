//! The flag types the subcommands share: value enums and flattened groups
//! of options.

use crate::options::choice;
use clap::ValueEnum;
use rlsp::inference::PriorFamily;
use rlsp::options::{AuxiliaryKind, InferenceKind, InitKind, StartKind};
use rlsp::penalties::Baseline;

/// Gradient algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgorithmArg {
    /// Adjoint (reverse-mode) pass, O(H nnz(P)) time, O(H |S|) memory.
    Adjoint,
    /// The paper's DP (section 3), O(H nnz(P) F), plain f64.
    Dp,
}

/// Options of the impact penalties (reachability, AUP).
#[derive(clap::Args, Debug, Clone)]
pub struct ImpactArgs {
    /// What reachability and AUP compare with: s_0 (start), the state after
    /// t no-ops (inaction, the paper's for reachability), or one no-op
    /// after the robot's previous state (stepwise, AUP's).
    #[arg(long, value_parser = choice::<Baseline>())]
    pub baseline: Option<Baseline>,
    /// AUP's auxiliary rewards: random state rewards, or one per feature.
    #[arg(long, value_parser = choice::<AuxiliaryKind>())]
    pub auxiliary: Option<AuxiliaryKind>,
    /// AUP: number of random auxiliary rewards.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub auxiliary_count: Option<String>,
    /// AUP: seed of the random auxiliary rewards.
    #[arg(long, allow_hyphen_values = true, value_name = "S")]
    pub auxiliary_seed: Option<String>,
    /// AUP: discount of the auxiliary rewards' values, in (0, 0.999].
    #[arg(long, allow_hyphen_values = true, value_name = "G")]
    pub auxiliary_discount: Option<String>,
}

/// Options shared by the commands that run inference. None has a default
/// here: the library's (`rlsp::options`) applies, and `--help` shows it.
#[derive(clap::Args, Debug, Clone)]
pub struct InferArgs {
    /// Alice's start: the problem's known s_{-T}, or uniform over all
    /// states.
    #[arg(long, value_parser = choice::<StartKind>())]
    pub start: Option<StartKind>,
    /// Alice's horizon H_A in actions, or `auto` (the horizon in
    /// 1..=max(2 H, 20) with the largest Laplace evidence).
    #[arg(long, allow_hyphen_values = true, value_name = "N|auto")]
    pub horizon: Option<String>,
    /// Starting theta of gradient ascent: 0, or 0.01 N(0, I) seeded by
    /// --seed.
    #[arg(long, value_parser = choice::<InitKind>())]
    pub init: Option<InitKind>,
    /// Seed of the random start, and of the samplers' chains.
    #[arg(long, allow_hyphen_values = true, value_name = "S")]
    pub seed: Option<String>,
    /// Several seeds, `A-B` (inclusive) or `A,B,..`: one run per seed, then
    /// the mean and spread over them.
    #[arg(long, value_name = "A-B|A,B,..", conflicts_with = "seed")]
    pub seeds: Option<String>,
    /// Gradient ascent: most steps.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub steps: Option<String>,
    /// Gradient ascent: learning rate.
    #[arg(
        long,
        visible_alias = "learning-rate",
        allow_hyphen_values = true,
        value_name = "LR"
    )]
    pub lr: Option<String>,
    /// Gradient ascent: stop once the gradient's norm is below this.
    #[arg(long, allow_hyphen_values = true, value_name = "TOL")]
    pub tolerance: Option<String>,
    /// Prior on theta: Gaussian or Laplace (centred at 0, or at theta_spec
    /// with --combine bayesian; width --prior-std), or none (maximum
    /// likelihood).
    #[arg(long, value_parser = choice::<PriorFamily>())]
    pub prior: Option<PriorFamily>,
    /// Standard deviation (Gaussian) or scale (Laplace) of the prior (with
    /// several observations: of theta_frame's prior).
    #[arg(long, allow_hyphen_values = true, value_name = "STD")]
    pub prior_std: Option<String>,
    /// Several observations (or --combine frame): the prior on each
    /// person's task, laplace or gaussian (width --task-prior-std), or
    /// shared (no tasks: the observations pooled under one reward).
    #[arg(long, value_parser = choice::<rlsp::evaluation::TaskPriorFamily>())]
    pub task_prior: Option<rlsp::evaluation::TaskPriorFamily>,
    /// Scale (Laplace) or standard deviation (Gaussian) of the task prior.
    #[arg(long, allow_hyphen_values = true, value_name = "STD")]
    pub task_prior_std: Option<String>,
    /// Alice's temperature (1 / beta).
    #[arg(long, allow_hyphen_values = true, value_name = "TAU")]
    pub temperature: Option<String>,
    /// Sampling: proposals, burn-in included (one sample per proposal).
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub samples: Option<String>,
    /// Sampling: leading samples discarded.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub burn_in: Option<String>,
    /// Sampling: standard deviation of the random-walk move per coordinate.
    #[arg(long, allow_hyphen_values = true, value_name = "S")]
    pub step_size: Option<String>,
    /// NUTS: kept draws per chain.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub draws: Option<String>,
    /// NUTS: warm-up draws per chain (step size and mass matrix adapted,
    /// then discarded).
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub tune: Option<String>,
    /// NUTS: number of chains, run in parallel.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub chains: Option<String>,
}

/// The problem a command works on: a built-in name or a problem file.
#[derive(clap::Args, Debug, Clone)]
pub struct ProblemArg {
    /// Problem name (see `rlsp problems`) or path to a problem file (.toml).
    #[arg(required_unless_present = "problem_file", value_name = "PROBLEM")]
    pub problem: Option<String>,
    /// A problem file (see docs/problem-files.md), instead of PROBLEM.
    #[arg(long, value_name = "PATH", conflicts_with = "problem")]
    pub problem_file: Option<String>,
}

/// The flags of `rlsp explain` beyond the inference ones.
#[derive(clap::Args, Debug, Clone)]
pub struct ExplainFlags {
    /// Explain this reward (one value per feature, name=value pairs,
    /// `true` or `spec`) instead of inferring theta_Alice.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "V1,..|NAME=V,..|true|spec"
    )]
    pub theta: Option<String>,
    /// The longest horizon of the evidence curve [default: the larger of
    /// 2 H and H + 5].
    #[arg(long, allow_hyphen_values = true, value_name = "M")]
    pub max_horizon: Option<String>,
    /// How many of Alice's most likely start states to list.
    #[arg(
        long,
        default_value = "5",
        allow_hyphen_values = true,
        value_name = "K"
    )]
    pub top: String,
    /// How theta_Alice is inferred when --theta is not given.
    #[arg(long, value_parser = choice::<InferenceKind>())]
    pub inference: Option<InferenceKind>,
    /// Write explain.svg and explain.png here: where Alice probably was, the
    /// most likely path over it, and the evidence curve.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

/// The memory budget, on every command.
#[derive(clap::Args, Debug, Clone)]
pub struct MemoryArg {
    /// Refuse work estimated to need more memory than SIZE (100M, 8G).
    #[arg(long, value_name = "SIZE", global = true, value_parser = parse_memory)]
    pub max_memory: Option<u64>,
}

/// `--max-memory`'s value, in bytes.
fn parse_memory(text: &str) -> Result<u64, String> {
    rlsp::memory::parse_size(text).map_err(|e| e.to_string())
}

/// The flags of `rlsp ask` beyond the inference ones.
#[derive(clap::Args, Debug, Clone)]
pub struct AskFlags {
    /// Questions to ask.
    #[arg(long, allow_hyphen_values = true, value_name = "K")]
    pub queries: Option<String>,
    /// How each question is chosen: expected value of information, expected
    /// information gain, volume removal, or at random (seeded by --seed).
    #[arg(long, value_parser = choice::<rlsp::queries::Acquisition>())]
    pub acquisition: Option<rlsp::queries::Acquisition>,
    /// Which questions may be asked: comparisons of two of the robot's
    /// plans, questions about one feature's sign, or both.
    #[arg(long, value_parser = choice::<rlsp::queries::QuestionKinds>())]
    pub questions: Option<rlsp::queries::QuestionKinds>,
    /// The most candidate comparisons per round.
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub candidates: Option<String>,
    /// Who answers: theta_true by the answer model (seeded by --seed), or
    /// the person at the terminal (one line per answer on standard input).
    #[arg(long, value_enum, default_value = "simulated")]
    pub answers: crate::commands::AnswersArg,
    /// How the robot plans after the answers: for the posterior mean, or
    /// cautiously (`cvar:ALPHA`, `quantile:ALPHA`).
    #[arg(long, value_name = "mean|cvar:A|quantile:A")]
    pub risk: Option<String>,
    /// The posterior read: NUTS draws, the Laplace Gaussian's, or the
    /// random walk's.
    #[arg(long, visible_alias = "method", value_parser = choice::<InferenceKind>())]
    pub inference: Option<InferenceKind>,
}
