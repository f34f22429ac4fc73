//! The feature matrix Phi, `[s, f]`, stored dense or as compressed sparse
//! rows (CSR), with the operations every kernel needs on either layout.
//!
//! One-hot cell features and per-tree features are almost all zero: the
//! one-hot `room/grid-64-8-onehot` has 1,047,552 states x 4,100 features
//! (34 GB dense) but about 5 non-zeros per row (60 MB as CSR). Every
//! operation skips exact zeros in the same column order the dense loops use,
//! so both layouts give the same sums: adding a zero product to a partial sum
//! changes at most the sign of a zero.

use super::bad;
use crate::error::Result;

mod row;
pub use row::FeatureRow;

/// How a [`FeatureMatrix`] stores its entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeatureLayout {
    /// Row-major `[s, f]`, every entry stored.
    Dense,
    /// Compressed sparse rows: only the non-zeros of each state's row.
    Sparse,
}

/// Below this many features a dense row spans at most two cache lines and
/// its loops vectorise, so the automatic choice keeps it dense (the paper's
/// problems, F <= 14, keep their exact layout and numbers).
pub(crate) const SPARSE_MIN_FEATURES: usize = 16;

/// The state features Phi, `[n_states, n_features]`, in either layout.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureMatrix {
    n_states: usize,
    n_features: usize,
    storage: Storage,
}

#[derive(Clone, Debug, PartialEq)]
enum Storage {
    Dense(Vec<f64>),
    Sparse {
        /// Row `s` is `cols[offsets[s]..offsets[s + 1]]`, columns ascending.
        offsets: Vec<usize>,
        cols: Vec<u32>,
        values: Vec<f64>,
    },
}

