//! Alice's first state s_{-T}: known, uniform, or any distribution.

use crate::error::{CoreError, Result};

/// The distribution over Alice's first state s_{-T}.
#[derive(Clone, Debug, PartialEq)]
pub enum Initial {
    /// A known state (point mass).
    Known(usize),
    /// 1/|S| on every state of the enumeration.
    Uniform,
    /// Any distribution over states.
    Distribution(Vec<f64>),
}

impl Initial {
    /// log p(s_{-T} = s) for every state.
    ///
    /// # Errors
    /// [`CoreError::StateIndex`] for a bad known state and
    /// [`CoreError::BadDistribution`] for a vector of the wrong length, with
    /// negative or non-finite entries, or not summing to 1 (within 1e-9).
    pub fn log_probabilities(&self, n_states: usize) -> Result<Vec<f64>> {
        match self {
            Initial::Known(s) => {
                if *s >= n_states {
                    return Err(CoreError::StateIndex {
                        what: "initial state",
                        index: *s,
                        n_states,
                    });
                }
                let mut v = vec![f64::NEG_INFINITY; n_states];
                v[*s] = 0.0;
                Ok(v)
            }
            Initial::Uniform => Ok(vec![-(n_states as f64).ln(); n_states]),
            Initial::Distribution(p) => {
                let bad = |reason: String| CoreError::BadDistribution {
                    what: "initial distribution",
                    n_states,
                    reason,
                };
                if p.len() != n_states {
                    return Err(bad(format!("it has {} entries", p.len())));
                }
                if let Some(x) = p.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                    return Err(bad(format!("entry {x} is not a probability")));
                }
                let total: f64 = p.iter().sum();
                if (total - 1.0).abs() > 1e-9 {
                    return Err(bad(format!("it sums to {total}")));
                }
                Ok(p.iter().map(|x| x.ln()).collect())
            }
        }
    }
}
