//! # rlsp: Reward Learning by Simulating the Past
//!
//! Given only the state s_0 a robot finds when deployed, infer the reward
//! theta that the human (Alice) who acted before it was optimising, and plan
//! with it (Shah et al., *Preferences Implicit in the State of the World*,
//! ICLR 2019). The model document `docs/model.md` derives what the code
//! computes; its sections map to the code:
//!
//! | docs/model.md | item |
//! |---|---|
//! | 2 model, soft value iteration | [`planning::value_iteration`] |
//! | 2 forward state distributions D_t | [`inference::likelihood::log_forward`] |
//! | 2 likelihood p(s_0 \| theta) | [`InferenceProblem::log_likelihood`] |
//! | 3 gradient DP (Appendix B) | `inference::likelihood::gradient_dp` (in [`inference::likelihood`]) |
//! | 3a adjoint (forward-backward) gradient | [`inference::adjoint`] |
//! | 3 gradient ascent, priors | [`GradientAscent`], [`Prior`] |
//! | 4 MCMC posterior (Appendix C) | [`MetropolisHastings`], [`PosteriorSamples`] |
//! | 4b NUTS, R-hat and ESS | [`inference::Nuts`], [`inference::PosteriorSummary`] |
//! | 4c Laplace approximation | [`inference::laplace()`], [`inference::LaplaceApproximation`] |
//! | 5 baselines and combination | [`penalties`], [`evaluation::Method`] |
//! | 6 evaluation protocol, soft evaluation | [`evaluation::evaluate`], [`evaluation::EvaluationParams`] |
//! | 7 environments | [`envs`] |
//! | 8 the six problems | [`Problem::by_name`] |
//! | 9 the experiments (cells, records, claims) | the `rlsp-lab` crate |
//! | 11 uncertain and conflicting preferences | [`evaluation::conflicts()`] |
//! | 13 questions to Alice, the cautious robot | [`queries`], [`evaluation::Risk`] |
//! | scalable families (not in the paper) | [`families`] |
//!
//! ```
//! use rlsp::{evaluation, Problem};
//! let problem = Problem::by_name("room/default")?;
//! let params = evaluation::EvaluationParams::default();
//! let rlsp = evaluation::Method::Rlsp(Default::default());
//! let result = evaluation::evaluate(&problem, &rlsp, &params)?;
//! assert!(result.score > 0.99); // RLSP walks around the vase
//! # Ok::<(), rlsp::RlspError>(())
//! ```
#![warn(missing_docs)]

pub mod envs;
pub mod error;
pub mod evaluation;
pub mod families;
pub mod joint;
pub mod options;
pub mod problem;
pub mod problem_file;
pub mod problems;
pub mod queries;
pub mod table1;
pub mod theta;

// The numerical core, a crate of its own (`rlsp-core`) that knows nothing
// of environments, problem files or experiments; re-exported under the
// paths it always had.
use rlsp_core::bitset;
pub use rlsp_core::{heap, inference, mdp, memory, penalties, planning, progress};

/// rlsp-core's test fixtures (seeded random MDPs, a finite-difference
/// checker), with the `testing` feature.
#[cfg(feature = "testing")]
pub use rlsp_core::testing;

pub use error::{CoreError, OptionProblem, Result, RlspError};
pub use inference::{
    GradientAscent, GradientAscentParams, InferenceProblem, Initial, MetropolisHastings,
    MetropolisHastingsParams, PosteriorSamples, Prior,
};
pub use joint::JointProblem;
pub use mdp::TabularMdp;
pub use problem::{Problem, ProblemWorld, TabularWorld};
pub use problem_file::{FileProblem, ProblemFileError};
pub use problems::{FAMILY_PATTERNS, PROBLEM_NAMES};
pub use rlsp_core::{option, Opt};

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
                "test.sh must build rlsp with profile.release.package.rlsp.debug-assertions = true"
            );
        }
    }
}
