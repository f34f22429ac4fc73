//! How a step's numbers are held: the per-step shifts of the linear
//! scales, beta as one number per state ([`BetaCode`]), and the outcome
//! table's halves.

/// A step's outcome table, in two `[M, 2]` halves: (E, [N b]) per
/// outcome, which every pair reads, and (W, ln [N beta]), which only the
/// log path reads, so that the gathers of the linear path touch half as
/// many cache lines. E and [N b] are [`Scaled`] numbers; ln [N beta] is
/// read only where [N b] is not in linear scale.
#[derive(Clone, Copy)]
pub(crate) struct Table<'a> {
    /// `[M, 2]`: E, [N b].
    pub(crate) hot: &'a [f64],
    /// `[M, 2]`: W, ln [N beta].
    pub(crate) cold: &'a [f64],
}

impl Table<'_> {
    /// ln \[N beta_{t+1}\](i), from whichever form the table holds.
    #[inline]
    pub(crate) fn log_expected_beta(&self, i: usize, scales: Scales) -> f64 {
        let b = Scaled::read(self.hot[2 * i + 1]);
        if !b.is_linear() {
            self.cold[2 * i + 1]
        } else if b.get() > 0.0 {
            scales.beta + b.get().ln()
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// The per-step shifts of the linear scales, kept by pass 1 so that pass 2
/// recomputes bit-identical numbers.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Scales {
    /// c = max V_{t+1} over the states read at t + 1.
    pub(crate) value: f64,
    /// max ln beta_{t+1} over the same states: b = beta_{t+1} / exp(beta),
    /// and the shift of step t's beta codes ([`BetaCode`]).
    pub(crate) beta: f64,
    /// The shift of step t + 1's beta codes (its `beta`; 0 at t + 1 = H).
    pub(crate) next: f64,
}

impl Scales {
    /// The shifts from the maxima of V and ln beta over a step's states (0
    /// where there is none) and the shift of that step's beta codes.
    pub(crate) fn new(value: f64, beta: f64, next: f64) -> Self {
        Self {
            value: if value.is_finite() { value } else { 0.0 },
            beta: if beta.is_finite() { beta } else { 0.0 },
            next,
        }
    }
}

/// A linear-scale number of one step (b, a weight E, [N b], and the sums
/// of them) or the marker that it is too small for linear scale: NaN, which
/// every sum it enters carries, so one check per sum finds it. The same
/// bits as an `f64`: the outcome table and the step's b hold them raw, and
/// the hot sums add them raw; [`Scaled::read`] names what such a number
/// is where it is tested.
/// (`Default` is 0, for batch buffers.)
#[derive(Clone, Copy, Debug, Default)]
#[repr(transparent)]
pub(crate) struct Scaled(f64);

impl Scaled {
    /// Not in linear scale: the state takes the log path.
    pub(crate) const UNSCALED: Self = Self(f64::NAN);

    /// A number in linear scale.
    #[inline]
    pub(crate) fn new(x: f64) -> Self {
        Self(x)
    }

    /// `x` if it is at least `smallest`, else [`Scaled::UNSCALED`].
    #[inline]
    pub(crate) fn at_least(x: f64, smallest: f64) -> Self {
        if x >= smallest {
            Self(x)
        } else {
            Self::UNSCALED
        }
    }

    /// A number as a table or sum holds it.
    #[inline]
    pub(crate) fn read(raw: f64) -> Self {
        Self(raw)
    }

    /// Whether the number is in linear scale.
    #[inline]
    pub(crate) fn is_linear(self) -> bool {
        !self.0.is_nan()
    }

    /// The raw number (NaN where not in linear scale).
    #[inline]
    pub(crate) fn get(self) -> f64 {
        self.0
    }
}

/// beta_t(s) as a row of values holds it: one `f64`, same bits, so that a
/// row stays (V, beta) in 16 bytes and the common case needs no `ln` per
/// state and the next step no `exp`.
/// - code >= 0: linear, beta = exp(shift) code, with the step's shift
///   (code 0: s cannot reach s_0);
/// - code < 0: from the log path, ln beta = code + 1 (beta is a
///   probability, so ln beta - 1 is negative).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub(crate) struct BetaCode(f64);

impl BetaCode {
    /// beta = 0: the state cannot reach s_0.
    pub(crate) const UNREACHABLE: Self = Self(0.0);

    /// A linear number (beta / exp(shift), at least 0).
    #[inline]
    pub(crate) fn linear(b: f64) -> Self {
        debug_assert!(
            b >= 0.0 || b.is_nan(),
            "linear beta codes are not negative: {b}"
        );
        Self(b)
    }

    /// ln beta from the log path. ln pi = (Q - V) / tau is formed from
    /// separately rounded Q and V, so at huge |V| / tau the sum can round
    /// above 0: it is clamped there (NaN stays NaN) so that the code stays
    /// negative and is never read as linear.
    #[inline]
    pub(crate) fn from_log(log_beta: f64) -> Self {
        let log_beta = if log_beta > 0.0 { 0.0 } else { log_beta };
        Self(log_beta - 1.0)
    }

    /// The code a row holds.
    #[inline]
    pub(crate) fn read(row: f64) -> Self {
        Self(row)
    }

    /// What a row stores.
    #[inline]
    pub(crate) fn to_row(self) -> f64 {
        self.0
    }

    /// Whether the code holds ln beta (from the log path).
    #[inline]
    pub(crate) fn is_log(self) -> bool {
        self.0 < 0.0
    }

    /// The linear number (meaningful only where not [`BetaCode::is_log`]).
    #[inline]
    pub(crate) fn linear_part(self) -> f64 {
        self.0
    }

    /// ln beta of a code from the log path.
    #[inline]
    pub(crate) fn log_part(self) -> f64 {
        self.0 + 1.0
    }

    /// ln beta_t(s), given the shift of the step's linear numbers.
    #[inline]
    pub(crate) fn ln(self, shift: f64) -> f64 {
        if self.is_log() {
            self.log_part()
        } else {
            shift + self.0.ln()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_codes_decode_to_their_logarithm() {
        for x in [-1e300, -745.2, -1.0, -1e-20, 0.0] {
            // Exact to the rounding of x - 1.
            assert_eq!(BetaCode::from_log(x).ln(123.0), x - 1.0 + 1.0);
            assert!(BetaCode::from_log(x).is_log(), "{x}");
        }
        // Rounding above ln 1 is clamped, so the code still reads as a
        // logarithm.
        assert_eq!(BetaCode::from_log(3e-16).ln(5.0), 0.0);
        assert!(BetaCode::from_log(f64::NAN).ln(0.0).is_nan());
        // Linear codes carry the step's shift; 0 means unreachable.
        assert_eq!(BetaCode::linear(1.0).ln(-7.5), -7.5);
        assert_eq!(BetaCode::linear(0.5).ln(2.0), 2.0 + 0.5f64.ln());
        for zero in [0.0, -0.0, f64::NEG_INFINITY] {
            assert_eq!(BetaCode::read(zero).ln(3.0), f64::NEG_INFINITY, "{zero}");
        }
        // What a row holds reads back bit for bit.
        for code in [BetaCode::linear(0.25), BetaCode::from_log(-3.0)] {
            assert_eq!(
                BetaCode::read(code.to_row()).to_row().to_bits(),
                code.to_row().to_bits()
            );
        }
    }
}
