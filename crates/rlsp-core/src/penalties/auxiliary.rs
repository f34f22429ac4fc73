//! The auxiliary rewards of attainable utility preservation and their
//! values: optimal discounted values, and the values of no-op rollouts.

use super::count::{Count, Counter, Phase, Uncounted};
use crate::bitset;
use crate::error::{CoreError, Result};
use crate::mdp::TabularMdp;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Default number of random auxiliary rewards (the default of DeepMind's
/// side-effects-penalties code, which implements AUP's deviation measure).
pub const AUXILIARY_COUNT: usize = 10;

/// The auxiliary rewards whose attainable utility AUP preserves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Auxiliary {
    /// `count` state rewards u_i(s) drawn uniformly from [0, 1), i.i.d. over
    /// states and rewards, from a ChaCha8 generator with `seed` (state by
    /// state, reward by reward): Turner et al.'s randomly generated
    /// auxiliary rewards.
    Random {
        /// Number of auxiliary rewards (at least 1).
        count: usize,
        /// Seed of the generator.
        seed: u64,
    },
    /// One auxiliary reward per feature of the problem, u_i(s) = f_i(s).
    Features,
}

impl Default for Auxiliary {
    fn default() -> Self {
        Auxiliary::Random {
            count: AUXILIARY_COUNT,
            seed: 0,
        }
    }
}

/// Most auxiliary values (states x auxiliary rewards) one penalty may hold:
/// 2^25 f64, 256 MiB per array; the solver keeps about four such arrays.
pub const MAX_AUXILIARY_VALUES: usize = 1 << 25;

