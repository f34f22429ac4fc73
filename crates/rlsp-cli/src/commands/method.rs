//! How `rlsp evaluate` picks the robot's reward: its flags translated
//! into the library's method options (`rlsp::options::MethodOptions`),
//! which apply the defaults and refuse what does not fit; a reward given
//! with `--theta`, `--theta-file` or `--reward-file` read here.

use super::*;
use crate::ImpactArgs;
use rlsp::options::{
    CombineKind, ImpactOptions, InferenceKind, MethodKind, MethodOptions, Observed,
};

/// The flags of `rlsp evaluate` beyond the inference ones.
pub struct EvaluateArgs<'a> {
    /// The method choosing the robot's reward.
    pub method: Option<MethodKind>,
    /// `--theta`: a reward to plan with.
    pub theta: Option<&'a str>,
    /// `--theta-file`: a saved inference's theta_Alice.
    pub theta_file: Option<&'a str>,
    /// `--reward-file`: a reward per state.
    pub reward_file: Option<&'a std::path::Path>,
    /// RLSP's combination.
    pub combine: Option<CombineKind>,
    /// `--weight`.
    pub weight: Option<&'a str>,
    /// RLSP's inference.
    pub inference: Option<InferenceKind>,
    /// `--robot-temperature`.
    pub robot_temperature: Option<&'a str>,
    /// `--rollout-seed`.
    pub rollout_seed: Option<&'a str>,
    /// `--robot-horizon`.
    pub robot_horizon: Option<&'a str>,
    /// `--living-reward`.
    pub living_reward: Option<&'a str>,
    /// `--baseline` and AUP's auxiliary rewards.
    pub impact: &'a ImpactArgs,
    /// `--risk`.
    pub risk: Option<&'a str>,
    /// `--answer-log`.
    pub answer_log: Option<&'a str>,
}

/// The impact penalties' options from their flags.
fn impact_options(impact: &ImpactArgs) -> Result<ImpactOptions> {
    Ok(ImpactOptions {
        baseline: impact.baseline,
        auxiliary: impact.auxiliary,
        auxiliary_count: impact
            .auxiliary_count
            .as_deref()
            .map(|c| rlsp::options::schema::parse_count(Opt::AuxiliaryCount, c))
            .transpose()?,
        auxiliary_seed: impact
            .auxiliary_seed
            .as_deref()
            .map(|s| rlsp::options::schema::parse_count(Opt::AuxiliarySeed, s).map(|s| s as u64))
            .transpose()?,
        auxiliary_discount: impact
            .auxiliary_discount
            .as_deref()
            .map(|g| rlsp::options::schema::parse_number(Opt::AuxiliaryDiscount, g))
            .transpose()?,
    })
}

/// The method of `--method` (rlsp unless given) with its flags, or the
/// reward of `--theta` or `--theta-file`; returns the saved theta_Alice of
/// `--theta-file` too.
pub(super) fn robot_method(
    p: &Problem,
    joint: Option<&rlsp::JointProblem>,
    e_args: &EvaluateArgs<'_>,
    args: &InferArgs,
) -> Result<(Method, Option<Vec<f64>>)> {
    let theta_alice = e_args
        .theta_file
        .map(|given| rlsp::theta::theta_alice(given, p))
        .transpose()?;
    let opts = MethodOptions {
        method: e_args.method,
        theta: e_args.theta.map(|t| parse::theta(t, p)).transpose()?,
        reward: e_args
            .reward_file
            .map(|path| parse::state_reward_file(path, p.mdp().n_states()))
            .transpose()?,
        theta_alice: theta_alice.clone(),
        weight: e_args
            .weight
            .map(|w| rlsp::options::schema::parse_number(Opt::Weight, w))
            .transpose()?,
        impact: impact_options(e_args.impact)?,
        rlsp: rlsp::options::RlspOptions {
            risk: e_args.risk.map(rlsp::evaluation::Risk::parse).transpose()?,
            answer_log: e_args.answer_log.map(Into::into),
            ..crate::options::rlsp_options(args, e_args.inference, e_args.combine)?
        },
    };
    let method = match joint {
        Some(jp) => opts.resolve(Observed::Joint(jp)),
        None => opts.resolve(p),
    }
    .map_err(|e| crate::options::seeds_error(e, args))?;
    let (method, choice) = opts.resolve_horizon(p, method).context("--horizon auto")?;
    if let Some(choice) = choice {
        super::infer::report_horizon(p, &choice);
    }
    Ok((method, theta_alice))
}
