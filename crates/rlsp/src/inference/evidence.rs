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

use super::InferenceProblem;
use crate::error::{Result, RlspError};
use crate::parallel::for_each_state;

/// ln sum exp of `x` (-inf for an empty or all -inf slice).
fn log_sum_exp(x: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = x.clone().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + x.map(|v| (v - max).exp()).sum::<f64>().ln()
}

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
        let (n, na, tau) = (mdp.n_states(), mdp.n_actions(), self.temperature);
        let evidence = |log_beta: &[f64]| {
            log_sum_exp(self.log_initial.iter().zip(log_beta).map(|(p, b)| p + b))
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
                2 * na,
                |s, v_out, b_out, scratch| {
                    let (q, reach) = scratch.split_at_mut(na);
                    for a in 0..na {
                        let row = mdp.successors(s, a);
                        q[a] = r[s] + row.iter().map(|(s2, p)| p * v[s2]).sum::<f64>();
                        // ln sum_s' P(s'|s,a) beta(s'), in two passes over the row.
                        let term = |(s2, p): (usize, f64)| {
                            if p > 0.0 {
                                p.ln() + b[s2]
                            } else {
                                f64::NEG_INFINITY
                            }
                        };
                        let max = row.iter().map(term).fold(f64::NEG_INFINITY, f64::max);
                        reach[a] = if max == f64::NEG_INFINITY {
                            max
                        } else {
                            max + row.iter().map(|e| (term(e) - max).exp()).sum::<f64>().ln()
                        };
                    }
                    let value = tau * log_sum_exp(q.iter().map(|x| x / tau));
                    v_out[0] = value;
                    b_out[0] = log_sum_exp(
                        q.iter()
                            .zip(reach.iter())
                            .map(|(qa, ra)| (qa - value) / tau + ra),
                    );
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
