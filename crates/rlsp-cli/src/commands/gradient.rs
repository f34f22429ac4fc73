//! `rlsp gradient`: log p(s_0 | theta) and its exact gradient.

use super::*;

/// `rlsp gradient`
pub fn gradient(
    arg: &ProblemArg,
    theta_text: &str,
    start: Option<rlsp::options::StartKind>,
    horizon_text: Option<&str>,
    temperature_text: Option<&str>,
    algorithm: AlgorithmArg,
    json: bool,
) -> Result<()> {
    let p = &load(arg)?;
    let name = &p.name;
    let mdp = p.mdp();
    let theta = parse::theta(theta_text, p)?;
    let opts = rlsp::options::RlspOptions {
        start: start.map(rlsp::options::StartOption::Named),
        horizon: horizon_text
            .map(|t| parse::count("--horizon", t, MAX_HORIZON))
            .transpose()?
            .map(rlsp::options::HorizonOption::Actions),
        temperature: temperature_text
            .map(|t| parse::positive("--temperature", t))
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
