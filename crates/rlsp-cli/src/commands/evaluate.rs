//! `rlsp evaluate`: a method scored by the paper's protocol, at one robot
//! temperature or several.

use super::infer::{diverged, inference_warnings, warn};
use super::method::{robot_method, EvaluateArgs};
use super::trajectory::{print_trajectory, score_note, trajectory_json};
use super::*;
use rlsp::evaluation::InferenceOutcome;
use rlsp::penalties::Auxiliary;
use rlsp::planning::Trajectory;

/// `rlsp evaluate`
pub fn evaluate(
    arg: &ProblemArg,
    e_args: EvaluateArgs<'_>,
    args: &InferArgs,
    json: bool,
) -> Result<()> {
    let fp = load_named(arg)?;
    let jp = super::joint::joint_of(&fp);
    let p = &fp.problem;
    let (method, saved_alice) = robot_method(p, fp.joint.as_ref(), &e_args, args)?;
    let eval = evaluation_params(&e_args)?;
    if let Method::Rlsp(params) = &method {
        if evaluation::is_joint(jp.len(), params) {
            if e_args.robot_temperature.is_some() || args.seeds.is_some() {
                bail!("a joint evaluation (several observations or --combine frame) scores at one robot temperature and one seed; drop --robot-temperature and --seeds");
            }
            let seed = e_args.rollout_seed.map_or(Ok(0), |s| {
                rlsp::options::schema::parse_count(Opt::RolloutSeed, s)
            })? as u64;
            return super::joint::evaluate(&jp, &method, &eval, (args, seed, json));
        }
    }
    let temperatures = match e_args.robot_temperature {
        Some(t) => parse::temperatures("--robot-temperature", t, &SOFT_TEMPERATURES)?,
        None => vec![eval.temperature],
    };
    if let (Some(text), Method::Rlsp(params)) = (&args.seeds, &method) {
        if temperatures != [eval.temperature] {
            bail!("--seeds scores at one robot temperature (the default); drop --robot-temperature or --seeds");
        }
        let seeds = super::seeds::parse_seeds(text)?;
        return super::seeds::evaluate_seeds(p, params, &seeds, &eval, json)
            .map_err(|e| e.context("scoring the seeds"));
    }
    let seed = e_args.rollout_seed.map_or(Ok(0), |s| {
        rlsp::options::schema::parse_count(Opt::RolloutSeed, s)
    })? as u64;
    let evaluations = evaluation::evaluate_temperatures(p, &method, &eval, &temperatures)
        .map_err(|e| diverged(e, args))?;
    let warnings = match (&method, &evaluations[0].reward.inference) {
        (Method::Rlsp(params), Some(outcome)) => inference_warnings(p, params, outcome),
        _ => Vec::new(),
    };
    warn(&warnings);
    if evaluations.len() > 1 {
        let alice = theta_alice(&evaluations[0], saved_alice.as_deref());
        return evaluate_sweep(
            p,
            &method,
            &evaluations,
            &temperatures,
            (alice, &warnings),
            json,
        );
    }
    let e = &evaluations[0];
    let temperature = temperatures[0];
    let trajectory = rollout_seeded(p.mdp(), &e.policy, p.observed_state, seed)
        .context("rolling out the robot's policy")?;
    if json {
        let alice = theta_alice(e, saved_alice.as_deref());
        let extra = (alice, &warnings[..], seed);
        return print_evaluation_json(p, e, (&method, &eval), temperature, &trajectory, extra);
    }
    print_score_and_reward(p, e, &method, temperature);
    if let Some(inf) = e.reward.inference.as_ref() {
        print_theta_alice(p.mdp().feature_names(), inf);
    }
    if let Some(alice) = &saved_alice {
        println!(
            "theta_Alice (from --theta-file):\n{}",
            named(p.mdp().feature_names(), alice)
        );
    }
    print_trajectory(p, &trajectory);
    Ok(())
}

/// The protocol's settings from `--robot-horizon` and `--living-reward`
/// (the robot temperatures are a list, run one by one).
fn evaluation_params(e_args: &EvaluateArgs<'_>) -> Result<EvaluationParams> {
    Ok(rlsp::options::EvaluationOptions {
        robot_horizon: e_args
            .robot_horizon
            .map(|h| rlsp::options::schema::parse_count(Opt::RobotHorizon, h))
            .transpose()?,
        living_reward: e_args
            .living_reward
            .map(|r| rlsp::options::schema::parse_number(Opt::LivingReward, r))
            .transpose()?,
        ..Default::default()
    }
    .resolve())
}

