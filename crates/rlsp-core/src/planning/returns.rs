//! Returns at one start state when many rewards are scored against few
//! plans (the conflict report's plan check): the optimal return by hard
//! value iteration alone, on the states reachable from the start, and a
//! plan's expected state visits, whose dot product with any reward is the
//! plan's return under it.

use super::{Policy, Reward};
use crate::error::{CoreError, Result};
use crate::mdp::TabularMdp;

/// The states reachable from one start state in exactly t steps, t =
/// 0..=H: the only ones whose step-t values a return from that start reads.
#[derive(Clone, Debug)]
pub struct StartLayers {
    start: usize,
    n_states: usize,
    layers: Vec<Vec<u32>>,
}

impl StartLayers {
    /// The layers of `start` over `horizon` steps, each in increasing
    /// state order.
    ///
    /// # Errors
    /// A start that is not a state, or a horizon above
    /// [`super::MAX_HORIZON`].
    pub fn new(mdp: &TabularMdp, start: usize, horizon: usize) -> Result<Self> {
        mdp.check_state("start state", start)?;
        super::check_horizon(horizon)?;
        let (n, na) = (mdp.n_states(), mdp.n_actions());
        let mut layers = vec![vec![start as u32]];
        let mut seen = vec![u32::MAX; n];
        for t in 0..horizon {
            let mut next = Vec::new();
            for &s in &layers[t] {
                for sa in s as usize * na..(s as usize + 1) * na {
                    for (s2, _) in mdp.successors_of_pair(sa).iter() {
                        if seen[s2] != t as u32 {
                            seen[s2] = t as u32;
                            next.push(s2 as u32);
                        }
                    }
                }
            }
            next.sort_unstable();
            layers.push(next);
        }
        Ok(Self {
            start,
            n_states: n,
            layers,
        })
    }

    /// The horizon, in steps.
    pub(crate) fn horizon(&self) -> usize {
        self.layers.len() - 1
    }

    /// The states of layer `t`.
    pub(crate) fn layer(&self, t: usize) -> &[u32] {
        &self.layers[t]
    }
}

/// max over policies of E[sum_{t=0..=H} reward(s_t) | s_0 = start]: V_0 of
/// hard value iteration at the layers' start, computing V_t only on the
/// states reachable from it in t steps (exact: no other value is read).
/// Within rounding it is the return of the plan
/// [`super::value_iteration`] makes at temperature 0, evaluated under the
/// same reward ([`super::planned_return`]), without a policy or its
/// evaluation, and on far fewer states when few are reachable (1,785 of
/// apples/default's 7,744 within 19 steps).
///
/// # Errors
/// A reward of the wrong length or not finite, a value that overflows.
pub fn optimal_return(mdp: &TabularMdp, reward: &[f64], layers: &StartLayers) -> Result<f64> {
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    if layers.n_states != n {
        return Err(CoreError::MalformedMdp(format!(
            "the layers are of an MDP with {} states, this one has {n}",
            layers.n_states
        )));
    }
    Reward::Stationary(reward).check(n, na, layers.horizon())?;
    let h = layers.horizon();
    let mut later = vec![0.0; n];
    for &s in layers.layer(h) {
        later[s as usize] = reward[s as usize];
    }
    let mut now = vec![0.0; n];
    for t in (0..h).rev() {
        for &s in layers.layer(t) {
            let s = s as usize;
            let mut best = f64::NEG_INFINITY;
            for sa in s * na..(s + 1) * na {
                let q: f64 = mdp
                    .successors_of_pair(sa)
                    .iter()
                    .map(|(s2, p)| p * later[s2])
                    .sum();
                best = best.max(q);
            }
            now[s] = reward[s] + best;
        }
        std::mem::swap(&mut now, &mut later);
    }
    let v = later[layers.start];
    if !v.is_finite() {
        return Err(CoreError::NonFinite {
            what: "the value function (the reward is too large for this horizon)",
            value: v,
        });
    }
    Ok(v)
}

/// sum_{t=0..=H} P(s_t = s | s_0 = start) under `policy`, `[S]`: the
/// expected visits of each state. For any reward r, visits . r is
/// [`super::evaluate_policy`]`(policy, r, start)` within rounding, so a
/// plan is scored against many rewards by one O(|S|) product each.
///
/// # Errors
/// A start that is not a state, or a policy of another MDP's size.
pub fn state_visits(mdp: &TabularMdp, policy: &Policy, start: usize) -> Result<Vec<f64>> {
    mdp.check_state("start state", start)?;
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    if policy.n_states() != n || policy.n_actions() != na {
        return Err(CoreError::MalformedMdp(format!(
            "the policy is for {} states and {} actions, the MDP has {n} and {na}",
            policy.n_states(),
            policy.n_actions()
        )));
    }
    let mut here = vec![0.0; n];
    here[start] = 1.0;
    let mut visits = here.clone();
    let mut next = vec![0.0; n];
    for t in 0..policy.horizon() {
        next.fill(0.0);
        for (s, &d) in here.iter().enumerate() {
            if d == 0.0 {
                continue;
            }
            for (a, &p) in policy.row(t, s).iter().enumerate() {
                if p > 0.0 {
                    for (s2, q) in mdp.successors_of_pair(s * na + a).iter() {
                        next[s2] += d * p * q;
                    }
                }
            }
        }
        std::mem::swap(&mut here, &mut next);
        for (v, &d) in visits.iter_mut().zip(&here) {
            *v += d;
        }
    }
    Ok(visits)
}

#[cfg(test)]
mod tests {
    use super::{optimal_return, state_visits, StartLayers};
    use crate::planning::{evaluate_policy, planned_return, value_iteration, Reward};
    use crate::testing::random_mdp;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2019),
            ..ProptestConfig::default()
        })]

        #[test]
        fn the_optimal_return_is_the_hard_plans_and_visits_score_any_reward(
            seed in 0u64..1000, n in 2usize..40, na in 1usize..5, k in 1usize..4, h in 0usize..12,
            temperature in prop::sample::select(vec![0.0, 0.5]),
        ) {
            let mdp = random_mdp(seed, n, na, 3, k);
            let r = mdp.reward(&[0.7, -1.3, 0.4]).unwrap();
            let start = seed as usize % n;
            let planned = planned_return(&mdp, Reward::Stationary(&r), h, 0.0, &r, start).unwrap();
            let layers = StartLayers::new(&mdp, start, h).unwrap();
            let optimal = optimal_return(&mdp, &r, &layers).unwrap();
            prop_assert!((planned - optimal).abs() <= 1e-9 * planned.abs().max(1.0), "{planned} vs {optimal}");
            // Any plan (hard or soft), scored against another reward.
            let policy = value_iteration(&mdp, Reward::Stationary(&r), h, temperature).unwrap();
            let other = mdp.reward(&[-0.2, 0.9, 1.1]).unwrap();
            let visits = state_visits(&mdp, &policy, start).unwrap();
            let by_visits: f64 = visits.iter().zip(&other).map(|(v, x)| v * x).sum();
            let evaluated = evaluate_policy(&mdp, &policy, &other, start).unwrap();
            prop_assert!((by_visits - evaluated).abs() <= 1e-9 * evaluated.abs().max(1.0));
            prop_assert!((visits.iter().sum::<f64>() - (h + 1) as f64).abs() < 1e-9);
        }
    }
}
