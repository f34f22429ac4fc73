//! Building a [`TabularMdp`] from rows as users hold them: compressed sparse
//! rows over state-action pairs in any order and with repeated entries, or
//! a dense `[S, A, S]` array. This is what the Python package calls, so
//! every front end gets the same checks and the same layout choice.

use super::{TabularMdp, Transitions};
use crate::error::{CoreError, Result};

/// Rows of P as they are assembled, one state-action pair at a time, in
/// pair order: what [`TabularMdp::from_rows`] and the environments' compile
/// step (`envs::World::new`) both build.
pub struct RowsBuilder {
    offsets: Vec<u32>,
    successors: Vec<u32>,
    probs: Vec<f64>,
}

impl RowsBuilder {
    /// Room for `n_pairs` rows and about `entries` entries.
    pub fn with_capacity(n_pairs: usize, entries: usize) -> Self {
        let mut offsets = Vec::with_capacity(n_pairs + 1);
        offsets.push(0);
        Self {
            offsets,
            successors: Vec::with_capacity(entries),
            probs: Vec::with_capacity(entries),
        }
    }

    /// Appends the next pair's row: entries that reach the same state are
    /// one transition (their probabilities summed), in successor order.
    pub fn push(&mut self, row: &mut Vec<(u32, f64)>) {
        row.sort_unstable_by_key(|&(j, _)| j);
        row.dedup_by(|later, kept| {
            let same = later.0 == kept.0;
            if same {
                kept.1 += later.1;
            }
            same
        });
        for &(j, p) in row.iter() {
            self.successors.push(j);
            self.probs.push(p);
        }
        self.offsets.push(self.successors.len() as u32);
    }

    /// Number of rows pushed.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether no row was pushed yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes held now, and at most the bytes the finished MDP of
    /// `n_pairs` pairs will add to them (what [`TabularMdp::new`]
    /// allocates from these rows: a deterministic MDP's transpose; a
    /// stochastic one's logarithms, transpose with logarithms and the
    /// groups of pairs by row, plus a copy of the distinct rows when the
    /// rows still have to be grouped).
    pub fn bytes(&self, n_states: usize, n_pairs: usize) -> (usize, usize) {
        let entries = self.successors.len();
        let held =
            4 * (self.offsets.capacity() + self.successors.capacity()) + 8 * self.probs.capacity();
        let added = 4 * (n_states + 1)
            + if self.is_deterministic() {
                // The transpose, and the successor table itself when the
                // rows were shared (`finish_factored` expands them).
                4 * n_pairs + 4 * n_pairs.saturating_sub(entries)
            } else {
                40 * entries + 12 * n_pairs
            };
        (held, added)
    }

    /// Whether every row is one certain successor (one entry per row: a
    /// row of two entries next to an empty row has the same total count).
    fn is_deterministic(&self) -> bool {
        self.offsets.windows(2).all(|w| w[1] - w[0] == 1) && self.probs.iter().all(|&p| p == 1.0)
    }

    /// The rows in the layout the kernels run fastest on: a successor
    /// table when every row is one certain successor, compressed sparse
    /// rows otherwise.
    pub fn finish(self) -> Transitions {
        if self.is_deterministic() {
            Transitions::Deterministic {
                next: self.successors,
            }
        } else {
            Transitions::Stochastic {
                offsets: self.offsets,
                successors: self.successors,
                probs: self.probs,
            }
        }
    }

    /// The rows as rows shared by pairs, pair `sa` having row `moves[sa]`:
    /// a successor table when every row is one certain successor.
    pub fn finish_factored(self, moves: Vec<u32>) -> Transitions {
        if self.is_deterministic() {
            Transitions::Deterministic {
                next: moves.iter().map(|&m| self.successors[m as usize]).collect(),
            }
        } else {
            Transitions::Factored {
                moves,
                offsets: self.offsets,
                successors: self.successors,
                probs: self.probs,
            }
        }
    }
}

