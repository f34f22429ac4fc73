//! The adjoint (reverse-mode) gradient of log p(s_0 | theta), with memory
//! that grows with |S| rather than |S| |A| H on large problems.
//!
//! Differentiating log D_H(s_0) through the forward recursion gives the
//! posterior advantage weights c_t(s, a) = q_t(s, a) - q_t(s) pi_t(a | s)
//! (PAPER.md section 3a). Differentiating through soft value iteration
//! (V_t = tau log sum_a exp(Q_t / tau), Q_t = r + P V_{t+1}) then carries the
//! adjoint of the values forward in time, nu_{t+1} = P^T (pi_t nu_t + c_t),
//! and d log p / d r(s) = (1 / tau) sum_{k=1..H} nu_k(s), so one O(|S| F)
//! contraction with the features gives the gradient. No F-dimensional
//! quantity is ever propagated.
//!
//! Two passes:
//! 1. backward, t = H-1..0: soft value iteration fused with the backward
//!    message ln beta_t(s) = ln p(s_H = s_0 | s_t = s). Each state also
//!    yields Alice's policy pi_t(a|s) and the *posterior* policy
//!    rho_t(a|s) = pi_t(a|s) [P beta_{t+1}](s,a) / beta_t(s).
//! 2. forward, t = 0..H-1: the posterior marginals q_t(s) (O(1) numbers that
//!    sum to 1, so nothing can underflow) move along the posterior chain,
//!    q_{t+1}(s') = sum_{s,a} q_t(s) rho_t(a|s) P(s'|s,a) beta_{t+1}(s') /
//!    [P beta_{t+1}](s,a) (the last ratio is 1 for deterministic dynamics), and
//!    c_t(s,a) = q_t(s) (rho_t(a|s) - pi_t(a|s)).
//!
//! Only ln beta is a log-space quantity; it costs one `exp` per action and per
//! stochastic successor, the soft maximum one per action.
//!
//! Arrays kept (n = |S|, m = |S| |A|, H = horizon), all `f64` unless noted:
//! - `values`: V_{t} and ln beta_t interleaved, `[H+1, n, 2]`, plus the
//!   per-step shift min V_t;
//! - the policy table `[t, s, 3 |A|]` holding pi, rho and ln [P beta] per
//!   action: all H steps when 3 H m <= [`STORED_POLICY_ENTRIES`] (the paper's
//!   problems), otherwise a single step, recomputed in pass 2 from the
//!   stored values (large problems);
//! - the per-step flows of pass 2, `[n, 2 |A|]` (`[n, 3 |A|]` for stochastic
//!   dynamics);
//! - four vectors of length n: q_t, nu_t, their successors; one for the sum
//!   of nu;
//! - [`Layers`]: one bit per state and step, `[H+1, ceil(n / 64)]` `u64`.
//!
//! With recomputation on deterministic dynamics that is
//! 2 (H+1) n + 2 m + 5 n numbers: 0.46 GB for a million states with 5
//! actions at H = 20, where storing H policies would take H m numbers per
//! array (0.8 GB each).
//!
//! Only states reachable from the start's support in exactly t steps (the
//! [`Layers`]) matter at step t; the others are skipped, which is exact and
//! makes a known start cheap. Per-state work is split into fixed blocks of
//! states run by rayon; each state's result depends only on the previous
//! step, so any thread count gives bit-identical results.

use super::likelihood::log_sum_row;
use crate::mdp::TabularMdp;
use rayon::prelude::*;

/// States per parallel task: large enough to amortise scheduling, small
/// enough to balance two cores on the paper's 7,840-state problems.
const BLOCK: usize = 1024;

/// Below this many states everything runs on the calling thread.
const PARALLEL_MIN: usize = 4096;

/// For each step t = 0..=H, the states reachable from the support of the
/// start distribution in exactly t steps (a bit set per step).
#[derive(Clone, Debug)]
pub struct Layers {
    words: usize,
    bits: Vec<u64>,
}

