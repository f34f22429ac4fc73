//! The lab's two commands, `reproduce` and `bench`, as clap arguments: the
//! `rlsp` command line flattens these into its own grammar, and the
//! `rlsp-lab` binary parses them alone, so both run the same thing.

use crate::experiments::Scale;
use crate::{bench, reproduce};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `reproduce`'s arguments.
#[derive(Args, Debug, Clone)]
pub struct ReproduceArgs {
    /// table1, figure2, uniform-prior, horizon, sampling, combination,
    /// horizon-choice, queries (asking Alice, and the cautious robot),
    /// minigrid or nonlinear (these two through the Python package,
    /// skipped without it); paper (the paper's seven, table1 to
    /// horizon-choice) or all.
    pub experiment: String,
    /// Output directory.
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// The methods of the table1 experiment, comma-separated, any of
    /// spec,deviation,reachability,aup,rlsp [default: the paper's four].
    #[arg(long, value_name = "M1,M2,..")]
    pub methods: Option<String>,
    /// Keep the experiments' CSV files already written in --out (by a
    /// run that was cut short) and run only the cells missing there.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    pub threads: Option<String>,
    /// Test-only: every cell, but one gradient step each (not results).
    #[arg(long, hide = true)]
    pub smoke: bool,
    /// Test-only: exit (code 3) once this many cells were computed and
    /// kept, as a killed run would.
    #[arg(long, hide = true, value_name = "N")]
    pub stop_after: Option<usize>,
}

/// The most worker threads `--threads` takes.
const MAX_THREADS: usize = 1024;

/// `reproduce`: `--threads` and `--methods` checked before any experiment
/// starts; `quiet` is the front end's `--quiet`.
///
/// # Errors
/// A bad flag, or what the experiment reports.
pub fn run_reproduce(args: &ReproduceArgs, quiet: bool) -> Result<()> {
    let threads = args.threads.as_deref().map(threads).transpose()?;
    if args.methods.is_some() && !matches!(args.experiment.as_str(), "table1" | "paper" | "all") {
        bail!("--methods applies to the table1 experiment (or paper, or all) only; drop it");
    }
    let methods = args
        .methods
        .as_deref()
        .map(|m| rlsp::table1::methods_listed(m).map_err(anyhow::Error::from))
        .transpose()?;
    reproduce::run(
        &args.experiment,
        &reproduce::Options {
            out: args.out.clone(),
            quiet,
            resume: args.resume,
            stop_after: args.stop_after,
            threads,
            methods,
            scale: if args.smoke {
                Scale::Smoke
            } else {
                Scale::Published
            },
        },
    )
}

/// `--threads N`: a whole number up to [`MAX_THREADS`].
fn threads(text: &str) -> Result<usize> {
    let t = text.trim();
    if t.is_empty() {
        bail!("--threads is empty; give a whole number");
    }
    if t.starts_with('-') {
        bail!("--threads must be a non-negative whole number, got `{text}`");
    }
    let value: usize = t
        .parse()
        .ok()
        .with_context(|| format!("--threads expects a whole number, got `{text}`"))?;
    if value > MAX_THREADS {
        bail!("--threads must be at most {MAX_THREADS}, got {value}");
    }
    Ok(value)
}

/// `bench`'s arguments: a subcommand, or none for the gradient's table.
/// The flags `--samplers`, `--queries`, `--joint` and `--scaling` are the
/// older spellings of the subcommands, kept working.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// What to measure (without one, the gradient's table).
    #[command(subcommand)]
    pub what: Option<Bench>,
    /// Small cases only (seconds instead of about a minute).
    #[arg(long)]
    pub quick: bool,
    /// Skip the paper's DP (slow on large F).
    #[arg(long)]
    pub no_dp: bool,
    /// Older spelling of `bench samplers`.
    #[arg(long, hide = true, conflicts_with_all = ["quick", "no_dp"])]
    pub samplers: bool,
    /// Older spelling of `bench queries`.
    #[arg(long, hide = true, conflicts_with_all = ["quick", "no_dp", "samplers"])]
    pub queries: bool,
    /// Older spelling of `bench joint`.
    #[arg(long, hide = true, conflicts_with_all = ["quick", "no_dp", "samplers", "queries"])]
    pub joint: bool,
    /// Older spelling of `bench scaling`.
    #[arg(long, hide = true, conflicts_with_all = ["quick", "no_dp", "samplers", "queries", "joint"])]
    pub scaling: bool,
    /// With --scaling: write scaling.svg and scaling.png here.
    #[arg(long, hide = true, value_name = "DIR", requires = "scaling")]
    pub out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long, global = true)]
    pub json: bool,
}

