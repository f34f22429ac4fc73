//! What the observation says about Alice's past (docs/model.md section 10):
//! the smoothed marginals p(s_t = s | s_0, theta) and the single most likely
//! past ending at s_0. Both come from one backward pass ([`Past`]), which
//! keeps O(H |S'|) numbers, S' being the states Alice can occupy at some
//! step of a past that ends at s_0 (the restriction of `reachable.rs`: 741
//! of the 1,047,552 states of `room/grid-64-8` with its known start).

use super::{Active, InferenceProblem};
use crate::error::{CoreError, Result};
use crate::mdp::TabularMdp;
use crate::parallel::for_each_state;

/// Most (H + 1) x |S'| entries the tables of the past may hold: 2^26, 512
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

/// The MDP a computation of the past runs on, with Alice's start, s_0 and
/// her horizon and temperature in its numbering.
#[derive(Clone, Copy)]
pub(super) struct View<'a> {
    pub(super) mdp: &'a TabularMdp,
    pub(super) log_initial: &'a [f64],
    pub(super) observed: usize,
    pub(super) horizon: usize,
    pub(super) temperature: f64,
    /// The full MDP's index of each state, `None` if `mdp` is the full MDP.
    pub(super) states: Option<&'a [u32]>,
}

impl View<'_> {
    /// The full MDP's index of state `s`.
    #[inline]
    pub(super) fn full_index(&self, s: usize) -> usize {
        self.states.map_or(s, |states| states[s] as usize)
    }

    /// The soft backup of state `s` with k steps to go from V^(k-1)
    /// (`v_prev`): writes ln pi^(k)(. | s) into `log_pi` and returns V^(k)(s).
    pub(super) fn soft_backup(
        &self,
        r: &[f64],
        v_prev: &[f64],
        s: usize,
        log_pi: &mut [f64],
    ) -> f64 {
        let tau = self.temperature;
        for (a, q) in log_pi.iter_mut().enumerate() {
            let expected: f64 = self
                .mdp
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
    /// numbers. Shared by [`Past`] (which keeps every step) and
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
            *lp += log_expect(self.mdp, s, a, b_prev);
        }
        (value, lse(scratch))
    }

    /// V^(k) and ln beta^(k) from V^(k-1) and ln beta^(k-1), every state in
    /// parallel blocks, V shifted to a minimum of 0 (a constant shift leaves
    /// every policy unchanged and keeps the numbers small at long horizons).
    ///
    /// # Errors
    /// [`CoreError::NonFinite`] if the value function overflows.
    pub(super) fn backward_step(
        &self,
        r: &[f64],
        prev: (&[f64], &[f64]),
        values: &mut [f64],
        log_beta: &mut [f64],
    ) -> Result<()> {
        let na = self.mdp.n_actions();
        for_each_state(values, 1, log_beta, 1, na, |s, v, b, scratch| {
            (v[0], b[0]) = self.backward_state(r, prev, s, scratch);
        });
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        if let Some(&bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "the value function (the reward is too large for this horizon)",
                value: bad,
            });
        }
        values.iter_mut().for_each(|v| *v -= min);
        Ok(())
    }
}

/// Alice's past at one theta: the soft values V^(k) and backward messages
/// ln beta^(k) for k = 0..=H steps to go, kept from one backward pass, from
/// which the marginals, the most likely past and the feature counts follow
/// ([`InferenceProblem::past`]).
pub struct Past<'a> {
    pub(super) view: View<'a>,
    pub(super) reward: Vec<f64>,
    /// `[k, s]`.
    pub(super) values: Vec<f64>,
    /// `[k, s]`.
    pub(super) log_beta: Vec<f64>,
    pub(super) log_z: f64,
}

/// The smoothed marginals on the states the past can occupy.
#[derive(Clone, Debug, PartialEq)]
pub struct Marginals {
    /// Full MDP indices of the columns, increasing.
    pub states: Vec<usize>,
    /// p(s_t = states\[j\] | s_0, theta), `[t, j]` for t = 0..=H (row 0 is the
    /// posterior over Alice's start, row H the point mass on s_0); each row
    /// sums to 1.
    pub probabilities: Vec<f64>,
}

impl Marginals {
    /// Step `t`'s (state, probability) pairs with positive probability.
    pub(crate) fn step(&self, t: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let m = self.states.len();
        self.states
            .iter()
            .zip(&self.probabilities[t * m..(t + 1) * m])
            .filter(|(_, &q)| q > 0.0)
            .map(|(&s, &q)| (s, q))
    }

