//! Post-decision outcomes: P(s' | s, a) = N(s' | m(s, a)).
//!
//! Many pairs share one successor distribution: in `apples/default` the
//! agent's move is deterministic and the trees then regrow whatever it did,
//! so the 46,464 pairs have only 8,008 distinct rows (26,730 entries
//! instead of 156,816). The adjoint pass works on those outcome rows
//! ("post-decision states"): the expectations E_N\[V\], E_N\[beta\] cost one
//! evaluation per outcome, after which each pair is a single gather, and
//! the soft maximum needs one `exp` per outcome instead of one per pair.
//! For a deterministic MDP the outcome of a pair is its successor state and
//! nature is the identity. Rows are shared only when bit-identical, so the
//! factorisation is exact.

use crate::mdp::{Csr, TabularMdp};
use std::collections::HashMap;

/// Nature's part of a stochastic MDP.
#[derive(Clone, Debug)]
pub(crate) struct Nature {
    /// Outcome -> successor states.
    pub(crate) forward: Csr,
    /// State -> the outcomes leading to it.
    pub(crate) backward: Csr,
}

/// The factorisation P(s' | s, a) = N(s' | m(s, a)).
#[derive(Clone, Debug)]
pub struct Outcomes {
    /// m(s, a), `[s, a]`.
    pub(crate) moves: Vec<u32>,
    /// Outcome -> the pairs whose outcome it is (`offsets`, pair indices).
    pub(crate) into: (Vec<u32>, Vec<u32>),
    /// The state of each pair of `into`, in the same order.
    into_states: Vec<u32>,
    /// `None` for a deterministic MDP: outcome i is state i.
    pub(crate) nature: Option<Nature>,
}

impl Outcomes {
    /// Groups the pairs of `mdp` by bit-identical successor rows.
    pub fn new(mdp: &TabularMdp) -> Self {
        let n_pairs = mdp.n_states() * mdp.n_actions();
        let (moves, n_outcomes, nature) = match mdp.deterministic_successors() {
            Some(table) => (table.to_vec(), mdp.n_states(), None),
            None => {
                let mut ids: HashMap<(&[u32], Vec<u64>), u32> = HashMap::new();
                let mut forward = Csr {
                    offsets: vec![0],
                    indices: Vec::new(),
                    probs: Vec::new(),
                    log_probs: Vec::new(),
                };
                let moves: Vec<u32> = (0..n_pairs)
                    .map(|sa| {
                        let (index, probs, _) = mdp.successors_of_pair(sa).parts();
                        let key = (index, probs.iter().map(|p| p.to_bits()).collect());
                        let next = ids.len() as u32;
                        *ids.entry(key).or_insert_with(|| {
                            forward.indices.extend_from_slice(index);
                            forward.probs.extend_from_slice(probs);
                            forward.log_probs.extend(probs.iter().map(|p| p.ln()));
                            forward.offsets.push(forward.indices.len() as u32);
                            next
                        })
                    })
                    .collect();
                let backward = forward.transpose(mdp.n_states());
                (moves, ids.len(), Some(Nature { forward, backward }))
            }
        };
        // Grouping the pairs by outcome is the transpose of m, a matrix of
        // one entry per row.
        let m = Csr {
            offsets: Vec::new(),
            indices: moves,
            probs: Vec::new(),
            log_probs: Vec::new(),
        };
        let Csr {
            offsets,
            indices: pairs,
            ..
        } = m.transpose(n_outcomes);
        let moves = m.indices;
        let na = mdp.n_actions() as u32;
        let into_states = pairs.iter().map(|&sa| sa / na).collect();
        Self {
            moves,
            into: (offsets, pairs),
            into_states,
            nature,
        }
    }

    /// Number of distinct outcome rows (|S| for a deterministic MDP).
    pub fn len(&self) -> usize {
        self.into.0.len() - 1
    }

    /// Whether there are no outcomes (never, for a valid MDP).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Entries of nature's rows (0 for a deterministic MDP).
    pub fn n_nature_entries(&self) -> usize {
        self.nature.as_ref().map_or(0, |n| n.forward.indices.len())
    }

    /// The states of the pairs whose outcome is `i` (a state appears once
    /// per action leading there).
    #[inline(always)]
    pub(crate) fn states_into(&self, i: usize) -> &[u32] {
        let offsets = &self.into.0;
        &self.into_states[offsets[i] as usize..offsets[i + 1] as usize]
    }

    /// The pairs whose outcome is `i`.
    #[inline(always)]
    pub(crate) fn pairs_into(&self, i: usize) -> &[u32] {
        let (offsets, pairs) = &self.into;
        &pairs[offsets[i] as usize..offsets[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::Problem;

    #[test]
    fn outcomes_reproduce_every_transition() {
        for name in ["apples/default", "batteries/hard", "room/default"] {
            let p = Problem::by_name(name).unwrap();
            let mdp = p.mdp();
            let o = Outcomes::new(mdp);
            for (sa, &m) in o.moves.iter().enumerate() {
                let (index, probs, _) = mdp.successors_of_pair(sa).parts();
                match &o.nature {
                    None => assert_eq!(index, [m]),
                    Some(nature) => {
                        let (i2, p2, _) = nature.forward.row(m as usize).parts();
                        assert_eq!((index, probs), (i2, p2), "{name} pair {sa}");
                    }
                }
                assert!(o.pairs_into(m as usize).contains(&(sa as u32)));
            }
        }
        let apples = Outcomes::new(Problem::by_name("apples/default").unwrap().mdp());
        assert_eq!(apples.len(), 8008);
    }
}
