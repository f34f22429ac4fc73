//! Sets of indices (states, outcomes, coverage columns) as plain `u64`
//! words, 64 indices per word, bit `i % 64` of word `i / 64`.
//!
//! The one place that knows the layout: the adjoint pass's layers, the
//! reachability of problem files and penalties, and the relative
//! reachability's coverage rows all go through these functions. Slices
//! rather than a wrapper type, because the layers keep H + 1 sets back to
//! back in one allocation and hand out each as a sub-slice.

use crate::mdp::TabularMdp;

/// Words for a set over `0..n`.
#[inline]
pub(crate) fn words_for(n: usize) -> usize {
    n.div_ceil(64)
}

/// The empty set over `0..n`.
pub fn empty(n: usize) -> Vec<u64> {
    vec![0; words_for(n)]
}

/// Whether `i` is in `set`.
#[inline]
pub fn contains(set: &[u64], i: usize) -> bool {
    set[i / 64] >> (i % 64) & 1 == 1
}

/// Adds `i` to `set`.
#[inline]
pub fn insert(set: &mut [u64], i: usize) {
    set[i / 64] |= 1 << (i % 64);
}

/// The number of members of `set`.
#[inline]
pub(crate) fn len(set: &[u64]) -> usize {
    set.iter().map(|w| w.count_ones() as usize).sum()
}

/// Calls `f(base + k)` for every set bit k of `word`, in increasing order.
/// A plain loop: an iterator chain here cost more than the work it fed in
/// the per-state kernels.
#[inline(always)]
pub(crate) fn for_each_in_word(base: usize, word: u64, mut f: impl FnMut(usize)) {
    let mut rest = word;
    while rest != 0 {
        f(base + rest.trailing_zeros() as usize);
        rest &= rest - 1;
    }
}

/// Calls `f(i)` for the members of `set` in `first..first + len` (`first`
/// a multiple of 64; members past the end of the range in its last word
/// are visited too, so `len` should end the set or a multiple of 64), in
/// increasing order.
#[inline(always)]
pub(crate) fn for_each_in(set: &[u64], first: usize, len: usize, mut f: impl FnMut(usize)) {
    let words = &set[first / 64..(first + len).div_ceil(64)];
    for (w, &word) in words.iter().enumerate() {
        for_each_in_word(first + 64 * w, word, &mut f);
    }
}

/// The members of `set` in increasing order (for the short scans outside
/// the hot loops).
pub(crate) fn ones(set: &[u64]) -> impl Iterator<Item = usize> + Clone + '_ {
    set.iter().enumerate().flat_map(move |(w, &word)| {
        let mut word = word;
        std::iter::from_fn(move || {
            (word != 0).then(|| {
                let bit = word.trailing_zeros() as usize;
                word &= word - 1;
                64 * w + bit
            })
        })
    })
}

/// Adds to `to` every stored successor of a state of `from`: one step of
/// forward reachability.
///
/// A successor stored with probability 0 counts: the layers of the adjoint
/// pass must hold every state whose row a step reads, and the expectations
/// read every stored entry.
pub(crate) fn add_successors(mdp: &TabularMdp, from: &[u64], to: &mut [u64]) {
    for (w, &word) in from.iter().enumerate() {
        for_each_in_word(64 * w, word, |s| {
            for a in 0..mdp.n_actions() {
                for &s2 in mdp.successors(s, a).indices() {
                    insert(to, s2 as usize);
                }
            }
        });
    }
}

/// The stored successors of the states of `from` (`add_successors` into
/// an empty set).
pub fn successors(mdp: &TabularMdp, from: &[u64]) -> Vec<u64> {
    let mut next = vec![0; from.len()];
    add_successors(mdp, from, &mut next);
    next
}

/// Adds to `to` every state with a stored successor in `into`: one step of
/// backward reachability (stored zeros count, as in [`add_successors`]).
pub(crate) fn add_predecessors(mdp: &TabularMdp, into: &[u64], to: &mut [u64]) {
    // Through the predecessor rows of `into`'s members only: a set near s_0
    // costs its in-degree, not a scan of every transition.
    let na = mdp.n_actions();
    for (w, &word) in into.iter().enumerate() {
        for_each_in_word(64 * w, word, |s2| {
            for (sa, _) in mdp.predecessors(s2) {
                insert(to, sa / na);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::random_mdp;

    #[test]
    fn members_come_back_in_order_from_every_visitor() {
        let members = [0, 5, 63, 64, 65, 127, 128, 200];
        let mut set = empty(201);
        assert_eq!(set.len(), 4);
        for &i in &members {
            insert(&mut set, i);
        }
        assert!((0..201).all(|i| contains(&set, i) == members.contains(&i)));
        assert_eq!(ones(&set).collect::<Vec<_>>(), members);
        let mut seen = Vec::new();
        for_each_in(&set, 64, 128, |i| seen.push(i));
        assert_eq!(seen, [64, 65, 127, 128]);
    }

    #[test]
    fn successors_stored_with_probability_zero_count() {
        // 0 -> {1 (p = 1), 2 (p = 0)}; 1 and 2 stay.
        let mdp = TabularMdp::new(
            3,
            1,
            None,
            crate::mdp::Transitions::Stochastic {
                offsets: vec![0, 2, 3, 4],
                successors: vec![1, 2, 1, 2],
                probs: vec![1.0, 0.0, 1.0, 1.0],
            },
            vec![0.0; 3],
            vec!["f".into()],
        )
        .unwrap();
        let mut from = empty(3);
        insert(&mut from, 0);
        assert_eq!(ones(&successors(&mdp, &from)).collect::<Vec<_>>(), [1, 2]);
        let mut into = empty(3);
        insert(&mut into, 2);
        let mut back = empty(3);
        add_predecessors(&mdp, &into, &mut back);
        assert_eq!(ones(&back).collect::<Vec<_>>(), [0, 2]);
    }

    #[test]
    fn one_step_of_reachability_matches_the_transitions() {
        for seed in 0..20 {
            let mdp = random_mdp(seed, 37, 3, 2, 1 + seed as usize % 3);
            let mut from = empty(37);
            for s in (seed as usize % 5..37).step_by(4) {
                insert(&mut from, s);
            }
            let (mut forward, mut backward) = (empty(37), empty(37));
            add_successors(&mdp, &from, &mut forward);
            add_predecessors(&mdp, &from, &mut backward);
            let step = |s: usize, s2: usize| {
                (0..3).any(|a| mdp.successors(s, a).iter().any(|(j, _)| j == s2))
            };
            for s2 in 0..37 {
                let expected = (0..37).any(|s| contains(&from, s) && step(s, s2));
                assert_eq!(contains(&forward, s2), expected, "seed {seed} state {s2}");
                let expected = (0..37).any(|s| contains(&from, s) && step(s2, s));
                assert_eq!(contains(&backward, s2), expected, "seed {seed} state {s2}");
            }
        }
    }
}