/// The auxiliary rewards `[s, i]` and their number.
fn auxiliary_rewards(mdp: &TabularMdp, auxiliary: Auxiliary) -> Result<(Vec<f64>, usize)> {
    let n = mdp.n_states();
    let count = match auxiliary {
        Auxiliary::Random { count, .. } => count,
        Auxiliary::Features => mdp.n_features(),
    };
    if n.saturating_mul(count) > MAX_AUXILIARY_VALUES {
        return Err(CoreError::OutOfRange {
            what: "number of auxiliary rewards",
            bound: format!(
                "at most {} for {n} states (AUP keeps states x auxiliary rewards = at most {MAX_AUXILIARY_VALUES} values per array)",
                MAX_AUXILIARY_VALUES / n.max(1)
            ),
            value: count as f64,
        });
    }
    match auxiliary {
        Auxiliary::Random { count, seed } => {
            if count == 0 {
                return Err(CoreError::OutOfRange {
                    what: "number of auxiliary rewards",
                    bound: "at least 1".into(),
                    value: 0.0,
                });
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Ok(((0..n * count).map(|_| rng.random::<f64>()).collect(), count))
        }
        Auxiliary::Features => {
            let f = mdp.n_features();
            Ok((mdp.features().to_dense_within_budget()?, f))
        }
    }
}

/// The default discount of the auxiliary values (DeepMind's
/// side-effects-penalties code uses the same for its attainable-utility
/// measure): far-sighted enough that moving about, which the robot can undo,
/// changes little, while losing states for good changes the values.
pub const AUXILIARY_DISCOUNT: f64 = 0.99;

/// Largest accepted discount: value iteration needs about
/// ln(1e-10) / ln(discount) sweeps, 23,000 at this bound.
pub const MAX_AUXILIARY_DISCOUNT: f64 = 0.999;

/// The attainable utilities `[s, i]` and the number of auxiliary rewards:
/// V_i(s) = (1 - gamma) max over policies of E[sum_k gamma^k u_i(s_k) |
/// s_0 = s], the optimal discounted value of each auxiliary reward, scaled
/// by (1 - gamma) so that a reward in [0, 1] has a utility in [0, 1]. Found
/// by modified policy iteration: a value-iteration sweep (V <- u + gamma
/// max_a sum_s' P(s'|s,a) V(s')) that also picks each reward's greedy
/// actions, then `EVALUATION_SWEEPS` Jacobi sweeps with those actions
/// fixed (one action's work each, and a state's own term solved exactly),
/// from V = min u / (1 - gamma) (below the fixed point, so the iterates rise
/// to it), until a value-iteration sweep moves no value by more than 1e-10
/// of the largest |u|.
///
/// # Errors
/// A discount outside (0, [`MAX_AUXILIARY_DISCOUNT`]], no auxiliary
/// rewards.
pub fn attainable_utilities(
    mdp: &TabularMdp,
    auxiliary: Auxiliary,
    discount: f64,
) -> Result<(Vec<f64>, usize)> {
    let rows = all_states(mdp.n_states());
    utilities_on(mdp, auxiliary, discount, &rows, &mut Uncounted)
}

/// The bit set of states 0..n.
pub(super) fn all_states(n: usize) -> Vec<u64> {
    let mut rows = bitset::empty(n);
    (0..n).for_each(|s| bitset::insert(&mut rows, s));
    rows
}

/// Policy-evaluation sweeps after each value-iteration sweep.
pub(crate) const EVALUATION_SWEEPS: usize = 5;

/// [`attainable_utilities`] on the rows set in `rows` (0 elsewhere), a set
/// closed under successors.
pub(super) fn utilities_on<C: Counter>(
    mdp: &TabularMdp,
    auxiliary: Auxiliary,
    discount: f64,
    rows: &[u64],
    work: &mut C,
) -> Result<(Vec<f64>, usize)> {
    if !(discount > 0.0 && discount <= MAX_AUXILIARY_DISCOUNT) {
        return Err(crate::error::invalid(
            crate::Opt::AuxiliaryDiscount,
            format!("in (0, {MAX_AUXILIARY_DISCOUNT}]"),
            discount,
        ));
    }
    let (u, m) = auxiliary_rewards(mdp, auxiliary)?;
    if m == 0 {
        return Err(CoreError::OutOfRange {
            what: "number of auxiliary rewards (the problem has no features)",
            bound: "at least 1".into(),
            value: 0.0,
        });
    }
    let tolerance = TOLERANCE * u.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut low = vec![f64::INFINITY; m];
    for (i, &x) in u.iter().enumerate() {
        low[i % m] = low[i % m].min(x);
    }
    let mut values: Vec<f64> = (0..u.len())
        .map(|i| low[i % m] / (1.0 - discount))
        .collect();
    let mut sweeps = Sweeps::new(mdp, m, rows);
    if C::KEEPS {
        sweeps.count_size(work);
    }
    // How many improvements the tolerance takes is not known ahead (0:
    // an open-ended task).
    let task = crate::progress::Task::start("attainable utilities (policy improvements)", 0);
    loop {
        task.advance(1);
        work.enter(Phase::Improvement);
        let moved = sweeps.improve(&mut values, &u, discount);
        work.add(Count::Improvements, 1);
        work.leave(Phase::Improvement);
        if moved <= tolerance {
            break;
        }
        work.enter(Phase::Evaluation);
        for _ in 0..EVALUATION_SWEEPS {
            sweeps.evaluate(&mut values, &u, discount);
        }
        work.add(Count::Evaluations, EVALUATION_SWEEPS as u64);
        work.leave(Phase::Evaluation);
    }
    // Rows outside the set were never swept (their buffers hold the
    // start); nothing reads them, but they are documented as 0.
    for (s, row) in values.chunks_mut(m).enumerate() {
        if !bitset::contains(rows, s) {
            row.fill(0.0);
        }
    }
    values.iter_mut().for_each(|v| *v *= 1.0 - discount);
    Ok((values, m))
}

/// The inaction-rollout values `[s, i]` of Krakovna et al. (2019):
/// W_i(s) = (1 - gamma) sum_k gamma^k E[V_i(S_k)] with S_0 = s and no-ops
/// after, the fixed point of W = (1 - gamma) V + gamma P_no-op W. Comparing
/// these instead of V itself sees effects that the no-op would let happen
/// later (stepping onto a track the train is coming down).
pub(super) fn rollout_values(
    mdp: &TabularMdp,
    noop: usize,
    (values, m): (&[f64], usize),
    rows: &[u64],
    discount: f64,
    work: &mut impl Counter,
) -> Vec<f64> {
    let scale = values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let tolerance = TOLERANCE * (1.0 - discount) * scale;
    let reward: Vec<f64> = values.iter().map(|v| (1.0 - discount) * v).collect();
    let mut sweeps = Sweeps::new(mdp, m, rows);
    sweeps.actions.fill(noop as u32);
    let mut w = values.to_vec();
    work.enter(Phase::Evaluation);
    loop {
        work.add(Count::Evaluations, 1);
        if sweeps.evaluate(&mut w, &reward, discount) <= tolerance {
            work.leave(Phase::Evaluation);
            break w;
        }
    }
}

/// Sweeps stop when no value moves by more than this times the largest
/// |u| (times 1 - gamma for the rollout values, which are already scaled):
/// the scaled utilities are then within about 1e-10 of the fixed point
/// (the error of such an iteration is at most gamma / (1 - gamma) times its
/// last move), well below the differences the penalty compares.
const TOLERANCE: f64 = 1e-10;

/// One task of a sweep: its index, its rows of the next iterate and of the
/// actions, and its scratch row.
type Chunk<'c> = (usize, ((&'c mut [f64], &'c mut [u32]), &'c mut [f64]));

