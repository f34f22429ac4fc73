//! One state's row of the feature matrix, in either layout.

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
    pub(crate) fn dot(&self, theta: &[f64]) -> f64 {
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
    pub(crate) fn add_scaled(&self, w: f64, out: &mut [f64]) {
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
    pub(crate) fn write_range(&self, lo: usize, out: &mut [f64]) {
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
