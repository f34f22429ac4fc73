//! The adjoint (reverse-mode) gradient of log p(s_0 | theta), with memory
//! that grows with |S| rather than |S| |A| H.
//!
//! Differentiating log D_H(s_0) through the forward recursion gives the
//! posterior advantage weights c_t(s, a) = q_t(s, a) - q_t(s) pi_t(a | s)
//! (docs/model.md section 3a). Differentiating through soft value iteration
//! (V_t = tau log sum_a exp(Q_t / tau), Q_t = r + P V_{t+1}) then carries the
//! adjoint of the values forward in time, nu_{t+1} = P^T (pi_t nu_t + c_t),
//! and d log p / d r(s) = (1 / tau) sum_{k=1..H} nu_k(s), so one O(|S| F)
//! contraction with the features gives the gradient. No F-dimensional
//! quantity is ever propagated.
//!
//! Two passes:
//! 1. backward, t = H-1..0: soft value iteration fused with the backward
//!    message ln beta_t(s) = ln p(s_H = s_0 | s_t = s) (`inference::step`:
//!    one `exp` per outcome, one `ln` per state, a gather per pair). It
//!    keeps every step's values (V_t, beta_t) and, when they fit
//!    (`STORED_ENTRIES`), each step's (E, [N b]) columns, two normalisers
//!    per state and, for stochastic dynamics, b.
//! 2. forward, t = 0..H-1: the posterior marginals q_t(s) (probabilities
//!    that sum to 1, so they need no rescaling: one that rounds to zero is
//!    below 1e-308 of the total) move along the posterior chain,
//!    q_{t+1}(s') = sum_{s,a} q_t(s) rho_t(a|s) P(s'|s,a) beta_{t+1}(s') /
//!    \[P beta_{t+1}\](s,a), together with nu. A step that stayed in linear
//!    scale is replayed from pass 1's columns with two weights per state
//!    summed per outcome; any other step recomputes pi_t and rho_t per pair
//!    (the log-space path) and sends per-pair flows. The two agree to
//!    rounding. Flows go from pairs to their outcome and, for stochastic
//!    dynamics, through nature's rows to the next states, each as a gather
//!    (no scatter, so blocks of states run in parallel and any thread count
//!    gives bit-identical results).
//!
//! Arrays (n = |S|, m = |S| |A|, M outcomes, H = horizon), `f64`, all in a
//! `Workspace` reused from call to call:
//! - `values`: V_t and beta_t (as a `scales::BetaCode`) interleaved,
//!   `[H+1, n, 2]`;
//! - the step's outcome table, two halves `[M, 2]`, and linear-scale beta
//!   `[n]`;
//! - the replay columns `[H, M, 2]`, `[H, n, 2]` (and `[H, n]` for
//!   stochastic dynamics) when they fit in `STORED_ENTRIES`;
//! - the step's per-pair flows `[n, 2 |A|]`, per-state weights `[n, 2]` and,
//!   for stochastic dynamics, their sums per outcome `[M, 3]`;
//! - five vectors of length n: q_t, nu_t, their successors, the sum of nu;
//! - `Layers`: two bits per state and step (and one per outcome and step
//!   for stochastic dynamics).
//!
//! Without the replay columns that is 2 (H+1) n + 2 m + 12 n numbers for
//! deterministic dynamics (M = n): 0.51 GB for a million states with 5
//! actions at H = 20, all of them active.
//!
//! Only the states of `Layers` at step t (reachable in exactly t steps
//! from a start that can end at s_0) matter at step t; the others are
//! skipped, which is exact and makes a known start cheap.

mod backward;
mod forward;
mod traffic;
mod workspace;

pub(crate) use super::layers::Layers;
// The environments' tests compare their outcome tables.
pub use super::outcomes::Outcomes;
use crate::mdp::TabularMdp;
use crate::parallel::{in_parallel, BLOCK};
use backward::{backward_pass, replay_sizes, Keep};
use forward::Forward;
use rayon::prelude::*;
// The traffic model `rlsp bench` reports bandwidth with.
pub use traffic::bytes_touched;
pub(crate) use workspace::Setup;
pub(crate) use workspace::{Workspace, WorkspaceCell};

/// Most numbers the replay columns of pass 1 may hold, H (2 M + 2 n) plus
/// H n for stochastic dynamics: 2^25 f64, 256 MiB. Larger problems
/// recompute each step in pass 2.
pub(crate) const STORED_ENTRIES: usize = 1 << 25;

