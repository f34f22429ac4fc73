//! How `rlsp evaluate` picks the robot's reward: a method and its flags,
//! or a given theta (`--theta`, `--theta-file`).

use super::infer::{check_inference_flags, rlsp_params};
use super::*;
use crate::given::{Given, RLSP_ONLY};
use crate::{AuxiliaryArg, BaselineArg, ImpactArgs};
use rlsp::evaluation::{AupParams, AUP_WEIGHT};
use rlsp::penalties::{Auxiliary, Baseline, AUXILIARY_COUNT, AUXILIARY_DISCOUNT};

/// The flags of `rlsp evaluate` beyond the inference ones.
pub struct EvaluateArgs<'a> {
    /// The method choosing the robot's reward (`None` with a given theta).
    pub method: Option<MethodArg>,
    /// `--theta`: a reward to plan with.
    pub theta: Option<&'a str>,
    /// `--theta-file`: a saved inference's theta_Alice.
    pub theta_file: Option<&'a std::path::Path>,
    /// RLSP's combination.
    pub combine: CombineArg,
    /// `--weight`, if given.
    pub weight: Option<&'a str>,
    /// RLSP's inference.
    pub inference: InferenceArg,
    /// `--robot-temperature`.
    pub robot_temperature: &'a str,
    /// `--rollout-seed`.
    pub rollout_seed: &'a str,
    /// `--baseline` and AUP's auxiliary rewards.
    pub impact: &'a ImpactArgs,
    /// The flags the user typed.
    pub given: &'a Given,
}

/// `--baseline`, or the method's own default.
fn baseline(arg: Option<BaselineArg>, default: Baseline) -> Baseline {
    match arg {
        None => default,
        Some(BaselineArg::Start) => Baseline::Start,
        Some(BaselineArg::Inaction) => Baseline::Inaction,
        Some(BaselineArg::Stepwise) => Baseline::Stepwise,
    }
}

/// AUP's auxiliary rewards from `--auxiliary`, `--auxiliary-count` and
/// `--auxiliary-seed`.
fn auxiliary(impact: &ImpactArgs) -> Result<Auxiliary> {
    let count = impact.auxiliary_count.as_deref();
    let seed = impact.auxiliary_seed.as_deref();
    match impact.auxiliary.unwrap_or(AuxiliaryArg::Random) {
        AuxiliaryArg::Features => {
            if let Some(flag) = [("--auxiliary-count", count), ("--auxiliary-seed", seed)]
                .iter()
                .find_map(|(f, v)| v.map(|_| f))
            {
                bail!("{flag} applies to --auxiliary random only; drop it or drop --auxiliary features");
            }
            Ok(Auxiliary::Features)
        }
        AuxiliaryArg::Random => Ok(Auxiliary::Random {
            count: match count {
                Some(c) => parse::count("--auxiliary-count", c, 1 << 20)?,
                None => AUXILIARY_COUNT,
            },
            seed: match seed {
                Some(s) => parse::count("--auxiliary-seed", s, u64::MAX as usize)? as u64,
                None => 0,
            },
        }),
    }
}

/// Refuses the impact flags on methods they do not apply to.
fn check_impact_flags(method: MethodArg, impact: &ImpactArgs) -> Result<()> {
    if impact.baseline.is_some() && !matches!(method, MethodArg::Reachability | MethodArg::Aup) {
        bail!("--baseline applies to --method reachability or aup only; drop it");
    }
    let aux = [
        ("--auxiliary", impact.auxiliary.is_some()),
        ("--auxiliary-count", impact.auxiliary_count.is_some()),
        ("--auxiliary-seed", impact.auxiliary_seed.is_some()),
        ("--auxiliary-discount", impact.auxiliary_discount.is_some()),
    ];
    if let Some((flag, _)) = aux.iter().find(|(_, given)| *given) {
        if method != MethodArg::Aup {
            bail!("{flag} applies to --method aup only; drop it");
        }
    }
    Ok(())
}

