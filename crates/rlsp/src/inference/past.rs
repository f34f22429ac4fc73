//! What the observation says about Alice's past (docs/model.md section 10):
//! the smoothed marginals p(s_t = s | s_0, theta) and the single most likely
//! past ending at s_0. Both keep O(H |S|) numbers: the soft values and
//! backward messages of every step, plus (for the most likely past) one
//! back pointer per step and state.

use super::InferenceProblem;
use crate::error::{Result, RlspError};
use crate::mdp::TabularMdp;

/// Most (H + 1) x |S| entries the tables of the past may hold: 2^26, 512
/// MiB per table.
pub const MAX_PAST_ENTRIES: usize = 1 << 26;

/// ln sum exp over `x`, -inf if empty or all -inf.
pub(super) fn lse(x: &[f64]) -> f64 {
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + x.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
}

/// The soft values V^(k) and backward messages ln beta^(k) for k = 0..=H
/// steps to go, `[k, s]` each (the recursion of `horizon_evidence`, kept).
pub(super) struct Backward {
    pub(super) values: Vec<f64>,
    pub(super) log_beta: Vec<f64>,
}

/// The most likely past: states s_{-H}..s_0 and the actions between them.
#[derive(Clone, Debug, PartialEq)]
pub struct MostLikelyPast {
    /// H + 1 states, Alice's start first, s_0 last.
    pub states: Vec<usize>,
    /// H actions.
    pub actions: Vec<usize>,
    /// ln p(s_{-H}, a_{-H}, .., s_0 | theta): the joint probability of this
    /// past (start, policy and dynamics), not conditioned on s_0.
    pub log_probability: f64,
}

/// ln sum_s' P(s'|s,a) exp(x(s')) over one row, in two passes (-inf if no
/// successor has positive probability and finite x).
pub(super) fn log_expect(mdp: &TabularMdp, s: usize, a: usize, x: &[f64]) -> f64 {
    let term = |(s2, p): (usize, f64)| {
        if p > 0.0 {
            p.ln() + x[s2]
        } else {
            f64::NEG_INFINITY
        }
    };
    let row = mdp.successors(s, a);
    let max = row.iter().map(term).fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + row.iter().map(|e| (term(e) - max).exp()).sum::<f64>().ln()
}

