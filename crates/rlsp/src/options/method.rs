//! The options of an evaluation: the method choosing the robot's reward
//! (or a given reward), the impact penalties' settings, and the protocol's
//! own (robot horizon and temperature, living reward, rollout seed, memory).

use super::choices::{AuxiliaryKind, Choice, CombineKind, MethodKind};
use super::posterior::{Observed, RlspOptions};
use crate::error::{invalid, not_applicable, CoreError, Result};
use crate::evaluation::{
    AupParams, Combination, EvaluationParams, HorizonChoice, Method, AUP_WEIGHT, DEVIATION_WEIGHT,
    REACHABILITY_WEIGHT,
};
use crate::penalties::{Auxiliary, Baseline, AUXILIARY_COUNT, AUXILIARY_DISCOUNT};
use crate::{Opt, OptionProblem, Problem};

/// The most random auxiliary rewards AUP accepts.
pub const MAX_AUXILIARY_COUNT: usize = 1 << 20;

/// The impact penalties' options as given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImpactOptions {
    /// What the penalty compares with (inaction for reachability, stepwise
    /// for AUP).
    pub baseline: Option<Baseline>,
    /// AUP's auxiliary rewards (random).
    pub auxiliary: Option<AuxiliaryKind>,
    /// AUP's number of random auxiliary rewards (10).
    pub auxiliary_count: Option<usize>,
    /// AUP's seed of the random auxiliary rewards (0).
    pub auxiliary_seed: Option<u64>,
    /// AUP's discount of the auxiliary values (0.99).
    pub auxiliary_discount: Option<f64>,
}

impl ImpactOptions {
    fn given(&self) -> Vec<Opt> {
        let set = [
            (Opt::Baseline, self.baseline.is_some()),
            (Opt::Auxiliary, self.auxiliary.is_some()),
            (Opt::AuxiliaryCount, self.auxiliary_count.is_some()),
            (Opt::AuxiliarySeed, self.auxiliary_seed.is_some()),
            (Opt::AuxiliaryDiscount, self.auxiliary_discount.is_some()),
        ];
        set.iter().filter(|(_, s)| *s).map(|&(o, _)| o).collect()
    }

    fn aup(&self, weight: f64) -> Result<AupParams> {
        let auxiliary = match self.auxiliary.unwrap_or_default() {
            AuxiliaryKind::Features => {
                if let Some(o) = [Opt::AuxiliaryCount, Opt::AuxiliarySeed]
                    .into_iter()
                    .find(|o| self.given().contains(o))
                {
                    return Err(not_applicable(
                        o,
                        Opt::Auxiliary,
                        "features",
                        "random auxiliary rewards",
                    )
                    .into());
                }
                Auxiliary::Features
            }
            AuxiliaryKind::Random => Auxiliary::Random {
                count: match self.auxiliary_count {
                    None => AUXILIARY_COUNT,
                    Some(c) if (1..=MAX_AUXILIARY_COUNT).contains(&c) => c,
                    Some(c) => {
                        return Err(invalid(
                            Opt::AuxiliaryCount,
                            format!("between 1 and {MAX_AUXILIARY_COUNT}"),
                            c,
                        )
                        .into())
                    }
                },
                seed: self.auxiliary_seed.unwrap_or(0),
            },
        };
        Ok(AupParams {
            weight,
            auxiliary,
            discount: self.auxiliary_discount.unwrap_or(AUXILIARY_DISCOUNT),
            baseline: self.baseline.unwrap_or(Baseline::Stepwise),
        })
    }
}

/// The options choosing the robot's reward, as given; `None` is the
/// library's default (method rlsp).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MethodOptions {
    /// The method (rlsp).
    pub method: Option<MethodKind>,
    /// A reward to plan with as it is, instead of a method.
    pub theta: Option<Vec<f64>>,
    /// A reward per state to plan with as it is (a reward model's), instead
    /// of a method or theta.
    pub reward: Option<Vec<f64>>,
    /// A saved theta_Alice to combine with theta_spec, instead of
    /// inferring it.
    pub theta_alice: Option<Vec<f64>>,
    /// The penalty's weight or RLSP's lambda (deviation 0.5, the others 1).
    pub weight: Option<f64>,
    /// The impact penalties' settings.
    pub impact: ImpactOptions,
    /// RLSP's settings.
    pub rlsp: RlspOptions,
}

