//! Side-effect penalties of the impact baselines (docs/model.md section 5): a
//! deviation measure between the state the robot is in and a baseline state,
//! times a weight.
//!
//! - [`feature_deviation`]: || f(s) - f(s_0) ||_2 against the start state.
//! - [`relative_reachability`]: undiscounted relative reachability
//!   (Krakovna et al. 2018) against the inaction (no-op) rollout from s_0,
//!   the paper's; [`relative_reachability_with`] takes any [`Baseline`].
//! - [`attainable_utility`]: attainable utility preservation (AUP; Turner,
//!   Hadfield-Menell and Tadepalli 2020), the mean absolute change in the
//!   utility attainable for a set of [`Auxiliary`] rewards.
//!
//! The last two compare against a [`Baseline`] (Krakovna et al. 2019,
//! "Penalizing side effects using stepwise relative reachability"): the
//! start state, the no-op rollout from it, or, at every step, the state the
//! no-op would have led to. The first two give a penalty per step and state
//! ([`Penalty::PerStep`]); the stepwise one depends on the robot's own
//! previous state and so charges each action ([`Penalty::PerAction`]).

use crate::bitset;
use crate::error::Result;
use crate::mdp::TabularMdp;

mod auxiliary;
pub mod count;
mod reachability;
mod utility;

pub use auxiliary::{
    attainable_utilities, Auxiliary, AUXILIARY_COUNT, AUXILIARY_DISCOUNT, MAX_AUXILIARY_DISCOUNT,
    MAX_AUXILIARY_VALUES,
};
pub use reachability::{
    relative_reachability, relative_reachability_counted, relative_reachability_with,
};
pub use utility::{attainable_utility, attainable_utility_counted};

/// What a penalty compares the robot's state with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Baseline {
    /// s_0 itself, at every step.
    Start,
    /// b_t: the state distribution after t no-ops from s_0 (the paper's for
    /// relative reachability).
    #[default]
    Inaction,
    /// At every step, the state(s) one no-op from the robot's previous
    /// state: the penalty of action a in s compares where a leads with
    /// where the no-op leads (AUP's Q(s, a) against Q(s, no-op)).
    Stepwise,
}

impl Baseline {
    /// The name used by the command line and the Python package.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Start => "start",
            Baseline::Inaction => "inaction",
            Baseline::Stepwise => "stepwise",
        }
    }
}

/// A penalty in the form the robot's planner adds it to the reward.
#[derive(Clone, Debug, PartialEq)]
pub enum Penalty {
    /// penalty_t(s), `[t, s]` for `t = 0..h`: charged for being in s at
    /// step t (the start and inaction baselines).
    PerStep(Vec<f64>),
    /// penalty(s, a), `[s, a]`: charged for taking a in s at any step (the
    /// stepwise baseline).
    PerAction(Vec<f64>),
}

impl Penalty {
    /// The numbers, whichever the layout.
    #[cfg(test)]
    pub(crate) fn values(&self) -> &[f64] {
        match self {
            Penalty::PerStep(p) | Penalty::PerAction(p) => p,
        }
    }

    /// Divides every entry by the largest (leaves all-zero penalties at 0),
    /// so that a weight w is the cost of the most penalised step.
    fn normalized(mut self) -> Self {
        let p = match &mut self {
            Penalty::PerStep(p) | Penalty::PerAction(p) => p,
        };
        normalize(p);
        self
    }
}

/// Divides by the largest entry, if it is positive.
fn normalize(p: &mut [f64]) {
    let max = p.iter().copied().fold(0.0, f64::max);
    if max > 0.0 {
        p.iter_mut().for_each(|x| *x /= max);
    }
}

/// || f(s) - f(s_ref) ||_2 for every state.
pub fn feature_deviation(mdp: &TabularMdp, reference: usize) -> Vec<f64> {
    let features = mdp.features();
    (0..mdp.n_states())
        .map(|s| features.squared_distance(s, reference).sqrt())
        .collect()
}

