//! Attainable utility preservation (AUP; Turner, Hadfield-Menell and
//! Tadepalli, "Conservative Agency via Attainable Utility Preservation",
//! AIES 2020): penalise the robot for changing how much of a set of
//! auxiliary rewards it could still attain.

use super::auxiliary::{all_states, closure, expected_row, rollout_values, utilities_on};
use super::count::{Counter, Uncounted};
use super::{acting_states, baseline_distributions, Auxiliary, Baseline, Penalty};
use crate::bitset;
use crate::error::Result;
use crate::mdp::TabularMdp;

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
/// V_i are the discounted [`super::attainable_utilities`] at `discount`; h is the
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
    Ok(attainable_utility_counted::<Uncounted>(mdp, start, h, auxiliary, discount, baseline)?.0)
}

/// [`attainable_utility`], its sweeps telling `C` what they did (their
/// size, how many of each kind, each phase entered and left), for a cost
/// model: their number is set by the discount and the tolerance as the
/// values converge, not by the problem's size. The same penalty, bit for
/// bit.
///
/// # Errors
/// As [`attainable_utility`].
pub fn attainable_utility_counted<C: Counter>(
    mdp: &TabularMdp,
    start: usize,
    h: usize,
    auxiliary: Auxiliary,
    discount: f64,
    baseline: Baseline,
) -> Result<(Penalty, C)> {
    mdp.check_state("start state", start)?;
    if baseline != Baseline::Start {
        mdp.require_noop("attainable utility preservation")?;
    }
    // The stepwise penalty reads values only where the robot can get to;
    // the per-step ones are defined (and normalised) over every state, as
    // relative reachability is.
    let rows = match baseline {
        Baseline::Stepwise => closure(mdp, start),
        Baseline::Start | Baseline::Inaction => all_states(mdp.n_states()),
    };
    let mut work = C::default();
    let (values, m) = utilities_on(mdp, auxiliary, discount, &rows, &mut work)?;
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
            let rolled = rollout_values(mdp, noop, (&values, m), &rows, discount, &mut work);
            Penalty::PerAction(stepwise(mdp, noop, start, h, &rolled, m))
        }
    };
    Ok((penalty.normalized(), work))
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
    use super::super::auxiliary::EVALUATION_SWEEPS;
    use super::super::count::{tests::Kept, Count, Phase};
    use super::super::{attainable_utilities, AUXILIARY_DISCOUNT};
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

    #[test]
    fn the_counter_is_told_the_sweeps_the_states_and_their_entries() {
        let mdp = crate::testing::random_mdp_within(7, 200, 3, 2, 3, 8);
        for baseline in [Baseline::Stepwise, Baseline::Inaction, Baseline::Start] {
            let a = Auxiliary::default();
            let (penalty, work) =
                attainable_utility_counted::<Kept>(&mdp, 50, 6, a, G, baseline).unwrap();
            // Counting changes nothing.
            assert_eq!(
                penalty,
                attainable_utility(&mdp, 50, 6, a, G, baseline).unwrap()
            );
            let rows = match baseline {
                Baseline::Stepwise => closure(&mdp, 50),
                _ => all_states(mdp.n_states()),
            };
            let states: Vec<usize> = bitset::ones(&rows).collect();
            let entries: usize = states
                .iter()
                .map(|&s| {
                    (0..3)
                        .map(|a| mdp.successors(s, a).iter().count())
                        .sum::<usize>()
                })
                .sum();
            assert_eq!(work.total(Count::Rows), states.len() as u64);
            assert_eq!(work.total(Count::Entries), entries as u64);
            assert_eq!(
                (work.total(Count::Rewards), work.total(Count::Actions)),
                (10, 3)
            );
            // Value iteration stops on an improvement, after five
            // evaluations per earlier one; the stepwise rollouts add theirs.
            let improvements = work.total(Count::Improvements);
            assert!(improvements >= 2);
            let evaluations = work.total(Count::Evaluations);
            let rollouts = evaluations - EVALUATION_SWEEPS as u64 * (improvements - 1);
            assert_eq!(rollouts > 0, baseline == Baseline::Stepwise);
            // Every phase entered is left before the next is entered.
            for pair in work.phases.chunks(2) {
                assert!(
                    pair[0].0 && !pair[1].0 && pair[0].1 == pair[1].1,
                    "{:?}",
                    work.phases
                );
            }
            let entered = |p| work.phases.iter().filter(|&&e| e == (true, p)).count() as u64;
            assert_eq!(entered(Phase::Improvement), improvements);
            let rolled = u64::from(baseline == Baseline::Stepwise);
            assert_eq!(entered(Phase::Evaluation), improvements - 1 + rolled);
        }
    }
}
