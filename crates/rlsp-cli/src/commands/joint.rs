//! `rlsp infer`, `evaluate` and `conflicts` on several observations (a
//! problem file with `[[observation]]` blocks) or with `--combine frame`:
//! the joint posterior over theta_frame and each person's task.

use super::infer::{diverged, settings_json, warn};
use super::*;
use rlsp::evaluation::JointOutcome;
use rlsp::inference::diagnostics;
use rlsp::JointProblem;

/// The joint problem a loaded file poses: its observations, or its one
/// problem as K = 1.
pub(super) fn joint_of(fp: &FileProblem) -> JointProblem {
    fp.joint
        .clone()
        .unwrap_or_else(|| JointProblem::single(fp.problem.clone()))
}

/// The joint inference's settings for the JSON outputs.
fn joint_settings(jp: &JointProblem, params: &RlspParams) -> serde_json::Value {
    let mut settings = settings_json(jp.robot(), params);
    if let Some(all) = settings.as_object_mut() {
        for key in ["start", "horizon", "temperature"] {
            all.remove(key);
        }
        all.insert(
            "task_prior".into(),
            json!(rlsp::options::Choice::name(params.task_prior)),
        );
        all.insert("task_prior_std".into(), json!(params.task_prior_std));
        let observations: Vec<_> = jp
            .observations()
            .iter()
            .map(|p| {
                json!({
                    "start": super::infer::start_json(&p.start),
                    "horizon": p.horizon,
                    "temperature": p.temperature,
                    "observed_state": p.observed_state,
                })
            })
            .collect();
        all.insert("observations".into(), json!(observations));
    }
    settings
}

/// The names of the joint parameter vector's coordinates: the frame's
/// features, then each task's ("task 0: broken_vases").
fn stacked_names(jp: &JointProblem, outcome: &JointOutcome) -> Vec<String> {
    let names = jp.feature_names();
    let mut out = names.to_vec();
    if outcome.inference.theta().len() > names.len() {
        for k in 0..jp.len() {
            out.extend(names.iter().map(|n| format!("task {k}: {n}")));
        }
    }
    out
}

/// Why the joint inference's answer may not be trusted: gradient ascent's
/// convergence, the samplers' R-hat and effective sizes.
pub(super) fn joint_warnings(
    jp: &JointProblem,
    params: &RlspParams,
    outcome: &JointOutcome,
) -> Vec<String> {
    let names = stacked_names(jp, outcome);
    let o = &outcome.inference;
    let warnings = match (&params.inference, o.ascent(), o.samples(), o.nuts()) {
        (Inference::GradientAscent(a) | Inference::Laplace(a), Some(run), _, _) => {
            diagnostics::ascent_warnings(run, a.tolerance)
        }
        (_, _, Some(samples), _) => diagnostics::sampling_warnings(samples, &names),
        (_, _, _, Some(chains)) => {
            // The divergences' likely cause is a Laplace prior's kink, the
            // tasks' by default.
            let prior = match params.task_prior {
                rlsp::evaluation::TaskPriorFamily::Laplace => rlsp::inference::PriorFamily::Laplace,
                _ => params.prior,
            };
            diagnostics::nuts_warnings(chains, &names, prior)
        }
        _ => Vec::new(),
    };
    warnings.iter().map(|w| crate::options::spell(w)).collect()
}

/// theta_frame's posterior standard deviations, and the tasks' (`None`
/// when shared): the Laplace Gaussian's, or the draws' of NUTS and the
/// random walk; `None` for gradient ascent.
type Spread = (Vec<f64>, Option<Vec<Vec<f64>>>);

fn spread(outcome: &JointOutcome) -> Option<Spread> {
    let o = &outcome.inference;
    let sd = match (o.laplace(), o.nuts(), o.samples()) {
        (Some(a), _, _) => a.std.clone(),
        (_, Some(chains), _) => chains.summary().std,
        (_, _, Some(samples)) => samples.std(),
        _ => return None,
    };
    let f = outcome.theta_frame.len();
    let tasks = (sd.len() > f).then(|| sd[f..].chunks(f).map(<[f64]>::to_vec).collect());
    Some((sd[..f].to_vec(), tasks))
}

/// The joint outcome as JSON fields: `theta_frame` [F], `theta_task`
/// [K][F], each person's reward, their posterior standard deviations where
/// the inference has draws, and the truth where the file gives it.
fn outcome_json(jp: &JointProblem, outcome: &JointOutcome) -> serde_json::Value {
    let persons: Vec<Vec<f64>> = (0..jp.len()).map(|k| outcome.person(k)).collect();
    let run = outcome.inference.ascent();
    let (frame_sd, task_sd) = spread(outcome).unzip();
    json!({
        "theta_frame_std": frame_sd,
        "theta_task_std": task_sd.flatten(),
        "observations": jp.len(),
        "robot_observation": jp.robot_index(),
        "theta_frame": outcome.theta_frame,
        "theta_task": outcome.theta_task,
        "theta_person": persons,
        "theta_frame_true": jp.theta_frame_true,
        "theta_task_true": jp.theta_task_true,
        "steps": run.map(|r| r.trace.len()),
        "converged": outcome.converged(),
    })
}

