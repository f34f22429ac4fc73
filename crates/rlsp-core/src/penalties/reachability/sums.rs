//! The f64 kernel's shortfall sums: one block's coverage against the
//! support (or the listed pairs), live states only.

use super::blocks::larger;
use super::{Targets, BLOCK};
use crate::bitset;

/// max(d, 0) for a difference of coverages (never NaN; a difference of
/// equal numbers is +0), as [`larger`].
#[inline(always)]
fn positive_part(d: f64) -> f64 {
    larger(d, 0.0)
}

/// Coverage of a dead state: zero in every column.
static ZEROS: [f64; BLOCK] = [0.0; BLOCK];

/// Sums formed side by side, each in column order.
const LANES: usize = 8;

/// Adds one block's share of the shortfalls to `out`: `cov` holds the
/// coverage of the block's columns, `[s, j]`, at the states of `live`;
/// every other state's is zero and its row is not read.
///
/// A dead state s adds, against a live u, sum_j max(C(u, j) - 0, 0), the
/// same number for every such s: it is summed once per u, in column order
/// as any other shortfall (the same bits), and added to each. Against a
/// dead u every shortfall adds 0 and is skipped. After a long enough
/// horizon most states are dead in most blocks, so the per-column work
/// follows the live states, not |S|.
#[inline(always)]
pub(super) fn add_block_shortfalls(
    (cov, live): (&[f64], &[u64]),
    support: &[usize],
    targets: Targets<'_>,
    out: &mut [f64],
) {
    // States per tile: at most 64 KiB of coverage, which stays in a core's
    // L2 cache beside the support's rows.
    const TILE: usize = 128;
    let n = cov.len() / BLOCK;
    let row = |s: usize| &cov[s * BLOCK..(s + 1) * BLOCK];
    let row_or_zeros = |s: usize| {
        if bitset::contains(live, s) {
            row(s)
        } else {
            &ZEROS[..]
        }
    };
    match targets {
        Targets::All => {
            // Each live support state's shortfall against a dead state,
            // summed once per block (a dead support state's is never used).
            let dead: Vec<f64> = support
                .iter()
                .map(|&u| match bitset::contains(live, u) {
                    true => row(u).iter().fold(0.0, |x, &a| x + positive_part(a - 0.0)),
                    false => 0.0,
                })
                .collect();
            let mut alive = [0usize; TILE];
            // A tile of states at a time, every support state against it:
            // the tile's coverage is read from memory once per block and
            // then from the core's cache, where state by state every
            // support state streamed the whole table (16 MiB at 32,768
            // states) from memory again.
            for tile in (0..n).step_by(TILE) {
                let states = tile..n.min(tile + TILE);
                let mut count = 0;
                bitset::for_each_in(live, states.start, states.len(), |s| {
                    alive[count] = s;
                    count += 1;
                });
                let alive = &alive[..count];
                for (i, &u) in support.iter().enumerate() {
                    if !bitset::contains(live, u) {
                        continue;
                    }
                    let (cu, dead) = (row(u), dead[i]);
                    let out = &mut out[i * n..(i + 1) * n];
                    for s in states.clone() {
                        // + 0 where s is live: its own sum follows.
                        out[s] += if bitset::contains(live, s) { 0.0 } else { dead };
                    }
                    // LANES live states at a time: independent sums, each
                    // still added in column order (the same bits as one at
                    // a time), which the processor overlaps instead of
                    // waiting on one chain of additions.
                    for group in alive.chunks(LANES) {
                        let mut acc = [0.0f64; LANES];
                        let acc = &mut acc[..group.len()];
                        for (j, &a) in cu.iter().enumerate() {
                            for (x, &s) in acc.iter_mut().zip(group) {
                                *x += positive_part(a - cov[s * BLOCK + j]);
                            }
                        }
                        for (&s, x) in group.iter().zip(acc) {
                            out[s] += *x;
                        }
                    }
                }
            }
        }
        Targets::Pairs(pairs) => {
            // Only the pairs whose first state is live: against a dead u
            // every column adds max(0 - C(v, j), 0) = +0, which leaves a
            // sum's bits as they were. After a long enough horizon most
            // pairs' u is dead in most blocks.
            let mut parts = [[0.0f64; BLOCK]; LANES];
            let mut group = [0usize; LANES];
            let mut len = 0;
            for (i, &(u, _)) in pairs.iter().enumerate() {
                if bitset::contains(live, u as usize) {
                    group[len] = i;
                    len += 1;
                    if len == LANES {
                        add_pair_shortfalls(&group, pairs, (row, row_or_zeros), &mut parts, out);
                        len = 0;
                    }
                }
            }
            if len > 0 {
                add_pair_shortfalls(&group[..len], pairs, (row, row_or_zeros), &mut parts, out);
            }
        }
    }
}

