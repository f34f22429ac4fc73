//! Post-decision outcomes: P(s' | s, a) = N(s' | m(s, a)).
//!
//! A stochastic MDP stores each distinct successor row once (see
//! `mdp::factor`); the adjoint pass works on those outcome rows
//! ("post-decision states"): the expectations E_N\[V\], E_N\[beta\] cost one
//! evaluation per outcome, after which each pair is a single gather, and
//! the soft maximum needs one `exp` per outcome instead of one per pair.
//! For a deterministic MDP the outcome of a pair is its successor state and
//! nature is the identity.

use crate::mdp::{Factorisation, Nature, TabularMdp};
use std::sync::Arc;

/// The factorisation P(s' | s, a) = N(s' | m(s, a)), shared with the MDP
/// for stochastic dynamics.
#[derive(Clone, Debug)]
pub struct Outcomes {
    tables: Arc<Factorisation>,
    /// The state of each pair of `into`, in the same order.
    into_states: Vec<u32>,
}

impl Outcomes {
    /// The outcomes of `mdp`: its own rows for stochastic dynamics, its
    /// successor states for deterministic ones.
    pub fn new(mdp: &TabularMdp) -> Self {
        let tables = match mdp.deterministic_successors() {
            Some(table) => Arc::new(Factorisation::deterministic(table, mdp.n_states())),
            None => Arc::clone(mdp.factorisation().expect("a stochastic MDP is factored")),
        };
        let na = mdp.n_actions() as u32;
        let into_states = tables.into.1.iter().map(|&sa| sa / na).collect();
        Self {
            tables,
            into_states,
        }
    }

    /// m(s, a), `[s, a]`.
    #[inline(always)]
    pub fn moves(&self) -> &[u32] {
        &self.tables.moves
    }

    /// Nature's rows (`None` for a deterministic MDP: outcome i is state i).
    #[inline(always)]
    pub(crate) fn nature(&self) -> Option<&Nature> {
        self.tables.nature.as_ref()
    }

    /// Number of distinct outcome rows (|S| for a deterministic MDP).
    pub(crate) fn len(&self) -> usize {
        self.tables.len()
    }

    /// Entries of nature's rows (0 for a deterministic MDP).
    pub(crate) fn n_nature_entries(&self) -> usize {
        self.nature().map_or(0, |n| n.forward.indices.len())
    }

    /// The states of the pairs whose outcome is `i` (a state appears once
    /// per action leading there).
    #[inline(always)]
    pub(crate) fn states_into(&self, i: usize) -> &[u32] {
        let offsets = &self.tables.into.0;
        &self.into_states[offsets[i] as usize..offsets[i + 1] as usize]
    }

    /// The pairs whose outcome is `i`.
    #[inline(always)]
    pub(crate) fn pairs_into(&self, i: usize) -> &[u32] {
        let (offsets, pairs) = &self.tables.into;
        &pairs[offsets[i] as usize..offsets[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_mdp, random_shared_rows_mdp};

    #[test]
    fn outcomes_reproduce_every_transition() {
        // Deterministic, stochastic with rows of their own, and stochastic
        // with shared rows (the apples problems' post-decision states).
        let mdps = [
            ("deterministic", random_mdp(1, 30, 4, 2, 1)),
            ("stochastic", random_mdp(2, 30, 4, 2, 3)),
            ("shared rows", random_shared_rows_mdp(3, 30, 4, 2, 7, 3)),
        ];
        for (name, mdp) in &mdps {
            let o = Outcomes::new(mdp);
            for (sa, &m) in o.moves().iter().enumerate() {
                let (index, probs, _) = mdp.successors_of_pair(sa).parts();
                match o.nature() {
                    None => assert_eq!(index, [m]),
                    Some(nature) => {
                        let (i2, p2, _) = nature.forward.row(m as usize).parts();
                        assert_eq!((index, probs), (i2, p2), "{name} pair {sa}");
                    }
                }
                assert!(o.pairs_into(m as usize).contains(&(sa as u32)));
            }
        }
        // One outcome per distinct row (two of the 7 random rows may
        // coincide).
        let mdp = &mdps[2].1;
        let rows: std::collections::BTreeSet<(Vec<u32>, Vec<u64>)> = (0..mdp.n_states()
            * mdp.n_actions())
            .map(|sa| {
                let (index, probs, _) = mdp.successors_of_pair(sa).parts();
                (index.to_vec(), probs.iter().map(|p| p.to_bits()).collect())
            })
            .collect();
        assert!(rows.len() <= 7);
        assert_eq!(Outcomes::new(mdp).len(), rows.len());
    }
}
