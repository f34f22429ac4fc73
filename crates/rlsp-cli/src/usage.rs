//! clap's usage errors as one line: what was wrong and what to do.
//!
//! clap prints five to seven lines (the error, a tip, the usage, a pointer
//! to `--help`), and some of its tips do not fit this program (`to pass
//! '--json' as a value, use '-- --json'` for a flag a command lacks). Scripts
//! read one stderr line, as for every other error of `rlsp`, so the error is
//! rebuilt here from clap's structured context.

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::CommandFactory;
use std::process::ExitCode;

/// Every string in one context entry of `err`.
fn strings(err: &clap::Error, kind: ContextKind) -> Vec<String> {
    match err.get(kind) {
        Some(ContextValue::String(s)) => vec![s.clone()],
        Some(ContextValue::Strings(v)) => v.clone(),
        Some(ContextValue::StyledStr(s)) => vec![s.to_string()],
        Some(ContextValue::StyledStrs(v)) => v.iter().map(ToString::to_string).collect(),
        _ => Vec::new(),
    }
}

/// The first string of one context entry, or "".
fn first(err: &clap::Error, kind: ContextKind) -> String {
    strings(err, kind).into_iter().next().unwrap_or_default()
}

/// `--lr <LR>` as `--lr`, `<PROBLEM>` as `PROBLEM`: the name a user types
/// or reads in the help, without clap's value placeholder.
fn bare(arg: &str) -> String {
    let name = arg.split_whitespace().next().unwrap_or(arg);
    name.trim_start_matches(['<', '['])
        .trim_end_matches(['>', ']'])
        .trim_end_matches("...")
        .to_string()
}

/// `flag` as the user typed it: one of its aliases (`infer --method` for
/// `--inference`) if the command line uses that one.
fn as_typed(sub: Option<&clap::Command>, flag: &str, args: &[String]) -> String {
    let Some(long) = flag.strip_prefix("--") else {
        return flag.to_string();
    };
    let aliases = sub
        .and_then(|s| s.get_arguments().find(|a| a.get_long() == Some(long)))
        .and_then(|a| a.get_all_aliases())
        .unwrap_or_default();
    aliases
        .into_iter()
        .map(|a| format!("--{a}"))
        .find(|a| {
            args.iter()
                .any(|x| x == a || x.starts_with(&format!("{a}=")))
        })
        .unwrap_or_else(|| flag.to_string())
}

/// The subcommand the command line names (the first argument that is one),
/// if any.
fn subcommand(args: &[String]) -> Option<clap::Command> {
    let cli = crate::Cli::command();
    args.iter()
        .skip(1)
        .find_map(|a| cli.find_subcommand(a).cloned())
}

/// `rlsp show`, or `rlsp` when no subcommand was recognised.
fn command_name(sub: Option<&clap::Command>) -> String {
    sub.map_or("rlsp".to_string(), |c| format!("rlsp {}", c.get_name()))
}

/// The visible long flags of a command, `--json, --toml, ...`.
fn flags(sub: &clap::Command) -> String {
    let mut out: Vec<String> = sub
        .get_arguments()
        .filter(|a| !a.is_hide_set())
        .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
        .collect();
    out.push("--help".into());
    out.join(", ")
}

