//! Shared fixtures for tests: seeded random MDPs and a finite-difference
//! checker.

use crate::mdp::{TabularMdp, Transitions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random MDP from a seed: each state-action pair has 1 to `max_successors`
/// successors with random probabilities (exactly one successor per pair if
/// `max_successors` is 1, stored deterministically); features are uniform in
/// [-1, 1]; action 0 is the no-op.
///
/// # Panics
/// If a size is zero.
pub fn random_mdp(
    seed: u64,
    n_states: usize,
    n_actions: usize,
    n_features: usize,
    max_successors: usize,
) -> TabularMdp {
    random_mdp_within(
        seed,
        n_states,
        n_actions,
        n_features,
        max_successors,
        n_states,
    )
}

/// Like [`random_mdp`], but every successor of state s lies in
/// `s - band ..= s + band` (clamped to the states), so that little of a
/// large MDP is reachable in a few steps from one state.
///
/// # Panics
/// If a size is zero.
pub fn random_mdp_within(
    seed: u64,
    n_states: usize,
    n_actions: usize,
    n_features: usize,
    max_successors: usize,
    band: usize,
) -> TabularMdp {
    assert!(n_states > 0 && n_actions > 0 && max_successors > 0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let window = |sa: usize| {
        let s = sa / n_actions;
        s.saturating_sub(band)..(s + band + 1).min(n_states)
    };
    let transitions = if max_successors == 1 {
        Transitions::Deterministic {
            next: (0..n_states * n_actions)
                .map(|sa| rng.random_range(window(sa)) as u32)
                .collect(),
        }
    } else {
        let mut offsets = vec![0u32];
        let mut successors = Vec::new();
        let mut probs = Vec::new();
        for sa in 0..n_states * n_actions {
            let range = window(sa);
            let k = rng.random_range(1..=max_successors.min(range.len()));
            let mut chosen: Vec<u32> = Vec::with_capacity(k);
            while chosen.len() < k {
                let s = rng.random_range(range.clone()) as u32;
                if !chosen.contains(&s) {
                    chosen.push(s);
                }
            }
            chosen.sort_unstable();
            let weights: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
            let total: f64 = weights.iter().sum();
            successors.extend(chosen);
            probs.extend(weights.iter().map(|w| w / total));
            offsets.push(successors.len() as u32);
        }
        Transitions::Stochastic {
            offsets,
            successors,
            probs,
        }
    };
    let features = (0..n_states * n_features)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let names = (0..n_features).map(|i| format!("f{i}")).collect();
    TabularMdp::new(n_states, n_actions, 0, transitions, features, names)
        .expect("random MDPs are valid by construction")
}

/// A random stochastic MDP whose pairs share `n_outcomes` random successor
/// rows ("post-decision states", as in the apples problems), each row with
/// 1 to `max_successors` states.
///
/// # Panics
/// If a size is zero.
pub fn random_shared_rows_mdp(
    seed: u64,
    n_states: usize,
    n_actions: usize,
    n_features: usize,
    n_outcomes: usize,
    max_successors: usize,
) -> TabularMdp {
    assert!(n_states > 0 && n_actions > 0 && n_outcomes > 0 && max_successors > 0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rows: Vec<Vec<(u32, f64)>> = (0..n_outcomes)
        .map(|_| {
            let k = rng.random_range(1..=max_successors.min(n_states));
            let mut chosen: Vec<u32> = Vec::with_capacity(k);
            while chosen.len() < k {
                let s = rng.random_range(0..n_states) as u32;
                if !chosen.contains(&s) {
                    chosen.push(s);
                }
            }
            chosen.sort_unstable();
            let weights: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
            let total: f64 = weights.iter().sum();
            chosen
                .into_iter()
                .zip(weights.iter().map(|w| w / total))
                .collect()
        })
        .collect();
    let (mut offsets, mut successors, mut probs) = (vec![0u32], Vec::new(), Vec::new());
    for _ in 0..n_states * n_actions {
        for &(s, p) in &rows[rng.random_range(0..n_outcomes)] {
            successors.push(s);
            probs.push(p);
        }
        offsets.push(successors.len() as u32);
    }
    let features = (0..n_states * n_features)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let names = (0..n_features).map(|i| format!("f{i}")).collect();
    let transitions = Transitions::Stochastic {
        offsets,
        successors,
        probs,
    };
    TabularMdp::new(n_states, n_actions, 0, transitions, features, names)
        .expect("random MDPs are valid by construction")
}

/// Central finite differences of `f` at `x` with step `eps`.
pub fn finite_difference(x: &[f64], eps: f64, mut f: impl FnMut(&[f64]) -> f64) -> Vec<f64> {
    let mut point = x.to_vec();
    (0..x.len())
        .map(|i| {
            point[i] = x[i] + eps;
            let up = f(&point);
            point[i] = x[i] - eps;
            let down = f(&point);
            point[i] = x[i];
            (up - down) / (2.0 * eps)
        })
        .collect()
}

/// max_i |a_i - b_i| / max(|b|_inf, floor): the relative error of `a` against
/// the reference `b`, with `floor` guarding near-zero gradients.
pub fn relative_error(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// A state `steps` moves from `from` (always taking the first successor of
/// the last action): a state Alice can be in after exactly `steps`
/// actions from `from`, an observed state the likelihood accepts.
pub fn reachable_state(mdp: &TabularMdp, from: usize, steps: usize) -> usize {
    let last = mdp.n_actions() - 1;
    (0..steps).fold(from, |s, _| {
        let (index, _, _) = mdp.successors_of_pair(s * mdp.n_actions() + last).parts();
        index[0] as usize
    })
}
