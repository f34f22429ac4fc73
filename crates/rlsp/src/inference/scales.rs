//! How a step's numbers are held: the per-step shifts of the linear
//! scales, beta as one number per state, and the outcome table's halves.

/// A step's outcome table, in two `[M, 2]` halves: (E, [N b]) per
/// outcome, which every pair reads, and (W, ln [N beta]), which only the
/// log path reads, so that the gathers of the linear path touch half as
/// many cache lines. [N b] is NaN where not linear; ln [N beta] is read
/// only there.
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
        let b = self.hot[2 * i + 1];
        if b.is_nan() {
            self.cold[2 * i + 1]
        } else if b > 0.0 {
            scales.beta + b.ln()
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
    /// and the shift of step t's beta numbers ([`log_beta`]).
    pub(crate) beta: f64,
    /// The shift of step t + 1's beta numbers (its `beta`; 0 at t + 1 = H).
    pub(crate) next: f64,
}

impl Scales {
    /// The shifts from the maxima of V and ln beta over a step's states (0
    /// where there is none) and the shift of that step's beta numbers.
    pub(crate) fn new(value: f64, beta: f64, next: f64) -> Self {
        Self {
            value: if value.is_finite() { value } else { 0.0 },
            beta: if beta.is_finite() { beta } else { 0.0 },
            next,
        }
    }
}

/// ln beta_t(s) from the number a row holds for it, `lambda`, and the
/// step's shift: beta is kept as one number per state, linear where the
/// step stayed in linear scale, so that the common case needs no `ln` per
/// state and the next step no `exp`:
/// - lambda >= 0: beta = exp(shift) lambda (lambda = 0: s cannot reach s_0);
/// - lambda < 0: ln beta = lambda + 1 (the log path's result; beta is a
///   probability, so ln beta - 1 is negative).
#[inline]
pub(crate) fn log_beta(lambda: f64, shift: f64) -> f64 {
    if lambda < 0.0 {
        log_of_log_form(lambda)
    } else {
        shift + lambda.ln()
    }
}

/// The row number of a ln beta from the log path (see [`log_beta`]).
/// beta is a probability, but ln pi = (Q - V) / tau is formed from
/// separately rounded Q and V, so at huge |V| / tau the sum can round
/// above 0: it is clamped there (NaN stays NaN) so that the number stays
/// negative and is never read as linear.
#[inline]
pub(crate) fn log_form(log_beta: f64) -> f64 {
    let log_beta = if log_beta > 0.0 { 0.0 } else { log_beta };
    log_beta - 1.0
}

/// ln beta of a row number below zero (the inverse of [`log_form`]).
#[inline]
pub(crate) fn log_of_log_form(lambda: f64) -> f64 {
    lambda + 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_numbers_decode_to_their_logarithm() {
        for x in [-1e300, -745.2, -1.0, -1e-20, 0.0] {
            // Exact to the rounding of x - 1.
            assert_eq!(log_beta(log_form(x), 123.0), x - 1.0 + 1.0);
            assert!(log_form(x) < 0.0, "{x}");
        }
        // Rounding above ln 1 is clamped, so the number still reads as a
        // logarithm.
        assert_eq!(log_beta(log_form(3e-16), 5.0), 0.0);
        assert!(log_beta(log_form(f64::NAN), 0.0).is_nan());
        // Linear numbers carry the step's shift; 0 means unreachable.
        assert_eq!(log_beta(1.0, -7.5), -7.5);
        assert_eq!(log_beta(0.5, 2.0), 2.0 + 0.5f64.ln());
        for zero in [0.0, -0.0, f64::NEG_INFINITY] {
            assert_eq!(log_beta(zero, 3.0), f64::NEG_INFINITY, "{zero}");
        }
    }
}
