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
//!    rho_t(a|s) = pi_t(a|s) \[P beta_{t+1}\](s,a) / beta_t(s).
//! 2. forward, t = 0..H-1: the posterior marginals q_t(s) (O(1) numbers that
//!    sum to 1, so nothing can underflow) move along the posterior chain,
//!    q_{t+1}(s') = sum_{s,a} q_t(s) rho_t(a|s) P(s'|s,a) beta_{t+1}(s') /
//!    \[P beta_{t+1}\](s,a) (the last ratio is 1 for deterministic dynamics), and
//!    c_t(s,a) = q_t(s) (rho_t(a|s) - pi_t(a|s)).
//!
//! Only ln beta is stored in log space. Each step rescales it by its maximum
//! into linear numbers (one `exp` per state), so rho and the
//! posterior chain cost multiplications only; rows touching a state whose
//! beta lies more than e^600 below the maximum fall back to exact
//! log-sum-exp, so nothing underflows at any horizon. What remains is the
//! soft maximum's one `exp` per state-action pair and two `ln` per state, and
//! the memory traffic of the gathers: `rlsp bench` reports the effective
//! bandwidth next to the machine's.
//!
//! Arrays kept (n = |S|, m = |S| |A|, H = horizon), all `f64` unless noted;
//! the large ones live in a [`Workspace`] reused from call to call:
//! - `values`: V_{t} and ln beta_t interleaved, `[H+1, n, 2]`, plus the
//!   per-step shift min V_t;
//! - the policy table `[t, s, 4 |A|]` holding pi, rho, ln [P beta] and its
//!   linear-scale value per action: all H steps when 4 H m <=
//!   [`STORED_POLICY_ENTRIES`] (the paper's problems), otherwise a single
//!   step, recomputed in pass 2 from the stored values (large problems);
//! - the per-step flows of pass 2, `[n, 2 |A|]` (`[n, 4 |A|]` for stochastic
//!   dynamics);
//! - six vectors of length n: the step's linear-scale beta, q_t, nu_t, their
//!   successors, and the sum of nu;
//! - [`Layers`]: one bit per state and step, `[H+1, ceil(n / 64)]` `u64`.
//!
//! With recomputation on deterministic dynamics that is
//! 2 (H+1) n + 2 m + 6 n numbers: 0.47 GB for a million states with 5
//! actions at H = 20, where storing H policies would take H m numbers per
//! array (0.8 GB each).
//!
//! Only the states of [`Layers`] at step t (reachable in exactly t steps
//! from a start that can end at s_0) matter at step t; the others are
//! skipped, which is exact and makes a known start cheap. Per-state work is split into fixed blocks of
//! states run by rayon; each state's result depends only on the previous
//! step, so any thread count gives bit-identical results.

pub use super::layers::Layers;
use super::likelihood::log_sum_row;
use super::scaled::{Divisor, ScaledBeta, MIN_LINEAR_MASS, SCALED_RANGE, UNSCALED};
use crate::mdp::TabularMdp;
use crate::parallel::{for_each_row, for_each_state, BLOCK, PARALLEL_MIN};
use rayon::prelude::*;

/// Numbers per action in a policy row: pi, rho, ln [P beta], [P b].
pub const ROW: usize = 4;

/// Most numbers the stored policy table may hold (4 H |S| |A|): 2^25 f64,
/// 256 MiB. Larger problems recompute each step's policy in pass 2.
pub const STORED_POLICY_ENTRIES: usize = 1 << 25;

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
    /// beta_{t+1} in linear scale (empty when the MDP's probabilities do
    /// not allow it).
    scaled: &'a ScaledBeta,
}

