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
    #[arg(long, value_parser = choice::<Baseline>())]
    pub baseline: Option<Baseline>,
    #[arg(long, value_parser = choice::<AuxiliaryKind>())]
    pub auxiliary: Option<AuxiliaryKind>,
    #[arg(long, allow_hyphen_values = true)]
    pub auxiliary_count: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub auxiliary_seed: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub auxiliary_discount: Option<String>,
}

/// Options shared by the commands that run inference. None has a default
/// here: the library's (`rlsp::options`) applies, and `--help` shows it.
#[derive(clap::Args, Debug, Clone)]
pub struct InferArgs {
    #[arg(long, value_parser = choice::<StartKind>())]
    pub start: Option<StartKind>,
    #[arg(long, allow_hyphen_values = true)]
    pub horizon: Option<String>,
    #[arg(long, value_parser = choice::<InitKind>())]
    pub init: Option<InitKind>,
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Several seeds, `A-B` (inclusive) or `A,B,..`: one run per seed, then
    /// the mean and spread over them.
    #[arg(long, value_name = "A-B|A,B,..", conflicts_with = "seed")]
    pub seeds: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub steps: Option<String>,
    #[arg(long, visible_alias = "learning-rate", allow_hyphen_values = true)]
    pub lr: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance: Option<String>,
    #[arg(long, value_parser = choice::<PriorFamily>())]
    pub prior: Option<PriorFamily>,
    #[arg(long, allow_hyphen_values = true)]
    pub prior_std: Option<String>,
    #[arg(long, value_parser = choice::<rlsp::evaluation::TaskPriorFamily>())]
    pub task_prior: Option<rlsp::evaluation::TaskPriorFamily>,
    #[arg(long, allow_hyphen_values = true)]
    pub task_prior_std: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub temperature: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub samples: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub burn_in: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub step_size: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub draws: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub tune: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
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
    #[arg(long, allow_hyphen_values = true)]
    pub theta: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub max_horizon: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub top: Option<String>,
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
    #[arg(long, global = true, value_parser = parse_memory)]
    pub max_memory: Option<u64>,
}

/// `--max-memory`'s value, in bytes.
fn parse_memory(text: &str) -> Result<u64, String> {
    rlsp::memory::parse_size(text).map_err(|e| e.to_string())
}

/// The flags of `rlsp ask` beyond the inference ones.
#[derive(clap::Args, Debug, Clone)]
pub struct AskFlags {
    #[arg(long, allow_hyphen_values = true)]
    pub queries: Option<String>,
    #[arg(long, value_parser = choice::<rlsp::queries::Acquisition>())]
    pub acquisition: Option<rlsp::queries::Acquisition>,
    #[arg(long, value_parser = choice::<rlsp::queries::QuestionKinds>())]
    pub questions: Option<rlsp::queries::QuestionKinds>,
    #[arg(long, allow_hyphen_values = true)]
    pub candidates: Option<String>,
    #[arg(long, value_enum)]
    pub answers: Option<crate::commands::AnswersArg>,
    #[arg(long)]
    pub risk: Option<String>,
    #[arg(long, visible_alias = "method", value_parser = choice::<InferenceKind>())]
    pub inference: Option<InferenceKind>,
    #[arg(long)]
    pub host: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub port: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub log: Option<String>,
    #[arg(long)]
    pub resume: bool,
    #[arg(long, allow_hyphen_values = true)]
    pub sessions: Option<String>,
}
