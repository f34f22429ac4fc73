//! `rlsp reproduce`: runs the paper's experiments ([`crate::experiments`])
//! in parallel and writes, per experiment, a CSV of
//! every record, the figures as SVG and PNG, and a Markdown report.

mod csv;
mod figure2;
mod frame_task;
mod plots;
mod python;
mod queries;
mod report;
mod resume;

use crate::experiments::{self, Cell, Experiment, Record, Scale};
use anyhow::{bail, Context, Result};
use rlsp::Problem;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Settings of one `rlsp reproduce` invocation.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory; each experiment writes into `out/<name>/`.
    pub out: PathBuf,
    /// No summary lines (`--quiet`, which also keeps the command line's
    /// reporter, and so the progress bar, away).
    pub quiet: bool,
    /// Keep the cells a run cut short had finished (`--resume`).
    pub resume: bool,
    /// Test-only: exit after this many cells were computed and kept,
    /// as a killed run would (`--stop-after`).
    pub stop_after: Option<usize>,
    /// Worker threads (rayon's default: one per core).
    pub threads: Option<usize>,
    /// Published settings, or the test-only reduced grid.
    pub scale: Scale,
    /// The methods of the table1 experiment; `None` for the paper's four.
    pub methods: Option<Vec<rlsp::evaluation::Method>>,
}

/// What one experiment produced, for the summary and the index.
struct Outcome {
    experiment: Experiment,
    cells: usize,
    seconds: f64,
    report: PathBuf,
}

/// Runs `name` (an experiment or `all`).
pub fn run(name: &str, options: &Options) -> Result<()> {
    if python::EXPERIMENTS.iter().any(|(n, _, _)| *n == name) {
        if options.resume
            || options.methods.is_some()
            || options.threads.is_some()
            || options.stop_after.is_some()
            || options.scale != Scale::Published
        {
            bail!("`{name}` runs in Python; it takes --out and --quiet only");
        }
        python::run(name, &options.out.join(name), options.quiet)?;
        return Ok(());
    }
    if name == "frame-task" {
        if options.resume || options.methods.is_some() || options.stop_after.is_some() {
            bail!("`frame-task` takes --out, --quiet, --threads and --smoke only");
        }
        let pool = thread_pool(options)?;
        pool.install(|| frame_task::run(&options.out.join(name), options.scale, options.quiet))?;
        return Ok(());
    }
    if name == "queries" {
        if options.resume || options.methods.is_some() || options.stop_after.is_some() {
            bail!("`queries` takes --out, --quiet, --threads and --smoke only");
        }
        let pool = thread_pool(options)?;
        pool.install(|| queries::run(&options.out.join(name), options.scale, options.quiet))?;
        return Ok(());
    }
    // `paper` is the paper's seven experiments; `all` adds the questions,
    // frame-task and the Python package's.
    let chosen: Vec<Experiment> = if name == "all" || name == "paper" {
        Experiment::ALL.to_vec()
    } else {
        match Experiment::by_name(name) {
            Some(e) => vec![e],
            None => bail!(
                "unknown experiment `{name}`; valid: {}, queries, frame-task, {}, paper, all",
                Experiment::ALL.map(|e| e.name()).join(", "),
                python::EXPERIMENTS.map(|(n, _, _)| n).join(", ")
            ),
        }
    };
    let pool = thread_pool(options)?;
    rlsp_figures::register_fonts()?;
    let problems: HashMap<&'static str, Problem> = pool.install(|| {
        use rayon::prelude::*;
        rlsp::PROBLEM_NAMES
            .par_iter()
            .map(|&n| Ok((n, Problem::by_name(n)?)))
            .collect::<Result<_>>()
    })?;
    let mut outcomes = Vec::new();
    for experiment in chosen {
        let dir = options.out.join(experiment.name());
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("creating the output directory {}", dir.display()))?;
        let cells = match (experiment, &options.methods) {
            (Experiment::Table1, Some(methods)) => {
                experiments::table1_cells(methods, options.scale)
            }
            _ => experiments::cells(experiment, options.scale),
        };
        let start = Instant::now();
        let checkpoint = resume::Checkpoint::open(&dir, options.resume)?;
        let (records, resumed) =
            run_cells(experiment, &cells, &problems, &pool, options, &checkpoint)?;
        let seconds = start.elapsed().as_secs_f64();
        let report = write(
            experiment, &dir, &records, &problems, seconds, &pool, options,
        )?;
        checkpoint.clear()?;
        if !options.quiet {
            let kept = if resumed > 0 {
                format!(" ({resumed} kept from the earlier run)")
            } else {
                String::new()
            };
            eprintln!(
                "{:<14} {:>3} cells  {:>7.2} s  {}{kept}",
                experiment.name(),
                cells.len(),
                seconds,
                report.display()
            );
        }
        outcomes.push(Outcome {
            experiment,
            cells: cells.len(),
            seconds,
            report,
        });
    }
    let mut rows = outcomes_summary(&outcomes, &options.out);
    if name == "all" && options.stop_after.is_none() {
        rows.push(pool.install(|| {
            queries::run(&options.out.join("queries"), options.scale, options.quiet)
        })?);
        rows.push(pool.install(|| {
            frame_task::run(
                &options.out.join("frame-task"),
                options.scale,
                options.quiet,
            )
        })?);
    }
    // `all` also runs the experiments of the Python package (the smoke
    // scale and --resume are the library's experiments' alone).
    if name == "all" && options.scale == Scale::Published && options.stop_after.is_none() {
        for (n, _, _) in python::EXPERIMENTS {
            rows.push(python::run(n, &options.out.join(n), options.quiet)?);
        }
    }
    if rows.len() > 1 {
        report::index(&options.out, name, &rows)?;
    }
    Ok(())
}

