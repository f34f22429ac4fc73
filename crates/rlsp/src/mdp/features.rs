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
pub const SPARSE_MIN_FEATURES: usize = 16;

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

/// One state's features, f(s), in the layout of its matrix.
#[derive(Clone, Copy, Debug)]
pub enum FeatureRow<'a> {
    /// Every entry.
    Dense(&'a [f64]),
    /// Columns (ascending) and values of the non-zeros.
    Sparse(&'a [u32], &'a [f64]),
}

impl FeatureRow<'_> {
    /// Entry `f` of the row.
    #[inline]
    pub fn get(&self, f: usize) -> f64 {
        match *self {
            FeatureRow::Dense(x) => x[f],
            FeatureRow::Sparse(cols, values) => {
                cols.binary_search(&(f as u32)).map_or(0.0, |i| values[i])
            }
        }
    }

    /// Iterates `(column, value)` over the stored entries, columns ascending
    /// (every column for a dense row).
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (dense, cols, values): (&[f64], &[u32], &[f64]) = match *self {
            FeatureRow::Dense(x) => (x, &[], &[]),
            FeatureRow::Sparse(c, v) => (&[], c, v),
        };
        let d = dense.iter().copied().enumerate();
        let s = cols.iter().zip(values).map(|(&c, &v)| (c as usize, v));
        d.chain(s)
    }

    /// theta . f(s), summed in column order.
    #[inline]
    pub fn dot(&self, theta: &[f64]) -> f64 {
        match *self {
            FeatureRow::Dense(x) => x.iter().zip(theta).map(|(f, t)| f * t).sum(),
            FeatureRow::Sparse(cols, values) => cols
                .iter()
                .zip(values)
                .map(|(&c, v)| v * theta[c as usize])
                .sum(),
        }
    }

    /// `out += w * f(s)`.
    #[inline]
    pub fn add_scaled(&self, w: f64, out: &mut [f64]) {
        match *self {
            FeatureRow::Dense(x) => out.iter_mut().zip(x).for_each(|(o, f)| *o += w * f),
            FeatureRow::Sparse(cols, values) => {
                for (&c, &v) in cols.iter().zip(values) {
                    out[c as usize] += w * v;
                }
            }
        }
    }

    /// Writes columns `lo..lo + out.len()` of f(s) into `out` (zeros
    /// included).
    #[inline]
    pub fn write_range(&self, lo: usize, out: &mut [f64]) {
        match *self {
            FeatureRow::Dense(x) => out.copy_from_slice(&x[lo..lo + out.len()]),
            FeatureRow::Sparse(cols, values) => {
                out.fill(0.0);
                let hi = lo + out.len();
                for (&c, &v) in cols.iter().zip(values) {
                    let c = c as usize;
                    if (lo..hi).contains(&c) {
                        out[c - lo] = v;
                    }
                }
            }
        }
    }

    /// The row as a dense vector.
    pub fn to_vec(&self, n_features: usize) -> Vec<f64> {
        let mut out = vec![0.0; n_features];
        self.write_range(0, &mut out);
        out
    }
}

impl FeatureMatrix {
    /// A dense row-major `[n_states, n_features]` matrix.
    ///
    /// # Errors
    /// [`crate::RlspError::MalformedMdp`] if `values` has the wrong length or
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

