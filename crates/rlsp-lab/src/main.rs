//! `rlsp-lab`: the lab's commands on their own (`reproduce`, `bench`): the
//! same code `rlsp reproduce` and `rlsp bench` run, without the command
//! line's progress bars and memory budget flag (what the lab's tests
//! drive).

use clap::{Parser, Subcommand};
use rlsp_lab::cli::{run_bench, run_reproduce, BenchArgs, ReproduceArgs};
use std::process::ExitCode;

#[global_allocator]
static ALLOCATOR: rlsp::heap::Counting = rlsp::heap::Counting;

/// The rlsp lab: reproduce the paper's experiments, run the benchmarks.
#[derive(Parser, Debug)]
#[command(name = "rlsp-lab", version, about, long_about = None)]
struct Lab {
    #[command(subcommand)]
    command: Command,
    /// No summary lines.
    #[arg(long, global = true)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one of the paper's experiments (or all) and write its CSV,
    /// figures and report under DIR/<experiment>/.
    Reproduce(ReproduceArgs),
    /// Time the kernels: the gradient's table, or a subcommand's.
    Bench(BenchArgs),
}

fn main() -> ExitCode {
    let lab = Lab::parse();
    let result = match &lab.command {
        Command::Reproduce(args) => run_reproduce(args, lab.quiet),
        Command::Bench(args) => run_bench(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // A library error's options as the flags a user types.
            let causes: Vec<String> = err
                .chain()
                .map(|c| {
                    let flags = &rlsp::options::schema::FLAGS;
                    if let Some(e) = c.downcast_ref::<rlsp::RlspError>() {
                        e.render(flags)
                    } else if let Some(e) = c.downcast_ref::<rlsp::CoreError>() {
                        e.render(flags)
                    } else {
                        c.to_string()
                    }
                })
                .collect();
            eprintln!("error: {}", causes.join(": "));
            ExitCode::from(2)
        }
    }
}