impl Layers {
    /// Computes the layers from ln p(s_{-T}) (support: finite entries).
    pub fn new(mdp: &TabularMdp, log_initial: &[f64], horizon: usize) -> Self {
        let n = mdp.n_states();
        let words = n.div_ceil(64);
        let mut bits = vec![0u64; (horizon + 1) * words];
        for (s, &x) in log_initial.iter().enumerate() {
            if x > f64::NEG_INFINITY {
                bits[s / 64] |= 1 << (s % 64);
            }
        }
        for t in 0..horizon {
            let (head, tail) = bits.split_at_mut((t + 1) * words);
            let (cur, next) = (&head[t * words..], &mut tail[..words]);
            // Layer t + 1 is a function of layer t alone, so once a layer
            // repeats (a uniform start: every state, then the MDP's image
            // each step) the rest are copies.
            if t > 0 && cur == &head[(t - 1) * words..t * words] {
                next.copy_from_slice(cur);
                continue;
            }
            for s in 0..n {
                if cur[s / 64] >> (s % 64) & 1 == 1 {
                    for a in 0..mdp.n_actions() {
                        for &s2 in mdp.successors(s, a).indices() {
                            next[s2 as usize / 64] |= 1 << (s2 % 64);
                        }
                    }
                }
            }
        }
        Self { words, bits }
    }

    /// Whether state `s` can be occupied at step `t`.
    #[inline]
    pub fn contains(&self, t: usize, s: usize) -> bool {
        self.bits[t * self.words + s / 64] >> (s % 64) & 1 == 1
    }

    /// Number of states that can be occupied at step `t`.
    pub fn count(&self, t: usize) -> usize {
        self.bits[t * self.words..(t + 1) * self.words]
            .iter()
            .map(|w| w.count_ones() as usize)
            .sum()
    }
}

/// Most numbers the stored policy table may hold (3 H |S| |A|): 2^25 f64,
/// 256 MiB. Larger problems recompute each step's policy in pass 2.
pub const STORED_POLICY_ENTRIES: usize = 1 << 25;

/// Runs `f(s, row_a, row_b, scratch)` for every state, where `row_a` and
/// `row_b` are state `s`'s rows of `a` and `b` (`wa` and `wb` entries per
/// state), in parallel blocks for large MDPs; each block allocates its
/// scratch space once.
fn for_each_state(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64], &mut [f64]) + Sync,
) {
    let n = a.len() / wa;
    debug_assert_eq!(b.len(), n * wb);
    let block = |(k, (ca, cb)): (usize, (&mut [f64], &mut [f64]))| {
        let mut scratch = vec![0.0; scratch_len];
        for (i, (ra, rb)) in ca.chunks_mut(wa).zip(cb.chunks_mut(wb)).enumerate() {
            f(k * BLOCK + i, ra, rb, &mut scratch);
        }
    };
    if n >= PARALLEL_MIN {
        a.par_chunks_mut(BLOCK * wa)
            .zip(b.par_chunks_mut(BLOCK * wb))
            .enumerate()
            .for_each(block);
    } else {
        a.chunks_mut(BLOCK * wa)
            .zip(b.chunks_mut(BLOCK * wb))
            .enumerate()
            .for_each(block);
    }
}

/// [`for_each_state`] with a single output.
fn for_each_row(
    out: &mut [f64],
    width: usize,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    let n = out.len() / width;
    let block = |(k, chunk): (usize, &mut [f64])| {
        let mut scratch = vec![0.0; scratch_len];
        for (i, row) in chunk.chunks_mut(width).enumerate() {
            f(k * BLOCK + i, row, &mut scratch);
        }
    };
    if n >= PARALLEL_MIN {
        out.par_chunks_mut(BLOCK * width)
            .enumerate()
            .for_each(block);
    } else {
        out.chunks_mut(BLOCK * width).enumerate().for_each(block);
    }
}

/// ln sum_i exp(x_i), from the largest term.
#[inline]
fn log_sum(xs: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = xs.clone().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + xs.map(|x| (x - max).exp()).sum::<f64>().ln()
}

/// The problem one gradient is taken on.
pub struct Setup<'a> {
    /// The MDP.
    pub mdp: &'a TabularMdp,
    /// r(s) = theta . f(s).
    pub reward: &'a [f64],
    /// ln p(s_{-T}).
    pub log_initial: &'a [f64],
    /// The reachable layers for `log_initial` and `horizon`.
    pub layers: &'a Layers,
    /// H, in actions.
    pub horizon: usize,
    /// Alice's temperature tau (positive).
    pub temperature: f64,
    /// s_0.
    pub observed: usize,
}

/// Step t + 1 as step t's backup reads it.
struct Next<'a> {
    /// `[n, 2]`: V_{t+1}(s), ln beta_{t+1}(s).
    values: &'a [f64],
    /// min V_{t+1}, subtracted from every V_{t+1} (leaves pi unchanged and
    /// keeps numbers small at long horizons, as in the published code).
    shift: f64,
}

