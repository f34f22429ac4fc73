//! Choosing Alice's horizon H_A from the data (the paper's "Hyperparameter
//! choice" open problem; docs/model.md section 10): the H whose Laplace
//! approximation of the evidence p(s_0 | H) = integral of p(s_0 | theta, H)
//! p(theta) dtheta is largest.

use super::method::{Inference, RlspParams};
use super::reward::posterior;
use crate::error::{CoreError, Result};
use crate::inference::PriorFamily;
use crate::inference::{laplace_log_evidence, GradientAscent, Termination};
use crate::problems::Problem;
use crate::Opt;
use rayon::prelude::*;

/// The evidence of each horizon and the one chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct HorizonChoice {
    /// The horizon with the largest Laplace evidence (the smaller on ties).
    pub horizon: usize,
    /// ln p(s_0 | H) by Laplace for H = 1..=max (entry H - 1); `None`
    /// where s_0 is unreachable, gradient ascent stopped on its step limit
    /// (so no mode to expand around), or the posterior is not concave there.
    pub log_evidence: Vec<Option<f64>>,
}

/// The longest horizon `--horizon auto` searches for a problem whose own
/// horizon is `horizon`: twice it, at least 20 (a guess off by a factor of
/// two is found), at most [`crate::planning::MAX_HORIZON`].
pub fn horizon_search_limit(horizon: usize) -> usize {
    (2 * horizon).clamp(20, crate::planning::MAX_HORIZON)
}

/// The horizon in 1..=`max_horizon` with the largest Laplace evidence,
/// each horizon's mode found by `params`' gradient ascent (in parallel;
/// the result does not depend on the thread count).
///
/// # Errors
/// A prior other than Gaussian (none is improper; Laplace's kink breaks the
/// approximation), sampling as the inference (the approximation needs the
/// mode), a zero `max_horizon`, and no horizon with an evidence.
pub fn choose_horizon(
    problem: &Problem,
    params: &RlspParams,
    max_horizon: usize,
) -> Result<HorizonChoice> {
    if params.prior != PriorFamily::Gaussian {
        // No prior: the evidence is improper. Laplace: no curvature away from
        // the kink, so the Gaussian approximation around the mode fails (it
        // gave log-evidences above 0).
        return Err(CoreError::Unsupported {
            reason: format!(
                "choosing the horizon needs the Gaussian prior (the Laplace evidence needs a proper, smooth prior: none is improper, and the Laplace prior's kink and flat tails break the approximation); use {}",
                Opt::Prior.set_to("gaussian")
            ),
        }.into());
    }
    let (Inference::GradientAscent(ascent) | Inference::Laplace(ascent)) = params.inference else {
        return Err(CoreError::Unsupported {
            reason: format!(
                "choosing the horizon needs gradient ascent (the Laplace evidence expands around the posterior mode); use {} or {}",
                Opt::Inference.set_to("gradient-ascent"),
                Opt::Inference.set_to("laplace")
            ),
        }.into());
    };
    if max_horizon == 0 {
        return Err(crate::error::invalid(Opt::MaxHorizon, "at least 1", 0).into());
    }
    let ascent = GradientAscent::new(ascent)?;
    check_in_flight(problem, params, max_horizon)?;
    let task = crate::progress::Task::start("horizons (Laplace evidence)", max_horizon as u64);
    let scope = crate::memory::Scope::current();
    let log_evidence = (1..=max_horizon)
        .into_par_iter()
        .map(|h| {
            scope.run(|| -> Result<Option<f64>> {
                let _done = Advance(&task);
                let at_h = RlspParams {
                    horizon: Some(h),
                    ..params.clone()
                };
                let ip = posterior(problem, &at_h)?;
                let start = ascent.initial_theta(ip.mdp().n_features());
                match ip.log_likelihood(&start) {
                    Err(CoreError::Unreachable { .. }) => return Ok(None),
                    Err(e) => return Err(e.into()),
                    Ok(_) => {}
                }
                let run = ascent.run(&ip, |_, _| {})?;
                // Laplace expands around the mode: an ascent stopped on its
                // step limit is not there.
                if run.termination != Termination::Converged {
                    return Ok(None);
                }
                Ok(laplace_log_evidence(&ip, &run.theta)?)
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let horizon = (1..=max_horizon)
        .filter_map(|h| log_evidence[h - 1].map(|e| (h, e)))
        .fold(None, |best: Option<(usize, f64)>, (h, e)| match best {
            Some((_, b)) if b >= e => best,
            _ => Some((h, e)),
        })
        .map(|(h, _)| h)
        .ok_or(CoreError::OutOfRange {
            what: "number of horizons with a Laplace evidence (at every horizon up to the longest searched, s_0 is unreachable, gradient ascent did not converge, or the posterior is not concave at its end; allow more steps)",
            bound: "at least 1".into(),
            value: 0.0,
        })?;
    Ok(HorizonChoice {
        horizon,
        log_evidence,
    })
}

/// Advances a task by one step when dropped: a horizon counts as done
/// however its closure returns.
struct Advance<'a>(&'a crate::progress::Task);

impl Drop for Advance<'_> {
    fn drop(&mut self) {
        self.0.advance(1);
    }
}

/// Refuses a search whose horizons, run in parallel and each holding its
/// gradient tables, would not fit the budget together: as many of the
/// longest one's as run at once.
fn check_in_flight(problem: &Problem, params: &RlspParams, max_horizon: usize) -> Result<()> {
    let longest = posterior(
        problem,
        &RlspParams {
            horizon: Some(max_horizon),
            ..params.clone()
        },
    )?;
    let in_flight = rayon::current_num_threads().min(max_horizon) as u128;
    crate::memory::check(
        &format!("the gradient tables of {in_flight} horizons at once"),
        in_flight * longest.gradient_bytes(),
        "search fewer horizons, use fewer threads or a smaller problem",
    )?;
    Ok(())
}
