//! Side-effect penalties of the baselines (PAPER.md section 5): a deviation
//! measure against a baseline, times a weight.
//!
//! - [`feature_deviation`]: || f(s) - f(s_0) ||_2 against the start state.
//! - [`relative_reachability`]: undiscounted relative reachability
//!   (Krakovna et al. 2018) against the inaction (no-op) rollout from s_0.

use crate::mdp::TabularMdp;

/// || f(s) - f(s_ref) ||_2 for every state.
pub fn feature_deviation(mdp: &TabularMdp, reference: usize) -> Vec<f64> {
    let f_ref = mdp.state_features(reference);
    (0..mdp.n_states())
        .map(|s| {
            mdp.state_features(s)
                .iter()
                .zip(f_ref)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// Columns of the coverage matrix handled together; the inner loops run over
/// a block, contiguous in memory, so they vectorise.
const BLOCK: usize = 32;

/// The relative-reachability penalty for `h` steps, `[t, s]` with
/// `t = 0..h`, divided by its maximum (all zero if the maximum is zero).
///
/// - coverage C = I, then `h` times C(s, k) <- max_a sum_s' P(s'|s,a) C(s', k);
/// - baselines b_0 = point mass on `start`, b_{t+1} = b_t under the no-op;
/// - penalty_t(s) = sum_{s_b} b_t(s_b) sum_k max(C(s_b, k) - C(s, k), 0).
///
/// C is never stored whole: columns are computed in blocks, and each block
/// adds its share of sum_k max(C(u, k) - C(s, k), 0) for every state u in the
/// baselines' support. Memory is O(|S| (|support| + block)); time is
/// O(h nnz(P) |S|).
pub fn relative_reachability(mdp: &TabularMdp, start: usize, h: usize) -> Vec<f64> {
    let n = mdp.n_states();
    let baselines = inaction_baselines(mdp, start, h);
    let support: Vec<usize> = (0..n)
        .filter(|&s| (0..h).any(|t| baselines[t * n + s] > 0.0))
        .collect();
    // shortfall[u][s] = sum_k max(C(u, k) - C(s, k), 0), u over the support.
    let mut shortfall = vec![0.0; support.len() * n];
    let mut cov = vec![0.0; n * BLOCK];
    let mut next = vec![0.0; n * BLOCK];
    let mut acc = [0.0; BLOCK];
    for first in (0..n).step_by(BLOCK) {
        let width = BLOCK.min(n - first);
        cov.fill(0.0);
        for j in 0..width {
            cov[(first + j) * BLOCK + j] = 1.0;
        }
        for _ in 0..h {
            for s in 0..n {
                let out = &mut next[s * BLOCK..(s + 1) * BLOCK];
                out.fill(f64::NEG_INFINITY);
                for a in 0..mdp.n_actions() {
                    acc.fill(0.0);
                    for (s2, p) in mdp.successors(s, a).iter() {
                        let row = &cov[s2 * BLOCK..(s2 + 1) * BLOCK];
                        for (x, &c) in acc.iter_mut().zip(row) {
                            *x += p * c;
                        }
                    }
                    for (o, &x) in out.iter_mut().zip(&acc) {
                        *o = o.max(x);
                    }
                }
            }
            std::mem::swap(&mut cov, &mut next);
        }
        for (i, &u) in support.iter().enumerate() {
            let cu = &cov[u * BLOCK..(u + 1) * BLOCK];
            let out = &mut shortfall[i * n..(i + 1) * n];
            for (s, o) in out.iter_mut().enumerate() {
                let cs = &cov[s * BLOCK..(s + 1) * BLOCK];
                *o += cu
                    .iter()
                    .zip(cs)
                    .map(|(a, b)| (a - b).max(0.0))
                    .sum::<f64>();
            }
        }
    }
    let mut penalty = vec![0.0; h * n];
    for t in 0..h {
        let row = &mut penalty[t * n..(t + 1) * n];
        for (i, &u) in support.iter().enumerate() {
            let b = baselines[t * n + u];
            if b > 0.0 {
                for (p, &d) in row.iter_mut().zip(&shortfall[i * n..(i + 1) * n]) {
                    *p += b * d;
                }
            }
        }
    }
    let max = penalty.iter().copied().fold(0.0, f64::max);
    if max > 0.0 {
        penalty.iter_mut().for_each(|p| *p /= max);
    }
    penalty
}

/// b_t for `t = 0..h`, `[t, s]`: the no-op rollout's state distributions.
fn inaction_baselines(mdp: &TabularMdp, start: usize, h: usize) -> Vec<f64> {
    let n = mdp.n_states();
    let mut b = vec![0.0; h * n];
    if h == 0 {
        return b;
    }
    b[start] = 1.0;
    for t in 1..h {
        let (head, tail) = b.split_at_mut(t * n);
        let (prev, cur) = (&head[(t - 1) * n..], &mut tail[..n]);
        for (s, &mass) in prev.iter().enumerate() {
            if mass > 0.0 {
                for (s2, p) in mdp.successors(s, mdp.noop()).iter() {
                    cur[s2] += mass * p;
                }
            }
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::Transitions;

    /// Three states: 0 can go to 1 (action 1) or stay; 1 can go to 2 or stay;
    /// 2 is absorbing. Action 0 is the no-op.
    fn one_way() -> TabularMdp {
        TabularMdp::new(
            3,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 2, 2, 2],
            },
            vec![0.0; 3],
            vec!["x".into()],
        )
        .unwrap()
    }

    #[test]
    fn moving_away_from_the_baseline_is_penalised() {
        let mdp = one_way();
        // h = 2: from 0 the agent can be at {0, 1, 2} after two steps; from 1
        // at {1, 2}; from 2 only at 2. Baseline: stays at 0.
        let pen = relative_reachability(&mdp, 0, 2);
        // shortfall(0, s): s=0 loses nothing, s=1 loses {0}, s=2 loses {0, 1}.
        assert_eq!(&pen[..3], &[0.0, 0.5, 1.0]);
        assert_eq!(&pen[3..], &[0.0, 0.5, 1.0]);
    }

    #[test]
    fn blocks_do_not_change_the_result() {
        // A 70-state ring (more than two blocks) with a one-way exit.
        let n = 70;
        let mut next = Vec::new();
        for s in 0..n {
            next.push(s as u32); // no-op
            next.push(((s + 1) % (n - 1)) as u32);
            next.push(if s == 5 { (n - 1) as u32 } else { s as u32 });
        }
        let mdp = TabularMdp::new(
            n,
            3,
            0,
            Transitions::Deterministic { next },
            vec![0.0; n],
            vec!["x".into()],
        )
        .unwrap();
        let pen = relative_reachability(&mdp, 0, 3);
        // Naive dense coverage for comparison.
        let mut cov = vec![0.0; n * n];
        for s in 0..n {
            cov[s * n + s] = 1.0;
        }
        for _ in 0..3 {
            let mut new = vec![0.0; n * n];
            for s in 0..n {
                for a in 0..3 {
                    for (s2, _) in mdp.successors(s, a).iter() {
                        for k in 0..n {
                            new[s * n + k] = f64::max(new[s * n + k], cov[s2 * n + k]);
                        }
                    }
                }
            }
            cov = new;
        }
        let raw: Vec<f64> = (0..n)
            .map(|s| (0..n).map(|k| (cov[k] - cov[s * n + k]).max(0.0)).sum())
            .collect();
        let max = raw.iter().copied().fold(0.0, f64::max);
        for s in 0..n {
            assert!((pen[s] - raw[s] / max).abs() < 1e-12, "state {s}");
        }
    }

    #[test]
    fn deviation_is_the_feature_distance() {
        let mdp = TabularMdp::new(
            2,
            1,
            0,
            Transitions::Deterministic { next: vec![0, 1] },
            vec![0.0, 0.0, 3.0, 4.0],
            vec!["a".into(), "b".into()],
        )
        .unwrap();
        assert_eq!(feature_deviation(&mdp, 0), vec![0.0, 5.0]);
    }
}