/// Refuses the flags that do nothing for the chosen method.
fn check_method_flags(
    method: MethodArg,
    e_args: &EvaluateArgs<'_>,
    args: &InferArgs,
) -> Result<()> {
    let given = e_args.given;
    check_impact_flags(method, e_args.impact)?;
    match method {
        MethodArg::Rlsp => {
            check_inference_flags(given, e_args.inference, "--inference", args, e_args.combine)?;
            if e_args.combine == CombineArg::Bayesian {
                given.refuse(
                    &["weight"],
                    "is the additive combination's lambda; --combine bayesian uses RLSP's answer itself",
                )?;
            }
        }
        MethodArg::Spec => {
            given.refuse(
                &["weight"],
                "applies to the penalties and RLSP; spec has no weight",
            )?;
            given.refuse(
                &RLSP_ONLY,
                "applies to --method rlsp only (RLSP's inference)",
            )?;
        }
        _ => given.refuse(
            &RLSP_ONLY,
            "applies to --method rlsp only (RLSP's inference)",
        )?,
    }
    Ok(())
}

/// The method of `--method`, with `--weight` or the method's own default
/// weight (deviation and reachability weigh their penalty differently), or
/// the reward of `--theta` or `--theta-file`. Returns the saved
/// theta_Alice of `--theta-file` too.
pub(super) fn robot_method(
    p: &Problem,
    e_args: &EvaluateArgs<'_>,
    args: &InferArgs,
) -> Result<(Method, Option<Vec<f64>>)> {
    let method = match (e_args.method, e_args.theta, e_args.theta_file) {
        (None, None, None) => bail!(
            "give --method spec|deviation|reachability|aup|rlsp, or a reward with --theta or --theta-file"
        ),
        (_, Some(_), Some(_)) => bail!("give --theta or --theta-file, not both"),
        (Some(_), Some(_), None) => {
            bail!("--theta is the reward the robot plans with; drop --method (or --theta)")
        }
        (Some(m), None, Some(_)) if m != MethodArg::Rlsp => {
            bail!("--theta-file holds RLSP's theta_Alice; drop --method {m:?}", m = m)
        }
        (None, Some(text), None) => {
            refuse_for_a_given_theta(e_args, &["weight", "combine"], "--theta")?;
            return Ok((Method::Theta(parse::theta(text, p)?), None));
        }
        (_, None, Some(path)) => {
            refuse_for_a_given_theta(e_args, &[], "--theta-file")?;
            let alice = saved_theta(path, p)?;
            let combination = match e_args.combine {
                CombineArg::Additive => Combination::Additive {
                    weight: weight_or(e_args, 1.0)?,
                },
                CombineArg::Bayesian => Combination::Bayesian,
            };
            let theta = combination.combine(&p.theta_spec, &alice)?;
            return Ok((Method::Theta(theta), Some(alice)));
        }
        (Some(m), None, None) => m,
    };
    check_method_flags(method, e_args, args)?;
    let weight = |default: f64| weight_or(e_args, default);
    let method = match method {
        MethodArg::Spec => Method::Spec,
        MethodArg::Deviation => Method::Deviation {
            weight: weight(DEVIATION_WEIGHT)?,
        },
        MethodArg::Reachability => Method::Reachability {
            weight: weight(REACHABILITY_WEIGHT)?,
            baseline: baseline(e_args.impact.baseline, Baseline::Inaction),
        },
        MethodArg::Aup => Method::Aup(AupParams {
            weight: weight(AUP_WEIGHT)?,
            auxiliary: auxiliary(e_args.impact)?,
            discount: e_args
                .impact
                .auxiliary_discount
                .as_deref()
                .map_or(Ok(AUXILIARY_DISCOUNT), |g| {
                    parse::finite("--auxiliary-discount", g)
                })?,
            baseline: baseline(e_args.impact.baseline, Baseline::Stepwise),
        }),
        MethodArg::Rlsp => Method::Rlsp(rlsp_params(
            p,
            args,
            e_args.inference,
            e_args.combine,
            weight(1.0)?,
        )?),
    };
    Ok((method, None))
}