    /// The `k` most probable states at step `t` with their probabilities,
    /// most probable first (the lower state index on ties); at t = 0 the
    /// posterior over Alice's start.
    pub fn most_likely(&self, t: usize, k: usize) -> Vec<(usize, f64)> {
        let mut states: Vec<(usize, f64)> = self.step(t).collect();
        states.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        states.truncate(k);
        states
    }

    /// The marginals as a dense `[t, s]` table over all `n_states` states.
    pub(crate) fn dense(&self, n_states: usize) -> Vec<f64> {
        let m = self.states.len();
        let steps = self.probabilities.len() / m.max(1);
        let mut out = vec![0.0; steps * n_states];
        for (t, row) in self.probabilities.chunks(m.max(1)).enumerate() {
            for (&s, &q) in self.states.iter().zip(row) {
                out[t * n_states + s] = q;
            }
        }
        out
    }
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

impl InferenceProblem<'_> {
    /// The MDP the past runs on: the restriction to the states reachable
    /// within H steps where the problem made one (exact: every quantity of
    /// the past lives there), else the full MDP.
    ///
    /// # Errors
    /// [`CoreError::Unreachable`] if s_0 is outside the restriction.
    pub(super) fn past_view(&self) -> Result<View<'_>> {
        let (horizon, temperature) = (self.horizon, self.temperature);
        Ok(match &self.active {
            Active::Restricted(r) => View {
                mdp: &r.mdp,
                log_initial: &r.log_initial,
                observed: r.observed.ok_or(CoreError::Unreachable { horizon })?,
                horizon,
                temperature,
                states: Some(&r.states),
            },
            Active::Full(_) => View {
                mdp: self.mdp(),
                log_initial: &self.log_initial,
                observed: self.observed_state,
                horizon,
                temperature,
                states: None,
            },
        })
    }

    /// Alice's past at `theta`: one backward pass whose tables give
    /// [`Past::marginals`], [`Past::most_likely_past`] and
    /// [`Past::feature_counts`].
    ///
    /// # Errors
    /// A bad theta, tables above [`MAX_PAST_ENTRIES`], an overflowing value
    /// function, and [`CoreError::Unreachable`] if p(s_0 | theta) = 0.
    pub fn past(&self, theta: &[f64]) -> Result<Past<'_>> {
        self.past_on(self.past_view()?, theta)
    }

    /// [`InferenceProblem::past`] on a given view of the MDP.
    pub(super) fn past_on<'b>(&self, view: View<'b>, theta: &[f64]) -> Result<Past<'b>> {
        self.mdp().check_theta(theta)?;
        let (n, h) = (view.mdp.n_states(), view.horizon);
        // Two (H + 1) x |S'| tables (and, for the most likely past, one back
        // pointer per step and state).
        let entries = (h + 1).saturating_mul(n);
        if entries > MAX_PAST_ENTRIES {
            return Err(CoreError::OutOfRange {
                what: "steps x states of the past's tables",
                bound: format!("at most {MAX_PAST_ENTRIES}; use a shorter horizon"),
                value: entries as f64,
            });
        }
        // V and ln beta, and the back pointers of the most likely past.
        crate::memory::check(
            &format!("the past's tables ({h} steps x {n} states)"),
            24 * entries as u128,
            "use a shorter horizon or a known start",
        )?;
        let reward = view.mdp.reward(theta)?;
        let mut values = vec![0.0; (h + 1) * n];
        let mut log_beta = vec![f64::NEG_INFINITY; (h + 1) * n];
        values[..n].copy_from_slice(&reward);
        log_beta[view.observed] = 0.0;
        for k in 1..=h {
            let (v_done, v_rest) = values.split_at_mut(k * n);
            let (b_done, b_rest) = log_beta.split_at_mut(k * n);
            let prev = (&v_done[(k - 1) * n..], &b_done[(k - 1) * n..]);
            view.backward_step(&reward, prev, &mut v_rest[..n], &mut b_rest[..n])?;
        }
        let terms: Vec<f64> = (0..n)
            .map(|s| view.log_initial[s] + log_beta[h * n + s])
            .collect();
        let log_z = self.reachable(lse(&terms))?;
        Ok(Past {
            view,
            reward,
            values,
            log_beta,
            log_z,
        })
    }

    /// The smoothed marginals p(s_t = s | s_0, theta), `[t, s]` for t = 0..=H
    /// over every state (row 0 is the posterior over Alice's start, row H
    /// the point mass on s_0); each row sums to 1. [`Past::marginals`] keeps
    /// only the states the past can occupy.
    ///
    /// # Errors
    /// As [`InferenceProblem::past`], and a dense table above
    /// [`MAX_PAST_ENTRIES`].
    pub fn posterior_marginals(&self, theta: &[f64]) -> Result<Vec<f64>> {
        let n = self.mdp().n_states();
        let entries = (self.horizon + 1).saturating_mul(n);
        if entries > MAX_PAST_ENTRIES {
            return Err(CoreError::OutOfRange {
                what: "steps x states of the dense marginals",
                bound: format!("at most {MAX_PAST_ENTRIES}; use a shorter horizon"),
                value: entries as f64,
            });
        }
        crate::memory::check(
            &format!(
                "the dense marginals ({} steps x {n} states)",
                self.horizon + 1
            ),
            8 * entries as u128,
            "use a shorter horizon, or Past::marginals for the states the past can occupy",
        )?;
        Ok(self.past(theta)?.marginals().dense(n))
    }

    /// The single most probable past (s_{-H}, a_{-H}, .., s_0) that ends at
    /// s_0 ([`Past::most_likely_past`]).
    ///
    /// # Errors
    /// As [`InferenceProblem::past`].
    pub fn most_likely_past(&self, theta: &[f64]) -> Result<MostLikelyPast> {
        self.past(theta)?.most_likely_past()
    }
}

