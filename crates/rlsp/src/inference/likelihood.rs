//! Kernels for log p(s_0 | theta) and its gradient, given Alice's policy.
//!
//! - [`log_forward`]: alpha_t = D_t in log space (PAPER.md section 2), `[t, s]`.
//! - [`log_backward`]: beta_t(s) = p(s_H = s_0 | s_t = s), log space, `[t, s]`.
//! - [`gradient_forward_backward`]: the exact gradient of PAPER.md section 3a,
//!   about four O(H nnz(P)) passes plus one O(|S| F) contraction; it never
//!   underflows because alpha and beta stay in log space and every other
//!   quantity is a posterior probability.
//! - [`gradient_dp`]: the paper's dynamic program (section 3, Appendix B) in
//!   plain f64, O(H nnz(P) F); the reference the fast path is tested against.

use crate::mdp::{Row, TabularMdp};
use crate::planning::Policy;

/// log sum_i exp(term(i)) over a row, in two passes (max, then sum), so it
/// costs one `exp` per finite term and one `ln` per row.
#[inline]
fn log_sum_row(row: Row<'_>, term: impl Fn(usize, f64) -> f64) -> f64 {
    if row.len() == 1 {
        let (j, lp) = row.iter_log().next().unwrap();
        return term(j, lp);
    }
    let max = row
        .iter_log()
        .map(|(j, lp)| term(j, lp))
        .fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    let sum: f64 = row
        .iter_log()
        .map(|(j, lp)| term(j, lp))
        .filter(|&x| x > f64::NEG_INFINITY)
        .map(|x| (x - max).exp())
        .sum();
    max + sum.ln()
}

/// log D_t(s) for `t = 0..=H`, row-major `[t, s]`, from log D_0 = `log_initial`.
///
/// Implements D_{t+1}(s') = sum_{s,a} D_t(s) pi_t(a|s) P(s'|s,a) as a
/// log-sum-exp over the predecessors of s'. `log_pi` is [`Policy::log_probs`].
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
            *out = log_sum_row(mdp.predecessors(s2), |sa, lprob| {
                prev[sa / na] + lp[sa] + lprob
            });
        }
    }
    alpha
}

/// The backward messages: log beta_t(s) = log p(s_H = s_0 | s_t = s) as
/// `[t, s]` for `t = 0..=H`, and log [P beta_{t+1}](s, a) as `[t, s, a]` for
/// `t = 0..H`.
pub struct Backward {
    /// log beta, `[t, s]`.
    pub log_beta: Vec<f64>,
    /// log sum_{s'} P(s'|s,a) beta_{t+1}(s'), `[t, s, a]`.
    pub log_to_go: Vec<f64>,
}

/// Computes [`Backward`] for the observed state.
pub fn log_backward(mdp: &TabularMdp, log_pi: &[f64], horizon: usize, observed: usize) -> Backward {
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let mut log_beta = vec![f64::NEG_INFINITY; (horizon + 1) * n];
    let mut log_to_go = vec![f64::NEG_INFINITY; horizon * n * na];
    log_beta[horizon * n + observed] = 0.0;
    for t in (0..horizon).rev() {
        let (head, tail) = log_beta.split_at_mut((t + 1) * n);
        let (cur, next) = (&mut head[t * n..], &tail[..n]);
        let to_go = &mut log_to_go[t * n * na..(t + 1) * n * na];
        let lp = &log_pi[t * n * na..(t + 1) * n * na];
        for (sa, x) in to_go.iter_mut().enumerate() {
            *x = log_sum_row(mdp.successors_of_pair(sa), |s2, lprob| lprob + next[s2]);
        }
        for (s, b) in cur.iter_mut().enumerate() {
            let (lo, hi) = (s * na, (s + 1) * na);
            let terms = lp[lo..hi].iter().zip(&to_go[lo..hi]).map(|(a, b)| a + b);
            let max = terms.clone().fold(f64::NEG_INFINITY, f64::max);
            *b = if max == f64::NEG_INFINITY {
                max
            } else {
                max + terms.map(|x| (x - max).exp()).sum::<f64>().ln()
            };
        }
    }
    Backward {
        log_beta,
        log_to_go,
    }
}

