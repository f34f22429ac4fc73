//! The Markdown report of an experiment: settings, figures, one line per
//! claim of the paper, and the numbers.

use crate::experiments::claims::Claim;
use crate::experiments::{
    Experiment, Record, COMBINATION_PROBLEMS, COMBINATION_STDS, HORIZON_PROBLEMS, HORIZON_VALUES,
};
use anyhow::{Context as _, Result};
use rlsp::evaluation::SOFT_TEMPERATURES;
use rlsp::Problem;
use rlsp_figures::Figure;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// What a report is made of.
pub struct Context<'a> {
    pub experiment: Experiment,
    pub records: &'a [Record],
    pub problems: &'a HashMap<&'static str, Problem>,
    pub claims: &'a [Claim],
    pub figures: &'a [Figure],
    pub seconds: f64,
    pub threads: usize,
    pub smoke: bool,
}

/// The settings of each experiment, as docs/model.md section 9 states them.
fn settings(experiment: Experiment) -> &'static str {
    match experiment {
        Experiment::Table1 => "Every problem x {spec, deviation (w 0.5), relative reachability (w 1), RLSP}. RLSP: known s_{-T}, Gaussian prior std 0.5, gradient ascent lr 0.1, at most 50 steps (early stop at gradient norm < 1e-3), random start from seed 0, additive combination with lambda 1. Robot: hard value iteration over 20 states from s_0, living reward 1 per state.",
        Experiment::Figure2 => "Table 1's settings. For each problem: Alice's start s_{-T}, the observed s_0, and the robot's 20-state hard plan from s_0 under pi_spec and pi_RLSP (its path, drawn over the last state it reaches).",
        Experiment::UniformPrior => "Table 1's RLSP settings, once with the known s_{-T} and once with a uniform prior over all states of the enumeration; hard evaluation over 20 states.",
        Experiment::Horizon => "Uniform prior over s_{-T}; Alice's assumed horizon H_A in {0, 1, 2, 4, 9, 19, 29, 49, 99} (the scripts' T = H_A + 1 states); lr 0.001, 1000 steps, prior std 0.5, seed 0; the robot plans over 20 states and is scored at temperatures 0, 0.1, 0.5, 1, 5, 10; the figure plots the hard (temperature 0) score, as the published one does.",
        Experiment::Sampling => "Metropolis-Hastings on p(s_0 | theta) p(theta): Gaussian random walk of step 0.01 per coordinate, 10,000 samples, 1,000 burn-in, posterior mean as theta_Alice, seeds 0-4, known s_{-T}, prior std 0.5, additive combination; gradient RLSP at Table 1's settings with the same seeds for comparison; and the No-U-Turn sampler (exact gradients) at its defaults: 4 chains of 1000 draws after 1000 warm-up, seed 0, posterior mean as theta_Alice; hard evaluation over 20 states.",
        Experiment::Combination => "Additive (lambda 1, zero-mean prior) versus Bayesian (prior centred at theta_spec, result used as theta_final) for prior std in {0.05, 0.1, 0.2, 0.3, 0.5, 1, 2, 3, 5, 10}; room/default (H_A 9), train/default (H_A 7), batteries/hard (H_A 10); known s_{-T}; lr 0.001, 1000 steps, seed 0. The robot plans over H_A + 1 states with living reward 1 per state, scored at temperatures 0, 0.1, 0.5, 1, 5, 10 (the soft score's denominator is the soft policy for theta_true at the same temperature); the figure shows 0, 0.1 and 0.5.",
        Experiment::HorizonChoice => "Table 1's RLSP (Gaussian prior std 0.5, gradient ascent lr 0.1, at most 50 steps, seed 0, additive combination with lambda 1) from the known s_{-T} and from a uniform prior over s_{-T}, each once at the true H_A and once with H_A chosen from s_0 as `--horizon auto` does: the H in 1..=max(2 H_A, 20) with the largest Laplace approximation of the evidence ln p(s_0 | H), theta integrated over the prior (docs/model.md section 10). Hard evaluation over 20 states.",
    }
}

/// The settings of AUP, when an experiment includes it (docs/model.md
/// section 5).
const AUP_SETTINGS: &str = "AUP (attainable utility preservation, Turner et al. 2020): theta_spec . f(s) - lambda * penalty(s, a) with lambda 1; penalty(s, a) = mean over 10 random auxiliary state rewards (uniform in [0, 1), seed 0) of |Q_i(s, a) - Q_i(s, no-op)| with the discounted (0.99) optimal values compared after inaction rollouts (the stepwise baseline), divided by its largest value over the states the robot can act in.";

