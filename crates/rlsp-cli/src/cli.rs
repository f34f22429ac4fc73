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
        /// theta, comma-separated, one value per feature.
        #[arg(
            long,
            allow_hyphen_values = true,
            value_name = "V1,V2,..",
            required_unless_present = "reward_file",
            conflicts_with = "reward_file"
        )]
        theta: Option<String>,
        /// Instead of theta, a reward per state (a file of |S| numbers,
        /// separated by commas, spaces or newlines, or a JSON array): prints
        /// d log p / d r per state, for a reward model of any form.
        #[arg(long, value_name = "FILE")]
        reward_file: Option<std::path::PathBuf>,
        /// Alice's start: the problem's known s_{-T}, or uniform over all
        /// states.
        #[arg(long, value_parser = options::choice::<rlsp::options::StartKind>())]
        start: Option<rlsp::options::StartKind>,
        /// Alice's horizon H_A in actions.
        #[arg(long, allow_hyphen_values = true, value_name = "N")]
        horizon: Option<String>,
        /// Alice's temperature (1 / beta).
        #[arg(long, allow_hyphen_values = true, value_name = "TAU")]
        temperature: Option<String>,
        /// Gradient algorithm.
        #[arg(long, value_enum, default_value = "adjoint")]
        algorithm: AlgorithmArg,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Infer theta_Alice from s_0: gradient ascent on the log posterior, or
    /// Metropolis-Hastings sampling of it.
    Infer {
        #[command(flatten)]
        problem: ProblemArg,
        /// How the posterior is explored: its mode (gradient ascent) or its
        /// mean (sampling); the same choice as `evaluate --inference`.
        #[arg(
            long = "inference",
            visible_alias = "method",
            value_name = "INFERENCE",
            value_parser = options::choice::<InferenceKind>()
        )]
        method: Option<InferenceKind>,
        #[command(flatten)]
        args: InferArgs,
        /// How theta_Alice meets theta_spec: additive (prior centred at 0;
        /// the robot would plan with theta_spec + theta_Alice) or bayesian
        /// (prior centred at theta_spec).
        #[arg(long, value_parser = options::choice::<CombineKind>())]
        combine: Option<CombineKind>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Score a method by the paper's protocol and draw the robot's trajectory.
    Evaluate {
        #[command(flatten)]
        problem: ProblemArg,
        /// The method choosing the robot's reward (or give --theta or
        /// --theta-file instead): theta_spec alone, minus a penalty
        /// (deviation, reachability, aup), or with RLSP's inference.
        #[arg(long, value_parser = options::choice::<MethodKind>())]
        method: Option<MethodKind>,
        /// Score this reward directly: the robot plans with it. One value
        /// per feature, name=value pairs (unnamed features 0), `true` or
        /// `spec`.
        #[arg(
            long,
            allow_hyphen_values = true,
            value_name = "V1,..|NAME=V,..|true|spec"
        )]
        theta: Option<String>,
        /// Score a saved inference: the theta_Alice of `rlsp infer --json`
        /// (or of `evaluate --method rlsp --json`), combined with theta_spec
        /// as --combine says.
        #[arg(long, value_name = "FILE")]
        theta_file: Option<std::path::PathBuf>,
        /// Score a reward given per state (a reward model's output): a file
        /// of |S| numbers separated by commas, spaces or newlines, or a
        /// JSON array. The robot plans with it as it is.
        #[arg(long, value_name = "FILE")]
        reward_file: Option<std::path::PathBuf>,
        /// How RLSP's reward is combined with theta_spec: additive
        /// (theta_spec + W * theta_Alice, prior centred at 0) or bayesian
        /// (the posterior mode with the prior centred at theta_spec).
        #[arg(long, value_parser = options::choice::<CombineKind>())]
        combine: Option<CombineKind>,
        /// Penalty weight, or RLSP's lambda.
        #[arg(long, allow_hyphen_values = true, value_name = "W")]
        weight: Option<String>,
        /// RLSP's inference: the posterior mode (gradient ascent, laplace)
        /// or mean (sampling, nuts); the same choice as `infer --inference`.
        #[arg(long, value_parser = options::choice::<InferenceKind>())]
        inference: Option<InferenceKind>,
        /// The robot's planning temperature (0 = hard), a comma-separated
        /// list, or `sweep` for 0,0.1,0.5,1,5,10; the reference policy for
        /// theta_true plans at the same temperature.
        #[arg(long, allow_hyphen_values = true, value_name = "T|T1,T2,..|sweep")]
        robot_temperature: Option<String>,
        /// States the robot plans over, s_0 included.
        #[arg(long, allow_hyphen_values = true, value_name = "N")]
        robot_horizon: Option<String>,
        /// Reward per state the robot is in.
        #[arg(long, allow_hyphen_values = true, value_name = "R")]
        living_reward: Option<String>,
        #[command(flatten)]
        impact: ImpactArgs,
        #[command(flatten)]
        args: InferArgs,
        /// Seed of the drawn rollout (stochastic problems).
        #[arg(long, allow_hyphen_values = true, value_name = "S")]
        rollout_seed: Option<String>,
        /// RLSP: plan for the posterior mean, or cautiously among the plans
        /// for posterior draws (`cvar:ALPHA`: the best mean of the worst
        /// ALPHA of returns; `quantile:ALPHA`); needs --inference nuts,
        /// laplace or sampling.
        #[arg(long, value_name = "mean|cvar:A|quantile:A")]
        risk: Option<String>,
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
        /// The posterior read: NUTS draws, the Laplace Gaussian, or the
        /// random-walk chain.
        #[arg(
            long,
            visible_alias = "inference",
            value_parser = options::choice::<ConflictInference>()
        )]
        method: Option<ConflictInference>,
        /// Probability a verdict needs, and each interval's mass; in (0.5, 1).
        #[arg(long, allow_hyphen_values = true, value_name = "C")]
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
        /// The methods (columns), comma-separated, any of
        /// spec,deviation,reachability,aup,rlsp; printed in that order.
        #[arg(
            long,
            value_name = "M1,M2,..",
            default_value = "spec,deviation,reachability,rlsp"
        )]
        methods: String,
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
