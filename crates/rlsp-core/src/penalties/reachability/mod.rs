//! Relative reachability (Krakovna et al. 2018), undiscounted, against any
//! [`Baseline`]; the paper's is the inaction baseline.

use super::count::{Count, Counter, Phase, Uncounted};
use super::{acting_states, baseline_distributions, normalize, Baseline, Penalty};
use crate::bitset;
use crate::error::Result;
use crate::mdp::TabularMdp;

mod bits;
mod blocks;
mod needed;
mod sums;
use bits::shortfall_bits;
use blocks::{by_rows, shortfall_blocks};
use needed::Needed;

/// Columns of the coverage matrix handled together in the stochastic kernel;
/// the inner loops run over a block, contiguous in memory, so they vectorise.
/// 64 rather than 32 halves the per-state and per-row bookkeeping for each
/// column (apples/default: 4.6 to 2.8 billion instructions); the tables
/// are 512 bytes per state.
const BLOCK: usize = 64;
/// Bit words per row in the deterministic kernel (256 columns per block).
const WORDS: usize = 4;
/// Column blocks are split into this many chunks, whatever the thread count,
/// and partial sums are added in chunk order: results do not depend on the
/// number of threads.
const CHUNKS: usize = 16;

/// The relative-reachability penalty for `h` steps against the inaction
/// baseline (the paper's), `[t, s]` with `t = 0..h`, divided by its maximum
/// (all zero if the maximum is zero).
///
/// - coverage C = I, then `h` times C(s, k) <- max_a sum_s' P(s'|s,a) C(s', k);
/// - baselines b_0 = point mass on `start`, b_{t+1} = b_t under the no-op;
/// - penalty_t(s) = sum_{s_b} b_t(s_b) sum_k max(C(s_b, k) - C(s, k), 0).
///
/// C is never stored whole. Only columns k that some baseline state reaches
/// in exactly `h` steps can contribute (elsewhere C(s_b, k) = 0), so only
/// those are computed, in blocks, in parallel; each block adds its share of
/// sum_k max(C(u, k) - C(s, k), 0) for every state u in the baselines'
/// support. Deterministic MDPs have 0/1 coverage and use bit sets. Within a
/// block, a step of the stochastic kernel visits only the states with a
/// successor whose coverage is not yet all zero (found through the
/// predecessors of those, when that is cheaper than checking every state).
/// Memory is O(|S| (|support| + block)); time O(h nnz(P) |columns|) at
/// most.
///
/// # Where it stops being usable
/// The cost grows with the state count times the number of columns the
/// baselines reach in `h` steps, and that number grows with the state count
/// too. Measured (release build, 2 cores, h = 20, whole command):
/// `apples/default` (7,744 states, stochastic) 0.12 s; `apples/grid-8-4`
/// (83,072 states, up to 16 outcomes per pair) 6 s; `room/grid-64-8` (a
/// million states, but deterministic, so 64 columns per machine word) 2 s.
/// Stochastic problems beyond about 10^5 states are impractical; RLSP's
/// gradient on them takes well under a second.
///
/// # Errors
/// [`crate::CoreError::NoNoop`] if the MDP has no no-op action.
pub fn relative_reachability(mdp: &TabularMdp, start: usize, h: usize) -> Result<Vec<f64>> {
    Ok(per_step::<Uncounted>(mdp, Baseline::Inaction, start, h)?.0)
}

/// [`relative_reachability`], its kernel telling `C` what it computed (the
/// counts of [`Count`]'s reachability part, the two phases entered and
/// left), for a cost model; the same numbers, bit for bit.
///
/// # Errors
/// As [`relative_reachability`].
pub fn relative_reachability_counted<C: Counter>(
    mdp: &TabularMdp,
    start: usize,
    h: usize,
) -> Result<(Vec<f64>, C)> {
    per_step(mdp, Baseline::Inaction, start, h)
}