/// Bytes of the gradient's workspace on `mdp` with `outcomes` over
/// `horizon` steps: every table the two passes fill (the list in this
/// module's documentation), the replay columns only when they fit in
/// `STORED_ENTRIES`, as the pass decides; plus the reward and the result
/// vector.
pub(crate) fn workspace_bytes(mdp: &TabularMdp, outcomes: &Outcomes, horizon: usize) -> u128 {
    let (n, m, h) = (
        mdp.n_states() as u128,
        outcomes.len() as u128,
        horizon as u128,
    );
    let pairs = n * mdp.n_actions() as u128;
    let stochastic = outcomes.nature().is_some();
    let nature = if stochastic { 1 } else { 0 };
    let values = 2 * (h + 1) * n;
    let replay = 2 * h * m + 2 * h * n + nature * h * n;
    let replay = if replay <= STORED_ENTRIES as u128 {
        replay
    } else {
        0
    };
    // hot and cold [M, 2] each, linear [n], flows [pairs, 2], sums [M, 3],
    // weights [n, 2], q, nu and their successors [n] each, the running sum
    // of nu [n], the reward [n].
    let step = 4 * m + n + 2 * pairs + nature * 3 * m + 2 * n + 4 * n + n + n;
    8 * (values + replay + step)
}

/// ln p(s_0 | theta) = ln sum_s alpha_0(s) beta_0(s), by pass 1 alone,
/// keeping two steps of values.
///
/// Returns `Err(value)` with a non-finite value of V if value iteration
/// overflowed; -inf means s_0 is unreachable.
pub(crate) fn log_likelihood(
    setup: &Setup<'_>,
    workspace: &mut Workspace,
) -> std::result::Result<f64, f64> {
    let back = backward_pass(setup, Keep::Nothing, workspace)?;
    let log_p = back.log_likelihood;
    workspace.give_back(back);
    Ok(log_p)
}

/// ln p(s_0 | theta) and sum_{k=1..H} nu_k(s), the value adjoint summed over
/// steps, whose contraction with the features (`contract`) is the
/// gradient.
///
/// Returns `Err(value)` with a non-finite value of V if value iteration
/// overflowed; a log-likelihood of -inf means s_0 is unreachable.
pub(crate) fn log_likelihood_adjoint(
    setup: &Setup<'_>,
    workspace: &mut Workspace,
) -> std::result::Result<(f64, Vec<f64>), f64> {
    let replay =
        !workspace.never_replay && replay_sizes(setup).iter().sum::<usize>() <= STORED_ENTRIES;
    let keep = if replay { Keep::Replay } else { Keep::Values };
    let back = backward_pass(setup, keep, workspace)?;
    let log_p = back.log_likelihood;
    workspace.replayed_steps = back.linear.iter().filter(|&&l| l).count();
    if log_p == f64::NEG_INFINITY {
        workspace.give_back(back);
        return Ok((log_p, vec![0.0; setup.mdp.n_states()]));
    }
    let mut pass = Forward::start(setup, &back, workspace);
    for t in 0..setup.horizon {
        if back.linear[t] {
            pass.replayed_step(t);
        } else {
            pass.recomputed_step(t);
        }
        pass.advance();
        // docs/model.md 3a.2: every q_t is a distribution and every nu_t
        // sums to 0; checked in the suite's builds (debug assertions on).
        #[cfg(debug_assertions)]
        pass.check_conservation(t + 1);
    }
    let total = pass.finish(workspace);
    workspace.give_back(back);
    Ok((log_p, total))
}

/// sum_s weights(s) f(s) / temperature, the one O(|S| F) step, summed in
/// fixed blocks of states so the result does not depend on the thread count.
pub(crate) fn contract(mdp: &TabularMdp, weights: &[f64], temperature: f64) -> Vec<f64> {
    let nf = mdp.n_features();
    let partial = |(b, chunk): (usize, &[f64])| {
        let mut grad = vec![0.0; nf];
        for (i, &w) in chunk.iter().enumerate() {
            if w != 0.0 {
                mdp.features().add_row_scaled(b * BLOCK + i, w, &mut grad);
            }
        }
        grad
    };
    let blocks: Vec<Vec<f64>> = if in_parallel(weights.len()) {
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

#[cfg(test)]
mod tests;
