//! `rlsp infer`: RLSP's inference by gradient ascent or sampling, and the
//! flags every inference shares.

use super::*;
use rlsp::evaluation::InferenceOutcome;
use rlsp::inference::{diagnostics, InferenceResult};
use rlsp::options::{CombineKind, InferenceKind, Observed, RlspOptions};
use rlsp::PosteriorSamples;

/// Why an inference's answer may not be trusted (docs: the thresholds of
/// `rlsp::inference::diagnostics`), one sentence each.
pub(super) fn inference_warnings(
    p: &Problem,
    params: &RlspParams,
    outcome: &InferenceOutcome,
) -> Vec<String> {
    let names = p.mdp().feature_names();
    let warnings = match (&params.inference, outcome.ascent(), outcome.samples()) {
        (Inference::GradientAscent(a), Some(run), _) => {
            diagnostics::ascent_warnings(run, a.tolerance)
        }
        (_, _, Some(samples)) => diagnostics::sampling_warnings(samples, names),
        _ => match outcome.nuts() {
            Some(chains) => diagnostics::nuts_warnings(chains, names, params.prior),
            None => Vec::new(),
        },
    };
    warnings.iter().map(|w| crate::options::spell(w)).collect()
}

/// Alice's start as JSON: `"known"` with the state, `"uniform"`, or
/// `"distribution"`.
pub(super) fn start_json(start: &Initial) -> serde_json::Value {
    match start {
        Initial::Known(s) => json!({"kind": "known", "state": s}),
        Initial::Uniform => json!({"kind": "uniform"}),
        Initial::Distribution(_) => json!({"kind": "distribution"}),
    }
}

/// Every setting of an RLSP inference, for the JSON outputs: a reader can
/// rerun it from these alone.
pub(super) fn settings_json(p: &Problem, params: &RlspParams) -> serde_json::Value {
    let start = params.initial.as_ref().unwrap_or(&p.start);
    let mut settings = json!({
        "start": start_json(start),
        "horizon": params.horizon.unwrap_or(p.horizon),
        "temperature": params.temperature.unwrap_or(p.temperature),
        "prior": rlsp::options::Choice::name(params.prior),
        "prior_std": params.prior_std,
        "combine": params.combination.name_and_weight().0,
        "combination_weight": params.combination.name_and_weight().1,
    });
    let inference = match params.inference {
        Inference::GradientAscent(a) => json!({
            "inference": "gradient-ascent",
            "learning_rate": a.learning_rate,
            "max_steps": a.max_steps,
            "tolerance": a.tolerance,
            "init": match a.init { Init::Zero => "zero", Init::Random { .. } => "random" },
            "seed": match a.init { Init::Zero => None, Init::Random { seed } => Some(seed) },
        }),
        Inference::Sampling(m) => json!({
            "inference": "sampling",
            "samples": m.samples,
            "burn_in": m.burn_in,
            "step_size": m.step_size,
            "seed": m.seed,
        }),
        Inference::Nuts(n) => json!({
            "inference": "nuts",
            "draws": n.draws,
            "tune": n.tune,
            "chains": n.chains,
            "max_depth": n.max_depth,
            "seed": n.seed,
        }),
        Inference::Laplace(a) => json!({
            "inference": "laplace",
            "learning_rate": a.learning_rate,
            "max_steps": a.max_steps,
            "tolerance": a.tolerance,
            "init": match a.init { Init::Zero => "zero", Init::Random { .. } => "random" },
            "seed": match a.init { Init::Zero => None, Init::Random { seed } => Some(seed) },
        }),
    };
    if let (Some(all), Some(more)) = (settings.as_object_mut(), inference.as_object()) {
        all.extend(more.clone());
    }
    settings
}

/// Names the flag that sets the learning rate when gradient ascent
/// diverged.
pub(super) fn diverged(e: rlsp::RlspError, args: &InferArgs) -> anyhow::Error {
    match e {
        rlsp::RlspError::Core(rlsp::CoreError::Diverged { .. }) => {
            let lr = args.lr.as_deref().map_or_else(
                || rlsp::options::default_text(rlsp::Opt::LearningRate).unwrap_or_default(),
                |t| t.trim().to_string(),
            );
            anyhow::anyhow!("--lr {lr}: {e}")
        }
        other => other.into(),
    }
}

/// Prints each warning on stderr, one line each.
pub(super) fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// RLSP's settings from its options, with `weight` as the additive
/// combination's lambda; with `--horizon auto` the horizon the evidence
/// chooses, reported on stderr.
pub(super) fn rlsp_params(
    problem: &Problem,
    opts: &RlspOptions,
    weight: f64,
    args: &InferArgs,
) -> Result<RlspParams> {
    let params = opts
        .resolve(problem, weight)
        .map_err(|e| crate::options::seeds_error(e, args))?;
    let (params, choice) = opts
        .resolve_horizon(problem, params)
        .context("--horizon auto")?;
    if let Some(choice) = choice {
        report_horizon(problem, &choice);
    }
    Ok(params)
}

/// What `--horizon auto` chose, on stderr.
pub(super) fn report_horizon(problem: &Problem, choice: &evaluation::HorizonChoice) {
    let max = evaluation::horizon_search_limit(problem.horizon);
    let best = choice.log_evidence[choice.horizon - 1].unwrap_or(f64::NAN);
    let skipped = choice.log_evidence.iter().filter(|e| e.is_none()).count();
    eprintln!(
        "--horizon auto: H_A = {} (largest Laplace evidence, ln p(s_0 | H) = {best:.4}, over H = 1..={max}; {skipped} horizons without one: s_0 unreachable or ascent not converged)",
        choice.horizon
    );
    if choice.horizon == max {
        eprintln!("warning: --horizon auto chose the longest horizon searched ({max}): the evidence was still rising, so H_A may be longer");
    }
}

