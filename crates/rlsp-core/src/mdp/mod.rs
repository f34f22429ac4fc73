//! The numeric tabular MDP every algorithm works on.
//!
//! Layouts (all flat, row-major, contiguous):
//! - transitions, indexed by the state-action pair `sa = s * n_actions + a`:
//!   a dense successor table `[s, a] -> s'` when every action is
//!   deterministic, otherwise a map `sa -> row` into compressed sparse
//!   rows `row -> [(s', p)]` that holds each distinct row once (see
//!   `factor`);
//! - the transpose (predecessors), `s' -> [sa]` or `s' -> [(row, p)]` with
//!   `row -> [sa]`, so the forward pass can gather instead of scatter;
//! - features as `[s, f]`, dense or compressed sparse rows
//!   ([`FeatureMatrix`]).

use crate::error::{CoreError, Result};

mod csr;
mod factor;
mod features;
pub(crate) use csr::Csr;
pub use csr::Row;
pub use factor::Predecessors;
pub(crate) use factor::{Factorisation, Nature};
pub use features::{FeatureLayout, FeatureMatrix, FeatureRow, FeatureRows};
use std::sync::Arc;

/// The transition function P(s' | s, a) in one of three layouts.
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
    /// Successor rows shared by pairs: pair `sa` has row `moves[sa]` of
    /// the compressed sparse rows (what an environment whose steps factor
    /// into the agent's move and nature's outcomes builds). Rows are kept
    /// as given: two rows with the same content stay two.
    Factored {
        /// Pair -> row, `[s, a]`.
        moves: Vec<u32>,
        /// `offsets[row]..offsets[row + 1]` indexes `successors` and `probs`.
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
    /// A deterministic MDP's successor table (as rows without offsets);
    /// empty for a stochastic one.
    forward: Csr,
    /// A deterministic MDP's predecessor rows, state `s'` -> pairs
    /// `s * n_actions + a`; empty for a stochastic one.
    backward: Csr,
    /// A stochastic MDP's rows, each distinct row once (shared with the
    /// adjoint pass's outcomes).
    stochastic: Option<Arc<Factorisation>>,
    /// Non-zeros of P, counted per pair.
    n_transitions: usize,
    features: FeatureMatrix,
    feature_names: Vec<String>,
    min_probability: f64,
}

impl TabularMdp {
    /// Builds an MDP from its parts, checking every invariant.
    ///
    /// `features` is row-major `[s, f]` with `feature_names.len()` columns;
    /// it is kept as compressed sparse rows when most entries are zero (see
    /// `FeatureMatrix::dense_auto`).
    ///
    /// # Errors
    /// [`CoreError::MalformedMdp`] if a table has the wrong length, a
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
        check_feature_names(&feature_names)?;
        let stored = Stored::new(transitions, n_states, n_actions)?;
        Ok(Self {
            min_probability: stored.min_probability,
            n_states,
            n_actions,
            noop,
            forward: stored.forward,
            backward: stored.backward,
            stochastic: stored.stochastic,
            n_transitions: stored.n_transitions,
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
    /// [`CoreError::NoNoop`] if the MDP was built without a no-op action.
    pub(crate) fn require_noop(&self, method: &'static str) -> Result<usize> {
        self.noop.ok_or(CoreError::NoNoop { method })
    }

    /// Whether every action has a single successor.
    #[inline]
    pub fn is_deterministic(&self) -> bool {
        self.stochastic.is_none()
    }

    /// The successor table `[s, a] -> s'` of a deterministic MDP.
    pub(crate) fn deterministic_successors(&self) -> Option<&[u32]> {
        self.is_deterministic().then_some(&self.forward.indices[..])
    }

    /// The transition function in the layout [`TabularMdp::new`] takes (a
    /// copy).
    pub fn transitions(&self) -> Transitions {
        match self.nature() {
            None => Transitions::Deterministic {
                next: self.forward.indices.clone(),
            },
            Some((f, nature)) => Transitions::Factored {
                moves: f.moves.clone(),
                offsets: nature.forward.offsets.clone(),
                successors: nature.forward.indices.clone(),
                probs: nature.forward.probs.clone(),
            },
        }
    }

    /// A stochastic MDP's factorisation and nature's rows.
    #[inline(always)]
    fn nature(&self) -> Option<(&Factorisation, &Nature)> {
        let f = self.stochastic.as_deref()?;
        Some((f, f.nature.as_ref()?))
    }

    /// Nature's rows of a stochastic MDP (outcome -> successors, each with
    /// offsets and probabilities); `None` for a deterministic one.
    #[inline(always)]
    pub(crate) fn nature_rows(&self) -> Option<&csr::Csr> {
        self.nature().map(|(_, nature)| &nature.forward)
    }

    /// A stochastic MDP's rows, each distinct row once (the adjoint pass's
    /// outcomes share them).
    pub(crate) fn factorisation(&self) -> Option<&Arc<Factorisation>> {
        self.stochastic.as_ref()
    }

    /// A stochastic MDP's map from pairs to stored rows when it stores at
    /// most `max_rows` rows (`None` otherwise, and for a deterministic MDP,
    /// whose pairs are their own rows): what a kernel that sums each
    /// stored row once per step reads, where that is cheaper than summing
    /// the rows of the pairs it reads.
    #[inline(always)]
    pub(crate) fn pair_rows_within(&self, max_rows: usize) -> Option<&[u32]> {
        self.stochastic
            .as_deref()
            .filter(|f| f.len() <= max_rows)
            .map(|f| &f.moves[..])
    }

    /// Stored row `i` of a stochastic MDP (pair `i` of a deterministic
    /// one).
    #[inline(always)]
    pub(crate) fn stored_row(&self, i: usize) -> Row<'_> {
        match self.nature() {
            None => self.forward.row(i),
            Some((_, nature)) => nature.forward.row(i),
        }
    }

    /// Number of distinct successor rows a stochastic MDP stores (the
    /// number of pairs for a deterministic one).
    pub fn n_rows(&self) -> usize {
        self.stochastic
            .as_ref()
            .map_or(self.n_states * self.n_actions, |f| f.len())
    }

    /// The smallest stored transition probability (1 for a deterministic
    /// MDP).
    pub(crate) fn min_probability(&self) -> f64 {
        self.min_probability
    }

    /// Number of transitions (non-zeros of P, counted per pair however
    /// many pairs share a stored row).
    #[inline]
    pub fn n_transitions(&self) -> usize {
        self.n_transitions
    }

    /// Successors of state `s` under action `a`.
    #[inline(always)]
    pub fn successors(&self, s: usize, a: usize) -> Row<'_> {
        self.successors_of_pair(s * self.n_actions + a)
    }

