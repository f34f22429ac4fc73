//! The evidence log p(s_0 | theta, H) for every horizon H = 0..=M from one
//! pass (docs/model.md section 10): the curve a choice of Alice's horizon
//! H_A can be read from.
//!
//! Why one pass serves every horizon: Alice's policy k steps before s_0 is
//! the soft-optimal policy with k steps to go, pi^(k), which depends on k
//! and not on H (V^(0) = r; Q^(k) = r + P V^(k-1); pi^(k) = exp((Q^(k) -
//! V^(k)) / tau)). So the backward message beta^(k)(s) = p(s_0 is reached
//! k steps after s), beta^(0) = 1[s = s_0], beta^(k) = sum_a pi^(k)(a|s)
//! sum_s' P(s'|s,a) beta^(k-1)(s'), is the same whatever H is, and
//! p(s_0 | theta, H) = sum_s p_start(s) beta^(H)(s). V^(k) and beta^(k)
//! both run forward in k, so the pass keeps two vectors of each.

use super::past::lse;
use super::InferenceProblem;
use crate::error::{Result, RlspError};
use crate::parallel::for_each_state;

impl InferenceProblem<'_> {
    /// log p(s_0 | theta, H) for H = 0..=`max_horizon`, with this problem's
    /// start distribution and temperature (its own horizon is not used),
    /// `-inf` where s_0 cannot be reached in exactly H steps. One pass over
    /// the whole MDP: time O(max_horizon nnz(P)), memory O(|S| |A|).
    /// Entry H equals [`InferenceProblem::log_likelihood`] of the same
    /// problem with horizon H (a test checks it).
    ///
    /// # Errors
    /// A bad theta, a horizon above [`crate::planning::MAX_HORIZON`], and a
    /// value function that overflows.
    pub fn horizon_evidence(&self, theta: &[f64], max_horizon: usize) -> Result<Vec<f64>> {
        crate::planning::check_horizon(max_horizon)?;
        let mdp = self.mdp();
        let r = mdp.reward(theta)?;
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        let mut terms = vec![0.0; n];
        let mut evidence = |log_beta: &[f64]| {
            for ((t, p), b) in terms.iter_mut().zip(&self.log_initial).zip(log_beta) {
                *t = p + b;
            }
            lse(&terms)
        };
        let mut values = r.clone();
        let mut log_beta: Vec<f64> = (0..n)
            .map(|s| {
                if s == self.observed_state {
                    0.0
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect();
        let mut out = Vec::with_capacity(max_horizon + 1);
        out.push(evidence(&log_beta));
        let (mut next_values, mut next_beta) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..max_horizon {
            let (v, b) = (&values, &log_beta);
            for_each_state(
                &mut next_values,
                1,
                &mut next_beta,
                1,
                na,
                |s, v_out, b_out, scratch| {
                    (v_out[0], b_out[0]) = self.backward_state(&r, (v, b), s, scratch);
                },
            );
            if let Some(&bad) = next_values.iter().find(|v| !v.is_finite()) {
                return Err(RlspError::NonFinite {
                    what: "the value function (the reward is too large for this horizon)",
                    value: bad,
                });
            }
            // Shifting V by a constant leaves every policy as it is and
            // keeps the numbers small at long horizons.
            let min = next_values.iter().copied().fold(f64::INFINITY, f64::min);
            next_values.iter_mut().for_each(|v| *v -= min);
            std::mem::swap(&mut values, &mut next_values);
            std::mem::swap(&mut log_beta, &mut next_beta);
            out.push(evidence(&log_beta));
        }
        Ok(out)
    }
}
