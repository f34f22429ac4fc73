//! The posteriors of `rlsp infer --method nuts` and `--method laplace`:
//! their flags and their output, as JSON or text.

use super::infer::settings_json;
use super::*;
use rlsp::inference::{InferenceResult, LaplaceApproximation, NutsSamples};

/// `rlsp infer --method nuts`: per feature mean, sd, 5/50/95% quantiles,
/// bulk and tail ESS and R-hat, and the sampler's statistics.
pub(super) fn print_nuts(
    p: &Problem,
    h: usize,
    params: &RlspParams,
    chains: &NutsSamples,
    warnings: &[String],
    json: bool,
) -> Result<()> {
    let names = p.mdp().feature_names();
    let s = chains.summary();
    let log_likelihood = evaluation::posterior(p, params)?.log_likelihood(&s.mean)?;
    let depths = &chains.tree_depths;
    let mean_depth = depths.iter().map(|&d| f64::from(d)).sum::<f64>() / depths.len() as f64;
    let max_depth = depths.iter().copied().max().unwrap_or(0);
    let divergences: usize = chains.divergences.iter().sum();
    let Inference::Nuts(n) = params.inference else {
        bail!("internal: nuts outcome without nuts parameters");
    };
    if json {
        let column = |k: usize| s.quantiles.iter().map(|q| q[k]).collect::<Vec<_>>();
        return print_json(&json!({
            "problem": p.name,
            "method": "nuts",
            "theta": s.mean,
            "std": s.std,
            "quantiles": {"0.05": column(0), "0.5": column(1), "0.95": column(2)},
            "ess_bulk": s.ess_bulk,
            "ess_tail": s.ess_tail,
            "rhat": s.rhat,
            "divergences": divergences,
            "divergences_per_chain": chains.divergences,
            "chains": chains.n_chains,
            "draws": chains.n_draws,
            "tune": n.tune,
            "seed": n.seed,
            "gradient_evaluations": chains.gradient_evaluations,
            "mean_tree_depth": mean_depth,
            "max_tree_depth": max_depth,
            "max_depth_hits": chains.max_depth_hits(),
            "step_sizes": chains.step_sizes,
            "feature_names": names,
            "log_likelihood": log_likelihood,
            "warnings": warnings,
            "settings": settings_json(p, params),
        }));
    }
    println!(
        "{}, H_A = {h}: NUTS, {} chains x {} draws ({} warm-up), seed {}",
        p.name, chains.n_chains, chains.n_draws, n.tune, n.seed
    );
    println!(
        "{divergences} divergences; tree depth mean {mean_depth:.2}, max {max_depth}; {} gradient evaluations; log p(s_0 | mean) = {log_likelihood:.6}",
        chains.gradient_evaluations
    );
    println!("theta_Alice = posterior mean:");
    println!(
        "  {:<16} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>7}",
        "feature", "mean", "std", "5%", "50%", "95%", "ESS bulk", "ESS tail", "R-hat"
    );
    for (f, name) in names.iter().enumerate() {
        let q = s.quantiles[f];
        println!(
            "  {name:<16} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8.0} {:>8.0} {:>7.4}",
            s.mean[f], s.std[f], q[0], q[1], q[2], s.ess_bulk[f], s.ess_tail[f], s.rhat[f]
        );
    }
    Ok(())
}

/// `rlsp infer --method laplace`: the mode, the Gaussian's sds and
/// correlations, and the Laplace log evidence.
pub(super) fn print_laplace(
    p: &Problem,
    h: usize,
    (run, a): (&InferenceResult, &LaplaceApproximation),
    (warnings, settings): (&[String], serde_json::Value),
    json: bool,
) -> Result<()> {
    let names = p.mdp().feature_names();
    let d = a.mean.len();
    let rows = |m: &[f64]| m.chunks(d).map(<[f64]>::to_vec).collect::<Vec<_>>();
    let converged = run.termination == rlsp::inference::Termination::Converged;
    if json {
        return print_json(&json!({
            "problem": p.name,
            "method": "laplace",
            "theta": a.mean,
            "std": a.std,
            "correlations": rows(&a.correlations),
            "hessian": rows(&a.hessian),
            "log_evidence": a.log_evidence,
            "log_likelihood": run.log_likelihood,
            "steps": run.trace.len(),
            "converged": converged,
            "feature_names": names,
            "warnings": warnings,
            "settings": settings,
        }));
    }
    println!(
        "{}, H_A = {h}: Laplace at the mode ({} steps, {}); ln p(s_0) = {:.6} (Laplace)",
        p.name,
        run.trace.len(),
        if converged { "converged" } else { "step limit" },
        a.log_evidence
    );
    println!("theta_Alice = mode, sd = sqrt(diag((-H)^-1)):");
    println!("  {:<16} {:>9} {:>9}", "feature", "mode", "std");
    for (f, name) in names.iter().enumerate() {
        println!("  {name:<16} {:>9.4} {:>9.4}", a.mean[f], a.std[f]);
    }
    let strongest = (0..d)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .max_by(|x, y| {
            let c = |(i, j): (usize, usize)| a.correlations[i * d + j].abs();
            c(*x).total_cmp(&c(*y))
        });
    if let Some((i, j)) = strongest {
        println!(
            "strongest correlation: {} and {}: {:.3}",
            names[i],
            names[j],
            a.correlations[i * d + j]
        );
    }
    Ok(())
}
