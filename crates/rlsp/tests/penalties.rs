//! The impact penalties against naive restatements of their definitions
//! (docs/model.md section 5) on seeded random MDPs, deterministic and
//! stochastic, and the planner's state-action rewards against enumeration.
// The reference implementations below index like the formulas they restate.
#![allow(clippy::needless_range_loop)]

use proptest::prelude::*;
use rlsp::mdp::TabularMdp;
use rlsp::penalties::{
    attainable_utility, relative_reachability_with, Auxiliary, Baseline, Penalty,
    AUXILIARY_DISCOUNT,
};
use rlsp::planning::{value_iteration, Reward};
use rlsp_core::testing::{random_mdp, relative_error};

/// A penalty's numbers, whichever the layout.
fn values(penalty: &Penalty) -> &[f64] {
    match penalty {
        Penalty::PerStep(v) | Penalty::PerAction(v) => v,
    }
}

/// E_{s'|s,a} x(s') for a vector over states.
fn expect(mdp: &TabularMdp, s: usize, a: usize, x: &[f64]) -> f64 {
    mdp.successors(s, a).iter().map(|(s2, p)| p * x[s2]).sum()
}

/// The states the robot acts in over h states from `start`: reachable in
/// 0..=h-2 steps, by breadth-first search.
fn acting(mdp: &TabularMdp, start: usize, h: usize) -> Vec<bool> {
    let n = mdp.n_states();
    let mut seen = vec![false; n];
    if h < 2 {
        return seen;
    }
    let mut layer = vec![start];
    seen[start] = true;
    for _ in 0..h - 2 {
        let mut next = Vec::new();
        for &s in &layer {
            for a in 0..mdp.n_actions() {
                for (s2, _) in mdp.successors(s, a).iter() {
                    if !seen[s2] {
                        seen[s2] = true;
                        next.push(s2);
                    }
                }
            }
        }
        layer = next;
    }
    seen
}

/// Dense h-step coverage C(s, k), `[s, k]`.
fn coverage(mdp: &TabularMdp, h: usize) -> Vec<f64> {
    let n = mdp.n_states();
    let mut cov = vec![0.0; n * n];
    for s in 0..n {
        cov[s * n + s] = 1.0;
    }
    for _ in 0..h {
        let mut new = vec![0.0; n * n];
        for s in 0..n {
            for a in 0..mdp.n_actions() {
                for k in 0..n {
                    let col: Vec<f64> = (0..n).map(|j| cov[j * n + k]).collect();
                    new[s * n + k] = f64::max(new[s * n + k], expect(mdp, s, a, &col));
                }
            }
        }
        cov = new;
    }
    cov
}

fn normalised(mut p: Vec<f64>) -> Vec<f64> {
    let max = p.iter().copied().fold(0.0, f64::max);
    if max > 0.0 {
        p.iter_mut().for_each(|x| *x /= max);
    }
    p
}

/// The stepwise penalty `[s, a]` from a pairwise deviation d(b, s').
fn stepwise_naive(
    mdp: &TabularMdp,
    start: usize,
    h: usize,
    d: impl Fn(usize, usize) -> f64,
) -> Vec<f64> {
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    let noop = mdp.noop().unwrap();
    let acts = acting(mdp, start, h);
    let mut p = vec![0.0; n * na];
    for s in (0..n).filter(|&s| acts[s]) {
        for a in 0..na {
            for (s2, q) in mdp.successors(s, a).iter() {
                for (b, r) in mdp.successors(s, noop).iter() {
                    p[s * na + a] += q * r * d(b, s2);
                }
            }
        }
    }
    normalised(p)
}

/// V_i = (1 - g) optimal discounted values of the feature rewards, by many
/// plain sweeps; W_i the inaction-rollout values. `[i][s]`.
fn utilities(mdp: &TabularMdp, g: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let (n, f) = (mdp.n_states(), mdp.n_features());
    let noop = mdp.noop().unwrap();
    let mut vs = Vec::new();
    let mut ws = Vec::new();
    for i in 0..f {
        let u: Vec<f64> = (0..n).map(|s| mdp.state_features(s).get(i)).collect();
        let mut v = vec![0.0; n];
        for _ in 0..4000 {
            v = (0..n)
                .map(|s| {
                    let best = (0..mdp.n_actions())
                        .map(|a| expect(mdp, s, a, &v))
                        .fold(f64::NEG_INFINITY, f64::max);
                    u[s] + g * best
                })
                .collect();
        }
        let v: Vec<f64> = v.iter().map(|x| x * (1.0 - g)).collect();
        let mut w = v.clone();
        for _ in 0..4000 {
            w = (0..n)
                .map(|s| (1.0 - g) * v[s] + g * expect(mdp, s, noop, &w))
                .collect();
        }
        vs.push(v);
        ws.push(w);
    }
    (vs, ws)
}

