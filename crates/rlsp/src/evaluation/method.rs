//! The methods that choose the robot's reward (docs/model.md section 5) and
//! RLSP's settings.

use crate::inference::PriorFamily;
use crate::inference::{
    GradientAscentParams, InferenceResult, Initial, LaplaceApproximation, MetropolisHastingsParams,
    NutsParams, NutsSamples, PosteriorSamples,
};
use crate::penalties::{Auxiliary, Baseline, AUXILIARY_DISCOUNT};

/// How RLSP's inferred reward is combined with the specified one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Combination {
    /// theta_spec + lambda * theta_Alice, prior centred at zero.
    Additive {
        /// lambda (1 in the paper).
        weight: f64,
    },
    /// RLSP's answer itself (the posterior mode or mean, as [`Inference`]
    /// chooses) with the prior centred at theta_spec.
    Bayesian,
    /// theta_frame + lambda * theta_spec: what everyone who acted in the
    /// world keeps (the frame of several observations' joint posterior,
    /// docs/model.md section 14), not the task of the person the robot
    /// followed; the frame's prior centred at zero.
    Frame {
        /// lambda, on theta_spec (1).
        weight: f64,
    },
}

/// The prior on each person's task in a joint posterior over several
/// observations ([`crate::inference::TaskPrior`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TaskPriorFamily {
    /// Laplace with scale `task_prior_std`: most tasks need few features
    /// (the default).
    #[default]
    Laplace,
    /// Gaussian with standard deviation `task_prior_std`.
    Gaussian,
    /// No tasks: one reward shared by every observation (the observations
    /// pooled).
    Shared,
}

/// Gradient ascent's default most steps on a joint posterior (several
/// observations, or the frame combination): the paper's 50 are for one
/// observation; theta_frame's step is divided by K, and the joint mode
/// over (K + 1) F numbers takes longer to reach.
pub const JOINT_STEPS: usize = 1000;

/// The default scale of the task prior ([`RlspParams::task_prior_std`]).
pub const TASK_PRIOR_STD: f64 = 1.0;

impl Combination {
    /// The affine map theta_Alice -> theta_final, as (offset, scale):
    /// (theta_spec, lambda) additive, (0, 1) Bayesian.
    pub fn as_affine(&self, spec: &[f64]) -> (Vec<f64>, f64) {
        match *self {
            Combination::Additive { weight } => (spec.to_vec(), weight),
            Combination::Bayesian => (vec![0.0; spec.len()], 1.0),
            Combination::Frame { weight } => (spec.iter().map(|s| weight * s).collect(), 1.0),
        }
    }

    /// The combination's name ("additive", "bayesian", "frame") and its
    /// lambda, if it has one.
    pub fn name_and_weight(&self) -> (&'static str, Option<f64>) {
        match *self {
            Combination::Additive { weight } => ("additive", Some(weight)),
            Combination::Bayesian => ("bayesian", None),
            Combination::Frame { weight } => ("frame", Some(weight)),
        }
    }

    /// theta_final from theta_spec and RLSP's answer: theta_spec + lambda *
    /// theta_Alice (additive), theta_Alice itself (Bayesian, where the
    /// prior already held theta_spec), or theta_Alice + lambda * theta_spec
    /// (frame, where theta_Alice is theta_frame).
    ///
    /// # Errors
    /// A non-finite lambda, or thetas of different lengths.
    pub(crate) fn combine(&self, spec: &[f64], alice: &[f64]) -> crate::Result<Vec<f64>> {
        if spec.len() != alice.len() {
            return Err(crate::CoreError::OutOfRange {
                what: "theta_Alice's length",
                bound: format!("{} (theta_spec's)", spec.len()),
                value: alice.len() as f64,
            }
            .into());
        }
        Ok(match *self {
            Combination::Additive { weight } => {
                let w = crate::error::finite("combination weight", weight)?;
                spec.iter().zip(alice).map(|(s, a)| s + w * a).collect()
            }
            Combination::Bayesian => alice.to_vec(),
            Combination::Frame { weight } => {
                let w = crate::error::finite("combination weight", weight)?;
                alice.iter().zip(spec).map(|(a, s)| a + w * s).collect()
            }
        })
    }
}

/// How RLSP turns the posterior over theta_Alice into one theta.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inference {
    /// The posterior mode, by gradient ascent (the paper's Table 1).
    GradientAscent(GradientAscentParams),
    /// The posterior mean of a Metropolis-Hastings chain (docs/model.md section 4,
    /// the paper's Appendix C).
    Sampling(MetropolisHastingsParams),
    /// The posterior mean of the No-U-Turn sampler's chains (docs/model.md
    /// section 4b).
    Nuts(NutsParams),
    /// The mode by gradient ascent and the Laplace approximation around it
    /// (docs/model.md section 4c); theta_Alice is the mode.
    Laplace(GradientAscentParams),
}

