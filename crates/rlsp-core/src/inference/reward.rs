//! log p(s_0 | r) and its gradient with respect to a per-state reward r
//! of any form, not only r = Phi theta.
//!
//! The adjoint pass computes d log p / d r(s) = (1 / tau) sum_{k=1..H}
//! nu_k(s) before contracting it with the features (docs/model.md section
//! 3a), so this costs the same as the theta gradient less the contraction.
//! A reward model r = g_w(phi(s)) (a neural network, a nonlinear function
//! of the features) then trains by the chain rule: dL/dw = (dL/dr)^T dr/dw.

use super::InferenceProblem;
use crate::error::{CoreError, Result};

/// log p(s_0 | r) and its gradient with respect to the reward of every
/// state.
#[derive(Clone, Debug, PartialEq)]
pub struct RewardGradient {
    /// log p(s_0 | r) (no prior).
    pub log_likelihood: f64,
    /// d log p(s_0 | r) / d r(s), one entry per state of the MDP (0 for the
    /// states Alice cannot reach within the horizon).
    pub gradient: Vec<f64>,
}

impl InferenceProblem<'_> {
    /// log p(s_0 | r) for a reward `r` given per state, `[S]`.
    ///
    /// # Errors
    /// A reward of the wrong length or with non-finite entries, and as
    /// [`InferenceProblem::log_likelihood`].
    pub fn log_likelihood_of_reward(&self, reward: &[f64]) -> Result<f64> {
        self.log_likelihood_on(&self.active_reward(reward)?)
    }

    /// log p(s_0 | r) and d log p / d r, `[S]`, for a reward given per
    /// state: the adjoint pass without the contraction with the features.
    /// For r = Phi theta its contraction with the features is
    /// [`InferenceProblem::log_likelihood_gradient`]'s gradient.
    ///
    /// # Errors
    /// As [`InferenceProblem::log_likelihood_of_reward`].
    ///
    /// # Examples
    /// ```
    /// use rlsp_core::inference::{InferenceProblem, Initial, Prior};
    /// let mdp = rlsp_core::testing::random_mdp(3, 12, 3, 4, 2);
    /// let observed = rlsp_core::testing::reachable_state(&mdp, 0, 5);
    /// let ip = InferenceProblem::new(&mdp, observed, &Initial::Known(0), 5, 1.0, Prior::None)?;
    /// let reward: Vec<f64> = (0..12).map(|s| (s as f64).sin()).collect();
    /// let rg = ip.reward_gradient(&reward)?;
    /// assert_eq!(rg.gradient.len(), 12);
    /// assert!((rg.log_likelihood - ip.log_likelihood_of_reward(&reward)?).abs() < 1e-12);
    /// # Ok::<(), rlsp_core::CoreError>(())
    /// ```
    pub fn reward_gradient(&self, reward: &[f64]) -> Result<RewardGradient> {
        let (log_likelihood, weights) = self.adjoint_on(&self.active_reward(reward)?)?;
        let scale = 1.0 / self.temperature;
        let gradient = match &self.active {
            super::Active::Full(_) => weights.iter().map(|w| w * scale).collect(),
            super::Active::Restricted(r) => {
                let mut full = vec![0.0; self.mdp.n_states()];
                for (&s, w) in r.states.iter().zip(&weights) {
                    full[s as usize] = w * scale;
                }
                full
            }
        };
        Ok(RewardGradient {
            log_likelihood,
            gradient,
        })
    }

    /// The reward on the states the adjoint pass runs on, after checking
    /// it has one finite entry per state of the full MDP.
    fn active_reward(&self, reward: &[f64]) -> Result<Vec<f64>> {
        let n = self.mdp.n_states();
        if reward.len() != n {
            return Err(CoreError::OutOfRange {
                what: "the reward's length",
                bound: format!("{n}, one entry per state"),
                value: reward.len() as f64,
            });
        }
        if let Some(&r) = reward.iter().find(|r| !r.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "the reward",
                value: r,
            });
        }
        Ok(match &self.active {
            super::Active::Full(_) => reward.to_vec(),
            super::Active::Restricted(r) => r.states.iter().map(|&s| reward[s as usize]).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::inference::{GradientAlgorithm, InferenceProblem, Initial, Prior};
    use crate::testing::{random_mdp, random_mdp_within, reachable_state};

    fn problems() -> Vec<(crate::mdp::TabularMdp, usize, Initial, usize)> {
        let mut out = Vec::new();
        for seed in 0..4u64 {
            // Deterministic and stochastic dynamics, known and uniform starts.
            let mdp = random_mdp(seed, 14, 3, 3, 1 + (seed as usize % 2) * 2);
            let observed = reachable_state(&mdp, 0, 4);
            out.push((mdp.clone(), observed, Initial::Known(0), 4));
            out.push((mdp, observed, Initial::Uniform, 3));
        }
        // A banded MDP from a known start: the pass runs on the few states
        // Alice can reach (the restriction), the gradient is 0 elsewhere.
        let mdp = random_mdp_within(9, 200, 3, 3, 2, 2);
        let observed = reachable_state(&mdp, 0, 3);
        out.push((mdp, observed, Initial::Known(0), 3));
        out
    }

    #[test]
    fn reward_gradient_equals_central_differences() {
        let mut restricted = false;
        for (mdp, observed, start, h) in problems() {
            let ip = InferenceProblem::new(&mdp, observed, &start, h, 0.7, Prior::None).unwrap();
            let reward: Vec<f64> = (0..mdp.n_states())
                .map(|s| ((s * 7 + 3) as f64).sin())
                .collect();
            let rg = ip.reward_gradient(&reward).unwrap();
            restricted |= ip.n_active_states() < mdp.n_states();
            let eps = 1e-5;
            for s in 0..mdp.n_states() {
                let mut up = reward.clone();
                up[s] += eps;
                let mut down = reward.clone();
                down[s] -= eps;
                let fd = (ip.log_likelihood_of_reward(&up).unwrap()
                    - ip.log_likelihood_of_reward(&down).unwrap())
                    / (2.0 * eps);
                assert!(
                    (fd - rg.gradient[s]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "state {s}: adjoint {} vs central difference {fd}",
                    rg.gradient[s]
                );
            }
        }
        assert!(restricted, "no problem exercised the restricted pass");
    }

    #[test]
    fn contracted_with_the_features_it_is_the_theta_gradient() {
        for (mdp, observed, start, h) in problems() {
            let ip = InferenceProblem::new(&mdp, observed, &start, h, 1.0, Prior::None).unwrap();
            let theta = vec![0.5, -1.0, 0.25];
            let reward = mdp.reward(&theta).unwrap();
            let rg = ip.reward_gradient(&reward).unwrap();
            let lg = ip
                .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
                .unwrap();
            assert!((rg.log_likelihood - lg.log_likelihood).abs() < 1e-12);
            let features = mdp.features().to_dense();
            for f in 0..mdp.n_features() {
                let via_states: f64 = (0..mdp.n_states())
                    .map(|s| rg.gradient[s] * features[s * mdp.n_features() + f])
                    .sum();
                assert!((via_states - lg.gradient[f]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn a_reward_of_the_wrong_length_or_not_finite_is_refused() {
        let (mdp, observed, start, h) = problems().remove(0);
        let ip = InferenceProblem::new(&mdp, observed, &start, h, 1.0, Prior::None).unwrap();
        let short = ip.reward_gradient(&[0.0; 3]).unwrap_err().to_string();
        assert!(short.contains("one entry per state"), "{short}");
        let mut nan = vec![0.0; mdp.n_states()];
        nan[2] = f64::NAN;
        let bad = ip.log_likelihood_of_reward(&nan).unwrap_err().to_string();
        assert!(bad.contains("the reward must be finite"), "{bad}");
    }
}