/// theta_frame and the tasks as a text table (with theta_frame's
/// posterior standard deviation where the inference has draws).
fn print_table(jp: &JointProblem, outcome: &JointOutcome) {
    let names = jp.feature_names();
    let sd = spread(outcome).map(|(f, _)| f);
    let mut head = format!("  {:<16} {:>9}", "feature", "frame");
    if sd.is_some() {
        head += &format!(" {:>9}", "frame sd");
    }
    for k in 0..jp.len() {
        head += &format!(" {:>9}", format!("task {k}"));
    }
    println!("{head}");
    for (i, n) in names.iter().enumerate() {
        let mut row = format!("  {n:<16} {:>9.4}", outcome.theta_frame[i]);
        if let Some(sd) = &sd {
            row += &format!(" {:>9.4}", sd[i]);
        }
        for t in &outcome.theta_task {
            row += &format!(" {:>9.4}", t[i]);
        }
        println!("{row}");
    }
}

/// `rlsp infer` on a joint problem.
pub(super) fn infer(
    jp: &JointProblem,
    params: &RlspParams,
    args: &InferArgs,
    json: bool,
) -> Result<()> {
    let outcome = evaluation::infer_joint(jp, params).map_err(|e| diverged(e, args))?;
    let warnings = joint_warnings(jp, params, &outcome);
    warn(&warnings);
    let method = rlsp::options::Choice::name(rlsp::options::InferenceKind::of(&params.inference));
    if json {
        let mut out = json!({
            "problem": jp.name,
            "method": method,
            "theta": outcome.theta_frame,
            "feature_names": jp.feature_names(),
            "warnings": warnings,
            "settings": joint_settings(jp, params),
        });
        merge(&mut out, outcome_json(jp, &outcome));
        return print_json(&out);
    }
    println!(
        "{}: {} observations read jointly ({method}); person k's reward is theta_frame + theta_task,k",
        jp.name,
        jp.len()
    );
    print_table(jp, &outcome);
    Ok(())
}

fn merge(into: &mut serde_json::Value, more: serde_json::Value) {
    if let (Some(a), serde_json::Value::Object(b)) = (into.as_object_mut(), more) {
        a.extend(b);
    }
}

/// `rlsp evaluate --method rlsp` on a joint problem, at one robot
/// temperature.
pub(super) fn evaluate(
    jp: &JointProblem,
    method: &Method,
    eval: &EvaluationParams,
    (args, seed, json): (&InferArgs, u64, bool),
) -> Result<()> {
    let Method::Rlsp(params) = method else {
        bail!("internal: a joint evaluation of a method other than rlsp");
    };
    let e = evaluation::evaluate_joint(jp, method, eval).map_err(|e| diverged(e, args))?;
    let outcome = e.joint.as_ref().context("internal: no joint outcome")?;
    let warnings = joint_warnings(jp, params, outcome);
    warn(&warnings);
    let p = jp.robot();
    let ev = &e.evaluation;
    let trajectory = rollout_seeded(p.mdp(), &ev.policy, p.observed_state, seed)
        .context("rolling out the robot's policy")?;
    let (combine, weight) = params.combination.name_and_weight();
    if json {
        let mut out = json!({
            "problem": jp.name,
            "method": ev.method,
            "robot_temperature": eval.temperature,
            "score": ev.score,
            "achieved": ev.achieved,
            "best": ev.best,
            "theta": ev.reward.theta,
            "combine": combine,
            "combination_weight": weight,
            // What the combination combined with theta_spec, as for one
            // observation: theta_frame, or the robot's person's reward.
            "theta_alice": outcome.alice(jp, &params.combination),
            "feature_names": jp.feature_names(),
            "settings": joint_settings(jp, params),
            "warnings": warnings,
            "score_note": super::trajectory::score_note(ev.score, eval.temperature),
            "trajectory": super::trajectory::trajectory_json(p, &trajectory),
        });
        merge(&mut out, outcome_json(jp, outcome));
        return print_json(&out);
    }
    let reward = match params.combination {
        Combination::Frame { weight } => format!("(theta_frame + {weight} * theta_spec) . f(s)"),
        Combination::Additive { weight } => format!(
            "(theta_spec + {weight} * (theta_frame + theta_task,{})) . f(s)",
            jp.robot_index()
        ),
        _ => format!(
            "(theta_frame + theta_task,{}) . f(s) (the frame's prior held theta_spec)",
            jp.robot_index()
        ),
    };
    println!(
        "{}, method rlsp ({combine}, {} observations): score {:.3} (true return {:.3} of {:.3}, living reward included)",
        jp.name,
        jp.len(),
        ev.score,
        ev.achieved,
        ev.best
    );
    println!(
        "reward: {reward}; theta =\n{}",
        named(jp.feature_names(), &ev.reward.theta)
    );
    print_table(jp, outcome);
    super::trajectory::print_trajectory(p, &trajectory);
    Ok(())
}
