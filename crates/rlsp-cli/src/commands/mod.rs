//! The subcommands, one file each: each turns flags into library calls and
//! prints the result. This file holds what they share: loading a problem,
//! the start, horizon and temperature flags, and the text layout helpers.

use crate::parse;
use crate::{AlgorithmArg, InferArgs, ProblemArg};
use anyhow::{bail, Context, Result};
use rlsp::evaluation::{
    self, Combination, EvaluationParams, Inference, Method, RlspParams, SOFT_TEMPERATURES,
};
use rlsp::inference::{GradientAlgorithm, Init};
use rlsp::planning::{rollout_seeded, MAX_HORIZON};
use rlsp::problem_file;
use rlsp::FileProblem;
use rlsp::Opt;
use rlsp::{InferenceProblem, Initial, Prior, Problem};
use serde_json::json;

/// Whether a PROBLEM argument names a file rather than a built-in problem.
fn is_path(arg: &str) -> bool {
    !rlsp::PROBLEM_NAMES.contains(&arg)
        && (arg.ends_with(".toml") || std::path::Path::new(arg).is_file())
}

/// Refuses a directory before it is read as a file or looked up as a name,
/// naming a few of the problem files inside it.
fn refuse_directory(path: &str) -> Result<()> {
    let dir = std::path::Path::new(path);
    if !dir.is_dir() {
        return Ok(());
    }
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .map(|p| p.to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let example = match files.as_slice() {
        [] => String::new(),
        [one] => format!(" such as {one}"),
        [a, b, ..] => format!(" such as {a} or {b}"),
    };
    bail!(
        "`{path}` is a directory, not a problem: give a problem file{example}, or a built-in name (see `rlsp problems`)"
    )
}

fn load_file(path: &str) -> Result<FileProblem> {
    refuse_directory(path)?;
    Ok(problem_file::load(path)?)
}

/// The problem an argument names, with the goal names its file gives (none
/// for a built-in problem).
fn load_named(arg: &ProblemArg) -> Result<FileProblem> {
    match (&arg.problem, &arg.problem_file) {
        (_, Some(path)) => load_file(path),
        (Some(name), None) if is_path(name) => load_file(name),
        (Some(name), None) => {
            refuse_directory(name)?;
            let problem = Problem::by_name(name).map_err(|e| match e {
                rlsp::RlspError::UnknownProblem { .. } => {
                    anyhow::anyhow!("{e}; or give a path to a .toml problem file")
                }
                other => other.into(),
            })?;
            Ok(FileProblem {
                problem,
                goal_names: Vec::new(),
                joint: None,
            })
        }
        (None, None) => bail!("give a problem name or --problem-file PATH"),
    }
}

fn load(arg: &ProblemArg) -> Result<Problem> {
    Ok(load_named(arg)?.problem)
}

/// A state drawn by its world, or named by index where the world has no
/// picture (a user's MDP).
fn draw(p: &Problem, s: usize) -> String {
    p.world.render(s).unwrap_or_else(|| format!("state {s}\n"))
}

/// theta_true's weight `i` as text, `-` where the problem has no theta_true.
fn true_weight(p: &Problem, i: usize) -> String {
    p.theta_true
        .as_ref()
        .map_or("-".to_string(), |t| t[i].to_string())
}

pub(crate) fn print_json(value: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// `rlsp problems`
pub fn problems(json: bool) -> Result<()> {
    let mut rows = Vec::new();
    for name in rlsp::PROBLEM_NAMES {
        let p = Problem::by_name(name)?;
        let mdp = p.mdp();
        rows.push(json!({
            "name": name,
            "states": mdp.n_states(),
            "actions": mdp.n_actions(),
            "features": mdp.n_features(),
            "horizon": p.horizon,
            "deterministic": mdp.is_deterministic(),
            "feature_names": mdp.feature_names(),
        }));
    }
    if json {
        return print_json(&json!(rows));
    }
    println!(
        "{:<16} {:>7} {:>8} {:>9} {:>4}  dynamics",
        "problem", "states", "actions", "features", "H_A"
    );
    for r in rows {
        println!(
            "{:<16} {:>7} {:>8} {:>9} {:>4}  {}",
            r["name"].as_str().unwrap_or_default(),
            r["states"].as_u64().unwrap_or_default(),
            r["actions"].as_u64().unwrap_or_default(),
            r["features"].as_u64().unwrap_or_default(),
            r["horizon"].as_u64().unwrap_or_default(),
            if r["deterministic"].as_bool() == Some(true) {
                "deterministic"
            } else {
                "stochastic"
            }
        );
    }
    println!();
    println!("Generated families (any command takes these names too):");
    println!(
        "  room/grid-<N>-<K>          N x N room (N >= 5), K vases (K <= 19), one on Alice's path;"
    );
    println!("                             H_A 20; room/grid-64-8 has 1,047,552 states");
    println!("  room/grid-<N>-<K>-onehot   the same with one agent_at(x,y) feature per cell (F = N^2 + 4)");
    println!("  apples/grid-<N>-<K>        N x N orchard (4 <= N <= 256), K trees (1 <= K <= 10),");
    println!("                             one basket; H_A 10");
    println!(
        "Each instance must fit a gradient at its horizon, (H_A + 1) x |S| <= 2^28: N <= 3575"
    );
    println!(
        "with K = 0, 1787 with K = 2, 223 with K = 8; apples N <= 256 with K <= 2, 16 with K = 10."
    );
    println!("Placement rules: `cargo doc --open -p rlsp`, module `families`.");
    Ok(())
}

/// Lays text blocks side by side, `per_row` at a time.
fn side_by_side(blocks: &[String], per_row: usize) -> String {
    let mut out = String::new();
    for chunk in blocks.chunks(per_row.max(1)) {
        let split: Vec<Vec<&str>> = chunk.iter().map(|b| b.lines().collect()).collect();
        let width: Vec<usize> = split
            .iter()
            .map(|l| l.iter().map(|s| s.chars().count()).max().unwrap_or(0))
            .collect();
        let height = split.iter().map(Vec::len).max().unwrap_or(0);
        for i in 0..height {
            let line: Vec<String> = split
                .iter()
                .zip(&width)
                .map(|(l, &w)| format!("{:<w$}", l.get(i).copied().unwrap_or("")))
                .collect();
            out.push_str(line.join("   ").trim_end());
            out.push('\n');
        }
        out.push('\n');
    }
    out
}

fn named(names: &[String], values: &[f64]) -> String {
    names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("  {n:<16} {v:>9.4}"))
        .collect::<Vec<_>>()
        .join("\n")
}

mod ask;
mod ask_browser;
mod check;
mod conflicts;
mod evaluate;
mod explain;
mod gradient;
mod infer;
mod joint;
mod method;
mod posterior;
mod seeds;
mod show;
mod table1;
mod trajectory;

pub use ask::{ask, AnswersArg, AskArgs};
pub use ask_browser::ServeFlags;
pub use check::check;
pub use conflicts::conflicts;
pub use evaluate::evaluate;
pub use explain::explain;
pub use gradient::{gradient, Given};
pub use infer::infer;
pub use method::EvaluateArgs;
pub use show::show;
pub use table1::table1;
