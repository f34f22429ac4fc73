//! The backward steps of value iteration and policy evaluation.
//!
//! Both need E[V(s') | s, a] for every pair. For a stochastic MDP, whose
//! pairs share successor rows, it is summed once per stored row (in the
//! row's order, so each pair gets the very number its own row would give)
//! and then read per pair: `apples/default`'s 46,464 pairs share 8,008
//! rows.

use super::Reward;
use crate::error::{CoreError, Result};
use crate::mdp::Csr;
use crate::mdp::TabularMdp;
use crate::parallel::{blocks_of_one, blocks_of_two, for_each_row, for_each_state};
use crate::simd_math::{exp_into, ln_into};

/// V(s') for the successors of every pair: the values, and for a
/// stochastic MDP their expectation under each stored row.
enum Future<'a> {
    /// A deterministic MDP: V of the pair's successor (`[s, a] -> s'`).
    Successor { next: &'a [u32], values: &'a [f64] },
    /// E[V] summed once per stored row, read through pair -> row.
    Shared {
        moves: &'a [u32],
        expected: &'a [f64],
    },
    /// Each pair that is read sums its own row.
    Own {
        moves: &'a [u32],
        rows: &'a Csr,
        values: &'a [f64],
    },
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
        let Some(nature) = mdp.nature_rows() else {
            let next = mdp
                .deterministic_successors()
                .expect("an MDP without nature's rows is deterministic");
            return Self::Successor { next, values };
        };
        let moves = &mdp
            .factorisation()
            .expect("a stochastic MDP is factored")
            .moves[..];
        if nature.n_rows() > max_rows {
            return Self::Own {
                moves,
                rows: nature,
                values,
            };
        }
        scratch.resize(nature.n_rows(), 0.0);
        blocks_of_one(scratch, 1, |first, e| {
            row_expectations(nature, values, first, e)
        });
        Self::Shared {
            moves,
            expected: &scratch[..],
        }
    }

    /// E[V(s') | sa]. (A deterministic successor's V is read as it is:
    /// 1 x V, the sum over its one-entry row, is the same number.)
    #[inline(always)]
    fn expected(&self, sa: usize) -> f64 {
        match *self {
            Self::Successor { next, values } => values[next[sa] as usize],
            Self::Shared { moves, expected } => expected[moves[sa] as usize],
            Self::Own {
                moves,
                rows,
                values,
            } => expectation(rows.probability_row(moves[sa] as usize), values),
        }
    }
}

/// sum_s' p(s') x(s') over a row's successors and probabilities, in its
/// order.
#[inline(always)]
fn expectation((next, probs): (&[u32], &[f64]), x: &[f64]) -> f64 {
    next.iter()
        .zip(probs)
        .map(|(&s2, p)| p * x[s2 as usize])
        .sum()
}

/// Rows at most this long are summed without a branch on their length.
const SHORT_ROW: usize = 4;

/// `KEEP[len][k]`: 1 where term k of a row of `len` entries is kept, 0
/// past its end.
const KEEP: [[f64; SHORT_ROW]; SHORT_ROW + 1] = {
    let mut keep = [[0.0; SHORT_ROW]; SHORT_ROW + 1];
    let mut len = 0;
    while len <= SHORT_ROW {
        let mut k = 0;
        while k < len {
            keep[len][k] = 1.0;
            k += 1;
        }
        len += 1;
    }
    keep
};