/// `rlsp evaluate --json` at one robot temperature, with the drawn rollout.
fn print_evaluation_json(
    p: &Problem,
    e: &evaluation::Evaluation,
    (method, eval): (&Method, &EvaluationParams),
    temperature: f64,
    trajectory: &Trajectory,
    (alice, warnings, seed): (Option<&[f64]>, &[String], u64),
) -> Result<()> {
    let mdp = p.mdp();
    let inference = e.reward.inference.as_ref();
    print_json(&json!({
        "problem": p.name,
        "method": e.method,
        "robot_temperature": temperature,
        "score": e.score,
        "achieved": e.achieved,
        "best": e.best,
        "theta": e.reward.theta,
        "theta_alice": alice,
        "acceptance_rate": inference.and_then(|r| r.samples()).map(|s| s.acceptance_rate()),
        "feature_names": mdp.feature_names(),
        "penalty": penalty_json(method),
        "settings": method_settings(p, method),
        "robot": robot_json(eval, temperature, seed),
        "warnings": warnings,
        "score_note": score_note(e.score, temperature),
        "trajectory": trajectory_json(p, trajectory),
    }))
}

/// RLSP's inference settings (null for the other methods).
fn method_settings(p: &Problem, method: &Method) -> serde_json::Value {
    match method {
        Method::Rlsp(params) => super::infer::settings_json(p, params),
        _ => serde_json::Value::Null,
    }
}

/// The robot's side of the protocol: horizon, living reward, temperature
/// and the drawn rollout's seed.
fn robot_json(e: &EvaluationParams, temperature: f64, rollout_seed: u64) -> serde_json::Value {
    json!({
        "horizon_states": e.horizon_states,
        "living_reward": e.living_reward,
        "temperature": temperature,
        "rollout_seed": rollout_seed,
    })
}

/// RLSP's theta_Alice: inferred, or read by `--theta-file`.
fn theta_alice<'a>(e: &'a evaluation::Evaluation, saved: Option<&'a [f64]>) -> Option<&'a [f64]> {
    e.reward.inference.as_ref().map(|r| r.theta()).or(saved)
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
                _ => ("features", None, None),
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
        _ => serde_json::Value::Null,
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
    if let Some(note) = score_note(e.score, temperature) {
        println!("({note})");
    }
    let reward = match method {
        Method::Deviation { weight } => format!("theta_spec . f(s) - {weight} * |f(s) - f(s_0)|"),
        Method::Reachability { weight, baseline } => format!(
            "theta_spec . f(s) - {weight} * relative reachability (against the {} baseline)",
            baseline.name()
        ),
        Method::Aup(a) => format!(
            "theta_spec . f(s) - {} * AUP penalty (against the {} baseline, discount {}, {})",
            a.weight,
            a.baseline.name(),
            a.discount,
            match a.auxiliary {
                Auxiliary::Random { count, seed } =>
                    format!("{count} random auxiliary rewards, seed {seed}"),
                _ => "the features as auxiliary rewards".into(),
            }
        ),
        Method::Rlsp(params) => match params.combination {
            Combination::Additive { weight } => {
                format!("(theta_spec + {weight} * theta_Alice) . f(s)")
            }
            Combination::Bayesian => {
                "theta_Alice . f(s) (the prior held theta_spec: --combine bayesian)".into()
            }
            Combination::Frame { weight } => {
                format!("(theta_frame + {weight} * theta_spec) . f(s)")
            }
        },
        Method::Theta(_) => "theta . f(s), the given theta".into(),
        Method::Reward(_) => "the reward given per state (--reward-file)".into(),
        _ => "theta_spec . f(s)".into(),
    };
    if e.reward.theta.is_empty() {
        println!("reward: {reward}");
    } else {
        println!(
            "reward: {reward}; theta =\n{}",
            named(p.mdp().feature_names(), &e.reward.theta)
        );
    }
}

/// RLSP's inferred theta_Alice, with how it was found (ascent or sampling).
fn print_theta_alice(feature_names: &[String], inf: &InferenceOutcome) {
    let how = match (inf.ascent(), inf.samples()) {
        (Some(a), _) => format!("{} steps", a.trace.len()),
        (None, Some(s)) => format!(
            "posterior mean of {} samples, acceptance rate {:.4}",
            s.n_samples(),
            s.acceptance_rate()
        ),
        (None, None) => String::new(),
    };
    println!(
        "theta_Alice ({how}):\n{}",
        named(feature_names, inf.theta())
    );
}

/// `rlsp evaluate` at several robot temperatures: one score per line.
fn evaluate_sweep(
    p: &Problem,
    method: &Method,
    evaluations: &[evaluation::Evaluation],
    temperatures: &[f64],
    (alice, warnings): (Option<&[f64]>, &[String]),
    json: bool,
) -> Result<()> {
    let name = &p.name;
    let e0 = &evaluations[0];
    if json {
        let scores: Vec<_> = evaluations
            .iter()
            .zip(temperatures)
            .map(|(e, t)| {
                json!({"robot_temperature": t, "score": e.score, "achieved": e.achieved, "best": e.best, "score_note": score_note(e.score, *t)})
            })
            .collect();
        return print_json(&json!({
            "problem": name,
            "method": e0.method,
            "scores": scores,
            "theta": e0.reward.theta,
            "theta_alice": alice,
            "feature_names": p.mdp().feature_names(),
            "settings": method_settings(p, method),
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
    for (e, &t) in evaluations.iter().zip(temperatures) {
        if let Some(note) = score_note(e.score, t) {
            println!("temperature {t}: {note}");
        }
    }
    Ok(())
}