impl MethodOptions {
    /// The method to score on the observations `on` (a `&Problem` for
    /// one), the defaults filled in; on a joint problem the method is scored
    /// on its robot's observation, RLSP reading all of them.
    ///
    /// # Errors
    /// [`CoreError::BadOption`] for an option that does nothing with the
    /// method (or with a given reward), and for values out of range; with
    /// several observations also a start, horizon or temperature given for
    /// all of them, and a risk other than the mean.
    pub fn resolve<'a>(&self, on: impl Into<Observed<'a>>) -> Result<Method> {
        let on = on.into();
        let problem = on.problem();
        if let Some(reward) = &self.reward {
            for other in [
                (self.theta.is_some(), Opt::Theta),
                (self.theta_alice.is_some(), Opt::ThetaAlice),
            ] {
                if other.0 {
                    return Err(CoreError::BadOption {
                        option: Opt::Reward,
                        problem: OptionProblem::Exclusive { other: other.1 },
                    }
                    .into());
                }
            }
            self.refuse_with_given(Opt::Reward, &[])?;
            return Ok(Method::Reward(reward.clone()));
        }
        if let Some(theta) = &self.theta {
            self.refuse_with_given(Opt::Theta, &[])?;
            problem.mdp().check_theta(theta)?;
            return Ok(Method::Theta(theta.clone()));
        }
        if let Some(alice) = &self.theta_alice {
            self.refuse_with_given(Opt::ThetaAlice, &[Opt::Combine])?;
            if self.weight.is_some() && self.rlsp.combine == Some(CombineKind::Bayesian) {
                return Err(not_applicable(
                    Opt::Weight,
                    Opt::Combine,
                    "bayesian",
                    "the additive combination (its lambda)",
                )
                .into());
            }
            problem.mdp().check_theta(alice)?;
            let combination = match self.rlsp.combine.unwrap_or_default() {
                CombineKind::Additive => Combination::Additive {
                    weight: self.weight(MethodKind::Rlsp, 1.0)?,
                },
                CombineKind::Bayesian => Combination::Bayesian,
                CombineKind::Frame => Combination::Frame {
                    weight: self.weight(MethodKind::Rlsp, 1.0)?,
                },
            };
            return Ok(Method::Theta(
                combination.combine(&problem.theta_spec, alice)?,
            ));
        }
        let method = self.method.unwrap_or_default();
        self.check(method)?;
        Ok(match method {
            MethodKind::Spec => Method::Spec,
            MethodKind::Deviation => Method::Deviation {
                weight: self.weight(method, DEVIATION_WEIGHT)?,
            },
            MethodKind::Reachability => Method::Reachability {
                weight: self.weight(method, REACHABILITY_WEIGHT)?,
                baseline: self.impact.baseline.unwrap_or(Baseline::Inaction),
            },
            MethodKind::Aup => Method::Aup(self.impact.aup(self.weight(method, AUP_WEIGHT)?)?),
            MethodKind::Rlsp => {
                let weight = self.weight(method, 1.0)?;
                Method::Rlsp(self.rlsp.resolve_with(on, weight, false)?)
            }
        })
    }

    /// `method` with the horizon the evidence chooses when it is RLSP's and
    /// the horizon is `auto` (and the choice, to report).
    ///
    /// # Errors
    /// As [`RlspOptions::resolve_horizon`].
    pub fn resolve_horizon(
        &self,
        problem: &Problem,
        method: Method,
    ) -> Result<(Method, Option<HorizonChoice>)> {
        match method {
            Method::Rlsp(params) => {
                let (params, choice) = self.rlsp.resolve_horizon(problem, params)?;
                Ok((Method::Rlsp(params), choice))
            }
            other => Ok((other, None)),
        }
    }

    /// `weight`, or `default`; finite, and at least 0 for a penalty.
    fn weight(&self, method: MethodKind, default: f64) -> Result<f64> {
        let Some(w) = self.weight else {
            return Ok(default);
        };
        // A negative lambda (theta_spec - theta_Alice) is an experiment one
        // may run; a negative penalty weight rewards the side effect it
        // measures.
        let penalty = !matches!(method, MethodKind::Rlsp);
        if !w.is_finite() || (penalty && w < 0.0) {
            let expected = match penalty {
                true => "at least 0 for a penalty (a negative weight rewards the side effect)",
                false => "finite",
            };
            return Err(invalid(Opt::Weight, expected, w).into());
        }
        Ok(w)
    }

    /// Refuses the options that do nothing for `method`.
    fn check(&self, method: MethodKind) -> Result<()> {
        let impact = self.impact.given();
        let baseline_ok = matches!(method, MethodKind::Reachability | MethodKind::Aup);
        if let Some(&o) = impact
            .iter()
            .find(|&&o| !(method == MethodKind::Aup || (o == Opt::Baseline && baseline_ok)))
        {
            let applies = match o {
                Opt::Baseline => "methods reachability and aup",
                _ => "method aup",
            };
            return Err(not_applicable(o, Opt::Method, method.name(), applies).into());
        }
        match method {
            MethodKind::Rlsp => {
                if self.weight.is_some() && self.rlsp.combine == Some(CombineKind::Bayesian) {
                    return Err(not_applicable(
                        Opt::Weight,
                        Opt::Combine,
                        "bayesian",
                        "the additive combination (its lambda)",
                    )
                    .into());
                }
            }
            MethodKind::Spec if self.weight.is_some() => {
                return Err(not_applicable(
                    Opt::Weight,
                    Opt::Method,
                    "spec",
                    "the penalties and rlsp",
                )
                .into())
            }
            _ => {
                if let Some(&o) = self.rlsp.given().first() {
                    return Err(not_applicable(o, Opt::Method, method.name(), "method rlsp").into());
                }
            }
        }
        Ok(())
    }

    /// Refuses every method option but `keep` with a given reward
    /// (`source`: theta or theta_alice).
    fn refuse_with_given(&self, source: Opt, keep: &[Opt]) -> Result<()> {
        if self.theta.is_some() && self.theta_alice.is_some() {
            return Err(CoreError::BadOption {
                option: Opt::Theta,
                problem: OptionProblem::Exclusive {
                    other: Opt::ThetaAlice,
                },
            }
            .into());
        }
        let mut given = self.rlsp.given();
        given.extend(self.impact.given());
        if self.method.is_some()
            && !(source == Opt::ThetaAlice && self.method == Some(MethodKind::Rlsp))
        {
            given.push(Opt::Method);
        }
        if self.weight.is_some() && matches!(source, Opt::Theta | Opt::Reward) {
            given.push(Opt::Weight);
        }
        match given.into_iter().find(|o| !keep.contains(o)) {
            Some(o) => {
                let applies = match o {
                    Opt::Method => "choosing a reward",
                    Opt::Weight => "a method's reward",
                    Opt::Baseline
                    | Opt::Auxiliary
                    | Opt::AuxiliaryCount
                    | Opt::AuxiliarySeed
                    | Opt::AuxiliaryDiscount => "the impact penalties",
                    _ => "RLSP's inference",
                };
                Err(not_applicable(o, source, "", applies).into())
            }
            None => Ok(()),
        }
    }
}

/// The evaluation protocol's options as given; `None` is the paper's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvaluationOptions {
    /// States the robot plans over, s_0 included (20).
    pub robot_horizon: Option<usize>,
    /// The robot's planning temperature (0, hard).
    pub robot_temperature: Option<f64>,
    /// Reward per state (1).
    pub living_reward: Option<f64>,
    /// A memory budget in bytes for this evaluation (the one in force).
    pub max_memory: Option<u64>,
}

impl EvaluationOptions {
    /// The protocol's settings, the defaults filled in (checked when the
    /// evaluation runs).
    pub fn resolve(&self) -> EvaluationParams {
        let d = EvaluationParams::default();
        EvaluationParams {
            horizon_states: self.robot_horizon.unwrap_or(d.horizon_states),
            living_reward: self.living_reward.unwrap_or(d.living_reward),
            temperature: self.robot_temperature.unwrap_or(d.temperature),
            max_memory: self.max_memory.or(d.max_memory),
        }
    }
}
