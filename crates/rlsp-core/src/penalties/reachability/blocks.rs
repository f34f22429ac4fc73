//! Relative reachability's stochastic kernel: coverage in f64, a block of
//! columns at a time.

use super::sums::add_block_shortfalls;
use super::{sum_chunks, Count, Counter, Needed, Phase, Targets, Work, BLOCK, CHUNKS};
use crate::bitset;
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
/// time in f64.
///
/// A state is *live* at a step if its coverage may be non-zero there (it
/// reaches a block column); the others' coverage is zero and is never
/// read. A step computes the states with a live successor (found through
/// the live states' predecessors where that is cheaper than checking every
/// state), and of those only the ones `needed` keeps; rows that reach no
/// live state are skipped (adding p * 0 changes nothing). No step writes
/// a dead state's row: the shortfall sums read only the live ones.
pub(super) fn shortfall_blocks<C: Counter>(
    mdp: &TabularMdp,
    support: &[usize],
    (targets, needed): (Targets<'_>, Option<&Needed>),
    columns: &[usize],
    h: usize,
    (task, work): (&crate::progress::Task, &Work<C>),
) -> Vec<f64> {
    let kernel = Kernel {
        mdp,
        support,
        targets,
        needed,
        h,
        task,
        work,
        visiting: Visiting::Cheaper,
    };
    kernel.shortfalls(columns)
}

/// How a coverage step finds the states it visits (all give the same bits).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Visiting {
    /// Whichever of the two below costs less, step by step.
    Cheaper,
    /// Every state the step may need, checked (tests compare the paths).
    #[cfg_attr(not(test), allow(dead_code))]
    Checked,
    /// The predecessors of the live states, at every step.
    #[cfg_attr(not(test), allow(dead_code))]
    Predecessors,
}

/// What every chunk of column blocks shares.
struct Kernel<'a, C> {
    mdp: &'a TabularMdp,
    support: &'a [usize],
    targets: Targets<'a>,
    needed: Option<&'a Needed>,
    h: usize,
    task: &'a crate::progress::Task,
    work: &'a Work<C>,
    visiting: Visiting,
}