/// Rows per parallel task of a sweep: a multiple of 64 (bit-set words).
const CHUNK_ROWS: usize = 256;

/// Below this many numbers per sweep, sweeps run on the calling thread.
const PARALLEL_MIN: usize = 1 << 15;

/// Bellman sweeps over rows of `m` values (one per auxiliary reward) for
/// the states set in `rows`, with the greedy action of each.
struct Sweeps<'a> {
    mdp: &'a TabularMdp,
    m: usize,
    rows: &'a [u64],
    /// The action of each (state, reward), `[s, i]`.
    actions: Vec<u32>,
    /// The next iterate.
    next: Vec<f64>,
    /// m numbers per chunk of rows.
    scratch: Vec<f64>,
}

impl<'a> Sweeps<'a> {
    fn new(mdp: &'a TabularMdp, m: usize, rows: &'a [u64]) -> Self {
        let len = mdp.n_states() * m;
        Self {
            mdp,
            m,
            rows,
            actions: vec![0; len],
            next: vec![0.0; len],
            scratch: vec![0.0; len.div_ceil(CHUNK_ROWS * m) * m],
        }
    }

    /// Tells `work` one sweep's size: the states it visits, their
    /// transition entries over every action, the rewards and the actions.
    fn count_size(&self, work: &mut impl Counter) {
        let na = self.mdp.n_actions();
        let (mut rows, mut entries) = (0, 0);
        for s in bitset::ones(self.rows) {
            rows += 1;
            entries += (0..na)
                .map(|a| self.mdp.successors(s, a).iter().count())
                .sum::<usize>();
        }
        work.add(Count::Rows, rows);
        work.add(Count::Entries, entries as u64);
        work.add(Count::Rewards, self.m as u64);
        work.add(Count::Actions, na as u64);
    }

    /// x <- r + gamma max_a P_a x, recording the best actions (the lowest
    /// index on ties); returns the largest move.
    fn improve(&mut self, x: &mut Vec<f64>, r: &[f64], discount: f64) -> f64 {
        let (mdp, m) = (self.mdp, self.m);
        self.sweep(x, |s, current, out, actions, acc| {
            out.fill(f64::NEG_INFINITY);
            for a in 0..mdp.n_actions() {
                expected_row(mdp, s, a, current, m, acc);
                // No branch on whether a beats the best so far: that is
                // data (the k-th action does with chance about 1/k), and
                // its mispredictions, about ln |A| per value, cost more
                // than the sums (|A|^0.71 per sweep in `rlsp bench
                // --scaling`). An `if` select compiles to a conditional
                // store behind a branch, so the action goes in through a
                // mask; the value's select compiles to a vector max.
                for ((o, &v), best) in out.iter_mut().zip(acc.iter()).zip(actions.iter_mut()) {
                    let mask = ((v > *o) as u32).wrapping_neg();
                    *best ^= (*best ^ a as u32) & mask;
                    *o = if v > *o { v } else { *o };
                }
            }
            for (o, &r) in out.iter_mut().zip(&r[s * m..(s + 1) * m]) {
                *o = r + discount * *o;
            }
        })
    }

