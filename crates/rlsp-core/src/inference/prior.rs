//! Priors on theta.

use crate::error::{finite, CoreError, Result};

/// The family of a prior on theta, as a user names it; [`Prior`] is the
/// family with its centre and width (for RLSP: centred at 0 or at theta_spec,
/// as its combination says, with width `RlspParams::prior_std`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PriorFamily {
    /// Gaussian with standard deviation `prior_std` (the paper's).
    #[default]
    Gaussian,
    /// Laplace with scale `prior_std`.
    Laplace,
    /// No prior: maximum likelihood.
    None,
}

impl PriorFamily {
    /// The prior of this family centred at `mean` with width `width` (the
    /// Gaussian's standard deviation, the Laplace scale; unused for none).
    pub fn prior(self, mean: Vec<f64>, width: f64) -> Prior {
        match self {
            PriorFamily::Gaussian => Prior::Gaussian { mean, std: width },
            PriorFamily::Laplace => Prior::Laplace { mean, scale: width },
            PriorFamily::None => Prior::None,
        }
    }
}

/// A prior over reward parameters, independent across features.
#[derive(Clone, Debug, PartialEq)]
pub enum Prior {
    /// No prior (a flat improper one): maximum likelihood.
    None,
    /// N(mean, std^2) on every coordinate.
    Gaussian {
        /// Mean, one entry per feature.
        mean: Vec<f64>,
        /// Standard deviation.
        std: f64,
    },
    /// Laplace(mean, scale) on every coordinate.
    Laplace {
        /// Location, one entry per feature.
        mean: Vec<f64>,
        /// Scale b (the density is exp(-|x - mean| / b) / 2b).
        scale: f64,
    },
}

impl Prior {
    /// Checks dimensions and parameters.
    pub(crate) fn check(&self, n_features: usize) -> Result<()> {
        let (mean, width) = match self {
            Prior::None => return Ok(()),
            Prior::Gaussian { mean, std } => (mean, *std),
            Prior::Laplace { mean, scale } => (mean, *scale),
        };
        finite("prior width", width)?;
        if width <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "prior standard deviation (or scale)",
                bound: "positive".into(),
                value: width,
            });
        }
        if mean.len() != n_features {
            return Err(CoreError::OutOfRange {
                what: "prior mean length",
                bound: format!("{n_features} (one per feature)"),
                value: mean.len() as f64,
            });
        }
        for &m in mean {
            finite("prior mean", m)?;
        }
        Ok(())
    }

    /// log p(theta), including normalising constants.
    pub fn log_density(&self, theta: &[f64]) -> f64 {
        match self {
            Prior::None => 0.0,
            Prior::Gaussian { mean, std } => theta
                .iter()
                .zip(mean)
                .map(|(x, m)| {
                    let z = (x - m) / std;
                    -0.5 * z * z - std.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
                })
                .sum(),
            Prior::Laplace { mean, scale } => theta
                .iter()
                .zip(mean)
                .map(|(x, m)| -(x - m).abs() / scale - (2.0 * scale).ln())
                .sum(),
        }
    }

    /// The gradient of log p(theta) (0 at the Laplace kink).
    pub(crate) fn gradient(&self, theta: &[f64]) -> Vec<f64> {
        match self {
            Prior::None => vec![0.0; theta.len()],
            Prior::Gaussian { mean, std } => theta
                .iter()
                .zip(mean)
                .map(|(x, m)| (m - x) / (std * std))
                .collect(),
            Prior::Laplace { mean, scale } => theta
                .iter()
                .zip(mean)
                .map(|(x, m)| {
                    if x == m {
                        0.0
                    } else {
                        -(x - m).signum() / scale
                    }
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradients_match_finite_differences() {
        let theta = [0.3, -1.2];
        for prior in [
            Prior::Gaussian {
                mean: vec![0.1, 0.5],
                std: 0.5,
            },
            Prior::Laplace {
                mean: vec![0.1, 0.5],
                scale: 0.7,
            },
        ] {
            let g = prior.gradient(&theta);
            for i in 0..2 {
                let (mut up, mut down) = (theta, theta);
                up[i] += 1e-6;
                down[i] -= 1e-6;
                let fd = (prior.log_density(&up) - prior.log_density(&down)) / 2e-6;
                assert!((fd - g[i]).abs() < 1e-6, "{prior:?} {i}: {fd} vs {}", g[i]);
            }
        }
    }

    #[test]
    fn gaussian_density_is_normalised() {
        // Standard normal at 0: -0.5 ln(2 pi) = -0.9189385332046727.
        let p = Prior::Gaussian {
            mean: vec![0.0],
            std: 1.0,
        };
        assert!((p.log_density(&[0.0]) + 0.918_938_533_204_672_7).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let p = Prior::Gaussian {
            mean: vec![0.0],
            std: 0.0,
        };
        assert!(p.check(1).is_err());
        let p = Prior::Gaussian {
            mean: vec![0.0],
            std: 1.0,
        };
        assert!(p.check(2).is_err());
        assert!(Prior::None.check(7).is_ok());
    }
}
