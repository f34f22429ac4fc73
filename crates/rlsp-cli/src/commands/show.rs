//! `rlsp show`: a problem's two states side by side, with its features.

use super::*;

/// `rlsp show`
pub fn show(arg: &ProblemArg) -> Result<()> {
    let p = &load(arg)?;
    let name = &p.name;
    let mdp = p.mdp();
    println!(
        "{name}: {} states, {} actions, H_A = {}",
        mdp.n_states(),
        mdp.n_actions(),
        p.horizon
    );
    println!(
        "legend: {}\n",
        p.world.legend().unwrap_or("states are numbered, not drawn")
    );
    let start = match p.initial_state() {
        Some(s) => draw(p, s),
        None => "uniform over every state\n".to_string(),
    };
    let blocks = [
        format!("s_-T (Alice's start)\n{start}"),
        format!("s_0 (observed)\n{}", draw(p, p.observed_state)),
    ];
    print!("{}", side_by_side(&blocks, 2));
    println!(
        "{:<18} {:>9} {:>9} {:>10} {:>10}",
        "feature", "f(s_-T)", "f(s_0)", "theta_spec", "theta_true"
    );
    for (i, n) in mdp.feature_names().iter().enumerate() {
        let at_start = p
            .initial_state()
            .map_or("-".to_string(), |s| mdp.state_features(s)[i].to_string());
        println!(
            "  {n:<16} {at_start:>9} {:>9} {:>10} {:>10}",
            mdp.state_features(p.observed_state)[i],
            p.theta_spec[i],
            true_weight(p, i)
        );
    }
    Ok(())
}
