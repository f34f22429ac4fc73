//! Finite-horizon planning: soft and hard value iteration (docs/model.md section
//! 2), exact policy evaluation and seeded rollouts.
//!
//! Horizons count actions: a policy for horizon `H` acts at steps
//! `t = 0..H` and visits `H + 1` states, the last of which still earns reward.

use crate::error::{finite, CoreError, Result};
use crate::mdp::TabularMdp;
use backup::{backup_step, evaluation_step, soft_probability};

mod backup;
mod planned;
mod policy;
mod returns;
mod rollout;
pub mod traffic;
pub use planned::planned_return;
pub use policy::Policy;
use policy::{hard_table, record_choices, soft_table, HARD_MAX_ACTIONS};
pub use returns::{optimal_return, state_visits, StartLayers};
pub use rollout::{rollout, rollout_seeded, Trajectory};

/// A reward: r_t(s) for being in s at step t, constant in time or given per
/// step, and optionally r(s, a) for taking a in s.
#[derive(Clone, Copy, Debug)]
pub enum Reward<'a> {
    /// The same r(s) at every step; length `n_states`.
    Stationary(&'a [f64]),
    /// r_t(s) for `t = 0..=H`, row-major `[t, s]`; length `(H + 1) * n_states`.
    PerStep(&'a [f64]),
    /// r_t(s) as [`Reward::PerStep`] plus r(s, a), `[s, a]`, earned for
    /// taking a in s at any step `t < H`: Q_t(s, a) = r_t(s) + r(s, a) +
    /// E V_{t+1}(s'). Impact penalties that compare an action with the
    /// no-op take this form.
    WithActions {
        /// r_t(s), `[t, s]`, length `(H + 1) * n_states`.
        per_step: &'a [f64],
        /// r(s, a), `[s, a]`, length `n_states * n_actions`.
        per_action: &'a [f64],
    },
}

impl<'a> Reward<'a> {
    #[inline]
    fn at(&self, t: usize, n_states: usize) -> &'a [f64] {
        match *self {
            Reward::Stationary(r) => r,
            Reward::PerStep(r) | Reward::WithActions { per_step: r, .. } => {
                &r[t * n_states..(t + 1) * n_states]
            }
        }
    }

    /// r(s, .) over actions, if there is an action reward.
    #[inline]
    fn actions(&self, s: usize, n_actions: usize) -> Option<&'a [f64]> {
        match *self {
            Reward::WithActions { per_action, .. } => {
                Some(&per_action[s * n_actions..(s + 1) * n_actions])
            }
            _ => None,
        }
    }

    fn check(&self, n_states: usize, n_actions: usize, horizon: usize) -> Result<()> {
        let length = |len: usize, expected: usize, what: &str| {
            if len == expected {
                Ok(())
            } else {
                Err(CoreError::OutOfRange {
                    what: "reward length",
                    bound: format!("{expected} ({what})"),
                    value: len as f64,
                })
            }
        };
        match *self {
            Reward::Stationary(r) => length(r.len(), n_states, "states"),
            Reward::PerStep(r) => length(r.len(), (horizon + 1) * n_states, "states x steps"),
            Reward::WithActions {
                per_step,
                per_action,
            } => {
                length(per_step.len(), (horizon + 1) * n_states, "states x steps")?;
                length(per_action.len(), n_states * n_actions, "states x actions")
            }
        }
    }
}

/// Checks a horizon against a sanity bound.
///
/// # Errors
/// [`CoreError::OutOfRange`] above [`MAX_HORIZON`].
pub(crate) fn check_horizon(horizon: usize) -> Result<()> {
    if horizon > MAX_HORIZON {
        return Err(CoreError::OutOfRange {
            what: "horizon",
            bound: format!("at most {MAX_HORIZON}"),
            value: horizon as f64,
        });
    }
    Ok(())
}

/// Longest horizon any command accepts.
pub const MAX_HORIZON: usize = 100_000;

/// Most policy entries (H x |S| x |A|) one run may store: 2^27 f64, 1 GiB
/// per array.
pub const MAX_POLICY_ENTRIES: usize = 1 << 27;