/// The visible subcommands, `problems, show, ...`.
fn subcommands() -> String {
    crate::Cli::command()
        .get_subcommands()
        .filter(|c| !c.is_hide_set())
        .map(|c| c.get_name().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// clap's one-line usage, `rlsp infer [OPTIONS] [PROBLEM]`.
fn usage(err: &clap::Error) -> String {
    let text = first(err, ContextKind::Usage);
    text.lines()
        .map(|l| l.trim().trim_start_matches("Usage:").trim())
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string()
}

/// An unknown flag or an extra positional argument.
fn unknown_argument(err: &clap::Error, sub: Option<&clap::Command>) -> String {
    let arg = first(err, ContextKind::InvalidArg);
    let name = command_name(sub);
    if !arg.starts_with('-') {
        return format!(
            "unexpected extra argument `{arg}` to `{name}`; usage: {}",
            usage(err)
        );
    }
    let flag = arg.split('=').next().unwrap_or(&arg);
    let hint = did_you_mean(err, ContextKind::SuggestedArg);
    match sub {
        Some(s) => format!(
            "`{name}` has no flag `{flag}`{hint}; its flags: {}",
            flags(s)
        ),
        None => format!(
            "`rlsp` has no flag `{flag}`{hint}; give a command first ({})",
            subcommands()
        ),
    }
}

/// `(did you mean `x`?)` from one suggestion entry of `err`, or "".
fn did_you_mean(err: &clap::Error, kind: ContextKind) -> String {
    match strings(err, kind).first() {
        Some(s) => format!(" (did you mean `{}`?)", bare(s)),
        None => String::new(),
    }
}

/// A flag value that is missing, or not one the flag takes.
fn invalid_value(err: &clap::Error, sub: Option<&clap::Command>, args: &[String]) -> String {
    let arg = as_typed(sub, &bare(&first(err, ContextKind::InvalidArg)), args);
    let value = first(err, ContextKind::InvalidValue);
    let valid = strings(err, ContextKind::ValidValue);
    let help = format!("see `{} --help`", command_name(sub));
    let hint = did_you_mean(err, ContextKind::SuggestedValue);
    match (value.is_empty(), valid.is_empty()) {
        (true, true) => format!("{arg} needs a value; {help}"),
        (true, false) => format!("{arg} needs a value: one of {}; {help}", valid.join(", ")),
        (false, true) => format!("{arg} does not take `{value}`{hint}; {help}"),
        (false, false) => format!(
            "{arg} does not take `{value}`{hint}; give one of: {}",
            valid.join(", ")
        ),
    }
}

/// Required arguments that were not given.
fn missing_argument(err: &clap::Error, sub: Option<&clap::Command>) -> String {
    let missing: Vec<String> = strings(err, ContextKind::InvalidArg)
        .iter()
        .map(|a| bare(a))
        .collect();
    let what = if missing.iter().any(|m| m == "PROBLEM") {
        " (a built-in name from `rlsp problems`, or a .toml problem file; or --problem-file PATH)"
    } else {
        ""
    };
    format!(
        "`{}` needs {}{what}; usage: {}",
        command_name(sub),
        missing.join(" and "),
        usage(err)
    )
}

/// Two flags that exclude each other, or one flag given twice.
fn conflict(err: &clap::Error) -> String {
    let arg = bare(&first(err, ContextKind::InvalidArg));
    let prior: Vec<String> = strings(err, ContextKind::PriorArg)
        .iter()
        .map(|a| bare(a))
        .collect();
    if prior == [arg.clone()] {
        format!("{arg} is given twice; give it once")
    } else {
        format!(
            "{arg} cannot be used with {}; give one of them",
            prior.join(", ")
        )
    }
}

/// The one-line message for a usage error; `args` is the command line.
pub fn one_line(err: &clap::Error, args: &[String]) -> String {
    let sub = subcommand(args);
    match err.kind() {
        ErrorKind::InvalidSubcommand => format!(
            "unknown command `{}`{}; commands: {}",
            first(err, ContextKind::InvalidSubcommand),
            did_you_mean(err, ContextKind::SuggestedSubcommand),
            subcommands()
        ),
        ErrorKind::UnknownArgument => unknown_argument(err, sub.as_ref()),
        ErrorKind::InvalidValue => invalid_value(err, sub.as_ref(), args),
        ErrorKind::MissingRequiredArgument => missing_argument(err, sub.as_ref()),
        ErrorKind::ArgumentConflict => conflict(err),
        ErrorKind::MissingSubcommand | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            format!(
                "`{}` needs a command: {}; see `rlsp --help`",
                command_name(sub.as_ref()),
                subcommands()
            )
        }
        _ => {
            // Kinds this program's flags do not produce (value counts,
            // invalid UTF-8, ...): clap's own first line, which says what
            // was wrong, with the pointer to the help.
            let text = err.render().to_string();
            let line = text
                .lines()
                .map(str::trim)
                .find(|l| !l.is_empty())
                .unwrap_or("invalid arguments");
            format!(
                "{}; see `{} --help`",
                line.trim_start_matches("error:").trim(),
                command_name(sub.as_ref())
            )
        }
    }
}

/// `--help` and `--version` as clap prints them (exit 0); every usage
/// error as one line on stderr with exit status 2, like the other errors.
pub fn report(err: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
    ) {
        // A closed stdout (`rlsp --help | head -0`) is not worth reporting.
        let _ = err.print();
        return ExitCode::SUCCESS;
    }
    let args: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    eprintln!("error: {}", one_line(err, &args));
    ExitCode::from(2)
}
