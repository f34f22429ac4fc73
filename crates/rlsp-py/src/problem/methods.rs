//! The method arguments of ``Problem.evaluate``: names, weights and the
//! impact penalties' settings, checked as the command line checks them.

use crate::convert::{count, invalid, seed as seed_arg};
use pyo3::prelude::*;
use rlsp::evaluation::{
    AupParams, Method, RlspParams, AUP_WEIGHT, DEVIATION_WEIGHT, REACHABILITY_WEIGHT,
};
use rlsp::penalties::{Auxiliary, Baseline, AUXILIARY_COUNT, AUXILIARY_DISCOUNT};

/// The impact penalties' arguments of ``evaluate``, as given (None when
/// not).
pub(super) struct Impact<'a> {
    pub baseline: Option<&'a str>,
    pub auxiliary: Option<&'a str>,
    pub count: Option<i64>,
    pub seed: Option<i64>,
    pub discount: Option<f64>,
}

impl Impact<'_> {
    /// ``baseline=``, or `default`.
    fn baseline(&self, default: Baseline) -> PyResult<Baseline> {
        Ok(match self.baseline {
            None => default,
            Some("start") => Baseline::Start,
            Some("inaction") => Baseline::Inaction,
            Some("stepwise") => Baseline::Stepwise,
            Some(other) => {
                return Err(invalid(format!(
                    "baseline must be \"start\", \"inaction\" or \"stepwise\", got \"{other}\""
                )))
            }
        })
    }

    /// AUP's settings from ``auxiliary=`` and its companions.
    fn aup(&self, weight: f64) -> PyResult<AupParams> {
        let random = || -> PyResult<Auxiliary> {
            Ok(Auxiliary::Random {
                count: match self.count {
                    Some(c) => count("auxiliary_count", c)?,
                    None => AUXILIARY_COUNT,
                },
                seed: self.seed.map_or(Ok(0), |s| seed_arg("auxiliary_seed", s))?,
            })
        };
        let auxiliary = match self.auxiliary {
            None | Some("random") => random()?,
            Some("features") => {
                if self.count.is_some() || self.seed.is_some() {
                    return Err(invalid(
                        "auxiliary_count and auxiliary_seed apply to auxiliary=\"random\" only",
                    ));
                }
                Auxiliary::Features
            }
            Some(other) => {
                return Err(invalid(format!(
                    "auxiliary must be \"random\" or \"features\", got \"{other}\""
                )))
            }
        };
        Ok(AupParams {
            weight,
            auxiliary,
            discount: self.discount.unwrap_or(AUXILIARY_DISCOUNT),
            baseline: self.baseline(Baseline::Stepwise)?,
        })
    }

    /// Refuses the arguments a method does not use.
    pub(super) fn check(&self, method: &str) -> PyResult<()> {
        if self.baseline.is_some() && !matches!(method, "reachability" | "aup") {
            return Err(invalid(format!(
                "baseline applies to method=\"reachability\" or \"aup\" only, not \"{method}\""
            )));
        }
        let aux = self.auxiliary.is_some()
            || self.count.is_some()
            || self.seed.is_some()
            || self.discount.is_some();
        if aux && method != "aup" {
            return Err(invalid(format!(
                "auxiliary, auxiliary_count, auxiliary_seed and auxiliary_discount apply to method=\"aup\" only, not \"{method}\""
            )));
        }
        Ok(())
    }
}

/// `method=` with `weight=`, or the method's own default weight (the
/// penalties are weighed differently).
pub(super) fn method_arg(
    method: &str,
    weight: Option<f64>,
    impact: &Impact<'_>,
    rlsp_params: RlspParams,
) -> PyResult<Method> {
    let known = ["spec", "deviation", "reachability", "aup", "rlsp"];
    if known.contains(&method) {
        impact.check(method)?;
    }
    Ok(match method {
        "spec" => Method::Spec,
        "deviation" => Method::Deviation {
            weight: weight.unwrap_or(DEVIATION_WEIGHT),
        },
        "reachability" => Method::Reachability {
            weight: weight.unwrap_or(REACHABILITY_WEIGHT),
            baseline: impact.baseline(Baseline::Inaction)?,
        },
        "aup" => Method::Aup(impact.aup(weight.unwrap_or(AUP_WEIGHT))?),
        "rlsp" => Method::Rlsp(rlsp_params),
        other => {
            return Err(invalid(format!(
                "method must be \"spec\", \"deviation\", \"reachability\", \"aup\" or \"rlsp\", got \"{other}\""
            )))
        }
    })
}
