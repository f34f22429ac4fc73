//! Pass 1 of the adjoint gradient: soft value iteration fused with the
//! backward message, t = H-1..0 (see the parent module).

use super::workspace::{reuse, Setup, Workspace};
use crate::bitset;
use crate::inference::scales::{BetaCode, Scales, Table};
use crate::inference::step::{log_sum, Backup};
use crate::parallel::{fold_blocks_of_one, fold_blocks_of_two};

/// How much of pass 1 to keep.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Keep {
    /// Two steps of values: the likelihood alone.
    Nothing,
    /// Every step's values, for pass 2 to recompute each step.
    Values,
    /// Also every step's (E, [N b]) columns and per-state normalisers, for
    /// pass 2 to replay the steps that stayed in linear scale.
    Replay,
}

/// What pass 1 leaves for pass 2.
pub(super) struct Backward {
    /// `[H+1, n, 2]`: V_t, beta_t (only two steps when not kept).
    pub(super) values: Vec<f64>,
    /// The linear scales of each step t = 0..H-1.
    pub(super) scales: Vec<Scales>,
    /// `[H, M, 2]`: E and [N b] per outcome (with [`Keep::Replay`]).
    pub(super) tables: Vec<f64>,
    /// `[H, n, 2]`: 1 / sum E and 1 / sum pi [N b] per state.
    pub(super) norms: Vec<f64>,
    /// `[H, n]`: b(s) of step t + 1 per step t (stochastic dynamics).
    pub(super) betas: Vec<f64>,
    /// Whether step t stayed in linear scale throughout (replayable).
    pub(super) linear: Vec<bool>,
    /// ln p(s_0 | theta) = ln sum_s alpha_0(s) beta_0(s).
    pub(super) log_likelihood: f64,
}

/// What pass 1 learns of a step while writing it.
#[derive(Clone, Copy, Debug)]
struct Closing {
    /// The first non-finite value of V (value iteration overflowed).
    bad: Option<f64>,
    /// Whether every state's normalisers are finite (the replay holds).
    normal: bool,
    /// max V_t.
    max_value: f64,
    /// The largest linear beta code ([`BetaCode::linear_part`]).
    max_linear: f64,
    /// The largest ln beta of a state that took the log path; with
    /// `max_linear` it gives max ln beta_t.
    max_log: f64,
}

impl Default for Closing {
    fn default() -> Self {
        Self {
            bad: None,
            normal: true,
            max_value: f64::NEG_INFINITY,
            max_linear: 0.0,
            max_log: f64::NEG_INFINITY,
        }
    }
}

impl Closing {
    /// Takes in one state's backup.
    #[inline]
    fn add(&mut self, b: &Backup) {
        if !b.value.is_finite() && self.bad.is_none() {
            self.bad = Some(b.value);
        }
        self.max_value = self.max_value.max(b.value);
        if b.beta.is_log() {
            self.max_log = self.max_log.max(b.beta.log_part());
        } else {
            self.max_linear = self.max_linear.max(b.beta.linear_part());
        }
    }

    /// Takes in whether one state's replay normalisers are finite.
    #[inline]
    fn add_normalisers(&mut self, b: &Backup) {
        self.normal &= (b.inverse_z * b.inverse_mass).is_finite();
    }

    /// Two blocks' findings, `self` the earlier block's.
    fn merge(self, later: Self) -> Self {
        Self {
            bad: self.bad.or(later.bad),
            normal: self.normal && later.normal,
            max_value: self.max_value.max(later.max_value),
            max_linear: self.max_linear.max(later.max_linear),
            max_log: self.max_log.max(later.max_log),
        }
    }
}

/// The lengths of the replay columns [`Keep::Replay`] keeps: (E, [N b])
/// per outcome, two normalisers per state and, for stochastic dynamics, b
/// per state, for each of the H steps.
pub(super) fn replay_sizes(setup: &Setup<'_>) -> [usize; 3] {
    let (h, n) = (setup.horizon, setup.mdp.n_states());
    let betas = if setup.outcomes.nature.is_some() {
        h * n
    } else {
        0
    };
    [h * setup.outcomes.len() * 2, h * n * 2, betas]
}