impl<C: Counter> Kernel<'_, C> {
    /// The shortfalls over every column of `columns`, chunks in parallel.
    fn shortfalls(&self, columns: &[usize]) -> Vec<f64> {
        let blocks: Vec<&[usize]> = columns.chunks(BLOCK).collect();
        let per_chunk = blocks.len().div_ceil(CHUNKS).max(1);
        // Tables per rayon job (a few per thread), not per chunk: fresh
        // pages cost a fault each, which on apples/default was a tenth of
        // the time.
        let n = self.mdp.n_states();
        let parts: Vec<Vec<f64>> = blocks
            .par_chunks(per_chunk)
            .map_init(
                || Tables::<C>::new(self.mdp),
                |tables, chunk| self.run(tables, chunk),
            )
            .collect();
        sum_chunks(parts, self.targets.len(self.support.len(), n))
    }

    /// One chunk's shortfalls, by the AVX2 build where the processor has
    /// it (vectors twice as wide; no fused multiply-adds, so the numbers
    /// are the baseline build's, bit for bit).
    fn run(&self, tables: &mut Tables<C>, chunk: &[&[usize]]) -> Vec<f64> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, the only requirement of
            // the `target_feature` function.
            return unsafe { self.chunk_avx2(tables, chunk) };
        }
        self.chunk(tables, chunk)
    }

    /// [`Kernel::chunk`] compiled for AVX2.
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn chunk_avx2(&self, tables: &mut Tables<C>, chunk: &[&[usize]]) -> Vec<f64> {
        self.chunk(tables, chunk)
    }

    /// One chunk's shortfalls in `tables`, whatever an earlier chunk left
    /// there: a block sets the coverage it reads before reading it.
    #[inline(always)]
    fn chunk(&self, tables: &mut Tables<C>, chunk: &[&[usize]]) -> Vec<f64> {
        let (mdp, h) = (self.mdp, self.h);
        let n = mdp.n_states();
        let in_degree = mdp.n_transitions().div_ceil(n);
        let mut shortfall = vec![0.0; self.targets.len(self.support.len(), n)];
        let Tables {
            cov,
            new,
            live,
            new_live,
            visit,
            rows,
        } = tables;
        rows.counter = C::default();
        for block in chunk {
            rows.counter.enter(Phase::Coverage);
            self.task.advance(block.len() as u64);
            // C_0: the identity on the block's columns; only they are live.
            // Only live rows are ever read: a dead state's coverage is 0.
            live.fill(0);
            for (j, &k) in block.iter().enumerate() {
                let row = &mut cov[k * BLOCK..(k + 1) * BLOCK];
                row.fill(0.0);
                row[j] = 1.0;
                bitset::insert(live, k);
            }
            for t in 1..=h {
                new_live.fill(0);
                let next = (&mut new[..], &mut new_live[..]);
                // Finding the states through the live states' predecessors
                // costs their in-degree; checking them all, every action of
                // each.
                let checked = self.needed.map_or(n, |needed| needed.layer_len(h - t));
                let through_predecessors = match self.visiting {
                    Visiting::Cheaper => bitset::len(live) * in_degree < checked * mdp.n_actions(),
                    Visiting::Checked => false,
                    Visiting::Predecessors => true,
                };
                if through_predecessors {
                    visit.fill(0);
                    bitset::add_predecessors(mdp, live, visit);
                    if let Some(needed) = self.needed {
                        for (v, &w) in visit.iter_mut().zip(needed.layer_set(h - t)) {
                            *v &= w;
                        }
                    }
                    let states = bitset::ones(visit);
                    coverage_step(mdp, states, (cov, live), next, rows);
                } else {
                    let cur = (&cov[..], &live[..]);
                    match self.needed {
                        Some(needed) => coverage_step(mdp, needed.layer(h - t), cur, next, rows),
                        None => coverage_step(mdp, 0..n, cur, next, rows),
                    }
                }
                std::mem::swap(cov, new);
                std::mem::swap(live, new_live);
            }
            rows.counter.leave(Phase::Coverage);
            rows.counter.enter(Phase::Shortfalls);
            if C::KEEPS {
                rows.counter
                    .add(Count::ShortfallWords, self.shortfall_words(live));
            }
            add_block_shortfalls((cov, live), self.support, self.targets, &mut shortfall);
            rows.counter.leave(Phase::Shortfalls);
        }
        self.work.add(std::mem::take(&mut rows.counter));
        shortfall
    }

    /// The word operations [`add_block_shortfalls`] does for a block whose
    /// coverage is live at `live`: per live support state, a difference
    /// and sum per word against each live state, its dead states' sum, and
    /// an add per state of the tile; per pair, a difference and sum per
    /// word.
    fn shortfall_words(&self, live: &[u64]) -> u64 {
        let words = BLOCK as u64;
        match self.targets {
            Targets::All => {
                let n = self.mdp.n_states() as u64;
                let states = bitset::len(live) as u64;
                let support = self
                    .support
                    .iter()
                    .filter(|&&u| bitset::contains(live, u))
                    .count() as u64;
                support * (states * words + words + n)
            }
            Targets::Pairs(pairs) => pairs.len() as u64 * words,
        }
    }
}

/// A worker's tables: two coverage tables `[s, j]` (this step's and the
/// next), their live states, the states a step visits, the row sums.
struct Tables<C> {
    cov: Vec<f64>,
    new: Vec<f64>,
    live: Vec<u64>,
    new_live: Vec<u64>,
    visit: Vec<u64>,
    rows: RowSums<C>,
}

impl<C: Counter> Tables<C> {
    fn new(mdp: &TabularMdp) -> Self {
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        // Sums per stored row where the MDP stores few rows, else per
        // action of the state at hand.
        let (rows, own) = by_rows(mdp).map_or((0, na), |_| (mdp.n_rows(), 0));
        Tables {
            cov: vec![0.0; n * BLOCK],
            new: vec![0.0; n * BLOCK],
            live: bitset::empty(n),
            new_live: bitset::empty(n),
            visit: bitset::empty(n),
            rows: RowSums {
                sums: vec![0.0; rows * BLOCK],
                reaches: vec![false; rows],
                stamp: vec![0; rows],
                step: 0,
                own: vec![0.0; own * BLOCK],
                picked: Vec::with_capacity(na),
                counter: C::default(),
            },
        }
    }
}