impl FeatureMatrix {
    /// A dense row-major `[n_states, n_features]` matrix.
    ///
    /// # Errors
    /// [`crate::CoreError::MalformedMdp`] if `values` has the wrong length or
    /// an entry is not finite.
    pub fn dense(n_states: usize, n_features: usize, values: Vec<f64>) -> Result<Self> {
        if Some(values.len()) != n_states.checked_mul(n_features) {
            return bad(format!(
                "feature matrix has {} entries, expected {n_states} states x {n_features} features",
                values.len()
            ));
        }
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            return bad(format!(
                "feature {} of state {} is {}",
                i % n_features.max(1),
                i / n_features.max(1),
                values[i]
            ));
        }
        Ok(Self {
            n_states,
            n_features,
            storage: Storage::Dense(values),
        })
    }

    /// A dense matrix, kept dense or turned into compressed sparse rows
    /// when those take under half the memory and there are at least
    /// `SPARSE_MIN_FEATURES` columns ("most entries are zero").
    ///
    /// # Errors
    /// As [`FeatureMatrix::dense`].
    pub(crate) fn dense_auto(n_states: usize, n_features: usize, values: Vec<f64>) -> Result<Self> {
        let matrix = Self::dense(n_states, n_features, values)?;
        if !prefers_sparse(n_states, n_features, matrix.nnz()) {
            return Ok(matrix);
        }
        let mut rows = FeatureRows::new(n_features);
        for s in 0..n_states {
            rows.push_dense(matrix.row_slice(s));
        }
        rows.finish(FeatureLayout::Sparse)
    }

    /// A CSR matrix: row `s` holds `cols[offsets[s]..offsets[s + 1]]` with
    /// `values`, columns strictly ascending within a row.
    ///
    /// # Errors
    /// [`crate::CoreError::MalformedMdp`] for inconsistent offsets, a column
    /// out of range or out of order, or a value that is not finite.
    pub(crate) fn sparse(
        n_states: usize,
        n_features: usize,
        offsets: Vec<usize>,
        cols: Vec<u32>,
        values: Vec<f64>,
    ) -> Result<Self> {
        if offsets.len() != n_states + 1
            || offsets[0] != 0
            || offsets.windows(2).any(|w| w[0] > w[1])
            || offsets[n_states] != cols.len()
            || cols.len() != values.len()
        {
            return bad("sparse feature offsets are inconsistent".into());
        }
        for s in 0..n_states {
            let (c, v) = (
                &cols[offsets[s]..offsets[s + 1]],
                &values[offsets[s]..offsets[s + 1]],
            );
            if c.windows(2).any(|w| w[0] >= w[1])
                || c.last().is_some_and(|&x| x as usize >= n_features)
            {
                return bad(format!(
                    "sparse feature columns of state {s} are not ascending below {n_features}"
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return bad(format!("feature {} of state {s} is {}", c[i], v[i]));
            }
        }
        Ok(Self {
            n_states,
            n_features,
            storage: Storage::Sparse {
                offsets,
                cols,
                values,
            },
        })
    }

    /// Number of states (rows).
    #[inline]
    pub(crate) fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of features (columns).
    #[inline]
    pub(crate) fn n_features(&self) -> usize {
        self.n_features
    }

    /// How the entries are stored.
    pub fn layout(&self) -> FeatureLayout {
        match self.storage {
            Storage::Dense(_) => FeatureLayout::Dense,
            Storage::Sparse { .. } => FeatureLayout::Sparse,
        }
    }

    /// Number of non-zero entries.
    pub(crate) fn nnz(&self) -> usize {
        match &self.storage {
            Storage::Dense(x) => x.iter().filter(|&&v| v != 0.0).count(),
            Storage::Sparse { values, .. } => values.iter().filter(|&&v| v != 0.0).count(),
        }
    }

    /// Bytes the stored entries take.
    pub fn bytes(&self) -> usize {
        match &self.storage {
            Storage::Dense(x) => 8 * x.len(),
            Storage::Sparse { offsets, cols, .. } => 8 * offsets.len() + 12 * cols.len(),
        }
    }

    /// Features f(s) of state `s`.
    #[inline]
    pub fn row(&self, s: usize) -> FeatureRow<'_> {
        match &self.storage {
            Storage::Dense(_) => FeatureRow::Dense(self.row_slice(s)),
            Storage::Sparse {
                offsets,
                cols,
                values,
            } => {
                let (lo, hi) = (offsets[s], offsets[s + 1]);
                FeatureRow::Sparse(&cols[lo..hi], &values[lo..hi])
            }
        }
    }

    #[inline]
    fn row_slice(&self, s: usize) -> &[f64] {
        match &self.storage {
            Storage::Dense(x) => &x[s * self.n_features..(s + 1) * self.n_features],
            Storage::Sparse { .. } => unreachable!("row_slice on a sparse matrix"),
        }
    }

    /// Entry (s, f).
    #[cfg(test)]
    #[inline]
    pub(crate) fn get(&self, s: usize, f: usize) -> f64 {
        self.row(s).get(f)
    }

    /// The reward r = Phi theta, one entry per state (theta unchecked).
    pub(crate) fn reward(&self, theta: &[f64]) -> Vec<f64> {
        (0..self.n_states).map(|s| self.row(s).dot(theta)).collect()
    }

    /// `out += w * f(s)`.
    #[inline]
    pub fn add_row_scaled(&self, s: usize, w: f64, out: &mut [f64]) {
        self.row(s).add_scaled(w, out);
    }

    /// ||f(s) - f(reference)||^2, summed in column order (columns where both
    /// rows are zero add nothing).
    pub(crate) fn squared_distance(&self, s: usize, reference: usize) -> f64 {
        match (self.row(s), self.row(reference)) {
            (FeatureRow::Sparse(ca, va), FeatureRow::Sparse(cb, vb)) => {
                let (mut i, mut j, mut total) = (0, 0, 0.0);
                while i < ca.len() || j < cb.len() {
                    let (a, b) = match (ca.get(i), cb.get(j)) {
                        (Some(x), Some(y)) if x == y => {
                            i += 1;
                            j += 1;
                            (va[i - 1], vb[j - 1])
                        }
                        (Some(x), y) if y.is_none_or(|y| x < y) => {
                            i += 1;
                            (va[i - 1], 0.0)
                        }
                        _ => {
                            j += 1;
                            (0.0, vb[j - 1])
                        }
                    };
                    total += (a - b) * (a - b);
                }
                total
            }
            (FeatureRow::Dense(a), FeatureRow::Dense(b)) => {
                a.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum()
            }
            _ => unreachable!("both rows come from one matrix"),
        }
    }

    /// Writes f(s) into `out` (length F), zeros included.
    #[inline]
    pub(crate) fn write_row(&self, s: usize, out: &mut [f64]) {
        self.row(s).write_range(0, out);
    }

    /// The whole matrix, row-major `[s, f]` (S x F numbers).
    pub(crate) fn to_dense(&self) -> Vec<f64> {
        match &self.storage {
            Storage::Dense(x) => x.clone(),
            Storage::Sparse { .. } => {
                let mut out = vec![0.0; self.n_states * self.n_features];
                for (s, chunk) in out.chunks_exact_mut(self.n_features.max(1)).enumerate() {
                    self.write_row(s, chunk);
                }
                out
            }
        }
    }

    /// `FeatureMatrix::to_dense`, refused when the S x F numbers exceed
    /// the memory budget ([`crate::memory`]).
    ///
    /// # Errors
    /// [`crate::CoreError::MemoryBudget`].
    pub fn to_dense_within_budget(&self) -> Result<Vec<f64>> {
        let bytes = 8 * self.n_states as u128 * self.n_features as u128;
        crate::memory::check(
            &format!(
                "the dense {} x {} feature matrix",
                self.n_states, self.n_features
            ),
            bytes,
            "read the features a state at a time",
        )?;
        Ok(self.to_dense())
    }

    /// The rows `states`, in that order, in the same layout.
    pub(crate) fn select_rows(&self, states: &[u32]) -> Self {
        match self.layout() {
            FeatureLayout::Dense => Self {
                n_states: states.len(),
                n_features: self.n_features,
                storage: Storage::Dense(
                    states
                        .iter()
                        .flat_map(|&s| self.row_slice(s as usize).iter().copied())
                        .collect(),
                ),
            },
            FeatureLayout::Sparse => {
                let mut rows = FeatureRows::new(self.n_features);
                for &s in states {
                    rows.push_row(self.row(s as usize));
                }
                rows.into_sparse()
            }
        }
    }
}

