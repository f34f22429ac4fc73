//! `rlsp show`: a problem's two states side by side in the problem-file
//! legend, with its features; or the problem file itself (`--toml`).

use super::*;
use rlsp::problem_file::write;

/// s_{-T} (if known) and s_0 in the problem-file legend where the world
/// has maps, otherwise as the world draws them.
fn file_maps(p: &Problem) -> (Option<String>, String) {
    let states: Vec<usize> = p
        .initial_state()
        .into_iter()
        .chain([p.observed_state])
        .collect();
    let mut drawn =
        write::maps(p, &states).unwrap_or_else(|| states.iter().map(|&s| draw(p, s)).collect());
    let observed = drawn.pop().unwrap_or_default();
    (drawn.pop(), observed)
}

/// "0 = door at_goal(0,1), 1 = window at_goal(2,0)": the file's goal names.
fn goal_line(names: &[String], goal_names: &[String]) -> Option<String> {
    if goal_names.is_empty() {
        return None;
    }
    let goals = names.iter().filter(|n| n.starts_with("at_goal"));
    let pairs: Vec<String> = goal_names
        .iter()
        .zip(goals)
        .enumerate()
        .map(|(i, (g, f))| format!("{i} = {g} {f}"))
        .collect();
    Some(pairs.join(", "))
}

/// `rlsp show`
pub fn show(arg: &ProblemArg, toml: bool, json: bool) -> Result<()> {
    let file = load_named(arg)?;
    let p = &file.problem;
    if toml {
        print!("{}", write::to_toml(p, &file.goal_names)?);
        return Ok(());
    }
    let mdp = p.mdp();
    let legend = write::legend(p.world.kind())
        .filter(|_| write::maps(p, &[p.observed_state]).is_some())
        .or_else(|| p.world.legend())
        .unwrap_or("states are numbered, not drawn");
    let (start, observed) = file_maps(p);
    if json {
        return print_json(&show_json(p, &file.goal_names, legend, &start, &observed));
    }
    println!(
        "{}: {} states, {} actions, H_A = {}",
        p.name,
        mdp.n_states(),
        mdp.n_actions(),
        p.horizon
    );
    println!("legend: {legend}");
    if let Some(goals) = goal_line(mdp.feature_names(), &file.goal_names) {
        println!("goals: {goals}");
    }
    println!();
    let start = start.unwrap_or_else(|| "uniform over every state\n".to_string());
    let blocks = [
        format!("s_-T (Alice's start)\n{start}"),
        format!("s_0 (observed)\n{observed}"),
    ];
    print!("{}", side_by_side(&blocks, 2));
    println!(
        "{:<18} {:>9} {:>9} {:>10} {:>10}",
        "feature", "f(s_-T)", "f(s_0)", "theta_spec", "theta_true"
    );
    for (i, n) in mdp.feature_names().iter().enumerate() {
        let at_start = p.initial_state().map_or("-".to_string(), |s| {
            mdp.state_features(s).get(i).to_string()
        });
        println!(
            "  {n:<16} {at_start:>9} {:>9} {:>10} {:>10}",
            mdp.state_features(p.observed_state).get(i),
            p.theta_spec[i],
            true_weight(p, i)
        );
    }
    Ok(())
}

/// `rlsp show --json`: the same content, maps as text.
fn show_json(
    p: &Problem,
    goal_names: &[String],
    legend: &str,
    start: &Option<String>,
    observed: &str,
) -> serde_json::Value {
    let mdp = p.mdp();
    let features: Vec<serde_json::Value> = mdp
        .feature_names()
        .iter()
        .enumerate()
        .map(|(i, n)| {
            json!({
                "name": n,
                "at_start": p.initial_state().map(|s| mdp.state_features(s).get(i)),
                "at_observed": mdp.state_features(p.observed_state).get(i),
                "theta_spec": p.theta_spec[i],
                "theta_true": p.theta_true.as_ref().map(|t| t[i]),
            })
        })
        .collect();
    json!({
        "problem": p.name,
        "kind": p.world.kind(),
        "states": mdp.n_states(),
        "actions": mdp.n_actions(),
        "horizon": p.horizon,
        "temperature": p.temperature,
        "start": if p.initial_state().is_some() { "known" } else { "uniform" },
        "legend": legend,
        "goal_names": goal_names,
        "initial_map": start,
        "observed_map": observed,
        "features": features,
    })
}