impl TabularMdp {
    /// An MDP from compressed sparse rows of P, row `s * n_actions + a`
    /// holding `cols[offsets[sa]..offsets[sa + 1]]` with `probs`.
    ///
    /// Entries within a row may come in any order and repeat (repeats are
    /// summed, as `scipy.sparse` does); explicit zeros are dropped. When
    /// every row is a single successor with probability 1 the deterministic
    /// layout is chosen, which the kernels run faster.
    ///
    /// # Errors
    /// [`CoreError::MalformedMdp`] for inconsistent offsets, a column that is
    /// not a state, a probability that is negative or not finite, a row that
    /// does not sum to 1 (within 1e-9), and the checks of [`TabularMdp::new`].
    #[allow(clippy::too_many_arguments)]
    pub fn from_rows(
        n_states: usize,
        n_actions: usize,
        noop: Option<usize>,
        offsets: &[usize],
        cols: &[usize],
        probs: &[f64],
        features: Vec<f64>,
        feature_names: Vec<String>,
    ) -> Result<Self> {
        check_rows(n_states, n_actions, offsets, cols, probs)?;
        let n_pairs = n_states * n_actions;
        let mut rows = RowsBuilder::with_capacity(n_pairs, cols.len());
        let mut row: Vec<(u32, f64)> = Vec::new();
        for sa in 0..n_pairs {
            row.clear();
            row.extend(
                (offsets[sa]..offsets[sa + 1])
                    .filter(|&i| probs[i] != 0.0)
                    .map(|i| (cols[i] as u32, probs[i])),
            );
            rows.push(&mut row);
        }
        let transitions = rows.finish();
        TabularMdp::new(
            n_states,
            n_actions,
            noop,
            transitions,
            features,
            feature_names,
        )
    }

    /// An MDP from a dense row-major `[S, A, S]` array of P(s' | s, a).
    ///
    /// # Errors
    /// As [`TabularMdp::from_rows`], and a `p` whose length is not S x A x S.
    pub fn from_dense(
        n_states: usize,
        n_actions: usize,
        noop: Option<usize>,
        p: &[f64],
        features: Vec<f64>,
        feature_names: Vec<String>,
    ) -> Result<Self> {
        let n = n_states;
        if n.checked_mul(n_actions).and_then(|x| x.checked_mul(n)) != Some(p.len()) {
            return Err(CoreError::MalformedMdp(format!(
                "the dense transition array has {} entries, expected {n} x {n_actions} x {n}",
                p.len()
            )));
        }
        let mut offsets = Vec::with_capacity(n * n_actions + 1);
        let (mut cols, mut probs) = (Vec::new(), Vec::new());
        offsets.push(0);
        for row in p.chunks_exact(n.max(1)) {
            for (j, &x) in row.iter().enumerate() {
                // NaN and negative entries are kept so that the row check
                // names them.
                if x != 0.0 {
                    cols.push(j);
                    probs.push(x);
                }
            }
            offsets.push(cols.len());
        }
        Self::from_rows(
            n_states,
            n_actions,
            noop,
            &offsets,
            &cols,
            &probs,
            features,
            feature_names,
        )
    }

    /// The transitions as compressed sparse rows over state-action pairs
    /// (`offsets`, `successors`, `probs`), whatever the layout: what
    /// front ends hand to `scipy.sparse`.
    pub fn to_rows(&self) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let n_pairs = self.n_states * self.n_actions;
        let mut offsets = Vec::with_capacity(n_pairs + 1);
        let (mut cols, mut probs) = (Vec::new(), Vec::new());
        offsets.push(0);
        for sa in 0..n_pairs {
            for (j, p) in self.successors_of_pair(sa).iter() {
                cols.push(j);
                probs.push(p);
            }
            offsets.push(cols.len());
        }
        (offsets, cols, probs)
    }
}

