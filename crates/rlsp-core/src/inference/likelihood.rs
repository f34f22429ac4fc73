//! Reference kernels for log p(s_0 | theta) and its gradient, given Alice's
//! stored policy.
//!
//! - [`log_forward`]: alpha_t = D_t in log space (docs/model.md section 2), `[t, s]`.
//! - `gradient_dp`: the paper's dynamic program (section 3, Appendix B) in
//!   plain f64, O(H nnz(P) F); the reference the adjoint pass
//!   ([`super::adjoint`]) is tested against.

use crate::mdp::TabularMdp;
use crate::planning::Policy;

/// log sum_i exp(x_i) over the terms of a row, in two passes (max, then
/// sum), so it costs one `exp` per finite term and one `ln` per row.
#[inline]
pub(crate) fn log_sum_row(terms: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = terms.clone().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    let sum: f64 = terms
        .filter(|&x| x > f64::NEG_INFINITY)
        .map(|x| (x - max).exp())
        .sum();
    max + sum.ln()
}

/// log D_t(s) for `t = 0..=H`, row-major `[t, s]`, from log D_0 = `log_initial`.
///
/// Implements D_{t+1}(s') = sum_{s,a} D_t(s) pi_t(a|s) P(s'|s,a) as a
/// log-sum-exp over the predecessors of s' (in the order
/// `TabularMdp::predecessors` gives them: by shared row for stochastic
/// dynamics). `log_pi` is [`Policy::log_probs`].
pub fn log_forward(
    mdp: &TabularMdp,
    log_pi: &[f64],
    horizon: usize,
    log_initial: &[f64],
) -> Vec<f64> {
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let mut alpha = vec![f64::NEG_INFINITY; (horizon + 1) * n];
    alpha[..n].copy_from_slice(log_initial);
    for t in 0..horizon {
        let (head, tail) = alpha.split_at_mut((t + 1) * n);
        let (prev, next) = (&head[t * n..], &mut tail[..n]);
        let lp = &log_pi[t * n * na..(t + 1) * n * na];
        for (s2, out) in next.iter_mut().enumerate() {
            *out = log_sum_row(
                mdp.predecessors(s2)
                    .map(|(sa, p)| prev[sa / na] + lp[sa] + p.ln()),
            );
        }
    }
    alpha
}

/// The paper's gradient DP (section 3) in plain f64, for reference.
///
/// Returns `(p(s_0 | theta), gradient)`, or `None` if a state probability
/// fell below the smallest normal f64 (at long horizons), where plain f64
/// loses precision silently; use the adjoint pass there.
///
/// Features are processed in blocks so the `[H+1, S, block]` table of
/// expected features stays under `DP_BLOCK_ENTRIES` numbers.
pub(crate) fn gradient_dp(
    mdp: &TabularMdp,
    policy: &Policy,
    initial: &[f64],
    observed: usize,
    temperature: f64,
) -> Option<(f64, Vec<f64>)> {
    let n = mdp.n_states();
    let nf = mdp.n_features();
    let h = policy.horizon();
    // Forward: D_t, [t, s].
    let mut d = vec![0.0; (h + 1) * n];
    d[..n].copy_from_slice(initial);
    for t in 0..h {
        let (head, tail) = d.split_at_mut((t + 1) * n);
        let (cur, next) = (&head[t * n..], &mut tail[..n]);
        for (s, &mass) in cur.iter().enumerate() {
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                for (s2, q) in mdp.successors(s, a).iter() {
                    next[s2] += mass * p * q;
                }
            }
        }
        if next.iter().any(|&x| x != 0.0 && x < f64::MIN_POSITIVE) {
            return None;
        }
    }
    let per_feature = (h + 1) * n;
    let block = (DP_BLOCK_ENTRIES / per_feature).clamp(1, nf.max(1));
    let mut grad = Vec::with_capacity(nf);
    for k0 in (0..nf).step_by(block) {
        let k1 = (k0 + block).min(nf);
        grad.extend(dp_block(mdp, policy, &d, observed, k0..k1));
    }
    let p = d[h * n + observed];
    grad.iter_mut().for_each(|g| *g /= p * temperature);
    Some((p, grad))
}

/// Largest `[H+1, S, block]` table [`gradient_dp`] allocates: 2^25 f64.
pub(crate) const DP_BLOCK_ENTRIES: usize = 1 << 25;

/// G_H(s_0) for the features in `range`, given D_t.
fn dp_block(
    mdp: &TabularMdp,
    policy: &Policy,
    d: &[f64],
    observed: usize,
    range: std::ops::Range<usize>,
) -> Vec<f64> {
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let h = policy.horizon();
    let nf = range.len();
    let k0 = range.start;
    // f(s) restricted to the block's columns, written into a scratch row.
    let f_into = |s: usize, out: &mut [f64]| mdp.state_features(s).write_range(k0, out);
    // Backward expected features F_t(s), [t, s, f].
    let mut big_f = vec![0.0; (h + 1) * n * nf];
    for s in 0..n {
        f_into(s, &mut big_f[(h * n + s) * nf..(h * n + s + 1) * nf]);
    }
    let mut pf = vec![0.0; nf];
    for t in (0..h).rev() {
        let (head, tail) = big_f.split_at_mut((t + 1) * n * nf);
        let (cur, next) = (&mut head[t * n * nf..], &tail[..n * nf]);
        for s in 0..n {
            let row = &mut cur[s * nf..(s + 1) * nf];
            f_into(s, row);
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                expected_next(mdp, next, s * na + a, &mut pf);
                for (r, x) in row.iter_mut().zip(&pf) {
                    *r += p * x;
                }
            }
        }
    }
    // Forward accumulator G_t(s), [s, f].
    let mut g = vec![0.0; n * nf];
    let mut g_next = vec![0.0; n * nf];
    let mut term = vec![0.0; nf];
    let mut f_s = vec![0.0; nf];
    for t in 0..h {
        g_next.fill(0.0);
        let f_t = &big_f[t * n * nf..(t + 1) * n * nf];
        let f_next = &big_f[(t + 1) * n * nf..(t + 2) * n * nf];
        let dt = &d[t * n..(t + 1) * n];
        for s in 0..n {
            f_into(s, &mut f_s);
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                if p == 0.0 {
                    continue;
                }
                // g_t(s, a) = f(s) + sum_s'' P(s''|s,a) F_{t+1}(s'') - F_t(s)
                expected_next(mdp, f_next, s * na + a, &mut pf);
                for k in 0..nf {
                    let gk = f_s[k] + pf[k] - f_t[s * nf + k];
                    term[k] = p * (dt[s] * gk + g[s * nf + k]);
                }
                for (s2, q) in mdp.successors(s, a).iter() {
                    for k in 0..nf {
                        g_next[s2 * nf + k] += q * term[k];
                    }
                }
            }
        }
        std::mem::swap(&mut g, &mut g_next);
    }
    g[observed * nf..(observed + 1) * nf].to_vec()
}

/// out = sum_{s'} P(s' | sa) x(s'), for a `[s, f]` matrix x.
#[inline]
fn expected_next(mdp: &TabularMdp, x: &[f64], sa: usize, out: &mut [f64]) {
    let nf = out.len();
    out.fill(0.0);
    for (s2, q) in mdp.successors_of_pair(sa).iter() {
        for (o, v) in out.iter_mut().zip(&x[s2 * nf..(s2 + 1) * nf]) {
            *o += q * v;
        }
    }
}
