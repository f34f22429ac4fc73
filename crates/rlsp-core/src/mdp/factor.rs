//! Stochastic transitions stored once per distinct successor row:
//! P(s' | s, a) = N(s' | m(s, a)).
//!
//! Many pairs share one successor distribution. In an orchard the agent's
//! move is deterministic and the trees then regrow whatever it did, so
//! `apples/default`'s 46,464 pairs have only 8,008 distinct rows (26,730
//! entries instead of 156,816) and `apples/grid-16-5`'s 4.2 million pairs
//! about 0.7 million. The MDP keeps the map m from pairs to rows
//! ("outcomes", post-decision states) and each row once; every kernel
//! reads P through it, and the adjoint pass works on the outcomes directly
//! (`inference::Outcomes` shares these tables). Rows given per pair are
//! merged only when bit-identical ([`distinct_rows`]); rows given already
//! shared (`Transitions::Factored`, an environment's post-decision keys)
//! are taken as given, each pair reading exactly its row, so the
//! factorisation is exact either way.

use super::csr::Csr;
use std::collections::hash_map::{Entry, HashMap};

/// Nature's part of a stochastic MDP, with the logarithms of its
/// probabilities (formed once per distinct row, which the log-space
/// kernels read).
#[derive(Clone, Debug)]
pub(crate) struct Nature {
    /// Outcome -> successor states.
    pub(crate) forward: Csr,
    /// State -> the outcomes leading to it.
    pub(crate) backward: Csr,
}

/// The map from pairs to outcomes and back, and nature's rows.
#[derive(Clone, Debug)]
pub(crate) struct Factorisation {
    /// m(s, a), `[s, a]`.
    pub(crate) moves: Vec<u32>,
    /// Outcome -> the pairs whose outcome it is (`offsets`, pair indices,
    /// ascending).
    pub(crate) into: (Vec<u32>, Vec<u32>),
    /// `None` for a deterministic MDP: outcome i is state i.
    pub(crate) nature: Option<Nature>,
}

impl Factorisation {
    /// The factorisation of rows already grouped: `moves` maps each pair to
    /// a row of `rows` (rows without logarithms). `rows` must all be used.
    pub(crate) fn from_moves(moves: Vec<u32>, rows: Csr, n_states: usize) -> Self {
        let n_rows = rows.n_rows();
        let forward = rows.with_logs();
        let backward = forward.transpose(n_states);
        let (moves, into) = group(moves, n_rows);
        Self {
            moves,
            into,
            nature: Some(Nature { forward, backward }),
        }
    }

    /// The outcomes of a deterministic MDP: its successor table.
    pub(crate) fn deterministic(table: &[u32], n_states: usize) -> Self {
        let (moves, into) = group(table.to_vec(), n_states);
        Self {
            moves,
            into,
            nature: None,
        }
    }

    /// Number of outcomes.
    pub(crate) fn len(&self) -> usize {
        self.into.0.len() - 1
    }

    /// Bytes the tables take.
    pub(crate) fn bytes(&self) -> usize {
        4 * (self.moves.len() + self.into.0.len() + self.into.1.len())
            + self
                .nature
                .as_ref()
                .map_or(0, |n| n.forward.bytes() + n.backward.bytes())
    }
}

/// Outcome -> pairs: the transpose of m, a matrix of one entry per row
/// (`moves` handed back, not copied).
fn group(moves: Vec<u32>, n_outcomes: usize) -> (Vec<u32>, (Vec<u32>, Vec<u32>)) {
    let m = Csr {
        offsets: Vec::new(),
        indices: moves,
        probs: Vec::new(),
        log_probs: Vec::new(),
    };
    let t = m.transpose_with(n_outcomes, false);
    (m.indices, (t.offsets, t.indices))
}

/// Groups the rows of `forward` (one per pair) by bit-identical content,
/// numbering the distinct rows in order of first appearance: the map from
/// pairs to rows, and the distinct rows.
pub(crate) fn distinct_rows(forward: &Csr) -> (Vec<u32>, Csr) {
    distinct_rows_with(forward, row_hash)
}

/// [`distinct_rows`] with the row hash given (tests force collisions).
fn distinct_rows_with(forward: &Csr, row_hash: impl Fn(&[u32], &[f64]) -> u64) -> (Vec<u32>, Csr) {
    let n_pairs = forward.n_rows();
    // Keyed by a hash of the row; rows with the same hash are chained
    // (`next_same`) and compared in full, so a collision costs time, never
    // correctness.
    let mut first: HashMap<u64, u32, IdentityState> =
        HashMap::with_capacity_and_hasher(n_pairs / 4, IdentityState);
    let mut next_same: Vec<u32> = Vec::new();
    let mut rows = Csr {
        offsets: vec![0],
        indices: Vec::new(),
        probs: Vec::new(),
        log_probs: Vec::new(),
    };
    let mut moves = Vec::with_capacity(n_pairs);
    for sa in 0..n_pairs {
        let (index, probs, _) = forward.row(sa).parts();
        let key = row_hash(index, probs);
        let new = next_same.len() as u32;
        let id = match first.entry(key) {
            Entry::Vacant(slot) => {
                slot.insert(new);
                new
            }
            Entry::Occupied(slot) => {
                let mut at = *slot.get();
                loop {
                    let (i2, p2, _) = rows.row(at as usize).parts();
                    let same = i2 == index
                        && p2
                            .iter()
                            .zip(probs)
                            .all(|(a, b)| a.to_bits() == b.to_bits());
                    if same {
                        break at;
                    }
                    if next_same[at as usize] == u32::MAX {
                        next_same[at as usize] = new;
                        break new;
                    }
                    at = next_same[at as usize];
                }
            }
        };
        if id == new {
            next_same.push(u32::MAX);
            rows.indices.extend_from_slice(index);
            rows.probs.extend_from_slice(probs);
            rows.offsets.push(rows.indices.len() as u32);
        }
        moves.push(id);
    }
    (moves, rows)
}