/// The checks of [`TabularMdp::from_rows`] on the row layout itself.
fn check_rows(
    n_states: usize,
    n_actions: usize,
    offsets: &[usize],
    cols: &[usize],
    probs: &[f64],
) -> Result<()> {
    let bad = |msg: String| Err(CoreError::MalformedMdp(msg));
    let n_pairs = n_states.saturating_mul(n_actions);
    if n_pairs >= u32::MAX as usize {
        return bad(format!(
            "{n_states} states x {n_actions} actions does not fit 32-bit indices"
        ));
    }
    if offsets.len() != n_pairs + 1 {
        return bad(format!(
            "the transition rows have {} offsets, expected {n_states} x {n_actions} + 1",
            offsets.len()
        ));
    }
    if offsets[0] != 0
        || offsets.windows(2).any(|w| w[0] > w[1])
        || offsets[n_pairs] != cols.len()
        || cols.len() != probs.len()
    {
        return bad("the transition rows' offsets are inconsistent".into());
    }
    if let Some(i) = cols.iter().position(|&c| c >= n_states) {
        let sa = offsets.partition_point(|&o| o <= i) - 1;
        return bad(format!(
            "state {} action {} leads to {}, which is not one of the {n_states} states",
            sa / n_actions,
            sa % n_actions,
            cols[i]
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_in_any_order_with_repeats_give_the_same_mdp() {
        // State 0, action 0: 0.25 + 0.25 to state 1 (repeated), 0.5 to state 0.
        let offsets = [0, 3, 4, 5, 6];
        let cols = [1, 0, 1, 0, 1, 1];
        let probs = [0.25, 0.5, 0.25, 1.0, 1.0, 1.0];
        let a = TabularMdp::from_rows(
            2,
            2,
            Some(0),
            &offsets,
            &cols,
            &probs,
            vec![0.0, 1.0],
            vec!["f".into()],
        )
        .unwrap();
        let row: Vec<_> = a.successors(0, 0).iter().collect();
        assert_eq!(row, vec![(0, 0.5), (1, 0.5)]);
        assert!(!a.is_deterministic());
        let (o, c, p) = a.to_rows();
        assert_eq!(
            (o, c, p),
            (
                vec![0, 2, 3, 4, 5],
                vec![0, 1, 0, 1, 1],
                vec![0.5, 0.5, 1.0, 1.0, 1.0]
            )
        );
    }

    #[test]
    fn single_certain_successors_choose_the_deterministic_layout() {
        let dense = [0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let m = TabularMdp::from_dense(2, 2, None, &dense, vec![], vec![]).unwrap();
        assert!(m.is_deterministic());
        assert_eq!(m.deterministic_successors(), Some(&[1, 0, 0, 1][..]));
        assert_eq!(m.noop(), None);
        assert!(m.require_noop("relative reachability").is_err());
    }

    #[test]
    fn a_doubled_row_next_to_an_empty_one_is_refused() {
        // Two certain entries in row 0 and none in row 1: as many entries
        // as pairs, all 1, but not one per row.
        let err =
            TabularMdp::from_dense(2, 1, None, &[1.0, 1.0, 0.0, 0.0], vec![], vec![]).unwrap_err();
        assert!(err.to_string().contains("sums to 2"), "{err}");
    }

    #[test]
    fn bad_rows_are_named() {
        let cases: [(&[f64], &str); 3] = [
            (&[0.5, 0.4, 1.0, 0.0], "P(. | s = 0, a = 0) sums to 0.9"),
            (&[1.5, -0.5, 1.0, 0.0], "probability -0.5 for successor 1"),
            (&[f64::NAN, 1.0, 1.0, 0.0], "probability NaN"),
        ];
        for (dense, expected) in cases {
            let err = TabularMdp::from_dense(2, 1, None, dense, vec![], vec![]).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
        }
        let err =
            TabularMdp::from_rows(2, 1, None, &[0, 1, 2], &[0, 2], &[1.0, 1.0], vec![], vec![])
                .unwrap_err();
        assert!(
            err.to_string().contains("state 1 action 0 leads to 2"),
            "{err}"
        );
        let err = TabularMdp::from_dense(2, 1, None, &[1.0], vec![], vec![]).unwrap_err();
        assert!(err.to_string().contains("expected 2 x 1 x 2"), "{err}");
    }
}