/// One state's backup at step t (PAPER.md section 2 and the passes above):
/// writes pi_t(.|s), rho_t(.|s) and ln [P beta_{t+1}](s, .) into `row`
/// (`3 |A|` entries) and returns (V_t(s), ln beta_t(s)). `q` is scratch of
/// `|A|` entries.
#[inline]
fn backup(
    mdp: &TabularMdp,
    s: usize,
    reward: f64,
    temperature: f64,
    next: &Next<'_>,
    row: &mut [f64],
    q: &mut [f64],
) -> (f64, f64) {
    let na = mdp.n_actions();
    let (pi, rest) = row.split_at_mut(na);
    let (rho, to_go) = rest.split_at_mut(na);
    let v_next = |s2: usize| next.values[2 * s2] - next.shift;
    let lb_next = |s2: usize| next.values[2 * s2 + 1];
    if let Some(table) = mdp.deterministic_successors() {
        // The same numbers as the general loop below, without its rows.
        for (a, &s2) in table[s * na..(s + 1) * na].iter().enumerate() {
            q[a] = reward + v_next(s2 as usize);
            to_go[a] = lb_next(s2 as usize);
        }
    } else {
        for a in 0..na {
            let succ = mdp.successors(s, a);
            // Q_t(s,a) = r(s) + sum_s' P(s'|s,a) V_{t+1}(s')
            q[a] = reward + succ.iter().map(|(s2, p)| p * v_next(s2)).sum::<f64>();
            // ln [P beta_{t+1}](s,a)
            to_go[a] = log_sum_row(succ, |s2, lp| lp + lb_next(s2));
        }
    }
    // V_t(s) = tau ln sum_a exp(Q_t(s,a) / tau); pi_t = exp((Q_t - V_t) / tau)
    let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut total = 0.0;
    for a in 0..na {
        pi[a] = ((q[a] - max) / temperature).exp();
        total += pi[a];
    }
    let value = max + temperature * total.ln();
    // ln beta_t(s) = ln sum_a pi_t(a|s) [P beta_{t+1}](s,a); rho_t is the
    // normalised summand.
    let mut best = f64::NEG_INFINITY;
    for a in 0..na {
        pi[a] /= total;
        q[a] = (q[a] - value) / temperature + to_go[a];
        best = best.max(q[a]);
    }
    if best == f64::NEG_INFINITY {
        rho.fill(0.0);
        return (value, best);
    }
    let mut mass = 0.0;
    for a in 0..na {
        rho[a] = (q[a] - best).exp();
        mass += rho[a];
    }
    rho.iter_mut().for_each(|r| *r /= mass);
    (value, best + mass.ln())
}

/// What pass 1 leaves for pass 2.
struct Backward {
    /// `[H+1, n, 2]`: V_t, ln beta_t (only two steps when not kept).
    values: Vec<f64>,
    /// min V_t over the layer, per kept step.
    shifts: Vec<f64>,
    /// `[H, n, 3 |A|]` when stored, else empty.
    policy: Vec<f64>,
    /// ln p(s_0 | theta) = ln sum_s alpha_0(s) beta_0(s).
    log_likelihood: f64,
}

/// How much of pass 1 to keep.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Keep {
    /// Nothing beyond the current step: the likelihood alone.
    Nothing,
    /// The values, to recompute each step's policy in pass 2.
    Values,
    /// The values and every step's policy.
    Policy,
}

