//! `rlsp evaluate`: a method scored by the paper's protocol, at one robot
//! temperature or several.

use super::infer::{check_inference_flags, diverged, inference_warnings, rlsp_params, warn};
use super::*;
use crate::given::{Given, RLSP_ONLY};
use crate::{AuxiliaryArg, BaselineArg, ImpactArgs};
use rlsp::evaluation::InferenceOutcome;
use rlsp::evaluation::{AupParams, AUP_WEIGHT};
use rlsp::penalties::{Auxiliary, Baseline, AUXILIARY_COUNT, AUXILIARY_DISCOUNT};
use rlsp::planning::Trajectory;

/// The flags of `rlsp evaluate` beyond the inference ones.
pub struct EvaluateArgs<'a> {
    /// The method choosing the robot's reward.
    pub method: MethodArg,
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

/// `rlsp evaluate`
pub fn evaluate(
    arg: &ProblemArg,
    e_args: EvaluateArgs<'_>,
    args: &InferArgs,
    json: bool,
) -> Result<()> {
    let p = &load(arg)?;
    let method = robot_method(p, &e_args, args)?;
    let seed = parse::count("--rollout-seed", e_args.rollout_seed, u64::MAX as usize)? as u64;
    let temperatures = parse::temperatures(
        "--robot-temperature",
        e_args.robot_temperature,
        &SOFT_TEMPERATURES,
    )?;
    let evaluations =
        evaluation::evaluate_temperatures(p, &method, &EvaluationParams::default(), &temperatures)
            .map_err(|e| diverged(e, args))?;
    let warnings = match (&method, &evaluations[0].reward.inference) {
        (Method::Rlsp(params), Some(outcome)) => inference_warnings(p, params, outcome),
        _ => Vec::new(),
    };
    warn(&warnings);
    if evaluations.len() > 1 {
        return evaluate_sweep(&p.name, p, &evaluations, &temperatures, &warnings, json);
    }
    let e = &evaluations[0];
    let temperature = temperatures[0];
    let trajectory = rollout_seeded(p.mdp(), &e.policy, p.observed_state, seed)
        .context("rolling out the robot's policy")?;
    if json {
        return print_evaluation_json(p, e, &method, temperature, &trajectory, &warnings);
    }
    print_score_and_reward(p, e, &method, temperature);
    if let Some(inf) = e.reward.inference.as_ref() {
        print_theta_alice(p.mdp().feature_names(), inf);
    }
    print_trajectory(p, &trajectory);
    Ok(())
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
fn check_method_flags(e_args: &EvaluateArgs<'_>, args: &InferArgs) -> Result<()> {
    let given = e_args.given;
    check_impact_flags(e_args.method, e_args.impact)?;
    match e_args.method {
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
/// weight (deviation and reachability weigh their penalty differently).
fn robot_method(p: &Problem, e_args: &EvaluateArgs<'_>, args: &InferArgs) -> Result<Method> {
    check_method_flags(e_args, args)?;
    let weight = |default: f64| -> Result<f64> {
        let w = e_args
            .weight
            .map_or(Ok(default), |w| parse::finite("--weight", w))?;
        if w < 0.0 {
            bail!("--weight must be at least 0 (it multiplies a penalty or theta_Alice), got {w}");
        }
        Ok(w)
    };
    Ok(match e_args.method {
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
    })
}

/// `rlsp evaluate --json` at one robot temperature, with the drawn rollout.
fn print_evaluation_json(
    p: &Problem,
    e: &evaluation::Evaluation,
    method: &Method,
    temperature: f64,
    trajectory: &Trajectory,
    warnings: &[String],
) -> Result<()> {
    let mdp = p.mdp();
    let actions = p.world.action_names();
    let inference = e.reward.inference.as_ref();
    print_json(&json!({
        "problem": p.name,
        "method": e.method,
        "robot_temperature": temperature,
        "score": e.score,
        "achieved": e.achieved,
        "best": e.best,
        "theta": e.reward.theta,
        "theta_alice": inference.map(|r| &r.theta),
        "acceptance_rate": inference.and_then(|r| r.samples.as_ref()).map(|s| s.acceptance_rate()),
        "feature_names": mdp.feature_names(),
        "penalty": penalty_json(method),
        "warnings": warnings,
        "trajectory": {
            "states": trajectory.states,
            "actions": trajectory.actions.iter().map(|&a| actions[a].as_str()).collect::<Vec<_>>(),
        },
    }))
}

/// The settings of a penalty method (null for spec and RLSP).
fn penalty_json(method: &Method) -> serde_json::Value {
    match method {
        Method::Deviation { weight } => json!({"weight": weight}),
        Method::Reachability { weight, baseline } => {
            json!({"weight": weight, "baseline": baseline.name()})
        }
        Method::Aup(a) => {
            let (auxiliary, count, seed) = match a.auxiliary {
                Auxiliary::Random { count, seed } => ("random", Some(count), Some(seed)),
                Auxiliary::Features => ("features", None, None),
            };
            json!({
                "weight": a.weight,
                "baseline": a.baseline.name(),
                "auxiliary": auxiliary,
                "auxiliary_count": count,
                "auxiliary_seed": seed,
                "auxiliary_discount": a.discount,
            })
        }
        Method::Spec | Method::Rlsp(_) => serde_json::Value::Null,
    }
}

/// The score line and the robot's reward, penalty term included, as text.
fn print_score_and_reward(
    p: &Problem,
    e: &evaluation::Evaluation,
    method: &Method,
    temperature: f64,
) {
    let name = &p.name;
    let soft = if temperature > 0.0 {
        format!(", robot temperature {temperature}")
    } else {
        String::new()
    };
    println!(
        "{name}, method {}{soft}: score {:.3} (true return {:.3} of {:.3}, living reward included)",
        e.method, e.score, e.achieved, e.best
    );
    let penalty = match method {
        Method::Deviation { weight } => format!(" - {weight} * |f(s) - f(s_0)|"),
        Method::Reachability { weight, baseline } => format!(
            " - {weight} * relative reachability (against the {} baseline)",
            baseline.name()
        ),
        Method::Aup(a) => format!(
            " - {} * AUP penalty (against the {} baseline, discount {}, {})",
            a.weight,
            a.baseline.name(),
            a.discount,
            match a.auxiliary {
                Auxiliary::Random { count, seed } =>
                    format!("{count} random auxiliary rewards, seed {seed}"),
                Auxiliary::Features => "the features as auxiliary rewards".into(),
            }
        ),
        _ => String::new(),
    };
    println!(
        "reward: theta . f(s){penalty}, theta =\n{}",
        named(p.mdp().feature_names(), &e.reward.theta)
    );
}

/// RLSP's inferred theta_Alice, with how it was found (ascent or sampling).
fn print_theta_alice(feature_names: &[String], inf: &InferenceOutcome) {
    let how = match (&inf.ascent, &inf.samples) {
        (Some(a), _) => format!("{} steps", a.trace.len()),
        (None, Some(s)) => format!(
            "posterior mean of {} samples, acceptance rate {:.4}",
            s.n_samples(),
            s.acceptance_rate()
        ),
        (None, None) => String::new(),
    };
    println!("theta_Alice ({how}):\n{}", named(feature_names, &inf.theta));
}

/// The robot's rollout from s_0, one drawn state per step, five to a row.
fn print_trajectory(p: &Problem, trajectory: &Trajectory) {
    let actions = p.world.action_names();
    println!(
        "\nrobot trajectory from s_0 (legend: {}):\n",
        p.world.legend().unwrap_or("states are numbered, not drawn")
    );
    let blocks: Vec<String> = trajectory
        .states
        .iter()
        .enumerate()
        .map(|(t, &s)| {
            let label = if t == 0 {
                "t=0 s_0".to_string()
            } else {
                format!("t={t} {}", actions[trajectory.actions[t - 1]])
            };
            format!("{label}\n{}", draw(p, s))
        })
        .collect();
    print!("{}", side_by_side(&blocks, 5));
}

/// `rlsp evaluate` at several robot temperatures: one score per line.
fn evaluate_sweep(
    name: &str,
    p: &Problem,
    evaluations: &[evaluation::Evaluation],
    temperatures: &[f64],
    warnings: &[String],
    json: bool,
) -> Result<()> {
    let e0 = &evaluations[0];
    if json {
        let scores: Vec<_> = evaluations
            .iter()
            .zip(temperatures)
            .map(|(e, t)| {
                json!({"robot_temperature": t, "score": e.score, "achieved": e.achieved, "best": e.best})
            })
            .collect();
        return print_json(&json!({
            "problem": name,
            "method": e0.method,
            "scores": scores,
            "theta": e0.reward.theta,
            "theta_alice": e0.reward.inference.as_ref().map(|r| &r.theta),
            "feature_names": p.mdp().feature_names(),
            "warnings": warnings,
        }));
    }
    println!(
        "{name}, method {}: score by robot temperature (the theta_true policy plans at the same temperature)",
        e0.method
    );
    println!(
        "{:>11} {:>7} {:>9} {:>9}",
        "temperature", "score", "achieved", "best"
    );
    for (e, t) in evaluations.iter().zip(temperatures) {
        println!(
            "{:>11} {:>7.3} {:>9.3} {:>9.3}",
            t, e.score, e.achieved, e.best
        );
    }
    Ok(())
}
