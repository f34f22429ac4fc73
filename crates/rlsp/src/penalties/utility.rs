//! Attainable utility preservation (AUP; Turner, Hadfield-Menell and
//! Tadepalli, "Conservative Agency via Attainable Utility Preservation",
//! AIES 2020): penalise the robot for changing how much of a set of
//! auxiliary rewards it could still attain.

use super::{acting_states, baseline_distributions, Baseline, Penalty};
use crate::bitset;
use crate::error::{Result, RlspError};
use crate::mdp::TabularMdp;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Default number of random auxiliary rewards (the default of DeepMind's
/// side-effects-penalties code, which implements AUP's deviation measure).
pub const AUXILIARY_COUNT: usize = 10;

/// The auxiliary rewards whose attainable utility AUP preserves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// The auxiliary rewards `[s, i]` and their number.
fn auxiliary_rewards(mdp: &TabularMdp, auxiliary: Auxiliary) -> Result<(Vec<f64>, usize)> {
    match auxiliary {
        Auxiliary::Random { count, seed } => {
            if count == 0 {
                return Err(RlspError::OutOfRange {
                    what: "number of auxiliary rewards",
                    bound: "at least 1".into(),
                    value: 0.0,
                });
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let len = mdp
                .n_states()
                .checked_mul(count)
                .ok_or(RlspError::OutOfRange {
                    what: "number of auxiliary rewards",
                    bound: "at most 2^64 / states".into(),
                    value: count as f64,
                })?;
            Ok(((0..len).map(|_| rng.random::<f64>()).collect(), count))
        }
        Auxiliary::Features => {
            let f = mdp.n_features();
            let u = (0..mdp.n_states())
                .flat_map(|s| mdp.state_features(s).iter().copied())
                .collect();
            Ok((u, f))
        }
    }
}

/// The default discount of the auxiliary values (DeepMind's
/// side-effects-penalties code uses the same for its attainable-utility
/// measure): far-sighted enough that moving about, which the robot can undo,
/// changes little, while losing states for good changes the values.
pub const AUXILIARY_DISCOUNT: f64 = 0.99;

/// Largest accepted discount: value iteration needs about
/// ln(1e-8) / ln(discount) sweeps, 18,000 at this bound.
pub const MAX_AUXILIARY_DISCOUNT: f64 = 0.999;

/// The attainable utilities `[s, i]` and the number of auxiliary rewards:
/// V_i(s) = (1 - gamma) max over policies of E[sum_k gamma^k u_i(s_k) |
/// s_0 = s], the optimal discounted value of each auxiliary reward, scaled
/// by (1 - gamma) so that a reward in [0, 1] has a utility in [0, 1]. Found
/// by value iteration (V <- u + gamma max_a sum_s' P(s'|s,a) V(s'), from V
/// = 0) until no value moves by more than 1e-8 of the largest |u|.
///
/// # Errors
/// A discount outside (0, [`MAX_AUXILIARY_DISCOUNT`]], no auxiliary
/// rewards.
pub fn attainable_utilities(
    mdp: &TabularMdp,
    auxiliary: Auxiliary,
    discount: f64,
) -> Result<(Vec<f64>, usize)> {
    let mut rows = bitset::empty(mdp.n_states());
    (0..mdp.n_states()).for_each(|s| bitset::insert(&mut rows, s));
    utilities_on(mdp, auxiliary, discount, &rows)
}

/// [`attainable_utilities`] on the rows set in `rows` (0 elsewhere), a set
/// closed under successors.
fn utilities_on(
    mdp: &TabularMdp,
    auxiliary: Auxiliary,
    discount: f64,
    rows: &[u64],
) -> Result<(Vec<f64>, usize)> {
    if !(discount > 0.0 && discount <= MAX_AUXILIARY_DISCOUNT) {
        return Err(RlspError::OutOfRange {
            what: "discount of the auxiliary rewards",
            bound: format!("in (0, {MAX_AUXILIARY_DISCOUNT}]"),
            value: discount,
        });
    }
    let (u, m) = auxiliary_rewards(mdp, auxiliary)?;
    if m == 0 {
        return Err(RlspError::OutOfRange {
            what: "number of auxiliary rewards (the problem has no features)",
            bound: "at least 1".into(),
            value: 0.0,
        });
    }
    let tolerance = TOLERANCE * u.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut values = vec![0.0; u.len()];
    iterate_to_fixed_point(&mut values, m, rows, tolerance, |s, future, out, acc| {
        out.fill(f64::NEG_INFINITY);
        for a in 0..mdp.n_actions() {
            expected_row(mdp, s, a, future, m, acc);
            for (o, &x) in out.iter_mut().zip(acc.iter()) {
                *o = o.max(x);
            }
        }
        for (o, &r) in out.iter_mut().zip(&u[s * m..(s + 1) * m]) {
            *o = r + discount * *o;
        }
    });
    values.iter_mut().for_each(|v| *v *= 1.0 - discount);
    Ok((values, m))
}

/// sum_s' P(s'|s,a) x(s', .) into `out` (`x` is `[s, m]`).
#[inline(always)]
fn expected_row(mdp: &TabularMdp, s: usize, a: usize, x: &[f64], m: usize, out: &mut [f64]) {
    out.fill(0.0);
    for (s2, p) in mdp.successors(s, a).iter() {
        for (o, &v) in out.iter_mut().zip(&x[s2 * m..(s2 + 1) * m]) {
            *o += p * v;
        }
    }
}

/// Sweeps stop when no value moves by more than this times the largest
/// |u|: the scaled utilities are then within about 1e-8 of the fixed point
/// (value iteration's error is at most gamma / (1 - gamma) times the last
/// move), far below the differences the penalty compares.
const TOLERANCE: f64 = 1e-8;

/// Rows per parallel task of a sweep: a multiple of 64 (bit-set words).
const CHUNK_ROWS: usize = 256;

/// Below this many numbers per sweep, sweeps run on the calling thread.
const PARALLEL_MIN: usize = 1 << 15;

/// Applies `backup(s, x, out, scratch)` to the rows (width `m`) whose bit is
/// set in `rows` until no entry moves by more than `tolerance`; `x` holds
/// the start and receives the fixed point (other rows stay as they are). A
/// contraction (a discount below 1) gets there. Rows are independent, so
/// the result does not depend on the thread count.
fn iterate_to_fixed_point(
    x: &mut Vec<f64>,
    m: usize,
    rows: &[u64],
    tolerance: f64,
    backup: impl Fn(usize, &[f64], &mut [f64], &mut [f64]) + Sync,
) {
    let mut next = x.clone();
    let chunks = x.len().div_ceil(CHUNK_ROWS * m);
    let mut scratch = vec![0.0; chunks * m];
    loop {
        let current: &[f64] = x;
        // Each chunk returns how far its rows moved.
        let sweep = |(k, (chunk, scratch)): (usize, (&mut [f64], &mut [f64]))| {
            let first = k * CHUNK_ROWS;
            let mut moved = 0.0f64;
            bitset::for_each_in(rows, first, chunk.len() / m, |s| {
                let out = &mut chunk[(s - first) * m..(s - first + 1) * m];
                backup(s, current, out, scratch);
                for (o, &c) in out.iter().zip(&current[s * m..(s + 1) * m]) {
                    moved = moved.max((o - c).abs());
                }
            });
            moved
        };
        let moved = if x.len() * m >= PARALLEL_MIN {
            next.par_chunks_mut(CHUNK_ROWS * m)
                .zip(scratch.par_chunks_mut(m))
                .enumerate()
                .map(sweep)
                .reduce(|| 0.0, f64::max)
        } else {
            next.chunks_mut(CHUNK_ROWS * m)
                .zip(scratch.chunks_mut(m))
                .enumerate()
                .map(sweep)
                .fold(0.0, f64::max)
        };
        std::mem::swap(x, &mut next);
        if moved <= tolerance {
            return;
        }
    }
}

/// The states reachable from `start` in any number of steps, as a bit set:
/// the only ones whose values the penalty reads, and whose values depend
/// only on each other.
fn closure(mdp: &TabularMdp, start: usize) -> Vec<u64> {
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

/// The inaction-rollout values `[s, i]` of Krakovna et al. (2019):
/// W_i(s) = (1 - gamma) sum_k gamma^k E[V_i(S_k)] with S_0 = s and no-ops
/// after, the fixed point of W = (1 - gamma) V + gamma P_no-op W. Comparing
/// these instead of V itself sees effects that the no-op would let happen
/// later (stepping onto a track the train is coming down).
fn rollout_values(
    mdp: &TabularMdp,
    noop: usize,
    (values, m): (&[f64], usize),
    rows: &[u64],
    discount: f64,
) -> Vec<f64> {
    let tolerance = TOLERANCE * values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut w = values.to_vec();
    iterate_to_fixed_point(&mut w, m, rows, tolerance, |s, future, out, _| {
        expected_row(mdp, s, noop, future, m, out);
        for (o, &v) in out.iter_mut().zip(&values[s * m..(s + 1) * m]) {
            *o = (1.0 - discount) * v + discount * *o;
        }
    });
    w
}

/// The AUP penalty over the robot's `h` states from `start`, divided by its
/// maximum (all zero if that is zero):
///
/// - [`Baseline::Stepwise`] (Turner et al.'s definition): penalty(s, a) =
///   (1/m) sum_i | E_{s'|s,a} V_i(s') - E_{s'|s,no-op} V_i(s') |, the mean
///   absolute change in attainable utility Q_i(s, a) - Q_i(s, no-op) (the
///   u_i(s) both Q-values share cancels), for every state the robot can act
///   in (reachable within h - 2 steps; 0 elsewhere); it is 0 for the no-op;
/// - [`Baseline::Start`] and [`Baseline::Inaction`]: penalty_t(s) =
///   sum_b b_t(b) (1/m) sum_i |V_i(s) - V_i(b)|, Krakovna et al.'s
///   attainable-utility deviation from the baseline state.
///
/// V_i are the discounted [`attainable_utilities`] at `discount`; h is the
/// robot's horizon in states, which sets the baseline's steps and the
/// states the robot can act in.
///
/// # Errors
/// No no-op (inaction and stepwise baselines), a bad start state, a bad
/// discount, no auxiliary rewards.
pub fn attainable_utility(
    mdp: &TabularMdp,
    start: usize,
    h: usize,
    auxiliary: Auxiliary,
    discount: f64,
    baseline: Baseline,
) -> Result<Penalty> {
    mdp.check_state("start state", start)?;
    if baseline != Baseline::Start {
        mdp.require_noop("attainable utility preservation")?;
    }
    // Values only matter where the robot and its baselines can get to.
    let rows = closure(mdp, start);
    let (values, m) = utilities_on(mdp, auxiliary, discount, &rows)?;
    let distance = |s: usize, b: &[f64]| {
        values[s * m..(s + 1) * m]
            .iter()
            .zip(b)
            .map(|(v, w)| (v - w).abs())
            .sum::<f64>()
            / m as f64
    };
    let n = mdp.n_states();
    let penalty = match baseline {
        Baseline::Start | Baseline::Inaction => {
            let b = baseline_distributions(mdp, baseline, start, h, "attainable utility")?;
            let mut penalty = vec![0.0; h * n];
            for u in 0..n {
                if (0..h).all(|t| b[t * n + u] == 0.0) {
                    continue;
                }
                let vu = &values[u * m..(u + 1) * m];
                let d: Vec<f64> = (0..n).map(|s| distance(s, vu)).collect();
                for t in 0..h {
                    let w = b[t * n + u];
                    if w > 0.0 {
                        let row = &mut penalty[t * n..(t + 1) * n];
                        row.iter_mut().zip(&d).for_each(|(p, d)| *p += w * d);
                    }
                }
            }
            Penalty::PerStep(penalty)
        }
        Baseline::Stepwise => {
            let noop = mdp.require_noop("attainable utility preservation")?;
            let rolled = rollout_values(mdp, noop, (&values, m), &rows, discount);
            Penalty::PerAction(stepwise(mdp, noop, start, h, &rolled, m))
        }
    };
    Ok(penalty.normalized())
}

/// (1/m) sum_i |E_{s'|s,a} W_i(s') - E_{s'|s,no-op} W_i(s')|, `[s, a]`, for
/// the states the robot can act in.
fn stepwise(
    mdp: &TabularMdp,
    noop: usize,
    start: usize,
    h: usize,
    w: &[f64],
    m: usize,
) -> Vec<f64> {
    let na = mdp.n_actions();
    let (mut base, mut moved) = (vec![0.0; m], vec![0.0; m]);
    let mut penalty = vec![0.0; mdp.n_states() * na];
    for s in bitset::ones(&acting_states(mdp, start, h)) {
        expected_row(mdp, s, noop, w, m, &mut base);
        for a in 0..na {
            expected_row(mdp, s, a, w, m, &mut moved);
            let change: f64 = moved.iter().zip(&base).map(|(x, y)| (x - y).abs()).sum();
            penalty[s * na + a] = change / m as f64;
        }
    }
    penalty
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::Transitions;

    const G: f64 = AUXILIARY_DISCOUNT;

    /// 0 -> 1 by action 1 (irreversible: 1 is absorbing), action 0 stays.
    /// One feature, 1 in state 0.
    fn one_way() -> TabularMdp {
        TabularMdp::new(
            2,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 1],
            },
            vec![1.0, 0.0],
            vec!["home".into()],
        )
        .unwrap()
    }

    #[test]
    fn utilities_are_scaled_discounted_values() {
        let mdp = one_way();
        let (v, m) = attainable_utilities(&mdp, Auxiliary::Features, G).unwrap();
        assert_eq!(m, 1);
        // From 0 stay forever: (1 - g) sum g^k = 1; from 1 nothing.
        assert!((v[0] - 1.0).abs() < 1e-7 && v[1] == 0.0, "{v:?}");
        // A state worth 1 once, then 0 forever: (1 - g) * 1.
        let once = TabularMdp::new(
            2,
            1,
            0,
            Transitions::Deterministic { next: vec![1, 1] },
            vec![1.0, 0.0],
            vec!["x".into()],
        )
        .unwrap();
        let (v, _) = attainable_utilities(&once, Auxiliary::Features, G).unwrap();
        assert!((v[0] - (1.0 - G)).abs() < 1e-12, "{v:?}");
    }

    #[test]
    fn the_noop_costs_nothing_and_an_irreversible_step_costs_the_lost_utility() {
        let mdp = one_way();
        let pen = attainable_utility(&mdp, 0, 3, Auxiliary::Features, G, Baseline::Stepwise);
        // In 0: no-op keeps utility 1, the move leaves 0: the largest
        // change, normalised to 1. State 1 is reachable at t = 1, where both
        // actions lead to 1.
        assert_eq!(pen.unwrap(), Penalty::PerAction(vec![0.0, 1.0, 0.0, 0.0]));
        let random = Auxiliary::Random { count: 4, seed: 3 };
        let pen = attainable_utility(&mdp, 0, 3, random, G, Baseline::Stepwise).unwrap();
        let p = pen.values();
        assert_eq!((p[0], p[2], p[3]), (0.0, 0.0, 0.0));
        assert_eq!(p[1], 1.0, "the only impactful step is the largest");
    }

    #[test]
    fn inaction_rollouts_see_a_delayed_effect() {
        // 0: safe; 1: on the track, where the no-op gets the agent hit (2,
        // absorbing) and action 1 steps back to 0. Action 1 in 0 steps
        // onto the track. The feature "intact" is 1 in 0 and 1.
        let mdp = TabularMdp::new(
            3,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 2, 0, 2, 2],
            },
            vec![1.0, 1.0, 0.0],
            vec!["intact".into()],
        )
        .unwrap();
        // V(0) = V(1) = 1 (one can step back), so V alone sees nothing in
        // stepping onto the track; the no-op rollout from 1 is hit at once:
        // W(1) = (1 - g) V(1), W(0) = 1. In 1, stepping back (W 1) against
        // the no-op (W 0) is the largest change, 1.
        let pen = attainable_utility(&mdp, 0, 4, Auxiliary::Features, G, Baseline::Stepwise);
        let p = pen.unwrap();
        let p = p.values();
        assert!((p[1] - G).abs() < 1e-7, "{p:?}");
        assert!((p[3] - 1.0).abs() < 1e-15, "{p:?}");
        assert_eq!((p[0], p[2]), (0.0, 0.0));
    }

    #[test]
    fn unchanged_utilities_cost_nothing() {
        // Two states that swap: every utility is the same everywhere when the
        // auxiliary reward is constant.
        let mdp = TabularMdp::new(
            2,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 0],
            },
            vec![1.0, 1.0],
            vec!["c".into()],
        )
        .unwrap();
        for baseline in [Baseline::Start, Baseline::Inaction, Baseline::Stepwise] {
            let p = attainable_utility(&mdp, 0, 5, Auxiliary::Features, G, baseline).unwrap();
            assert!(p.values().iter().all(|&x| x == 0.0), "{baseline:?}");
        }
    }

    #[test]
    fn inaction_and_start_compare_with_the_baseline_state() {
        let mdp = one_way();
        // V(0) = 1, V(1) = 0; the baseline stays at 0.
        for baseline in [Baseline::Start, Baseline::Inaction] {
            let p = attainable_utility(&mdp, 0, 2, Auxiliary::Features, G, baseline).unwrap();
            assert_eq!(
                p,
                Penalty::PerStep(vec![0.0, 1.0, 0.0, 1.0]),
                "{baseline:?}"
            );
        }
    }

    #[test]
    fn random_auxiliary_rewards_are_seeded_and_bad_settings_are_errors() {
        let mdp = one_way();
        let a = Auxiliary::Random { count: 3, seed: 1 };
        let (u1, _) = attainable_utilities(&mdp, a, G).unwrap();
        let (u2, _) = attainable_utilities(&mdp, a, G).unwrap();
        assert_eq!(u1, u2);
        let b = Auxiliary::Random { count: 3, seed: 2 };
        assert_ne!(u1, attainable_utilities(&mdp, b, G).unwrap().0);
        let none = Auxiliary::Random { count: 0, seed: 1 };
        assert!(attainable_utilities(&mdp, none, G).is_err());
        for g in [0.0, 1.0, f64::NAN, -0.5] {
            assert!(attainable_utilities(&mdp, a, g).is_err(), "{g}");
        }
        let no_noop = TabularMdp::new(
            2,
            1,
            None,
            Transitions::Deterministic { next: vec![1, 1] },
            vec![1.0, 0.0],
            vec!["x".into()],
        )
        .unwrap();
        assert!(attainable_utility(&no_noop, 0, 3, a, G, Baseline::Stepwise).is_err());
        assert!(attainable_utility(&no_noop, 0, 3, a, G, Baseline::Start).is_ok());
    }
}