/// Checks that a policy for `horizon` steps on `mdp` fits in memory.
///
/// # Errors
/// [`CoreError::OutOfRange`] naming the largest horizon that fits.
pub(crate) fn check_policy_size(mdp: &TabularMdp, horizon: usize) -> Result<()> {
    check_horizon(horizon)?;
    if horizon > max_policy_horizon(mdp) {
        return Err(CoreError::OutOfRange {
            what: "horizon",
            bound: format!(
                "at most {} for {} states x {} actions (the policy keeps H x S x A = at most {MAX_POLICY_ENTRIES} numbers)",
                max_policy_horizon(mdp),
                mdp.n_states(),
                mdp.n_actions()
            ),
            value: horizon as f64,
        });
    }
    Ok(())
}

/// The longest horizon whose policy on `mdp` fits [`MAX_POLICY_ENTRIES`]
/// (not capped by [`MAX_HORIZON`]).
fn max_policy_horizon(mdp: &TabularMdp) -> usize {
    MAX_POLICY_ENTRIES / (mdp.n_states() * mdp.n_actions())
}

/// Finite-horizon value iteration; soft (maximum causal entropy) for a
/// positive temperature, hard for temperature 0.
///
/// Implements docs/model.md section 2: V_H = r_H; Q_t(s, a) = r_t(s) +
/// sum_s' P(s' | s, a) V_{t+1}(s'); V_t = tau log sum_a exp(Q_t / tau);
/// pi_t = exp((Q_t - V_t) / tau). At temperature 0 the policy is greedy with
/// ties broken towards the lowest action index. As in the published code,
/// min(V_t) is subtracted after every backup; this leaves every policy
/// unchanged and keeps values small at long horizons.
///
/// # Errors
/// [`CoreError::OutOfRange`] / [`CoreError::NonFinite`] for a negative or
/// non-finite temperature, a reward of the wrong length or a horizon above
/// [`MAX_HORIZON`].
///
/// # Examples
/// ```
/// use rlsp_core::planning::{value_iteration, Reward};
/// let mdp = rlsp_core::testing::random_mdp(1, 10, 3, 2, 2);
/// let r = mdp.reward(&[1.0, -1.0]).unwrap();
/// let pi = value_iteration(&mdp, Reward::Stationary(&r), 6, 1.0).unwrap();
/// assert_eq!(pi.horizon(), 6);
/// let row = pi.row(0, 4);
/// assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
/// ```
pub fn value_iteration(
    mdp: &TabularMdp,
    reward: Reward<'_>,
    horizon: usize,
    temperature: f64,
) -> Result<Policy> {
    let hard = check_planning(mdp, &reward, horizon, temperature)?;
    let (n_states, n_actions) = (mdp.n_states(), mdp.n_actions());
    let (steps, entries) = (horizon * n_states, horizon * n_states * n_actions);
    // A hard policy keeps one step's pi at a time and then only the
    // chosen actions; a soft one every step's pi. A step writes every entry
    // of its step, so the table starts as zeroed pages the steps fault in
    // (filling it first was a tenth of the time).
    let mut policy_entries = vec![0.0; if hard { n_states * n_actions } else { entries }];
    let mut actions = vec![0u8; if hard { steps } else { 0 }];
    let mut values = reward.at(horizon, n_states).to_vec();
    let mut next_values = vec![0.0; n_states];
    let mut scratch = Vec::new();
    // `values` holds V_{t+1} less `shift`: each step subtracts its minimum
    // so that long horizons do not grow the numbers; the true values are
    // recorded with the shift added back.
    let mut shift = 0.0;
    let mut true_values = vec![0.0; (horizon + 1) * n_states];
    true_values[horizon * n_states..].copy_from_slice(&values);
    for t in (0..horizon).rev() {
        let r = reward.at(t, n_states);
        let range = if hard {
            0..n_states * n_actions
        } else {
            t * n_states * n_actions..(t + 1) * n_states * n_actions
        };
        backup_step(
            mdp,
            (&reward, r),
            &values,
            temperature,
            &mut policy_entries[range],
            &mut next_values,
            &mut scratch,
        )?;
        if hard {
            record_choices(
                &policy_entries,
                n_actions,
                &mut actions[t * n_states..(t + 1) * n_states],
            );
        }
        for (v, &n) in true_values[t * n_states..(t + 1) * n_states]
            .iter_mut()
            .zip(&next_values)
        {
            *v = n + shift;
        }
        let min = next_values.iter().copied().fold(f64::INFINITY, f64::min);
        for (v, &n) in values.iter_mut().zip(&next_values) {
            *v = n - min;
        }
        shift += min;
    }
    let table = if hard {
        hard_table(actions, n_actions)
    } else {
        soft_table(policy_entries, n_actions)?
    };
    Ok(Policy::new(
        horizon,
        n_states,
        n_actions,
        table,
        true_values,
    ))
}

