//! The numeric tabular MDP every algorithm works on.
//!
//! Layouts (all flat, row-major, contiguous):
//! - transitions, indexed by the state-action pair `sa = s * n_actions + a`:
//!   a dense successor table `[s, a] -> s'` when every action is
//!   deterministic, otherwise compressed sparse rows `sa -> [(s', p)]`;
//! - the transpose (predecessors) in the same style, `s' -> [(sa, p)]`, so the
//!   forward pass can gather instead of scatter;
//! - features as `[s, f]`, dense or compressed sparse rows
//!   ([`FeatureMatrix`]).

use crate::error::{Result, RlspError};

mod csr;
mod features;
pub(crate) use csr::Csr;
pub use csr::Row;
pub use features::{FeatureLayout, FeatureMatrix, FeatureRow, FeatureRows, SPARSE_MIN_FEATURES};

/// The transition function P(s' | s, a) in one of two layouts.
#[derive(Clone, Debug, PartialEq)]
pub enum Transitions {
    /// Every action has exactly one successor: `next[s * n_actions + a]`.
    Deterministic {
        /// Successor table, `[s, a]`.
        next: Vec<u32>,
    },
    /// Compressed sparse rows over state-action pairs.
    Stochastic {
        /// `offsets[sa]..offsets[sa + 1]` indexes `successors` and `probs`.
        offsets: Vec<u32>,
        /// Successor states.
        successors: Vec<u32>,
        /// Their probabilities; each row sums to 1.
        probs: Vec<f64>,
    },
}

/// A finite MDP with linear state features, ready for the numerical kernels.
#[derive(Clone, Debug)]
pub struct TabularMdp {
    n_states: usize,
    n_actions: usize,
    noop: Option<usize>,
    /// Successor rows as CSR (for a deterministic MDP, without offsets: the
    /// successor table itself).
    forward: Csr,
    /// Predecessor rows: state `s'` -> `(s * n_actions + a, p)`.
    backward: Csr,
    features: FeatureMatrix,
    feature_names: Vec<String>,
    min_probability: f64,
}

impl TabularMdp {
    /// Builds an MDP from its parts, checking every invariant.
    ///
    /// `features` is row-major `[s, f]` with `feature_names.len()` columns;
    /// it is kept as compressed sparse rows when most entries are zero (see
    /// [`FeatureMatrix::dense_auto`]).
    ///
    /// # Errors
    /// [`RlspError::MalformedMdp`] if a table has the wrong length, a
    /// successor is not a state, a probability is negative or not finite, a
    /// row of P(. | s, a) does not sum to 1 (within 1e-9), the no-op action
    /// does not exist or a feature is not finite.
    pub fn new(
        n_states: usize,
        n_actions: usize,
        noop: impl Into<Option<usize>>,
        transitions: Transitions,
        features: Vec<f64>,
        feature_names: Vec<String>,
    ) -> Result<Self> {
        check_sizes(n_states, n_actions, None)?;
        let features = FeatureMatrix::dense_auto(n_states, feature_names.len(), features)?;
        Self::with_features(
            n_states,
            n_actions,
            noop,
            transitions,
            features,
            feature_names,
        )
    }

    /// Builds an MDP whose features are already a [`FeatureMatrix`] (in
    /// either layout, kept as it is).
    ///
    /// # Errors
    /// As [`TabularMdp::new`], and a matrix whose shape is not
    /// `n_states x feature_names.len()`.
    pub fn with_features(
        n_states: usize,
        n_actions: usize,
        noop: impl Into<Option<usize>>,
        transitions: Transitions,
        features: FeatureMatrix,
        feature_names: Vec<String>,
    ) -> Result<Self> {
        let noop = noop.into();
        check_sizes(n_states, n_actions, noop)?;
        if (features.n_states(), features.n_features()) != (n_states, feature_names.len()) {
            return bad(format!(
                "feature matrix is {} x {}, expected {n_states} states x {} features",
                features.n_states(),
                features.n_features(),
                feature_names.len()
            ));
        }
        let forward = forward_rows(transitions, n_states, n_actions)?;
        check_rows(&forward, n_states, n_actions)?;
        let backward = forward.transpose_with(n_states, false);
        let min_probability = forward.probs.iter().copied().fold(1.0, f64::min);
        Ok(Self {
            min_probability,
            n_states,
            n_actions,
            noop,
            forward,
            backward,
            features,
            feature_names,
        })
    }