impl Past<'_> {
    /// ln p(s_0 | theta).
    pub fn log_likelihood(&self) -> f64 {
        self.log_z
    }

    /// V^(k-1) and ln beta^(k-1), the tables step t = H - k reads.
    pub(super) fn next_rows(&self, k: usize) -> (&[f64], &[f64]) {
        let n = self.view.mdp.n_states();
        (
            &self.values[(k - 1) * n..k * n],
            &self.log_beta[(k - 1) * n..k * n],
        )
    }

    /// The smoothed marginals over the states the past can occupy.
    pub fn marginals(&self) -> Marginals {
        let view = &self.view;
        let (n, na, h) = (view.mdp.n_states(), view.mdp.n_actions(), view.horizon);
        let mut probabilities = vec![0.0; (h + 1) * n];
        let mut alpha = view.log_initial.to_vec();
        let mut pi = vec![0.0; na];
        for t in 0..=h {
            let k = h - t;
            for s in 0..n {
                probabilities[t * n + s] = (alpha[s] + self.log_beta[k * n + s] - self.log_z).exp();
            }
            if t < h {
                alpha = forward_step(view, &self.reward, self.next_rows(k).0, &alpha, &mut pi);
            }
        }
        Marginals {
            states: (0..n).map(|s| view.full_index(s)).collect(),
            probabilities,
        }
    }

    /// The single most probable past (s_{-H}, a_{-H}, .., s_0) that ends at
    /// s_0, by max-product along the same recursion (ties towards the lower
    /// state and action index).
    ///
    /// # Errors
    /// [`CoreError::Unreachable`] if no past ends at s_0.
    pub fn most_likely_past(&self) -> Result<MostLikelyPast> {
        let view = &self.view;
        let (mdp, h) = (view.mdp, view.horizon);
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        let mut delta = view.log_initial.to_vec();
        let mut back = vec![(u32::MAX, u32::MAX); h * n];
        let mut pi = vec![0.0; na];
        for t in 0..h {
            let v_prev = self.next_rows(h - t).0;
            let mut next = vec![f64::NEG_INFINITY; n];
            for (s, &d) in delta.iter().enumerate() {
                if d == f64::NEG_INFINITY {
                    continue;
                }
                view.soft_backup(&self.reward, v_prev, s, &mut pi);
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
        let log_probability = delta[view.observed];
        if log_probability == f64::NEG_INFINITY {
            return Err(CoreError::Unreachable { horizon: h });
        }
        let mut states = vec![view.observed];
        let mut actions = Vec::with_capacity(h);
        for t in (0..h).rev() {
            let (s, a) = back[t * n + states[states.len() - 1]];
            states.push(s as usize);
            actions.push(a as usize);
        }
        states.reverse();
        actions.reverse();
        Ok(MostLikelyPast {
            states: states.into_iter().map(|s| view.full_index(s)).collect(),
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
    view: &View<'_>,
    r: &[f64],
    v_prev: &[f64],
    alpha: &[f64],
    pi: &mut [f64],
) -> Vec<f64> {
    let mdp = view.mdp;
    let n = mdp.n_states();
    let mut max = vec![f64::NEG_INFINITY; n];
    let mut sum = vec![0.0; n];
    for s in (0..n).filter(|&s| alpha[s] > f64::NEG_INFINITY) {
        view.soft_backup(r, v_prev, s, pi);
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
