//! A model of the memory traffic of one adjoint gradient, for the
//! benchmark's effective-bandwidth column. It lives next to the kernels
//! because it describes their layout; a change of layout changes it.

use crate::inference::outcomes::Outcomes;
use crate::mdp::TabularMdp;

/// Bytes one adjoint gradient moves, by the layout of
/// [`crate::inference::adjoint`] with every state active at every step (an
/// upper bound where the layers are smaller) and every step replayed: every
/// table entry read or written once per use, a gathered value counted as
/// its own bytes. Pass 1 computes, per step, the outcome table's two halves
/// (reading the next step's (V, beta) rows and, for stochastic dynamics,
/// nature's rows), the hot half straight into the replay columns, then
/// gathers it per pair and writes (V, beta) and two normalisers per state;
/// pass 2 writes two weights per state, gathers them per outcome (and
/// through nature's rows for stochastic dynamics) and updates the vectors.
pub fn bytes_touched(mdp: &TabularMdp, horizon: usize) -> f64 {
    let n = mdp.n_states() as f64;
    let m = (mdp.n_states() * mdp.n_actions()) as f64;
    let outcomes = Outcomes::new(mdp);
    let k = outcomes.len() as f64;
    let entries = outcomes.n_nature_entries() as f64;
    let stochastic = !mdp.is_deterministic();
    // (V, beta) read per state, both halves of the table row written per
    // outcome; for stochastic dynamics b written per state (into its replay
    // column) and nature's entries (index, p, V, b).
    let stage1 = 16.0 * n
        + 32.0 * k
        + if stochastic {
            8.0 * n + 28.0 * entries
        } else {
            0.0
        };
    // The outcome index and (E, [N b]) per pair; reward, (V, beta) and the
    // two normalisers per state.
    let backup = 20.0 * m + 40.0 * n;
    let pass1 = stage1 + backup;
    // q, nu and the normalisers read and two weights written per state;
    // per outcome its states' weights (index and two numbers) and its
    // (E, [N b]); the next q and nu, and the sum of nu.
    let mut pass2 = 48.0 * n + 20.0 * m + 16.0 * k + 32.0 * n;
    if stochastic {
        // The outcome sums, then nature's entries (index, p, two sums) and b.
        pass2 += 24.0 * k + 28.0 * entries + 8.0 * n;
    }
    horizon as f64 * (pass1 + pass2)
}