/// Pass 1: soft value iteration fused with the backward message beta,
/// backwards in time.
///
/// Returns `Err(value)` with the first non-finite value of V if value
/// iteration overflowed.
pub(super) fn backward_pass(
    setup: &Setup<'_>,
    keep: Keep,
    workspace: &mut Workspace,
) -> std::result::Result<Backward, f64> {
    let (mdp, h) = (setup.mdp, setup.horizon);
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    let all = keep != Keep::Nothing;
    let kept = if all { h + 1 } else { 2 };
    let slot = |t: usize| if all { t } else { t % 2 };
    let n_outcomes = setup.outcomes.len();
    let replay = keep == Keep::Replay;
    let stochastic = setup.outcomes.nature.is_some();
    let [tables_len, norms_len, betas_len] = if replay { replay_sizes(setup) } else { [0; 3] };
    let mut tables = reuse(&mut workspace.tables, tables_len);
    let mut norms = reuse(&mut workspace.norms, norms_len);
    let mut betas = reuse(&mut workspace.betas, betas_len);
    let mut linear_steps = vec![false; h];
    let mut values = reuse(&mut workspace.values, kept * n * 2);
    // The outcome table's halves; a replayed gradient writes each step's
    // hot half straight into `tables` instead (pass 2 recomputes into this).
    let mut hot = reuse(&mut workspace.hot, 2 * n_outcomes);
    let mut cold = reuse(&mut workspace.cold, 2 * n_outcomes);
    let mut linear = reuse(&mut workspace.linear, n);
    let mut scales = vec![Scales::default(); h];
    {
        let last = &mut values[slot(h) * 2 * n..(slot(h) + 1) * 2 * n];
        for s in 0..n {
            last[2 * s] = if setup.layers.contains(h, s) {
                setup.reward[s]
            } else {
                0.0
            };
            last[2 * s + 1] = BetaCode::UNREACHABLE.to_row();
        }
        // beta_H = [s = s_0], in linear form with shift 0.
        last[2 * setup.observed + 1] = BetaCode::linear(1.0).to_row();
    }
    let step = setup.step();
    // The shifts of step t - 1, found by step t's kernel.
    let mut found = None;
    let mut overflow = None;
    for t in (0..h).rev() {
        let (cur, next) = split_rows(&mut values, slot(t), slot(t + 1), 2 * n);
        scales[t] = found.take().unwrap_or_else(|| step.scales(t, next, 0.0));
        let step_hot = if replay {
            &mut tables[t * n_outcomes * 2..(t + 1) * n_outcomes * 2]
        } else {
            &mut hot[..]
        };
        // Likewise b for stochastic dynamics (deterministic ones keep it in
        // the table).
        let step_linear = if replay && stochastic {
            &mut betas[t * n..(t + 1) * n]
        } else {
            &mut linear[..]
        };
        let all_linear = step.expectations(t, next, scales[t], step_linear, step_hot, &mut cold);
        let table_ref = Table {
            hot: step_hot,
            cold: &cold,
        };
        let (layers, step_scales) = (setup.layers, scales[t]);
        // Rows of states not in A_t are left as they are: nothing reads them.
        let bits = layers.active_bits(t);
        // Each block also gathers what closes the step (`Closing`).
        let block = |first: usize, rows: &mut [f64], norms: Option<&mut [f64]>| {
            let mut scratch = vec![0.0; 3 * na];
            let rows_here = (bits, first, rows.len() / 2);
            let mut out = (rows, norms, Closing::default());
            step.backups(
                t,
                step_scales,
                table_ref,
                rows_here,
                &mut out,
                &mut scratch,
                {
                    |(rows, norms, closing), s, b| {
                        let i = 2 * (s - first);
                        b.write(&mut rows[i..i + 2]);
                        if let Some(norms) = norms {
                            (norms[i], norms[i + 1]) = (b.inverse_z, b.inverse_mass);
                            closing.add_normalisers(&b);
                        }
                        closing.add(&b);
                    }
                },
            );
            out.2
        };
        let identity = (Closing::default(), Closing::merge);
        let closing = if replay {
            let step_norms = &mut norms[t * n * 2..(t + 1) * n * 2];
            let block =
                |first, rows: &mut [f64], norms: &mut [f64]| block(first, rows, Some(norms));
            fold_blocks_of_two(cur, 2, step_norms, 2, block, identity)
        } else {
            fold_blocks_of_one(cur, 2, |first, rows| block(first, rows, None), identity)
        };
        linear_steps[t] = replay && all_linear && closing.normal;
        let shift = scales[t].beta;
        found = Some(Scales::new(
            closing.max_value,
            BetaCode::linear(closing.max_linear)
                .ln(shift)
                .max(closing.max_log),
            shift,
        ));
        if closing.bad.is_some() {
            overflow = closing.bad;
            break;
        }
    }
    workspace.hot = hot;
    workspace.cold = cold;
    workspace.linear = linear;
    let mut back = Backward {
        values,
        scales,
        tables,
        norms,
        betas,
        linear: linear_steps,
        log_likelihood: f64::NAN,
    };
    if let Some(v) = overflow {
        workspace.give_back(back);
        return Err(v);
    }
    let first = &back.values[slot(0) * 2 * n..(slot(0) + 1) * 2 * n];
    let shift = first_shift(&back.scales);
    back.log_likelihood = log_sum(
        bitset::ones(setup.layers.active_bits(0))
            .map(|s| setup.log_initial[s] + BetaCode::read(first[2 * s + 1]).ln(shift)),
    );
    Ok(back)
}