/// What `bench` measures.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum Bench {
    /// One gradient (adjoint and the paper's DP) on the paper's problems
    /// and the scalable families; peak heap and memory bandwidth.
    Gradient {
        /// Small cases only (seconds instead of about a minute).
        #[arg(long)]
        quick: bool,
        /// Skip the paper's DP (slow on large F).
        #[arg(long)]
        no_dp: bool,
    },
    /// NUTS against the random-walk chain (steps 0.05, 0.1, 0.2), smallest
    /// bulk ESS per second, on room/grid-8-2-onehot and apples/default.
    Samplers,
    /// Choosing the next question to Alice on apples/default (50 candidate
    /// comparisons, 1,000 posterior draws), each acquisition rule side by
    /// side.
    Queries,
    /// One joint gradient over K = 1, 2, 4, 8, 16 observations (copies of
    /// room/default and train/default) against K single gradients, side by
    /// side.
    Joint,
    /// The cost model measured: each kernel (gradient, planning, the
    /// penalties, NUTS) timed while |S|, H, |A| or F grows, with the
    /// fitted log-log slopes against the stated complexity.
    Scaling {
        /// Write scaling.svg and scaling.png here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

impl BenchArgs {
    /// The measurement asked for, by subcommand or by an older flag.
    ///
    /// # Errors
    /// An older flag given with a subcommand (`--json` goes anywhere).
    pub fn chosen(&self) -> Result<Bench> {
        if let Some(what) = &self.what {
            let older = [
                (self.quick, "--quick"),
                (self.no_dp, "--no-dp"),
                (self.samplers, "--samplers"),
                (self.queries, "--queries"),
                (self.joint, "--joint"),
                (self.scaling, "--scaling"),
                (self.out.is_some(), "--out"),
            ];
            if let Some((_, flag)) = older.iter().find(|(given, _)| *given) {
                bail!("{flag} goes without a subcommand, or after the one it belongs to (`rlsp bench gradient --quick`, `rlsp bench scaling --out DIR`)");
            }
            return Ok(what.clone());
        }
        Ok(match self {
            Self { samplers: true, .. } => Bench::Samplers,
            Self { queries: true, .. } => Bench::Queries,
            Self { joint: true, .. } => Bench::Joint,
            Self { scaling: true, .. } => Bench::Scaling {
                out: self.out.clone(),
            },
            _ => Bench::Gradient {
                quick: self.quick,
                no_dp: self.no_dp,
            },
        })
    }
}

/// `bench`.
///
/// # Errors
/// What the measurement reports.
pub fn run_bench(args: &BenchArgs) -> Result<()> {
    let json = args.json;
    match args.chosen()? {
        Bench::Gradient { quick, no_dp } => bench::bench(quick, !no_dp, json),
        Bench::Samplers => bench::bench_samplers(json),
        Bench::Queries => bench::bench_queries(json),
        Bench::Joint => bench::bench_joint(json),
        Bench::Scaling { out } => bench::bench_scaling(out.as_deref(), json),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Lab {
        #[command(flatten)]
        bench: BenchArgs,
    }

    fn chosen(args: &[&str]) -> Bench {
        let all: Vec<&str> = std::iter::once("bench")
            .chain(args.iter().copied())
            .collect();
        Lab::try_parse_from(all).unwrap().bench.chosen().unwrap()
    }

    #[test]
    fn every_older_flag_chooses_its_subcommand() {
        let out = Some(PathBuf::from("d"));
        for (old, new, expected) in [
            (vec!["--samplers"], vec!["samplers"], Bench::Samplers),
            (vec!["--queries"], vec!["queries"], Bench::Queries),
            (vec!["--joint"], vec!["joint"], Bench::Joint),
            (
                vec!["--scaling", "--out", "d"],
                vec!["scaling", "--out", "d"],
                Bench::Scaling { out },
            ),
            (
                vec!["--quick", "--no-dp"],
                vec!["gradient", "--quick", "--no-dp"],
                Bench::Gradient {
                    quick: true,
                    no_dp: true,
                },
            ),
            (
                vec![],
                vec!["gradient"],
                Bench::Gradient {
                    quick: false,
                    no_dp: false,
                },
            ),
        ] {
            assert_eq!(chosen(&old), expected, "{old:?}");
            assert_eq!(chosen(&new), expected, "{new:?}");
        }
        let refused = |args: &[&str]| {
            let all: Vec<&str> = std::iter::once("bench")
                .chain(args.iter().copied())
                .collect();
            Lab::try_parse_from(all).map_or(true, |lab| lab.bench.chosen().is_err())
        };
        assert!(refused(&["--scaling", "--joint"]));
        assert!(refused(&["--out", "d"]), "--out belongs to --scaling");
        assert!(refused(&["samplers", "--quick"]));
        assert!(refused(&["--quick", "samplers"]));
        // --json goes before the subcommand or after it.
        for args in [
            &["--json", "scaling"][..],
            &["scaling", "--json"],
            &["--json"],
        ] {
            assert!(!refused(args), "{args:?}");
        }
        assert_eq!(chosen(&["--json", "joint"]), Bench::Joint);
    }
}
