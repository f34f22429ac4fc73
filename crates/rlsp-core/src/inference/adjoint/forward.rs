//! Pass 2 of the adjoint gradient: the posterior marginals q_t and the value
//! adjoint nu_t carried forward along the posterior chain, t = 0..H-1 (see
//! the parent module and docs/model.md sections 3a.7 and 3a.8).
//!
//! [`Forward`] holds the pass's vectors and per-step buffers. Each step is
//! one of two kinds, with the same result to rounding:
//! - [`Forward::replayed_step`], for a step that stayed in linear scale in
//!   pass 1: two weights per state from pass 1's normalisers, summed per
//!   outcome against pass 1's outcome table (no `exp`, no `ln`);
//! - [`Forward::recomputed_step`], for any other step: the step's policy
//!   pi_t and posterior policy rho_t recomputed per pair, and per-pair flows
//!   summed per outcome.
//!
//! Both then send each outcome's flows on: to the next state for
//! deterministic dynamics, through nature's rows for stochastic ones.

use super::backward::{first_shift, Backward};
use super::workspace::{reuse, Setup, Workspace};
use crate::bitset;
use crate::inference::layers::Layers;
use crate::inference::scales::{BetaCode, Scaled, Scales, Table};
use crate::inference::step::StepInput;
use crate::parallel::{for_each_set_row, for_each_set_state};

/// Pass 2 in progress: q_t and nu_t, their next-step buffers, the step's
/// scratch and the running sum of nu, all taken from (and, by
/// [`Forward::finish`], given back to) the `Workspace`.
pub(super) struct Forward<'a, 'b> {
    setup: &'a Setup<'b>,
    back: &'a Backward,
    /// q_t, the posterior marginal of s_t.
    post: Vec<f64>,
    /// nu_t, the adjoint of V_t.
    nu: Vec<f64>,
    next_post: Vec<f64>,
    next_nu: Vec<f64>,
    /// sum_{k <= t} nu_k, the gradient's weights.
    total: Vec<f64>,
    /// The recomputed step's outcome table halves and linear-scale beta.
    hot: Vec<f64>,
    cold: Vec<f64>,
    linear: Vec<f64>,
    /// Per pair: [w_t(s,a) = pi_t nu_t + c_t, z_t(s,a) = q_t(s) rho_t(a|s)].
    flows: Vec<f64>,
    /// Per outcome (stochastic dynamics): [sum w, sum z, sum z / [N b]].
    sums: Vec<f64>,
    /// Per state, on replayed steps: [alpha_s, beta_s].
    weights: Vec<f64>,
    // Rows of these outside the step's states (outcomes, for `sums`) are
    // gathered too, so they must read as zero.
    flows_rows: Cleared,
    weights_rows: Cleared,
    sums_rows: Cleared,
}

impl<'a, 'b> Forward<'a, 'b> {
    /// Takes the buffers from `workspace` and sets q_0(s) = alpha_0(s)
    /// beta_0(s) / p and nu_0 = 0.
    pub(super) fn start(
        setup: &'a Setup<'b>,
        back: &'a Backward,
        workspace: &mut Workspace,
    ) -> Self {
        let n = setup.mdp.n_states();
        let na = setup.mdp.n_actions();
        let outcomes = setup.outcomes;
        let [mut post, mut nu, next_post, next_nu] =
            std::mem::take(&mut workspace.vectors).map(|mut v| reuse(&mut v, n));
        post.fill(0.0);
        let shift = first_shift(&back.scales);
        let log_p = back.log_likelihood;
        for s in bitset::ones(setup.layers.active_bits(0)) {
            post[s] = (setup.log_initial[s] + BetaCode::read(back.values[2 * s + 1]).ln(shift)
                - log_p)
                .exp();
        }
        nu.fill(0.0);
        let sums_len = if outcomes.nature().is_some() {
            outcomes.len() * 3
        } else {
            0
        };
        Self {
            setup,
            back,
            post,
            nu,
            next_post,
            next_nu,
            total: vec![0.0; n],
            hot: reuse(&mut workspace.hot, outcomes.len() * 2),
            cold: reuse(&mut workspace.cold, outcomes.len() * 2),
            linear: reuse(&mut workspace.linear, n),
            flows: reuse(&mut workspace.flows, n * na * 2),
            sums: reuse(&mut workspace.sums, sums_len),
            weights: reuse(&mut workspace.weights, n * 2),
            flows_rows: Cleared::new(Layers::active_bits),
            weights_rows: Cleared::new(Layers::active_bits),
            sums_rows: Cleared::new(Layers::outcome_bits),
        }
    }

