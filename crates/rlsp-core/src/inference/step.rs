//! One step of the backward recursion, shared by both adjoint passes.
//!
//! Step t reads step t + 1's (V_{t+1}, beta_{t+1}) rows (beta as one
//! [`BetaCode`]) in two stages:
//! 1. per outcome i of [`Outcomes`] (a successor state, for deterministic
//!    dynamics): W(i) = E_N[V_{t+1}], its linear-scale soft-max weight
//!    E(i) = exp((W(i) - c) / tau) with c = max V_{t+1}, and
//!    \[N beta_{t+1}\](i), in linear scale b = beta / exp(max ln beta) where
//!    that is exact enough, else as a logarithm;
//! 2. per state: pi_t(a|s) = E(m(s,a)) / sum_a' E(m(s,a')),
//!    V_t(s) = r(s) + c + tau ln sum_a E(m(s,a)), and where s can still
//!    reach s_0 the posterior policy
//!    rho_t(a|s) = pi_t(a|s) \[P beta_{t+1}\](s,a) / beta_t(s) and beta_t(s).
//!
//! Where everything is in linear scale, stage 2 needs only two sums per
//! state, z = sum_a E and y = sum_a E [N b] ([`StepInput::sums`],
//! [`StepInput::backup`]);
//! pi and rho follow from them and are formed only where the second pass
//! recomputes a step. beta_t(s) is then kept as the linear number y / z
//! ([`BetaCode::linear`]), which the next step only rescales. So the only `exp`
//! are one per outcome, the only `ln` one per state, both vectorised 64 at
//! a time ([`crate::simd_math`]), and every pair costs a gather, an add and
//! a multiply. A weight more than e^600 below the
//! step's maximum would lose precision (or underflow) in linear scale:
//! it is marked [`Scaled::UNSCALED`] and every state touching one takes the exact
//! log-sum-exp path, which forms rho from ln pi = (Q - V) / tau, so beta
//! and rho keep full precision at any horizon or reward scale (pi itself
//! may round to zero there, which changes no sum it enters by more than
//! 1e-308 of that sum).

use super::layers::Layers;
use super::outcomes::Outcomes;
use super::scales::{BetaCode, Scaled, Scales, Table};
use crate::bitset;
use crate::mdp::TabularMdp;
use crate::parallel::{batched, fold_blocks_of_one, fold_blocks_of_two};
use crate::simd_math::{exp_into, ln_into};

/// How far below the step's maximum a linear-scale number may lie: with
/// transition probabilities of at least [`MIN_SCALED_PROBABILITY`], every
/// product stays above 1e-290, far from subnormal numbers.
const SCALED_RANGE: f64 = 600.0;
/// Below this transition probability beta stays in log space throughout.
const MIN_SCALED_PROBABILITY: f64 = 1e-30;
/// The smallest sum_a pi(a|s) \[P b\](s,a) (and sum_a E [P b]) the linear
/// path accepts: a term lost to underflow is then below 1e-27 of the sum.
const MIN_LINEAR_MASS: f64 = 1e-280;

/// How step t + 1's beta codes become step t's linear b.
#[derive(Clone, Copy)]
struct Rescale {
    /// Whether the MDP's probabilities allow linear scale at all.
    scaled: bool,
    /// exp(shift_{t+1} - max ln beta_{t+1}).
    factor: f64,
    /// e^-600: a b or weight E below it is [`Scaled::UNSCALED`].
    smallest: f64,
}

/// The two sums of stage 2 for one state ([`StepInput::sums`]).
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    /// sum_a E(m(s,a)); unscaled if some E is.
    z: Scaled,
    /// sum_a E(m(s,a)) [N b](m(s,a)); unscaled if some number is.
    y: Scaled,
}