/// E[x] under rows `first..first + out.len()` of `rows` into `out`, each
/// as [`expectation`] sums it. A loop whose length changes from row to row
/// mispredicts its exit about once a row, which cost more than the sums:
/// rows of up to [`SHORT_ROW`] entries are summed over a fixed
/// [`SHORT_ROW`] terms instead, those past the row's end read (from the
/// next rows) and multiplied by 0. (The values are finite, so each such
/// term is a zero; the only bits this can change are a zero sum's sign.)
fn row_expectations(rows: &Csr, x: &[f64], first: usize, out: &mut [f64]) {
    let (next, probs) = (&rows.indices[..], &rows.probs[..]);
    let offsets = &rows.offsets[first..=first + out.len()];
    for (e, bounds) in out.iter_mut().zip(offsets.windows(2)) {
        let (lo, hi) = (bounds[0] as usize, bounds[1] as usize);
        *e = match (next.get(lo..lo + SHORT_ROW), probs.get(lo..lo + SHORT_ROW)) {
            (Some(n), Some(p)) if hi - lo <= SHORT_ROW => {
                let keep = &KEEP[hi - lo];
                let mut sum = p[0] * x[n[0] as usize];
                for k in 1..SHORT_ROW {
                    sum += p[k] * x[n[k] as usize] * keep[k];
                }
                sum
            }
            _ => expectation((&next[lo..hi], &probs[lo..hi]), x),
        };
    }
}

/// Q(s, a) = r + r(s, a) + sum_s' P(s'|s,a) V(s') for every action, into
/// `q`.
#[inline]
fn q_values(s: usize, r: f64, per_action: Option<&[f64]>, future: &Future<'_>, q: &mut [f64]) {
    let na = q.len();
    for (a, qa) in q.iter_mut().enumerate() {
        *qa = r + future.expected(s * na + a);
    }
    // Added after, not inside the sum above, so that the rewards without
    // an action part keep their rounding.
    if let Some(ra) = per_action {
        q.iter_mut().zip(ra).for_each(|(q, r)| *q += r);
    }
}