    /// Step `t` replayed from pass 1: pi = E z_s^-1 and rho = pi [N b] /
    /// mass_s for every pair, so pair (s, a) sends into its outcome
    /// i = m(s, a) the flows w = pi nu + q (rho - pi) = E_i (alpha_s +
    /// [N b]_i beta_s) and z = q rho = E_i [N b]_i beta_s with alpha_s =
    /// (nu_s - q_s) / z_s and beta_s = q_s / (z_s mass_s): two numbers per
    /// state, summed per outcome. No exp, no ln, no per-pair array.
    pub(super) fn replayed_step(&mut self, t: usize) {
        let Self {
            setup,
            back,
            post,
            nu,
            next_post,
            next_nu,
            total,
            sums,
            weights,
            weights_rows,
            sums_rows,
            ..
        } = self;
        let (layers, outcomes) = (setup.layers, setup.outcomes);
        let n = setup.mdp.n_states();
        let n_outcomes = outcomes.len();
        let (post_t, nu_t) = (&*post, &*nu);
        weights_rows.prepare(weights, 2, layers, t);
        let norms = &back.norms[t * n * 2..(t + 1) * n * 2];
        let bits = layers.active_bits(t);
        for_each_set_state(weights, 2, total, 1, bits, 0, |s, out, sum, _| {
            let (q, v) = (post_t[s], nu_t[s]);
            let (inverse_z, inverse_mass) = (norms[2 * s], norms[2 * s + 1]);
            out[0] = (v - q) * inverse_z;
            out[1] = q * inverse_z * inverse_mass;
            sum[0] += v;
        });
        let (rows, _) = back.tables[t * n_outcomes * 2..(t + 1) * n_outcomes * 2].as_chunks::<2>();
        let weights = &*weights;
        // (sum w, sum z, sum z / [N b]) of outcome i
        let gather = |i: usize| {
            let (mut alpha, mut beta) = (0.0, 0.0);
            for &s in outcomes.states_into(i) {
                alpha += weights[2 * s as usize];
                beta += weights[2 * s as usize + 1];
            }
            let [e, b] = rows[i];
            (e * (alpha + b * beta), e * b * beta, e * beta)
        };
        send_to_outcomes(setup, t, (next_post, next_nu), (sums, sums_rows), gather);
        if let Some(nature) = outcomes.nature() {
            // Through nature's rows to the next states; a replayed step is
            // linear throughout, so q_{t+1}(s') = b(s') sum_i N(s'|i) z_i /
            // [N b]_i without branches.
            let (rows, _) = sums.as_chunks::<3>();
            let linear = &back.betas[t * n..(t + 1) * n];
            next_states(next_post, next_nu, layers.active_bits(t + 1), |s2| {
                let (index, probs, _) = nature.backward.full_row(s2);
                let (mut q, mut v) = (0.0, 0.0);
                for (&i, &p) in index.iter().zip(probs) {
                    let row = &rows[i as usize];
                    v += p * row[0];
                    q += p * row[2];
                }
                (v, linear[s2] * q)
            });
        }
    }

    /// Step `t` recomputed: the full backup per state and the flows per
    /// pair.
    pub(super) fn recomputed_step(&mut self, t: usize) {
        let Self {
            setup,
            back,
            post,
            nu,
            next_post,
            next_nu,
            total,
            hot,
            cold,
            linear,
            flows,
            sums,
            flows_rows,
            sums_rows,
            ..
        } = self;
        let (layers, outcomes) = (setup.layers, setup.outcomes);
        let n = setup.mdp.n_states();
        let na = setup.mdp.n_actions();
        let scales: Scales = back.scales[t];
        let next_values = &back.values[(t + 1) * 2 * n..(t + 2) * 2 * n];
        let (post_t, nu_t) = (&*post, &*nu);
        let step = setup.step();
        step.expectations(t, next_values, scales, linear, hot, cold);
        flows_rows.prepare(flows, 2 * na, layers, t);
        let recompute = Recompute {
            step,
            t,
            scales,
            table: Table { hot, cold },
        };
        recompute.pair_flows(post_t, nu_t, flows, total);
        let (flows, table) = (&*flows, recompute.table);
        let gather = |i: usize| {
            let (mut w, mut z) = (0.0, 0.0);
            for &sa in outcomes.pairs_into(i) {
                w += flows[2 * sa as usize];
                z += flows[2 * sa as usize + 1];
            }
            // z / [N b], the share of each next state being P b(s') times
            // this (NaN: not in linear scale)
            let b = table.hot[2 * i + 1];
            let ratio = if z == 0.0 {
                0.0
            } else if b > 0.0 {
                z / b
            } else {
                f64::NAN
            };
            (w, z, ratio)
        };
        send_to_outcomes(setup, t, (next_post, next_nu), (sums, sums_rows), gather);
        recompute.through_nature(sums, linear, next_values, (next_post, next_nu));
    }

