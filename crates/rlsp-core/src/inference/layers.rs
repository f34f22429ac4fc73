//! The states that matter at each step.

use super::outcomes::Outcomes;
use crate::bitset::{self, add_predecessors, add_successors, contains, insert};
use crate::mdp::TabularMdp;

/// For each step t = 0..=H, the states whose quantities the likelihood and
/// its gradient read at step t, and among them those that still reach s_0
/// (bit sets per step).
///
/// With R_t the states that reach s_0 in exactly H - t steps (for some
/// actions and outcomes), only starts in B_0 = supp p(s_{-T}) and R_0 carry
/// probability to s_0, so at step t only A_t, the states reachable from B_0
/// in exactly t steps, are read: the posterior q_t lives on
/// B_t = A_t and R_t, the value adjoint nu_t moves forward from there, and
/// pi_t at a state of A_t reads V_{t+1} on its successors, which lie in
/// A_{t+1}. Skipping everything else is exact.
///
/// With a uniform start A_t is smaller than the MDP: on
/// `apples/default` at H = 99 the A_t hold 66% of the states on average and
/// the B_t 25%; with a known start A_t is the part of the start's forward
/// cone that can still end at s_0.
#[derive(Clone, Debug)]
pub struct Layers {
    words: usize,
    /// A_t.
    active: Vec<u64>,
    /// R_t.
    reaching: Vec<u64>,
    /// For stochastic dynamics, O_t = m(A_t), the outcomes step t reads
    /// (for deterministic ones that is A_{t+1}).
    outcomes: Vec<u64>,
    outcome_words: usize,
}

impl Layers {
    /// Computes the layers from ln p(s_{-T}) (support: finite entries), the
    /// horizon and s_0 (`None`: unreachable, every layer empty).
    pub(crate) fn new(
        mdp: &TabularMdp,
        log_initial: &[f64],
        horizon: usize,
        observed: Option<usize>,
    ) -> Self {
        let n = mdp.n_states();
        let (words, h) = (bitset::words_for(n), horizon);
        // R_t, backward from s_0. Each is a function of the next alone, so
        // once one repeats the rest are copies.
        let mut reaching = vec![0u64; (h + 1) * words];
        if let Some(s0) = observed {
            insert(&mut reaching[h * words..], s0);
        }
        for t in (0..h).rev() {
            let (head, tail) = reaching.split_at_mut((t + 1) * words);
            let (cur, next) = (&mut head[t * words..], &tail[..words]);
            if t + 2 <= h && next == &tail[words..2 * words] {
                cur.copy_from_slice(next);
            } else {
                add_predecessors(mdp, next, cur);
            }
        }
        // A_t, forward from B_0.
        let mut active = vec![0u64; (h + 1) * words];
        for (s, &x) in log_initial.iter().enumerate() {
            if x > f64::NEG_INFINITY && contains(&reaching, s) {
                insert(&mut active, s);
            }
        }
        for t in 0..h {
            let (head, tail) = active.split_at_mut((t + 1) * words);
            let (cur, next) = (&head[t * words..], &mut tail[..words]);
            if t > 0 && cur == &head[(t - 1) * words..t * words] {
                next.copy_from_slice(cur);
            } else {
                add_successors(mdp, cur, next);
            }
        }
        Self {
            words,
            active,
            reaching,
            outcomes: Vec::new(),
            outcome_words: 0,
        }
    }

    /// Adds the outcome layers O_t = m(A_t), which the adjoint pass needs for
    /// stochastic dynamics.
    pub(crate) fn with_outcomes(mut self, mdp: &TabularMdp, outcomes: &Outcomes) -> Self {
        if outcomes.nature().is_none() {
            return self;
        }
        let na = mdp.n_actions();
        let h = self.active.len() / self.words.max(1) - 1;
        let words = bitset::words_for(outcomes.len());
        let mut bits = vec![0u64; h.max(1) * words];
        for t in 0..h {
            let layer = &mut bits[t * words..(t + 1) * words];
            for s in bitset::ones(self.active_bits(t)) {
                for &m in &outcomes.moves()[s * na..(s + 1) * na] {
                    insert(layer, m as usize);
                }
            }
        }
        self.outcomes = bits;
        self.outcome_words = words;
        self
    }

    /// A_t as a bit set.
    #[inline]
    pub(crate) fn active_bits(&self, t: usize) -> &[u64] {
        &self.active[t * self.words..(t + 1) * self.words]
    }

    /// The outcomes step t reads, as a bit set (stochastic dynamics only).
    #[inline]
    pub(crate) fn outcome_bits(&self, t: usize) -> &[u64] {
        &self.outcomes[t * self.outcome_words..(t + 1) * self.outcome_words]
    }

    /// Whether state `s` is read at step `t` (A_t).
    #[inline]
    pub(crate) fn contains(&self, t: usize, s: usize) -> bool {
        contains(&self.active[t * self.words..], s)
    }

    /// Whether state `s` can be occupied at step `t` and still reach s_0
    /// (B_t: beta_t(s) > 0 for some theta).
    #[inline]
    pub(crate) fn reaches(&self, t: usize, s: usize) -> bool {
        self.contains(t, s) && contains(&self.reaching[t * self.words..], s)
    }
}
