//! Unit tests of the parent module.

use super::*;

/// A standard normal centred at 1 in every coordinate.
struct Normal;

impl Target for Normal {
    fn log_density(&mut self, theta: &[f64], gradient: &mut [f64]) -> Result<f64> {
        let mut lp = 0.0;
        for (g, x) in gradient.iter_mut().zip(theta) {
            *g = -(x - 1.0);
            lp -= 0.5 * (x - 1.0) * (x - 1.0);
        }
        Ok(lp)
    }
}

/// A density defined only at its start: everywhere else s_0 is
/// unreachable, so every trajectory diverges and the chain never moves.
struct OnlyTheStart;

impl Target for OnlyTheStart {
    fn log_density(&mut self, theta: &[f64], gradient: &mut [f64]) -> Result<f64> {
        // nuts-rs refuses a start whose gradient is exactly zero.
        gradient.fill(1.0);
        if theta.iter().all(|&x| x == 0.5) {
            Ok(0.0)
        } else {
            Err(CoreError::Unreachable { horizon: 1 })
        }
    }
}

fn small(chains: usize) -> Nuts {
    Nuts::new(NutsParams {
        draws: 500,
        tune: 300,
        chains,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn defaults_are_four_chains_of_a_thousand() {
    let p = NutsParams::default();
    assert_eq!(
        (p.draws, p.tune, p.chains, p.seed, p.max_depth),
        (1000, 1000, 4, 0, 10)
    );
}

#[test]
fn bad_parameters_are_rejected() {
    let with = |f: fn(&mut NutsParams)| {
        let mut p = NutsParams::default();
        f(&mut p);
        p
    };
    for (bad, what) in [
        (with(|p| p.draws = 0), "number of draws"),
        (with(|p| p.chains = 0), "number of chains"),
        (with(|p| p.max_depth = 0), "tree depth"),
        (
            with(|p| {
                p.draws = MAX_SAMPLES;
                p.chains = 2;
            }),
            "draws times chains",
        ),
    ] {
        let e = Nuts::new(bad).unwrap_err();
        assert!(
            matches!(e, CoreError::OutOfRange { what: w, .. } if w == what),
            "{e}"
        );
    }
}

#[test]
fn a_normal_is_sampled_with_full_efficiency() {
    let s = small(4)
        .run_target(3, |c| (Normal, vec![c as f64 + 0.5; 3]))
        .unwrap();
    let sum = s.summary();
    for f in 0..3 {
        // 2000 draws: the mean's Monte-Carlo error is about 0.02.
        assert!((sum.mean[f] - 1.0).abs() < 0.1, "{sum:?}");
        assert!((sum.std[f] - 1.0).abs() < 0.1, "{sum:?}");
        assert!(sum.rhat[f] < 1.01, "{sum:?}");
        assert!(sum.ess_bulk[f] > 1000.0, "{sum:?}");
    }
    assert_eq!(s.divergences.iter().sum::<usize>(), 0);
    assert!(s.gradient_evaluations > 4 * 800);
}

#[test]
fn a_chain_that_never_leaves_its_start_is_an_error() {
    let e = small(2)
        .run_target(2, |_| (OnlyTheStart, vec![0.5; 2]))
        .unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::StuckChain {
                chain: 0,
                draws: 500
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("never left its start"), "{e}");
}

#[test]
fn chains_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                small(3)
                    .run_target(2, |c| (Normal, vec![-(c as f64) - 0.5; 2]))
                    .unwrap()
            })
    };
    let (one, two) = (run(1), run(2));
    let bits = |s: &NutsSamples| s.values.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one.tree_depths, two.tree_depths);
}

#[test]
fn tree_depths_from_steps() {
    assert_eq!(tree_depth(1), 1);
    assert_eq!(tree_depth(3), 2);
    assert_eq!(tree_depth(4), 3);
    assert_eq!(tree_depth(1023), 10);
}
