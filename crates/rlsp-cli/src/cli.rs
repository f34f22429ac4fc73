//! The command line's grammar: every subcommand and its flags (clap).

use crate::args::{self, *};
use crate::options;
use clap::{Parser, Subcommand};
use rlsp::options::{CombineKind, ConflictInference, InferenceKind, MethodKind};

/// Reward Learning by Simulating the Past: infer what Alice wanted from the
/// state she left the world in, and act on it.
#[derive(Parser, Debug)]
#[command(name = "rlsp", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    #[command(flatten)]
    pub memory: args::MemoryArg,
    /// No progress bars (they are drawn only on a terminal anyway) and no
    /// summary lines.
    #[arg(long, global = true)]
    pub quiet: bool,
}

// One value per run, parsed once: the size of its largest variant costs
// nothing worth boxing for.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
pub enum Command {
    /// List the built-in problems: states, actions, features.
    Problems {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Draw a problem's s_{-T} and s_0 in the problem-file legend, with the
    /// features; or print its problem file (--toml).
    Show {
        #[command(flatten)]
        problem: ProblemArg,
        /// Print a problem file that builds exactly this problem (see
        /// docs/problem-files.md), to start a new problem from.
        #[arg(long, conflicts_with = "json")]
        toml: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// log p(s_0 | theta) and its gradient (no prior term).
    Gradient {
        #[command(flatten)]
        problem: ProblemArg,
        #[arg(
            long,
            allow_hyphen_values = true,
            required_unless_present = "reward_file",
            conflicts_with = "reward_file"
        )]
        theta: Option<String>,
        #[arg(long)]
        reward_file: Option<std::path::PathBuf>,
        #[arg(long, value_parser = options::choice::<rlsp::options::StartKind>())]
        start: Option<rlsp::options::StartKind>,
        #[arg(long, allow_hyphen_values = true)]
        horizon: Option<String>,
        #[arg(long, allow_hyphen_values = true)]
        temperature: Option<String>,
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Infer theta_Alice from s_0: gradient ascent on the log posterior, or
    /// Metropolis-Hastings sampling of it.
    Infer {
        #[command(flatten)]
        problem: ProblemArg,
        #[arg(
            long = "inference",
            visible_alias = "method",
            value_parser = options::choice::<InferenceKind>()
        )]
        method: Option<InferenceKind>,
        #[command(flatten)]
        args: InferArgs,
        #[arg(long, value_parser = options::choice::<CombineKind>())]
        combine: Option<CombineKind>,
        #[arg(long, allow_hyphen_values = true)]
        answer_log: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Score a method by the paper's protocol and draw the robot's trajectory.
    Evaluate {
        #[command(flatten)]
        problem: ProblemArg,
        #[arg(long, value_parser = options::choice::<MethodKind>())]
        method: Option<MethodKind>,
        #[arg(long, allow_hyphen_values = true)]
        theta: Option<String>,
        #[arg(long, allow_hyphen_values = true)]
        theta_file: Option<String>,
        #[arg(long)]
        reward_file: Option<std::path::PathBuf>,
        #[arg(long, value_parser = options::choice::<CombineKind>())]
        combine: Option<CombineKind>,
        #[arg(long, allow_hyphen_values = true)]
        weight: Option<String>,
        #[arg(long, value_parser = options::choice::<InferenceKind>())]
        inference: Option<InferenceKind>,
        #[arg(long, allow_hyphen_values = true)]
        robot_temperature: Option<String>,
        #[arg(long, allow_hyphen_values = true)]
        robot_horizon: Option<String>,
        #[arg(long, allow_hyphen_values = true)]
        living_reward: Option<String>,
        #[command(flatten)]
        impact: ImpactArgs,
        #[command(flatten)]
        args: InferArgs,
        #[arg(long, allow_hyphen_values = true)]
        rollout_seed: Option<String>,
        #[arg(long)]
        risk: Option<String>,
        #[arg(long, allow_hyphen_values = true)]
        answer_log: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Why RLSP inferred what it did: the feature counts of Alice's likely
    /// pasts against her policy's, the most likely past, where she started,
    /// and the evidence for every horizon.
    Explain {
        #[command(flatten)]
        problem: ProblemArg,
        #[command(flatten)]
        flags: ExplainFlags,
        #[command(flatten)]
        args: InferArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Which of Alice's inferred preferences conflict with theta_spec, agree
    /// with it, are learned where it is silent, or are uncertain; and how
    /// often the robot's plan stays optimal under the posterior.
    Conflicts {
        #[command(flatten)]
        problem: ProblemArg,
        #[arg(
            long = "inference",
            visible_alias = "method",
            value_parser = options::choice::<ConflictInference>()
        )]
        method: Option<ConflictInference>,
        #[arg(long, allow_hyphen_values = true)]
        confidence: Option<String>,
        #[command(flatten)]
        args: InferArgs,
        /// Write conflicts.svg and conflicts.png here: each feature's
        /// marginal posterior with theta_spec marked.
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Ask Alice the questions worth most (comparisons of the robot's
    /// plans, or a feature's sign), updating the posterior and the plan
    /// after each answer.
    Ask {
        #[command(flatten)]
        problem: ProblemArg,
        #[command(flatten)]
        flags: AskFlags,
        #[command(flatten)]
        args: InferArgs,
        /// Print JSON (written even when an answer is refused: the rounds so
        /// far and the error).
        #[arg(long)]
        json: bool,
    },
    /// Validate a problem file (or build a built-in problem); print its size
    /// and features.
    Check {
        #[command(flatten)]
        problem: ProblemArg,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Every problem scored by every method, as the paper's Table 1 (docs/model.md section 8).
    Table1 {
        #[arg(long)]
        methods: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run one of the paper's experiments (or all) and write its CSV, figures
    /// and report under DIR/<experiment>/.
    Reproduce(rlsp_lab::cli::ReproduceArgs),
    /// Time one gradient (adjoint and the paper's DP) on the paper's problems
    /// and the scalable families, or what a subcommand names (samplers,
    /// queries, joint, scaling).
    Bench(rlsp_lab::cli::BenchArgs),
}
