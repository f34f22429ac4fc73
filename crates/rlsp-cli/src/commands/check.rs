//! `rlsp check`: a problem file validated and summarised; a built-in
//! problem built and summarised the same way.

use super::*;

/// `rlsp check`
pub fn check(arg: &ProblemArg, json: bool) -> Result<()> {
    let f = load_named(arg)?;
    let p = &f.problem;
    // The file's path as given, or the built-in name.
    let file = match (&arg.problem_file, &arg.problem) {
        (Some(path), _) => Some(path.as_str()),
        (None, Some(name)) if is_path(name) => Some(name.as_str()),
        _ => None,
    };
    let path = file.unwrap_or(&p.name);
    let mdp = p.mdp();
    let start = if p.initial_state().is_some() {
        "known"
    } else {
        "uniform"
    };
    // A file of several observations: each one's size, start and horizon.
    let observations: Option<Vec<serde_json::Value>> = f.joint.as_ref().map(|jp| {
        jp.observations()
            .iter()
            .map(|o| {
                json!({
                    "states": o.mdp().n_states(),
                    "horizon": o.horizon,
                    "start": super::infer::start_json(&o.start),
                    "observed_state": o.observed_state,
                })
            })
            .collect()
    });
    if json {
        return print_json(&json!({
            "observations": observations,
            "theta_frame_true": f.joint.as_ref().and_then(|j| j.theta_frame_true.clone()),
            "file": file,
            "name": p.name,
            "kind": p.world.kind(),
            "states": mdp.n_states(),
            "actions": mdp.n_actions(),
            "features": mdp.n_features(),
            "transitions": mdp.n_transitions(),
            "horizon": p.horizon,
            "start": start,
            "deterministic": mdp.is_deterministic(),
            "feature_names": mdp.feature_names(),
            "goal_names": f.goal_names,
            "theta_spec": p.theta_spec,
            "theta_true": p.theta_true,
        }));
    }
    println!(
        "{path}: ok: {} ({}), {} states, {} actions, {} features, H_A = {}, start {start}, {}",
        p.name,
        p.world.kind(),
        mdp.n_states(),
        mdp.n_actions(),
        mdp.n_features(),
        p.horizon,
        if mdp.is_deterministic() {
            "deterministic"
        } else {
            "stochastic"
        }
    );
    if let Some(list) = &observations {
        println!(
            "{} observations (the robot acts in the last; theta_true = theta_spec + theta_frame):",
            list.len()
        );
        for (k, o) in list.iter().enumerate() {
            println!(
                "  observation {k}: {} states, H_A = {}, start {}",
                o["states"],
                o["horizon"],
                o["start"]["kind"].as_str().unwrap_or_default()
            );
        }
    }
    println!(
        "{:<18} {:>10} {:>10}",
        "feature", "theta_spec", "theta_true"
    );
    for (i, n) in mdp.feature_names().iter().enumerate() {
        println!(
            "  {n:<16} {:>10} {:>10}",
            p.theta_spec[i],
            true_weight(p, i)
        );
    }
    Ok(())
}