fn verdict(claim: &Claim) -> &'static str {
    match claim.supported {
        Some(true) => "**yes**",
        Some(false) => "**no**",
        None => "**not measured**",
    }
}

/// Writes the report of one experiment.
pub fn write(path: &Path, cx: &Context<'_>) -> Result<()> {
    let e = cx.experiment;
    let mut md = String::new();
    writeln!(md, "# {}: `rlsp reproduce {}`\n", e.section(), e.name())?;
    writeln!(md, "{}\n", settings(e))?;
    if cx.records.iter().any(|r| r.method == "aup") {
        writeln!(md, "{AUP_SETTINGS}\n")?;
    }
    let cells = cx.records.len();
    writeln!(
        md,
        "{cells} records in {:.2} s on {} threads. Every number is in [`{}.csv`]({}.csv).\n",
        cx.seconds,
        cx.threads,
        e.name(),
        e.name()
    )?;
    if cx.smoke {
        writeln!(
            md,
            "> **Smoke run** (one gradient step per cell): these numbers test the plumbing and are not results.\n"
        )?;
    }
    for f in cx.figures {
        writeln!(md, "![{}]({})\n\n([SVG]({}))\n", f.title, f.png, f.svg)?;
    }
    // The paper offers no criterion for H_A, so that experiment's claims
    // are what any criterion must do.
    let heading = match cx.experiment {
        Experiment::HorizonChoice => "What a choice of H_A must do (the paper has no criterion)",
        _ => "The paper's claims",
    };
    writeln!(md, "## {heading}\n")?;
    for c in cx.claims {
        writeln!(md, "- {} — {}, {}", c.text, verdict(c), c.evidence)?;
    }
    writeln!(md, "\n## Numbers\n")?;
    if cx.records.is_empty() {
        writeln!(
            md,
            "No records: the MCMC sampler is not available in this build, so this experiment has nothing to report."
        )?;
    } else {
        md.push_str(&numbers(cx)?);
    }
    rlsp_figures::atomic::write(path, md)
}