/// The worker threads (`--threads`, else one per core).
fn thread_pool(options: &Options) -> Result<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        if n == 0 {
            bail!("--threads must be at least 1, got 0");
        }
        builder = builder.num_threads(n);
        // The questions experiment runs its sessions from threads of their
        // own, whose parallel work goes to the global pool: it gets the
        // same count where nothing has started it yet (else it keeps its
        // own, one per core).
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    builder.build().context("starting the worker threads")
}

fn outcomes_summary(outcomes: &[Outcome], root: &Path) -> Vec<report::IndexRow> {
    outcomes
        .iter()
        .map(|o| {
            let rel = o
                .report
                .strip_prefix(root)
                .unwrap_or(&o.report)
                .display()
                .to_string();
            report::IndexRow {
                name: o.experiment.name().into(),
                section: o.experiment.section().into(),
                cells: o.cells,
                seconds: o.seconds,
                report: Some(rel),
            }
        })
        .collect()
}

/// Runs the cells on the pool, longest first so both cores stay busy to the
/// end, and returns their records in cell order (so the output does not
/// depend on the thread count) with the number of cells taken from the
/// checkpoint instead of run. Each finished cell is kept there at once.
fn run_cells(
    experiment: Experiment,
    cells: &[Cell],
    problems: &HashMap<&'static str, Problem>,
    pool: &rayon::ThreadPool,
    options: &Options,
    checkpoint: &resume::Checkpoint,
) -> Result<(Vec<Record>, usize)> {
    // Drawn by the command line's reporter (a terminal, no --quiet), like
    // every other long task; the cells' own tasks run on the pool's
    // threads, where none is installed, and stay silent.
    let task =
        rlsp::progress::Task::start(&format!("{} cells", experiment.name()), cells.len() as u64);
    let kept: Vec<Option<Vec<Record>>> = cells
        .iter()
        .enumerate()
        .map(|(i, c)| checkpoint.load(i, c))
        .collect();
    let resumed = kept.iter().filter(|k| k.is_some()).count();
    task.advance(resumed as u64);
    let mut order: Vec<usize> = (0..cells.len()).filter(|&i| kept[i].is_none()).collect();
    let cost = |i: usize| cells[i].cost(&problems[cells[i].problem]);
    // Stable sort: equal costs keep cell order.
    order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)));
    let results: Mutex<Vec<Option<Result<Vec<Record>>>>> =
        Mutex::new(kept.into_iter().map(|k| k.map(Ok)).collect());
    let next = AtomicUsize::new(0);
    let computed = AtomicUsize::new(0);
    pool.scope(|scope| {
        for _ in 0..pool.current_num_threads() {
            scope.spawn(|_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let cell = &cells[i];
                let out = experiments::run_cell(cell, &problems[cell.problem])
                    .map_err(anyhow::Error::from)
                    .and_then(|records| {
                        checkpoint.save(i, cell, &records)?;
                        Ok(records)
                    });
                results.lock().expect("no worker panicked")[i] = Some(out);
                task.advance(1);
                let n = computed.fetch_add(1, Ordering::SeqCst) + 1;
                if options.stop_after == Some(n) {
                    // As if killed: no cleanup, no outputs.
                    std::process::exit(3);
                }
            });
        }
    });
    drop(task);
    let mut records = Vec::new();
    for (cell, result) in cells
        .iter()
        .zip(results.into_inner().expect("no worker panicked"))
    {
        let rows = result.expect("every cell ran").with_context(|| {
            format!(
                "{}: {} on {}",
                experiment.name(),
                cell.method.name(),
                cell.problem
            )
        })?;
        records.extend(rows);
    }
    Ok((records, resumed))
}

/// Writes the CSV, the figures and the report of one experiment; returns the
/// report's path.
fn write(
    experiment: Experiment,
    dir: &Path,
    records: &[Record],
    problems: &HashMap<&'static str, Problem>,
    seconds: f64,
    pool: &rayon::ThreadPool,
    options: &Options,
) -> Result<PathBuf> {
    let name = experiment.name();
    csv::write(&dir.join(format!("{name}.csv")), records, problems)?;
    let figures = if records.is_empty() {
        Vec::new()
    } else {
        match experiment {
            Experiment::Figure2 => vec![figure2::draw(dir, records, problems)?],
            _ => plots::draw(experiment, dir, records)?,
        }
    };
    let claims = experiments::claims::check(experiment, records);
    let path = dir.join("report.md");
    report::write(
        &path,
        &report::Context {
            experiment,
            records,
            problems,
            claims: &claims,
            figures: &figures,
            seconds,
            threads: pool.current_num_threads(),
            smoke: options.scale == Scale::Smoke,
        },
    )?;
    Ok(path)
}