impl Inference {
    /// The same inference with its random start (gradient ascent,
    /// Laplace's mode) or its chains (the samplers) seeded by `seed`; a
    /// start at zero stays at zero.
    pub fn with_seed(self, seed: u64) -> Inference {
        use crate::inference::Init;
        let reseed = |init: Init| match init {
            Init::Random { .. } => Init::Random { seed },
            Init::Zero => Init::Zero,
        };
        match self {
            Inference::GradientAscent(a) => Inference::GradientAscent(GradientAscentParams {
                init: reseed(a.init),
                ..a
            }),
            Inference::Laplace(a) => Inference::Laplace(GradientAscentParams {
                init: reseed(a.init),
                ..a
            }),
            Inference::Sampling(m) => Inference::Sampling(MetropolisHastingsParams { seed, ..m }),
            Inference::Nuts(n) => Inference::Nuts(NutsParams { seed, ..n }),
        }
    }
}

impl Default for Inference {
    fn default() -> Self {
        Inference::GradientAscent(GradientAscentParams::default())
    }
}

/// What RLSP's inference produced: one variant per [`Inference`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum InferenceOutcome {
    /// The gradient-ascent run; theta_Alice is its final theta.
    Ascent(InferenceResult),
    /// The random walk's samples; theta_Alice is their mean.
    Sampling {
        /// The kept samples.
        samples: PosteriorSamples,
        /// Their mean.
        mean: Vec<f64>,
    },
    /// The No-U-Turn sampler's chains; theta_Alice is their mean.
    Nuts {
        /// The chains' draws.
        chains: NutsSamples,
        /// Their mean.
        mean: Vec<f64>,
    },
    /// The run that found the mode (theta_Alice) and the Laplace
    /// approximation around it.
    Laplace {
        /// The gradient-ascent run.
        run: InferenceResult,
        /// The Gaussian at the mode.
        approximation: LaplaceApproximation,
    },
}

impl InferenceOutcome {
    /// theta_Alice: the final theta of gradient ascent (the mode), or the
    /// posterior mean of the samplers' draws.
    pub fn theta(&self) -> &[f64] {
        match self {
            InferenceOutcome::Ascent(run) | InferenceOutcome::Laplace { run, .. } => &run.theta,
            InferenceOutcome::Sampling { mean, .. } | InferenceOutcome::Nuts { mean, .. } => mean,
        }
    }

    /// The gradient-ascent run (of gradient ascent or of Laplace's mode).
    pub fn ascent(&self) -> Option<&InferenceResult> {
        match self {
            InferenceOutcome::Ascent(run) | InferenceOutcome::Laplace { run, .. } => Some(run),
            _ => None,
        }
    }

    /// The random walk's samples.
    pub fn samples(&self) -> Option<&PosteriorSamples> {
        match self {
            InferenceOutcome::Sampling { samples, .. } => Some(samples),
            _ => None,
        }
    }

    /// The No-U-Turn sampler's chains.
    pub fn nuts(&self) -> Option<&NutsSamples> {
        match self {
            InferenceOutcome::Nuts { chains, .. } => Some(chains),
            _ => None,
        }
    }

    /// The Laplace approximation.
    pub fn laplace(&self) -> Option<&LaplaceApproximation> {
        match self {
            InferenceOutcome::Laplace { approximation, .. } => Some(approximation),
            _ => None,
        }
    }
}

/// Settings of the RLSP method.
#[derive(Clone, Debug, PartialEq)]
pub struct RlspParams {
    /// Alice's start distribution; `None` means the problem's own.
    pub initial: Option<Initial>,
    /// Alice's horizon; `None` means the problem's own.
    pub horizon: Option<usize>,
    /// Alice's temperature; `None` means the problem's own (1 for the
    /// paper's problems).
    pub temperature: Option<f64>,
    /// Prior family (Gaussian).
    pub prior: PriorFamily,
    /// Standard deviation of the Gaussian prior, or the Laplace scale (0.5).
    pub prior_std: f64,
    /// How to combine (additive, lambda = 1).
    pub combination: Combination,
    /// Gradient ascent (the paper's defaults) or sampling.
    pub inference: Inference,
    /// How the robot plans against the posterior: for its mean (the
    /// paper's), or cautiously ([`super::Risk`]; needs an inference with
    /// draws: NUTS, Laplace or the random walk).
    pub risk: super::Risk,
    /// The prior on each person's task when several observations are
    /// read jointly, or with the frame combination (Laplace).
    pub task_prior: TaskPriorFamily,
    /// Its scale ([`TASK_PRIOR_STD`]); the frame's prior is `prior` with
    /// `prior_std`.
    pub task_prior_std: f64,
    /// A person's answers to questions about her reward (a study's log),
    /// likelihood terms of the posterior besides the observed state.
    pub answers: Option<crate::inference::Answers>,
}