/// Relative reachability over `h` steps against `baseline`, divided by its
/// maximum:
///
/// - [`Baseline::Start`] and [`Baseline::Inaction`]: as
///   [`relative_reachability`] with b_t the baseline's distributions;
/// - [`Baseline::Stepwise`]: penalty(s, a) = sum_s' P(s'|s,a) sum_b
///   P(b|s,no-op) sum_k max(C(b, k) - C(s', k), 0), the reachability lost by
///   taking a instead of the no-op in s, for every state s the robot can act
///   in (reachable from `start` within h - 2 steps; 0 elsewhere), normalised
///   over those.
///
/// The stepwise baseline needs the coverage of every no-op outcome of every
/// state the robot can act in, not of one no-op rollout; but only at those
/// states and the action outcomes, so step t of the coverage fills only
/// the states they reach in exactly h - t steps. Measured (whole command,
/// 2 cores): 0.18 s on `apples/default` and 7 s on `apples/grid-8-4`
/// (83,072 states), against 0.12 s and 6 s for the inaction baseline.
///
/// # Errors
/// [`crate::CoreError::NoNoop`] for the inaction and stepwise baselines of
/// an MDP without a no-op.
pub fn relative_reachability_with(
    mdp: &TabularMdp,
    start: usize,
    h: usize,
    baseline: Baseline,
) -> Result<Penalty> {
    Ok(match baseline {
        Baseline::Start | Baseline::Inaction => {
            Penalty::PerStep(per_step::<Uncounted>(mdp, baseline, start, h)?.0)
        }
        Baseline::Stepwise => Penalty::PerAction(per_action(mdp, start, h)?).normalized(),
    })
}

/// The per-step penalty against the start or inaction baseline.
fn per_step<C: Counter>(
    mdp: &TabularMdp,
    baseline: Baseline,
    start: usize,
    h: usize,
) -> Result<(Vec<f64>, C)> {
    mdp.check_state("start state", start)?;
    let n = mdp.n_states();
    let baselines = baseline_distributions(mdp, baseline, start, h, "relative reachability")?;
    let support: Vec<usize> = (0..n)
        .filter(|&s| (0..h).any(|t| baselines[t * n + s] > 0.0))
        .collect();
    let columns = reachable_in_exactly(mdp, &support, h);
    let (shortfall, work) = shortfalls(mdp, &support, Targets::All, &columns, h)?;
    let mut penalty = vec![0.0; h * n];
    for t in 0..h {
        let row = &mut penalty[t * n..(t + 1) * n];
        for (i, &u) in support.iter().enumerate() {
            let b = baselines[t * n + u];
            if b > 0.0 {
                for (p, &d) in row.iter_mut().zip(&shortfall[i * n..(i + 1) * n]) {
                    *p += b * d;
                }
            }
        }
    }
    normalize(&mut penalty);
    Ok((penalty, work))
}

