//! Sessions and studies end to end, with the crate's own accessors (a
//! belief's draws, a plan's value, the risk measures) in reach.

mod sessions;
mod study;

use proptest::test_runner::{Config, RngSeed};

/// `cases` property-test cases from the suite's fixed seed (the integration
/// tests' `seeded::config`), or from `PROPTEST_RNG_SEED` when set.
fn config(cases: u32) -> Config {
    let default = Config::default();
    let rng_seed = match default.rng_seed {
        RngSeed::Random => RngSeed::Fixed(0x5eed_2019),
        given => given,
    };
    Config {
        cases,
        rng_seed,
        ..default
    }
}
