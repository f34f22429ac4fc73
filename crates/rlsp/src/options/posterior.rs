//! RLSP's options: the posterior over theta_Alice (start, horizon,
//! temperature, prior, combination) and the inference that reads it.

use super::choices::{Choice, CombineKind, InferenceKind, InitKind, StartKind};
use crate::error::{invalid, not_applicable, Result};
use crate::evaluation::{
    self, Combination, HorizonChoice, Inference, Risk, RlspParams, TaskPriorFamily,
};
use crate::inference::{
    GradientAscentParams, Init, Initial, MetropolisHastings, MetropolisHastingsParams, Nuts,
    NutsParams, PriorFamily, MAX_CHAINS, MAX_SAMPLES,
};
use crate::{Opt, Problem};

/// Alice's start as given: a named one or a distribution over states.
#[derive(Clone, Debug, PartialEq)]
pub enum StartOption {
    /// `known` or `uniform`.
    Named(StartKind),
    /// A distribution over the states.
    Distribution(Vec<f64>),
}

/// Alice's horizon as given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HorizonOption {
    /// This many actions.
    Actions(usize),
    /// The horizon with the largest Laplace evidence
    /// ([`evaluation::choose_horizon`]).
    Auto,
}

/// RLSP's options as a user gave them; `None` is the library's default
/// (see [`super::default_text`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RlspOptions {
    /// How the posterior is explored (gradient ascent).
    pub inference: Option<InferenceKind>,
    /// Alice's start (the problem's own).
    pub start: Option<StartOption>,
    /// Alice's horizon (the problem's own).
    pub horizon: Option<HorizonOption>,
    /// Alice's temperature (the problem's own).
    pub temperature: Option<f64>,
    /// The prior's family (Gaussian).
    pub prior: Option<PriorFamily>,
    /// The prior's width (0.5).
    pub prior_std: Option<f64>,
    /// How the answer meets theta_spec (additive).
    pub combine: Option<CombineKind>,
    /// Gradient ascent's learning rate (0.1).
    pub learning_rate: Option<f64>,
    /// Gradient ascent's most steps (50).
    pub steps: Option<usize>,
    /// Gradient ascent's stopping gradient norm (0.001).
    pub tolerance: Option<f64>,
    /// Gradient ascent's start (random).
    pub init: Option<InitKind>,
    /// Seed of the random start and of the samplers (0).
    pub seed: Option<u64>,
    /// The random walk's proposals (10000).
    pub samples: Option<usize>,
    /// The random walk's burn-in (1000).
    pub burn_in: Option<usize>,
    /// The random walk's step (0.01).
    pub step_size: Option<f64>,
    /// NUTS's kept draws per chain (1000).
    pub draws: Option<usize>,
    /// NUTS's warm-up draws per chain (1000).
    pub tune: Option<usize>,
    /// NUTS's chains (4).
    pub chains: Option<usize>,
    /// How the robot plans against the posterior (mean); anything but the
    /// mean needs an inference with draws.
    pub risk: Option<Risk>,
    /// The prior on each person's task, with several observations or the
    /// frame combination (laplace).
    pub task_prior: Option<TaskPriorFamily>,
    /// Its scale ([`evaluation::TASK_PRIOR_STD`]).
    pub task_prior_std: Option<f64>,
    /// A study's answer log, whose answers join the posterior.
    pub answer_log: Option<std::path::PathBuf>,
}

/// How many observations the options are read for, and whether jointly
/// (always with several; with one only where asked, as by
/// `rlsp.JointProblem`, or by the frame combination).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Reading {
    /// K.
    observations: usize,
    /// Whether the joint posterior reads them.
    jointly: bool,
}

impl Reading {
    /// One observation, read alone.
    const ONE: Reading = Reading {
        observations: 1,
        jointly: false,
    };

    /// The observations of `jp`, jointly when there are several or
    /// `always`.
    fn of(jp: &crate::JointProblem, always: bool) -> Reading {
        Reading {
            observations: jp.len(),
            jointly: always || jp.len() > 1,
        }
    }
}

