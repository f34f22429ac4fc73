//! How a policy is stored: every probability for a soft one, one action
//! per step and state for a hard one.

use crate::error::Result;
use crate::parallel::for_each_row;
use std::borrow::Cow;

/// A time-dependent policy pi_t(a | s): soft ones stored `[t, s, a]`,
/// hard ones (temperature 0) as one action per step and state, `[t, s]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    pub(super) horizon: usize,
    n_states: usize,
    n_actions: usize,
    table: Table,
    /// V_t(s) for `t = 0..=H`, `[t, s]`.
    values: Vec<f64>,
}

/// How a [`Policy`] stores pi.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Table {
    /// Every probability, and ln pi where pi alone cannot give it.
    Soft {
        probs: Vec<f64>,
        /// ln pi is computed as (Q - max Q) / tau - ln sum exp((Q - max Q)
        /// / tau) so that it stays finite where pi itself underflows; the
        /// entries whose pi is below the smallest normal f64 (positions in
        /// `probs`, ascending, and their ln pi) are kept, and every other
        /// ln pi is ln of its pi (exact to rounding). Keeping all of
        /// ln pi would double the table (0.8 GB more on a million states
        /// over 20 steps) for the reference kernels alone.
        underflow: (Vec<u32>, Vec<f64>),
    },
    /// The chosen action of each step and state, `[t, s]`: 1 byte instead
    /// of 16 |A| (the robot's policies on a million states are 19 MB, not
    /// 1.6 GB). Rows are read from the unit vectors `[a, a']`.
    Hard {
        actions: Vec<u8>,
        units: Vec<f64>,
        log_units: Vec<f64>,
    },
}

/// Most actions a hard policy stores one byte per choice for.
pub(super) const HARD_MAX_ACTIONS: usize = 256;

impl Policy {
    pub(super) fn new(
        horizon: usize,
        n_states: usize,
        n_actions: usize,
        table: Table,
        values: Vec<f64>,
    ) -> Self {
        Self {
            horizon,
            n_states,
            n_actions,
            table,
            values,
        }
    }

    /// Number of steps (actions) the policy covers.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// pi_t(. | s) as a slice over actions.
    #[inline]
    pub fn row(&self, t: usize, s: usize) -> &[f64] {
        let na = self.n_actions;
        match &self.table {
            Table::Soft { probs, .. } => {
                let at = (t * self.n_states + s) * na;
                &probs[at..at + na]
            }
            Table::Hard { actions, units, .. } => {
                let a = actions[t * self.n_states + s] as usize;
                &units[a * na..(a + 1) * na]
            }
        }
    }

    /// The action a hard policy takes at step `t` in state `s` (`None` for
    /// a soft policy).
    #[cfg(test)]
    #[inline]
    pub(crate) fn action(&self, t: usize, s: usize) -> Option<usize> {
        match &self.table {
            Table::Soft { .. } => None,
            Table::Hard { actions, .. } => Some(actions[t * self.n_states + s] as usize),
        }
    }

    /// Bytes the policy's tables take (values included).
    #[cfg(test)]
    pub(crate) fn bytes(&self) -> usize {
        8 * self.values.len()
            + match &self.table {
                Table::Soft { probs, underflow } => 8 * probs.len() + 12 * underflow.0.len(),
                Table::Hard { actions, .. } => actions.len(),
            }
    }

    /// ln pi_t(a | s) for every step, `[t, s, a]`, formed on the call:
    /// finite wherever the soft policy is positive in exact arithmetic,
    /// even if `pi` rounds to 0 (there, and wherever pi is subnormal, the
    /// planner's ln pi; elsewhere ln of the stored pi, within rounding of
    /// the planner's).
    pub fn log_probs(&self) -> Cow<'_, [f64]> {
        match &self.table {
            Table::Soft { probs, underflow } => {
                let mut logs: Vec<f64> = probs.iter().map(|p| p.ln()).collect();
                for (&i, &lp) in underflow.0.iter().zip(&underflow.1) {
                    logs[i as usize] = lp;
                }
                Cow::Owned(logs)
            }
            Table::Hard { log_units, .. } => Cow::Owned(self.expand(log_units)),
        }
    }

    /// A hard policy's `[t, s, a]` table with rows from `units`.
    fn expand(&self, units: &[f64]) -> Vec<f64> {
        let na = self.n_actions;
        let mut out = Vec::with_capacity(self.horizon * self.n_states * na);
        if let Table::Hard { actions, .. } = &self.table {
            for &a in actions {
                out.extend_from_slice(&units[a as usize * na..(a as usize + 1) * na]);
            }
        }
        out
    }

    /// The values V_t(s) the policy was planned with, `[t, s]` for
    /// `t = 0..=H` (V_H = r_H): the soft maximum over actions of Q_t at a
    /// positive temperature, the maximum at temperature 0.
    #[inline]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// pi_t(a | s) for every step, `[t, s, a]` (formed on the call for a
    /// hard policy).
    #[inline]
    pub fn probs(&self) -> Cow<'_, [f64]> {
        match &self.table {
            Table::Soft { probs, .. } => Cow::Borrowed(probs),
            Table::Hard { units, .. } => Cow::Owned(self.expand(units)),
        }
    }

    /// The most likely action at step `t` in state `s` (lowest index on ties).
    #[cfg(test)]
    pub(crate) fn greedy_action(&self, t: usize, s: usize) -> usize {
        if let Some(a) = self.action(t, s) {
            return a;
        }
        let row = self.row(t, s);
        let mut best = 0;
        for (a, &p) in row.iter().enumerate() {
            if p > row[best] {
                best = a;
            }
        }
        best
    }
}