fn theta_text(problem: &Problem, theta: &[f64]) -> String {
    problem
        .mdp()
        .feature_names()
        .iter()
        .zip(theta)
        .filter(|(_, v)| v.abs() >= 0.0005)
        .map(|(n, v)| format!("{n} {v:+.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The "Numbers" section: one Markdown table (or one per robot temperature)
/// in the layout of the experiment's figure or table in the paper.
fn numbers(cx: &Context<'_>) -> Result<String> {
    let mut md = String::new();
    let rec = cx.records;
    match cx.experiment {
        Experiment::Table1 => table1_numbers(&mut md, rec)?,
        Experiment::Figure2 => figure2_numbers(&mut md, cx)?,
        Experiment::UniformPrior => run_numbers(&mut md, cx)?,
        Experiment::Sampling => {
            run_numbers(&mut md, cx)?;
            nuts_numbers(&mut md, rec)?;
        }
        Experiment::Horizon => horizon_numbers(&mut md, rec)?,
        Experiment::Combination => combination_numbers(&mut md, rec)?,
        Experiment::HorizonChoice => horizon_choice_numbers(&mut md, rec)?,
    }
    Ok(md)
}

/// The score of the first record `keep` selects, `-` where none does.
fn score_cell(records: &[Record], keep: impl Fn(&Record) -> bool) -> String {
    records
        .iter()
        .find(|r| keep(r))
        .map_or("-".into(), |r| format!("{:.3}", r.score))
}

/// Table 1: problems by methods.
fn table1_numbers(md: &mut String, rec: &[Record]) -> Result<()> {
    let methods: Vec<&str> = rlsp::evaluation::METHOD_NAMES
        .into_iter()
        .filter(|&m| rec.iter().any(|r| r.method == m))
        .collect();
    writeln!(
        md,
        "| problem | {} |\n|---{}|",
        methods.join(" | "),
        "|---".repeat(methods.len())
    )?;
    for p in rlsp::PROBLEM_NAMES {
        let cells: Vec<String> = methods
            .iter()
            .map(|m| score_cell(rec, |r| r.problem == p && r.method == *m))
            .collect();
        writeln!(md, "| {p} | {} |", cells.join(" | "))?;
    }
    Ok(())
}

/// Figure 2: one row per record, with the robot's final theta.
fn figure2_numbers(md: &mut String, cx: &Context<'_>) -> Result<()> {
    writeln!(
        md,
        "| problem | method | score | theta_final (non-zero) |\n|---|---|---|---|"
    )?;
    for r in cx.records {
        let theta = theta_text(&cx.problems[r.problem], &r.theta_final);
        writeln!(
            md,
            "| {} | {} | {:.3} | {theta} |",
            r.problem, r.method, r.score
        )?;
    }
    Ok(())
}

/// The uniform-prior and sampling experiments: one row per run, with its
/// start, seed and theta_Alice.
fn run_numbers(md: &mut String, cx: &Context<'_>) -> Result<()> {
    writeln!(md, "| problem | method | start | seed | score | theta_Alice (non-zero) |\n|---|---|---|---|---|---|")?;
    for r in cx.records {
        let theta = theta_text(&cx.problems[r.problem], &r.theta_alice);
        let seed = r.seed.map_or(String::new(), |s| s.to_string());
        let acc = r
            .acceptance_rate
            .map_or(String::new(), |a| format!(" (acceptance {a:.2})"));
        writeln!(
            md,
            "| {} | {}{acc} | {} | {seed} | {:.3} | {theta} |",
            r.problem, r.method, r.start, r.score
        )?;
    }
    Ok(())
}

/// The sampling experiment's comparison of the random walk with NUTS:
/// smallest bulk ESS, ESS per second and largest R-hat per problem, and
/// whether NUTS's posterior mean scores like Table 1's MAP (gradient RLSP
/// from seed 0).
fn nuts_numbers(md: &mut String, rec: &[Record]) -> Result<()> {
    writeln!(md, "\nConvergence (rank-normalised split R-hat and bulk ESS of Vehtari et al. 2021; the random walk's single chain split in two; ESS/s over the cell's wall-clock time, evaluation included):\n")?;
    writeln!(md, "| problem | sampler | seed | score | min bulk ESS | ESS/s | max R-hat |\n|---|---|---|---|---|---|---|")?;
    let mut alike = Vec::new();
    for p in rlsp::PROBLEM_NAMES {
        for r in rec
            .iter()
            .filter(|r| r.problem == p && r.ess_bulk_min.is_some())
        {
            let ess = r.ess_bulk_min.unwrap_or(f64::NAN);
            let per_second = r.seconds.map_or(f64::NAN, |s| ess / s.max(1e-9));
            writeln!(
                md,
                "| {p} | {} | {} | {:.3} | {ess:.1} | {per_second:.1} | {:.3} |",
                r.method,
                r.seed.map_or(String::new(), |s| s.to_string()),
                r.score,
                r.rhat_max.unwrap_or(f64::NAN)
            )?;
        }
        let nuts = rec.iter().find(|r| r.problem == p && r.method == "nuts");
        let map = rec
            .iter()
            .find(|r| r.problem == p && r.method == "rlsp" && r.seed == Some(0));
        if let (Some(n), Some(m)) = (nuts, map) {
            alike.push((p, n.score, m.score, n.rhat_max.unwrap_or(f64::NAN)));
        }
    }
    if !alike.is_empty() {
        let same: Vec<String> = alike
            .iter()
            .filter(|(_, n, m, _)| (n - m).abs() < 0.005)
            .map(|(p, ..)| p.to_string())
            .collect();
        let differ: Vec<String> = alike
            .iter()
            .filter(|(_, n, m, _)| (n - m).abs() >= 0.005)
            .map(|(p, n, m, _)| format!("{p} (NUTS {n:.3}, MAP {m:.3})"))
            .collect();
        let converged = alike.iter().filter(|(.., r)| *r < 1.01).count();
        writeln!(
            md,
            "\nNUTS converged (max R-hat < 1.01) on {converged} of {} problems. Its posterior mean scores like Table 1's MAP (within 0.005) on {} of {}{}{}.",
            alike.len(),
            same.len(),
            alike.len(),
            if same.is_empty() { String::new() } else { format!(": {}", same.join(", ")) },
            if differ.is_empty() { String::new() } else { format!("; it differs on {}", differ.join(", ")) },
        )?;
    }
    Ok(())
}

/// The horizon experiment: per robot temperature, problems by H_A.
fn horizon_numbers(md: &mut String, rec: &[Record]) -> Result<()> {
    for t in SOFT_TEMPERATURES {
        writeln!(md, "Robot temperature {t}:\n")?;
        let head: Vec<String> = HORIZON_VALUES.iter().map(|h| format!("H_A {h}")).collect();
        writeln!(md, "| problem | {} |", head.join(" | "))?;
        writeln!(md, "|---|{}", "---|".repeat(HORIZON_VALUES.len()))?;
        for p in HORIZON_PROBLEMS {
            let cells: Vec<String> = HORIZON_VALUES
                .iter()
                .map(|&h| {
                    score_cell(rec, |r| {
                        r.problem == p && r.horizon == h && r.robot_temperature == t
                    })
                })
                .collect();
            writeln!(md, "| {p} | {} |", cells.join(" | "))?;
        }
        writeln!(md)?;
    }
    Ok(())
}

/// The combination experiment: per robot temperature, (problem,
/// combination) by prior std.
fn combination_numbers(md: &mut String, rec: &[Record]) -> Result<()> {
    for t in SOFT_TEMPERATURES {
        writeln!(md, "Robot temperature {t}:\n")?;
        let head: Vec<String> = COMBINATION_STDS
            .iter()
            .map(|s| format!("std {s}"))
            .collect();
        writeln!(md, "| problem | combination | {} |", head.join(" | "))?;
        writeln!(md, "|---|---|{}", "---|".repeat(COMBINATION_STDS.len()))?;
        for (p, _) in COMBINATION_PROBLEMS {
            for c in ["additive", "bayesian"] {
                let cells: Vec<String> = COMBINATION_STDS
                    .iter()
                    .map(|&s| {
                        score_cell(rec, |r| {
                            r.problem == p
                                && r.combination == Some(c)
                                && r.prior_std == Some(s)
                                && r.robot_temperature == t
                        })
                    })
                    .collect();
                writeln!(md, "| {p} | {c} | {} |", cells.join(" | "))?;
            }
        }
        writeln!(md)?;
    }
    Ok(())
}

/// The horizon-choice experiment: per problem, the true H_A and, for each
/// start, the chosen horizon and the scores at it and at H_A.
fn horizon_choice_numbers(md: &mut String, rec: &[Record]) -> Result<()> {
    writeln!(md, "| problem | true H_A | known start: chosen H | score at chosen H (at H_A) | uniform start: chosen H | score at chosen H (at H_A) |\n|---|---|---|---|---|---|")?;
    for p in rlsp::PROBLEM_NAMES {
        let find = |start: &str, m: &str| {
            rec.iter()
                .find(|r| r.problem == p && r.start == start && r.method == m)
        };
        let truth = find("known", "rlsp").map_or("-".into(), |r| r.horizon.to_string());
        let mut row = format!("| {p} | {truth} |");
        for start in ["known", "uniform"] {
            match (find(start, "rlsp-auto-horizon"), find(start, "rlsp")) {
                (Some(c), Some(t)) => {
                    write!(row, " {} | {:.3} ({:.3}) |", c.horizon, c.score, t.score)?
                }
                _ => row.push_str(" - | - |"),
            }
        }
        writeln!(md, "{row}")?;
    }
    Ok(())
}

/// One line of the index of `rlsp reproduce all`.
pub struct IndexRow {
    /// The experiment's name.
    pub name: String,
    /// Where it is in the paper, or what it goes beyond it with.
    pub section: String,
    /// Its cells (rows of its CSV).
    pub cells: usize,
    /// Its wall-clock time.
    pub seconds: f64,
    /// Its report, relative to the output directory; `None` if skipped.
    pub report: Option<String>,
}

/// Writes a Rust-run experiment's `report.md` into `dir`, says so on
/// stderr unless `quiet` (the line `reproduce` prints per experiment), and
/// returns its line of the index.
pub fn finish(
    dir: &Path,
    (name, section): (&str, &str),
    (cells, seconds): (usize, f64),
    markdown: String,
    quiet: bool,
) -> Result<IndexRow> {
    let path = dir.join("report.md");
    std::fs::write(&path, markdown).with_context(|| format!("writing the {name} report"))?;
    if !quiet {
        eprintln!(
            "{name:<14} {cells:>3} cells  {seconds:>7.2} s  {}",
            path.display()
        );
    }
    Ok(IndexRow {
        name: name.into(),
        section: section.into(),
        cells,
        seconds,
        report: Some(format!("{name}/report.md")),
    })
}

/// `DIR/README.md` after `reproduce paper` or `reproduce all` (`name`): one
/// line per experiment.
pub fn index(root: &Path, name: &str, outcomes: &[IndexRow]) -> Result<()> {
    let mut md = format!("# `rlsp reproduce {name}`\n\n| experiment | paper | cells | seconds | report |\n|---|---|---|---|---|\n");
    let mut total = 0.0;
    for row in outcomes {
        total += row.seconds;
        let report = match &row.report {
            Some(r) => format!("[{r}]({r})"),
            None => "skipped".into(),
        };
        writeln!(
            md,
            "| {} | {} | {} | {:.2} | {report} |",
            row.name, row.section, row.cells, row.seconds
        )?;
    }
    writeln!(md, "\nTotal: {total:.2} s.")?;
    let path = root.join("README.md");
    rlsp_figures::atomic::write(&path, md)
}
