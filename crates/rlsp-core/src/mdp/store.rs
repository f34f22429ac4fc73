//! Checking and storing the transitions a [`TabularMdp`] is built from.

use super::csr::Csr;
use super::factor::{self, Factorisation};
use super::{bad, Transitions};
use crate::error::Result;
use std::sync::Arc;

/// The transition tables of a [`super::TabularMdp`], checked.
pub(super) struct Stored {
    pub(super) forward: Csr,
    pub(super) backward: Csr,
    pub(super) stochastic: Option<Arc<Factorisation>>,
    pub(super) n_transitions: usize,
    pub(super) min_probability: f64,
}

impl Stored {
    /// A successor table and its transpose, or each distinct row once (rows
    /// given per pair are grouped here).
    pub(super) fn new(transitions: Transitions, n_states: usize, n_actions: usize) -> Result<Self> {
        let n_pairs = n_states * n_actions;
        let (moves, rows) = match transitions {
            Transitions::Deterministic { next } => {
                let forward = deterministic_rows(next, n_states, n_actions)?;
                check_rows(&forward, None, n_states, n_actions)?;
                return Ok(Self {
                    backward: forward.transpose_with(n_states, false),
                    forward,
                    stochastic: None,
                    n_transitions: n_pairs,
                    min_probability: 1.0,
                });
            }
            Transitions::Stochastic {
                offsets,
                successors,
                probs,
            } => {
                let rows = stochastic_rows(n_pairs, offsets, successors, probs)?;
                check_rows(&rows, None, n_states, n_actions)?;
                // Grouping copies the distinct rows (12 bytes an entry at
                // most) and hashes each pair's row (about 24 bytes a pair).
                check_memory(n_states, 40 * rows.indices.len() + 36 * n_pairs)?;
                factor::distinct_rows(&rows)
            }
            Transitions::Factored {
                moves,
                offsets,
                successors,
                probs,
            } => {
                if moves.len() != n_pairs {
                    return bad(format!(
                        "the map from pairs to rows has {} entries, expected {n_states} x {n_actions}",
                        moves.len()
                    ));
                }
                let n_rows = offsets.len().saturating_sub(1);
                let rows = stochastic_rows(n_rows, offsets, successors, probs)?;
                check_rows(&rows, Some(&moves), n_states, n_actions)?;
                check_memory(n_states, 28 * rows.indices.len() + 12 * n_pairs)?;
                (moves, rows)
            }
        };
        let length = |&m: &u32| (rows.offsets[m as usize + 1] - rows.offsets[m as usize]) as usize;
        Ok(Self {
            forward: Csr::empty(),
            backward: Csr::empty(),
            n_transitions: moves.iter().map(length).sum(),
            min_probability: rows.probs.iter().copied().fold(1.0, f64::min),
            stochastic: Some(Arc::new(Factorisation::from_moves(moves, rows, n_states))),
        })
    }
}

/// Refuses to store the transitions of an MDP of `n_states` states when
/// the tables still to be built (`bytes`: the logarithms, the transposes,
/// the groups of pairs by row) exceed the memory budget.
fn check_memory(n_states: usize, bytes: usize) -> Result<()> {
    crate::memory::check(
        &format!("storing the transitions of an MDP of {n_states} states"),
        bytes as u128 + 4 * (n_states as u128 + 1),
        "build a smaller problem",
    )
}

/// A successor table as rows, its length checked.
fn deterministic_rows(next: Vec<u32>, n_states: usize, n_actions: usize) -> Result<Csr> {
    if next.len() != n_states * n_actions {
        return bad(format!(
            "successor table has {} entries, expected {n_states} x {n_actions}",
            next.len()
        ));
    }
    Ok(Csr {
        offsets: Vec::new(),
        indices: next,
        probs: Vec::new(),
        log_probs: Vec::new(),
    })
}

/// `n_rows` compressed sparse rows, their layout checked.
fn stochastic_rows(
    n_rows: usize,
    offsets: Vec<u32>,
    successors: Vec<u32>,
    probs: Vec<f64>,
) -> Result<Csr> {
    if offsets.len() != n_rows + 1
        || offsets[0] != 0
        || offsets.windows(2).any(|w| w[0] > w[1])
        || *offsets.last().unwrap() as usize != successors.len()
        || successors.len() != probs.len()
    {
        return bad("sparse transition offsets are inconsistent".into());
    }
    // No logarithms yet: they are formed once per distinct row.
    Ok(Csr {
        offsets,
        indices: successors,
        probs,
        log_probs: Vec::new(),
    })
}

/// Every row non-empty, into the states, with finite non-negative
/// probabilities that sum to 1 (within 1e-9). With `moves` the rows are
/// shared (each checked once, named by its first pair) and every pair must
/// name a row, every row be some pair's.
fn check_rows(
    forward: &Csr,
    moves: Option<&[u32]>,
    n_states: usize,
    n_actions: usize,
) -> Result<()> {
    let n_rows = forward.n_rows();
    let mut first_pair: Vec<u32> = Vec::new();
    if let Some(moves) = moves {
        first_pair = vec![u32::MAX; n_rows];
        for (sa, &m) in moves.iter().enumerate() {
            let Some(first) = first_pair.get_mut(m as usize) else {
                return bad(format!(
                    "state {} action {} has row {m}, but there are {n_rows} rows",
                    sa / n_actions,
                    sa % n_actions
                ));
            };
            *first = (*first).min(sa as u32);
        }
        if let Some(r) = first_pair.iter().position(|&sa| sa == u32::MAX) {
            return bad(format!("row {r} is not the row of any state and action"));
        }
    }
    for i in 0..n_rows {
        // A shared row is named by its first pair.
        let sa = first_pair.get(i).map_or(i, |&sa| sa as usize);
        let (s, a) = (sa / n_actions, sa % n_actions);
        let row = forward.row(i);
        if row.is_empty() {
            return bad(format!("state {s} action {a} has no successor"));
        }
        let mut total = 0.0;
        for (s2, p) in row.iter() {
            if s2 >= n_states {
                return bad(format!(
                    "state {s} action {a} leads to {s2}, which is not one of the {n_states} states"
                ));
            }
            if !(p.is_finite() && p >= 0.0) {
                return bad(format!(
                    "state {s} action {a} has probability {p} for successor {s2}"
                ));
            }
            total += p;
        }
        if (total - 1.0).abs() > 1e-9 {
            return bad(format!("P(. | s = {s}, a = {a}) sums to {total}, not 1"));
        }
    }
    Ok(())
}
