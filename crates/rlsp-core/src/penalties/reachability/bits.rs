//! Relative reachability's deterministic kernel: 0/1 coverage as bit sets,
//! 64 columns per machine word.

use super::{sum_chunks, Count, Counter, Needed, Phase, Targets, Work, CHUNKS, WORDS};
use crate::bitset;
use crate::mdp::TabularMdp;
use rayon::prelude::*;

/// States per tile of the shortfall sums: 64 KiB of coverage rows, which
/// stay in a core's L2 cache beside the support's.
const TILE: usize = 2048;

/// The shortfalls sum_k max(C(u, k) - C(v, k), 0) of `targets` for a
/// deterministic MDP: coverage rows are bit sets, C(s) = OR_a C(next(s, a)),
/// filled at each step for every state or, with `needed`, for the states
/// the target pairs reach in the remaining steps.
pub(super) fn shortfall_bits<C: Counter>(
    mdp: &TabularMdp,
    support: &[usize],
    (targets, needed): (Targets<'_>, Option<&Needed>),
    columns: &[usize],
    h: usize,
    (task, work): (&crate::progress::Task, &Work<C>),
) -> Vec<f64> {
    let n = mdp.n_states();
    let na = mdp.n_actions();
    let next = mdp
        .deterministic_successors()
        .expect("called for deterministic MDPs only");
    let blocks: Vec<&[usize]> = columns.chunks(64 * WORDS).collect();
    let per_chunk = blocks.len().div_ceil(CHUNKS).max(1);
    let parts: Vec<Vec<f64>> = blocks
        .par_chunks(per_chunk)
        .map(|chunk| {
            let mut counts = vec![0u32; targets.len(support.len(), n)];
            let mut counter = C::default();
            let mut cov = vec![[0u64; WORDS]; n];
            let mut new = vec![[0u64; WORDS]; n];
            for block in chunk {
                counter.enter(Phase::Coverage);
                task.advance(block.len() as u64);
                match needed {
                    Some(needed) => needed.layer(h).for_each(|s| cov[s] = [0; WORDS]),
                    None => cov.iter_mut().for_each(|w| *w = [0; WORDS]),
                }
                for (j, &k) in block.iter().enumerate() {
                    bitset::insert(&mut cov[k], j);
                }
                for t in 1..=h {
                    let mut step = |s: usize| {
                        // Every entry is ORed in: read and summed alike.
                        counter.add(Count::RowsWritten, 1);
                        counter.add(Count::EntriesRead, na as u64);
                        counter.add(Count::EntriesSummed, na as u64);
                        let mut acc = [0u64; WORDS];
                        for &s2 in &next[s * na..(s + 1) * na] {
                            let row = &cov[s2 as usize];
                            for w in 0..WORDS {
                                acc[w] |= row[w];
                            }
                        }
                        new[s] = acc;
                    };
                    match needed {
                        Some(needed) => needed.layer(h - t).for_each(&mut step),
                        None => (0..n).for_each(step),
                    }
                    std::mem::swap(&mut cov, &mut new);
                }
                counter.leave(Phase::Coverage);
                counter.enter(Phase::Shortfalls);
                let missing = |cu: &[u64; WORDS], cs: &[u64; WORDS]| {
                    (0..WORDS)
                        .map(|w| (cu[w] & !cs[w]).count_ones())
                        .sum::<u32>()
                };
                match targets {
                    Targets::All => {
                        // A tile of states against every support state, as
                        // in the f64 kernel: the tile's rows come from the
                        // cache, not from memory once per support state.
                        for tile in (0..n).step_by(TILE) {
                            let states = tile..n.min(tile + TILE);
                            for (i, &u) in support.iter().enumerate() {
                                let cu = cov[u];
                                let counts = &mut counts[i * n + states.start..i * n + states.end];
                                for (c, cs) in counts.iter_mut().zip(&cov[states.clone()]) {
                                    *c += missing(&cu, cs);
                                }
                            }
                        }
                    }
                    Targets::Pairs(pairs) => {
                        for (c, &(u, v)) in counts.iter_mut().zip(pairs) {
                            *c += missing(&cov[u as usize], &cov[v as usize]);
                        }
                    }
                }
                // Every shortfall of every block takes WORDS words.
                let words = targets.len(support.len(), n) * WORDS;
                counter.add(Count::ShortfallWords, words as u64);
                counter.leave(Phase::Shortfalls);
            }
            work.add(counter);
            counts.into_iter().map(f64::from).collect()
        })
        .collect();
    sum_chunks(parts, targets.len(support.len(), n))
}