/// Pass 1: soft value iteration fused with ln beta, backwards in time.
///
/// Returns `Err(value)` with the first non-finite value of V if value
/// iteration overflowed.
fn backward_pass(setup: &Setup<'_>, keep: Keep) -> std::result::Result<Backward, f64> {
    let (mdp, h, tau) = (setup.mdp, setup.horizon, setup.temperature);
    let n = mdp.n_states();
    let width = 3 * mdp.n_actions();
    let all = keep != Keep::Nothing;
    let kept = if all { h + 1 } else { 2 };
    let slot = |t: usize| if all { t } else { t % 2 };
    let mut values = vec![0.0; kept * n * 2];
    let mut shifts = vec![0.0; kept];
    let mut policy = if keep == Keep::Policy {
        vec![0.0; h * n * width]
    } else {
        Vec::new()
    };
    {
        let last = &mut values[slot(h) * 2 * n..(slot(h) + 1) * 2 * n];
        for s in 0..n {
            last[2 * s] = if setup.layers.contains(h, s) {
                setup.reward[s]
            } else {
                0.0
            };
            last[2 * s + 1] = f64::NEG_INFINITY;
        }
        last[2 * setup.observed + 1] = 0.0;
        shifts[slot(h)] = layer_min(last, setup.layers, h);
    }
    for t in (0..h).rev() {
        let (cur, next_values) = split_rows(&mut values, slot(t), slot(t + 1), 2 * n);
        let next = Next {
            values: next_values,
            shift: shifts[slot(t + 1)],
        };
        let state = |s: usize, out: &mut [f64], row: &mut [f64], q: &mut [f64]| {
            (out[0], out[1]) = if setup.layers.contains(t, s) {
                backup(mdp, s, setup.reward[s], tau, &next, row, q)
            } else {
                (0.0, f64::NEG_INFINITY)
            };
        };
        if keep == Keep::Policy {
            let step = &mut policy[t * n * width..(t + 1) * n * width];
            for_each_state(cur, 2, step, width, mdp.n_actions(), state);
        } else {
            // The policy rows are only scratch here.
            for_each_row(cur, 2, width + mdp.n_actions(), |s, out, scratch| {
                let (row, q) = scratch.split_at_mut(width);
                state(s, out, row, q);
            });
        }
        if let Some(v) = cur.iter().step_by(2).copied().find(|v| !v.is_finite()) {
            return Err(v);
        }
        shifts[slot(t)] = layer_min(cur, setup.layers, t);
    }
    let first = &values[slot(0) * 2 * n..(slot(0) + 1) * 2 * n];
    let log_likelihood = log_sum(
        setup
            .log_initial
            .iter()
            .zip(first.iter().skip(1).step_by(2))
            .map(|(a, b)| a + b),
    );
    Ok(Backward {
        values,
        shifts,
        policy,
        log_likelihood,
    })
}

/// Two distinct rows of a `[rows, width]` table, the first mutable.
fn split_rows(table: &mut [f64], a: usize, b: usize, width: usize) -> (&mut [f64], &[f64]) {
    if a < b {
        let (head, tail) = table.split_at_mut(b * width);
        (&mut head[a * width..(a + 1) * width], &tail[..width])
    } else {
        let (head, tail) = table.split_at_mut(a * width);
        (&mut tail[..width], &head[b * width..(b + 1) * width])
    }
}

/// min V_t over the states of layer t (`values` is `[n, 2]`).
fn layer_min(values: &[f64], layers: &Layers, t: usize) -> f64 {
    let min = values
        .iter()
        .step_by(2)
        .enumerate()
        .filter(|&(s, _)| layers.contains(t, s))
        .map(|(_, &v)| v)
        .fold(f64::INFINITY, f64::min);
    if min.is_finite() {
        min
    } else {
        0.0
    }
}

/// ln p(s_0 | theta) = ln sum_s alpha_0(s) beta_0(s), by pass 1 alone,
/// keeping two steps of values.
///
/// Returns `Err(value)` with a non-finite value of V if value iteration
/// overflowed; -inf means s_0 is unreachable.
pub fn log_likelihood(setup: &Setup<'_>) -> std::result::Result<f64, f64> {
    Ok(backward_pass(setup, Keep::Nothing)?.log_likelihood)
}