/// Whether CSR takes under half the memory of the dense matrix, with at
/// least `SPARSE_MIN_FEATURES` columns: "most entries are zero".
fn prefers_sparse(n_states: usize, n_features: usize, nnz: usize) -> bool {
    let dense = 8 * n_states as u128 * n_features as u128;
    let sparse = 8 * (n_states as u128 + 1) + 12 * nnz as u128;
    n_features >= SPARSE_MIN_FEATURES && 2 * sparse < dense
}

/// Feature rows as they are computed, one state at a time, kept as CSR so
/// that no dense `[S, F]` matrix is ever formed on the way.
#[derive(Clone, Debug)]
pub struct FeatureRows {
    n_features: usize,
    offsets: Vec<usize>,
    cols: Vec<u32>,
    values: Vec<f64>,
}

impl FeatureRows {
    /// No rows yet, `n_features` columns.
    pub fn new(n_features: usize) -> Self {
        Self {
            n_features,
            offsets: vec![0],
            cols: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Appends the next state's dense row (length F), keeping its non-zeros.
    pub(crate) fn push_dense(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.n_features);
        for (c, &v) in row.iter().enumerate() {
            // Non-finite values are kept so that the checks can name them.
            if v != 0.0 {
                self.cols.push(c as u32);
                self.values.push(v);
            }
        }
        self.offsets.push(self.cols.len());
    }

    /// Appends the next state's non-zeros, `(feature, value)`, features
    /// ascending.
    pub fn push_sparse(&mut self, row: &[(u32, f64)]) {
        for &(c, v) in row {
            self.cols.push(c);
            self.values.push(v);
        }
        self.offsets.push(self.cols.len());
    }

    fn push_row(&mut self, row: FeatureRow<'_>) {
        for (c, v) in row.iter() {
            if v != 0.0 {
                self.cols.push(c as u32);
                self.values.push(v);
            }
        }
        self.offsets.push(self.cols.len());
    }

    /// Bytes the rows take so far.
    pub fn bytes(&self) -> usize {
        8 * self.offsets.len() + 12 * self.cols.len()
    }

    fn into_sparse(self) -> FeatureMatrix {
        FeatureMatrix {
            n_states: self.offsets.len() - 1,
            n_features: self.n_features,
            storage: Storage::Sparse {
                offsets: self.offsets,
                cols: self.cols,
                values: self.values,
            },
        }
    }

    /// The matrix in `layout`, or in the one `FeatureMatrix::dense_auto`
    /// would pick for `None`.
    ///
    /// # Errors
    /// [`crate::CoreError::MalformedMdp`] if a value is not finite.
    pub fn finish(self, layout: impl Into<Option<FeatureLayout>>) -> Result<FeatureMatrix> {
        let (n, nf) = (self.offsets.len() - 1, self.n_features);
        let layout = layout
            .into()
            .unwrap_or(if prefers_sparse(n, nf, self.cols.len()) {
                FeatureLayout::Sparse
            } else {
                FeatureLayout::Dense
            });
        let sparse = self.into_sparse();
        match layout {
            FeatureLayout::Sparse => match sparse.storage {
                Storage::Sparse {
                    offsets,
                    cols,
                    values,
                } => FeatureMatrix::sparse(n, nf, offsets, cols, values),
                Storage::Dense(_) => unreachable!(),
            },
            FeatureLayout::Dense => {
                let dense = sparse.to_dense();
                drop(sparse);
                FeatureMatrix::dense(n, nf, dense)
            }
        }
    }
}

#[cfg(test)]
mod tests;