/// One state's backup.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Backup {
    /// V_t(s).
    pub(crate) value: f64,
    /// beta_t(s), as a row holds it.
    pub(crate) beta: BetaCode,
    /// 1 / sum_a E(m(s,a)), NaN if V_t(s) took the log path.
    pub(crate) inverse_z: f64,
    /// 1 / sum_a pi [N b], 0 where s cannot reach s_0, NaN if ln beta took
    /// the log path.
    pub(crate) inverse_mass: f64,
}

impl Backup {
    /// A state that cannot reach s_0 from step t: beta = 0.
    #[inline]
    fn unreachable(value: f64, inverse_z: f64) -> Self {
        Self {
            value,
            beta: BetaCode::UNREACHABLE,
            inverse_z,
            inverse_mass: 0.0,
        }
    }

    /// The linear path's result, beta_t(s) = `mass` (sum_a pi [N b], in
    /// the step's scale), or `None` where the mass is too small for linear
    /// scale ([`MIN_LINEAR_MASS`]). Both [`StepInput::backup`] and
    /// [`StepInput::policy`] end here, so they accept and encode alike.
    #[inline]
    fn linear(value: f64, inverse_z: f64, mass: f64) -> Option<Self> {
        (mass >= MIN_LINEAR_MASS).then(|| Self {
            value,
            beta: BetaCode::linear(mass),
            inverse_z,
            inverse_mass: 1.0 / mass,
        })
    }

    /// Writes (V, beta) into a `[2]` row.
    #[inline]
    pub(crate) fn write(self, out: &mut [f64]) {
        (out[0], out[1]) = (self.value, self.beta.to_row());
    }
}

/// What one step needs besides the next step's numbers.
pub(crate) struct StepInput<'a> {
    pub(crate) mdp: &'a TabularMdp,
    pub(crate) outcomes: &'a Outcomes,
    pub(crate) layers: &'a Layers,
    pub(crate) reward: &'a [f64],
    pub(crate) temperature: f64,
}