/// ln p(s_0 | theta) and sum_{k=1..H} nu_k(s), the value adjoint summed over
/// steps, whose contraction with the features ([`contract`]) is the
/// gradient.
///
/// Returns `Err(value)` with a non-finite value of V if value iteration
/// overflowed; a log-likelihood of -inf means s_0 is unreachable.
pub fn log_likelihood_adjoint(setup: &Setup<'_>) -> std::result::Result<(f64, Vec<f64>), f64> {
    let (mdp, h, tau) = (setup.mdp, setup.horizon, setup.temperature);
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let width = 3 * na;
    let stored = 3 * h * n * na <= STORED_POLICY_ENTRIES;
    let back = backward_pass(setup, if stored { Keep::Policy } else { Keep::Values })?;
    let log_p = back.log_likelihood;
    let mut total = vec![0.0; n];
    if log_p == f64::NEG_INFINITY {
        return Ok((log_p, total));
    }
    let deterministic = mdp.is_deterministic();
    // q_0(s) = alpha_0(s) beta_0(s) / p
    let mut post: Vec<f64> = (0..n)
        .map(|s| (setup.log_initial[s] + back.values[2 * s + 1] - log_p).exp())
        .collect();
    let mut nu = vec![0.0; n];
    let mut next_post = vec![0.0; n];
    let mut next_nu = vec![0.0; n];
    // Per state: [weight w_t(s,a), posterior flow z_t(s,a)] and, for
    // stochastic dynamics, ln [P beta_{t+1}](s,a).
    let flow_width = if deterministic { 2 * na } else { 3 * na };
    let mut flows = vec![0.0; n * flow_width];
    for t in 0..h {
        let stored_step = stored.then(|| &back.policy[t * n * width..(t + 1) * n * width]);
        let next = Next {
            values: &back.values[(t + 1) * 2 * n..(t + 2) * 2 * n],
            shift: back.shifts[t + 1],
        };
        let (post_t, nu_t) = (&post, &nu);
        for_each_row(&mut flows, flow_width, width + na, |s, out, scratch| {
            if !setup.layers.contains(t, s) || (post_t[s] == 0.0 && nu_t[s] == 0.0) {
                out[..2 * na].fill(0.0);
                return;
            }
            let row: &[f64] = match stored_step {
                Some(step) => &step[s * width..(s + 1) * width],
                None => {
                    let (row, q) = scratch.split_at_mut(width);
                    backup(mdp, s, setup.reward[s], tau, &next, row, q);
                    row
                }
            };
            let (pi, rest) = row.split_at(na);
            let (rho, to_go) = rest.split_at(na);
            for a in 0..na {
                // pi_t(a|s) nu_t(s) + c_t(s,a), c_t = q_t(s) (rho_t - pi_t)
                out[a] = pi[a] * nu_t[s] + post_t[s] * (rho[a] - pi[a]);
                out[na + a] = post_t[s] * rho[a];
            }
            if !deterministic {
                out[2 * na..].copy_from_slice(to_go);
            }
        });
        let flows = &flows;
        let next_beta = &back.values[(t + 1) * 2 * n..(t + 2) * 2 * n];
        for_each_state(
            &mut next_post,
            1,
            &mut next_nu,
            1,
            0,
            |s2, q_out, nu_out, _| {
                (q_out[0], nu_out[0]) = (0.0, 0.0);
                if !setup.layers.contains(t + 1, s2) {
                    return;
                }
                let (mut q, mut flow) = (0.0, 0.0);
                for ((sa, p), (_, lp)) in mdp
                    .predecessors(s2)
                    .iter()
                    .zip(mdp.predecessors(s2).iter_log())
                {
                    let at = (sa / na) * flow_width + sa % na;
                    flow += p * flows[at];
                    let z = flows[at + na];
                    if z != 0.0 {
                        q += if deterministic {
                            z
                        } else {
                            z * (lp + next_beta[2 * s2 + 1] - flows[at + 2 * na]).exp()
                        };
                    }
                }
                (q_out[0], nu_out[0]) = (q, flow);
            },
        );
        std::mem::swap(&mut post, &mut next_post);
        std::mem::swap(&mut nu, &mut next_nu);
        for (acc, &x) in total.iter_mut().zip(&nu) {
            *acc += x;
        }
    }
    // The posterior chain must end on s_0 with all its mass.
    debug_assert!(
        (post[setup.observed] - 1.0).abs() < 1e-6,
        "{}",
        post[setup.observed]
    );
    Ok((log_p, total))
}

/// sum_s weights(s) f(s) / temperature, the one O(|S| F) step, summed in
/// fixed blocks of states so the result does not depend on the thread count.
pub fn contract(mdp: &TabularMdp, weights: &[f64], temperature: f64) -> Vec<f64> {
    let nf = mdp.n_features();
    let partial = |(b, chunk): (usize, &[f64])| {
        let mut grad = vec![0.0; nf];
        for (i, &w) in chunk.iter().enumerate() {
            if w != 0.0 {
                for (g, &f) in grad.iter_mut().zip(mdp.state_features(b * BLOCK + i)) {
                    *g += w * f;
                }
            }
        }
        grad
    };
    let blocks: Vec<Vec<f64>> = if weights.len() >= PARALLEL_MIN {
        weights.par_chunks(BLOCK).enumerate().map(partial).collect()
    } else {
        weights.chunks(BLOCK).enumerate().map(partial).collect()
    };
    let mut grad = vec![0.0; nf];
    for block in blocks {
        for (g, x) in grad.iter_mut().zip(block) {
            *g += x;
        }
    }
    grad.iter_mut().for_each(|g| *g /= temperature);
    grad
}