/// `rlsp infer`
pub fn infer(
    arg: &ProblemArg,
    method: Option<InferenceKind>,
    args: &InferArgs,
    (combine, answer_log): (Option<CombineKind>, Option<&str>),
    json: bool,
) -> Result<()> {
    let opts = rlsp::options::RlspOptions {
        answer_log: answer_log.map(Into::into),
        ..crate::options::rlsp_options(args, method, combine)?
    };
    let fp = load_named(arg)?;
    let jp = super::joint::joint_of(&fp);
    let p = &fp.problem;
    // The library says whether the observations are read jointly (several
    // of them, or the frame combination).
    let joint = opts
        .resolve(Observed::Joint(&jp), 1.0)
        .map_err(|e| crate::options::seeds_error(e, args))?;
    if evaluation::is_joint(jp.len(), &joint) {
        if args.seeds.is_some() {
            bail!("--seeds reads one observation; drop it for a joint inference (several observations or --combine frame)");
        }
        return super::joint::infer(&jp, &joint, args, json);
    }
    let params = rlsp_params(p, &opts, 1.0, args)?;
    if let Some(text) = &args.seeds {
        let seeds = super::seeds::parse_seeds(text)?;
        return super::seeds::infer_seeds(p, &params, &seeds, json);
    }
    let h = params.horizon.unwrap_or(p.horizon);
    let outcome = evaluation::infer(p, &params).map_err(|e| diverged(e, args))?;
    let warnings = inference_warnings(p, &params, &outcome);
    warn(&warnings);
    if let (Some(result), Some(approximation)) = (outcome.ascent(), outcome.laplace()) {
        let settings = settings_json(p, &params);
        return super::posterior::print_laplace(
            p,
            h,
            (result, approximation),
            (&warnings, settings),
            json,
        );
    }
    if let Some(result) = outcome.ascent() {
        let settings = settings_json(p, &params);
        return print_ascent(p, h, result, (&warnings, settings), json);
    }
    if let Some(chains) = outcome.nuts() {
        return super::posterior::print_nuts(p, h, &params, chains, &warnings, json);
    }
    let samples = outcome
        .samples()
        .context("the sampler returned no samples")?;
    print_sampling(p, h, &params, samples, &warnings, json)
}

/// The gradient-ascent result of `rlsp infer`, as JSON or text.
fn print_ascent(
    p: &Problem,
    h: usize,
    result: &InferenceResult,
    (warnings, settings): (&[String], serde_json::Value),
    json: bool,
) -> Result<()> {
    let name = &p.name;
    let names = p.mdp().feature_names();
    let converged = result.termination == rlsp::inference::Termination::Converged;
    if json {
        return print_json(&json!({
            "problem": name,
            "method": "gradient-ascent",
            "theta": result.theta,
            "feature_names": names,
            "log_likelihood": result.log_likelihood,
            "steps": result.trace.len(),
            "converged": converged,
            "warnings": warnings,
            "settings": settings,
        }));
    }
    println!(
        "{name}, H_A = {h}: {} steps ({}), log p(s_0 | theta) = {:.6}",
        result.trace.len(),
        if converged { "converged" } else { "step limit" },
        result.log_likelihood
    );
    println!("theta_Alice:\n{}", named(names, &result.theta));
    Ok(())
}

/// The sampler's posterior of `rlsp infer --method sampling`: mean, spread
/// and effective sample size per feature, as JSON or text.
fn print_sampling(
    p: &Problem,
    h: usize,
    params: &RlspParams,
    samples: &PosteriorSamples,
    warnings: &[String],
    json: bool,
) -> Result<()> {
    let name = &p.name;
    let names = p.mdp().feature_names();
    let Inference::Sampling(mh) = params.inference else {
        anyhow::bail!("internal: sampling outcome without sampling parameters");
    };
    let (mean, std, ess) = (
        samples.mean(),
        samples.std(),
        samples.effective_sample_size(),
    );
    let log_likelihood = evaluation::posterior(p, params)?.log_likelihood(&mean)?;
    if json {
        return print_json(&json!({
            "problem": name,
            "method": "sampling",
            "theta": mean,
            "std": std,
            "ess": ess,
            "acceptance_rate": samples.acceptance_rate(),
            "samples": mh.samples,
            "burn_in": mh.burn_in,
            "kept": samples.n_samples(),
            "step_size": mh.step_size,
            "seed": mh.seed,
            "feature_names": names,
            "log_likelihood": log_likelihood,
            "warnings": warnings,
            "settings": settings_json(p, params),
        }));
    }
    println!(
        "{name}, H_A = {h}: Metropolis-Hastings, {} samples ({} burn-in), step size {}, seed {}",
        mh.samples, mh.burn_in, mh.step_size, mh.seed
    );
    println!(
        "acceptance rate {:.4} (all proposals, burn-in included); log p(s_0 | mean) = {:.6}",
        samples.acceptance_rate(),
        log_likelihood
    );
    println!(
        "theta_Alice = posterior mean over {} samples:",
        samples.n_samples()
    );
    println!(
        "  {:<16} {:>9} {:>9} {:>9}",
        "feature", "mean", "std", "ESS"
    );
    for (i, n) in names.iter().enumerate() {
        println!("  {n:<16} {:>9.4} {:>9.4} {:>9.1}", mean[i], std[i], ess[i]);
    }
    Ok(())
}