/// The gradient of log p(s_0 | theta) by the forward-backward pass of
/// PAPER.md section 3a, from the policy, [`log_forward`] and
/// [`log_backward`].
///
/// With q_t(s, a) the posterior state-action marginals and
/// c_t(s, a) = q_t(s, a) - q_t(s) pi_t(a | s):
/// nu_{t+1}(s') = sum_{s,a} P(s'|s,a) [pi_t(a|s) nu_t(s) + c_t(s,a)], and the
/// gradient is (1 / tau) sum_s f(s) sum_{k=1..H} nu_k(s).
pub fn gradient_forward_backward(
    mdp: &TabularMdp,
    policy: &Policy,
    log_alpha: &[f64],
    backward: &Backward,
    observed: usize,
    temperature: f64,
) -> Vec<f64> {
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let h = policy.horizon();
    let log_pi = policy.log_probs();
    let log_p = log_alpha[h * n + observed];
    let mut nu = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut total = vec![0.0; n];
    let mut q = vec![0.0; na];
    for t in 0..h {
        let la = &log_alpha[t * n..(t + 1) * n];
        let lp = &log_pi[t * n * na..(t + 1) * n * na];
        let to_go = &backward.log_to_go[t * n * na..(t + 1) * n * na];
        next.fill(0.0);
        for s in 0..n {
            // Nothing flows from a state Alice cannot be in with no mass to push.
            if la[s] == f64::NEG_INFINITY && nu[s] == 0.0 {
                continue;
            }
            let pi = policy.row(t, s);
            let mut q_state = 0.0;
            for a in 0..na {
                let x = la[s] + lp[s * na + a] + to_go[s * na + a] - log_p;
                q[a] = if x > f64::NEG_INFINITY { x.exp() } else { 0.0 };
                q_state += q[a];
            }
            for a in 0..na {
                let weight = pi[a] * nu[s] + (q[a] - q_state * pi[a]);
                if weight == 0.0 {
                    continue;
                }
                for (s2, p) in mdp.successors(s, a).iter() {
                    next[s2] += p * weight;
                }
            }
        }
        std::mem::swap(&mut nu, &mut next);
        for (acc, &x) in total.iter_mut().zip(&nu) {
            *acc += x;
        }
    }
    contract(mdp, &total, temperature)
}

/// `sum_s weights(s) f(s) / temperature`: the one O(|S| F) step.
fn contract(mdp: &TabularMdp, weights: &[f64], temperature: f64) -> Vec<f64> {
    let nf = mdp.n_features();
    let mut grad = vec![0.0; nf];
    for (s, &w) in weights.iter().enumerate() {
        if w != 0.0 {
            for (g, &f) in grad.iter_mut().zip(mdp.state_features(s)) {
                *g += w * f;
            }
        }
    }
    grad.iter_mut().for_each(|g| *g /= temperature);
    grad
}

/// The paper's gradient DP (section 3) in plain f64, for reference.
///
/// Returns `(p(s_0 | theta), gradient)`, or `None` if a state probability
/// fell below the smallest normal f64 (at long horizons), where plain f64
/// loses precision silently; use [`gradient_forward_backward`] there.
pub fn gradient_dp(
    mdp: &TabularMdp,
    policy: &Policy,
    initial: &[f64],
    observed: usize,
    temperature: f64,
) -> Option<(f64, Vec<f64>)> {
    let n = mdp.n_states();
    let na = mdp.n_actions();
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
    // Backward expected features F_t(s), [t, s, f].
    let mut big_f = vec![0.0; (h + 1) * n * nf];
    big_f[h * n * nf..].copy_from_slice(mdp.features());
    let mut pf = vec![0.0; nf];
    for t in (0..h).rev() {
        let (head, tail) = big_f.split_at_mut((t + 1) * n * nf);
        let (cur, next) = (&mut head[t * n * nf..], &tail[..n * nf]);
        for s in 0..n {
            let row = &mut cur[s * nf..(s + 1) * nf];
            row.copy_from_slice(mdp.state_features(s));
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
    for t in 0..h {
        g_next.fill(0.0);
        let f_t = &big_f[t * n * nf..(t + 1) * n * nf];
        let f_next = &big_f[(t + 1) * n * nf..(t + 2) * n * nf];
        let dt = &d[t * n..(t + 1) * n];
        for s in 0..n {
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                if p == 0.0 {
                    continue;
                }
                // g_t(s, a) = f(s) + sum_s'' P(s''|s,a) F_{t+1}(s'') - F_t(s)
                expected_next(mdp, f_next, s * na + a, &mut pf);
                for k in 0..nf {
                    let gk = mdp.state_features(s)[k] + pf[k] - f_t[s * nf + k];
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
    let p = d[h * n + observed];
    let grad = (0..nf)
        .map(|k| g[observed * nf + k] / p / temperature)
        .collect();
    Some((p, grad))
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