/// Checks value iteration's inputs and its tables against the memory
/// budget; whether the policy is stored hard (one action per step and
/// state).
fn check_planning(
    mdp: &TabularMdp,
    reward: &Reward<'_>,
    horizon: usize,
    temperature: f64,
) -> Result<bool> {
    let hard = check_inputs(mdp, reward, horizon, temperature)?;
    let (n_states, n_actions) = (mdp.n_states(), mdp.n_actions());
    let steps = horizon * n_states;
    // Hard: the chosen actions and one step's ln pi; soft: ln pi, turned
    // into pi in place (the ln pi whose pi underflows are checked when
    // they are counted, `soft_table`).
    let table_bytes = if hard {
        steps + 8 * n_states * n_actions
    } else {
        8 * steps * n_actions
    };
    crate::memory::check(
        &format!("a {horizon}-step policy on {n_states} states"),
        (table_bytes + 8 * (steps + 3 * n_states)) as u128,
        "use a shorter horizon or a smaller problem",
    )?;
    Ok(hard)
}

/// Value iteration's parameter checks; whether the policy is hard (stored
/// as one action per step and state).
fn check_inputs(
    mdp: &TabularMdp,
    reward: &Reward<'_>,
    horizon: usize,
    temperature: f64,
) -> Result<bool> {
    finite("temperature", temperature)?;
    if temperature < 0.0 || (temperature > 0.0 && !(1.0 / temperature).is_finite()) {
        return Err(CoreError::OutOfRange {
            what: "temperature",
            bound: "0 (hard) or positive (and at least 1e-300)".into(),
            value: temperature,
        });
    }
    check_policy_size(mdp, horizon)?;
    reward.check(mdp.n_states(), mdp.n_actions(), horizon)?;
    Ok(temperature == 0.0 && mdp.n_actions() <= HARD_MAX_ACTIONS)
}

