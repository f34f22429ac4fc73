//! The bytes soft value iteration must move, for the cost model's
//! bandwidth (`rlsp bench scaling`): each table read or written once per
//! step at least, caches aside.

use crate::mdp::TabularMdp;

/// Bytes [`super::value_iteration`] reads and writes over `horizon` steps
/// with a soft policy: per step, each transition's successor index (4),
/// probability (8) and successor value (8); the step's ln pi written (8
/// per pair); per state the reward read, the new value written, the values
/// shifted (read and written), their minimum read and the true values
/// written (7 x 8); then each ln pi read and pi written once (16 per pair
/// and step).
pub fn bytes_touched(mdp: &TabularMdp, horizon: usize) -> f64 {
    let n = mdp.n_states() as f64;
    let pairs = n * mdp.n_actions() as f64;
    let nnz = mdp.n_transitions() as f64;
    horizon as f64 * (20.0 * nnz + 8.0 * pairs + 56.0 * n + 16.0 * pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bytes_are_counted_per_table_and_step() {
        // 3 states, 2 actions, deterministic: 6 transitions.
        let mdp = TabularMdp::new(
            3,
            2,
            0,
            crate::mdp::Transitions::Deterministic {
                next: vec![0, 1, 1, 2, 2, 0],
            },
            vec![0.0, 1.0, 2.0],
            vec!["x".into()],
        )
        .unwrap();
        // Per step: 20 x 6 + 8 x 6 + 56 x 3 + 16 x 6 = 432.
        assert_eq!(bytes_touched(&mdp, 1), 432.0);
        assert_eq!(bytes_touched(&mdp, 7), 7.0 * 432.0);
    }
}
