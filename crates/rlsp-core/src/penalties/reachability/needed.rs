//! The states each coverage step must fill for a list of target pairs.

use crate::bitset;
use crate::mdp::TabularMdp;

/// The states each coverage step must fill when the targets are a list of
/// pairs: C_h is read only at the pairs' states, so C_t only at the states
/// they reach in exactly h - t steps. Every other state's coverage is never
/// read, and is never computed; the numbers that are computed are the same,
/// bit for bit.
pub(super) struct Needed {
    /// Layer j (the states the pairs reach in exactly j steps) as a bit
    /// set, `sets[j * words..(j + 1) * words]`.
    sets: Vec<u64>,
    words: usize,
    /// The number of states in each layer.
    lens: Vec<usize>,
}

impl Needed {
    /// Layers 0..=h from the pairs' states.
    pub(super) fn new(mdp: &TabularMdp, pairs: &[(u32, u32)], h: usize) -> Self {
        let mut cur = bitset::empty(mdp.n_states());
        for &(u, v) in pairs {
            bitset::insert(&mut cur, u as usize);
            bitset::insert(&mut cur, v as usize);
        }
        let words = cur.len();
        let mut sets = Vec::with_capacity((h + 1) * words);
        let mut lens = Vec::with_capacity(h + 1);
        for j in 0..=h {
            if j > 0 {
                cur = bitset::successors(mdp, &cur);
            }
            sets.extend_from_slice(&cur);
            lens.push(bitset::len(&cur));
        }
        Needed { sets, words, lens }
    }

    /// Layer `j` as a bit set.
    pub(super) fn layer_set(&self, j: usize) -> &[u64] {
        &self.sets[j * self.words..(j + 1) * self.words]
    }

    /// The states the pairs reach in exactly `j` steps, ascending.
    pub(super) fn layer(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        bitset::ones(self.layer_set(j))
    }

    /// The number of states in layer `j`.
    pub(super) fn layer_len(&self, j: usize) -> usize {
        self.lens[j]
    }
}
