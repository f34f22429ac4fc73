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
//!
//! Only the states reachable within M steps of a start matter, and only of
//! a start that reaches s_0 within M steps (the others have beta^(H) = 0
//! for every H <= M): entry H reads beta^(H) on those starts, and by
//! induction V^(k) and beta^(k) at a state d steps from them are exact when
//! d <= M - k, which needs only states at most M steps away. So the pass
//! runs on that cone when it is less than half of the MDP (its edge
//! states, first reached at step M, get self-loops that no exact number
//! reads), with the other starts' probability kept out of the sums.

use super::past::{lse, View};
use super::reachable::{evidence_cone, sub_mdp};
use super::InferenceProblem;
use crate::error::Result;

impl InferenceProblem<'_> {
    /// log p(s_0 | theta, H) for H = 0..=`max_horizon`, with this problem's
    /// start distribution and temperature (its own horizon is not used),
    /// `-inf` where s_0 cannot be reached in exactly H steps. One pass over
    /// the states reachable within `max_horizon` steps: time
    /// O(max_horizon nnz(P)), memory O(|S| |A|).
    /// Entry H equals [`InferenceProblem::log_likelihood`] of the same
    /// problem with horizon H (a test checks it).
    ///
    /// # Errors
    /// A bad theta, a horizon above [`crate::planning::MAX_HORIZON`], and a
    /// value function that overflows.
    pub fn horizon_evidence(&self, theta: &[f64], max_horizon: usize) -> Result<Vec<f64>> {
        crate::planning::check_horizon(max_horizon)?;
        let full = self.mdp();
        full.check_theta(theta)?;
        let cone = evidence_cone(full, &self.log_initial, self.observed_state, max_horizon);
        let restricted = match &cone {
            // No start reaches s_0 within max_horizon steps.
            Some((states, _)) if states.is_empty() => {
                return Ok(vec![f64::NEG_INFINITY; max_horizon + 1])
            }
            Some((states, log_initial)) => {
                let (mdp, index) = sub_mdp(full, states)?;
                Some((mdp, index[self.observed_state], log_initial))
            }
            None => None,
        };
        let view = match &restricted {
            Some((_, u32::MAX, _)) => return Ok(vec![f64::NEG_INFINITY; max_horizon + 1]),
            Some((mdp, observed, log_initial)) => View {
                mdp,
                log_initial,
                observed: *observed as usize,
                horizon: max_horizon,
                temperature: self.temperature,
                states: cone.as_ref().map(|(states, _)| states.as_slice()),
            },
            None => View {
                mdp: full,
                log_initial: &self.log_initial,
                observed: self.observed_state,
                horizon: max_horizon,
                temperature: self.temperature,
                states: None,
            },
        };
        evidence_pass(&view, theta)
    }
}

/// The pass of [`InferenceProblem::horizon_evidence`] on `view`.
fn evidence_pass(view: &View<'_>, theta: &[f64]) -> Result<Vec<f64>> {
    let r = view.mdp.reward(theta)?;
    let n = view.mdp.n_states();
    let mut terms = vec![0.0; n];
    let mut evidence = |log_beta: &[f64]| {
        for ((t, p), b) in terms.iter_mut().zip(view.log_initial).zip(log_beta) {
            *t = p + b;
        }
        lse(&terms)
    };
    let mut values = r.clone();
    let mut log_beta = vec![f64::NEG_INFINITY; n];
    log_beta[view.observed] = 0.0;
    let mut out = Vec::with_capacity(view.horizon + 1);
    out.push(evidence(&log_beta));
    let (mut next_values, mut next_beta) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..view.horizon {
        view.backward_step(&r, (&values, &log_beta), &mut next_values, &mut next_beta)?;
        std::mem::swap(&mut values, &mut next_values);
        std::mem::swap(&mut log_beta, &mut next_beta);
        out.push(evidence(&log_beta));
    }
    Ok(out)
}
