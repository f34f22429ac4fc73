//! The flags as the library's options: values named by the library's
//! choices, defaults shown from the library, and the library's messages
//! about an option spelled as the flag a user types.

use crate::InferArgs;
use anyhow::Result;
use clap::builder::{PossibleValue, TypedValueParser};
use rlsp::options::schema::{self, Command};
use rlsp::options::{Choice, CombineKind, HorizonOption, InferenceKind, RlspOptions, StartOption};
use rlsp::Opt;

pub use rlsp::options::schema::FLAGS;

/// A library message (a warning) with its options written as flags.
pub fn spell(text: &str) -> String {
    FLAGS.respell(text)
}

/// An error's message as the command line shows it: a library error's
/// options written as flags (the core's too, where a cause is one), any
/// other error as it is.
pub fn message(err: &(dyn std::error::Error + 'static)) -> String {
    if let Some(e) = err.downcast_ref::<rlsp::RlspError>() {
        e.render(&FLAGS)
    } else if let Some(e) = err.downcast_ref::<rlsp::CoreError>() {
        e.render(&FLAGS)
    } else {
        err.to_string()
    }
}

/// The option a flag of `command` sets (its clap id), where the id is not
/// the option's name.
pub fn option_of(command: &str, id: &str) -> Option<Opt> {
    match (command, id) {
        ("infer" | "conflicts", "method") => Some(Opt::Inference),
        ("evaluate", "theta_file") => Some(Opt::ThetaAlice),
        (_, "reward_file") => Some(Opt::Reward),
        (_, "lr") => Some(Opt::LearningRate),
        (_, id) => Opt::from_name(id),
    }
}

/// The flags of the computing commands that are the command line's own,
/// not the library's options: where the problem comes from, how the
/// result is shown, and `--seeds` (one run per seed, then the spread).
#[cfg(test)]
pub const OWN_FLAGS: [&str; 7] = [
    "problem",
    "problem_file",
    "json",
    "out",
    "quiet",
    "seeds",
    "help",
];

/// The command line with each option flag's help and value name from the
/// library's declaration ([`rlsp::options::schema`]) and its default
/// appended once (`[default: 0.1]`).
pub fn from_schema(mut cmd: clap::Command) -> clap::Command {
    let global = Command::Infer;
    cmd = cmd.mut_arg("max_memory", |arg| {
        arg.help(global.help(Opt::MaxMemory))
            .value_name(schema::declaration(Opt::MaxMemory).value_name)
    });
    for command in Command::ALL {
        cmd = cmd.mut_subcommand(command.name(), |mut sub| {
            let ids: Vec<String> = sub
                .get_arguments()
                .map(|a| a.get_id().to_string())
                .collect();
            for id in ids {
                let Some(opt) = option_of(command.name(), &id) else {
                    continue;
                };
                sub = sub.mut_arg(&id, |arg| {
                    let arg = arg.help(command.help(opt));
                    match arg.get_action().takes_values() {
                        true => arg.value_name(command.value_name(opt)),
                        false => arg,
                    }
                });
            }
            sub
        });
    }
    cmd
}

/// A clap value parser for a library choice: its names (and aliases) are
/// the accepted values, listed in `--help`.
pub fn choice<T: Choice + Send + Sync + Clone>() -> ChoiceParser<T> {
    ChoiceParser(std::marker::PhantomData)
}

/// See [`choice`].
#[derive(Clone)]
pub struct ChoiceParser<T>(std::marker::PhantomData<T>);

impl<T: Choice + Send + Sync + Clone> TypedValueParser for ChoiceParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        T::parse(&text).map_err(|_| {
            let mut err = clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd);
            use clap::error::{ContextKind, ContextValue};
            if let Some(arg) = arg {
                err.insert(
                    ContextKind::InvalidArg,
                    ContextValue::String(arg.to_string()),
                );
            }
            err.insert(
                ContextKind::InvalidValue,
                ContextValue::String(text.into_owned()),
            );
            err.insert(
                ContextKind::ValidValue,
                ContextValue::Strings(T::VALUES.iter().map(|(n, _)| n.to_string()).collect()),
            );
            err
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(T::VALUES.iter().map(|&(name, value)| {
            let aliases = T::ALIASES.iter().filter(move |(_, v)| *v == value);
            PossibleValue::new(name).aliases(aliases.map(|(a, _)| *a))
        })))
    }
}

