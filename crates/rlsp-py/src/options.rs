//! Keyword arguments as the library's options (`rlsp::options`): every
//! argument `None` unless given, the library's defaults and rules applied
//! by its `resolve`, and its messages about an option spelled as the
//! keyword a Python user types.

use crate::convert::{count, count_opt, lib_error, real, vector, Given, Whole};
use pyo3::prelude::*;
use rlsp::options::{
    Choice, CombineKind, HorizonOption, InferenceKind, InitKind, RlspOptions, StartKind,
    StartOption,
};
use rlsp::Opt;

/// The package's spelling of options in the library's messages, as the
/// keyword arguments a Python user types: `prior_std=`, `method="spec"`.
pub const KEYWORDS: rlsp::option::Spelling = rlsp::option::Spelling {
    option: |opt| match opt {
        Opt::MaxMemory => "max_memory= (or rlsp.set_max_memory)".to_string(),
        other => format!("{}=", other.name()),
    },
    setting: |opt, value| format!("{}=\"{value}\"", opt.name()),
};

/// Library warnings with their options written as keywords.
pub fn spelled(warnings: Vec<String>) -> Vec<String> {
    warnings.iter().map(|w| KEYWORDS.respell(w)).collect()
}

/// A choice given by name (`None` when not given).
pub fn choice<T: Choice>(name: Option<&str>) -> PyResult<Option<T>> {
    name.map(|n| T::parse(n).map_err(lib_error)).transpose()
}

/// `start=`: None (the problem's own), "known", "uniform" or a distribution.
pub fn start(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<StartOption>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = obj.extract::<String>() {
        return Ok(Some(StartOption::Named(
            StartKind::parse(&text).map_err(lib_error)?,
        )));
    }
    Ok(Some(StartOption::Distribution(vector("start", obj)?)))
}

/// `horizon=`: None (the problem's own), a number of actions or "auto".
pub fn horizon(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<HorizonOption>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = obj.extract::<String>() {
        return match text.trim() {
            "auto" => Ok(Some(HorizonOption::Auto)),
            other => Err(crate::convert::bad_value(
                "horizon",
                "a number of actions or \"auto\"",
                format!("\"{other}\""),
            )),
        };
    }
    match obj.extract::<Whole>()? {
        Whole::Other(text) => Err(crate::convert::bad_value(
            "horizon",
            "a number of actions (int) or \"auto\"",
            text,
        )),
        h => Ok(Some(HorizonOption::Actions(count("horizon", h)?))),
    }
}

/// The posterior's keyword arguments, as given.
#[derive(Default)]
pub struct PosteriorArgs<'a, 'py> {
    /// `start=`.
    pub start: Option<&'a Bound<'py, PyAny>>,
    /// `horizon=`.
    pub horizon: Option<&'a Bound<'py, PyAny>>,
    /// `temperature=`.
    pub temperature: Option<Given<f64>>,
    /// `prior=`.
    pub prior: Option<&'a str>,
    /// `prior_std=`.
    pub prior_std: Option<Given<f64>>,
    /// `combine=`.
    pub combine: Option<&'a str>,
}

/// The inference's keyword arguments, as given.
#[derive(Default)]
pub struct InferenceArgs<'a> {
    /// `inference=`.
    pub inference: Option<&'a str>,
    /// `learning_rate=`.
    pub learning_rate: Option<Given<f64>>,
    /// `steps=`.
    pub steps: Option<Whole>,
    /// `tolerance=`.
    pub tolerance: Option<Given<f64>>,
    /// `init=`.
    pub init: Option<&'a str>,
    /// `seed=`.
    pub seed: Option<Whole>,
    /// `samples=`.
    pub samples: Option<Whole>,
    /// `burn_in=`.
    pub burn_in: Option<Whole>,
    /// `step_size=`.
    pub step_size: Option<Given<f64>>,
    /// `draws=`.
    pub draws: Option<Whole>,
    /// `tune=`.
    pub tune: Option<Whole>,
    /// `chains=`.
    pub chains: Option<Whole>,
}

impl PosteriorArgs<'_, '_> {
    /// RLSP's options from these and `inference`'s arguments.
    pub fn options(&self, inf: &InferenceArgs<'_>) -> PyResult<RlspOptions> {
        inf.apply(RlspOptions {
            start: start(self.start)?,
            horizon: horizon(self.horizon)?,
            temperature: real("temperature", self.temperature.clone())?,
            prior: choice(self.prior)?,
            prior_std: real("prior_std", self.prior_std.clone())?,
            combine: choice::<CombineKind>(self.combine)?,
            ..RlspOptions::default()
        })
    }
}

impl InferenceArgs<'_> {
    /// `base` with these arguments' inference settings.
    pub fn apply(&self, base: RlspOptions) -> PyResult<RlspOptions> {
        let inf = self;
        Ok(RlspOptions {
            inference: choice::<InferenceKind>(inf.inference)?,
            learning_rate: real("learning_rate", inf.learning_rate.clone())?,
            steps: count_opt("steps", inf.steps.as_ref())?,
            tolerance: real("tolerance", inf.tolerance.clone())?,
            init: choice::<InitKind>(inf.init)?,
            seed: count_opt("seed", inf.seed.as_ref())?.map(|s| s as u64),
            samples: count_opt("samples", inf.samples.as_ref())?,
            burn_in: count_opt("burn_in", inf.burn_in.as_ref())?,
            step_size: real("step_size", inf.step_size.clone())?,
            draws: count_opt("draws", inf.draws.as_ref())?,
            tune: count_opt("tune", inf.tune.as_ref())?,
            chains: count_opt("chains", inf.chains.as_ref())?,
            ..base
        })
    }
}

/// `risk=`: None (the posterior mean), "mean", "cvar:ALPHA" or
/// "quantile:ALPHA".
pub fn risk(text: Option<&str>) -> PyResult<Option<rlsp::evaluation::Risk>> {
    text.map(|t| rlsp::evaluation::Risk::parse(t).map_err(lib_error))
        .transpose()
}