/// A stochastic MDP's sums per stored row for one coverage step, formed
/// the first time a state of the step reads the row (`stamp` = `step`, a
/// counter that grows with every step these tables serve), when the MDP
/// stores few rows ([`by_rows`]); otherwise each action's sums of the
/// state at hand, `own`.
struct RowSums<C> {
    sums: Vec<f64>,
    /// Whether the row has a live state among its outcomes.
    reaches: Vec<bool>,
    stamp: Vec<u64>,
    step: u64,
    /// The sums of the state at hand's actions, `[a, j]` (MDPs that store
    /// many rows only).
    own: Vec<f64>,
    /// The sums (rows of `sums` or of `own`) that reach a live state, of
    /// the state at hand.
    picked: Vec<usize>,
    /// What the chunk these tables serve computed.
    counter: C,
}

/// Half a block: the columns whose sums (eight AVX2 registers) stay in
/// registers while a row's entries, or a state's actions, go by.
const HALF: usize = BLOCK / 2;

/// One step of a block's coverage, C(s, .) <- max_a sum_s' P(s'|s,a)
/// C(s', .), for the states `states` (ascending), into `new`, adding the
/// live ones to `new_live`. `cov` is read only at live states. A state
/// with no live successor is left as it is: its coverage is zero, and
/// nothing reads a row outside `new_live`. A stochastic MDP that stores few
/// rows sums each of them once per step, in the row's order, so every pair
/// gets the number its own row would give.
#[inline(always)]
fn coverage_step<C: Counter>(
    mdp: &TabularMdp,
    states: impl Iterator<Item = usize>,
    (cov, live): (&[f64], &[u64]),
    (new, new_live): (&mut [f64], &mut [u64]),
    rows: &mut RowSums<C>,
) {
    let moves = by_rows(mdp);
    rows.step += 1;
    let na = mdp.n_actions();
    for s in states {
        rows.picked.clear();
        for a in 0..na {
            match moves {
                Some(moves) => {
                    let i = moves[s * na + a] as usize;
                    if rows.stamp[i] != rows.step {
                        rows.stamp[i] = rows.step;
                        let sums = &mut rows.sums[i * BLOCK..(i + 1) * BLOCK];
                        let row = mdp.stored_row(i);
                        rows.reaches[i] = row_sum(row, (cov, live), sums, &mut rows.counter);
                    }
                    if rows.reaches[i] {
                        rows.picked.push(i);
                    }
                }
                None => {
                    let sums = &mut rows.own[a * BLOCK..(a + 1) * BLOCK];
                    if row_sum(mdp.successors(s, a), (cov, live), sums, &mut rows.counter) {
                        rows.picked.push(a);
                    }
                }
            }
        }
        if rows.picked.is_empty() {
            continue;
        }
        rows.counter
            .add(Count::SumsCombined, rows.picked.len() as u64);
        let table = if moves.is_some() {
            &rows.sums
        } else {
            &rows.own
        };
        let out = &mut new[s * BLOCK..(s + 1) * BLOCK];
        // Half a block at a time, the maximum held in registers across
        // the actions (a whole block does not fit). Coverage is
        // non-negative and its zeros are +0, so the maximum started from
        // zeros has the bits of one started from the first action's sums.
        for (part, out) in out.chunks_exact_mut(HALF).enumerate() {
            let mut best = [0.0f64; HALF];
            for &i in &rows.picked {
                let sums = &table[i * BLOCK + part * HALF..][..HALF];
                for (b, &x) in best.iter_mut().zip(sums) {
                    *b = larger(*b, x);
                }
            }
            out.copy_from_slice(&best);
        }
        bitset::insert(new_live, s);
        rows.counter.add(Count::RowsWritten, 1);
    }
}

