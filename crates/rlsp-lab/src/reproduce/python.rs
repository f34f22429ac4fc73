//! The experiments that run through the Python package
//! (`rlsp.experiments`): MiniGrid's rooms (a simulator) and a reward model
//! trained through JAX. `rlsp reproduce` starts them with a Python that has
//! `rlsp` and the package each needs, and skips them, saying why, where
//! there is none.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

use super::report::IndexRow;

/// The experiments of the Python package, by name, with the module that
/// runs each and the package it needs.
pub const EXPERIMENTS: [(&str, &str, &str); 2] = [
    ("minigrid", "rlsp.experiments.minigrid", "minigrid"),
    ("nonlinear", "rlsp.experiments.nonlinear", "jax"),
];

/// What each goes beyond the paper with, for the index.
fn section(name: &str) -> &'static str {
    match name {
        "minigrid" => "Beyond the paper: MiniGrid rooms, enumerated from the simulator",
        _ => "Beyond the paper: a preference no linear reward expresses (a reward model)",
    }
}

/// The Python to run them with: `RLSP_PYTHON`, else the test environment
/// beside this build (`target/py-venv`, which `./test.sh` makes), else
/// `python3`.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("RLSP_PYTHON") {
        return PathBuf::from(p);
    }
    let beside = std::env::current_exe().ok().and_then(|exe| {
        let venv = exe.parent()?.parent()?.join("py-venv/bin/python");
        venv.exists().then_some(venv)
    });
    beside.unwrap_or_else(|| PathBuf::from("python3"))
}

/// Runs experiment `name` into `dir`: its line of the index, with no
/// report if it was skipped (the reason printed).
pub fn run(name: &str, dir: &Path, quiet: bool) -> Result<IndexRow> {
    let start = std::time::Instant::now();
    let ran = run_module(name, dir, quiet)?;
    let cells = std::fs::read_to_string(dir.join(format!("{name}.csv")))
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0);
    Ok(IndexRow {
        name: name.into(),
        section: section(name).into(),
        cells: if ran { cells } else { 0 },
        seconds: start.elapsed().as_secs_f64(),
        report: ran.then(|| format!("{name}/report.md")),
    })
}

/// Runs the experiment's module; `Ok(false)` if it was skipped.
fn run_module(name: &str, dir: &Path, quiet: bool) -> Result<bool> {
    let Some(&(_, module, needs)) = EXPERIMENTS.iter().find(|(n, _, _)| *n == name) else {
        bail!("`{name}` is not an experiment of the Python package");
    };
    let python = python();
    let skip = |why: &str| {
        eprintln!(
            "{name:<14} skipped: {why} (pip install ./crates/rlsp-py {needs}, or set RLSP_PYTHON to a Python that has them)"
        );
        Ok(false)
    };
    let probe = Command::new(&python)
        .args(["-c", &format!("import rlsp.experiments, {needs}")])
        .output();
    match probe {
        Err(e) => return skip(&format!("{} cannot be started: {e}", python.display())),
        Ok(out) if !out.status.success() => {
            let err = String::from_utf8_lossy(&out.stderr);
            let last = err.lines().last().unwrap_or("").trim();
            let why = match last.split_once("No module named ") {
                Some((_, module)) => format!("{} has no module {module}", python.display()),
                None => format!("{} cannot import them: {last}", python.display()),
            };
            return skip(&why);
        }
        Ok(_) => {}
    }
    let mut cmd = Command::new(&python);
    cmd.args(["-m", module, "--out"]).arg(dir);
    if quiet {
        cmd.arg("--quiet");
    }
    let status = cmd
        .status()
        .with_context(|| format!("starting {} -m {module}", python.display()))?;
    if !status.success() {
        bail!(
            "the {name} experiment failed ({} -m {module} exited with {status})",
            python.display()
        );
    }
    Ok(true)
}
