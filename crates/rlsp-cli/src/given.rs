//! Which flags the user typed, as opposed to clap's defaults, so that a
//! flag that does nothing for the chosen method is refused instead of
//! silently ignored.

use anyhow::{bail, Result};
use clap::parser::ValueSource;
use clap::ArgMatches;

/// The flags given on the command line for the chosen subcommand, by clap
/// id (the field name: `prior_std` for `--prior-std`).
#[derive(Clone, Debug, Default)]
pub struct Given(Vec<String>);

impl Given {
    /// Reads them from the parsed matches of the whole command line.
    pub fn from_matches(matches: &ArgMatches) -> Self {
        let Some((_, sub)) = matches.subcommand() else {
            return Self::default();
        };
        Self(
            sub.ids()
                .filter(|id| sub.value_source(id.as_str()) == Some(ValueSource::CommandLine))
                .map(|id| id.to_string())
                .collect(),
        )
    }

    /// Whether `id` was typed.
    pub fn has(&self, id: &str) -> bool {
        self.0.iter().any(|g| g == id)
    }

    /// Refuses the first of `ids` that was typed: "`--flag` {why}; drop it".
    pub fn refuse(&self, ids: &[&str], why: &str) -> Result<()> {
        if let Some(id) = ids.iter().find(|id| self.has(id)) {
            bail!("{} {why}; drop it", flag(id));
        }
        Ok(())
    }
}

/// The flag of a clap id: `prior_std` -> `--prior-std`.
pub fn flag(id: &str) -> String {
    format!("--{}", id.replace('_', "-"))
}

/// The flags only gradient ascent uses.
pub const ASCENT_ONLY: [&str; 3] = ["steps", "lr", "init"];

/// The flags only the sampler uses.
pub const SAMPLING_ONLY: [&str; 3] = ["samples", "burn_in", "step_size"];

/// The flags only the No-U-Turn sampler uses.
pub const NUTS_ONLY: [&str; 3] = ["draws", "tune", "chains"];

/// The flags only RLSP's inference uses (evaluate's other methods ignore
/// them).
pub const RLSP_ONLY: [&str; 18] = [
    "draws",
    "tune",
    "chains",
    "combine",
    "inference",
    "start",
    "horizon",
    "init",
    "seed",
    "steps",
    "lr",
    "prior",
    "prior_std",
    "temperature",
    "samples",
    "burn_in",
    "step_size",
    "seeds",
];
