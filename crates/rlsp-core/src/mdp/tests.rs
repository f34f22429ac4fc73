//! Unit tests of the MDP layouts and checks.

use super::*;

/// Two states, two actions: action 0 stays, action 1 flips a fair coin.
fn coin() -> TabularMdp {
    TabularMdp::new(
        2,
        2,
        0,
        Transitions::Stochastic {
            offsets: vec![0, 1, 3, 4, 6],
            successors: vec![0, 0, 1, 1, 0, 1],
            probs: vec![1.0, 0.5, 0.5, 1.0, 0.5, 0.5],
        },
        vec![0.0, 1.0],
        vec!["in_one".into()],
    )
    .unwrap()
}

#[test]
fn predecessors_are_the_transpose() {
    let mdp = coin();
    let mut preds: Vec<_> = mdp.predecessors(1).collect();
    preds.sort_by_key(|&(sa, _)| sa);
    // (s=0,a=1) with 0.5, (s=1,a=0) with 1, (s=1,a=1) with 0.5.
    assert_eq!(preds, vec![(1, 0.5), (2, 1.0), (3, 0.5)]);
    assert_eq!(mdp.n_transitions(), 6);
    // The two coin flips share one stored row.
    assert_eq!(mdp.n_rows(), 3);
    assert!(!mdp.is_deterministic());
}

#[test]
fn rows_must_sum_to_one() {
    let err = TabularMdp::new(
        1,
        1,
        0,
        Transitions::Stochastic {
            offsets: vec![0, 1],
            successors: vec![0],
            probs: vec![0.9],
        },
        vec![],
        vec![],
    )
    .unwrap_err();
    assert!(err.to_string().contains("sums to 0.9"), "{err}");
}

#[test]
fn successors_must_be_states() {
    let err = TabularMdp::new(
        2,
        1,
        0,
        Transitions::Deterministic { next: vec![0, 2] },
        vec![],
        vec![],
    )
    .unwrap_err();
    assert!(err.to_string().contains("leads to 2"), "{err}");
}

#[test]
fn reward_is_features_times_theta() {
    let mdp = coin();
    assert_eq!(mdp.reward(&[2.0]).unwrap(), vec![0.0, 2.0]);
    assert!(matches!(
        mdp.reward(&[1.0, 2.0]),
        Err(CoreError::ThetaLength {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        mdp.reward(&[f64::NAN]),
        Err(CoreError::NonFinite { .. })
    ));
}

/// A stochastic MDP of `n_states` x `n_actions` pairs, each pair given one
/// of `n_rows` random rows (most rows shared), as expanded rows.
fn shared_rows(seed: u64, n_states: usize, n_actions: usize, n_rows: usize) -> Transitions {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let rows: Vec<Vec<(u32, f64)>> = (0..n_rows)
        .map(|_| {
            let k = rng.random_range(1..=3.min(n_states));
            let mut states: Vec<u32> = (0..n_states as u32).collect();
            states.sort_by_key(|_| rng.random::<u32>());
            let mut row: Vec<(u32, f64)> = states[..k]
                .iter()
                .map(|&j| (j, rng.random_range(0.1..1.0)))
                .collect();
            row.sort_by_key(|&(j, _)| j);
            let total: f64 = row.iter().map(|&(_, p)| p).sum();
            row.iter_mut().for_each(|e| e.1 /= total);
            row
        })
        .collect();
    let (mut offsets, mut successors, mut probs) = (vec![0u32], Vec::new(), Vec::new());
    for _ in 0..n_states * n_actions {
        for &(j, p) in &rows[rng.random_range(0..n_rows)] {
            successors.push(j);
            probs.push(p);
        }
        offsets.push(successors.len() as u32);
    }
    Transitions::Stochastic {
        offsets,
        successors,
        probs,
    }
}

#[test]
fn shared_rows_are_stored_once_and_read_back_per_pair() {
    for seed in 0..20 {
        let (n, na) = (6, 3);
        let given = shared_rows(seed, n, na, 5);
        let Transitions::Stochastic {
            offsets,
            successors,
            probs,
        } = given.clone()
        else {
            unreachable!()
        };
        let mdp = TabularMdp::new(n, na, 0, given, vec![0.0; n], vec!["f".into()]).unwrap();
        let row = |sa: usize| {
            let (lo, hi) = (offsets[sa] as usize, offsets[sa + 1] as usize);
            (successors[lo..hi].to_vec(), probs[lo..hi].to_vec())
        };
        let mut distinct: Vec<_> = (0..n * na).map(row).collect();
        distinct.sort_by(|a, b| a.partial_cmp(b).unwrap());
        distinct.dedup();
        assert_eq!(mdp.n_rows(), distinct.len(), "seed {seed}");
        assert_eq!(mdp.n_transitions(), successors.len());
        let mut transpose = vec![Vec::new(); n];
        for sa in 0..n * na {
            let (index, p, _) = mdp.successors_of_pair(sa).parts();
            assert_eq!(
                (index.to_vec(), p.to_vec()),
                row(sa),
                "seed {seed} pair {sa}"
            );
            for (&j, &q) in index.iter().zip(p) {
                transpose[j as usize].push((sa, q));
            }
        }
        for (s2, expected) in transpose.iter().enumerate() {
            let mut got: Vec<_> = mdp.predecessors(s2).collect();
            got.sort_by_key(|&(sa, _)| sa);
            assert_eq!(&got, expected, "seed {seed} state {s2}");
        }
        // The factored layout reads back as the same MDP.
        let again =
            TabularMdp::new(n, na, 0, mdp.transitions(), vec![0.0; n], vec!["f".into()]).unwrap();
        assert_eq!(again.to_rows(), mdp.to_rows());
        assert_eq!(again.n_rows(), mdp.n_rows());
    }
}

#[test]
fn factored_rows_are_checked() {
    let factored = |moves: Vec<u32>, probs: Vec<f64>| {
        TabularMdp::new(
            2,
            2,
            0,
            Transitions::Factored {
                moves,
                offsets: vec![0, 1, 3],
                successors: vec![0, 0, 1],
                probs,
            },
            vec![],
            vec![],
        )
    };
    let ok = factored(vec![0, 1, 1, 0], vec![1.0, 0.5, 0.5]).unwrap();
    assert_eq!((ok.n_rows(), ok.n_transitions()), (2, 6));
    let cases = [
        (
            vec![0, 1, 2, 0],
            vec![1.0, 0.5, 0.5],
            "state 1 action 0 has row 2",
        ),
        (
            vec![0, 0, 0, 0],
            vec![1.0, 0.5, 0.5],
            "row 1 is not the row of any",
        ),
        (
            vec![0, 0, 1, 1],
            vec![1.0, 0.5, 0.4],
            "P(. | s = 1, a = 0) sums to 0.9",
        ),
        (
            vec![0, 1],
            vec![1.0, 0.5, 0.5],
            "has 2 entries, expected 2 x 2",
        ),
    ];
    for (moves, probs, expected) in cases {
        let err = factored(moves, probs).unwrap_err();
        assert!(err.to_string().contains(expected), "{err}");
    }
}