    /// Number of states |S|.
    #[inline]
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of actions |A|.
    #[inline]
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Number of features F.
    #[inline]
    pub fn n_features(&self) -> usize {
        self.feature_names.len()
    }

    /// The no-op action (the inaction baseline of relative reachability),
    /// if the MDP has one.
    #[inline]
    pub fn noop(&self) -> Option<usize> {
        self.noop
    }

    /// The no-op action, or an error saying that `method` needs one.
    ///
    /// # Errors
    /// [`RlspError::NoNoop`] if the MDP was built without a no-op action.
    pub fn require_noop(&self, method: &'static str) -> Result<usize> {
        self.noop.ok_or(RlspError::NoNoop { method })
    }

    /// Whether every action has a single successor.
    #[inline]
    pub fn is_deterministic(&self) -> bool {
        self.forward.offsets.is_empty()
    }

    /// The successor table `[s, a] -> s'` of a deterministic MDP.
    pub fn deterministic_successors(&self) -> Option<&[u32]> {
        self.is_deterministic().then_some(&self.forward.indices[..])
    }

    /// The transition function in the layout [`TabularMdp::new`] takes (a
    /// copy).
    pub fn transitions(&self) -> Transitions {
        if self.is_deterministic() {
            Transitions::Deterministic {
                next: self.forward.indices.clone(),
            }
        } else {
            Transitions::Stochastic {
                offsets: self.forward.offsets.clone(),
                successors: self.forward.indices.clone(),
                probs: self.forward.probs.clone(),
            }
        }
    }

    /// The smallest stored transition probability (1 for a deterministic
    /// MDP).
    pub fn min_probability(&self) -> f64 {
        self.min_probability
    }

    /// Number of stored transitions (non-zeros of P).
    #[inline]
    pub fn n_transitions(&self) -> usize {
        self.forward.indices.len()
    }

    /// Successors of state `s` under action `a`.
    #[inline]
    pub fn successors(&self, s: usize, a: usize) -> Row<'_> {
        self.forward.row(s * self.n_actions + a)
    }

    /// Successors of the state-action pair `sa = s * n_actions + a`.
    #[inline]
    pub fn successors_of_pair(&self, sa: usize) -> Row<'_> {
        self.forward.row(sa)
    }

    /// Predecessors of state `s'`: pairs `(s * n_actions + a, P(s' | s, a))`.
    #[inline]
    pub fn predecessors(&self, s_next: usize) -> Row<'_> {
        self.backward.row(s_next)
    }

    /// The feature matrix Phi, `[s, f]`, dense or sparse.
    #[inline]
    pub fn features(&self) -> &FeatureMatrix {
        &self.features
    }

    /// Features f(s) of one state.
    #[inline]
    pub fn state_features(&self, s: usize) -> FeatureRow<'_> {
        self.features.row(s)
    }

    /// Bytes the MDP's tables take (transitions both ways and features).
    pub fn bytes(&self) -> usize {
        self.forward.bytes() + self.backward.bytes() + self.features.bytes()
    }

    /// Feature names, in column order.
    pub fn feature_names(&self) -> &[String] {
        &self.feature_names
    }

    /// The state reward r(s) = theta . f(s) for every state.
    ///
    /// # Errors
    /// [`RlspError::ThetaLength`] if `theta` has the wrong length and
    /// [`RlspError::NonFinite`] if an entry is not finite.
    pub fn reward(&self, theta: &[f64]) -> Result<Vec<f64>> {
        self.check_theta(theta)?;
        let reward = self.features.reward(theta);
        if let Some(&r) = reward.iter().find(|r| !r.is_finite()) {
            return Err(RlspError::NonFinite {
                what: "the reward theta . f(s) (theta is too large)",
                value: r,
            });
        }
        Ok(reward)
    }

    /// Checks that `theta` has one finite entry per feature.
    ///
    /// # Errors
    /// As [`TabularMdp::reward`].
    pub fn check_theta(&self, theta: &[f64]) -> Result<()> {
        if theta.len() != self.n_features() {
            return Err(RlspError::ThetaLength {
                expected: self.n_features(),
                got: theta.len(),
                names: self.feature_names.clone(),
            });
        }
        for &t in theta {
            crate::error::finite("theta", t)?;
        }
        Ok(())
    }

    /// Checks that `s` is a state index.
    ///
    /// # Errors
    /// [`RlspError::StateIndex`] naming `what`.
    pub fn check_state(&self, what: &'static str, s: usize) -> Result<()> {
        if s < self.n_states {
            Ok(())
        } else {
            Err(RlspError::StateIndex {
                what,
                index: s,
                n_states: self.n_states,
            })
        }
    }
}

