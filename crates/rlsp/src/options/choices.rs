//! The named choices among the options, with the one vocabulary both front
//! ends use for their values (the command line's names; older Python
//! spellings kept as aliases).

use crate::error::{invalid, Result};
use crate::inference::PriorFamily;
use crate::penalties::Baseline;
use crate::Opt;

/// A choice among named values: the option it is, its values' names and
/// the aliases a front end also accepts.
pub trait Choice: Sized + Copy + PartialEq + 'static {
    /// The option this choice sets.
    const OPTION: Opt;
    /// Every value with its name, in the order help lists them.
    const VALUES: &'static [(&'static str, Self)];
    /// Other names accepted for a value (older spellings).
    const ALIASES: &'static [(&'static str, Self)] = &[];

    /// The value's name.
    fn name(self) -> &'static str {
        Self::VALUES
            .iter()
            .find(|(_, v)| *v == self)
            .map_or("?", |(n, _)| n)
    }

    /// The value named `text` (a name or an alias).
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] listing the names.
    fn parse(text: &str) -> Result<Self> {
        let t = text.trim();
        Self::VALUES
            .iter()
            .chain(Self::ALIASES)
            .find(|(n, _)| *n == t)
            .map(|&(_, v)| v)
            .ok_or_else(|| {
                invalid(
                    Self::OPTION,
                    format!("one of {}", Self::names()),
                    format!("\"{text}\""),
                )
                .into()
            })
    }

    /// The names, comma-separated.
    fn names() -> String {
        Self::VALUES
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The method that chooses the robot's reward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum MethodKind {
    /// theta_spec alone.
    Spec,
    /// theta_spec minus the weighted feature distance to s_0.
    Deviation,
    /// theta_spec minus the weighted relative reachability.
    Reachability,
    /// theta_spec minus the weighted attainable-utility penalty.
    Aup,
    /// RLSP's inference combined with theta_spec (the default).
    #[default]
    Rlsp,
}

impl Choice for MethodKind {
    const OPTION: Opt = Opt::Method;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("spec", MethodKind::Spec),
        ("deviation", MethodKind::Deviation),
        ("reachability", MethodKind::Reachability),
        ("aup", MethodKind::Aup),
        ("rlsp", MethodKind::Rlsp),
    ];
}

/// How RLSP explores the posterior over theta_Alice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum InferenceKind {
    /// The mode by gradient ascent (the paper's Table 1; the default).
    #[default]
    GradientAscent,
    /// The mean of the random-walk Metropolis-Hastings chain.
    Sampling,
    /// The mean of the No-U-Turn sampler's chains.
    Nuts,
    /// The mode and the Laplace approximation around it.
    Laplace,
}

impl Choice for InferenceKind {
    const OPTION: Opt = Opt::Inference;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("gradient-ascent", InferenceKind::GradientAscent),
        ("sampling", InferenceKind::Sampling),
        ("nuts", InferenceKind::Nuts),
        ("laplace", InferenceKind::Laplace),
    ];
    const ALIASES: &'static [(&'static str, Self)] = &[
        ("gradient", InferenceKind::GradientAscent),
        ("gradient_ascent", InferenceKind::GradientAscent),
    ];
}

impl InferenceKind {
    /// Whether it runs gradient ascent (and so uses its options).
    pub(crate) fn ascends(self) -> bool {
        matches!(self, InferenceKind::GradientAscent | InferenceKind::Laplace)
    }

    /// The kind of a resolved inference.
    pub fn of(inference: &crate::evaluation::Inference) -> Self {
        use crate::evaluation::Inference;
        match inference {
            Inference::GradientAscent(_) => InferenceKind::GradientAscent,
            Inference::Sampling(_) => InferenceKind::Sampling,
            Inference::Nuts(_) => InferenceKind::Nuts,
            _ => InferenceKind::Laplace,
        }
    }
}