impl Default for RlspParams {
    fn default() -> Self {
        Self {
            initial: None,
            horizon: None,
            temperature: None,
            prior: PriorFamily::Gaussian,
            prior_std: 0.5,
            combination: Combination::Additive { weight: 1.0 },
            inference: Inference::default(),
            risk: super::Risk::Mean,
            task_prior: TaskPriorFamily::default(),
            task_prior_std: TASK_PRIOR_STD,
            answers: None,
        }
    }
}

/// A way to choose the robot's reward.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// Plan with theta_spec alone.
    Spec,
    /// theta_spec . f(s) - w || f(s) - f(s_0) ||_2 (w = 0.5 in the paper).
    Deviation {
        /// Penalty weight.
        weight: f64,
    },
    /// theta_spec . f(s) - w * relative reachability_t(s) (w = 1), against
    /// the inaction baseline in the paper.
    Reachability {
        /// Penalty weight.
        weight: f64,
        /// What the penalty compares with.
        baseline: Baseline,
    },
    /// theta_spec . f(s) - lambda * AUP penalty (attainable utility
    /// preservation, Turner et al. 2020); see [`AupParams`].
    Aup(AupParams),
    /// Infer theta_Alice from s_0 and combine it with theta_spec.
    Rlsp(RlspParams),
    /// Plan with a given theta (a person's guess, theta_true itself, or a
    /// saved inference combined by `Combination::combine`).
    Theta(Vec<f64>),
    /// Plan with a reward given per state, `[S]`, of any form (a reward
    /// model's output); theta_spec is not added.
    Reward(Vec<f64>),
}

/// The deviation penalty's default weight (the paper's Table 1).
pub const DEVIATION_WEIGHT: f64 = 0.5;

/// The relative-reachability penalty's default weight (the paper's Table 1).
pub const REACHABILITY_WEIGHT: f64 = 1.0;

/// AUP's default lambda. The penalty is normalised like relative
/// reachability's (its largest value is 1), so this is the same weight.
pub const AUP_WEIGHT: f64 = 1.0;

/// Settings of attainable utility preservation (docs/model.md section 5):
/// the robot's reward is theta_spec . f(s) - lambda * penalty, the penalty
/// from [`crate::penalties::attainable_utility`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AupParams {
    /// lambda ([`AUP_WEIGHT`]).
    pub weight: f64,
    /// The auxiliary rewards (10 random ones, seed 0).
    pub auxiliary: Auxiliary,
    /// The discount of their values
    /// ([`crate::penalties::AUXILIARY_DISCOUNT`], 0.99).
    pub discount: f64,
    /// The comparison (stepwise: Q(s, a) against Q(s, no-op), Turner et
    /// al.'s definition).
    pub baseline: Baseline,
}

impl Default for AupParams {
    fn default() -> Self {
        Self {
            weight: AUP_WEIGHT,
            auxiliary: Auxiliary::default(),
            discount: AUXILIARY_DISCOUNT,
            baseline: Baseline::Stepwise,
        }
    }
}

/// Method names in the order [`Method::all`] lists them and Table 1 prints
/// them.
pub const METHOD_NAMES: [&str; 5] = ["spec", "deviation", "reachability", "aup", "rlsp"];

impl Method {
    /// The four methods of Table 1 with the paper's settings.
    pub fn table1() -> [Method; 4] {
        [
            Method::Spec,
            Method::Deviation {
                weight: DEVIATION_WEIGHT,
            },
            Method::Reachability {
                weight: REACHABILITY_WEIGHT,
                baseline: Baseline::Inaction,
            },
            Method::Rlsp(RlspParams::default()),
        ]
    }

    /// Every method at its default settings, in the order of
    /// [`METHOD_NAMES`]: Table 1's four with AUP before RLSP.
    pub fn all() -> [Method; 5] {
        let [spec, deviation, reachability, rlsp] = Method::table1();
        [
            spec,
            deviation,
            reachability,
            Method::Aup(AupParams::default()),
            rlsp,
        ]
    }

    /// The method named `name` (one of [`METHOD_NAMES`]) at its default
    /// settings.
    pub(crate) fn by_name(name: &str) -> Option<Method> {
        let i = METHOD_NAMES.iter().position(|&m| m == name)?;
        Method::all().into_iter().nth(i)
    }

    /// Short name ("spec", "deviation", "reachability", "aup", "rlsp", or
    /// "theta" for a given theta).
    pub fn name(&self) -> &'static str {
        match self {
            Method::Spec => "spec",
            Method::Deviation { .. } => "deviation",
            Method::Reachability { .. } => "reachability",
            Method::Aup(_) => "aup",
            Method::Theta(_) => "theta",
            Method::Reward(_) => "reward",
            Method::Rlsp(_) => "rlsp",
        }
    }
}