/// One state's backup at step t (PAPER.md section 2 and the passes above):
/// writes pi_t(.|s), rho_t(.|s) and ln [P beta_{t+1}](s, .) into `row`
/// (`4 |A|` entries: pi, rho, ln [P beta], [P b] with b the linear-scale beta;
/// one of the last two is NaN) and returns (V_t(s), ln beta_t(s)). `q` is
/// scratch of `|A|` entries.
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
    let (rho, rest) = rest.split_at_mut(na);
    let (to_go, linear) = rest.split_at_mut(na);
    let v_next = |s2: usize| next.values[2 * s2] - next.shift;
    let lb_next = |s2: usize| next.values[2 * s2 + 1];
    let scaled = next.scaled;
    if let Some(table) = mdp.deterministic_successors() {
        // The same numbers as the general loop below, without its rows.
        for (a, &s2) in table[s * na..(s + 1) * na].iter().enumerate() {
            q[a] = reward + v_next(s2 as usize);
            match scaled.values.get(s2 as usize) {
                Some(&b) if b != UNSCALED => (to_go[a], linear[a]) = (f64::NAN, b),
                _ => (to_go[a], linear[a]) = (lb_next(s2 as usize), f64::NAN),
            }
        }
    } else {
        let scaled_ok = !scaled.values.is_empty();
        for a in 0..na {
            let succ = mdp.successors(s, a);
            let (indices, probs, _) = succ.parts();
            // Q_t(s,a) = r(s) + sum_s' P(s'|s,a) V_{t+1}(s') and, in linear
            // scale where that is exact enough, [P b](s,a)
            let (mut expected, mut linear_sum, mut ok) = (0.0, 0.0, scaled_ok);
            for (&s2, &p) in indices.iter().zip(probs) {
                let s2 = s2 as usize;
                expected += p * v_next(s2);
                if ok {
                    let b = scaled.values[s2];
                    ok = b != UNSCALED;
                    linear_sum += p * b;
                }
            }
            q[a] = reward + expected;
            (to_go[a], linear[a]) = if ok {
                (f64::NAN, linear_sum)
            } else {
                (log_sum_row(succ, |s2, lp| lp + lb_next(s2)), f64::NAN)
            };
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
    for p in pi.iter_mut() {
        *p /= total;
    }
    // beta_t(s) = sum_a pi_t(a|s) [P beta_{t+1}](s,a); rho_t is the
    // normalised summand.
    if linear.iter().all(|x| !x.is_nan()) {
        // Every row in linear scale: no exp, one ln for the state. A term
        // lost to underflow (pi below 1e-308, or pi [P b] below the smallest
        // normal number) is below 1e-27 of a mass of at least 1e-280; a
        // smaller mass, or none (an s_0 reachable only through actions whose
        // pi underflows), takes the log-space path with ln pi exact.
        let mass: f64 = pi.iter().zip(linear.iter()).map(|(p, x)| p * x).sum();
        if mass >= MIN_LINEAR_MASS {
            for a in 0..na {
                rho[a] = pi[a] * linear[a] / mass;
            }
            return (value, scaled.scale + mass.ln());
        }
        if linear.iter().all(|&x| x == 0.0) {
            rho.fill(0.0);
            return (value, f64::NEG_INFINITY);
        }
    }
    for a in 0..na {
        if to_go[a].is_nan() {
            to_go[a] = if linear[a] > 0.0 {
                scaled.scale + linear[a].ln()
            } else {
                f64::NEG_INFINITY
            };
            linear[a] = f64::NAN;
        }
    }
    let mut best = f64::NEG_INFINITY;
    for a in 0..na {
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

/// The large buffers of one gradient, kept between calls: allocating them
/// afresh costs a page fault per 4 KiB on every call (at H_A = 99 on the
/// paper's problems that was a third of the run time).
#[derive(Default)]
pub struct Workspace {
    values: Vec<f64>,
    policy: Vec<f64>,
    flows: Vec<f64>,
    scaled: ScaledBeta,
    /// q_t, nu_t and their successors.
    vectors: [Vec<f64>; 4],
}

impl Workspace {
    fn give_back(&mut self, back: Backward, flows: Vec<f64>) {
        self.values = back.values;
        self.policy = back.policy;
        if !flows.is_empty() {
            self.flows = flows;
        }
    }
}

/// A buffer of at least `len` numbers, taken from `pool` (contents
/// unspecified).
fn reuse(pool: &mut Vec<f64>, len: usize) -> Vec<f64> {
    let mut v = std::mem::take(pool);
    if v.len() < len {
        v.resize(len, 0.0);
    }
    v
}

/// `v` resized to exactly `len` (contents unspecified).
fn reuse_exact(mut v: Vec<f64>, len: usize) -> Vec<f64> {
    v.resize(len, 0.0);
    v.truncate(len);
    v
}

/// What pass 1 leaves for pass 2.
struct Backward {
    /// `[H+1, n, 2]`: V_t, ln beta_t (only two steps when not kept).
    values: Vec<f64>,
    /// min V_t over the layer, per kept step.
    shifts: Vec<f64>,
    /// `[H, n, 4 |A|]` when stored, else empty.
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
fn backward_pass(
    setup: &Setup<'_>,
    keep: Keep,
    workspace: &mut Workspace,
) -> std::result::Result<Backward, f64> {
    let (mdp, h, tau) = (setup.mdp, setup.horizon, setup.temperature);
    let n = mdp.n_states();
    let width = ROW * mdp.n_actions();
    let all = keep != Keep::Nothing;
    let kept = if all { h + 1 } else { 2 };
    let slot = |t: usize| if all { t } else { t % 2 };
    // Every entry read below is written first, so reused buffers need no
    // clearing.
    let mut values = reuse(&mut workspace.values, kept * n * 2);
    let mut shifts = vec![0.0; kept];
    let mut policy = reuse(
        &mut workspace.policy,
        if keep == Keep::Policy {
            h * n * width
        } else {
            0
        },
    );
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
    let mut scaled = std::mem::take(&mut workspace.scaled);
    for t in (0..h).rev() {
        let (cur, next_values) = split_rows(&mut values, slot(t), slot(t + 1), 2 * n);
        scaled.refill(mdp, next_values);
        let next = Next {
            values: next_values,
            shift: shifts[slot(t + 1)],
            scaled: &scaled,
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
    workspace.scaled = scaled;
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
pub fn log_likelihood(
    setup: &Setup<'_>,
    workspace: &mut Workspace,
) -> std::result::Result<f64, f64> {
    let back = backward_pass(setup, Keep::Nothing, workspace)?;
    let log_p = back.log_likelihood;
    workspace.give_back(back, Vec::new());
    Ok(log_p)
}

/// ln p(s_0 | theta) and sum_{k=1..H} nu_k(s), the value adjoint summed over
/// steps, whose contraction with the features ([`contract`]) is the
/// gradient.
///
/// Returns `Err(value)` with a non-finite value of V if value iteration
/// overflowed; a log-likelihood of -inf means s_0 is unreachable.
pub fn log_likelihood_adjoint(
    setup: &Setup<'_>,
    workspace: &mut Workspace,
) -> std::result::Result<(f64, Vec<f64>), f64> {
    let (mdp, h, tau) = (setup.mdp, setup.horizon, setup.temperature);
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let width = ROW * na;
    let stored = ROW * h * n * na <= STORED_POLICY_ENTRIES;
    let back = backward_pass(
        setup,
        if stored { Keep::Policy } else { Keep::Values },
        workspace,
    )?;
    let log_p = back.log_likelihood;
    let mut total = vec![0.0; n];
    if log_p == f64::NEG_INFINITY {
        workspace.give_back(back, Vec::new());
        return Ok((log_p, total));
    }
    let deterministic = mdp.is_deterministic();
    let [mut post, mut nu, mut next_post, mut next_nu] =
        std::mem::take(&mut workspace.vectors).map(|v| reuse_exact(v, n));
    // q_0(s) = alpha_0(s) beta_0(s) / p
    for (s, q) in post.iter_mut().enumerate() {
        *q = (setup.log_initial[s] + back.values[2 * s + 1] - log_p).exp();
    }
    nu.fill(0.0);
    let mut scaled = std::mem::take(&mut workspace.scaled);
    // Per state: [weight w_t(s,a), posterior flow z_t(s,a)] and, for
    // stochastic dynamics, [ln [P beta_{t+1}](s,a), z_t(s,a) / [P b](s,a)]
    // (the last in the linear scale of [`ScaledBeta`], NaN where it does
    // not apply).
    let flow_width = if deterministic { 2 * na } else { 4 * na };
    let divide = Divisor::new(na as u32);
    let mut flows = reuse(&mut workspace.flows, n * flow_width);
    for t in 0..h {
        let stored_step = stored.then(|| &back.policy[t * n * width..(t + 1) * n * width]);
        let next_values = &back.values[(t + 1) * 2 * n..(t + 2) * 2 * n];
        scaled.refill(mdp, next_values);
        let scaled = &scaled;
        let next = Next {
            values: next_values,
            shift: back.shifts[t + 1],
            scaled,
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
            let (rho, rest) = rest.split_at(na);
            let (to_go, linear) = rest.split_at(na);
            for a in 0..na {
                // pi_t(a|s) nu_t(s) + c_t(s,a), c_t = q_t(s) (rho_t - pi_t)
                out[a] = pi[a] * nu_t[s] + post_t[s] * (rho[a] - pi[a]);
                out[na + a] = post_t[s] * rho[a];
            }
            if !deterministic {
                for a in 0..na {
                    let z = out[na + a];
                    out[2 * na + a] = to_go[a];
                    let gap = scaled.scale - to_go[a];
                    // z_t(s,a) / [P b](s,a), from whichever form the row has
                    out[3 * na + a] = if !linear[a].is_nan() {
                        if z == 0.0 {
                            0.0
                        } else {
                            z / linear[a]
                        }
                    } else if !scaled.values.is_empty() && gap <= SCALED_RANGE {
                        z * gap.exp()
                    } else {
                        f64::NAN
                    };
                }
            }
        });
        let flows = &flows;
        // Where pair sa's flows start: state row, then action column.
        let pair_row = |sa: u32| {
            let s = divide.quotient(sa);
            s * flow_width + (sa as usize - s * na)
        };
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
                let (indices, probs, log_probs) = mdp.predecessors(s2).parts();
                if deterministic {
                    for &sa in indices {
                        let at = pair_row(sa);
                        flow += flows[at];
                        q += flows[at + na];
                    }
                } else {
                    let b = scaled.values.get(s2).copied().unwrap_or(UNSCALED);
                    let lb = next_values[2 * s2 + 1];
                    for (k, &sa) in indices.iter().enumerate() {
                        let at = pair_row(sa);
                        let p = probs[k];
                        flow += p * flows[at];
                        let z = flows[at + na];
                        if z == 0.0 {
                            continue;
                        }
                        // q_t(s) rho_t(a|s) P(s'|s,a) beta_{t+1}(s') / [P beta_{t+1}](s,a)
                        let g = flows[at + 3 * na];
                        q += if g.is_nan() || b == UNSCALED {
                            z * (log_probs[k] + lb - flows[at + 2 * na]).exp()
                        } else {
                            p * b * g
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
    workspace.give_back(back, flows);
    workspace.scaled = scaled;
    workspace.vectors = [post, nu, next_post, next_nu];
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
