//! Linear-scale arithmetic where it is exact enough: the backward message
//! rescaled per step, and fast division for predecessor indices.

use crate::mdp::TabularMdp;

/// b(s) = beta_{t+1}(s) / exp(c) with c = max_s ln beta_{t+1}(s), so that
/// [P beta_{t+1}](s, a) = exp(c) sum_s' P(s'|s,a) b(s') and the posterior
/// policy rho_t(a|s) = pi_t(a|s) [P b](s,a) / sum_a' pi_t(a'|s) [P b](s,a')
/// need no `exp` or `ln` per pair or per transition. Entries whose ln beta lies
/// more than [`SCALED_RANGE`] below c would lose precision in linear scale;
/// they are marked [`UNSCALED`] and every row touching one takes the exact
/// log-sum-exp path instead.
#[derive(Default)]
pub(crate) struct ScaledBeta {
    pub(crate) values: Vec<f64>,
    pub(crate) scale: f64,
}

/// How far below the largest ln beta a linear-scale entry may lie: with
/// transition probabilities of at least [`MIN_SCALED_PROBABILITY`] every
/// product p b stays above 1e-290, far from subnormal numbers.
pub(crate) const SCALED_RANGE: f64 = 600.0;
const MIN_SCALED_PROBABILITY: f64 = 1e-30;
/// The smallest sum_a pi(a|s) [P b](s,a) the linear path accepts.
pub(crate) const MIN_LINEAR_MASS: f64 = 1e-280;
/// Marks an entry of [`ScaledBeta`] too small for linear scale.
pub(crate) const UNSCALED: f64 = -1.0;

impl ScaledBeta {
    /// Refills from the `[n, 2]` (V, ln beta) rows of one step, reusing the
    /// buffer; left empty (every row on the log-space path) when some
    /// transition probability is below [`MIN_SCALED_PROBABILITY`].
    pub(crate) fn refill(&mut self, mdp: &TabularMdp, values: &[f64]) {
        self.values.clear();
        if mdp.min_probability() < MIN_SCALED_PROBABILITY {
            return;
        }
        let log_beta = || values.iter().skip(1).step_by(2);
        let scale = log_beta().copied().fold(f64::NEG_INFINITY, f64::max);
        self.scale = scale;
        self.values.extend(log_beta().map(|&lb| {
            if lb == f64::NEG_INFINITY {
                0.0
            } else if lb < scale - SCALED_RANGE {
                UNSCALED
            } else {
                (lb - scale).exp()
            }
        }));
    }
}

/// Exact division of 32-bit numbers by a fixed divisor, by one 128-bit
/// multiplication and a shift (Granlund and Montgomery's round-up method):
/// the gather turns each predecessor pair index into its state this way
/// instead of a hardware division per transition.
#[derive(Clone, Copy)]
pub(crate) struct Divisor {
    magic: u128,
    shift: u32,
}

impl Divisor {
    pub(crate) fn new(d: u32) -> Self {
        assert!(d > 0);
        let ell = 32 - (d - 1).leading_zeros();
        let shift = 32 + ell;
        Self {
            magic: (1u128 << shift) / u128::from(d) + 1,
            shift,
        }
    }

    #[inline(always)]
    pub(crate) fn quotient(&self, x: u32) -> usize {
        ((u128::from(x) * self.magic) >> self.shift) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::Divisor;

    #[test]
    fn divisor_is_exact_for_every_32_bit_numerator_shape() {
        for d in 1..=64u32 {
            let div = Divisor::new(d);
            let probes = (0..5000u32)
                .chain((0..5000u32).map(|k| u32::MAX - k))
                .chain((1..2000u32).flat_map(|k| [k * d - 1, k * d, k * d + 1]));
            for x in probes {
                assert_eq!(div.quotient(x), (x / d) as usize, "{x} / {d}");
            }
        }
    }
}
