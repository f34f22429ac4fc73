//! The evidence for every horizon from one pass equals separate likelihood
//! runs, one per horizon.

use proptest::prelude::*;
use rlsp::{CoreError, InferenceProblem, Initial, Prior, Problem};
use rlsp_core::testing::random_mdp;

fn separate(
    mdp: &rlsp::TabularMdp,
    s0: usize,
    start: &Initial,
    h: usize,
    tau: f64,
    theta: &[f64],
) -> f64 {
    let p = InferenceProblem::new(mdp, s0, start, h, tau, Prior::None).unwrap();
    match p.log_likelihood(theta) {
        Ok(x) => x,
        Err(CoreError::Unreachable { .. }) => f64::NEG_INFINITY,
        Err(e) => panic!("{e}"),
    }
}

fn agree(a: f64, b: f64) -> bool {
    (a == f64::NEG_INFINITY && b == f64::NEG_INFINITY) || (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}

proptest! {
    #![proptest_config(crate::seeded::config(48))]

    #[test]
    fn one_pass_equals_a_run_per_horizon(
        seed in 0u64..1000, n in 2usize..12, na in 1usize..4, k in 1usize..4,
        uniform in any::<bool>(), tau in 0.3f64..3.0,
    ) {
        let mdp = random_mdp(seed, n, na, 2, k);
        let theta: Vec<f64> = (0..2).map(|i| ((seed + i) as f64).sin()).collect();
        let start = if uniform { Initial::Uniform } else { Initial::Known(0) };
        let s0 = (seed as usize) % n;
        let p = InferenceProblem::new(&mdp, s0, &start, 3, tau, Prior::None).unwrap();
        let e = p.horizon_evidence(&theta, 8).unwrap();
        prop_assert_eq!(e.len(), 9);
        for (h, &x) in e.iter().enumerate() {
            let y = separate(&mdp, s0, &start, h, tau, &theta);
            prop_assert!(agree(x, y), "H = {}: {} vs {}", h, x, y);
        }
    }
}

/// Every entry of one pass up to `max` against separate runs, at the true
/// reward, from the problem's start and from a uniform one.
fn agree_with_separate_runs(names: &[&str], max: usize) {
    for &name in names {
        let problem = Problem::by_name(name).unwrap();
        let theta = problem.true_theta().unwrap().to_vec();
        for start in [problem.start.clone(), Initial::Uniform] {
            let p = InferenceProblem::new(
                problem.mdp(),
                problem.observed_state,
                &start,
                1,
                1.0,
                Prior::None,
            )
            .unwrap();
            let e = p.horizon_evidence(&theta, max).unwrap();
            for (h, &x) in e.iter().enumerate() {
                let (mdp, s0) = (problem.mdp(), problem.observed_state);
                let y = separate(mdp, s0, &start, h, 1.0, &theta);
                assert!(agree(x, y), "{name} H = {h}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn the_paper_problems_agree_at_their_true_reward() {
    agree_with_separate_runs(&["room/default", "apples/default", "batteries/hard"], 20);
}

/// On a larger world the pass runs on the part within reach of a start that
/// can end at s_0 (known start) and, with a uniform start, on the states
/// near s_0: both must still equal the separate runs, stochastic dynamics
/// included.
#[test]
fn families_agree_on_their_reachable_part() {
    agree_with_separate_runs(&["room/grid-16-3", "apples/grid-6-2"], 14);
}