/// A 64-bit hash of a row's indices and probability bits (multiply and
/// rotate, as FxHash does).
fn row_hash(index: &[u32], probs: &[f64]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let mut h = index.len() as u64;
    for (&j, &p) in index.iter().zip(probs) {
        h = (h.rotate_left(5) ^ u64::from(j)).wrapping_mul(K);
        h = (h.rotate_left(5) ^ p.to_bits()).wrapping_mul(K);
    }
    h
}

/// Hashes a `u64` key that is already a hash to itself.
#[derive(Clone, Copy, Default)]
struct IdentityState;

impl std::hash::BuildHasher for IdentityState {
    type Hasher = IdentityHasher;
    fn build_hasher(&self) -> IdentityHasher {
        IdentityHasher(0)
    }
}

/// See [`IdentityState`].
struct IdentityHasher(u64);

impl std::hash::Hasher for IdentityHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) | u64::from(b);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = x;
    }
}

/// Predecessors of one state: the pairs `(s * n_actions + a, P(s' | s, a))`
/// with a transition into it, by outcome (for a deterministic MDP, by
/// pair).
#[derive(Clone, Debug)]
pub struct Predecessors<'a> {
    /// Outcomes (or pairs) into the state and their probabilities.
    indices: &'a [u32],
    probs: &'a [f64],
    /// Outcome -> pairs; `None` when `indices` are pairs.
    into: Option<(&'a [u32], &'a [u32])>,
    next: usize,
    /// The pairs of the current outcome not yet returned, and its
    /// probability.
    pending: &'a [u32],
    p: f64,
}

impl<'a> Predecessors<'a> {
    pub(crate) fn new(
        indices: &'a [u32],
        probs: &'a [f64],
        into: Option<(&'a [u32], &'a [u32])>,
    ) -> Self {
        Self {
            indices,
            probs,
            into,
            next: 0,
            pending: &[],
            p: 1.0,
        }
    }
}

impl Iterator for Predecessors<'_> {
    type Item = (usize, f64);

    #[inline]
    fn next(&mut self) -> Option<(usize, f64)> {
        loop {
            if let Some((&sa, rest)) = self.pending.split_first() {
                self.pending = rest;
                return Some((sa as usize, self.p));
            }
            let i = self.next;
            let &j = self.indices.get(i)?;
            self.next += 1;
            let p = if self.probs.is_empty() {
                1.0
            } else {
                self.probs[i]
            };
            match self.into {
                None => return Some((j as usize, p)),
                Some((offsets, pairs)) => {
                    let j = j as usize;
                    self.pending = &pairs[offsets[j] as usize..offsets[j + 1] as usize];
                    self.p = p;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colliding_hashes_still_group_only_identical_rows() {
        // Pairs 0, 2, 4 share a row, 1 and 5 another; 3 is alone.
        let rows = Csr {
            offsets: vec![0, 2, 3, 5, 7, 9, 10],
            indices: vec![0, 1, 2, 0, 1, 0, 2, 0, 1, 2],
            probs: vec![0.5, 0.5, 1.0, 0.5, 0.5, 0.25, 0.75, 0.5, 0.5, 1.0],
            log_probs: Vec::new(),
        };
        let grouped = distinct_rows(&rows);
        assert_eq!(grouped.0, vec![0, 1, 0, 2, 0, 1]);
        assert_eq!(grouped.1.indices, vec![0, 1, 2, 0, 2]);
        // Every row hashed alike: the chains must tell them apart.
        assert_eq!(distinct_rows_with(&rows, |_, _| 7), grouped);
        // Rows that differ only in a probability's last bit stay apart.
        let mut close = rows.clone();
        close.probs[8] = f64::from_bits(0.5f64.to_bits() + 1);
        assert_eq!(distinct_rows(&close).0, vec![0, 1, 0, 2, 3, 1]);
    }

    #[test]
    fn predecessors_expand_rows_into_their_pairs() {
        // Outcome 0 (p 0.25) is the row of pairs 1 and 4, outcome 1 (p 1)
        // of pair 2.
        let into = (vec![0, 2, 3], vec![1, 4, 2]);
        let preds: Vec<_> =
            Predecessors::new(&[0, 1], &[0.25, 1.0], Some((&into.0, &into.1))).collect();
        assert_eq!(preds, vec![(1, 0.25), (4, 0.25), (2, 1.0)]);
        let direct: Vec<_> = Predecessors::new(&[3, 5], &[], None).collect();
        assert_eq!(direct, vec![(3, 1.0), (5, 1.0)]);
    }
}
