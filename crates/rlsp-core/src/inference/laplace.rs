//! The Laplace approximation of the posterior over theta (docs/model.md
//! section 4c): a Gaussian at the mode whose precision is minus the Hessian
//! of the log posterior, the Hessian by central differences of the exact
//! adjoint gradient.

use super::Posterior;
use crate::error::{CoreError, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// A Gaussian approximation N(mode, (-H)^-1) of the posterior.
#[derive(Clone, Debug, PartialEq)]
pub struct LaplaceApproximation {
    /// The mode it is centred at (the MAP).
    pub mean: Vec<f64>,
    /// Marginal standard deviations, sqrt of the covariance's diagonal.
    pub std: Vec<f64>,
    /// The covariance (-H)^-1, `[i, j]` row-major.
    pub covariance: Vec<f64>,
    /// Correlations cov_ij / (sd_i sd_j), `[i, j]` row-major.
    pub correlations: Vec<f64>,
    /// The Hessian H of the log posterior at the mode, `[i, j]` row-major
    /// (symmetrised).
    pub hessian: Vec<f64>,
    /// ln p(s_0) by Laplace: ln p(s_0 | mode) + ln p(mode) + (d/2) ln 2 pi
    /// - (1/2) ln det(-H).
    pub log_evidence: f64,
}

impl LaplaceApproximation {
    /// `n` seeded draws from the Gaussian, row-major `[i, f]`, by
    /// mean + L z with L the Cholesky factor of the covariance.
    pub fn draws(&self, n: usize, seed: u64) -> Vec<f64> {
        let d = self.mean.len();
        let mut l = self.covariance.clone();
        // The covariance is positive definite by construction.
        let _ = cholesky(&mut l, d);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::with_capacity(n * d);
        let mut z = vec![0.0; d];
        for _ in 0..n {
            for v in z.iter_mut() {
                *v = StandardNormal.sample(&mut rng);
            }
            for i in 0..d {
                let lz: f64 = (0..=i).map(|k| l[i * d + k] * z[k]).sum();
                out.push(self.mean[i] + lz);
            }
        }
        out
    }
}

/// The Hessian of the log posterior at `theta`, `[i, j]` row-major, by
/// central differences of the exact gradient with step 1e-4 max(1,
/// |theta_j|), symmetrised ((H + H^T) / 2).
///
/// # Errors
/// Any error of [`Posterior::log_posterior_gradient`] at the
/// shifted points.
pub fn hessian<P: Posterior>(ip: &P, theta: &[f64]) -> Result<Vec<f64>> {
    let d = theta.len();
    let mut h = vec![0.0; d * d];
    let mut shifted = theta.to_vec();
    let task = crate::progress::Task::start("hessian (gradients)", 2 * d as u64);
    for j in 0..d {
        let eps = 1e-4 * theta[j].abs().max(1.0);
        shifted[j] = theta[j] + eps;
        let up = ip.log_posterior_gradient(&shifted)?.gradient;
        shifted[j] = theta[j] - eps;
        let down = ip.log_posterior_gradient(&shifted)?.gradient;
        shifted[j] = theta[j];
        task.advance(2);
        for i in 0..d {
            h[i * d + j] = (up[i] - down[i]) / (2.0 * eps);
        }
    }
    for i in 0..d {
        for j in 0..i {
            let s = 0.5 * (h[i * d + j] + h[j * d + i]);
            h[i * d + j] = s;
            h[j * d + i] = s;
        }
    }
    Ok(h)
}

/// The Laplace approximation at the mode `mode` (found by the caller,
/// for instance by [`super::GradientAscent`]).
///
/// # Errors
/// [`CoreError::Unsupported`] if -H is not positive definite there (not a
/// mode, or a posterior without curvature, such as the Laplace prior's
/// where the likelihood is flat), and any likelihood error.
pub fn laplace<P: Posterior>(ip: &P, mode: &[f64]) -> Result<LaplaceApproximation> {
    let d = mode.len();
    let h = hessian(ip, mode)?;
    let mut l: Vec<f64> = h.iter().map(|x| -x).collect();
    let log_det = cholesky(&mut l, d).ok_or_else(not_concave)?;
    let covariance = inverse_from_cholesky(&l, d);
    let std: Vec<f64> = (0..d).map(|i| covariance[i * d + i].sqrt()).collect();
    let correlations = (0..d * d)
        .map(|k| covariance[k] / (std[k / d] * std[k % d]))
        .collect();
    let log_post = ip.log_posterior(mode)?;
    Ok(LaplaceApproximation {
        mean: mode.to_vec(),
        std,
        covariance,
        correlations,
        hessian: h,
        log_evidence: log_post + 0.5 * d as f64 * (2.0 * std::f64::consts::PI).ln() - 0.5 * log_det,
    })
}

fn not_concave() -> CoreError {
    CoreError::Unsupported {
        reason: format!(
            "the log posterior is not concave at the mode found (minus its Hessian is not positive definite), so it has no Laplace approximation there; allow gradient ascent more {} or use {}",
            crate::Opt::Steps,
            crate::Opt::Inference.set_to("nuts")
        ),
    }
}

/// ln of the Laplace evidence at the mode `theta` (see
/// [`LaplaceApproximation::log_evidence`]); `None` if the negated Hessian
/// is not positive definite.
///
/// # Errors
/// Any likelihood error.
pub fn laplace_log_evidence<P: Posterior>(ip: &P, theta: &[f64]) -> Result<Option<f64>> {
    match laplace(ip, theta) {
        Ok(a) => Ok(Some(a.log_evidence)),
        Err(CoreError::Unsupported { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// The lower Cholesky factor of a symmetric `d` x `d` matrix, in place
/// (the strict upper triangle is zeroed), and ln det; `None` if it is not
/// positive definite.
fn cholesky(a: &mut [f64], d: usize) -> Option<f64> {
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
        for k in j + 1..d {
            a[j * d + k] = 0.0;
        }
    }
    Some(log_det)
}

/// (L L^T)^-1 from the lower factor L, column by column: solve L y = e_j,
/// then L^T x = y.
fn inverse_from_cholesky(l: &[f64], d: usize) -> Vec<f64> {
    let mut inv = vec![0.0; d * d];
    let mut y = vec![0.0; d];
    for j in 0..d {
        for i in 0..d {
            let e = if i == j { 1.0 } else { 0.0 };
            let s: f64 = (0..i).map(|k| l[i * d + k] * y[k]).sum();
            y[i] = (e - s) / l[i * d + i];
        }
        for i in (0..d).rev() {
            let s: f64 = (i + 1..d).map(|k| l[k * d + i] * inv[k * d + j]).sum();
            inv[i * d + j] = (y[i] - s) / l[i * d + i];
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_log_determinants() {
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        let ld = cholesky(&mut a, 2).unwrap();
        assert!((ld - 8f64.ln()).abs() < 1e-12);
        let mut b = vec![1.0, 2.0, 2.0, 1.0];
        assert!(cholesky(&mut b, 2).is_none());
    }

    #[test]
    fn inverse_of_a_small_matrix() {
        // [[4, 2], [2, 3]]^-1 = [[3, -2], [-2, 4]] / 8.
        let mut a = vec![4.0, 2.0, 2.0, 3.0];
        cholesky(&mut a, 2).unwrap();
        let inv = inverse_from_cholesky(&a, 2);
        for (x, e) in inv.iter().zip([3.0 / 8.0, -0.25, -0.25, 0.5]) {
            assert!((x - e).abs() < 1e-12, "{inv:?}");
        }
    }
}