impl StepInput<'_> {
    /// The linear-scale shifts for step `t` from step t + 1's `[n, 2]`
    /// (V, beta) rows, whose beta codes have shift `shift`.
    pub(crate) fn scales(&self, t: usize, next: &[f64], shift: f64) -> Scales {
        let (mut value, mut beta) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for s in bitset::ones(self.layers.active_bits(t + 1)) {
            value = value.max(next[2 * s]);
            beta = beta.max(BetaCode::read(next[2 * s + 1]).ln(shift));
        }
        Scales::new(value, beta, shift)
    }

    /// b = beta_{t+1} / exp(max ln beta_{t+1}) for step `t` from the code
    /// a row of step t + 1 holds, or [`Scaled::UNSCALED`].
    #[inline]
    fn linear_beta(&self, code: BetaCode, scales: Scales, rescale: Rescale) -> Scaled {
        let raw = code.to_row();
        if raw == 0.0 || raw == f64::NEG_INFINITY {
            Scaled::new(0.0)
        } else if !rescale.scaled {
            Scaled::UNSCALED
        } else if !code.is_log() {
            // Linear codes only change scale: one multiplication each.
            Scaled::at_least(code.linear_part() * rescale.factor, rescale.smallest)
        } else {
            let x = code.ln(scales.next) - scales.beta;
            if x >= -SCALED_RANGE {
                Scaled::new(x.exp())
            } else {
                Scaled::UNSCALED
            }
        }
    }

    /// Stage 1 for step `t`: the outcome [`Table`]'s halves and, for
    /// stochastic dynamics, b(s) for the states of step t + 1 into `linear`
    /// (`[n]`, other entries untouched; deterministic dynamics keep b in the
    /// table). Rows no state of step t reads are left untouched. Returns
    /// whether every number is in linear scale.
    pub(crate) fn expectations(
        &self,
        t: usize,
        next: &[f64],
        scales: Scales,
        linear: &mut [f64],
        hot: &mut [f64],
        cold: &mut [f64],
    ) -> bool {
        let rescale = Rescale {
            scaled: self.mdp.min_probability() >= MIN_SCALED_PROBABILITY,
            factor: (scales.next - scales.beta).exp(),
            smallest: (-SCALED_RANGE).exp(),
        };
        match self.outcomes.nature() {
            None => {
                let bits = self.layers.active_bits(t + 1);
                self.fill_table(hot, cold, bits, (scales, rescale), |i| {
                    let (v, code) = (next[2 * i], BetaCode::read(next[2 * i + 1]));
                    let b = self.linear_beta(code, scales, rescale);
                    if !b.is_linear() {
                        (Scaled::UNSCALED, v, code.ln(scales.next))
                    } else {
                        (b, v, f64::NAN)
                    }
                })
            }
            Some(nature) => {
                let bits = self.layers.active_bits(t + 1);
                let all_linear = fold_blocks_of_one(
                    linear,
                    1,
                    |first, chunk| {
                        let mut all = true;
                        bitset::for_each_in(bits, first, chunk.len(), |s| {
                            let b =
                                self.linear_beta(BetaCode::read(next[2 * s + 1]), scales, rescale);
                            chunk[s - first] = b.get();
                            all &= b.is_linear();
                        });
                        all
                    },
                    (true, |a, b| a && b),
                );
                let linear = &*linear;
                let bits = self.layers.outcome_bits(t);
                let table_linear = self.fill_table(hot, cold, bits, (scales, rescale), |i| {
                    let (index, probs, log_probs) = nature.forward.full_row(i);
                    let (mut v, mut b) = (0.0, 0.0);
                    for (&s2, &p) in index.iter().zip(probs) {
                        let s2 = s2 as usize;
                        v += p * next[2 * s2];
                        b += p * linear[s2];
                    }
                    let b = Scaled::read(b);
                    if b.is_linear() {
                        (b, v, f64::NAN)
                    } else {
                        let log_b = log_sum(index.iter().zip(log_probs).map(|(&s2, &lp)| {
                            lp + BetaCode::read(next[2 * s2 as usize + 1]).ln(scales.next)
                        }));
                        (Scaled::UNSCALED, v, log_b)
                    }
                });
                all_linear && table_linear
            }
        }
    }

    /// The outcome rows of `bits`: `row(i)` returns ([N b], W,
    /// ln [N beta]); the weights E = exp((W - c) / tau) then go through one
    /// vectorised `exp` per 64 rows. Returns whether every E and [N b] is
    /// in linear scale.
    fn fill_table(
        &self,
        hot: &mut [f64],
        cold: &mut [f64],
        bits: &[u64],
        (scales, rescale): (Scales, Rescale),
        row: impl Fn(usize) -> (Scaled, f64, f64) + Sync,
    ) -> bool {
        let (c, tau, smallest) = (scales.value, self.temperature, rescale.smallest);
        let block = |first: usize, hot: &mut [f64], cold: &mut [f64]| {
            let len = hot.len() / 2;
            let mut out = (hot, cold, true);
            batched(
                &mut out,
                bits,
                first,
                len,
                exp_into,
                |(hot, cold, _), i| {
                    let (b, w, log_b) = row(i);
                    let k = 2 * (i - first);
                    (hot[k + 1], cold[k], cold[k + 1]) = (b.get(), w, log_b);
                    ((w - c) / tau, b.is_linear())
                },
                |(hot, _, all), i, b_linear, e| {
                    let e = Scaled::at_least(e, smallest);
                    hot[2 * (i - first)] = e.get();
                    *all &= b_linear & e.is_linear();
                },
            );
            out.2
        };
        fold_blocks_of_two(hot, 2, cold, 2, block, (true, |a, b| a && b))
    }

    /// Stage 2a for state `s`: z = sum_a E(m(s,a)) and
    /// y = sum_a E(m(s,a)) [N b](m(s,a)), from which, where every weight is
    /// in linear scale, V_t(s) and beta_t(s) follow ([`StepInput::backup`])
    /// without the per-pair policy, since pi = E / z and
    /// rho = pi [N b] / (y / z).
    #[inline]
    fn sums(&self, s: usize, hot: &[f64]) -> Sums {
        let na = self.mdp.n_actions();
        let (rows, _) = hot.as_chunks::<2>();
        let (mut z, mut y) = (0.0, 0.0);
        for &m in &self.outcomes.moves()[s * na..(s + 1) * na] {
            let [e, b] = rows[m as usize];
            z += e;
            y += e * b;
        }
        Sums {
            z: Scaled::read(z),
            y: Scaled::read(y),
        }
    }

    /// Stage 2b for state `s` at step `t` from its [`Sums`] and ln z.
    /// `None` where some number is not in linear scale or y falls below
    /// [`MIN_LINEAR_MASS`]: [`StepInput::policy`] then takes the log path.
    #[inline]
    fn backup(&self, t: usize, s: usize, scales: Scales, sums: Sums, ln_z: f64) -> Option<Backup> {
        if !sums.z.is_linear() {
            return None;
        }
        let inverse_z = 1.0 / sums.z.get();
        let value = self.soft_value(s, scales.value, ln_z);
        if !self.layers.reaches(t, s) {
            return Some(Backup::unreachable(value, inverse_z));
        }
        // y itself must be a normal number: the replay divides q by it.
        let y = sums.y.get();
        if y.is_nan() || y < MIN_LINEAR_MASS {
            return None;
        }
        Backup::linear(value, inverse_z, y * inverse_z)
    }

    /// V_t(s) = r(s) + shift + tau ln sum, the soft maximum over actions of
    /// Q_t(s, .) with `sum` = sum_a exp((Q_t(s, a) - r(s) - shift) / tau):
    /// the linear path's shift is max V_{t+1}, the log path's the largest
    /// E[V_{t+1}] of s's actions.
    #[inline]
    fn soft_value(&self, s: usize, shift: f64, ln_sum: f64) -> f64 {
        self.reward[s] + shift + self.temperature * ln_sum
    }

    /// Stage 2 for the states of `bits` among rows `first..first + len`:
    /// `write(out, s, backup)` stores each state's [`Backup`] through
    /// `out`, with one vectorised `ln` per 64 states for V and the log path
    /// ([`StepInput::policy`], using `scratch`) where [`StepInput::backup`]
    /// declines.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn backups<C: ?Sized>(
        &self,
        t: usize,
        scales: Scales,
        table: Table<'_>,
        (bits, first, len): (&[u64], usize, usize),
        out: &mut C,
        scratch: &mut [f64],
        write: impl Fn(&mut C, usize, Backup),
    ) {
        let mut ctx = (out, scratch);
        batched(
            &mut ctx,
            bits,
            first,
            len,
            ln_into,
            |_, s| {
                let sums = self.sums(s, table.hot);
                // ln 1 where the sum is not used, to keep the batch in range
                (
                    if sums.z.is_linear() {
                        sums.z.get()
                    } else {
                        1.0
                    },
                    sums,
                )
            },
            |(out, scratch), s, sums, ln_z| {
                let backup = self
                    .backup(t, s, scales, sums, ln_z)
                    .unwrap_or_else(|| self.policy(t, s, scales, table, scratch));
                write(out, s, backup);
            },
        );
    }

    /// Stage 2 for state `s` at step `t`: writes pi_t(.|s) and rho_t(.|s)
    /// into the first two thirds of `rows` (`3 |A|` numbers, the last third
    /// scratch).
    #[inline]
    pub(crate) fn policy(
        &self,
        t: usize,
        s: usize,
        scales: Scales,
        table: Table<'_>,
        rows: &mut [f64],
    ) -> Backup {
        let na = self.mdp.n_actions();
        let (pi, rest) = rows.split_at_mut(na);
        let (rho, terms) = rest.split_at_mut(na);
        let tau = self.temperature;
        let moves = &self.outcomes.moves()[s * na..(s + 1) * na];
        let (rows, _) = table.hot.as_chunks::<2>();
        let value_of = |a: usize| table.cold[2 * moves[a] as usize];
        // One gather per pair: E into pi, [N b] into rho until they are
        // normalised.
        let mut z = 0.0;
        let mut linear = true;
        for ((p, r), &m) in pi.iter_mut().zip(rho.iter_mut()).zip(moves) {
            let row = &rows[m as usize];
            linear &= Scaled::read(row[0]).is_linear();
            (*p, *r) = (row[0], row[1]);
            z += row[0];
        }
        let mut inverse_z = f64::NAN;
        let value = if linear {
            // One division per state: the divides were half of this
            // function's time.
            inverse_z = 1.0 / z;
            for p in pi.iter_mut() {
                *p *= inverse_z;
            }
            self.soft_value(s, scales.value, z.ln())
        } else {
            // V_t(s) = tau ln sum_a exp(Q_t(s,a) / tau), from the largest Q
            let max = (0..na).map(value_of).fold(f64::NEG_INFINITY, f64::max);
            let mut total = 0.0;
            for (a, p) in pi.iter_mut().enumerate() {
                *p = ((value_of(a) - max) / tau).exp();
                total += *p;
            }
            for p in pi.iter_mut() {
                *p /= total;
            }
            self.soft_value(s, max, total.ln())
        };
        if !self.layers.reaches(t, s) {
            rho.fill(0.0);
            return Backup::unreachable(value, inverse_z);
        }
        // beta_t(s) = sum_a pi_t(a|s) [P beta_{t+1}](s,a); rho_t is the
        // normalised summand.
        let mut mass = 0.0;
        let mut linear = true;
        for (&p, &b) in pi.iter().zip(rho.iter()) {
            linear &= Scaled::read(b).is_linear();
            mass += p * b;
        }
        if let Some(backup) = linear
            .then(|| Backup::linear(value, inverse_z, mass))
            .flatten()
        {
            for (&p, r) in pi.iter().zip(rho.iter_mut()) {
                *r = p * *r * backup.inverse_mass;
            }
            return backup;
        }
        let ln_beta = self.log_rho(s, value, scales, table, rho, terms);
        Backup {
            value,
            beta: BetaCode::from_log(ln_beta),
            inverse_z: f64::NAN,
            inverse_mass: f64::NAN,
        }
    }

    /// The log path of [`StepInput::policy`] for state `s` with value V_t(s):
    /// rho_t(.|s) into `rho` from ln pi = (Q - V) / tau, exact even where pi
    /// underflows (an s_0 reachable only through such actions), `terms`
    /// scratch; returns ln beta_t(s).
    fn log_rho(
        &self,
        s: usize,
        value: f64,
        scales: Scales,
        table: Table<'_>,
        rho: &mut [f64],
        terms: &mut [f64],
    ) -> f64 {
        let na = self.mdp.n_actions();
        let moves = &self.outcomes.moves()[s * na..(s + 1) * na];
        let (reward, tau) = (self.reward[s], self.temperature);
        let mut best = f64::NEG_INFINITY;
        for (term, &m) in terms.iter_mut().zip(moves) {
            let to_go = table.log_expected_beta(m as usize, scales);
            *term = (reward + table.cold[2 * m as usize] - value) / tau + to_go;
            best = best.max(*term);
        }
        if best == f64::NEG_INFINITY {
            rho.fill(0.0);
            return best;
        }
        let mut sum = 0.0;
        for (r, &term) in rho.iter_mut().zip(terms.iter()) {
            *r = (term - best).exp();
            sum += *r;
        }
        for r in rho.iter_mut() {
            *r /= sum;
        }
        best + sum.ln()
    }
}

/// ln sum_i exp(x_i), from the largest term.
pub(crate) fn log_sum(xs: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = xs.clone().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + xs.map(|x| (x - max).exp()).sum::<f64>().ln()
}