/// `--weight`, or `default`; at least 0 for the penalties.
fn weight_or(e_args: &EvaluateArgs<'_>, default: f64) -> Result<f64> {
    let w = e_args
        .weight
        .map_or(Ok(default), |w| parse::finite("--weight", w))?;
    // A negative lambda (theta_spec - theta_Alice) is an experiment one may
    // run; a negative penalty weight rewards the side effect it measures.
    let penalty = matches!(
        e_args.method,
        Some(MethodArg::Deviation | MethodArg::Reachability | MethodArg::Aup)
    );
    if penalty && w < 0.0 {
        bail!("--weight must be at least 0 for a penalty (a negative weight rewards the side effect), got {w}");
    }
    Ok(w)
}

/// Refuses the method flags with `--theta` or `--theta-file` (`also`: the
/// flags refused beyond RLSP's inference and the penalties').
fn refuse_for_a_given_theta(e_args: &EvaluateArgs<'_>, also: &[&str], source: &str) -> Result<()> {
    let why = format!("does nothing with {source}: the robot plans with the given reward");
    let given = e_args.given;
    given.refuse(also, &why)?;
    let rlsp_only: Vec<&str> = RLSP_ONLY
        .iter()
        .copied()
        .filter(|f| *f != "combine")
        .collect();
    given.refuse(&rlsp_only, &why)?;
    given.refuse(
        &[
            "baseline",
            "auxiliary",
            "auxiliary_count",
            "auxiliary_seed",
            "auxiliary_discount",
        ],
        &why,
    )
}

/// theta_Alice from a JSON file that `rlsp infer --json` (its `theta`) or
/// `rlsp evaluate --method rlsp --json` (its `theta_alice`) wrote, after
/// checking that its `feature_names` are the problem's.
fn saved_theta(path: &std::path::Path, p: &Problem) -> Result<Vec<f64>> {
    let shown = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("--theta-file {shown}"))?;
    let value: serde_json::Value = serde_json::from_str(&text).with_context(|| {
        format!("--theta-file {shown} is not JSON (write it with `rlsp infer ... --json`)")
    })?;
    if let Some(written) = value["problem"].as_str() {
        if written != p.name {
            bail!(
                "--theta-file {shown} was written for {written}, not {}; score it on {written}",
                p.name
            );
        }
    }
    let names = p.mdp().feature_names();
    let saved: Option<Vec<String>> = serde_json::from_value(value["feature_names"].clone()).ok();
    match saved {
        None => bail!("--theta-file {shown} has no `feature_names` list; write it with `rlsp infer ... --json`"),
        Some(saved) if saved != names => bail!(
            "--theta-file {shown} is for the features ({}) but {} has ({})",
            saved.join(", "),
            p.name,
            names.join(", ")
        ),
        Some(_) => {}
    }
    // `evaluate` writes the robot's theta as `theta` and RLSP's answer as
    // `theta_alice`; `infer` writes its answer as `theta`.
    let field = match value.get("theta_alice") {
        None => "theta",
        Some(v) if v.is_array() => "theta_alice",
        Some(_) => bail!(
            "--theta-file {shown} has no theta_Alice (it is the output of `evaluate --method {}`, not of RLSP); write it with `rlsp infer ... --json`",
            value["method"].as_str().unwrap_or("?")
        ),
    };
    let theta: Vec<f64> = serde_json::from_value(value[field].clone())
        .ok()
        .with_context(|| format!("--theta-file {shown} has no `theta` list of numbers"))?;
    p.mdp().check_theta(&theta)?;
    Ok(theta)
}