/// RLSP's options from the shared inference flags, the inference and
/// combination as given.
pub fn rlsp_options(
    args: &InferArgs,
    inference: Option<InferenceKind>,
    combine: Option<CombineKind>,
) -> Result<RlspOptions> {
    let count = |opt: Opt, v: &Option<String>| {
        v.as_deref()
            .map(|t| schema::parse_count(opt, t))
            .transpose()
    };
    let number = |opt: Opt, v: &Option<String>| {
        v.as_deref()
            .map(|t| schema::parse_number(opt, t))
            .transpose()
    };
    let horizon = match args.horizon.as_deref().map(str::trim) {
        None => None,
        Some("auto") => Some(HorizonOption::Auto),
        Some(t) => Some(HorizonOption::Actions(schema::parse_count(
            Opt::Horizon,
            t,
        )?)),
    };
    // --seeds runs once per seed: each run sets the seed, so the rules
    // for the seed apply to it.
    let seed = match (&args.seed, &args.seeds) {
        (Some(s), _) => Some(schema::parse_count(Opt::Seed, s)? as u64),
        (None, Some(_)) => Some(0),
        (None, None) => None,
    };
    Ok(RlspOptions {
        inference,
        start: args.start.map(StartOption::Named),
        horizon,
        temperature: number(Opt::Temperature, &args.temperature)?,
        prior: args.prior,
        prior_std: number(Opt::PriorStd, &args.prior_std)?,
        combine,
        learning_rate: number(Opt::LearningRate, &args.lr)?,
        steps: count(Opt::Steps, &args.steps)?,
        tolerance: number(Opt::Tolerance, &args.tolerance)?,
        init: args.init,
        seed,
        samples: count(Opt::Samples, &args.samples)?,
        burn_in: count(Opt::BurnIn, &args.burn_in)?,
        step_size: number(Opt::StepSize, &args.step_size)?,
        draws: count(Opt::Draws, &args.draws)?,
        tune: count(Opt::Tune, &args.tune)?,
        chains: count(Opt::Chains, &args.chains)?,
        risk: None,
        task_prior: args.task_prior,
        task_prior_std: number(Opt::TaskPriorStd, &args.task_prior_std)?,
        answer_log: None,
    })
}

/// A library error about the seed, said of `--seeds` when that is what was
/// typed (each of its runs sets the seed).
pub fn seeds_error(e: rlsp::RlspError, args: &InferArgs) -> anyhow::Error {
    match e.option() {
        Some(Opt::Seed) if args.seeds.is_some() => {
            anyhow::anyhow!("{}", e.render(&FLAGS).replacen("--seed ", "--seeds ", 1))
        }
        _ => e.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// Each computing subcommand takes exactly the options the library
    /// declares for it, each with the declaration's help and value name
    /// and its default stated once, besides the command line's own flags.
    #[test]
    fn the_flags_are_the_declared_options() {
        let mut cli = from_schema(crate::cli::Cli::command());
        cli.build();
        for command in Command::ALL {
            let sub = cli
                .find_subcommand(command.name())
                .unwrap_or_else(|| panic!("no subcommand {}", command.name()));
            let mut taken = Vec::new();
            for arg in sub.get_arguments() {
                let id = arg.get_id().as_str();
                let Some(opt) = option_of(command.name(), id) else {
                    assert!(
                        OWN_FLAGS.contains(&id),
                        "{}: --{id} is not declared",
                        command.name()
                    );
                    continue;
                };
                let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                assert_eq!(help, command.help(opt), "{} {id}", command.name());
                assert!(help.matches("[default").count() <= 1, "{help}");
                // A switch's only default is clap's own "off".
                if !matches!(schema::declaration(opt).kind, schema::Kind::Switch) {
                    assert!(
                        arg.get_default_values().is_empty(),
                        "{id}: a default outside the library"
                    );
                }
                if arg.get_action().takes_values() {
                    let names: Vec<_> = arg.get_value_names().unwrap_or_default().to_vec();
                    assert_eq!(names, [command.value_name(opt)], "{id}");
                }
                taken.push(opt);
            }
            let mut declared = command.options();
            taken.sort();
            declared.sort();
            assert_eq!(taken, declared, "{}", command.name());
        }
    }
}