/// One state's backup from its Q-values: writes ln pi(.|s) into every
/// entry of `log_pi` and returns V(s), the soft maximum at temperature
/// `tau` or, at tau = 0, the maximum with the first best action chosen
/// (ln pi 0 for it, -inf for the others).
#[inline]
fn backup(q: &[f64], tau: f64, log_pi: &mut [f64]) -> f64 {
    if tau == 0.0 {
        let mut best = 0;
        for a in 1..q.len() {
            if q[a] > q[best] {
                best = a;
            }
        }
        log_pi.fill(f64::NEG_INFINITY);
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

/// A soft step's entry holds ln pi instead of pi where ln pi is below
/// this (pi may be subnormal or 0 there: [`super::policy`] keeps such
/// logarithms aside); elsewhere pi is a normal number.
pub(super) const SOFT_LOG_BELOW: f64 = -700.0;

/// pi from a soft step's entry ([`SOFT_LOG_BELOW`]): the entry itself, or
/// e^entry where the entry is ln pi (a negative number).
#[inline(always)]
pub(super) fn soft_probability(entry: f64) -> f64 {
    if entry < 0.0 {
        entry.exp()
    } else {
        entry
    }
}

/// Pairs a soft backup takes through one vectorised `exp`: the states of
/// a batch are `SOFT_BATCH / |A|` (a single state's actions with more
/// actions than this go through [`backup`] one `exp` at a time).
const SOFT_BATCH: usize = 256;

/// A soft backup (tau > 0) over blocks of states: [`backup`]'s arithmetic,
/// number for number, with its `exp` and `ln` taken over a batch of
/// states at a time by [`crate::simd_math`] (within an ulp of libm's)
/// instead of one call per pair: libm's calls were half of soft value
/// iteration's time.
struct SoftStep<'r, 'f> {
    rewards: (&'r Reward<'r>, &'r [f64]),
    future: &'f Future<'f>,
    temperature: f64,
    n_actions: usize,
}

impl SoftStep<'_, '_> {
    /// ln pi(.|s) into `log_pi` (`[s, a]`) and V(s) into `v` for the
    /// states `first..first + v.len()`.
    fn block(&self, first: usize, log_pi: &mut [f64], v: &mut [f64]) {
        // Compiled for each kind of future, read once per pair.
        match *self.future {
            Future::Successor { next, values } => {
                self.block_with(first, log_pi, v, |sa| values[next[sa] as usize]);
            }
            Future::Shared { moves, expected } => {
                self.block_with(first, log_pi, v, |sa| expected[moves[sa] as usize]);
            }
            Future::Own { .. } => self.block_with(first, log_pi, v, |sa| self.future.expected(sa)),
        }
    }

    /// [`SoftStep::block`] with E[V(s') | sa] from `expected`.
    #[inline(always)]
    fn block_with(
        &self,
        first: usize,
        log_pi: &mut [f64],
        v: &mut [f64],
        expected: impl Fn(usize) -> f64,
    ) {
        // Compiled for each small action count: with |A| a constant, the
        // per-state loops unroll (they were a third of the block's work).
        match self.n_actions {
            2 => self.block_of::<2>(first, log_pi, v, expected),
            3 => self.block_of::<3>(first, log_pi, v, expected),
            4 => self.block_of::<4>(first, log_pi, v, expected),
            5 => self.block_of::<5>(first, log_pi, v, expected),
            6 => self.block_of::<6>(first, log_pi, v, expected),
            8 => self.block_of::<8>(first, log_pi, v, expected),
            _ => self.block_of::<0>(first, log_pi, v, expected),
        }
    }

    /// [`SoftStep::block_with`] for `NA` actions (0: any number).
    #[inline(always)]
    fn block_of<const NA: usize>(
        &self,
        first: usize,
        log_pi: &mut [f64],
        v: &mut [f64],
        expected: impl Fn(usize) -> f64,
    ) {
        let na = if NA == 0 { self.n_actions } else { NA };
        let tau = self.temperature;
        let per_batch = SOFT_BATCH / na;
        let mut weights = [0.0; SOFT_BATCH];
        let (mut maxima, mut totals, mut ln_totals) =
            ([0.0; SOFT_BATCH], [0.0; SOFT_BATCH], [0.0; SOFT_BATCH]);
        for (k, (log_pi, v)) in log_pi
            .chunks_mut(per_batch * na)
            .zip(v.chunks_mut(per_batch))
            .enumerate()
        {
            let states = v.len();
            let s0 = first + k * per_batch;
            // (Q - max) / tau per pair, kept in `log_pi`.
            for (i, q) in log_pi.chunks_exact_mut(na).enumerate() {
                let (reward, r) = self.rewards;
                let s = s0 + i;
                // As `q_values` adds them.
                for (a, qa) in q.iter_mut().enumerate() {
                    *qa = r[s] + expected(s * na + a);
                }
                if let Some(ra) = reward.actions(s, na) {
                    q.iter_mut().zip(ra).for_each(|(q, r)| *q += r);
                }
                let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                // x / 1 is x: the division (a third of this loop) is
                // skipped at the usual temperature, with the same bits.
                if tau == 1.0 {
                    q.iter_mut().for_each(|x| *x -= max);
                } else {
                    q.iter_mut().for_each(|x| *x = (*x - max) / tau);
                }
                maxima[i] = max;
            }
            let weights = &mut weights[..states * na];
            exp_into(log_pi, weights);
            for (total, w) in totals.iter_mut().zip(weights.chunks_exact(na)) {
                *total = w.iter().sum();
            }
            ln_into(&totals[..states], &mut ln_totals[..states]);
            // ln pi = (Q - max) / tau - ln total and V = max + tau ln total,
            // as in `backup`; pi itself is the weight over the total where
            // it is a normal number (a division, not a second `exp`).
            for (i, (row, w)) in log_pi
                .chunks_exact_mut(na)
                .zip(weights.chunks_exact(na))
                .enumerate()
            {
                let (total, ln_total) = (totals[i], ln_totals[i]);
                for (x, &w) in row.iter_mut().zip(w) {
                    let ln_pi = *x - ln_total;
                    *x = if ln_pi < SOFT_LOG_BELOW {
                        ln_pi
                    } else {
                        w / total
                    };
                }
                v[i] = maxima[i] + tau * ln_total;
            }
        }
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
            .map(|(a, &p)| p * future.expected(s * na + a))
            .sum();
        v[0] = reward[s] + expected;
    });
}

/// One step of soft (or hard) value iteration: pi_t into `step` (`[s, a]`)
/// and V_t into `next_values` from V_{t+1} (`future`), with the step's
/// state rewards `r`; shared by [`super::value_iteration`] and the
/// one-pass return of `planned.rs`. Every entry of `step` is written: pi,
/// or ln pi where it is below [`SOFT_LOG_BELOW`] ([`soft_probability`]
/// reads it); a hard step (tau = 0) writes 1 for the chosen action and
/// -inf (ln 0) elsewhere. `scratch` holds the expectations per stored row.
///
/// # Errors
/// [`CoreError::NonFinite`] if a value overflows.
pub(super) fn backup_step(
    mdp: &TabularMdp,
    (reward, r): (&Reward<'_>, &[f64]),
    future: &[f64],
    temperature: f64,
    step: &mut [f64],
    next_values: &mut [f64],
    scratch: &mut Vec<f64>,
) -> Result<()> {
    let n_actions = mdp.n_actions();
    let future = Future::new(mdp, future, scratch, mdp.n_states() * n_actions);
    if temperature == 0.0 || n_actions > SOFT_BATCH {
        for_each_state(
            step,
            n_actions,
            next_values,
            1,
            n_actions,
            |s, row, v, q| {
                q_values(s, r[s], reward.actions(s, n_actions), &future, q);
                v[0] = backup(q, temperature, row);
                // A hard step's 0 and -inf become 1 and -inf (ln 0): the
                // soft steps' encoding.
                for x in row.iter_mut().filter(|x| **x >= SOFT_LOG_BELOW) {
                    *x = x.exp();
                }
            },
        );
    } else {
        blocks_of_two(step, n_actions, next_values, 1, |first, log_pi, v| {
            let soft = SoftStep {
                rewards: (reward, r),
                future: &future,
                temperature,
                n_actions,
            };
            soft.block(first, log_pi, v);
        });
    }
    match next_values.iter().find(|v| !v.is_finite()) {
        Some(&v) => Err(CoreError::NonFinite {
            what: "the value function (the reward is too large for this horizon)",
            value: v,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    //! The batched soft backup against the textbook one: per state, the
    //! largest Q, libm's `exp` per action and `ln` of the sum.
    use super::*;
    use crate::planning::{planned_return, value_iteration};
    use crate::testing::random_mdp;
    use proptest::prelude::*;

    /// Soft value iteration written plainly: V_t and ln pi_t for every
    /// step. Each step's values are shifted by their minimum, as
    /// `value_iteration` shifts them (at tau = 0.001, pi's relative
    /// rounding is that of Q over tau: unshifted values differ by more
    /// than 1e-12 from either).
    fn reference(mdp: &TabularMdp, reward: Reward<'_>, h: usize, tau: f64) -> (Vec<f64>, Vec<f64>) {
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        let mut future = reward.at(h, n).to_vec();
        let mut shift = 0.0;
        let mut values = vec![0.0; (h + 1) * n];
        values[h * n..].copy_from_slice(&future);
        let mut log_pi = vec![0.0; h * n * na];
        for t in (0..h).rev() {
            let r = reward.at(t, n);
            let mut next = vec![0.0; n];
            for s in 0..n {
                let q: Vec<f64> = (0..na)
                    .map(|a| {
                        let expected: f64 = mdp
                            .successors_of_pair(s * na + a)
                            .iter()
                            .map(|(s2, p)| p * future[s2])
                            .sum();
                        r[s] + expected + reward.actions(s, na).map_or(0.0, |ra| ra[a])
                    })
                    .collect();
                let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let total: f64 = q.iter().map(|x| ((x - max) / tau).exp()).sum();
                for a in 0..na {
                    log_pi[(t * n + s) * na + a] = (q[a] - max) / tau - total.ln();
                }
                next[s] = max + tau * total.ln();
                values[t * n + s] = next[s] + shift;
            }
            let min = next.iter().copied().fold(f64::INFINITY, f64::min);
            future = next.iter().map(|v| v - min).collect();
            shift += min;
        }
        (values, log_pi)
    }

    fn close(a: f64, b: f64, what: &str) -> std::result::Result<(), TestCaseError> {
        prop_assert!(
            (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300),
            "{what}: {a} against {b}"
        );
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0xba7c4),
            ..ProptestConfig::default()
        })]

        /// Every action count the batch is compiled for and others, both
        /// kinds of dynamics, action rewards, and temperatures low enough
        /// that some probabilities underflow (kept as logarithms).
        #[test]
        fn the_batched_soft_backup_is_the_textbook_one_within_1e_12(
            seed in 0u64..1000, n in 2usize..70, na in 1usize..11, k in 1usize..5,
            h in 1usize..9, tau in prop::sample::select(vec![0.001, 0.1, 1.0, 3.0]),
            with_actions in any::<bool>(),
        ) {
            let mdp = random_mdp(seed, n, na, 3, k);
            let r = mdp.reward(&[0.7, -1.3, 0.4]).unwrap();
            let per_step: Vec<f64> = (0..(h + 1) * n).map(|i| r[i % n] * (1.0 + (i / n) as f64)).collect();
            let per_action: Vec<f64> = (0..n * na).map(|i| ((i * 7) % 5) as f64 * 0.3 - 0.6).collect();
            let reward = if with_actions {
                Reward::WithActions { per_step: &per_step, per_action: &per_action }
            } else {
                Reward::PerStep(&per_step)
            };
            let pi = value_iteration(&mdp, reward, h, tau).unwrap();
            let (values, log_pi) = reference(&mdp, reward, h, tau);
            for (i, (&v, &expected)) in pi.values().iter().zip(&values).enumerate() {
                close(v, expected, &format!("V at {i}"))?;
            }
            let logs = pi.log_probs();
            let probs = pi.probs();
            for (i, &expected) in log_pi.iter().enumerate() {
                if expected > -700.0 {
                    close(probs[i], expected.exp(), &format!("pi at {i}"))?;
                }
                // ln pi of a tiny probability is kept; near-zero ln pi
                // are compared as probabilities above.
                if expected < -1.0 {
                    close(logs[i], expected, &format!("ln pi at {i}"))?;
                }
            }
            // The one-pass return reads the very same policy.
            let truth = mdp.reward(&[1.0, 0.5, -0.25]).unwrap();
            let stored = crate::planning::evaluate_policy(&mdp, &pi, &truth, 0).unwrap();
            let fused = planned_return(&mdp, reward, h, tau, &truth, 0).unwrap();
            prop_assert_eq!(stored.to_bits(), fused.to_bits());
        }
    }

    /// Rows of every length up to past the short-row bound, in rows that
    /// end the table (where a short row cannot read past it).
    #[test]
    fn short_and_long_rows_sum_as_the_plain_loop_does() {
        let lengths = [1usize, 4, 2, 3, 7, 5, 1, 2, 4, 6, 3, 1];
        let mut offsets = vec![0u32];
        let (mut indices, mut probs) = (Vec::new(), Vec::new());
        for (i, &len) in lengths.iter().enumerate() {
            for k in 0..len {
                indices.push(((i * 3 + k * 5) % 11) as u32);
                probs.push(1.0 / len as f64 + if k == 0 { 1e-3 } else { 0.0 });
            }
            offsets.push(indices.len() as u32);
        }
        let rows = Csr {
            offsets,
            indices,
            probs,
            log_probs: Vec::new(),
        };
        let x: Vec<f64> = (0..11).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
        for first in 0..lengths.len() {
            let mut out = vec![0.0; lengths.len() - first];
            row_expectations(&rows, &x, first, &mut out);
            for (i, &e) in out.iter().enumerate() {
                let plain = expectation(rows.probability_row(first + i), &x);
                assert_eq!(e.to_bits(), plain.to_bits(), "row {}", first + i);
            }
        }
    }
}
