//! The return of a planned policy without storing the policy: value
//! iteration and policy evaluation both run backward in time, so each step
//! of the policy is evaluated as soon as it is planned and then dropped.

use super::{backup, check_inputs, evaluation_step, q_values, Reward};
use crate::error::{Result, RlspError};
use crate::mdp::TabularMdp;
use crate::parallel::for_each_state;

/// E[sum_{t=0..=H} true_reward(s_t) | s_0 = start] for the policy
/// [`super::value_iteration`] plans for `reward`: the same number as
/// [`super::evaluate_policy`] on that policy (the same steps in the same
/// order), in O(|S| |A|) memory instead of the policy's H |S| |A|.
///
/// # Errors
/// As [`super::value_iteration`] and [`super::evaluate_policy`].
///
/// # Examples
/// ```
/// use rlsp::planning::{evaluate_policy, planned_return, value_iteration, Reward};
/// let p = rlsp::Problem::by_name("room/default").unwrap();
/// let r = p.mdp().reward(p.true_theta().unwrap()).unwrap();
/// let s0 = p.observed_state;
/// let pi = value_iteration(p.mdp(), Reward::Stationary(&r), 6, 1.0).unwrap();
/// let stored = evaluate_policy(p.mdp(), &pi, &r, s0).unwrap();
/// let fused = planned_return(p.mdp(), Reward::Stationary(&r), 6, 1.0, &r, s0).unwrap();
/// assert_eq!(stored, fused);
/// ```
pub fn planned_return(
    mdp: &TabularMdp,
    reward: Reward<'_>,
    horizon: usize,
    temperature: f64,
    true_reward: &[f64],
    start: usize,
) -> Result<f64> {
    check_inputs(mdp, &reward, horizon, temperature)?;
    mdp.check_state("start state", start)?;
    let (n_states, n_actions) = (mdp.n_states(), mdp.n_actions());
    Reward::Stationary(true_reward).check(n_states, n_actions, horizon)?;
    let mut log_step = vec![f64::NEG_INFINITY; n_states * n_actions];
    let mut probs = vec![0.0; n_states * n_actions];
    // Value iteration's V_{t+1} less its shift, exactly as it keeps them.
    let mut values = reward.at(horizon, n_states).to_vec();
    let mut next_values = vec![0.0; n_states];
    let mut evaluated = true_reward.to_vec();
    let mut evaluated_next = vec![0.0; n_states];
    for t in (0..horizon).rev() {
        let r = reward.at(t, n_states);
        log_step.fill(f64::NEG_INFINITY);
        let future = &values;
        for_each_state(
            &mut log_step,
            n_actions,
            &mut next_values,
            1,
            n_actions,
            |s, log_pi, v, q| {
                q_values(mdp, s, r[s], reward.actions(s, n_actions), future, q);
                v[0] = backup(q, temperature, log_pi);
            },
        );
        if let Some(&v) = next_values.iter().find(|v| !v.is_finite()) {
            return Err(RlspError::NonFinite {
                what: "the value function (the reward is too large for this horizon)",
                value: v,
            });
        }
        for (p, lp) in probs.iter_mut().zip(&log_step) {
            *p = lp.exp();
        }
        let row = |s: usize| &probs[s * n_actions..(s + 1) * n_actions];
        evaluation_step(mdp, row, true_reward, &evaluated, &mut evaluated_next);
        std::mem::swap(&mut evaluated, &mut evaluated_next);
        let min = next_values.iter().copied().fold(f64::INFINITY, f64::min);
        for (v, &n) in values.iter_mut().zip(&next_values) {
            *v = n - min;
        }
    }
    Ok(evaluated[start])
}
