//! The memory estimates against the heap they describe: the gradient's
//! workspace estimate (what the budget is checked against) is within a
//! factor of 2 of the peak heap one gradient allocates, counted by the
//! allocator, on deterministic, stochastic and restricted problems.

use rlsp::heap::{self, Counting};
use rlsp::inference::GradientAlgorithm;
use rlsp::{InferenceProblem, Initial, Prior, Problem};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn the_gradient_estimate_is_within_a_factor_of_two_of_its_peak() {
    // Full and restricted MDPs; deterministic, stochastic with own rows and
    // with shared rows; replay columns kept and recomputed.
    let cases = [
        ("room/default", Initial::Uniform, 20),
        ("train/default", Initial::Uniform, 20),
        ("batteries/hard", Initial::Uniform, 99),
        ("apples/default", Initial::Uniform, 40),
        ("room/grid-32-3", Initial::Uniform, 30),
        ("apples/grid-8-2", Initial::Uniform, 10),
    ];
    // One thread: rayon's per-thread state and stacks would count too.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (name, start, horizon) in cases {
        let p = Problem::by_name(name).unwrap();
        let ip =
            InferenceProblem::new(p.mdp(), p.observed_state, &start, horizon, 1.0, Prior::None)
                .unwrap();
        let theta = vec![0.1; p.mdp().n_features()];
        let before = heap::live();
        let ((), peak) = heap::peak_during(|| {
            pool.install(|| {
                ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)
                    .unwrap();
            })
        });
        let peak = (peak - before) as f64;
        let estimate = ip.gradient_bytes() as f64;
        let ratio = peak / estimate;
        assert!(
            (0.5..=2.0).contains(&ratio),
            "{name}, H = {horizon}: peak {peak} bytes, estimate {estimate} ({ratio:.2}x)"
        );
    }
}
