//! `rlsp conflicts`: which of Alice's inferred preferences agree with
//! theta_spec, conflict with it, are learned where it says nothing, or are
//! uncertain, and what that uncertainty does to the robot's plan.

use super::infer::{diverged, inference_warnings, warn};
use super::*;
use rlsp::evaluation::{
    conflicts as find_conflicts, posterior_draws, ConflictReport, LAPLACE_DRAWS,
};
use rlsp::options::{ConflictInference, ConflictOptions, Observed};

/// `rlsp conflicts`
pub fn conflicts(
    arg: &ProblemArg,
    method: Option<ConflictInference>,
    confidence: Option<&str>,
    args: &InferArgs,
    (json, out): (bool, Option<&std::path::Path>),
) -> Result<()> {
    let opts = ConflictOptions {
        confidence: confidence
            .map(|c| rlsp::options::schema::parse_number(Opt::Confidence, c))
            .transpose()?,
        rlsp: crate::options::rlsp_options(args, method.map(Into::into), None)?,
    };
    let fp = load_named(arg)?;
    let p = &fp.problem;
    let (draws, report, warnings, joint) = match &fp.joint {
        Some(jp) => {
            // What everyone keeps against what the robot is told: theta_frame's
            // posterior read against theta_spec.
            let (params, report_params) = opts.resolve(Observed::Joint(jp))?;
            let outcome = evaluation::infer_joint(jp, &params).map_err(|e| diverged(e, args))?;
            let draws = evaluation::frame_draws(&outcome, LAPLACE_DRAWS, opts.seed())
                .context("internal: the inference returned no posterior draws")?;
            let report = find_conflicts(p, &draws, &report_params)?;
            (
                draws,
                report,
                Vec::new(),
                Some((jp.len(), outcome.theta_frame)),
            )
        }
        None => {
            let (params, report_params) = opts.resolve(p)?;
            let (params, choice) = opts
                .rlsp
                .resolve_horizon(p, params)
                .context("--horizon auto")?;
            if let Some(choice) = choice {
                super::infer::report_horizon(p, &choice);
            }
            let outcome = evaluation::infer(p, &params).map_err(|e| diverged(e, args))?;
            let warnings = inference_warnings(p, &params, &outcome);
            warn(&warnings);
            let draws = posterior_draws(&outcome, LAPLACE_DRAWS, opts.seed())
                .context("internal: the inference returned no posterior draws")?;
            let report = find_conflicts(p, &draws, &report_params)?;
            (draws, report, warnings, None)
        }
    };
    let figure = match out {
        Some(dir) => {
            let f = rlsp_figures::conflicts::write(dir, &p.name, &report, &draws)?;
            Some(dir.join(&f.png).display().to_string())
        }
        None => None,
    };
    let names = p.mdp().feature_names();
    if json {
        let mut out = report_json(p, &report, names, (&warnings, figure));
        if let (Some((k, frame)), Some(o)) = (&joint, out.as_object_mut()) {
            o.insert("observations".into(), json!(k));
            o.insert("theta_frame".into(), json!(frame));
            o.insert("read".into(), json!("theta_frame"));
        }
        return print_json(&out);
    }
    let read = match &joint {
        Some((k, _)) => {
            println!("{k} observations read jointly: theta_frame is what everyone keeps");
            "theta_frame"
        }
        None => "theta_Alice",
    };
    print_text(p, &report, names, (method.unwrap_or_default(), read));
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

fn print_text(
    p: &Problem,
    r: &ConflictReport,
    names: &[String],
    (method, read): (ConflictInference, &str),
) {
    println!(
        "{}: {read}'s posterior ({}) against theta_spec, {:.0}% central intervals",
        p.name,
        rlsp::options::Choice::name(method),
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