/// The shift of step 0's beta codes.
pub(super) fn first_shift(scales: &[Scales]) -> f64 {
    scales.first().map_or(0.0, |s| s.beta)
}

/// Two distinct rows of a `[rows, width]` table, the first mutable.
fn split_rows(table: &mut [f64], a: usize, b: usize, width: usize) -> (&mut [f64], &[f64]) {
    if a < b {
        let (head, tail) = table.split_at_mut(b * width);
        (&mut head[a * width..(a + 1) * width], &tail[..width])
    } else {
        let (head, tail) = table.split_at_mut(a * width);
        (&mut tail[..width], &head[b * width..(b + 1) * width])
    }
}

impl Workspace {
    pub(super) fn give_back(&mut self, back: Backward) {
        self.values = back.values;
        self.tables = back.tables;
        self.norms = back.norms;
        self.betas = back.betas;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closing_merges_in_block_order_from_its_identity() {
        let backup = |value: f64, beta: f64, inverse_z: f64| Backup {
            value,
            beta: BetaCode::read(beta),
            inverse_z,
            inverse_mass: 1.0,
        };
        let take = |closing: &mut Closing, b: Backup| {
            closing.add(&b);
            closing.add_normalisers(&b);
        };
        let mut a = Closing::default();
        take(&mut a, backup(1.0, 0.25, 1.0));
        take(&mut a, backup(f64::INFINITY, -3.0, 1.0));
        let mut b = Closing::default();
        take(&mut b, backup(f64::NAN, 0.5, f64::NAN));
        let show = |c: Closing| format!("{c:?}");
        assert_eq!(show(Closing::default().merge(a)), show(a));
        assert_eq!(show(a.merge(Closing::default())), show(a));
        let both = a.merge(b);
        assert_eq!(both.bad, Some(f64::INFINITY), "the earlier block's");
        assert!(!both.normal);
        assert_eq!((both.max_linear, both.max_log), (0.5, -2.0));
        assert_eq!(both.max_value, f64::INFINITY);
    }
}
