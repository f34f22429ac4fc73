//! The cautious robot (docs/model.md section 13): instead of planning for
//! the posterior mean, it chooses among candidate plans (those optimal for
//! the mean and for a set of posterior draws) the one whose return across
//! the draws has the largest CVaR_alpha, or lower alpha-quantile.

use super::plans::{check_draws, systematic, Outcome, Planner};
use crate::error::{CoreError, Result};
use crate::Opt;

/// How the robot weighs its uncertainty about the reward.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Risk {
    /// Plan for the posterior mean: the best posterior-expected return.
    #[default]
    Mean,
    /// Maximise the mean of the worst alpha fraction of returns across the
    /// posterior draws; alpha = 1 is the posterior mean.
    Cvar(f64),
    /// Maximise the lower alpha-quantile of the returns.
    Quantile(f64),
}

/// Posterior draws the cautious robot makes candidate plans for, besides
/// the mean's.
pub const RISK_PLAN_DRAWS: usize = 20;

impl Risk {
    /// Reads `mean`, `cvar:ALPHA` or `quantile:ALPHA`, alpha in (0, 1].
    ///
    /// # Errors
    /// [`CoreError::BadOption`] on [`Opt::Risk`] for anything else.
    ///
    /// # Examples
    /// ```
    /// use rlsp::evaluation::Risk;
    /// assert_eq!(Risk::parse("cvar:0.1").unwrap(), Risk::Cvar(0.1));
    /// assert!(Risk::parse("cvar:0").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Risk> {
        let expected = "mean, cvar:ALPHA or quantile:ALPHA with ALPHA in (0, 1]";
        let bad = || crate::error::invalid(Opt::Risk, expected, text);
        if text == "mean" {
            return Ok(Risk::Mean);
        }
        let (kind, alpha) = text.split_once(':').ok_or_else(bad)?;
        let alpha: f64 = alpha.trim().parse().map_err(|_| bad())?;
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(bad().into());
        }
        match kind {
            "cvar" => Ok(Risk::Cvar(alpha)),
            "quantile" => Ok(Risk::Quantile(alpha)),
            _ => Err(bad().into()),
        }
    }

    /// Its spelling for [`Risk::parse`].
    pub fn name(&self) -> String {
        match self {
            Risk::Mean => "mean".into(),
            Risk::Cvar(a) => format!("cvar:{a}"),
            Risk::Quantile(a) => format!("quantile:{a}"),
        }
    }

    /// The measure of `returns` (each with its weight, summing to 1) this
    /// risk maximises.
    pub(crate) fn measure(&self, returns: &[f64], weights: &[f64]) -> f64 {
        let mut order: Vec<usize> = (0..returns.len()).collect();
        order.sort_by(|&a, &b| returns[a].total_cmp(&returns[b]));
        match *self {
            Risk::Mean => returns.iter().zip(weights).map(|(r, w)| r * w).sum(),
            Risk::Cvar(alpha) => {
                // The mean of the lowest alpha of the mass: whole draws,
                // then the fraction of the one the boundary cuts (draws of
                // weight 0 hold no mass and are passed over).
                let (mut mass, mut sum) = (0.0, 0.0);
                for &i in &order {
                    if mass >= alpha {
                        break;
                    }
                    let take = weights[i].min(alpha - mass);
                    if take > 0.0 {
                        mass += take;
                        sum += take * returns[i];
                    }
                }
                sum / mass
            }
            Risk::Quantile(alpha) => {
                // The lower alpha-quantile of the weighted returns: the
                // least return whose cumulative mass reaches alpha.
                let mut mass = 0.0;
                for &i in &order {
                    mass += weights[i];
                    if mass >= alpha * (1.0 - 1e-12) {
                        return returns[i];
                    }
                }
                order.last().map_or(f64::NAN, |&i| returns[i])
            }
        }
    }
}

/// What the cautious robot chose.
#[derive(Clone, Debug, PartialEq)]
pub struct CautiousChoice {
    /// The chosen plan.
    pub outcome: Outcome,
    /// Its risk measure (living reward excluded).
    pub measure: f64,
    /// The plan for the posterior mean's measure.
    pub mean_plan_measure: f64,
    /// Distinct candidate plans compared.
    pub candidates: usize,
}

