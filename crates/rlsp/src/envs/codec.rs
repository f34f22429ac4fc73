//! The one mixed-radix state codec the environments share: a state is a
//! tuple of variables (the agent's cell, a bit mask of intact vases, ...),
//! variable i in `0..radix[i]`, numbered variable 0 fastest.

use super::MAX_RAW_STATES;
use crate::error::{Result, RlspError};

/// The numbering of tuples of `N` state variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct MixedRadix<const N: usize> {
    radices: [usize; N],
    size: usize,
}

impl<const N: usize> MixedRadix<N> {
    /// The numbering of variables with these ranges.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] naming the environment when there are
    /// more than [`MAX_RAW_STATES`] tuples.
    pub(crate) fn new(kind: &'static str, radices: [usize; N]) -> Result<Self> {
        let mut size: usize = 1;
        for &r in &radices {
            size = size
                .checked_mul(r)
                .filter(|&t| t <= MAX_RAW_STATES)
                .ok_or_else(|| RlspError::InvalidSpec {
                    env: kind,
                    reason: format!(
                        "the state space has more than {MAX_RAW_STATES} combinations of state variables"
                    ),
                })?;
        }
        Ok(Self { radices, size })
    }

    /// Number of tuples, valid states or not.
    pub(crate) fn size(&self) -> usize {
        self.size
    }

    /// The number of `digits`; `None` if a variable is out of its range.
    pub(crate) fn encode(&self, digits: [usize; N]) -> Option<usize> {
        let mut raw = 0;
        for i in (0..N).rev() {
            if digits[i] >= self.radices[i] {
                return None;
            }
            raw = raw * self.radices[i] + digits[i];
        }
        Some(raw)
    }

    /// The variables of number `raw` (below [`MixedRadix::size`]).
    pub(crate) fn decode(&self, raw: usize) -> [usize; N] {
        let mut rest = raw;
        std::array::from_fn(|i| {
            let digit = rest % self.radices[i];
            rest /= self.radices[i];
            digit
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tuple_has_one_number_and_back() {
        let codec = MixedRadix::new("test", [3, 1, 4, 2]).unwrap();
        assert_eq!(codec.size(), 24);
        let mut seen = [false; 24];
        for a in 0..3 {
            for b in 0..1 {
                for c in 0..4 {
                    for d in 0..2 {
                        let raw = codec.encode([a, b, c, d]).unwrap();
                        // Variable 0 fastest.
                        assert_eq!(raw, a + 3 * (b + c + 4 * d));
                        assert!(!seen[raw]);
                        seen[raw] = true;
                        assert_eq!(codec.decode(raw), [a, b, c, d]);
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(codec.encode([3, 0, 0, 0]), None);
        assert_eq!(codec.encode([0, 0, 0, 2]), None);
    }

    #[test]
    fn too_many_tuples_are_refused() {
        let err = MixedRadix::new("test", [1 << 20, 1 << 20]).unwrap_err();
        assert!(err.to_string().contains("more than"), "{err}");
    }
}
