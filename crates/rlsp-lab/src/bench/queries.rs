//! `rlsp bench queries`: choosing the next question on apples/default,
//! each acquisition rule side by side in one run: the robot's candidate
//! plans (planning), then the value of every candidate comparison over
//! 1,000 posterior draws (the rule), and the two together.

use anyhow::Result;
use rlsp::evaluation::{EvaluationParams, Inference, RlspParams};
use rlsp::inference::NutsParams;
use rlsp::options::Choice;
use rlsp::queries::{Acquisition, AskParams, Asking, QuestionKinds};
use rlsp::Problem;
use serde_json::json;

/// The problem, the number of candidates and of posterior draws.
const PROBLEM: &str = "apples/default";
const CANDIDATES: usize = 50;
const DRAWS_PER_CHAIN: usize = 250;

/// Median seconds of `f` over the runs that fill a second (one to nine),
/// as `rlsp bench` times.
fn median(f: impl FnMut() -> Result<()>) -> Result<f64> {
    Ok(crate::bench::time(1.0, f)?.0)
}

/// `rlsp bench queries`
pub fn bench_queries(json_out: bool) -> Result<()> {
    let p = Problem::by_name(PROBLEM)?;
    let rlsp = RlspParams {
        inference: Inference::Nuts(NutsParams {
            draws: DRAWS_PER_CHAIN,
            tune: DRAWS_PER_CHAIN,
            ..NutsParams::default()
        }),
        ..RlspParams::default()
    };
    // Enough plans for 50 distinct comparisons.
    let params = AskParams {
        candidates: CANDIDATES,
        plan_draws: 50,
        questions: QuestionKinds::Comparisons,
        ..AskParams::default()
    };
    let start = Asking::new(&p, &rlsp, &EvaluationParams::default(), params)?;
    let draws = start.belief().len();
    let mut rows = Vec::new();
    for &(name, rule) in Acquisition::VALUES {
        let mut session = start.restart(AskParams {
            acquisition: rule,
            ..params
        })?;
        let queries = session.candidates()?;
        let questions: Vec<_> = queries.iter().map(|q| q.question.clone()).collect();
        // Each timed choice plans afresh, as after an answer that moved the
        // draws: a restart with another `min_ess` keeps no runs of the
        // start's (plans kept there would make the planning free), and
        // `min_ess` plays no part in choosing a question.
        let fresh = AskParams {
            acquisition: rule,
            min_ess: params.min_ess / 2.0,
            ..params
        };
        let total = median(|| {
            let mut session = start.restart(fresh)?;
            session.candidates().map(|_| ()).map_err(Into::into)
        })?;
        let valuing = median(|| session.values(&questions).map(|_| ()).map_err(Into::into))?;
        rows.push(json!({
            "acquisition": name,
            "candidates": questions.len(),
            "draws": draws,
            "choose_seconds": total,
            "value_seconds": valuing,
            "planning_seconds": total - valuing,
        }));
    }
    let rerun = bench_rerun(&p)?;
    if json_out {
        return crate::print_json(&json!({"problem": PROBLEM, "rows": rows, "rerun": rerun}));
    }
    println!("{PROBLEM}: choosing the next question ({draws} posterior draws; medians over a second each)");
    println!(
        "{:<12} {:>10} {:>10} {:>10} {:>10}",
        "acquisition", "candidates", "plans s", "values s", "choose s"
    );
    for r in rows {
        println!(
            "{:<12} {:>10} {:>10.3} {:>10.3} {:>10.3}",
            r["acquisition"].as_str().unwrap_or_default(),
            r["candidates"],
            r["planning_seconds"].as_f64().unwrap_or_default(),
            r["value_seconds"].as_f64().unwrap_or_default(),
            r["choose_seconds"].as_f64().unwrap_or_default(),
        );
    }
    println!(
        "\nthe inference run again with one answer (NUTS, 4 chains x 1,000 draws; alternated, {} runs each):",
        RERUNS
    );
    println!(
        "{:<6} {:>10} {:>12} {:>10}",
        "start", "seconds", "gradients", "warm-up"
    );
    for r in rerun.as_array().into_iter().flatten() {
        println!(
            "{:<6} {:>10.2} {:>12} {:>10}",
            r["start"].as_str().unwrap_or_default(),
            r["seconds"].as_f64().unwrap_or_default(),
            r["gradients"].as_u64().unwrap_or_default(),
            r["tune"].as_u64().unwrap_or_default(),
        );
    }
    Ok(())
}

/// Runs of each start the rerun comparison alternates.
const RERUNS: usize = 2;

/// The inference run again after one answer (the first candidate
/// comparison, answered A) at the default NUTS settings, cold (from the
/// prior, the full warm-up) and warm (from the posterior before the
/// answer), alternated: the best seconds of each and its gradients.
fn bench_rerun(p: &Problem) -> Result<serde_json::Value> {
    use rlsp::evaluation::{infer_warm, InferenceOutcome};
    use rlsp::inference::{warm_tune, AnswerModel, Answered, Answers};
    let nuts = NutsParams::default();
    let rlsp = RlspParams {
        inference: Inference::Nuts(nuts),
        ..RlspParams::default()
    };
    let mut start = Asking::new(p, &rlsp, &EvaluationParams::default(), AskParams::default())?;
    let Some(query) = start.next_query()? else {
        anyhow::bail!("{PROBLEM}: no question to answer");
    };
    let (offset, scale) = rlsp.combination.as_affine(&p.theta_spec);
    let answers = Answers {
        offset,
        scale,
        model: AnswerModel::default(),
        answered: vec![Answered {
            question: query.question,
            reply: 0,
        }],
    };
    let warm = start.belief().warm_start(nuts.chains);
    let mut best = [(f64::INFINITY, 0u64); 2];
    for _ in 0..RERUNS {
        for (k, w) in [None, warm.as_ref()].into_iter().enumerate() {
            let began = std::time::Instant::now();
            let outcome = infer_warm(p, &rlsp, Some(answers.clone()), w)?;
            let seconds = began.elapsed().as_secs_f64();
            let InferenceOutcome::Nuts { chains, .. } = outcome else {
                anyhow::bail!("NUTS gave no chains");
            };
            if seconds < best[k].0 {
                best[k] = (seconds, chains.gradient_evaluations);
            }
        }
    }
    Ok(json!([
        {"start": "cold", "seconds": best[0].0, "gradients": best[0].1, "tune": nuts.tune},
        {"start": "warm", "seconds": best[1].0, "gradients": best[1].1, "tune": warm_tune(nuts.tune)},
    ]))
}