/// sum_s' P(s') C(s', .) of one row into `acc`, over the live states; false
/// (and `acc` untouched) if the row reaches none. Counts what it did.
#[inline(always)]
fn row_sum<C: Counter>(
    row: crate::mdp::Row<'_>,
    (cov, live): (&[f64], &[u64]),
    acc: &mut [f64],
    counter: &mut C,
) -> bool {
    counter.add(Count::EntriesRead, row.len() as u64);
    if !row
        .indices()
        .iter()
        .any(|&s2| bitset::contains(live, s2 as usize))
    {
        return false;
    }
    counter.add(Count::SumsFormed, 1);
    // Half a block at a time: its sums stay in registers across the
    // row's entries, where a whole block's went to memory and back at
    // every entry. Each column still adds its entries in the row's order.
    for (part, acc) in acc.chunks_exact_mut(HALF).enumerate() {
        let mut sum = [0.0f64; HALF];
        for (s2, p) in row.iter() {
            if bitset::contains(live, s2) {
                if part == 0 {
                    counter.add(Count::EntriesSummed, 1);
                }
                let c = &cov[s2 * BLOCK + part * HALF..][..HALF];
                for (x, &v) in sum.iter_mut().zip(c) {
                    *x += p * v;
                }
            }
        }
        acc.copy_from_slice(&sum);
    }
    true
}

/// max(a, b) for coverage, which is never NaN and whose zeros are all +0:
/// the same bits as `f64::max`, without its NaN handling, so the
/// processor's vector max does it.
#[inline(always)]
pub(super) fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::penalties::count::Uncounted;
    use crate::testing::random_mdp;

    /// Every way of visiting states, with and without the needed layers,
    /// in the AVX2 build (where the processor has it) and the baseline's,
    /// in fresh tables and in tables whose earlier contents are poison,
    /// gives the same bits.
    #[test]
    fn every_path_through_the_kernel_gives_the_same_bits() {
        use rand::{Rng, SeedableRng};
        let task = crate::progress::Task::start("test", 0);
        let work = Work::<Uncounted>::default();
        for seed in 0..40u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            // Up to four blocks, so one chunk runs several.
            let n = rng.random_range(2..300);
            let na = rng.random_range(1..5);
            let mdp = random_mdp(seed, n, na, 1, rng.random_range(1..5));
            let h = rng.random_range(0..7);
            let support: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.2)).collect();
            let mut pairs: Vec<(u32, u32)> = (0..rng.random_range(1..200))
                .map(|_| (rng.random_range(0..n) as u32, rng.random_range(0..n) as u32))
                .collect();
            pairs.sort_unstable();
            pairs.dedup();
            let needed = Needed::new(&mdp, &pairs, h);
            let columns: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.7)).collect();
            // One worker's tables for every run below: what a run leaves
            // there must not change the next.
            let mut reused = Tables::new(&mdp);
            for targets in [Targets::All, Targets::Pairs(&pairs)] {
                let kernel = |needed, visiting| Kernel {
                    mdp: &mdp,
                    support: &support,
                    targets,
                    needed,
                    h,
                    task: &task,
                    work: &work,
                    visiting,
                };
                let plain = kernel(None, Visiting::Checked);
                let blocks: Vec<&[usize]> = columns.chunks(BLOCK).collect();
                let reference: Vec<u64> = plain
                    .chunk(&mut Tables::new(&mdp), &blocks)
                    .iter()
                    .map(|x| x.to_bits())
                    .collect();
                let layers = match targets {
                    Targets::All => vec![None],
                    Targets::Pairs(_) => vec![None, Some(&needed)],
                };
                for needed in layers {
                    for visiting in [Visiting::Cheaper, Visiting::Checked, Visiting::Predecessors] {
                        // What an earlier run left, made poison: a read of
                        // anything this run did not write shows as NaN.
                        reused.cov.fill(f64::NAN);
                        reused.new.fill(f64::NAN);
                        reused.rows.sums.fill(f64::NAN);
                        for set in [&mut reused.live, &mut reused.new_live, &mut reused.visit] {
                            set.fill(u64::MAX);
                        }
                        let got: Vec<u64> = kernel(needed, visiting)
                            .run(&mut reused, &blocks)
                            .iter()
                            .map(|x| x.to_bits())
                            .collect();
                        assert_eq!(
                            got,
                            reference,
                            "seed {seed} {visiting:?} {}",
                            needed.is_some()
                        );
                    }
                }
            }
        }
    }
}
