//! `rlsp bench joint`: one joint gradient over K observations (K copies
//! of a problem, each with its own task) against K single gradients, side
//! by side in one run: what reading several observations costs.

use anyhow::Result;
use rlsp::evaluation::{joint_posterior, RlspParams};
use rlsp::inference::{GradientAlgorithm, Posterior};
use rlsp::{JointProblem, Problem};
use serde_json::json;

/// The problems and the numbers of observations.
const PROBLEMS: [&str; 2] = ["room/default", "train/default"];
const PEOPLE: [usize; 5] = [1, 2, 4, 8, 16];

/// Seconds per call of `f`: the median of five batches of about 20 ms (a
/// microsecond kernel timed one call at a time would measure the clock).
fn per_call(f: impl FnMut() -> Result<()>) -> Result<f64> {
    crate::bench::per_call(0.02, 5, f)
}

/// `rlsp bench joint`
pub fn bench_joint(json_out: bool) -> Result<()> {
    let params = RlspParams::default();
    let mut rows = Vec::new();
    for name in PROBLEMS {
        let p = Problem::by_name(name)?;
        let single = rlsp::evaluation::posterior(&p, &params)?;
        let f = p.mdp().n_features();
        let theta: Vec<f64> = (0..f).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
        let one = per_call(|| {
            single.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)?;
            Ok(())
        })?;
        for k in PEOPLE {
            let jp = JointProblem::new(name, vec![p.clone(); k])?;
            let posterior = joint_posterior(&jp, &params)?;
            let x: Vec<f64> = (0..posterior.dim())
                .map(|i| 0.1 * (i as f64).cos())
                .collect();
            let joint = per_call(|| {
                posterior.log_posterior_gradient(&x)?;
                Ok(())
            })?;
            rows.push(json!({
                "problem": name,
                "observations": k,
                "single_seconds": one,
                "joint_seconds": joint,
                "ratio_to_k_singles": joint / (k as f64 * one),
            }));
        }
    }
    if json_out {
        return crate::print_json(&json!({
            "threads": rayon::current_num_threads(),
            "rows": rows,
        }));
    }
    println!(
        "the joint gradient over K observations against K single gradients ({} threads; medians of five batches of about 20 ms)",
        rayon::current_num_threads()
    );
    println!(
        "{:<16} {:>3} {:>12} {:>12} {:>16}",
        "problem", "K", "single us", "joint us", "joint / K singles"
    );
    for r in rows {
        println!(
            "{:<16} {:>3} {:>12.2} {:>12.2} {:>16.3}",
            r["problem"].as_str().unwrap_or_default(),
            r["observations"],
            1e6 * r["single_seconds"].as_f64().unwrap_or_default(),
            1e6 * r["joint_seconds"].as_f64().unwrap_or_default(),
            r["ratio_to_k_singles"].as_f64().unwrap_or_default(),
        );
    }
    Ok(())
}
