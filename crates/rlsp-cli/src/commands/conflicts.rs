//! `rlsp conflicts`: which of Alice's inferred preferences agree with
//! theta_spec, conflict with it, are learned where it says nothing, or are
//! uncertain, and what that uncertainty does to the robot's plan.

use super::infer::{check_inference_flags, diverged, inference_warnings, rlsp_params, warn};
use super::*;
use crate::given::Given;
use rlsp::evaluation::{
    conflicts as find_conflicts, posterior_draws, ConflictParams, ConflictReport,
};

/// Draws taken from the Laplace Gaussian.
const LAPLACE_DRAWS: usize = 4000;

/// The posterior `rlsp conflicts` reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ConflictMethodArg {
    /// The No-U-Turn sampler's draws.
    Nuts,
    /// Draws from the Laplace approximation at the mode.
    Laplace,
    /// The random-walk chain's kept samples (Appendix C).
    Sampling,
}

/// `rlsp conflicts`
pub fn conflicts(
    arg: &ProblemArg,
    method: ConflictMethodArg,
    confidence: &str,
    args: &InferArgs,
    (given, json, out): (&Given, bool, Option<&std::path::Path>),
) -> Result<()> {
    let confidence = parse::finite("--confidence", confidence)?;
    if !(confidence > 0.5 && confidence < 1.0) {
        bail!("--confidence must be strictly between 0.5 and 1, got {confidence}");
    }
    let inference = match method {
        ConflictMethodArg::Nuts => InferenceArg::Nuts,
        ConflictMethodArg::Laplace => InferenceArg::Laplace,
        ConflictMethodArg::Sampling => InferenceArg::Sampling,
    };
    check_inference_flags(given, inference, "--method", args, CombineArg::Additive)?;
    let p = &load(arg)?;
    let params = rlsp_params(p, args, inference, CombineArg::Additive, 1.0)?;
    let outcome = evaluation::infer(p, &params).map_err(|e| diverged(e, args))?;
    let warnings = inference_warnings(p, &params, &outcome);
    warn(&warnings);
    let seed = parse::count("--seed", &args.seed, u64::MAX as usize)? as u64;
    let draws = posterior_draws(&outcome, LAPLACE_DRAWS, seed)
        .context("internal: the inference returned no posterior draws")?;
    let report = find_conflicts(
        p,
        &draws,
        &ConflictParams {
            confidence,
            ..ConflictParams::default()
        },
    )?;
    let figure = match out {
        Some(dir) => {
            let f = crate::reproduce::conflicts_figure::write(dir, &p.name, &report, &draws)?;
            Some(dir.join(&f.png).display().to_string())
        }
        None => None,
    };
    let names = p.mdp().feature_names();
    if json {
        return print_json(&report_json(p, &report, names, (&warnings, figure)));
    }
    print_text(p, &report, names, method);
    if let Some(path) = figure {
        println!("figure: {path}");
    }
    Ok(())
}

fn report_json(
    p: &Problem,
    r: &ConflictReport,
    names: &[String],
    (warnings, figure): (&[String], Option<String>),
) -> serde_json::Value {
    let features: Vec<serde_json::Value> = r
        .features
        .iter()
        .map(|f| {
            json!({
                "feature": f.feature,
                "theta_spec": f.theta_spec,
                "mean": f.mean,
                "std": f.std,
                "lower": f.lower,
                "upper": f.upper,
                "p_opposite": f.p_opposite,
                "verdict": f.verdict.name(),
            })
        })
        .collect();
    let plan = &r.plan;
    json!({
        "problem": p.name,
        "confidence": r.confidence,
        "features": features,
        "plan": {
            "samples": plan.samples,
            "stays_optimal": plan.stays_optimal,
            "expected_regret": plan.expected_regret,
            "regret_by_feature": plan.regret_by_feature,
            "most_plan_changing": plan.most_plan_changing.map(|f| names[f].clone()),
        },
        "feature_names": names,
        "warnings": warnings,
        "figure": figure,
    })
}

fn print_text(p: &Problem, r: &ConflictReport, names: &[String], method: ConflictMethodArg) {
    println!(
        "{}: theta_Alice's posterior ({}) against theta_spec, {:.0}% central intervals",
        p.name,
        format!("{method:?}").to_lowercase(),
        100.0 * r.confidence
    );
    println!(
        "  {:<16} {:>7} {:>8} {:>7} {:>8} {:>8} {:>10}  verdict",
        "feature", "spec", "mean", "std", "lower", "upper", "p_opposite"
    );
    for f in &r.features {
        let p_opposite = f.p_opposite.map_or("-".to_string(), |x| format!("{x:.3}"));
        println!(
            "  {:<16} {:>7.3} {:>8.4} {:>7.4} {:>8.4} {:>8.4} {:>10}  {}",
            f.feature,
            f.theta_spec,
            f.mean,
            f.std,
            f.lower,
            f.upper,
            p_opposite,
            f.verdict.name()
        );
    }
    // The interval is two-sided, a verdict one-sided: a `learned` feature
    // whose interval reaches past 0 is no contradiction, and says so.
    let c = 100.0 * r.confidence;
    println!(
        "(verdicts are one-sided: conflict, agrees or learned when one sign has probability >= {c:.0}%; \
         the intervals are central, from the {:.0}% to the {:.0}% quantile, so one may cross 0 under a verdict)",
        (100.0 - c) / 2.0,
        (100.0 + c) / 2.0
    );
    let plan = &r.plan;
    println!(
        "plan for theta_spec + mean theta_Alice: optimal under {:.1}% of {} posterior draws, expected regret {:.4}",
        100.0 * plan.stays_optimal,
        plan.samples,
        plan.expected_regret
    );
    match plan.most_plan_changing {
        Some(f) => println!(
            "the feature whose uncertainty changes the plan most: {} (expected regret {:.4} from it alone): ask Alice about it",
            names[f], plan.regret_by_feature[f]
        ),
        None => println!("no single feature's uncertainty changes the plan"),
    }
}
