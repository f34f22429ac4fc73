//! One CSV row per record: every setting and every number, theta by
//! component.

use crate::experiments::Record;
use anyhow::{Context, Result};
use rlsp::Problem;
use std::collections::HashMap;
use std::path::Path;

/// The fixed columns, before theta_alice_*, theta_final_*, feature_names and
/// trajectory.
pub const COLUMNS: [&str; 22] = [
    "experiment",
    "problem",
    "method",
    "start",
    "horizon",
    "lr",
    "steps",
    "prior_std",
    "combination",
    "seed",
    "weight",
    "robot_horizon",
    "living_reward",
    "robot_temperature",
    "steps_taken",
    "converged",
    "log_likelihood",
    "acceptance_rate",
    "achieved",
    "best",
    "score",
    "n_features",
];

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// Writes `records` to `path`. Numbers use Rust's shortest round-trip form,
/// so equal results give byte-identical files.
pub fn write(
    path: &Path,
    records: &[Record],
    problems: &HashMap<&'static str, Problem>,
) -> Result<()> {
    let width = records
        .iter()
        .map(|r| r.theta_final.len())
        .max()
        .unwrap_or(0);
    rlsp_figures::atomic::write_with(path, |temp| write_rows(temp, records, problems, width))
}

/// The rows of [`write`], to the file `path`.
fn write_rows(
    path: &Path,
    records: &[Record],
    problems: &HashMap<&'static str, Problem>,
    width: usize,
) -> Result<()> {
    let mut w =
        ::csv::Writer::from_path(path).with_context(|| format!("creating {}", path.display()))?;
    let mut header: Vec<String> = COLUMNS.iter().map(|c| c.to_string()).collect();
    header.extend((0..width).map(|i| format!("theta_alice_{i}")));
    header.extend((0..width).map(|i| format!("theta_final_{i}")));
    header.push("feature_names".into());
    header.push("trajectory".into());
    w.write_record(&header)?;
    for r in records {
        let mut row = vec![
            r.experiment.to_string(),
            r.problem.to_string(),
            r.method.to_string(),
            r.start.to_string(),
            r.horizon.to_string(),
            opt(r.learning_rate),
            opt(r.steps),
            opt(r.prior_std),
            opt(r.combination),
            opt(r.seed),
            opt(r.weight),
            r.robot_horizon.to_string(),
            r.living_reward.to_string(),
            r.robot_temperature.to_string(),
            opt(r.steps_taken),
            opt(r.converged),
            opt(r.log_likelihood),
            opt(r.acceptance_rate),
            r.achieved.to_string(),
            r.best.to_string(),
            r.score.to_string(),
            r.theta_final.len().to_string(),
        ];
        for theta in [&r.theta_alice, &r.theta_final] {
            row.extend((0..width).map(|i| opt(theta.get(i))));
        }
        row.push(
            problems
                .get(r.problem)
                .map(|p| p.mdp().feature_names().join(";"))
                .unwrap_or_default(),
        );
        row.push(
            r.trajectory
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(" "),
        );
        w.write_record(&row)?;
    }
    w.flush()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