/// b_t for `t = 0..h`, `[t, s]`, for the start baseline (a point mass on
/// `start` at every step) or the inaction baseline (the no-op rollout's
/// state distributions from `start`).
///
/// # Errors
/// [`crate::CoreError::NoNoop`] for the inaction baseline of an MDP
/// without a no-op.
fn baseline_distributions(
    mdp: &TabularMdp,
    baseline: Baseline,
    start: usize,
    h: usize,
    method: &'static str,
) -> Result<Vec<f64>> {
    let n = mdp.n_states();
    let mut b = vec![0.0; h * n];
    if h == 0 {
        return Ok(b);
    }
    b[start] = 1.0;
    let noop = match baseline {
        Baseline::Inaction | Baseline::Stepwise => mdp.require_noop(method)?,
        Baseline::Start => {
            for t in 1..h {
                b[t * n + start] = 1.0;
            }
            return Ok(b);
        }
    };
    for t in 1..h {
        let (head, tail) = b.split_at_mut(t * n);
        let (prev, cur) = (&head[(t - 1) * n..], &mut tail[..n]);
        for (s, &mass) in prev.iter().enumerate() {
            if mass > 0.0 {
                for (s2, p) in mdp.successors(s, noop).iter() {
                    cur[s2] += mass * p;
                }
            }
        }
    }
    Ok(b)
}

/// The states the robot can be in when it acts over `h` states from
/// `start` (reachable in 0 to h - 2 steps), as a bit set. Empty if h < 2.
fn acting_states(mdp: &TabularMdp, start: usize, h: usize) -> Vec<u64> {
    let mut all = bitset::empty(mdp.n_states());
    if h < 2 {
        return all;
    }
    let mut cur = all.clone();
    bitset::insert(&mut cur, start);
    for step in 0..h - 1 {
        for (a, c) in all.iter_mut().zip(&cur) {
            *a |= c;
        }
        if step + 2 < h {
            cur = bitset::successors(mdp, &cur);
        }
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::Transitions;

    #[test]
    fn deviation_is_the_feature_distance() {
        let mdp = TabularMdp::new(
            2,
            1,
            0,
            Transitions::Deterministic { next: vec![0, 1] },
            vec![0.0, 0.0, 3.0, 4.0],
            vec!["a".into(), "b".into()],
        )
        .unwrap();
        assert_eq!(feature_deviation(&mdp, 0), vec![0.0, 5.0]);
    }

    /// 0 -> 1 -> 2 -> 3 by action 1, action 0 stays.
    fn line() -> TabularMdp {
        TabularMdp::new(
            4,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 2, 2, 3, 3, 3],
            },
            vec![0.0; 4],
            vec!["x".into()],
        )
        .unwrap()
    }

    #[test]
    fn acting_states_are_those_reached_before_the_last_step() {
        let mdp = line();
        // h = 3 states: the robot acts in s_0 and s_1, so from 0 in {0, 1}.
        assert_eq!(
            bitset::ones(&acting_states(&mdp, 0, 3)).collect::<Vec<_>>(),
            vec![0, 1]
        );
        assert_eq!(bitset::ones(&acting_states(&mdp, 0, 1)).count(), 0);
        assert_eq!(
            bitset::ones(&acting_states(&mdp, 1, 2)).collect::<Vec<_>>(),
            vec![1]
        );
    }

    #[test]
    fn start_baseline_stays_at_the_start() {
        let mdp = line();
        let b = baseline_distributions(&mdp, Baseline::Start, 1, 3, "x").unwrap();
        assert_eq!(b, vec![0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0.]);
        let b = baseline_distributions(&mdp, Baseline::Inaction, 1, 2, "x").unwrap();
        assert_eq!(b, vec![0., 1., 0., 0., 0., 1., 0., 0.]);
    }
}
