//! Pass 1 of the adjoint gradient: soft value iteration fused with the
//! backward message, t = H-1..0 (see the parent module).

use super::workspace::{reuse, Setup, Workspace};
use crate::bitset;
use crate::inference::scales::{BetaCode, Scales, Table};
use crate::inference::step::{log_sum, Backup, StepInput};
use crate::parallel::{fold_blocks_of_one, fold_blocks_of_two, with_scratch};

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
    let betas = if setup.outcomes.nature().is_some() {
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
    let (h, n) = (setup.horizon, setup.mdp.n_states());
    let all = keep != Keep::Nothing;
    let slot = |t: usize| if all { t } else { t % 2 };
    let replay = keep == Keep::Replay;
    let [tables_len, norms_len, betas_len] = if replay { replay_sizes(setup) } else { [0; 3] };
    let mut back = Backward {
        values: reuse(&mut workspace.values, if all { h + 1 } else { 2 } * n * 2),
        scales: vec![Scales::default(); h],
        tables: reuse(&mut workspace.tables, tables_len),
        norms: reuse(&mut workspace.norms, norms_len),
        betas: reuse(&mut workspace.betas, betas_len),
        linear: vec![false; h],
        log_likelihood: f64::NAN,
    };
    // The outcome table's halves; a replayed gradient writes each step's
    // hot half straight into `tables` instead (pass 2 recomputes into this).
    let mut buffers = StepBuffers {
        hot: reuse(&mut workspace.hot, 2 * setup.outcomes.len()),
        cold: reuse(&mut workspace.cold, 2 * setup.outcomes.len()),
        linear: reuse(&mut workspace.linear, n),
    };
    write_last_step(
        setup,
        &mut back.values[slot(h) * 2 * n..(slot(h) + 1) * 2 * n],
    );
    // The shifts of step t - 1, found by step t's closing.
    let mut found = None;
    let mut overflow = None;
    for t in (0..h).rev() {
        let (cur, next) = split_rows(&mut back.values, slot(t), slot(t + 1), 2 * n);
        back.scales[t] = found
            .take()
            .unwrap_or_else(|| setup.step().scales(t, next, 0.0));
        let columns = [
            &mut back.tables[..],
            &mut back.norms[..],
            &mut back.betas[..],
        ];
        let replayed = replay.then(|| ReplayColumns::of_step(setup, t, columns));
        let (closing, all_linear) =
            backward_step(setup, t, back.scales[t], next, cur, replayed, &mut buffers);
        back.linear[t] = replay && all_linear && closing.normal;
        let shift = back.scales[t].beta;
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
    (workspace.hot, workspace.cold, workspace.linear) = (buffers.hot, buffers.cold, buffers.linear);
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

/// Step H's rows: V_H = r on A_H (0 elsewhere, never read) and beta_H =
/// [s = s_0], in linear form with shift 0.
fn write_last_step(setup: &Setup<'_>, last: &mut [f64]) {
    let h = setup.horizon;
    for (s, row) in last.chunks_exact_mut(2).enumerate() {
        row[0] = if setup.layers.contains(h, s) {
            setup.reward[s]
        } else {
            0.0
        };
        row[1] = BetaCode::UNREACHABLE.to_row();
    }
    last[2 * setup.observed + 1] = BetaCode::linear(1.0).to_row();
}

/// The buffers a step computes into when it is not kept for the replay.
struct StepBuffers {
    /// `[M, 2]`: E, [N b].
    hot: Vec<f64>,
    /// `[M, 2]`: W, ln [N beta].
    cold: Vec<f64>,
    /// `[n]`: b of step t + 1 (stochastic dynamics).
    linear: Vec<f64>,
}

/// Step t's slices of the replay columns: (E, [N b]) per outcome, the two
/// normalisers per state, b per state (empty for deterministic dynamics).
struct ReplayColumns<'a> {
    hot: &'a mut [f64],
    norms: &'a mut [f64],
    linear: &'a mut [f64],
}

impl<'a> ReplayColumns<'a> {
    /// Step t's slices of [`Backward`]'s tables, norms and betas.
    fn of_step(setup: &Setup<'_>, t: usize, [tables, norms, betas]: [&'a mut [f64]; 3]) -> Self {
        let (n, m) = (setup.mdp.n_states(), setup.outcomes.len());
        let linear = if setup.outcomes.nature().is_some() {
            &mut betas[t * n..(t + 1) * n]
        } else {
            &mut []
        };
        Self {
            hot: &mut tables[t * m * 2..(t + 1) * m * 2],
            norms: &mut norms[t * n * 2..(t + 1) * n * 2],
            linear,
        }
    }
}