    /// Makes step t + 1's vectors the current ones. Rows of q_{t+1} and
    /// nu_{t+1} outside A_{t+1} are stale and never read.
    pub(super) fn advance(&mut self) {
        std::mem::swap(&mut self.post, &mut self.next_post);
        std::mem::swap(&mut self.nu, &mut self.next_nu);
    }

    /// Asserts sum_s q_t(s) = 1 and sum_s nu_t(s) = 0 over A_t, the
    /// invariants docs/model.md 3a.2 states (up to rounding: 1e-9, and 1e-9
    /// times the largest |nu_t(s)| for the sum of terms of both signs).
    #[cfg(debug_assertions)]
    pub(super) fn check_conservation(&self, t: usize) {
        let (mut mass, mut flow, mut largest) = (0.0, 0.0, 0.0f64);
        for s in bitset::ones(self.setup.layers.active_bits(t)) {
            mass += self.post[s];
            flow += self.nu[s];
            largest = largest.max(self.nu[s].abs());
        }
        debug_assert!((mass - 1.0).abs() < 1e-9, "sum_s q_{t}(s) = {mass}, not 1");
        debug_assert!(
            flow.abs() <= 1e-9 * largest.max(1.0),
            "sum_s nu_{t}(s) = {flow}, not 0 (largest term {largest})"
        );
    }

    /// sum_{k=1..H} nu_k, with the buffers handed back to `workspace`.
    pub(super) fn finish(self, workspace: &mut Workspace) -> Vec<f64> {
        let Self {
            setup,
            post,
            nu,
            next_post,
            next_nu,
            mut total,
            hot,
            cold,
            linear,
            flows,
            sums,
            weights,
            ..
        } = self;
        // Each step added nu_t into `total` (nu_0 = 0); the last one is left.
        for s in bitset::ones(setup.layers.active_bits(setup.horizon)) {
            total[s] += nu[s];
        }
        // The posterior chain must end on s_0 with all its mass.
        debug_assert!(
            (post[setup.observed] - 1.0).abs() < 1e-6,
            "{}",
            post[setup.observed]
        );
        workspace.hot = hot;
        workspace.cold = cold;
        workspace.linear = linear;
        workspace.flows = flows;
        workspace.weights = weights;
        workspace.sums = sums;
        workspace.vectors = [post, nu, next_post, next_nu];
        total
    }
}
/// q_{t+1} and nu_{t+1} on the states of `bits` from `flow(s') = (nu, q)`.
fn next_states(
    post: &mut [f64],
    nu: &mut [f64],
    bits: &[u64],
    flow: impl Fn(usize) -> (f64, f64) + Sync,
) {
    for_each_set_state(post, 1, nu, 1, bits, 0, |s2, q, v, _| {
        (v[0], q[0]) = flow(s2);
    });
}

/// Where step `t`'s per-outcome flows `flow(i)` = (sum w, sum z,
/// sum z / [N b]) go: for deterministic dynamics an outcome is the next
/// state, so (w, z) are nu_{t+1} and q_{t+1} there; for stochastic ones
/// they fill `sums` for nature's rows.
fn send_to_outcomes(
    setup: &Setup<'_>,
    t: usize,
    (next_post, next_nu): (&mut [f64], &mut [f64]),
    (sums, sums_rows): (&mut [f64], &mut Cleared),
    flow: impl Fn(usize) -> (f64, f64, f64) + Sync,
) {
    let layers = setup.layers;
    match setup.outcomes.nature() {
        None => next_states(next_post, next_nu, layers.active_bits(t + 1), |s2| {
            let (w, z, _) = flow(s2);
            (w, z)
        }),
        Some(_) => {
            sums_rows.prepare(sums, 3, layers, t);
            for_each_set_row(sums, 3, layers.outcome_bits(t), 0, |i, out, _| {
                (out[0], out[1], out[2]) = flow(i);
            });
        }
    }
}