/// The stepwise penalty `[s, a]`, not yet normalised. Only the pairs
/// (no-op outcome, action outcome) of states the robot can act in are
/// computed.
fn per_action(mdp: &TabularMdp, start: usize, h: usize) -> Result<Vec<f64>> {
    mdp.check_state("start state", start)?;
    let noop = mdp.require_noop("relative reachability")?;
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    let acting: Vec<usize> = bitset::ones(&acting_states(mdp, start, h)).collect();
    let mut pairs = Vec::new();
    for &s in &acting {
        for a in 0..na {
            for (s2, _) in mdp.successors(s, a).iter() {
                for (b, _) in mdp.successors(s, noop).iter() {
                    pairs.push((b as u32, s2 as u32));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut support: Vec<usize> = pairs.iter().map(|&(b, _)| b as usize).collect();
    support.dedup();
    let columns = reachable_in_exactly(mdp, &support, h);
    let (shortfall, Uncounted) = shortfalls(mdp, &support, Targets::Pairs(&pairs), &columns, h)?;
    let lookup = |b: usize, s2: usize| {
        let i = pairs
            .binary_search(&(b as u32, s2 as u32))
            .expect("every pair was listed");
        shortfall[i]
    };
    let mut penalty = vec![0.0; n * na];
    for &s in &acting {
        for a in 0..na {
            let mut total = 0.0;
            for (s2, p) in mdp.successors(s, a).iter() {
                for (b, q) in mdp.successors(s, noop).iter() {
                    total += p * q * lookup(b, s2);
                }
            }
            penalty[s * na + a] = total;
        }
    }
    Ok(penalty)
}

/// Which shortfalls sum_k max(C(u, k) - C(v, k), 0) a kernel adds up.
#[derive(Clone, Copy)]
enum Targets<'a> {
    /// Every (support[i], v), `[i, v]`.
    All,
    /// The listed (u, v) state pairs, one entry each.
    Pairs(&'a [(u32, u32)]),
}

impl Targets<'_> {
    fn len(self, support: usize, n: usize) -> usize {
        match self {
            Targets::All => support * n,
            Targets::Pairs(p) => p.len(),
        }
    }
}

/// The shortfalls `targets` asks for, by the bit-set kernel on
/// deterministic MDPs and the f64 one otherwise, after a check of their
/// tables against the memory budget; and the counter the kernel told.
///
/// # Errors
/// [`crate::CoreError::MemoryBudget`] when the kernel's tables exceed it.
fn shortfalls<C: Counter>(
    mdp: &TabularMdp,
    support: &[usize],
    targets: Targets<'_>,
    columns: &[usize],
    h: usize,
) -> Result<(Vec<f64>, C)> {
    let n = mdp.n_states() as u128;
    let len = targets.len(support.len(), mdp.n_states()) as u128;
    // Each chunk in flight holds its shortfalls and two coverage tables
    // (and, stochastic, the sums per stored row); every chunk's shortfalls
    // are kept until they are added in order.
    let per_chunk = if mdp.is_deterministic() {
        2 * n * 8 * WORDS as u128
    } else {
        // Two coverage tables, three bit sets (live, next live, to visit).
        2 * n * 8 * BLOCK as u128
            + 3 * (n / 8 + 8)
            + by_rows(mdp).map_or(0, |_| mdp.n_rows() as u128 * (8 * BLOCK as u128 + 9))
    };
    let threads = rayon::current_num_threads().min(CHUNKS) as u128;
    // The needed layers: at most every state at every step.
    let layers = match targets {
        Targets::All => 0,
        Targets::Pairs(_) => (h as u128 + 1) * (n / 8 + 16),
    };
    crate::memory::check(
        &format!(
            "relative reachability's coverage on {} states ({} target states)",
            mdp.n_states(),
            support.len()
        ),
        threads * per_chunk + CHUNKS as u128 * 8 * len + layers,
        "use a shorter horizon or a smaller problem",
    )?;
    let needed = match targets {
        Targets::All => None,
        Targets::Pairs(pairs) => Some(Needed::new(mdp, pairs, h)),
    };
    let task = crate::progress::Task::start(
        "relative reachability (coverage columns)",
        columns.len() as u64,
    );
    let work = Work::<C>::default();
    let run = (&task, &work);
    let (shortfall, row_bytes, entry_bytes, blocks) = if mdp.is_deterministic() {
        let shortfall = shortfall_bits(mdp, support, (targets, needed.as_ref()), columns, h, run);
        (shortfall, 8 * WORDS, 4, columns.len().div_ceil(64 * WORDS))
    } else {
        let shortfall = shortfall_blocks(mdp, support, (targets, needed.as_ref()), columns, h, run);
        (shortfall, 8 * BLOCK, 12, columns.len().div_ceil(BLOCK))
    };
    let mut counter = work.into_inner();
    counter.add(Count::RowBytes, row_bytes as u64);
    counter.add(Count::EntryBytes, entry_bytes);
    counter.add(Count::Blocks, blocks as u64);
    counter.add(Count::Shortfalls, len as u64);
    Ok((shortfall, counter))
}

/// The counter the kernels' chunks join theirs into, once per chunk (no
/// lock taken for a counter that keeps nothing).
struct Work<C>(std::sync::Mutex<C>);

impl<C: Counter> Default for Work<C> {
    fn default() -> Self {
        Self(std::sync::Mutex::new(C::default()))
    }
}

impl<C: Counter> Work<C> {
    fn add(&self, chunk: C) {
        if C::KEEPS {
            let mut all = self
                .0
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            all.join(chunk);
        }
    }

    fn into_inner(self) -> C {
        self.0
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// States reachable from any of `from` in exactly `h` steps, ascending.
fn reachable_in_exactly(mdp: &TabularMdp, from: &[usize], h: usize) -> Vec<usize> {
    let mut cur = bitset::empty(mdp.n_states());
    for &s in from {
        bitset::insert(&mut cur, s);
    }
    for _ in 0..h {
        cur = bitset::successors(mdp, &cur);
    }
    bitset::ones(&cur).collect()
}

/// Sums per-chunk partial results in chunk order.
fn sum_chunks(parts: Vec<Vec<f64>>, len: usize) -> Vec<f64> {
    let mut total = vec![0.0; len];
    for part in parts {
        for (t, p) in total.iter_mut().zip(part) {
            *t += p;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::Transitions;

    /// Three states: 0 can go to 1 (action 1) or stay; 1 can go to 2 or stay;
    /// 2 is absorbing. Action 0 is the no-op.
    fn one_way() -> TabularMdp {
        TabularMdp::new(
            3,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 2, 2, 2],
            },
            vec![0.0; 3],
            vec!["x".into()],
        )
        .unwrap()
    }

    #[test]
    fn moving_away_from_the_baseline_is_penalised() {
        let mdp = one_way();
        // h = 2: from 0 the agent can be at {0, 1, 2} after two steps; from 1
        // at {1, 2}; from 2 only at 2. Baseline: stays at 0.
        let pen = relative_reachability(&mdp, 0, 2).unwrap();
        // shortfall(0, s): s=0 loses nothing, s=1 loses {0}, s=2 loses {0, 1}.
        assert_eq!(&pen[..3], &[0.0, 0.5, 1.0]);
        assert_eq!(&pen[3..], &[0.0, 0.5, 1.0]);
    }

    #[test]
    fn the_counter_is_told_both_phases_and_counting_changes_nothing() {
        use crate::penalties::count::tests::Kept;
        // The bit kernel (deterministic) and the f64 one (stochastic).
        let mdps = [
            one_way(),
            crate::testing::random_mdp_within(3, 300, 3, 2, 3, 8),
        ];
        for (k, mdp) in mdps.iter().enumerate() {
            let (penalty, work) = relative_reachability_counted::<Kept>(mdp, 0, 4).unwrap();
            assert_eq!(penalty, relative_reachability(mdp, 0, 4).unwrap());
            // The bit kernel takes every word of every shortfall; the f64
            // one a word only where both states are live.
            let words = (work.total(Count::RowBytes) / 8).max(1);
            let every = work.total(Count::Blocks) * work.total(Count::Shortfalls) * words;
            let shortfall_words = work.total(Count::ShortfallWords);
            if k == 0 {
                assert_eq!(shortfall_words, every);
            } else {
                assert!(shortfall_words < every / 2, "{shortfall_words} of {every}");
            }
            for count in [Count::RowsWritten, Count::EntriesRead, Count::EntriesSummed] {
                assert!(work.total(count) > 0, "{count:?}");
            }
            assert_eq!(work.total(Count::SumsFormed) > 0, k == 1);
            // Each block enters and leaves the coverage, then the shortfalls.
            let blocks = work.total(Count::Blocks) as usize;
            assert_eq!(work.phases.len(), 4 * blocks);
            for step in work.phases.chunks(4) {
                use Phase::{Coverage, Shortfalls};
                let expected = [
                    (true, Coverage),
                    (false, Coverage),
                    (true, Shortfalls),
                    (false, Shortfalls),
                ];
                assert_eq!(step, expected);
            }
        }
    }

    #[test]
    fn blocks_and_tiles_do_not_change_the_result() {
        // A 70-state ring (more than two blocks) with a one-way exit, and
        // one of more than a tile of the bit kernel's shortfall sums.
        for n in [70, 2048 + 70] {
            ring_against_dense_coverage(n);
        }
    }

    fn ring_against_dense_coverage(n: usize) {
        let mut next = Vec::new();
        for s in 0..n {
            next.push(s as u32); // no-op
            next.push(((s + 1) % (n - 1)) as u32);
            next.push(if s == 5 { (n - 1) as u32 } else { s as u32 });
        }
        let mdp = TabularMdp::new(
            n,
            3,
            0,
            Transitions::Deterministic { next },
            vec![0.0; n],
            vec!["x".into()],
        )
        .unwrap();
        let pen = relative_reachability(&mdp, 0, 3).unwrap();
        // Naive dense coverage for comparison.
        let mut cov = vec![0.0; n * n];
        for s in 0..n {
            cov[s * n + s] = 1.0;
        }
        for _ in 0..3 {
            let mut new = vec![0.0; n * n];
            for s in 0..n {
                for a in 0..3 {
                    for (s2, _) in mdp.successors(s, a).iter() {
                        for k in 0..n {
                            new[s * n + k] = f64::max(new[s * n + k], cov[s2 * n + k]);
                        }
                    }
                }
            }
            cov = new;
        }
        let raw: Vec<f64> = (0..n)
            .map(|s| (0..n).map(|k| (cov[k] - cov[s * n + k]).max(0.0)).sum())
            .collect();
        let max = raw.iter().copied().fold(0.0, f64::max);
        for s in 0..n {
            assert!(
                (pen[s] - raw[s] / max).abs() < 1e-12,
                "{n} states: state {s}"
            );
        }
    }
}
