//! The property tests' configuration: cases drawn from a fixed seed, so
//! every run of the suite tests the same cases and a failure reproduces
//! (set `PROPTEST_RNG_SEED` to explore others); failures are persisted in
//! the `.proptest-regressions` file next to the test and replayed first.

use proptest::test_runner::{Config, RngSeed};

/// The seed of every property test's cases.
pub const SEED: u64 = 0x5eed_2019;

/// `cases` cases from [`SEED`], or from `PROPTEST_RNG_SEED` when set.
pub fn config(cases: u32) -> Config {
    let default = Config::default();
    let rng_seed = match default.rng_seed {
        RngSeed::Random => RngSeed::Fixed(SEED),
        given => given,
    };
    Config {
        cases,
        rng_seed,
        ..default
    }
}