/// Expected total reward of `policy` from `start`: E[sum_{t=0..=H} r(s_t)].
///
/// # Errors
/// [`CoreError::StateIndex`] for a bad start and [`CoreError::OutOfRange`]
/// for a reward of the wrong length.
pub fn evaluate_policy(
    mdp: &TabularMdp,
    policy: &Policy,
    reward: &[f64],
    start: usize,
) -> Result<f64> {
    mdp.check_state("start state", start)?;
    Reward::Stationary(reward).check(mdp.n_states(), mdp.n_actions(), policy.horizon)?;
    let mut values = reward.to_vec();
    let mut next = vec![0.0; mdp.n_states()];
    let mut scratch = Vec::new();
    for t in (0..policy.horizon).rev() {
        evaluation_step(
            mdp,
            |s| policy.row(t, s),
            reward,
            &values,
            &mut next,
            &mut scratch,
        );
        std::mem::swap(&mut values, &mut next);
    }
    Ok(values[start])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::Transitions;

    /// A three-state chain: 0 -> 1 -> 2, action 0 moves right, action 1
    /// stays; state 2 is absorbing.
    ///   s=0: a0 -> 1, a1 -> 0
    ///   s=1: a0 -> 2, a1 -> 1
    ///   s=2: a0 -> 2, a1 -> 2
    fn chain() -> TabularMdp {
        TabularMdp::new(
            3,
            2,
            1,
            Transitions::Deterministic {
                next: vec![1, 0, 2, 1, 2, 2],
            },
            vec![0.0, 0.0, 1.0],
            vec!["at_end".into()],
        )
        .unwrap()
    }

    #[test]
    fn hard_policy_walks_to_the_reward() {
        let mdp = chain();
        let r = mdp.reward(&[1.0]).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), 3, 0.0).unwrap();
        assert_eq!(pi.greedy_action(0, 0), 0);
        assert_eq!(pi.greedy_action(1, 1), 0);
        // At state 2 both actions tie: the lowest index wins.
        assert_eq!(pi.row(2, 2), &[1.0, 0.0]);
        // States 0,1,2,2: reward 0+0+1+1.
        assert_eq!(evaluate_policy(&mdp, &pi, &r, 0).unwrap(), 2.0);
    }

    /// At temperature 0 with more actions than a hard policy stores, the
    /// choices go into the soft table: each row is the chosen action's unit
    /// row, the one the hard policy picks on the same MDP with its actions
    /// cut to 256 (actions 3 and up repeat action 0, so the best is among
    /// the first three and ties go to the lowest index).
    #[test]
    fn a_hard_plan_with_more_than_256_actions_is_a_unit_row_per_state() {
        let (n, h) = (7, 5);
        let wide = |na: usize| {
            let next = (0..n * na)
                .map(|sa| {
                    let (s, a) = (sa / na, sa % na);
                    let a = if a < 3 { a } else { 0 };
                    ((s * 5 + a * 3 + 1) % n) as u32
                })
                .collect();
            let features = (0..n).map(|s| ((s * 3) % 5) as f64 - 2.0).collect();
            TabularMdp::new(
                n,
                na,
                None,
                Transitions::Deterministic { next },
                features,
                vec!["f".into()],
            )
            .unwrap()
        };
        let (big, capped) = (wide(300), wide(256));
        let plan = |m: &TabularMdp| {
            let r = m.reward(&[1.0]).unwrap();
            let pi = value_iteration(m, Reward::Stationary(&r), h, 0.0).unwrap();
            let ret = evaluate_policy(m, &pi, &r, 0).unwrap();
            (pi, ret)
        };
        let ((pi, big_return), (hard, hard_return)) = (plan(&big), plan(&capped));
        for t in 0..h {
            for s in 0..n {
                let row = pi.row(t, s);
                assert_eq!(row.iter().sum::<f64>(), 1.0, "t {t} s {s}");
                assert_eq!(row[hard.greedy_action(t, s)], 1.0, "t {t} s {s}");
            }
        }
        assert_eq!(big_return, hard_return);
    }

    #[test]
    fn soft_policy_matches_closed_form() {
        // Horizon 1 from state 0: Q(0, right) = 0 + V_1(1) = 0, Q(0, stay) = 0:
        // both 0, so pi = 1/2 each. From state 1: Q(right) = 1, Q(stay) = 0,
        // pi(right) = e / (1 + e).
        let mdp = chain();
        let r = mdp.reward(&[1.0]).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), 1, 1.0).unwrap();
        assert!((pi.row(0, 0)[0] - 0.5).abs() < 1e-15);
        let e = std::f64::consts::E;
        assert!((pi.row(0, 1)[0] - e / (1.0 + e)).abs() < 1e-15);
        // Expected return from 1: 0 + pi(right) * 1.
        let v = evaluate_policy(&mdp, &pi, &r, 1).unwrap();
        assert!((v - e / (1.0 + e)).abs() < 1e-15);
    }

    #[test]
    fn per_step_rewards_are_used_at_their_step() {
        let mdp = chain();
        // Reward 5 for being in state 1 at step 1 only: walk right then stay.
        let mut r = vec![0.0; 3 * 3];
        r[3 + 1] = 5.0;
        let pi = value_iteration(&mdp, Reward::PerStep(&r), 2, 0.0).unwrap();
        assert_eq!(pi.greedy_action(0, 0), 0);
        assert_eq!(
            pi.greedy_action(1, 1),
            0,
            "no more reward to gain: tie, lowest index"
        );
        assert!(value_iteration(&mdp, Reward::PerStep(&r[..8]), 2, 0.0).is_err());
    }

    #[test]
    fn bad_temperatures_are_errors() {
        let mdp = chain();
        let r = [0.0; 3];
        assert!(value_iteration(&mdp, Reward::Stationary(&r), 1, -1.0).is_err());
        assert!(value_iteration(&mdp, Reward::Stationary(&r), 1, f64::NAN).is_err());
        assert!(value_iteration(&mdp, Reward::Stationary(&r), MAX_HORIZON + 1, 1.0).is_err());
    }

    #[test]
    fn rollouts_follow_the_policy() {
        use rand::SeedableRng;
        let mdp = chain();
        let r = mdp.reward(&[1.0]).unwrap();
        let pi = value_iteration(&mdp, Reward::Stationary(&r), 3, 0.0).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let tr = rollout(&mdp, &pi, 0, &mut rng).unwrap();
        assert_eq!(tr.states, vec![0, 1, 2, 2]);
        assert_eq!(tr.actions, vec![0, 0, 0]);
    }
}