pub(crate) mod rows;

/// A [`RlspError::MalformedMdp`] with `msg`.
fn bad<T>(msg: String) -> Result<T> {
    Err(RlspError::MalformedMdp(msg))
}

/// At least one state and action, pairs that fit 32-bit indices, and a
/// no-op among the actions.
fn check_sizes(n_states: usize, n_actions: usize, noop: Option<usize>) -> Result<()> {
    if n_states == 0 || n_actions == 0 {
        return bad(format!(
            "need at least one state and one action, got {n_states} states and {n_actions} actions"
        ));
    }
    if n_states
        .checked_mul(n_actions)
        .is_none_or(|n| n >= u32::MAX as usize)
    {
        return bad(format!(
            "{n_states} states x {n_actions} actions does not fit 32-bit indices"
        ));
    }
    if let Some(noop) = noop.filter(|&a| a >= n_actions) {
        return bad(format!(
            "no-op action {noop} is not one of the {n_actions} actions"
        ));
    }
    Ok(())
}

/// The successor rows of `transitions`, their layout checked.
fn forward_rows(transitions: Transitions, n_states: usize, n_actions: usize) -> Result<Csr> {
    let n_pairs = n_states * n_actions;
    Ok(match transitions {
        Transitions::Deterministic { next } => {
            if next.len() != n_pairs {
                return bad(format!(
                    "successor table has {} entries, expected {n_states} x {n_actions}",
                    next.len()
                ));
            }
            Csr {
                offsets: Vec::new(),
                indices: next,
                probs: Vec::new(),
                log_probs: Vec::new(),
            }
        }
        Transitions::Stochastic {
            offsets,
            successors,
            probs,
        } => {
            if offsets.len() != n_pairs + 1
                || offsets[0] != 0
                || offsets.windows(2).any(|w| w[0] > w[1])
                || *offsets.last().unwrap() as usize != successors.len()
                || successors.len() != probs.len()
            {
                return bad("sparse transition offsets are inconsistent".into());
            }
            // No logarithms: the adjoint pass forms them once per distinct
            // row (`inference::Outcomes`), the reference kernels on the
            // fly; on large stochastic MDPs they would take 8 bytes per
            // transition.
            Csr {
                offsets,
                indices: successors,
                probs,
                log_probs: Vec::new(),
            }
        }
    })
}

/// Every row non-empty, into the states, with finite non-negative
/// probabilities that sum to 1 (within 1e-9).
fn check_rows(forward: &Csr, n_states: usize, n_actions: usize) -> Result<()> {
    for sa in 0..n_states * n_actions {
        let (s, a) = (sa / n_actions, sa % n_actions);
        let row = forward.row(sa);
        if row.is_empty() {
            return bad(format!("state {s} action {a} has no successor"));
        }
        let mut total = 0.0;
        for (s2, p) in row.iter() {
            if s2 >= n_states {
                return bad(format!(
                    "state {s} action {a} leads to {s2}, which is not one of the {n_states} states"
                ));
            }
            if !(p.is_finite() && p >= 0.0) {
                return bad(format!(
                    "state {s} action {a} has probability {p} for successor {s2}"
                ));
            }
            total += p;
        }
        if (total - 1.0).abs() > 1e-9 {
            return bad(format!("P(. | s = {s}, a = {a}) sums to {total}, not 1"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
