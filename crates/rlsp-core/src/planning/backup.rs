//! The backward steps of value iteration and policy evaluation.
//!
//! Both need E[V(s') | s, a] for every pair. For a stochastic MDP, whose
//! pairs share successor rows, it is summed once per stored row (in the
//! row's order, so each pair gets the very number its own row would give)
//! and then read per pair: `apples/default`'s 46,464 pairs share 8,008
//! rows.

use super::Reward;
use crate::error::{Result, RlspError};
use crate::mdp::TabularMdp;
use crate::parallel::{for_each_row, for_each_state};

/// V(s') for the successors of every pair: the values, and for a
/// stochastic MDP their expectation under each stored row.
struct Future<'a> {
    values: &'a [f64],
    /// Pair -> row, and E[V] per row.
    by_row: Option<(&'a [u32], &'a [f64])>,
}

impl<'a> Future<'a> {
    /// Sums each stored row of a stochastic `mdp` once into `scratch`
    /// when there are at most `max_rows` (otherwise each pair that is read
    /// sums its own row: fewer sums when few pairs share a row).
    fn new(
        mdp: &'a TabularMdp,
        values: &'a [f64],
        scratch: &'a mut Vec<f64>,
        max_rows: usize,
    ) -> Self {
        let by_row = mdp.pair_rows_within(max_rows).map(|moves| {
            scratch.resize(mdp.n_rows(), 0.0);
            for_each_row(scratch, 1, 0, |i, e, _| {
                e[0] = expectation(mdp.stored_row(i), values);
            });
            (moves, &scratch[..])
        });
        Self { values, by_row }
    }

    /// E[V(s') | sa].
    #[inline(always)]
    fn expected(&self, mdp: &TabularMdp, sa: usize) -> f64 {
        match self.by_row {
            Some((moves, e)) => e[moves[sa] as usize],
            None => expectation(mdp.successors_of_pair(sa), self.values),
        }
    }
}

/// sum_s' p(s') x(s') over a row, in its order.
#[inline(always)]
fn expectation(row: crate::mdp::Row<'_>, x: &[f64]) -> f64 {
    row.iter().map(|(s2, p)| p * x[s2]).sum()
}

/// Q(s, a) = r + r(s, a) + sum_s' P(s'|s,a) V(s') for every action, into
/// `q`.
#[inline]
fn q_values(
    mdp: &TabularMdp,
    s: usize,
    r: f64,
    per_action: Option<&[f64]>,
    future: &Future<'_>,
    q: &mut [f64],
) {
    let na = q.len();
    for (a, qa) in q.iter_mut().enumerate() {
        *qa = r + future.expected(mdp, s * na + a);
    }
    // Added after, not inside the sum above, so that the rewards without
    // an action part keep their rounding.
    if let Some(ra) = per_action {
        q.iter_mut().zip(ra).for_each(|(q, r)| *q += r);
    }
}

/// One state's backup from its Q-values: writes ln pi(.|s) into `log_pi`
/// (all -inf on entry) and returns V(s), the soft maximum at temperature
/// `tau` or, at tau = 0, the maximum with the first best action chosen.
#[inline]
fn backup(q: &[f64], tau: f64, log_pi: &mut [f64]) -> f64 {
    if tau == 0.0 {
        let mut best = 0;
        for a in 1..q.len() {
            if q[a] > q[best] {
                best = a;
            }
        }
        log_pi[best] = 0.0;
        q[best]
    } else {
        let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let total: f64 = q.iter().map(|&x| ((x - max) / tau).exp()).sum();
        let ln_total = total.ln();
        // ln pi = (Q - max) / tau - ln total, not (Q - V) / tau: where
        // tau ln total is below the rounding step of max, V rounds to max
        // and tied actions would each get 1.
        for (lp, &x) in log_pi.iter_mut().zip(q.iter()) {
            *lp = (x - max) / tau - ln_total;
        }
        max + tau * ln_total
    }
}

/// One step of policy evaluation: next(s) = r(s) + sum_a pi(a|s) sum_s'
/// P(s'|s,a) future(s'), with pi's rows from `row`; `scratch` holds the
/// expectations per stored row.
pub(super) fn evaluation_step<'p>(
    mdp: &TabularMdp,
    row: impl Fn(usize) -> &'p [f64] + Sync,
    reward: &[f64],
    future: &[f64],
    next: &mut [f64],
    scratch: &mut Vec<f64>,
) {
    let na = mdp.n_actions();
    // A hard policy reads one pair per state: with up to two rows per
    // state the shared sums cost it at most twice its own, and save a
    // soft policy up to |A| / 2 of them.
    let future = Future::new(mdp, future, scratch, 2 * mdp.n_states());
    for_each_row(next, 1, 0, |s, v, _| {
        let expected: f64 = row(s)
            .iter()
            .enumerate()
            .filter(|(_, &p)| p > 0.0)
            .map(|(a, &p)| p * future.expected(mdp, s * na + a))
            .sum();
        v[0] = reward[s] + expected;
    });
}

/// One step of soft (or hard) value iteration: ln pi_t into `log_step`
/// (`[s, a]`) and V_t into `next_values` from V_{t+1} (`future`), with the
/// step's state rewards `r`; shared by [`super::value_iteration`] and the
/// one-pass return of `planned.rs`. `scratch` holds the expectations per
/// stored row.
///
/// # Errors
/// [`RlspError::NonFinite`] if a value overflows.
pub(super) fn backup_step(
    mdp: &TabularMdp,
    (reward, r): (&Reward<'_>, &[f64]),
    future: &[f64],
    temperature: f64,
    log_step: &mut [f64],
    next_values: &mut [f64],
    scratch: &mut Vec<f64>,
) -> Result<()> {
    let n_actions = mdp.n_actions();
    let future = Future::new(mdp, future, scratch, mdp.n_states() * n_actions);
    for_each_state(
        log_step,
        n_actions,
        next_values,
        1,
        n_actions,
        |s, log_pi, v, q| {
            q_values(mdp, s, r[s], reward.actions(s, n_actions), &future, q);
            v[0] = backup(q, temperature, log_pi);
        },
    );
    match next_values.iter().find(|v| !v.is_finite()) {
        Some(&v) => Err(RlspError::NonFinite {
            what: "the value function (the reward is too large for this horizon)",
            value: v,
        }),
        None => Ok(()),
    }
}