/// Tracks which step's rows a buffer holds, for a buffer whose rows outside
/// the step's set must read as zero: it is zeroed on first use in a
/// gradient (never, if no step uses it), then only the rows that left the
/// set are cleared.
struct Cleared {
    last: Option<usize>,
    bits: for<'a> fn(&'a Layers, usize) -> &'a [u64],
}

impl Cleared {
    fn new(bits: for<'a> fn(&'a Layers, usize) -> &'a [u64]) -> Self {
        Self { last: None, bits }
    }

    /// Makes `buffer` (rows of `width`) ready for step `t`.
    fn prepare(&mut self, buffer: &mut [f64], width: usize, layers: &Layers, t: usize) {
        match self.last {
            None => buffer.fill(0.0),
            Some(before) => {
                let (before, now) = ((self.bits)(layers, before), (self.bits)(layers, t));
                for (w, (&b, &a)) in before.iter().zip(now).enumerate() {
                    bitset::for_each_in_word(64 * w, b & !a, |s| {
                        buffer[s * width..(s + 1) * width].fill(0.0);
                    });
                }
            }
        }
        self.last = Some(t);
    }
}

/// A recomputed step of pass 2: stage 1 done into `table`, the per-pair
/// policy formed again per state.
struct Recompute<'a> {
    step: StepInput<'a>,
    t: usize,
    scales: Scales,
    table: Table<'a>,
}

impl Recompute<'_> {
    /// Per pair of A_t's states, into `flows` (`[n, 2 |A|]`):
    /// pi_t(a|s) nu_t(s) + c_t(s,a) with c_t = q_t(s) (rho_t - pi_t), and
    /// q_t(s) rho_t(a|s); adds nu_t into `total`.
    fn pair_flows(&self, post: &[f64], nu: &[f64], flows: &mut [f64], total: &mut [f64]) {
        let (t, scales, table) = (self.t, self.scales, self.table);
        let na = self.step.mdp.n_actions();
        let bits = self.step.layers.active_bits(t);
        for_each_set_state(
            flows,
            2 * na,
            total,
            1,
            bits,
            3 * na,
            |s, out, sum, scratch| {
                let (q, v) = (post[s], nu[s]);
                sum[0] += v;
                if q == 0.0 && v == 0.0 {
                    out.fill(0.0);
                    return;
                }
                self.step.policy(t, s, scales, table, scratch);
                let (pi, rho) = scratch.split_at(na);
                for (pair, (&pi, &rho)) in out.chunks_exact_mut(2).zip(pi.iter().zip(rho)) {
                    pair[0] = pi * v + q * (rho - pi);
                    pair[1] = q * rho;
                }
            },
        );
    }

    /// Stochastic dynamics: the outcome `sums` (w, z, z / [N b]) through
    /// nature's rows into q_{t+1} and nu_{t+1}, in linear scale where b
    /// and the ratio are, else from ln beta. Nothing to do for
    /// deterministic dynamics, whose outcomes are the next states.
    fn through_nature(
        &self,
        sums: &[f64],
        linear: &[f64],
        next_values: &[f64],
        (next_post, next_nu): (&mut [f64], &mut [f64]),
    ) {
        let Some(nature) = self.step.outcomes.nature() else {
            return;
        };
        let (scales, table) = (self.scales, self.table);
        let bits = self.step.layers.active_bits(self.t + 1);
        next_states(next_post, next_nu, bits, |s2| {
            let (index, probs, log_probs) = nature.backward.full_row(s2);
            let b = linear[s2];
            let (mut q, mut v) = (0.0, 0.0);
            for k in 0..index.len() {
                let i = index[k] as usize;
                let (w, z, ratio) = (sums[3 * i], sums[3 * i + 1], sums[3 * i + 2]);
                v += probs[k] * w;
                if z == 0.0 {
                    continue;
                }
                // q_t rho_t P(s'|s,a) beta_{t+1}(s') / [P beta_{t+1}](s,a)
                q += if !ratio.is_nan() && Scaled::read(b).is_linear() {
                    probs[k] * b * ratio
                } else {
                    z * (log_probs[k] + BetaCode::read(next_values[2 * s2 + 1]).ln(scales.next)
                        - table.log_expected_beta(i, scales))
                    .exp()
                };
            }
            (v, q)
        });
    }
}
