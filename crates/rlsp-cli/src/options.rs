//! The flags as the library's options: values named by the library's
//! choices, defaults shown from the library, and the library's messages
//! about an option spelled as the flag a user types.

use crate::{parse, InferArgs};
use anyhow::Result;
use clap::builder::{PossibleValue, TypedValueParser};
use rlsp::options::{
    default_text, Choice, CombineKind, ConflictInference, HorizonOption, InferenceKind,
    RlspOptions, StartOption,
};
use rlsp::planning::MAX_HORIZON;
use rlsp::Opt;

/// The flag of an option: `--prior-std`; the few that are spelled
/// otherwise on the command line by their own names.
pub fn flag(opt: Opt) -> String {
    match opt {
        Opt::LearningRate => "--lr".into(),
        Opt::ThetaAlice => "--theta-file".into(),
        Opt::Reward => "--reward-file".into(),
        other => format!("--{}", other.name().replace('_', "-")),
    }
}

/// Makes the library write options as flags in every message.
pub fn install_spelling() {
    rlsp::option::set_spelling(rlsp::option::Spelling {
        option: flag,
        setting: |opt, value| format!("{} {value}", flag(opt)),
    });
}

/// The option a flag of `command` sets (its clap id), where the id is not
/// the option's name.
fn option_of(command: &str, id: &str) -> Option<Opt> {
    match (command, id) {
        ("infer", "method") => Some(Opt::Inference),
        // Its own choice, with its own default (below).
        ("conflicts", "method") => None,
        ("evaluate", "theta_file") => Some(Opt::ThetaAlice),
        (_, "reward_file") => Some(Opt::Reward),
        (_, "lr") => Some(Opt::LearningRate),
        (_, id) => Opt::from_name(id),
    }
}

/// The command line with the library's default appended to each flag's
/// help (`[default: 0.1]`), so that no default is written twice.
pub fn with_defaults(mut cmd: clap::Command) -> clap::Command {
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    for name in names {
        cmd = cmd.mut_subcommand(&name, |mut sub| {
            let ids: Vec<String> = sub
                .get_arguments()
                .map(|a| a.get_id().to_string())
                .collect();
            for id in ids {
                let text = match (name.as_str(), id.as_str()) {
                    ("conflicts", "method") => {
                        Some(ConflictInference::default().name().to_string())
                    }
                    ("ask", "inference") => Some(rlsp::options::ASK_INFERENCE.name().to_string()),
                    _ => option_of(&name, &id).and_then(default_text),
                };
                let Some(text) = text else {
                    continue;
                };
                sub = sub.mut_arg(&id, |arg| {
                    if !arg.get_default_values().is_empty() {
                        return arg;
                    }
                    let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                    arg.help(format!("{help} [default: {text}]"))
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
    let count = |flag: &str, v: &Option<String>, max: usize| {
        v.as_deref().map(|t| parse::count(flag, t, max)).transpose()
    };
    let number =
        |flag: &str, v: &Option<String>| v.as_deref().map(|t| parse::finite(flag, t)).transpose();
    let horizon = match args.horizon.as_deref().map(str::trim) {
        None => None,
        Some("auto") => Some(HorizonOption::Auto),
        Some(t) => Some(HorizonOption::Actions(parse::count(
            "--horizon",
            t,
            MAX_HORIZON,
        )?)),
    };
    // --seeds runs once per seed: each run sets the seed, so the rules
    // for the seed apply to it.
    let seed = match (&args.seed, &args.seeds) {
        (Some(s), _) => Some(parse::count("--seed", s, u64::MAX as usize)? as u64),
        (None, Some(_)) => Some(0),
        (None, None) => None,
    };
    Ok(RlspOptions {
        inference,
        start: args.start.map(StartOption::Named),
        horizon,
        temperature: args
            .temperature
            .as_deref()
            .map(|t| parse::positive("--temperature", t))
            .transpose()?,
        prior: args.prior,
        prior_std: number("--prior-std", &args.prior_std)?,
        combine,
        learning_rate: number("--lr", &args.lr)?,
        steps: count("--steps", &args.steps, usize::MAX)?,
        tolerance: number("--tolerance", &args.tolerance)?,
        init: args.init,
        seed,
        samples: count("--samples", &args.samples, usize::MAX)?,
        burn_in: count("--burn-in", &args.burn_in, usize::MAX)?,
        step_size: number("--step-size", &args.step_size)?,
        draws: count("--draws", &args.draws, usize::MAX)?,
        tune: count("--tune", &args.tune, usize::MAX)?,
        chains: count("--chains", &args.chains, usize::MAX)?,
        risk: None,
        task_prior: args.task_prior,
        task_prior_std: number("--task-prior-std", &args.task_prior_std)?,
    })
}

/// A library error about the seed, said of `--seeds` when that is what was
/// typed (each of its runs sets the seed).
pub fn seeds_error(e: rlsp::RlspError, args: &InferArgs) -> anyhow::Error {
    match &e {
        rlsp::RlspError::BadOption {
            option: Opt::Seed, ..
        } if args.seeds.is_some() => {
            anyhow::anyhow!("{}", e.to_string().replacen("--seed ", "--seeds ", 1))
        }
        _ => e.into(),
    }
}
