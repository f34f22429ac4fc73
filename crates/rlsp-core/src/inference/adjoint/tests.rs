//! Tests of the adjoint pass's workspace reuse and parallel folds.

use super::*;
use crate::inference::{GradientAlgorithm, InferenceProblem, Initial, Prior};
use crate::parallel::{PARALLEL_MIN, TEST_PARALLEL_MIN};
use crate::testing::{random_mdp, random_shared_rows_mdp};
use std::sync::atomic::Ordering;

/// A workspace whose every buffer holds `x`, as if a different problem
/// had used it.
fn poisoned(x: f64, never_replay: bool) -> Workspace {
    let big = || vec![x; 1 << 16];
    Workspace {
        values: big(),
        hot: big(),
        cold: big(),
        linear: big(),
        flows: big(),
        sums: big(),
        weights: big(),
        tables: big(),
        norms: big(),
        betas: big(),
        never_replay,
        replayed_steps: 0,
        vectors: [big(), big(), big(), big()],
    }
}

#[test]
fn stale_workspace_contents_never_matter() {
    // Pass 1 writes the replay columns only where the step reads them,
    // and pass 2 reads nothing else: whatever the buffers held before,
    // the results are bit-identical to a fresh workspace's.
    let mut checked = 0;
    for seed in 0..60u64 {
        let tau = [0.7, 0.05, 0.01][seed as usize % 3];
        let mdp = match seed % 4 {
            0 => random_mdp(seed, 40, 3, 3, 1),
            1 => random_mdp(seed, 40, 3, 3, 3),
            2 => random_shared_rows_mdp(seed, 40, 4, 3, 12, 3),
            _ => random_mdp(seed, 200, 4, 3, 1),
        };
        let initial = if seed % 5 == 0 {
            Initial::Known(1)
        } else {
            Initial::Uniform
        };
        let h = [1, 5, 15, 40][seed as usize / 4 % 4];
        let Ok(ip) = InferenceProblem::new(&mdp, 0, &initial, h, tau, Prior::None) else {
            continue;
        };
        let theta = [0.4, -0.3, 0.2].map(|x| x * 0.7 / tau);
        let reward = ip.active_mdp().reward(&theta).unwrap();
        let Some(setup) = ip.setup(&reward) else {
            continue;
        };
        for never_replay in [false, true] {
            let mut fresh = Workspace {
                never_replay,
                ..Default::default()
            };
            let want = format!("{:?}", log_likelihood_adjoint(&setup, &mut fresh));
            let want_p = format!("{:?}", log_likelihood(&setup, &mut Workspace::default()));
            for x in [f64::NAN, -1.0, 0.0, 1e300, 0.5, f64::NEG_INFINITY] {
                let mut ws = poisoned(x, never_replay);
                for _ in 0..2 {
                    let got = format!("{:?}", log_likelihood_adjoint(&setup, &mut ws));
                    assert_eq!(want, got, "seed {seed}, buffers {x}");
                }
                let got_p = format!("{:?}", log_likelihood(&setup, &mut ws));
                assert_eq!(want_p, got_p, "seed {seed}, buffers {x}");
            }
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
}

#[test]
fn parallel_blocks_give_identical_numbers() {
    // These MDPs are below the size where kernels split work across
    // threads; lower it so the parallel folds run, on 1 and 2 threads,
    // against the serial path.
    // A stochastic MDP with shared rows (as the apples problems have) and
    // a deterministic one (as the room and batteries problems).
    let mdps = [
        random_shared_rows_mdp(11, 400, 5, 3, 60, 3),
        random_mdp(12, 400, 5, 3, 1),
    ];
    let gradient = |mdp: &crate::mdp::TabularMdp| {
        let observed = crate::testing::reachable_state(mdp, 0, 20);
        let ip =
            InferenceProblem::new(mdp, observed, &Initial::Uniform, 20, 1.0, Prior::None).unwrap();
        let theta = vec![0.2; mdp.n_features()];
        // The gradient keeps pass 1's replay columns; the likelihood alone
        // runs pass 1's other kernels.
        let gradient = ip
            .log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
            .unwrap();
        (gradient, ip.log_likelihood(&theta).unwrap().to_bits())
    };
    let on = |threads: usize, f: &(dyn Fn() -> Vec<String> + Sync)| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    };
    let all = || {
        mdps.iter()
            .map(|mdp| format!("{:?}", gradient(mdp)))
            .collect::<Vec<_>>()
    };
    let serial = all();
    TEST_PARALLEL_MIN.store(1, Ordering::Relaxed);
    let (one, two) = (on(1, &all), on(2, &all));
    TEST_PARALLEL_MIN.store(usize::MAX, Ordering::Relaxed);
    let serial_again = all();
    TEST_PARALLEL_MIN.store(PARALLEL_MIN, Ordering::Relaxed);
    assert_eq!(serial, one);
    assert_eq!(serial, two);
    assert_eq!(serial, serial_again);
}