/// The observations an inference's options are resolved for: one
/// problem's, or a joint problem's (start, horizon and temperature are
/// then each observation's own, and may not be given when there are
/// several). A `&Problem` converts into [`Observed::One`].
#[derive(Clone, Copy, Debug)]
pub enum Observed<'a> {
    /// One problem's observed state, read alone.
    One(&'a Problem),
    /// The observations of a joint problem, read jointly when there are
    /// several (what the command line asks for).
    Joint(&'a crate::JointProblem),
    /// The observations of a joint problem read jointly whatever their
    /// number, the task prior applying even to one (what
    /// `rlsp.JointProblem` asks for).
    Jointly(&'a crate::JointProblem),
}

impl<'a> From<&'a Problem> for Observed<'a> {
    fn from(problem: &'a Problem) -> Self {
        Observed::One(problem)
    }
}

impl<'a> Observed<'a> {
    /// The problem whose settings the options are checked against: the
    /// robot's observation of a joint problem.
    pub(super) fn problem(self) -> &'a Problem {
        match self {
            Observed::One(p) => p,
            Observed::Joint(jp) | Observed::Jointly(jp) => jp.robot(),
        }
    }

    /// How many observations are read, and whether jointly.
    fn reading(self) -> Reading {
        match self {
            Observed::One(_) => Reading::ONE,
            Observed::Joint(jp) => Reading::of(jp, false),
            Observed::Jointly(jp) => Reading::of(jp, true),
        }
    }
}

/// The most gradient-ascent steps accepted.
pub const MAX_STEPS: usize = 1_000_000;

/// The options only one inference uses, with what it is in words
/// (gradient ascent's also serve laplace, which finds its mode by it).
const INFERENCE_ONLY: [(InferenceKind, &str, &[Opt]); 3] = [
    (
        InferenceKind::Sampling,
        "the random walk (sampling)",
        &[Opt::Samples, Opt::BurnIn, Opt::StepSize],
    ),
    (
        InferenceKind::Nuts,
        "NUTS",
        &[Opt::Draws, Opt::Tune, Opt::Chains],
    ),
    (
        InferenceKind::GradientAscent,
        "gradient ascent (and laplace)",
        &[Opt::LearningRate, Opt::Steps, Opt::Tolerance, Opt::Init],
    ),
];

/// `given`, or `default`; refused unless positive and finite (`zero_too`:
/// or 0).
fn positive(opt: Opt, given: Option<f64>, default: f64, zero_too: bool) -> Result<f64> {
    match given {
        None => Ok(default),
        Some(v) if v.is_finite() && (v > 0.0 || (zero_too && v == 0.0)) => Ok(v),
        Some(v) => {
            let expected = match zero_too {
                true => "at least 0 and finite",
                false => "positive and finite",
            };
            Err(invalid(opt, expected, v).into())
        }
    }
}

impl RlspOptions {
    /// The options given, in [`Opt`] order.
    pub fn given(&self) -> Vec<Opt> {
        let set = [
            (Opt::Inference, self.inference.is_some()),
            (Opt::Start, self.start.is_some()),
            (Opt::Horizon, self.horizon.is_some()),
            (Opt::Temperature, self.temperature.is_some()),
            (Opt::Prior, self.prior.is_some()),
            (Opt::PriorStd, self.prior_std.is_some()),
            (Opt::Combine, self.combine.is_some()),
            (Opt::LearningRate, self.learning_rate.is_some()),
            (Opt::Steps, self.steps.is_some()),
            (Opt::Tolerance, self.tolerance.is_some()),
            (Opt::Init, self.init.is_some()),
            (Opt::Seed, self.seed.is_some()),
            (Opt::Samples, self.samples.is_some()),
            (Opt::BurnIn, self.burn_in.is_some()),
            (Opt::StepSize, self.step_size.is_some()),
            (Opt::Draws, self.draws.is_some()),
            (Opt::Tune, self.tune.is_some()),
            (Opt::Chains, self.chains.is_some()),
            (Opt::Risk, self.risk.is_some()),
            (Opt::TaskPrior, self.task_prior.is_some()),
            (Opt::TaskPriorStd, self.task_prior_std.is_some()),
        ];
        set.iter().filter(|(_, s)| *s).map(|&(o, _)| o).collect()
    }

    /// The inference (gradient ascent unless given).
    pub(crate) fn inference_kind(&self) -> InferenceKind {
        self.inference.unwrap_or_default()
    }

    /// Whether the horizon is to be chosen by the evidence.
    pub(crate) fn horizon_is_auto(&self) -> bool {
        self.horizon == Some(HorizonOption::Auto)
    }