/// One step of pass 1: stage 1 into the table (the replay column's or the
/// step buffer's), then every state's backup into `cur` (and its
/// normalisers into the replay column). Returns the step's [`Closing`] and
/// whether stage 1 stayed in linear scale.
fn backward_step(
    setup: &Setup<'_>,
    t: usize,
    scales: Scales,
    next: &[f64],
    cur: &mut [f64],
    replayed: Option<ReplayColumns<'_>>,
    buffers: &mut StepBuffers,
) -> (Closing, bool) {
    let step = setup.step();
    // Deterministic dynamics keep b in the table: their `linear` is empty
    // in the replay columns and unread in the buffers.
    let (hot, linear, norms) = match replayed {
        Some(columns) => (columns.hot, columns.linear, Some(columns.norms)),
        None => (&mut buffers.hot[..], &mut buffers.linear[..], None),
    };
    let all_linear = step.expectations(t, next, scales, linear, hot, &mut buffers.cold);
    let kernel = BackupKernel {
        step: &step,
        t,
        scales,
        table: Table {
            hot,
            cold: &buffers.cold,
        },
        // Rows of states not in A_t are left as they are: nothing reads them.
        bits: setup.layers.active_bits(t),
    };
    let identity = (Closing::default(), Closing::merge);
    let closing = match norms {
        Some(norms) => fold_blocks_of_two(
            cur,
            2,
            norms,
            2,
            |first, rows, norms| kernel.block(first, rows, Some(norms)),
            identity,
        ),
        None => fold_blocks_of_one(
            cur,
            2,
            |first, rows| kernel.block(first, rows, None),
            identity,
        ),
    };
    (closing, all_linear)
}

/// Stage 2 of pass 1 for one block of states.
struct BackupKernel<'a> {
    step: &'a StepInput<'a>,
    t: usize,
    scales: Scales,
    table: Table<'a>,
    bits: &'a [u64],
}

impl BackupKernel<'_> {
    /// Writes the backups of the block's states of A_t into `rows` (and
    /// their normalisers into `norms`), gathering what closes the step.
    #[inline(always)]
    fn block(&self, first: usize, rows: &mut [f64], norms: Option<&mut [f64]>) -> Closing {
        let range = (self.bits, first, rows.len() / 2);
        let mut out = BlockOut {
            rows,
            norms,
            closing: Closing::default(),
        };
        let (t, scales, table) = (self.t, self.scales, self.table);
        // pi, rho and the log path's terms per action (`StepInput::policy`).
        with_scratch(3 * self.step.mdp.n_actions(), |scratch| {
            self.step
                .backups(t, scales, table, range, &mut out, scratch, |out, s, b| {
                    out.take(s - first, &b)
                });
        });
        out.closing
    }
}

/// Where one block's backups go.
struct BlockOut<'a> {
    rows: &'a mut [f64],
    norms: Option<&'a mut [f64]>,
    closing: Closing,
}

impl BlockOut<'_> {
    /// Stores the backup of the block's `i`-th state.
    #[inline(always)]
    fn take(&mut self, i: usize, b: &Backup) {
        b.write(&mut self.rows[2 * i..2 * i + 2]);
        if let Some(norms) = &mut self.norms {
            (norms[2 * i], norms[2 * i + 1]) = (b.inverse_z, b.inverse_mass);
            self.closing.add_normalisers(b);
        }
        self.closing.add(b);
    }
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
