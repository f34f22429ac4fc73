//! Choosing Alice's horizon H_A from the data (the paper's "Hyperparameter
//! choice" open problem; docs/model.md section 10): the H whose Laplace
//! approximation of the evidence p(s_0 | H) = integral of p(s_0 | theta, H)
//! p(theta) dtheta is largest.

use super::method::{Inference, PriorFamily, RlspParams};
use super::reward::posterior;
use crate::error::{Result, RlspError};
use crate::inference::{GradientAscent, InferenceProblem, Termination};
use crate::problems::Problem;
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

/// ln of the Laplace evidence at the mode `theta`: ln p(s_0 | theta) + ln
/// p(theta) + (d/2) ln 2 pi - (1/2) ln det(-Hessian), the Hessian of the log
/// posterior by central differences of its exact gradient. `None` if the
/// negated Hessian is not positive definite.
///
/// # Errors
/// Any likelihood error.
pub fn laplace_log_evidence(ip: &InferenceProblem<'_>, theta: &[f64]) -> Result<Option<f64>> {
    let d = theta.len();
    let mut hessian = vec![0.0; d * d];
    let mut shifted = theta.to_vec();
    for j in 0..d {
        let eps = 1e-4 * theta[j].abs().max(1.0);
        shifted[j] = theta[j] + eps;
        let up = ip.log_posterior_gradient(&shifted)?.gradient;
        shifted[j] = theta[j] - eps;
        let down = ip.log_posterior_gradient(&shifted)?.gradient;
        shifted[j] = theta[j];
        for i in 0..d {
            hessian[i * d + j] = (up[i] - down[i]) / (2.0 * eps);
        }
    }
    // -H, symmetrised, and its Cholesky factor's log-determinant.
    let mut a = vec![0.0; d * d];
    for i in 0..d {
        for j in 0..d {
            a[i * d + j] = -0.5 * (hessian[i * d + j] + hessian[j * d + i]);
        }
    }
    let Some(log_det) = cholesky_log_det(&mut a, d) else {
        return Ok(None);
    };
    let log_post = ip.log_posterior(theta)?;
    Ok(Some(
        log_post + 0.5 * d as f64 * (2.0 * std::f64::consts::PI).ln() - 0.5 * log_det,
    ))
}

/// ln det of a symmetric positive definite `d` x `d` matrix by Cholesky
/// (in place); `None` if it is not positive definite.
fn cholesky_log_det(a: &mut [f64], d: usize) -> Option<f64> {
    let mut log_det = 0.0;
    for j in 0..d {
        let mut diag = a[j * d + j];
        for k in 0..j {
            diag -= a[j * d + k] * a[j * d + k];
        }
        if diag <= 0.0 || !diag.is_finite() {
            return None;
        }
        let l = diag.sqrt();
        a[j * d + j] = l;
        log_det += 2.0 * l.ln();
        for i in j + 1..d {
            let mut x = a[i * d + j];
            for k in 0..j {
                x -= a[i * d + k] * a[j * d + k];
            }
            a[i * d + j] = x / l;
        }
    }
    Some(log_det)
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
        return Err(RlspError::Unsupported {
            reason: "choosing the horizon needs the Gaussian prior (the Laplace evidence needs a proper, smooth prior: none is improper, and the Laplace prior's kink and flat tails break the approximation); use --prior gaussian".into(),
        });
    }
    let Inference::GradientAscent(ascent) = params.inference else {
        return Err(RlspError::Unsupported {
            reason: "choosing the horizon needs gradient ascent (the Laplace evidence expands around the posterior mode); drop --inference sampling".into(),
        });
    };
    if max_horizon == 0 {
        return Err(RlspError::OutOfRange {
            what: "longest horizon to choose from",
            bound: "at least 1".into(),
            value: 0.0,
        });
    }
    let ascent = GradientAscent::new(ascent)?;
    let log_evidence = (1..=max_horizon)
        .into_par_iter()
        .map(|h| -> Result<Option<f64>> {
            let at_h = RlspParams {
                horizon: Some(h),
                ..params.clone()
            };
            let ip = posterior(problem, &at_h)?;
            let start = ascent.initial_theta(ip.mdp().n_features());
            match ip.log_likelihood(&start) {
                Err(RlspError::Unreachable { .. }) => return Ok(None),
                Err(e) => return Err(e),
                Ok(_) => {}
            }
            let run = ascent.run(&ip, |_, _| {})?;
            // Laplace expands around the mode: an ascent stopped on its
            // step limit is not there.
            if run.termination != Termination::Converged {
                return Ok(None);
            }
            laplace_log_evidence(&ip, &run.theta)
        })
        .collect::<Result<Vec<_>>>()?;
    let horizon = (1..=max_horizon)
        .filter_map(|h| log_evidence[h - 1].map(|e| (h, e)))
        .fold(None, |best: Option<(usize, f64)>, (h, e)| match best {
            Some((_, b)) if b >= e => best,
            _ => Some((h, e)),
        })
        .map(|(h, _)| h)
        .ok_or(RlspError::OutOfRange {
            what: "number of horizons with a Laplace evidence (at every horizon up to the longest searched, s_0 is unreachable, gradient ascent did not converge, or the posterior is not concave at its end; allow more steps)",
            bound: "at least 1".into(),
            value: 0.0,
        })?;
    Ok(HorizonChoice {
        horizon,
        log_evidence,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_log_determinants() {
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        let ld = cholesky_log_det(&mut a, 2).unwrap();
        assert!((ld - 8f64.ln()).abs() < 1e-12);
        let mut b = vec![1.0, 2.0, 2.0, 1.0];
        assert!(cholesky_log_det(&mut b, 2).is_none());
    }
}