    /// A dense matrix in the layout [`FeatureMatrix::auto`] picks.
    ///
    /// # Errors
    /// As [`FeatureMatrix::dense`].
    pub fn dense_auto(n_states: usize, n_features: usize, values: Vec<f64>) -> Result<Self> {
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
    /// [`crate::RlspError::MalformedMdp`] for inconsistent offsets, a column
    /// out of range or out of order, or a value that is not finite.
    pub fn sparse(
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
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of features (columns).
    #[inline]
    pub fn n_features(&self) -> usize {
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
    pub fn nnz(&self) -> usize {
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
    #[inline]
    pub fn get(&self, s: usize, f: usize) -> f64 {
        self.row(s).get(f)
    }

    /// The reward r = Phi theta, one entry per state (theta unchecked).
    pub fn reward(&self, theta: &[f64]) -> Vec<f64> {
        (0..self.n_states).map(|s| self.row(s).dot(theta)).collect()
    }

    /// `out += w * f(s)`.
    #[inline]
    pub fn add_row_scaled(&self, s: usize, w: f64, out: &mut [f64]) {
        self.row(s).add_scaled(w, out);
    }

    /// ||f(s) - f(reference)||^2, summed in column order (columns where both
    /// rows are zero add nothing).
    pub fn squared_distance(&self, s: usize, reference: usize) -> f64 {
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
    pub fn write_row(&self, s: usize, out: &mut [f64]) {
        self.row(s).write_range(0, out);
    }

    /// The whole matrix, row-major `[s, f]` (S x F numbers).
    pub fn to_dense(&self) -> Vec<f64> {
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

    /// [`FeatureMatrix::to_dense`], refused when the S x F numbers exceed
    /// the memory budget ([`crate::memory`]).
    ///
    /// # Errors
    /// [`crate::RlspError::MemoryBudget`].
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
    pub fn select_rows(&self, states: &[u32]) -> Self {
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
/// least [`SPARSE_MIN_FEATURES`] columns: "most entries are zero".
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
    pub fn push_dense(&mut self, row: &[f64]) {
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

    /// The matrix in `layout`, or in the one [`FeatureMatrix::dense_auto`]
    /// would pick for `None`.
    ///
    /// # Errors
    /// [`crate::RlspError::MalformedMdp`] if a value is not finite.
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
mod tests {
    use super::*;

    fn example() -> Vec<f64> {
        // 3 states x 4 features; state 1 has no non-zero.
        vec![1.0, 0.0, 0.0, 2.5, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 3.0, 0.0]
    }

    #[test]
    fn both_layouts_agree_on_every_operation() {
        let dense = FeatureMatrix::dense(3, 4, example()).unwrap();
        let mut rows = FeatureRows::new(4);
        for r in example().chunks(4) {
            rows.push_dense(r);
        }
        let sparse = rows.finish(FeatureLayout::Sparse).unwrap();
        assert_eq!(sparse.layout(), FeatureLayout::Sparse);
        assert_eq!(sparse.nnz(), 4);
        let theta = [0.5, -2.0, 4.0, 1.0];
        assert_eq!(dense.reward(&theta), sparse.reward(&theta));
        assert_eq!(sparse.reward(&theta), vec![3.0, 0.0, 14.0]);
        assert_eq!(dense.to_dense(), sparse.to_dense());
        for s in 0..3 {
            let (mut a, mut b) = (vec![1.0; 4], vec![1.0; 4]);
            dense.add_row_scaled(s, 2.0, &mut a);
            sparse.add_row_scaled(s, 2.0, &mut b);
            assert_eq!(a, b);
            for f in 0..4 {
                assert_eq!(dense.get(s, f), sparse.get(s, f));
            }
            let (mut a, mut b) = (vec![9.0; 2], vec![9.0; 2]);
            dense.row(s).write_range(2, &mut a);
            sparse.row(s).write_range(2, &mut b);
            assert_eq!(a, b);
        }
        assert_eq!(
            dense.select_rows(&[2, 0]).to_dense(),
            sparse.select_rows(&[2, 0]).to_dense()
        );
    }

    #[test]
    fn the_automatic_choice_needs_many_columns_and_mostly_zeros() {
        assert!(!prefers_sparse(1000, 4, 0));
        assert!(prefers_sparse(1000, 100, 1000));
        assert!(!prefers_sparse(1000, 100, 50_000));
        let onehot: Vec<f64> = (0..20 * 20).map(|i| f64::from(i % 21 == 0)).collect();
        let m = FeatureMatrix::dense_auto(20, 20, onehot).unwrap();
        assert_eq!(m.layout(), FeatureLayout::Sparse);
    }

    #[test]
    fn bad_sparse_input_is_an_error() {
        assert!(FeatureMatrix::sparse(2, 3, vec![0, 1], vec![0], vec![1.0]).is_err());
        assert!(FeatureMatrix::sparse(1, 3, vec![0, 2], vec![2, 1], vec![1.0, 1.0]).is_err());
        assert!(FeatureMatrix::sparse(1, 3, vec![0, 1], vec![3], vec![1.0]).is_err());
        assert!(FeatureMatrix::sparse(1, 3, vec![0, 1], vec![0], vec![f64::NAN]).is_err());
        assert!(FeatureMatrix::dense(1, 2, vec![0.0, f64::INFINITY]).is_err());
    }
}