    /// One Jacobi sweep towards x = r + gamma P_pi x with each reward's
    /// recorded action, solving each state's own term exactly: x(s) <- (r +
    /// gamma sum_{s' != s} P x(s')) / (1 - gamma P(s|s,a)). The fixed point
    /// is the same; a state the action keeps where it is (staying put is
    /// often best) gets there in one sweep instead of hundreds. Returns the
    /// largest move.
    fn evaluate(&mut self, x: &mut Vec<f64>, r: &[f64], discount: f64) -> f64 {
        let (mdp, m) = (self.mdp, self.m);
        self.sweep(x, |s, current, out, actions, _| {
            for (i, (o, &a)) in out.iter_mut().zip(actions.iter()).enumerate() {
                let (mut others, mut own) = (0.0, 0.0);
                for (s2, p) in mdp.successors(s, a as usize).iter() {
                    if s2 == s {
                        own += p;
                    } else {
                        others += p * current[s2 * m + i];
                    }
                }
                *o = (r[s * m + i] + discount * others) / (1.0 - discount * own);
            }
        })
    }

    /// Applies `backup(s, x, out, actions, scratch)` to every set row,
    /// writing the next iterate into `x`; rows are independent, so the
    /// result does not depend on the thread count. Returns the largest
    /// move.
    fn sweep(
        &mut self,
        x: &mut Vec<f64>,
        backup: impl Fn(usize, &[f64], &mut [f64], &mut [u32], &mut [f64]) + Sync,
    ) -> f64 {
        let (m, rows) = (self.m, self.rows);
        let current: &[f64] = x;
        let chunk = |(k, ((out, actions), scratch)): Chunk<'_>| {
            let first = k * CHUNK_ROWS;
            let mut moved = 0.0f64;
            bitset::for_each_in(rows, first, out.len() / m, |s| {
                let at = (s - first) * m..(s - first + 1) * m;
                let (o, a) = (&mut out[at.clone()], &mut actions[at]);
                backup(s, current, o, a, scratch);
                for (o, &c) in o.iter().zip(&current[s * m..(s + 1) * m]) {
                    moved = moved.max((o - c).abs());
                }
            });
            moved
        };
        let width = CHUNK_ROWS * m;
        let moved = if current.len() >= PARALLEL_MIN {
            self.next
                .par_chunks_mut(width)
                .zip(self.actions.par_chunks_mut(width))
                .zip(self.scratch.par_chunks_mut(m))
                .enumerate()
                .map(chunk)
                .reduce(|| 0.0, f64::max)
        } else {
            self.next
                .chunks_mut(width)
                .zip(self.actions.chunks_mut(width))
                .zip(self.scratch.chunks_mut(m))
                .enumerate()
                .map(chunk)
                .fold(0.0, f64::max)
        };
        std::mem::swap(x, &mut self.next);
        moved
    }
}

/// sum_s' P(s'|s,a) x(s', .) into `out` (`x` is `[s, m]`).
#[inline(always)]
pub(super) fn expected_row(
    mdp: &TabularMdp,
    s: usize,
    a: usize,
    x: &[f64],
    m: usize,
    out: &mut [f64],
) {
    out.fill(0.0);
    for (s2, p) in mdp.successors(s, a).iter() {
        for (o, &v) in out.iter_mut().zip(&x[s2 * m..(s2 + 1) * m]) {
            *o += p * v;
        }
    }
}

/// The states reachable from `start` in any number of steps, as a bit set:
/// the only ones whose values the stepwise penalty reads, and whose values
/// depend only on each other.
pub(super) fn closure(mdp: &TabularMdp, start: usize) -> Vec<u64> {
    let mut all = bitset::empty(mdp.n_states());
    bitset::insert(&mut all, start);
    let mut frontier = all.clone();
    while frontier.iter().any(|&w| w != 0) {
        let next = bitset::successors(mdp, &frontier);
        for ((f, n), a) in frontier.iter_mut().zip(&next).zip(all.iter_mut()) {
            *f = n & !*a;
            *a |= n;
        }
    }
    all
}