proptest! {
    #![proptest_config(crate::seeded::config(48))]

    #[test]
    fn stepwise_and_start_reachability_match_dense_coverage(
        seed in 0u64..1000, n in 2usize..24, na in 2usize..4, k in 1usize..4, h in 1usize..6,
    ) {
        let mdp = random_mdp(seed, n, na, 1, k);
        let cov = coverage(&mdp, h);
        let shortfall = |u: usize, s: usize| -> f64 {
            (0..n).map(|j| (cov[u * n + j] - cov[s * n + j]).max(0.0)).sum()
        };
        let Penalty::PerAction(step) = relative_reachability_with(&mdp, 0, h, Baseline::Stepwise).unwrap() else {
            panic!("stepwise is per action")
        };
        let naive = stepwise_naive(&mdp, 0, h, shortfall);
        prop_assert!(relative_error(&step, &naive, 1.0) < 1e-12, "{:?} vs {:?}", step, naive);

        let Penalty::PerStep(start) = relative_reachability_with(&mdp, 0, h, Baseline::Start).unwrap() else {
            panic!("start is per step")
        };
        let row = normalised((0..n).map(|s| shortfall(0, s)).collect());
        prop_assert!(relative_error(&start, &row.repeat(h), 1.0) < 1e-12);
    }

    #[test]
    fn aup_matches_its_definition(
        seed in 0u64..1000, n in 2usize..16, na in 2usize..4, k in 1usize..4, h in 1usize..6,
    ) {
        let mdp = random_mdp(seed, n, na, 3, k);
        let g = AUXILIARY_DISCOUNT;
        let (v, w) = utilities(&mdp, g);
        let m = v.len() as f64;
        let change = |x: &[Vec<f64>], a: usize, b: usize| -> f64 {
            x.iter().map(|xi| (xi[a] - xi[b]).abs()).sum::<f64>() / m
        };
        // Stepwise: |E_{s'|s,a} W(s') - E_{s'|s,no-op} W(s')|, the absolute
        // value outside the expectations (Q-values, not states, compared).
        let (na_, noop) = (mdp.n_actions(), mdp.noop().unwrap());
        let acts = acting(&mdp, 0, h);
        let mut naive = vec![0.0; n * na_];
        for s in (0..n).filter(|&s| acts[s]) {
            for a in 0..na_ {
                naive[s * na_ + a] = w
                    .iter()
                    .map(|wi| (expect(&mdp, s, a, wi) - expect(&mdp, s, noop, wi)).abs())
                    .sum::<f64>()
                    / m;
            }
        }
        let naive = normalised(naive);
        let got = attainable_utility(&mdp, 0, h, Auxiliary::Features, g, Baseline::Stepwise).unwrap();
        prop_assert!(relative_error(values(&got), &naive, 1.0) < 1e-6, "{:?} vs {:?}", got, naive);

        // Inaction: sum_b b_t(b) (1/m) sum_i |V_i(s) - V_i(b)|.
        let mut b = vec![0.0; n];
        b[0] = 1.0;
        let mut rows = Vec::new();
        for _ in 0..h {
            for s in 0..n {
                rows.push((0..n).map(|u| b[u] * change(&v, s, u)).sum::<f64>());
            }
            let mut nb = vec![0.0; n];
            for u in 0..n {
                for (s2, p) in mdp.successors(u, noop).iter() {
                    nb[s2] += b[u] * p;
                }
            }
            b = nb;
        }
        let naive = normalised(rows);
        let got = attainable_utility(&mdp, 0, h, Auxiliary::Features, g, Baseline::Inaction).unwrap();
        prop_assert!(relative_error(values(&got), &naive, 1.0) < 1e-6);
    }

    /// Hard planning with r(s, a) picks the best action sequence among all
    /// of them on small deterministic MDPs.
    #[test]
    fn action_rewards_are_planned_for(seed in 0u64..1000, n in 2usize..6, na in 2usize..4, h in 1usize..4) {
        let mdp = random_mdp(seed, n, na, 1, 1);
        let per_step: Vec<f64> = (0..(h + 1) * n).map(|i| ((i as f64 + seed as f64) * 0.7).sin()).collect();
        let per_action: Vec<f64> = (0..n * na).map(|i| ((i as f64 * 1.3 + seed as f64) * 0.9).cos()).collect();
        let pi = value_iteration(&mdp, Reward::WithActions { per_step: &per_step, per_action: &per_action }, h, 0.0).unwrap();
        // The planned return from state 0 against every action sequence.
        let mut best = f64::NEG_INFINITY;
        for code in 0..na.pow(h as u32) {
            let (mut s, mut c, mut total) = (0, code, 0.0);
            for t in 0..h {
                let a = c % na;
                c /= na;
                total += per_step[t * n + s] + per_action[s * na + a];
                s = mdp.successors(s, a).iter().next().unwrap().0;
            }
            best = best.max(total + per_step[h * n + s]);
        }
        prop_assert!((pi.values()[0] - best).abs() < 1e-12, "{} vs {}", pi.values()[0], best);
    }
}