/// How RLSP's answer meets theta_spec.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CombineKind {
    /// theta_spec + lambda theta_Alice, the prior centred at 0 (the
    /// default).
    #[default]
    Additive,
    /// The posterior's answer itself, the prior centred at theta_spec.
    Bayesian,
    /// theta_frame + lambda theta_spec: what everyone keeps, from the
    /// joint posterior of the observations.
    Frame,
}

impl Choice for CombineKind {
    const OPTION: Opt = Opt::Combine;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("additive", CombineKind::Additive),
        ("bayesian", CombineKind::Bayesian),
        ("frame", CombineKind::Frame),
    ];
}

impl Choice for crate::evaluation::TaskPriorFamily {
    const OPTION: Opt = Opt::TaskPrior;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("laplace", crate::evaluation::TaskPriorFamily::Laplace),
        ("gaussian", crate::evaluation::TaskPriorFamily::Gaussian),
        ("shared", crate::evaluation::TaskPriorFamily::Shared),
    ];
}

/// Gradient ascent's starting theta.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InitKind {
    /// theta = 0.
    Zero,
    /// theta = 0.01 N(0, I) from the seed (the default).
    #[default]
    Random,
}

impl Choice for InitKind {
    const OPTION: Opt = Opt::Init;
    const VALUES: &'static [(&'static str, Self)] =
        &[("random", InitKind::Random), ("zero", InitKind::Zero)];
}

/// AUP's auxiliary rewards.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AuxiliaryKind {
    /// Random state rewards (the default).
    #[default]
    Random,
    /// One per feature.
    Features,
}

impl Choice for AuxiliaryKind {
    const OPTION: Opt = Opt::Auxiliary;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("random", AuxiliaryKind::Random),
        ("features", AuxiliaryKind::Features),
    ];
}

/// Alice's start as a user names it (a distribution is given as numbers).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartKind {
    /// The problem's known s_{-T}.
    Known,
    /// Uniform over every state.
    Uniform,
}

impl Choice for StartKind {
    const OPTION: Opt = Opt::Start;
    const VALUES: &'static [(&'static str, Self)] =
        &[("known", StartKind::Known), ("uniform", StartKind::Uniform)];
}

/// The conflict report's posterior: every inference but the mode alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ConflictInference {
    /// The No-U-Turn sampler's draws (the default).
    #[default]
    Nuts,
    /// Draws from the Laplace approximation at the mode.
    Laplace,
    /// The random-walk chain's kept samples.
    Sampling,
}

impl Choice for ConflictInference {
    const OPTION: Opt = Opt::Inference;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("nuts", ConflictInference::Nuts),
        ("laplace", ConflictInference::Laplace),
        ("sampling", ConflictInference::Sampling),
    ];
}

impl From<ConflictInference> for InferenceKind {
    fn from(c: ConflictInference) -> Self {
        match c {
            ConflictInference::Nuts => InferenceKind::Nuts,
            ConflictInference::Laplace => InferenceKind::Laplace,
            ConflictInference::Sampling => InferenceKind::Sampling,
        }
    }
}

impl Choice for PriorFamily {
    const OPTION: Opt = Opt::Prior;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("gaussian", PriorFamily::Gaussian),
        ("laplace", PriorFamily::Laplace),
        ("none", PriorFamily::None),
    ];
}

impl Choice for Baseline {
    const OPTION: Opt = Opt::Baseline;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("start", Baseline::Start),
        ("inaction", Baseline::Inaction),
        ("stepwise", Baseline::Stepwise),
    ];
}

impl Choice for crate::queries::Acquisition {
    const OPTION: Opt = Opt::Acquisition;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("evoi", Self::Evoi),
        ("information", Self::Information),
        ("volume", Self::Volume),
        ("random", Self::Random),
    ];
}

impl Choice for crate::queries::QuestionKinds {
    const OPTION: Opt = Opt::Questions;
    const VALUES: &'static [(&'static str, Self)] = &[
        ("comparisons", Self::Comparisons),
        ("features", Self::Features),
        ("both", Self::Both),
    ];
}
