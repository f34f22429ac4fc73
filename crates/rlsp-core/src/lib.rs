//! # rlsp-core: the numerical core of rlsp
//!
//! Tabular MDPs ([`mdp`]), soft and hard planning ([`planning`]), the
//! likelihood p(s_0 | theta) of an observed state, its exact gradient and the
//! posteriors built on it ([`inference`]), the impact penalties
//! ([`penalties`]), and the memory budget and progress reporting every
//! long computation shares ([`memory`], [`progress`]). It knows nothing of
//! environments, problem files, theta text or experiments: the `rlsp` crate
//! builds those on it and re-exports these modules under the same paths
//! (`rlsp::mdp`, `rlsp::inference`, ...), which is how most users reach
//! them. The model document `docs/model.md` derives what it computes.
//!
//! ```
//! use rlsp_core::inference::{InferenceProblem, Initial, Prior};
//! use rlsp_core::testing::random_mdp;
//! let mdp = random_mdp(7, 12, 3, 2, 2);
//! let ip = InferenceProblem::new(&mdp, 5, &Initial::Uniform, 4, 1.0, Prior::None)?;
//! let lg = ip.log_likelihood_gradient(&[0.5, -0.5], Default::default())?;
//! assert!(lg.log_likelihood < 0.0 && lg.gradient.len() == 2);
//! # Ok::<(), rlsp_core::CoreError>(())
//! ```
#![warn(missing_docs)]

pub mod bitset;
pub mod error;
pub mod heap;
pub mod inference;
pub mod mdp;
pub mod memory;
pub mod option;
mod parallel;
pub mod penalties;
pub mod planning;
pub mod progress;
mod simd_math;
// The test fixtures: for this crate's own unit tests, and behind the
// `testing` feature for the tests and benchmarks of other crates.
#[cfg(any(test, feature = "testing"))]
pub mod testing;

pub use error::{CoreError, OptionProblem, Result};
pub use mdp::TabularMdp;
pub use option::Opt;

#[cfg(test)]
mod suite {
    /// `./test.sh` (and CI) build this crate with debug assertions on, so
    /// the invariants the model document states are checked on every
    /// computation of the suite; this fails if that build setting is lost.
    #[test]
    // The constant is the point: whether this build has the assertions.
    #[allow(clippy::assertions_on_constants)]
    fn the_suite_runs_with_debug_assertions() {
        if std::env::var_os("RLSP_SUITE").is_some() {
            assert!(
                cfg!(debug_assertions),
                "test.sh must build rlsp-core with profile.release.package.rlsp-core.debug-assertions = true"
            );
        }
    }
}
