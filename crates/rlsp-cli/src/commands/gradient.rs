//! `rlsp gradient`: log p(s_0 | theta) and its exact gradient, in theta or
//! in a reward given per state.

use super::*;

/// What `rlsp gradient` differentiates in: `--theta` or `--reward-file`
/// (clap makes it exactly one).
pub struct Given<'a> {
    /// `--theta`.
    pub theta: Option<&'a str>,
    /// `--reward-file`.
    pub reward_file: Option<&'a std::path::Path>,
}

/// `rlsp gradient`
pub fn gradient(
    arg: &ProblemArg,
    given: Given<'_>,
    start: Option<rlsp::options::StartKind>,
    horizon_text: Option<&str>,
    temperature_text: Option<&str>,
    algorithm: AlgorithmArg,
    json: bool,
) -> Result<()> {
    let p = &load(arg)?;
    let name = &p.name;
    let mdp = p.mdp();
    let opts = rlsp::options::RlspOptions {
        start: start.map(rlsp::options::StartOption::Named),
        horizon: horizon_text
            .map(|t| rlsp::options::schema::parse_count(Opt::Horizon, t))
            .transpose()?
            .map(rlsp::options::HorizonOption::Actions),
        temperature: temperature_text
            .map(|t| rlsp::options::schema::parse_number(Opt::Temperature, t))
            .transpose()?,
        ..Default::default()
    };
    let (start, h, temperature) = opts.likelihood_settings(p)?;
    let problem =
        InferenceProblem::new(mdp, p.observed_state, &start, h, temperature, Prior::None)?;
    let algorithm = match algorithm {
        AlgorithmArg::Adjoint => GradientAlgorithm::Adjoint,
        AlgorithmArg::Dp => GradientAlgorithm::Dp,
    };
    let theta_text = match (given.theta, given.reward_file) {
        (Some(t), _) => t,
        (None, Some(path)) => {
            if algorithm != GradientAlgorithm::Adjoint {
                bail!("--algorithm dp differentiates in theta only; drop it to use --reward-file");
            }
            let reward = parse::state_reward_file(path, mdp.n_states())?;
            let rg = problem.reward_gradient(&reward)?;
            return print_reward_gradient(name, h, &rg, json);
        }
        (None, None) => bail!("give --theta or --reward-file"),
    };
    let theta = parse::theta(theta_text, p)?;
    let lg = problem.log_likelihood_gradient(&theta, algorithm)?;
    if json {
        return print_json(&json!({
            "problem": name,
            "horizon": h,
            "log_likelihood": lg.log_likelihood,
            "gradient": lg.gradient,
            "theta": theta,
            "feature_names": mdp.feature_names(),
            "start": super::infer::start_json(&start),
            "temperature": temperature,
            "algorithm": match algorithm {
                GradientAlgorithm::Adjoint => "adjoint",
                GradientAlgorithm::Dp => "dp",
            },
        }));
    }
    println!(
        "{name}, H_A = {h}: log p(s_0 | theta) = {:.10}",
        lg.log_likelihood
    );
    println!("gradient:\n{}", named(mdp.feature_names(), &lg.gradient));
    Ok(())
}

/// Prints d log p / d r: all of it as JSON, or the states it is largest at.
fn print_reward_gradient(
    name: &str,
    h: usize,
    rg: &rlsp::inference::RewardGradient,
    json: bool,
) -> Result<()> {
    if json {
        return print_json(&json!({
            "problem": name,
            "horizon": h,
            "log_likelihood": rg.log_likelihood,
            "reward_gradient": rg.gradient,
        }));
    }
    println!(
        "{name}, H_A = {h}: log p(s_0 | r) = {:.10}",
        rg.log_likelihood
    );
    let mut order: Vec<usize> = (0..rg.gradient.len()).collect();
    order.sort_by(|&a, &b| rg.gradient[b].abs().total_cmp(&rg.gradient[a].abs()));
    println!("d log p / d r, largest first (of {} states):", order.len());
    for &s in order.iter().take(10) {
        println!("  state {s:>8}  {:+.6}", rg.gradient[s]);
    }
    Ok(())
}
