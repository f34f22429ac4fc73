//! `rlsp bench samplers`: NUTS against the random-walk chain, side by
//! side in one run: the smallest bulk ESS over the features per second of
//! wall-clock time, on the paper's largest problem and a 68-feature family.

use anyhow::Result;
use rlsp::evaluation::{posterior, RlspParams};
use rlsp::inference::{
    MetropolisHastings, MetropolisHastingsParams, Nuts, NutsParams, PosteriorSummary,
};
use rlsp::Problem;
use serde_json::json;
use std::time::Instant;

/// The problems compared.
const PROBLEMS: [&str; 2] = ["room/grid-8-2-onehot", "apples/default"];

/// The random walk's step sizes; the chain is the paper's length.
const STEPS: [f64; 3] = [0.05, 0.1, 0.2];

/// One sampler's row: its smallest bulk ESS, largest R-hat and seconds.
fn row(
    problem: &str,
    sampler: String,
    summary: &PosteriorSummary,
    seconds: f64,
) -> serde_json::Value {
    let ess = summary
        .ess_bulk
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let rhat = summary
        .rhat
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    json!({
        "problem": problem,
        "sampler": sampler,
        "min_ess_bulk": ess,
        "max_rhat": rhat,
        "seconds": seconds,
        "min_ess_bulk_per_second": ess / seconds,
    })
}

fn measure(name: &str) -> Result<Vec<serde_json::Value>> {
    let problem = Problem::by_name(name)?;
    let ip = posterior(&problem, &RlspParams::default())?;
    let mut rows = Vec::new();
    let started = Instant::now();
    let chains = Nuts::new(NutsParams::default())?.run(&ip)?;
    let seconds = started.elapsed().as_secs_f64();
    rows.push(row(
        name,
        "nuts (4 chains x 1000)".into(),
        &chains.summary(),
        seconds,
    ));
    for step_size in STEPS {
        let started = Instant::now();
        let params = MetropolisHastingsParams {
            step_size,
            ..MetropolisHastingsParams::default()
        };
        let s = MetropolisHastings::new(params)?.run(&ip, |_| {})?;
        let seconds = started.elapsed().as_secs_f64();
        let summary = PosteriorSummary::from_draws(&s.values, 1, s.n_samples(), s.n_features);
        rows.push(row(
            name,
            format!("random walk, step {step_size}"),
            &summary,
            seconds,
        ));
    }
    Ok(rows)
}

/// Runs the comparison and prints it (text or JSON).
pub fn bench_samplers(json_out: bool) -> Result<()> {
    let mut rows = Vec::new();
    for name in PROBLEMS {
        rows.extend(measure(name)?);
    }
    if json_out {
        return crate::print_json(&json!({
            "threads": rayon::current_num_threads(),
            "rows": rows,
        }));
    }
    println!(
        "{} threads; min bulk ESS over the features (rank-normalised, split; Vehtari et al. 2021); the random walk keeps 9000 of 10000 proposals",
        rayon::current_num_threads()
    );
    println!(
        "{:<22} {:<24} {:>12} {:>9} {:>9} {:>10}",
        "problem", "sampler", "min ESS", "max R-hat", "seconds", "min ESS/s"
    );
    for name in PROBLEMS {
        let of: Vec<&serde_json::Value> = rows.iter().filter(|r| r["problem"] == name).collect();
        for r in &of {
            println!(
                "{:<22} {:<24} {:>12.1} {:>9.3} {:>9.2} {:>10.2}",
                name,
                r["sampler"].as_str().unwrap_or_default(),
                r["min_ess_bulk"].as_f64().unwrap_or(f64::NAN),
                r["max_rhat"].as_f64().unwrap_or(f64::NAN),
                r["seconds"].as_f64().unwrap_or(f64::NAN),
                r["min_ess_bulk_per_second"].as_f64().unwrap_or(f64::NAN)
            );
        }
        let rate = |r: &&&serde_json::Value| r["min_ess_bulk_per_second"].as_f64().unwrap_or(0.0);
        let nuts = of.first().map_or(0.0, |r| rate(&r));
        let best = of.iter().skip(1).map(|r| rate(&r)).fold(0.0, f64::max);
        println!("{name}: NUTS / best random walk = {:.1}x", nuts / best);
    }
    Ok(())
}