    /// Successors of the state-action pair `sa = s * n_actions + a`.
    #[inline(always)]
    pub(crate) fn successors_of_pair(&self, sa: usize) -> Row<'_> {
        match self.nature() {
            None => self.forward.row(sa),
            Some((f, nature)) => nature.forward.row(f.moves[sa] as usize),
        }
    }

    /// Predecessors of state `s'`: pairs `(s * n_actions + a, P(s' | s, a))`,
    /// grouped by the row they share (pairs ascending within a row).
    #[inline(always)]
    pub(crate) fn predecessors(&self, s_next: usize) -> Predecessors<'_> {
        match self.nature() {
            None => Predecessors::new(self.backward.row(s_next).indices(), &[], None),
            Some((f, nature)) => {
                let (index, probs, _) = nature.backward.row(s_next).parts();
                Predecessors::new(index, probs, Some((&f.into.0, &f.into.1)))
            }
        }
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
        self.forward.bytes()
            + self.backward.bytes()
            + self.stochastic.as_ref().map_or(0, |f| f.bytes())
            + self.features.bytes()
    }

    /// Feature names, in column order.
    pub fn feature_names(&self) -> &[String] {
        &self.feature_names
    }

    /// The state reward r(s) = theta . f(s) for every state.
    ///
    /// # Errors
    /// [`CoreError::ThetaLength`] if `theta` has the wrong length and
    /// [`CoreError::NonFinite`] if an entry is not finite.
    pub fn reward(&self, theta: &[f64]) -> Result<Vec<f64>> {
        self.check_theta(theta)?;
        let reward = self.features.reward(theta);
        if let Some(&r) = reward.iter().find(|r| !r.is_finite()) {
            return Err(CoreError::NonFinite {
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
            return Err(CoreError::ThetaLength {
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
    /// [`CoreError::StateIndex`] naming `what`.
    pub fn check_state(&self, what: &'static str, s: usize) -> Result<()> {
        if s < self.n_states {
            Ok(())
        } else {
            Err(CoreError::StateIndex {
                what,
                index: s,
                n_states: self.n_states,
            })
        }
    }
}

pub mod rows;
mod store;
use store::Stored;

/// A [`CoreError::MalformedMdp`] with `msg`.
fn bad<T>(msg: String) -> Result<T> {
    Err(CoreError::MalformedMdp(msg))
}

/// Distinct feature names: theta is read by name (`broken_vases=-1`), and
/// with two features of one name a weight would go to one of them silently.
fn check_feature_names(names: &[String]) -> Result<()> {
    for (i, name) in names.iter().enumerate() {
        if let Some(j) = names[..i].iter().position(|n| n == name) {
            return bad(format!(
                "feature names must be distinct, but features {j} and {i} are both `{name}`; rename one"
            ));
        }
    }
    Ok(())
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

#[cfg(test)]
mod tests;
