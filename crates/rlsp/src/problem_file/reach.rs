//! Whether s_0 can be reached from s_{-T} in exactly the horizon.

use crate::bitset::{contains, empty, insert, successors};
use crate::TabularMdp;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

/// A 128-bit fingerprint of a state set (two independent SipHash runs).
fn fingerprint(set: &[u64]) -> u128 {
    let mut a = std::collections::hash_map::DefaultHasher::new();
    let mut b = std::collections::hash_map::DefaultHasher::new();
    0x5eed_u64.hash(&mut b);
    set.hash(&mut a);
    set.hash(&mut b);
    u128::from(a.finish()) << 64 | u128::from(b.finish())
}

/// Checks that some trajectory of exactly `horizon` actions leads from
/// `start` to `goal`.
///
/// The support of D_t is a function of the support of D_{t-1}, so the
/// sequence of supports is eventually periodic: once a set repeats (by its
/// 128-bit fingerprint) the remaining steps reduce modulo the period, and
/// long horizons cost no more than the preperiod plus two periods.
///
/// # Errors
/// A message saying that s_0 is unreachable.
pub(crate) fn check_reachable(
    mdp: &TabularMdp,
    start: usize,
    goal: usize,
    horizon: usize,
) -> Result<(), String> {
    let mut cur = empty(mdp.n_states());
    insert(&mut cur, start);
    let mut seen: HashMap<u128, usize> = HashMap::new();
    let mut t = 0;
    let mut remaining = horizon;
    while remaining > 0 {
        if let Some(first) = seen.insert(fingerprint(&cur), t) {
            remaining %= t - first;
            seen.clear();
            for _ in 0..remaining {
                cur = successors(mdp, &cur);
            }
            break;
        }
        cur = successors(mdp, &cur);
        t += 1;
        remaining -= 1;
    }
    if contains(&cur, goal) {
        Ok(())
    } else {
        Err(format!(
            "s_0 is unreachable from s_-T in exactly horizon = {horizon} actions: no trajectory of Alice's ends in it"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Problem;

    #[test]
    fn reachability_follows_the_exact_horizon() {
        let p = Problem::by_name("train/default").unwrap();
        let mdp = p.mdp();
        // The train circles a 4-cell track, so s_0 (train 3 cells on) needs
        // a horizon of 3 modulo 4, and the agent needs at least 6 moves.
        for h in [7, 11, 15, 9999] {
            assert!(
                check_reachable(mdp, p.initial_state().unwrap(), p.observed_state, h).is_ok(),
                "{h}"
            );
        }
        for h in [0, 3, 6, 8, 9, 10, 10000] {
            assert!(
                check_reachable(mdp, p.initial_state().unwrap(), p.observed_state, h).is_err(),
                "{h}"
            );
        }
    }
}
