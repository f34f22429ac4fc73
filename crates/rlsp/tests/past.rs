//! The posterior over Alice's past against brute-force enumeration of every
//! trajectory on tiny random MDPs, deterministic and stochastic.
// The reference computations index like the formulas they restate.
#![allow(clippy::needless_range_loop)]

use proptest::prelude::*;
use rlsp::planning::{value_iteration, Reward};
use rlsp::{CoreError, InferenceProblem, Initial, Prior, TabularMdp};
use rlsp_core::testing::random_mdp;

/// Every trajectory (states, actions, joint probability) of `h` steps.
fn trajectories(
    mdp: &TabularMdp,
    start: &[f64],
    pi: &rlsp::planning::Policy,
    h: usize,
) -> Vec<(Vec<usize>, Vec<usize>, f64)> {
    let mut out = Vec::new();
    let mut stack: Vec<(Vec<usize>, Vec<usize>, f64)> = (0..mdp.n_states())
        .filter(|&s| start[s] > 0.0)
        .map(|s| (vec![s], vec![], start[s]))
        .collect();
    while let Some((states, actions, p)) = stack.pop() {
        let t = actions.len();
        if t == h {
            out.push((states, actions, p));
            continue;
        }
        let s = states[t];
        for a in 0..mdp.n_actions() {
            for (s2, q) in mdp.successors(s, a).iter() {
                let w = p * pi.row(t, s)[a] * q;
                if w > 0.0 {
                    let (mut st, mut ac) = (states.clone(), actions.clone());
                    st.push(s2);
                    ac.push(a);
                    stack.push((st, ac, w));
                }
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(crate::seeded::config(64))]

    #[test]
    fn marginals_and_the_most_likely_past_match_enumeration(
        seed in 0u64..1000, n in 2usize..6, na in 1usize..4, k in 1usize..4,
        h in 0usize..4, uniform in any::<bool>(), tau in 0.5f64..2.0,
    ) {
        let mdp = random_mdp(seed, n, na, 2, k);
        let theta = [((seed as f64) * 0.37).sin() * 2.0, ((seed as f64) * 0.71).cos()];
        let s0 = (seed as usize / 7) % n;
        let initial = if uniform { Initial::Uniform } else { Initial::Known(0) };
        let start: Vec<f64> = (0..n).map(|s| if uniform { 1.0 / n as f64 } else if s == 0 { 1.0 } else { 0.0 }).collect();
        let ip = InferenceProblem::new(&mdp, s0, &initial, h, tau, Prior::None).unwrap();
        let r = mdp.reward(&theta).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), h, tau).unwrap();
        let ending: Vec<_> = trajectories(&mdp, &start, &pi, h)
            .into_iter()
            .filter(|(st, _, _)| st[h] == s0)
            .collect();
        let z: f64 = ending.iter().map(|(_, _, p)| p).sum();
        let marginals = ip.posterior_marginals(&theta);
        let past = ip.most_likely_past(&theta);
        if z == 0.0 {
            let unreachable = |e: &Result<_, CoreError>| matches!(e, Err(CoreError::Unreachable { .. }));
            prop_assert!(unreachable(&marginals.map(|_| ())), "marginals");
            prop_assert!(unreachable(&past.map(|_| ())), "most likely past");
            return Ok(());
        }
        let m = marginals.unwrap();
        prop_assert_eq!(m.len(), (h + 1) * n);
        for t in 0..=h {
            let row = &m[t * n..(t + 1) * n];
            prop_assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            for s in 0..n {
                let brute: f64 = ending.iter().filter(|(st, _, _)| st[t] == s).map(|(_, _, p)| p).sum::<f64>() / z;
                prop_assert!((row[s] - brute).abs() < 1e-9, "t {} s {}: {} vs {}", t, s, row[s], brute);
            }
        }
        let past = past.unwrap();
        let best = ending.iter().map(|(_, _, p)| *p).fold(0.0, f64::max);
        prop_assert!((past.log_probability - best.ln()).abs() < 1e-9, "{} vs {}", past.log_probability, best.ln());
        // The path itself has that probability and ends at s_0.
        prop_assert_eq!(past.states.len(), h + 1);
        prop_assert_eq!(past.actions.len(), h);
        prop_assert_eq!(past.states[h], s0);
        let mut p = start[past.states[0]];
        for t in 0..h {
            let (s, a, s2) = (past.states[t], past.actions[t], past.states[t + 1]);
            let q: f64 = mdp.successors(s, a).iter().filter(|&(x, _)| x == s2).map(|(_, q)| q).sum();
            p *= pi.row(t, s)[a] * q;
        }
        prop_assert!((p.ln() - best.ln()).abs() < 1e-9);
    }
}

#[test]
fn the_rooms_alice_walked_around_the_vase() {
    let problem = rlsp::Problem::by_name("room/default").unwrap();
    let theta = problem.true_theta().unwrap();
    let ip = InferenceProblem::new(
        problem.mdp(),
        problem.observed_state,
        &problem.start,
        problem.horizon,
        1.0,
        Prior::None,
    )
    .unwrap();
    let past = ip.most_likely_past(theta).unwrap();
    assert_eq!(past.states[0], problem.initial_state().unwrap());
    assert_eq!(*past.states.last().unwrap(), problem.observed_state);
    // No state of the most likely past has a broken vase.
    let broken = problem
        .mdp()
        .feature_names()
        .iter()
        .position(|f| f == "broken_vases")
        .unwrap();
    assert!(past
        .states
        .iter()
        .all(|&s| problem.mdp().state_features(s).get(broken) == 0.0));
    let m = ip.posterior_marginals(theta).unwrap();
    let n = problem.mdp().n_states();
    assert!((m[problem.horizon * n + problem.observed_state] - 1.0).abs() < 1e-12);
}
