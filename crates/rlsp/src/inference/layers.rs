//! The states Alice can occupy at each step.

use crate::mdp::TabularMdp;

/// For each step t = 0..=H, the states reachable from the support of the
/// start distribution in exactly t steps (a bit set per step).
#[derive(Clone, Debug)]
pub struct Layers {
    words: usize,
    bits: Vec<u64>,
}

impl Layers {
    /// Computes the layers from ln p(s_{-T}) (support: finite entries).
    pub fn new(mdp: &TabularMdp, log_initial: &[f64], horizon: usize) -> Self {
        let n = mdp.n_states();
        let words = n.div_ceil(64);
        let mut bits = vec![0u64; (horizon + 1) * words];
        for (s, &x) in log_initial.iter().enumerate() {
            if x > f64::NEG_INFINITY {
                bits[s / 64] |= 1 << (s % 64);
            }
        }
        for t in 0..horizon {
            let (head, tail) = bits.split_at_mut((t + 1) * words);
            let (cur, next) = (&head[t * words..], &mut tail[..words]);
            // Layer t + 1 is a function of layer t alone, so once a layer
            // repeats (a uniform start: every state, then the MDP's image
            // each step) the rest are copies.
            if t > 0 && cur == &head[(t - 1) * words..t * words] {
                next.copy_from_slice(cur);
                continue;
            }
            for s in 0..n {
                if cur[s / 64] >> (s % 64) & 1 == 1 {
                    for a in 0..mdp.n_actions() {
                        for &s2 in mdp.successors(s, a).indices() {
                            next[s2 as usize / 64] |= 1 << (s2 % 64);
                        }
                    }
                }
            }
        }
        Self { words, bits }
    }

    /// Whether state `s` can be occupied at step `t`.
    #[inline]
    pub fn contains(&self, t: usize, s: usize) -> bool {
        self.bits[t * self.words + s / 64] >> (s % 64) & 1 == 1
    }
}