/// The plan maximising `risk` across `draws` of the robot's reward
/// parameters (row-major `[n, F]`, equally weighted), among the plans for
/// their mean and for [`RISK_PLAN_DRAWS`] of them spread through the
/// draws. A tie keeps the earlier candidate, the mean's first.
///
/// # Errors
/// No draws, draws of the wrong width, planning errors.
pub fn cautious_plan(planner: &Planner<'_>, draws: &[f64], risk: Risk) -> Result<CautiousChoice> {
    let d = planner.problem().mdp().n_features();
    let n = check_draws(draws, d)?;
    let weights = vec![1.0 / n as f64; n];
    risk_choice(planner, draws, &weights, risk)
}

/// [`cautious_plan`] with weighted draws (weights summing to 1).
///
/// # Errors
/// As [`cautious_plan`], and one weight per draw.
pub(crate) fn risk_choice(
    planner: &Planner<'_>,
    draws: &[f64],
    weights: &[f64],
    risk: Risk,
) -> Result<CautiousChoice> {
    let d = planner.problem().mdp().n_features();
    let n = check_draws(draws, d)?;
    if weights.len() != n {
        return Err(CoreError::OutOfRange {
            what: "number of draws' weights",
            bound: format!("{n}, one per draw"),
            value: weights.len() as f64,
        }
        .into());
    }
    let mean: Vec<f64> = (0..d)
        .map(|f| (0..n).map(|i| weights[i] * draws[i * d + f]).sum())
        .collect();
    let mut thetas = vec![mean];
    thetas.extend(
        systematic(weights, RISK_PLAN_DRAWS)
            .into_iter()
            .map(|i| draws[i * d..(i + 1) * d].to_vec()),
    );
    let plans = planner.distinct_plans(&thetas)?;
    let measures: Vec<f64> = plans
        .iter()
        .map(|p| {
            let returns: Vec<f64> = draws.chunks_exact(d).map(|t| p.value(t)).collect();
            risk.measure(&returns, weights)
        })
        .collect();
    let mut best = 0;
    for (k, &m) in measures.iter().enumerate() {
        if m > measures[best] + 1e-9 * measures[best].abs().max(1.0) {
            best = k;
        }
    }
    Ok(CautiousChoice {
        measure: measures[best],
        mean_plan_measure: measures[0],
        candidates: plans.len(),
        outcome: plans
            .into_iter()
            .nth(best)
            .expect("the mean's plan is a candidate"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_read_the_lower_tail() {
        let r = [5.0, 1.0, 3.0, 2.0, 4.0];
        let w = [0.2; 5];
        assert!((Risk::Mean.measure(&r, &w) - 3.0).abs() < 1e-12);
        assert!((Risk::Cvar(1.0).measure(&r, &w) - 3.0).abs() < 1e-12);
        assert!((Risk::Cvar(0.4).measure(&r, &w) - 1.5).abs() < 1e-12);
        // A fifth and half a fifth: (1 + 0.5 * 2) / 1.5.
        assert!((Risk::Cvar(0.3).measure(&r, &w) - 2.0 / 1.5).abs() < 1e-12);
        assert!((Risk::Quantile(0.25).measure(&r, &w) - 2.0).abs() < 1e-12);
        // Weighted: the lowest return holds 0.7 of the mass.
        let w = [0.1, 0.7, 0.1, 0.05, 0.05];
        assert_eq!(Risk::Quantile(0.5).measure(&r, &w), 1.0);
        assert!((Risk::Cvar(0.5).measure(&r, &w) - 1.0).abs() < 1e-12);
        // A draw of weight 0 at the bottom holds no mass.
        let w = [0.25, 0.0, 0.25, 0.25, 0.25];
        assert!((Risk::Cvar(0.25).measure(&r, &w) - 2.0).abs() < 1e-12);
        assert_eq!(Risk::Quantile(0.25).measure(&r, &w), 2.0);
    }

    #[test]
    fn risks_parse_and_refuse() {
        assert_eq!(Risk::parse("mean").unwrap(), Risk::Mean);
        assert_eq!(Risk::parse("quantile:0.25").unwrap(), Risk::Quantile(0.25));
        for bad in [
            "cvar",
            "cvar:",
            "cvar:1.5",
            "cvar:-0.1",
            "var:0.1",
            "cvar:nan",
        ] {
            let e = Risk::parse(bad).unwrap_err();
            assert_eq!(e.option(), Some(Opt::Risk), "{bad}");
        }
        for r in [Risk::Mean, Risk::Cvar(0.1), Risk::Quantile(0.5)] {
            assert_eq!(Risk::parse(&r.name()).unwrap(), r);
        }
    }
}