impl InferenceProblem<'_> {
    /// The soft backup of state `s` with k steps to go from V^(k-1)
    /// (`v_prev`): writes ln pi^(k)(. | s) into `log_pi` and returns V^(k)(s).
    pub(super) fn soft_backup(
        &self,
        r: &[f64],
        v_prev: &[f64],
        s: usize,
        log_pi: &mut [f64],
    ) -> f64 {
        let mdp = self.mdp();
        let tau = self.temperature;
        for (a, q) in log_pi.iter_mut().enumerate() {
            let expected: f64 = mdp
                .successors(s, a)
                .iter()
                .map(|(s2, p)| p * v_prev[s2])
                .sum();
            *q = (r[s] + expected) / tau;
        }
        let norm = lse(log_pi);
        log_pi.iter_mut().for_each(|x| *x -= norm);
        tau * norm
    }

    /// One step of the backward recursion for state `s`: returns (V^(k)(s),
    /// ln beta^(k)(s)) from V^(k-1) and ln beta^(k-1); `scratch` holds |A|
    /// numbers. Shared by [`Self::backward`] (which keeps every step) and
    /// `horizon_evidence` (which keeps two).
    pub(super) fn backward_state(
        &self,
        r: &[f64],
        (v_prev, b_prev): (&[f64], &[f64]),
        s: usize,
        scratch: &mut [f64],
    ) -> (f64, f64) {
        let value = self.soft_backup(r, v_prev, s, scratch);
        for (a, lp) in scratch.iter_mut().enumerate() {
            *lp += log_expect(self.mdp(), s, a, b_prev);
        }
        (value, lse(scratch))
    }

    pub(super) fn backward(&self, r: &[f64]) -> Result<Backward> {
        let (mdp, h) = (self.mdp(), self.horizon);
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        // Two (H + 1) x |S| tables (and, for the most likely past, one back
        // pointer per step and state).
        let entries = (h + 1).saturating_mul(n);
        if entries > MAX_PAST_ENTRIES {
            return Err(RlspError::OutOfRange {
                what: "steps x states of the past's tables",
                bound: format!("at most {MAX_PAST_ENTRIES}; use a shorter horizon"),
                value: entries as f64,
            });
        }
        let mut values = vec![0.0; (h + 1) * n];
        let mut log_beta = vec![f64::NEG_INFINITY; (h + 1) * n];
        values[..n].copy_from_slice(r);
        log_beta[self.observed_state] = 0.0;
        let mut pi = vec![0.0; na];
        for k in 1..=h {
            let (done, rest) = values.split_at_mut(k * n);
            let v_prev = &done[(k - 1) * n..];
            let (b_done, b_rest) = log_beta.split_at_mut(k * n);
            let b_prev = &b_done[(k - 1) * n..];
            for s in 0..n {
                (rest[s], b_rest[s]) = self.backward_state(r, (v_prev, b_prev), s, &mut pi);
            }
            // A constant shift of V leaves every policy unchanged and keeps
            // the numbers small.
            let min = rest[..n].iter().copied().fold(f64::INFINITY, f64::min);
            if !min.is_finite() {
                return Err(RlspError::NonFinite {
                    what: "the value function (the reward is too large for this horizon)",
                    value: min,
                });
            }
            rest[..n].iter_mut().for_each(|v| *v -= min);
        }
        Ok(Backward { values, log_beta })
    }

    /// ln p(s_0 | theta) from the backward messages.
    ///
    /// # Errors
    /// [`RlspError::Unreachable`] if it is -inf.
    pub(super) fn log_evidence(&self, b: &Backward) -> Result<f64> {
        let n = self.mdp().n_states();
        let h = self.horizon;
        let terms: Vec<f64> = (0..n)
            .map(|s| self.log_initial[s] + b.log_beta[h * n + s])
            .collect();
        self.reachable(lse(&terms))
    }

    /// The smoothed marginals p(s_t = s | s_0, theta), `[t, s]` for t = 0..=H
    /// (row 0 is the posterior over Alice's start, row H the point mass on
    /// s_0); each row sums to 1.
    ///
    /// # Errors
    /// A bad theta, an overflowing value function, and
    /// [`RlspError::Unreachable`] if p(s_0 | theta) = 0.
    pub fn posterior_marginals(&self, theta: &[f64]) -> Result<Vec<f64>> {
        let mdp = self.mdp();
        let r = mdp.reward(theta)?;
        let b = self.backward(&r)?;
        let (n, na, h) = (mdp.n_states(), mdp.n_actions(), self.horizon);
        let log_z = self.log_evidence(&b)?;
        let mut out = vec![0.0; (h + 1) * n];
        let mut alpha = self.log_initial.clone();
        let mut pi = vec![0.0; na];
        for t in 0..=h {
            let k = h - t;
            for s in 0..n {
                out[t * n + s] = (alpha[s] + b.log_beta[k * n + s] - log_z).exp();
            }
            if t == h {
                break;
            }
            alpha = forward_step(
                self,
                mdp,
                &r,
                &b.values[(k - 1) * n..k * n],
                &alpha,
                &mut pi,
            );
        }
        Ok(out)
    }

    /// The single most probable past (s_{-H}, a_{-H}, .., s_0) that ends at
    /// s_0, by max-product along the same recursion (ties towards the lower
    /// state and action index).
    ///
    /// # Errors
    /// As [`InferenceProblem::posterior_marginals`].
    pub fn most_likely_past(&self, theta: &[f64]) -> Result<MostLikelyPast> {
        let mdp = self.mdp();
        let r = mdp.reward(theta)?;
        let b = self.backward(&r)?;
        let (n, na, h) = (mdp.n_states(), mdp.n_actions(), self.horizon);
        let mut delta = self.log_initial.clone();
        let mut back = vec![(u32::MAX, u32::MAX); h * n];
        let mut pi = vec![0.0; na];
        for t in 0..h {
            let v_prev = &b.values[(h - t - 1) * n..(h - t) * n];
            let mut next = vec![f64::NEG_INFINITY; n];
            for (s, &d) in delta.iter().enumerate() {
                if d == f64::NEG_INFINITY {
                    continue;
                }
                self.soft_backup(&r, v_prev, s, &mut pi);
                for (a, lp) in pi.iter().enumerate() {
                    for (s2, p) in mdp.successors(s, a).iter() {
                        let x = d + lp + p.ln();
                        if p > 0.0 && x > next[s2] {
                            next[s2] = x;
                            back[t * n + s2] = (s as u32, a as u32);
                        }
                    }
                }
            }
            delta = next;
        }
        let log_probability = delta[self.observed_state];
        self.reachable(log_probability)?;
        let mut states = vec![self.observed_state];
        let mut actions = Vec::with_capacity(h);
        for t in (0..h).rev() {
            let (s, a) = back[t * n + states[states.len() - 1]];
            states.push(s as usize);
            actions.push(a as usize);
        }
        states.reverse();
        actions.reverse();
        Ok(MostLikelyPast {
            states,
            actions,
            log_probability,
        })
    }
}

/// ln alpha_{t+1}(s') = ln sum_{s,a} alpha_t(s) pi(a|s) P(s'|s,a), with the
/// policy of the step from V^(k-1) (`v_prev`), accumulated in log space in
/// one pass (a running maximum per successor, the sum rescaled when it
/// rises).
pub(super) fn forward_step(
    ip: &InferenceProblem<'_>,
    mdp: &TabularMdp,
    r: &[f64],
    v_prev: &[f64],
    alpha: &[f64],
    pi: &mut [f64],
) -> Vec<f64> {
    let n = mdp.n_states();
    let mut max = vec![f64::NEG_INFINITY; n];
    let mut sum = vec![0.0; n];
    for s in (0..n).filter(|&s| alpha[s] > f64::NEG_INFINITY) {
        ip.soft_backup(r, v_prev, s, pi);
        for (a, lp) in pi.iter().enumerate() {
            for (s2, p) in mdp.successors(s, a).iter().filter(|&(_, p)| p > 0.0) {
                let x = alpha[s] + lp + p.ln();
                if x > max[s2] {
                    sum[s2] = sum[s2] * (max[s2] - x).exp() + 1.0;
                    max[s2] = x;
                } else {
                    sum[s2] += (x - max[s2]).exp();
                }
            }
        }
    }
    (0..n)
        .map(|s| {
            if max[s] == f64::NEG_INFINITY {
                max[s]
            } else {
                max[s] + sum[s].ln()
            }
        })
        .collect()
}
