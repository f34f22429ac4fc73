//! `rlsp`: the command-line front end of the rlsp library.

mod args;
mod cli;
mod commands;
mod options;
mod parse;
mod progress;
mod usage;

#[global_allocator]
static ALLOCATOR: rlsp::heap::Counting = rlsp::heap::Counting;

pub use args::*;
use clap::{CommandFactory, FromArgMatches};
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    // Die quietly on a closed pipe (`rlsp table1 | head`) like other Unix
    // tools, instead of panicking inside println!.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any other
    // thread exists has no preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let parsed = options::from_schema(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    match parsed {
        Ok(cli) => {
            let budget = rlsp::memory::set_max_memory(cli.memory.max_memory)
                .map_err(|e| anyhow::anyhow!("--max-memory: {e}"));
            let quiet = cli.quiet;
            exit_code(budget.and_then(|()| progress::with_bar(quiet, || run(cli.command, quiet))))
        }
        Err(err) => usage::report(&err),
    }
}

/// Runs one subcommand with its parsed flags.
fn run(command: Command, quiet: bool) -> anyhow::Result<()> {
    match command {
        Command::Problems { json } => commands::problems(json),
        Command::Show {
            problem,
            toml,
            json,
        } => commands::show(&problem, toml, json),
        Command::Check { problem, json } => commands::check(&problem, json),
        Command::Table1 { methods, json } => commands::table1(methods.as_deref(), json),
        Command::Reproduce(args) => rlsp_lab::cli::run_reproduce(&args, quiet),
        Command::Bench(args) => rlsp_lab::cli::run_bench(&args),
        inference => run_inference(inference),
    }
}

/// The commands that compute on Alice's posterior: gradient, infer,
/// explain, evaluate and conflicts.
fn run_inference(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Gradient {
            problem,
            theta,
            reward_file,
            start,
            horizon,
            temperature,
            algorithm,
            json,
        } => commands::gradient(
            &problem,
            commands::Given {
                theta: theta.as_deref(),
                reward_file: reward_file.as_deref(),
            },
            start,
            horizon.as_deref(),
            temperature.as_deref(),
            algorithm.unwrap_or(crate::AlgorithmArg::Adjoint),
            json,
        ),
        Command::Infer {
            problem,
            method,
            args,
            combine,
            answer_log,
            json,
        } => commands::infer(
            &problem,
            method,
            &args,
            (combine, answer_log.as_deref()),
            json,
        ),
        Command::Explain {
            problem,
            flags,
            args,
            json,
        } => commands::explain(&problem, &flags, &args, json),
        Command::Evaluate {
            problem,
            method,
            theta,
            theta_file,
            reward_file,
            combine,
            weight,
            inference,
            robot_temperature,
            robot_horizon,
            living_reward,
            impact,
            args,
            rollout_seed,
            risk,
            answer_log,
            json,
        } => commands::evaluate(
            &problem,
            commands::EvaluateArgs {
                method,
                theta: theta.as_deref(),
                theta_file: theta_file.as_deref(),
                reward_file: reward_file.as_deref(),
                combine,
                weight: weight.as_deref(),
                inference,
                robot_temperature: robot_temperature.as_deref(),
                rollout_seed: rollout_seed.as_deref(),
                robot_horizon: robot_horizon.as_deref(),
                living_reward: living_reward.as_deref(),
                impact: &impact,
                risk: risk.as_deref(),
                answer_log: answer_log.as_deref(),
            },
            &args,
            json,
        ),
        Command::Ask {
            problem,
            flags,
            args,
            json,
        } => commands::ask(
            &problem,
            commands::AskArgs {
                queries: flags.queries.as_deref(),
                acquisition: flags.acquisition,
                questions: flags.questions,
                candidates: flags.candidates.as_deref(),
                answers: flags.answers.unwrap_or(commands::AnswersArg::Simulated),
                risk: flags.risk.as_deref(),
                inference: flags.inference,
                serve: commands::ServeFlags {
                    host: flags.host.as_deref(),
                    port: flags.port.as_deref(),
                    log: flags.log.as_deref(),
                    resume: flags.resume,
                    sessions: flags.sessions.as_deref(),
                },
            },
            &args,
            json,
        ),
        Command::Conflicts {
            problem,
            method,
            confidence,
            args,
            out,
            json,
        } => commands::conflicts(
            &problem,
            method,
            confidence.as_deref(),
            &args,
            (json, out.as_deref()),
        ),
        _ => unreachable!("run dispatches every other command"),
    }
}

/// Exit status 2 with the whole cause chain on one line, so scripts see
/// why in a single stderr line.
fn exit_code(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let causes: Vec<String> = err.chain().map(options::message).collect();
            eprintln!("error: {}", causes.join(": "));
            ExitCode::from(2)
        }
    }
}