    /// Refuses the options the chosen inference does not use, a seed that
    /// seeds nothing, and a prior width without a prior.
    fn check(&self, seed_draws: bool, reading: Reading) -> Result<()> {
        let kind = self.inference_kind();
        let given = self.given();
        let joint = reading.jointly || self.combine == Some(CombineKind::Frame);
        if !joint {
            if let Some(&o) = given
                .iter()
                .find(|o| matches!(o, Opt::TaskPrior | Opt::TaskPriorStd))
            {
                return Err(not_applicable(
                    o,
                    Opt::Combine,
                    self.combine.unwrap_or_default().name(),
                    "several observations or the frame combination (each person's task)",
                )
                .into());
            }
        }
        if self.task_prior == Some(TaskPriorFamily::Shared) && self.task_prior_std.is_some() {
            return Err(not_applicable(
                Opt::TaskPriorStd,
                Opt::TaskPrior,
                "shared",
                "the laplace and gaussian task priors",
            )
            .into());
        }
        if joint && self.answer_log.is_some() {
            return Err(not_applicable(
                Opt::AnswerLog,
                Opt::Combine,
                self.combine.unwrap_or_default().name(),
                "one observation's posterior (additive or bayesian)",
            )
            .into());
        }
        if joint {
            if let Some(&o) = given
                .iter()
                .find(|o| matches!(o, Opt::Start | Opt::Horizon | Opt::Temperature))
            {
                return Err(invalid(
                    o,
                    "each observation's own when observations are read jointly (several, or --combine frame: set it in the observation's block of the problem file)",
                    "a value for all of them",
                ).into());
            }
            // Central differences of the gradient straddle a Laplace
            // prior's kink wherever the proximal ascent left a coordinate
            // exactly at it: the Hessian there is meaningless.
            let laplace_task = self.task_prior.unwrap_or_default() == TaskPriorFamily::Laplace;
            let laplace_frame = self.prior == Some(PriorFamily::Laplace);
            if kind == InferenceKind::Laplace && (laplace_task || laplace_frame) {
                let which = match laplace_task {
                    true => "task",
                    false => "frame",
                };
                return Err(invalid(
                    Opt::Inference,
                    format!(
                        "gradient-ascent, nuts or sampling with a Laplace {which} prior when observations are read jointly (the mode sits on the prior's kink, where the Hessian means nothing; or use a gaussian prior)"
                    ),
                    "laplace",
                ).into());
            }
        }
        if joint && matches!(self.risk, Some(r) if r != Risk::Mean) {
            return Err(invalid(
                Opt::Risk,
                "mean when observations are read jointly (several, or the frame combination: the cautious robot reads one observation's posterior)",
                self.risk.unwrap_or_default().name(),
            ).into());
        }
        for (only, what, opts) in INFERENCE_ONLY {
            let uses = match only {
                InferenceKind::GradientAscent => kind.ascends(),
                other => kind == other,
            };
            if let Some(&o) = opts.iter().find(|o| given.contains(o)).filter(|_| !uses) {
                return Err(not_applicable(o, Opt::Inference, kind.name(), what).into());
            }
        }
        if matches!(self.risk, Some(r) if r != Risk::Mean) && kind == InferenceKind::GradientAscent
        {
            return Err(not_applicable(
                Opt::Risk,
                Opt::Inference,
                kind.name(),
                "an inference with posterior draws (nuts, laplace or sampling)",
            )
            .into());
        }
        if self.init == Some(InitKind::Zero) && self.seed.is_some() && !seed_draws {
            return Err(not_applicable(
                Opt::Seed,
                Opt::Init,
                "zero",
                "the random start and the samplers",
            )
            .into());
        }
        if self.prior == Some(PriorFamily::None) {
            if self.prior_std.is_some() {
                return Err(not_applicable(
                    Opt::PriorStd,
                    Opt::Prior,
                    "none",
                    "the Gaussian and Laplace priors",
                )
                .into());
            }
            if self.combine == Some(CombineKind::Bayesian) {
                return Err(not_applicable(
                    Opt::Combine,
                    Opt::Prior,
                    "none",
                    "a prior (bayesian centres it at theta_spec)",
                )
                .into());
            }
        }
        Ok(())
    }

