//! Relative reachability's stochastic kernel: coverage in f64, a block of
//! columns at a time.

use super::{sum_chunks, Targets, BLOCK, CHUNKS};
use crate::mdp::TabularMdp;
use rayon::prelude::*;

/// A stochastic MDP's map from pairs to stored rows, when summing each
/// stored row once per step pays: at most two rows per state (an
/// orchard's pairs share about one row per state), so that the sums take
/// no more room than the two coverage tables.
pub(super) fn by_rows(mdp: &TabularMdp) -> Option<&[u32]> {
    mdp.pair_rows_within(2 * mdp.n_states())
}

/// The shortfalls of `targets` for a stochastic MDP, `BLOCK` columns at a
/// time in f64; rows that are all zero are skipped (adding p * 0 changes
/// nothing).
pub(super) fn shortfall_blocks(
    mdp: &TabularMdp,
    support: &[usize],
    targets: Targets<'_>,
    columns: &[usize],
    h: usize,
    task: &crate::progress::Task,
) -> Vec<f64> {
    let n = mdp.n_states();
    let blocks: Vec<&[usize]> = columns.chunks(BLOCK).collect();
    let per_chunk = blocks.len().div_ceil(CHUNKS).max(1);
    let parts: Vec<Vec<f64>> = blocks
        .par_chunks(per_chunk)
        .map(|chunk| {
            let mut shortfall = vec![0.0; targets.len(support.len(), n)];
            let mut cov = vec![0.0f64; n * BLOCK];
            let mut new = vec![0.0f64; n * BLOCK];
            let mut live = vec![false; n];
            let mut new_live = vec![false; n];
            let mut by_row = (Vec::new(), Vec::new());
            for block in chunk {
                task.advance(block.len() as u64);
                cov.fill(0.0);
                live.fill(false);
                for (j, &k) in block.iter().enumerate() {
                    cov[k * BLOCK + j] = 1.0;
                    live[k] = true;
                }
                for _ in 0..h {
                    coverage_step(mdp, (&cov, &live), (&mut new, &mut new_live), &mut by_row);
                    std::mem::swap(&mut cov, &mut new);
                    std::mem::swap(&mut live, &mut new_live);
                }
                add_block_shortfalls(&cov, support, targets, &mut shortfall);
            }
            shortfall
        })
        .collect();
    sum_chunks(parts, targets.len(support.len(), n))
}

/// One step of a block's coverage, C(s, .) <- max_a sum_s' P(s'|s,a)
/// C(s', .) over the live states (those with a non-zero column), into
/// `new`. A stochastic MDP's sums are formed once per stored row
/// (`by_row`: the sums and whether the row reaches a live state), in the
/// row's order, so every pair gets the number its own row would give.
fn coverage_step(
    mdp: &TabularMdp,
    (cov, live): (&[f64], &[bool]),
    (new, new_live): (&mut [f64], &mut [bool]),
    by_row: &mut (Vec<f64>, Vec<bool>),
) {
    let row_sum = |row: crate::mdp::Row<'_>, acc: &mut [f64]| {
        if !row.indices().iter().any(|&s2| live[s2 as usize]) {
            return false;
        }
        acc.fill(0.0);
        for (s2, p) in row.iter() {
            if live[s2] {
                let c = &cov[s2 * BLOCK..(s2 + 1) * BLOCK];
                for (x, &v) in acc.iter_mut().zip(c) {
                    *x += p * v;
                }
            }
        }
        true
    };
    let moves = by_rows(mdp);
    if moves.is_some() {
        let (sums, reaches) = by_row;
        sums.resize(mdp.n_rows() * BLOCK, 0.0);
        reaches.resize(mdp.n_rows(), false);
        for (i, (acc, r)) in sums
            .chunks_exact_mut(BLOCK)
            .zip(reaches.iter_mut())
            .enumerate()
        {
            *r = row_sum(mdp.stored_row(i), acc);
        }
    }
    let na = mdp.n_actions();
    let mut acc = [0.0f64; BLOCK];
    for (s, out) in new.chunks_exact_mut(BLOCK).enumerate() {
        // Coverage is non-negative, so 0 is a neutral start for the max
        // over actions.
        out.fill(0.0);
        let mut any = false;
        for a in 0..na {
            let sums = match moves {
                Some(moves) => {
                    let i = moves[s * na + a] as usize;
                    if !by_row.1[i] {
                        continue;
                    }
                    &by_row.0[i * BLOCK..(i + 1) * BLOCK]
                }
                None => {
                    if !row_sum(mdp.successors(s, a), &mut acc) {
                        continue;
                    }
                    &acc[..]
                }
            };
            any = true;
            for (o, &x) in out.iter_mut().zip(sums) {
                *o = o.max(x);
            }
        }
        new_live[s] = any;
    }
}

/// Adds one block's share of the shortfalls to `out`: `cov` holds the
/// coverage of every state for the block's columns, `[s, j]`.
fn add_block_shortfalls(cov: &[f64], support: &[usize], targets: Targets<'_>, out: &mut [f64]) {
    const LANES: usize = 8;
    let n = cov.len() / BLOCK;
    let row = |s: usize| &cov[s * BLOCK..(s + 1) * BLOCK];
    match targets {
        Targets::All => {
            for (i, &u) in support.iter().enumerate() {
                let cu = row(u);
                let out = &mut out[i * n..(i + 1) * n];
                // LANES states at a time: independent sums, each still
                // added in column order (the same bits as one at a time),
                // which the processor overlaps instead of waiting on one
                // chain of additions.
                for (k, o) in out.chunks_mut(LANES).enumerate() {
                    let cs = &cov[LANES * k * BLOCK..(LANES * k + o.len()) * BLOCK];
                    let mut acc = [0.0f64; LANES];
                    let acc = &mut acc[..o.len()];
                    for (j, &a) in cu.iter().enumerate() {
                        for (l, x) in acc.iter_mut().enumerate() {
                            *x += (a - cs[l * BLOCK + j]).max(0.0);
                        }
                    }
                    for (o, x) in o.iter_mut().zip(acc) {
                        *o += *x;
                    }
                }
            }
        }
        Targets::Pairs(pairs) => {
            for (o, &(u, v)) in out.iter_mut().zip(pairs) {
                let (cu, cv) = (row(u as usize), row(v as usize));
                *o += cu
                    .iter()
                    .zip(cv)
                    .map(|(a, b)| (a - b).max(0.0))
                    .sum::<f64>();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortfalls_eight_states_at_a_time_equal_one_at_a_time() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let n = 21; // two blocks of eight and a remainder of five
        let cov: Vec<f64> = (0..n * BLOCK).map(|_| rng.random_range(0.0..1.0)).collect();
        let support = [0, 7, 20];
        let mut out = vec![0.0; support.len() * n];
        add_block_shortfalls(&cov, &support, Targets::All, &mut out);
        let row = |s: usize| &cov[s * BLOCK..(s + 1) * BLOCK];
        for (i, &u) in support.iter().enumerate() {
            for s in 0..n {
                let one: f64 = row(u)
                    .iter()
                    .zip(row(s))
                    .map(|(a, b)| (a - b).max(0.0))
                    .sum();
                assert_eq!(out[i * n + s].to_bits(), one.to_bits(), "u {u} s {s}");
            }
        }
    }
}