/// Adds to `out[i]` the shortfall of pair `pairs[i]` for each `i` of
/// `group` (at most `LANES`, each with a live first state), each summed
/// in column order. The differences are formed a whole row at a time
/// (vector operations), then added lane by lane, the lanes' sums
/// independent, which the processor overlaps instead of waiting on one
/// chain of additions; `parts` holds the differences.
#[inline(always)]
fn add_pair_shortfalls<'c>(
    group: &[usize],
    pairs: &[(u32, u32)],
    (row, row_or_zeros): (impl Fn(usize) -> &'c [f64], impl Fn(usize) -> &'c [f64]),
    parts: &mut [[f64; BLOCK]; LANES],
    out: &mut [f64],
) {
    for (d, &i) in parts.iter_mut().zip(group) {
        let (u, v) = pairs[i];
        let (cu, cv) = (row(u as usize), row_or_zeros(v as usize));
        for ((d, &a), &b) in d.iter_mut().zip(cu).zip(cv) {
            *d = positive_part(a - b);
        }
    }
    // A fixed number of lanes (those past the group add whatever they
    // hold, and are dropped), so that the sums stay in registers.
    let mut acc = [0.0f64; LANES];
    for j in 0..BLOCK {
        for (x, d) in acc.iter_mut().zip(parts.iter()) {
            *x += d[j];
        }
    }
    for (&i, x) in group.iter().zip(acc) {
        out[i] += x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random block's coverage of `n` states, with about 30% of the
    /// states dead: the kernel's input (dead rows poison, which a read
    /// would turn into NaN), the live set, and the zero-filled coverage the
    /// plain sums read.
    fn coverage_with_dead_states(seed: u64, n: usize) -> (Vec<f64>, Vec<u64>, Vec<f64>) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut live = bitset::empty(n);
        let mut plain = vec![0.0; n * BLOCK];
        for s in 0..n {
            if rng.random_bool(0.7) {
                bitset::insert(&mut live, s);
                for x in &mut plain[s * BLOCK..(s + 1) * BLOCK] {
                    *x = if rng.random_bool(0.3) {
                        0.0
                    } else {
                        rng.random_range(0.0..1.0)
                    };
                }
            }
        }
        let cov = (0..n * BLOCK)
            .map(|i| {
                if bitset::contains(&live, i / BLOCK) {
                    plain[i]
                } else {
                    f64::NAN
                }
            })
            .collect();
        (cov, live, plain)
    }

    /// The form before: f64::max, and the standard library's sum.
    fn plain_shortfall(plain: &[f64], u: usize, v: usize) -> f64 {
        let row = |s: usize| &plain[s * BLOCK..(s + 1) * BLOCK];
        row(u)
            .iter()
            .zip(row(v))
            .map(|(a, b)| (a - b).max(0.0))
            .sum::<f64>()
    }

    #[test]
    fn pair_shortfalls_eight_at_a_time_equal_the_plain_sum() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let n = 30;
        let (cov, live, plain) = coverage_with_dead_states(4, n);
        // 21 pairs: two groups of eight and a remainder of five.
        let pairs: Vec<(u32, u32)> = (0..21)
            .map(|_| (rng.random_range(0..n) as u32, rng.random_range(0..n) as u32))
            .collect();
        let mut out = vec![0.5; pairs.len()];
        add_block_shortfalls((&cov, &live), &[], Targets::Pairs(&pairs), &mut out);
        for (o, &(u, v)) in out.iter().zip(&pairs) {
            let plain = 0.5 + plain_shortfall(&plain, u as usize, v as usize);
            assert_eq!(o.to_bits(), plain.to_bits(), "pair ({u}, {v})");
        }
    }

    #[test]
    fn shortfalls_by_tiles_of_live_states_equal_one_at_a_time() {
        // Two tiles and part of a third, of 21 states; their live ones go
        // eight at a time.
        let n = 2 * 128 + 21;
        let (cov, live, plain) = coverage_with_dead_states(3, n);
        let support: Vec<usize> = (0..n).step_by(23).collect();
        assert!(support.iter().any(|&u| !bitset::contains(&live, u)));
        let mut out = vec![0.0; support.len() * n];
        add_block_shortfalls((&cov, &live), &support, Targets::All, &mut out);
        for (i, &u) in support.iter().enumerate() {
            for s in 0..n {
                let one = plain_shortfall(&plain, u, s);
                assert_eq!(out[i * n + s].to_bits(), one.to_bits(), "u {u} s {s}");
            }
        }
    }
}