    /// RLSP's settings on the observations `on` (a `&Problem` for one), the
    /// defaults filled in, with `weight` as the additive combination's
    /// lambda. A horizon of `auto` is left at the problem's own:
    /// [`RlspOptions::resolve_horizon`] chooses it.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] for an option the chosen inference
    /// does not use or a value out of range; with several observations also
    /// a start, horizon or temperature given for all of them, and a risk
    /// other than the mean.
    pub fn resolve<'a>(&self, on: impl Into<Observed<'a>>, weight: f64) -> Result<RlspParams> {
        self.resolve_with(on.into(), weight, false)
    }

    /// [`RlspOptions::resolve`], the seed also seeding draws made from the
    /// posterior when `seed_draws` (so a zero start may be seeded).
    ///
    /// # Errors
    /// As [`RlspOptions::resolve`].
    pub(super) fn resolve_with(
        &self,
        on: Observed,
        weight: f64,
        seed_draws: bool,
    ) -> Result<RlspParams> {
        let (problem, reading) = (on.problem(), on.reading());
        self.check(seed_draws, reading)?;
        let seed = self.seed.unwrap_or(0);
        let joint = reading.jointly || self.combine == Some(CombineKind::Frame);
        let inference = match self.inference_kind() {
            InferenceKind::GradientAscent => Inference::GradientAscent(self.ascent(seed, joint)?),
            InferenceKind::Laplace => Inference::Laplace(self.ascent(seed, joint)?),
            InferenceKind::Sampling => Inference::Sampling(self.sampling(seed)?),
            InferenceKind::Nuts => Inference::Nuts(self.nuts(seed)?),
        };
        let defaults = RlspParams::default();
        let prior_std = positive(Opt::PriorStd, self.prior_std, defaults.prior_std, false)?;
        let combination = match self.combine.unwrap_or_default() {
            CombineKind::Additive => Combination::Additive { weight },
            CombineKind::Bayesian => Combination::Bayesian,
            CombineKind::Frame => Combination::Frame { weight },
        };
        let answers = match &self.answer_log {
            None => None,
            Some(path) => {
                let log = crate::queries::log::AnswerLog::read(path, Opt::AnswerLog)?;
                log.check_problem(problem, Opt::AnswerLog)?;
                let (offset, scale) = combination.as_affine(&problem.theta_spec);
                Some(log.answers(offset, scale, crate::inference::AnswerModel::default()))
            }
        };
        Ok(RlspParams {
            initial: Some(self.initial(problem)?),
            horizon: Some(match self.horizon {
                None | Some(HorizonOption::Auto) => problem.horizon,
                Some(HorizonOption::Actions(h)) => h,
            }),
            temperature: Some(self.temperature.unwrap_or(problem.temperature)),
            prior: self.prior.unwrap_or(defaults.prior),
            prior_std,
            combination,
            inference,
            risk: self.risk.unwrap_or_default(),
            task_prior: self.task_prior.unwrap_or(defaults.task_prior),
            task_prior_std: positive(
                Opt::TaskPriorStd,
                self.task_prior_std,
                defaults.task_prior_std,
                false,
            )?,
            answers,
        })
    }

    /// `params` with the horizon the evidence chooses when the horizon is
    /// `auto` (and the choice, to report), otherwise `params` as they are.
    ///
    /// # Errors
    /// As [`evaluation::choose_horizon`].
    pub fn resolve_horizon(
        &self,
        problem: &Problem,
        params: RlspParams,
    ) -> Result<(RlspParams, Option<HorizonChoice>)> {
        if !self.horizon_is_auto() {
            return Ok((params, None));
        }
        let max = evaluation::horizon_search_limit(problem.horizon);
        let choice = evaluation::choose_horizon(problem, &params, max)?;
        let params = RlspParams {
            horizon: Some(choice.horizon),
            ..params
        };
        Ok((params, Some(choice)))
    }

    /// Alice's start, horizon and temperature on `problem` (the likelihood's
    /// settings), the problem's own where not given.
    ///
    /// # Errors
    /// A horizon of `auto` (a choice among horizons needs an inference), or
    /// a known start on a problem without one.
    pub fn likelihood_settings(&self, problem: &Problem) -> Result<(Initial, usize, f64)> {
        let horizon = match self.horizon {
            None => problem.horizon,
            Some(HorizonOption::Actions(h)) => h,
            Some(HorizonOption::Auto) => {
                return Err(invalid(
                    Opt::Horizon,
                    "a number of actions here (auto applies to an inference)",
                    "auto",
                )
                .into())
            }
        };
        let temperature = self.temperature.unwrap_or(problem.temperature);
        Ok((self.initial(problem)?, horizon, temperature))
    }

    fn initial(&self, problem: &Problem) -> Result<Initial> {
        Ok(match &self.start {
            None => problem.start.clone(),
            Some(StartOption::Named(StartKind::Uniform)) => Initial::Uniform,
            Some(StartOption::Named(StartKind::Known)) => match problem.initial_state() {
                Some(s) => Initial::Known(s),
                None => {
                    return Err(invalid(
                        Opt::Start,
                        format!(
                        "uniform or a distribution: problem `{}` has no known initial state s_-T",
                        problem.name
                    ),
                        "known",
                    )
                    .into())
                }
            },
            Some(StartOption::Distribution(d)) => Initial::Distribution(d.clone()),
        })
    }

    /// Gradient ascent's settings; `joint`: for a joint posterior, whose
    /// default is [`evaluation::JOINT_STEPS`] steps.
    fn ascent(&self, seed: u64, joint: bool) -> Result<GradientAscentParams> {
        let mut d = GradientAscentParams::default();
        if joint {
            d.max_steps = evaluation::JOINT_STEPS;
        }
        let learning_rate = positive(
            Opt::LearningRate,
            self.learning_rate,
            d.learning_rate,
            false,
        )?;
        let max_steps = match self.steps {
            None => d.max_steps,
            Some(s) => super::schema::check_count(Opt::Steps, s as i128)?,
        };
        let tolerance = positive(Opt::Tolerance, self.tolerance, d.tolerance, true)?;
        let init = match self.init.unwrap_or_default() {
            InitKind::Zero => Init::Zero,
            InitKind::Random => Init::Random { seed },
        };
        Ok(GradientAscentParams {
            learning_rate,
            max_steps,
            tolerance,
            init,
        })
    }

    fn sampling(&self, seed: u64) -> Result<MetropolisHastingsParams> {
        let d = MetropolisHastingsParams::default();
        let samples = match self.samples {
            None => d.samples,
            Some(s) if (1..=MAX_SAMPLES).contains(&s) => s,
            Some(s) => {
                return Err(invalid(Opt::Samples, format!("between 1 and {MAX_SAMPLES}"), s).into())
            }
        };
        let burn_in = self.burn_in.unwrap_or(d.burn_in);
        if burn_in >= samples {
            return Err(invalid(
                Opt::BurnIn,
                format!("less than the samples ({samples}) so that some are kept"),
                burn_in,
            )
            .into());
        }
        let step_size = positive(Opt::StepSize, self.step_size, d.step_size, false)?;
        let params = MetropolisHastingsParams {
            samples,
            burn_in,
            step_size,
            seed,
        };
        MetropolisHastings::new(params)?;
        Ok(params)
    }

    fn nuts(&self, seed: u64) -> Result<NutsParams> {
        let d = NutsParams::default();
        let params = NutsParams {
            draws: self.draws.unwrap_or(d.draws),
            tune: self.tune.unwrap_or(d.tune),
            chains: self.chains.unwrap_or(d.chains),
            seed,
            ..d
        };
        for (o, v) in [(Opt::Draws, params.draws), (Opt::Chains, params.chains)] {
            if v == 0 {
                return Err(invalid(o, "at least 1", 0).into());
            }
        }
        if params.chains > MAX_CHAINS {
            return Err(
                invalid(Opt::Chains, format!("at most {MAX_CHAINS}"), params.chains).into(),
            );
        }
        if params.draws.saturating_mul(params.chains) > MAX_SAMPLES {
            return Err(invalid(
                Opt::Draws,
                format!(
                    "at most {} with {} chains ({MAX_SAMPLES} draws in all)",
                    MAX_SAMPLES / params.chains,
                    params.chains
                ),
                params.draws,
            )
            .into());
        }
        if params.tune > MAX_SAMPLES {
            return Err(invalid(Opt::Tune, format!("at most {MAX_SAMPLES}"), params.tune).into());
        }
        Nuts::new(params)?;
        Ok(params)
    }
}
