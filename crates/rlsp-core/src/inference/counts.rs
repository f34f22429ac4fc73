//! How a person reads an inference (docs/model.md section 10): the feature
//! counts of Alice's likely pasts, of her policy run freely from the same
//! starts, and nature's correction, whose difference is the gradient.

use super::past::{forward_step, log_expect, Past};
use super::InferenceProblem;
use crate::error::{CoreError, Result};

/// Expected feature counts behind the gradient: grad ln p(s_0 | theta) =
/// (past - free + correction) / tau.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureCounts {
    /// E[sum_{t=-H}^{0} f(s_t) | s_0, theta]: what Alice's likely pasts did.
    pub past: Vec<f64>,
    /// E over s_{-H} | s_0 of F_{-H}(s_{-H}): what her policy does from the
    /// same starts when nothing conditions on s_0.
    pub free: Vec<f64>,
    /// sum_t E[[P F_{t+1}](s_t, a_t) - F_{t+1}(s_{t+1}) | s_0]: nature's luck
    /// (zero for deterministic dynamics).
    pub correction: Vec<f64>,
}

/// Most numbers (steps x states x features) the expected-count table may
/// hold: 2^27 f64, 1 GiB.
pub const MAX_COUNT_ENTRIES: usize = 1 << 27;

impl InferenceProblem<'_> {
    /// The feature counts past, free and correction at `theta`
    /// ([`Past::feature_counts`]).
    ///
    /// # Errors
    /// As [`InferenceProblem::past`] and [`Past::feature_counts`].
    pub fn feature_counts(&self, theta: &[f64]) -> Result<FeatureCounts> {
        self.past(theta)?.feature_counts()
    }
}

impl Past<'_> {
    /// The feature counts past, free and correction (see [`FeatureCounts`]).
    /// Keeps F_t(s) for every step, (H + 1) |S'| F numbers.
    ///
    /// # Errors
    /// A table above [`MAX_COUNT_ENTRIES`].
    pub fn feature_counts(&self) -> Result<FeatureCounts> {
        let (view, mdp) = (&self.view, self.view.mdp);
        let (n, na, nf, h) = self.sizes();
        let entries = (h + 1).saturating_mul(n).saturating_mul(nf);
        if entries > MAX_COUNT_ENTRIES {
            return Err(CoreError::OutOfRange {
                what: "feature-count table (steps x states x features)",
                bound: format!(
                    "at most {MAX_COUNT_ENTRIES} numbers; use a shorter horizon or fewer features"
                ),
                value: entries as f64,
            });
        }
        crate::memory::check(
            &format!("the feature-count table ({h} steps x {n} states x {nf} features)"),
            8 * entries as u128,
            "use a shorter horizon, a known start or fewer features",
        )?;
        let table = self.count_table();
        let mut pi = vec![0.0; na];
        let mut counts = FeatureCounts {
            past: vec![0.0; nf],
            free: vec![0.0; nf],
            correction: vec![0.0; nf],
        };
        let f_at = |k: usize, s: usize| &table[(k * n + s) * nf..(k * n + s + 1) * nf];
        let mut alpha = view.log_initial.to_vec();
        for t in 0..=h {
            let k = h - t;
            // q_t(s) and its share of past (and, at t = 0, of free).
            for (s, &a_s) in alpha.iter().enumerate() {
                let q = (a_s + self.log_beta[k * n + s] - self.log_z).exp();
                if q == 0.0 {
                    continue;
                }
                mdp.features().add_row_scaled(s, q, &mut counts.past);
                if t == 0 {
                    add(&mut counts.free, q, f_at(h, s));
                }
                if t > 0 {
                    // - E[F_{t}(s_t)] for the step that arrived here.
                    add(&mut counts.correction, -q, f_at(k, s));
                }
            }
            if t == h {
                break;
            }
            // + E[[P F^(k-1)](s_t, a_t)] with q_t(s, a).
            let (v_prev, b_next) = self.next_rows(k);
            for s in (0..n).filter(|&s| alpha[s] > f64::NEG_INFINITY) {
                view.soft_backup(&self.reward, v_prev, s, &mut pi);
                for (a, lp) in pi.iter().enumerate() {
                    let q = (alpha[s] + lp + log_expect(mdp, s, a, b_next) - self.log_z).exp();
                    if q == 0.0 {
                        continue;
                    }
                    for (s2, p) in mdp.successors(s, a).iter() {
                        add(&mut counts.correction, q * p, f_at(k - 1, s2));
                    }
                }
            }
            alpha = forward_step(view, &self.reward, v_prev, &alpha, &mut pi);
        }
        Ok(counts)
    }

    /// F^(k)(s), `[k, s, f]` for k = 0..=H: Alice's expected feature counts
    /// over the k + 1 states from s with k steps to go.
    fn count_table(&self) -> Vec<f64> {
        let (view, mdp) = (&self.view, self.view.mdp);
        let (n, na, nf, h) = self.sizes();
        let mut pi = vec![0.0; na];
        let mut table = vec![0.0; (h + 1) * n * nf];
        for s in 0..n {
            mdp.features()
                .write_row(s, &mut table[s * nf..(s + 1) * nf]);
        }
        for k in 1..=h {
            let (done, rest) = table.split_at_mut(k * n * nf);
            let prev = &done[(k - 1) * n * nf..];
            let v_prev = self.next_rows(k).0;
            for s in 0..n {
                view.soft_backup(&self.reward, v_prev, s, &mut pi);
                let out = &mut rest[s * nf..(s + 1) * nf];
                mdp.features().write_row(s, out);
                for (a, lp) in pi.iter().enumerate() {
                    for (s2, p) in mdp.successors(s, a).iter() {
                        let w = lp.exp() * p;
                        for (o, x) in out.iter_mut().zip(&prev[s2 * nf..(s2 + 1) * nf]) {
                            *o += w * x;
                        }
                    }
                }
            }
        }
        table
    }
}

impl Past<'_> {
    /// (|S'|, |A|, F, H) of the MDP the past runs on.
    fn sizes(&self) -> (usize, usize, usize, usize) {
        let mdp = self.view.mdp;
        let f = mdp.n_features();
        (mdp.n_states(), mdp.n_actions(), f, self.view.horizon)
    }
}

/// `acc += w * x`.
fn add(acc: &mut [f64], w: f64, x: &[f64]) {
    acc.iter_mut().zip(x).for_each(|(a, x)| *a += w * x);
}