/// The soft policy from value iteration's steps (`entries`, `[t, s, a]`:
/// pi, or ln pi where it is below [`super::backup::SOFT_LOG_BELOW`]), in place;
/// the finite ln pi whose pi is below the smallest normal f64 (rounded to
/// 0, or subnormal with too few bits to give ln pi back) are kept aside
/// first, after a check of their memory.
///
/// # Errors
/// [`crate::CoreError::MemoryBudget`] if so many entries underflow (a low
/// temperature) that keeping them exceeds the budget.
pub(super) fn soft_table(mut entries: Vec<f64>, n_actions: usize) -> Result<Table> {
    // exp(x) is below f64::MIN_POSITIVE exactly for x below about -708.4.
    let tiny = |lp: f64| lp < -700.0 && lp > f64::NEG_INFINITY && lp.exp() < f64::MIN_POSITIVE;
    // One pass counts both the entries holding ln pi and those whose pi
    // underflows; at usual temperatures there are none, and the table is
    // read once.
    let (negative, count) = entries.iter().fold((0usize, 0usize), |(n, c), &x| {
        if x < 0.0 {
            (n + 1, c + usize::from(tiny(x)))
        } else {
            (n, c)
        }
    });
    crate::memory::check(
        &format!("the {count} log-probabilities of a soft policy whose probabilities underflow"),
        12 * count as u128,
        "use a higher temperature or a shorter horizon",
    )?;
    // Positions fit u32: a policy has at most MAX_POLICY_ENTRIES (2^27).
    let mut underflow = (Vec::with_capacity(count), Vec::with_capacity(count));
    if count > 0 {
        for (i, &lp) in entries.iter().enumerate() {
            if lp < 0.0 && tiny(lp) {
                underflow.0.push(i as u32);
                underflow.1.push(lp);
            }
        }
    }
    // Only the few entries holding ln pi change.
    if negative > 0 {
        for_each_row(&mut entries, n_actions, 0, |_, row, _| {
            for x in row.iter_mut().filter(|x| **x < 0.0) {
                *x = super::soft_probability(*x);
            }
        });
    }
    Ok(Table::Soft {
        probs: entries,
        underflow,
    })
}

/// The chosen actions with the unit rows pi and ln pi read from (1 and
/// exp(-inf) = 0, as the soft table would hold them).
pub(super) fn hard_table(actions: Vec<u8>, n_actions: usize) -> Table {
    let mut units = vec![0.0; n_actions * n_actions];
    let mut log_units = vec![f64::NEG_INFINITY; n_actions * n_actions];
    for a in 0..n_actions {
        units[a * n_actions + a] = 1.0;
        log_units[a * n_actions + a] = 0.0;
    }
    Table::Hard {
        actions,
        units,
        log_units,
    }
}

/// The action of each state's row of one hard step's pi `[s, a]` (the hard
/// backup set pi = 1 on the one action it chose, -inf elsewhere).
pub(super) fn record_choices(step: &[f64], n_actions: usize, out: &mut [u8]) {
    for (a, row) in out.iter_mut().zip(step.chunks_exact(n_actions)) {
        *a = row.iter().position(|&p| p == 1.0).unwrap_or(0) as u8;
    }
}

#[cfg(test)]
mod tests {
    use crate::mdp::{TabularMdp, Transitions};
    use crate::planning::{value_iteration, Reward};

    #[test]
    fn a_soft_policy_keeps_ln_pi_where_pi_underflows() {
        // From state 0, action 0 stays (reward 0) and action 1 reaches
        // state 1 (reward 1000): pi(0 | 0) = exp(-1000) rounds to 0.
        let mdp = TabularMdp::new(
            2,
            2,
            0,
            Transitions::Deterministic {
                next: vec![0, 1, 1, 1],
            },
            vec![0.0, 1.0],
            vec!["r".into()],
        )
        .unwrap();
        // 744: pi(0 | 0) = exp(-744) is subnormal, with too few bits for
        // ln pi (ln of it is -743.75).
        for gap in [1000.0, 744.0] {
            let reward = [0.0, gap];
            let pi = value_iteration(&mdp, Reward::Stationary(&reward), 1, 1.0).unwrap();
            assert!(pi.row(0, 0)[0] < f64::MIN_POSITIVE);
            let logs = pi.log_probs();
            assert!((logs[0] + gap).abs() < 1e-9, "{gap}: {}", logs[0]);
            assert_eq!(logs[1], 0.0);
            // State 1: both actions stay, ln pi = ln 1/2 from the stored pi.
            assert_eq!(&logs[2..], &[0.5f64.ln(), 0.5f64.ln()]);
        }
        let pi = value_iteration(&mdp, Reward::Stationary(&[0.0, 1000.0]), 1, 1.0).unwrap();
        assert_eq!(pi.bytes(), 8 * 4 + 12 + 8 * 4);
    }
}
