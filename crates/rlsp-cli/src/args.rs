//! The flag types the subcommands share: value enums and flattened groups
//! of options.

use clap::ValueEnum;

/// Where Alice started.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Start {
    /// The problem's known s_{-T}.
    Known,
    /// Uniform over every state.
    Uniform,
}

/// Starting point of gradient ascent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InitArg {
    /// theta = 0.
    Zero,
    /// theta = 0.01 * N(0, I), seeded by --seed.
    Random,
}

/// Prior on theta.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PriorArg {
    /// Gaussian, mean 0 (or theta_spec with --combine bayesian), std --prior-std.
    Gaussian,
    /// Laplace, scale --prior-std, centred as the Gaussian is.
    Laplace,
    /// None: maximum likelihood.
    None,
}

/// Gradient algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgorithmArg {
    /// Adjoint (reverse-mode) pass, O(H nnz(P)) time, O(H |S|) memory.
    Adjoint,
    /// The paper's DP (section 3), O(H nnz(P) F), plain f64.
    Dp,
}

/// Baseline or RLSP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Plan with theta_spec alone.
    Spec,
    /// theta_spec minus W times the feature distance to s_0 (W = 0.5).
    Deviation,
    /// theta_spec minus W times relative reachability (W = 1).
    Reachability,
    /// theta_spec minus W times the attainable-utility (AUP) penalty (W = 1).
    Aup,
    /// Infer theta_Alice from s_0 and combine it with theta_spec.
    Rlsp,
}

/// What an impact penalty compares the robot's state with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BaselineArg {
    /// s_0, at every step.
    Start,
    /// The state after t no-ops from s_0 (the paper's, for reachability).
    Inaction,
    /// The state one no-op after the robot's previous state (AUP's).
    Stepwise,
}

/// AUP's auxiliary rewards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AuxiliaryArg {
    /// --auxiliary-count random state rewards, uniform in [0, 1).
    Random,
    /// One per feature of the problem.
    Features,
}

/// Options of the impact penalties (reachability, AUP).
#[derive(clap::Args, Debug, Clone)]
pub struct ImpactArgs {
    /// What reachability and AUP compare with [default: inaction for
    /// reachability, stepwise for aup].
    #[arg(long, value_enum)]
    pub baseline: Option<BaselineArg>,
    /// AUP's auxiliary rewards [default: random].
    #[arg(long, value_enum)]
    pub auxiliary: Option<AuxiliaryArg>,
    /// AUP: number of random auxiliary rewards [default: 10].
    #[arg(long, allow_hyphen_values = true, value_name = "N")]
    pub auxiliary_count: Option<String>,
    /// AUP: seed of the random auxiliary rewards [default: 0].
    #[arg(long, allow_hyphen_values = true, value_name = "S")]
    pub auxiliary_seed: Option<String>,
    /// AUP: discount of the auxiliary rewards' values, in (0, 0.999]
    /// [default: 0.99].
    #[arg(long, allow_hyphen_values = true, value_name = "G")]
    pub auxiliary_discount: Option<String>,
}

/// How RLSP explores the posterior over theta_Alice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InferenceArg {
    /// The posterior mode by gradient ascent (the paper's Table 1).
    GradientAscent,
    /// The posterior mean of a Metropolis-Hastings chain (Appendix C).
    Sampling,
    /// The posterior mean of the No-U-Turn sampler's chains (exact
    /// gradients; mean, sd, quantiles, ESS, R-hat per feature).
    Nuts,
    /// The mode by gradient ascent and the Laplace approximation around it
    /// (sd, correlations, log evidence).
    Laplace,
}

/// How RLSP's reward is combined with theta_spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CombineArg {
    /// theta_spec + W * theta_Alice (W = 1), prior centred at 0.
    Additive,
    /// Posterior mode with the prior centred at theta_spec.
    Bayesian,
}

/// Options shared by the commands that run inference.
#[derive(clap::Args, Debug, Clone)]
pub struct InferArgs {
    /// Alice's start: the problem's known s_{-T}, or uniform over all states
    /// [default: known, or the problem file's `start`].
    #[arg(long, value_enum)]
    pub start: Option<Start>,
    /// Alice's horizon H_A in actions, or `auto` (the horizon in
    /// 1..=max(2 H, 20) with the largest Laplace evidence) [default: the
    /// problem's own].
    #[arg(long, allow_hyphen_values = true, value_name = "N|auto")]
    pub horizon: Option<String>,
    /// Starting theta of gradient ascent.
    #[arg(long, value_enum, default_value = "random")]
    pub init: InitArg,
    /// Seed of the random start, and of the sampler's chain.
    #[arg(
        long,
        default_value = "0",
        allow_hyphen_values = true,
        value_name = "S"
    )]
    pub seed: String,
    /// Several seeds, `A-B` (inclusive) or `A,B,..`: one run per seed, then
    /// the mean and spread over them.
    #[arg(long, value_name = "A-B|A,B,..", conflicts_with = "seed")]
    pub seeds: Option<String>,
    /// Most gradient steps.
    #[arg(
        long,
        default_value = "50",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub steps: String,
    /// Learning rate.
    #[arg(
        long,
        default_value = "0.1",
        allow_hyphen_values = true,
        value_name = "LR"
    )]
    pub lr: String,
    /// Prior on theta.
    #[arg(long, value_enum, default_value = "gaussian")]
    pub prior: PriorArg,
    /// Standard deviation (Gaussian) or scale (Laplace) of the prior.
    #[arg(
        long,
        default_value = "0.5",
        allow_hyphen_values = true,
        value_name = "STD"
    )]
    pub prior_std: String,
    /// Alice's temperature (1 / beta) [default: 1, or the problem file's].
    #[arg(long, allow_hyphen_values = true, value_name = "TAU")]
    pub temperature: Option<String>,
    /// Sampling: proposals, burn-in included (one sample per proposal).
    #[arg(
        long,
        default_value = "10000",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub samples: String,
    /// Sampling: leading samples discarded.
    #[arg(
        long,
        default_value = "1000",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub burn_in: String,
    /// Sampling: standard deviation of the random-walk move per coordinate.
    #[arg(
        long,
        default_value = "0.01",
        allow_hyphen_values = true,
        value_name = "S"
    )]
    pub step_size: String,
    /// NUTS: kept draws per chain.
    #[arg(
        long,
        default_value = "1000",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub draws: String,
    /// NUTS: warm-up draws per chain (step size and mass matrix adapted,
    /// then discarded).
    #[arg(
        long,
        default_value = "1000",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub tune: String,
    /// NUTS: number of chains, run in parallel.
    #[arg(
        long,
        default_value = "4",
        allow_hyphen_values = true,
        value_name = "N"
    )]
    pub chains: String,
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
    #[arg(long, value_enum, default_value = "gradient-ascent")]
    pub inference: InferenceArg,
    /// Write explain.svg and explain.png here: where Alice probably was, the
    /// most likely path over it, and the evidence curve.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

/// The memory budget, on every command.
#[derive(clap::Args, Debug, Clone)]
pub struct MemoryArg {
    /// Refuse work estimated to need more memory than SIZE (100M, 8G)
    /// [default: the memory the OS reports available]
    #[arg(long, value_name = "SIZE", global = true, value_parser = parse_memory)]
    pub max_memory: Option<u64>,
}

/// `--max-memory`'s value, in bytes.
fn parse_memory(text: &str) -> Result<u64, String> {
    rlsp::memory::parse_size(text).map_err(|e| e.to_string())
}
