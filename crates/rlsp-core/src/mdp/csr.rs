//! Compressed rows, the storage of both transition directions.

/// Successors of one state-action pair, or predecessors of one state.
///
/// Iterates `(index, probability)`. For a deterministic MDP every probability
/// is exactly 1.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    indices: &'a [u32],
    /// Empty when every probability is 1.
    probs: &'a [f64],
    /// Natural logarithms of `probs` (empty with it).
    log_probs: &'a [f64],
}

impl<'a> Row<'a> {
    /// Number of entries.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.indices.len()
    }

    /// Whether the row has no entry.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// The indices, without probabilities.
    #[inline]
    pub(crate) fn indices(&self) -> &'a [u32] {
        self.indices
    }

    /// The indices, probabilities and their logarithms as slices (the last
    /// two empty when every probability is 1; the logarithms also empty
    /// for an MDP's own rows, which are stored without them), for tight
    /// loops.
    #[inline]
    pub(crate) fn parts(&self) -> (&'a [u32], &'a [f64], &'a [f64]) {
        (self.indices, self.probs, self.log_probs)
    }

    /// Iterates `(index, probability)`.
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + 'a {
        let probs = self.probs;
        self.indices
            .iter()
            .enumerate()
            .map(move |(i, &j)| (j as usize, if probs.is_empty() { 1.0 } else { probs[i] }))
    }
}

/// Compressed rows: row `i` holds `indices[offsets[i]..offsets[i + 1]]`, or
/// just `indices[i]` when `offsets` is empty (one entry per row).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Csr {
    pub(crate) offsets: Vec<u32>,
    pub(crate) indices: Vec<u32>,
    pub(crate) probs: Vec<f64>,
    pub(crate) log_probs: Vec<f64>,
}

impl Csr {
    /// No rows.
    pub(crate) fn empty() -> Self {
        Self {
            offsets: Vec::new(),
            indices: Vec::new(),
            probs: Vec::new(),
            log_probs: Vec::new(),
        }
    }

    #[inline(always)]
    pub(crate) fn row(&self, i: usize) -> Row<'_> {
        let (lo, hi) = if self.offsets.is_empty() {
            (i, i + 1)
        } else {
            (self.offsets[i] as usize, self.offsets[i + 1] as usize)
        };
        Row {
            indices: &self.indices[lo..hi],
            probs: if self.probs.is_empty() {
                &[]
            } else {
                &self.probs[lo..hi]
            },
            log_probs: if self.log_probs.is_empty() {
                &[]
            } else {
                &self.log_probs[lo..hi]
            },
        }
    }

    /// Row `i` of rows that all have offsets and probabilities (nature's
    /// rows): (indices, probabilities, their logarithms), without
    /// [`Csr::row`]'s layout tests, which the adjoint pass's per-outcome
    /// loops would pay for on every row.
    #[inline(always)]
    pub(crate) fn full_row(&self, i: usize) -> (&[u32], &[f64], &[f64]) {
        debug_assert!(!self.offsets.is_empty() && self.probs.len() == self.indices.len());
        let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (
            &self.indices[lo..hi],
            &self.probs[lo..hi],
            &self.log_probs[lo..hi],
        )
    }

    /// Row `i` of rows that all have offsets and probabilities, as
    /// (indices, probabilities): [`Csr::full_row`] without the logarithms,
    /// for the backward steps of planning.
    #[inline(always)]
    pub(crate) fn probability_row(&self, i: usize) -> (&[u32], &[f64]) {
        debug_assert!(!self.offsets.is_empty() && self.probs.len() == self.indices.len());
        let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.indices[lo..hi], &self.probs[lo..hi])
    }

    /// Bytes the rows take.
    pub(crate) fn bytes(&self) -> usize {
        4 * (self.offsets.len() + self.indices.len())
            + 8 * (self.probs.len() + self.log_probs.len())
    }

    pub(crate) fn n_rows(&self) -> usize {
        if self.offsets.is_empty() {
            self.indices.len()
        } else {
            self.offsets.len() - 1
        }
    }

    pub(crate) fn with_logs(mut self) -> Self {
        self.log_probs = self.probs.iter().map(|p| p.ln()).collect();
        self
    }

    /// The transpose of a `n_rows x n_cols` matrix, by counting sort (rows of
    /// the result are sorted by column of the input).
    pub(crate) fn transpose(&self, n_cols: usize) -> Csr {
        self.transpose_with(n_cols, true)
    }

    /// [`Csr::transpose`], with the logarithms of the probabilities only if
    /// `logs` (rows without probabilities, a successor table or a map from
    /// pairs to rows, have none to move).
    pub(crate) fn transpose_with(&self, n_cols: usize, logs: bool) -> Csr {
        let mut counts = vec![0u32; n_cols + 1];
        for &j in &self.indices {
            counts[j as usize + 1] += 1;
        }
        for j in 0..n_cols {
            counts[j + 1] += counts[j];
        }
        let offsets = counts.clone();
        let mut next = counts;
        let mut indices = vec![0u32; self.indices.len()];
        let mut probs = vec![0.0; self.probs.len()];
        // The logarithms move with their probabilities (or are formed once
        // where the input has none).
        let copy_logs = logs && self.log_probs.len() == self.probs.len();
        let mut log_probs = vec![0.0; if copy_logs { self.probs.len() } else { 0 }];
        for i in 0..self.n_rows() {
            let (lo, hi) = if self.offsets.is_empty() {
                (i, i + 1)
            } else {
                (self.offsets[i] as usize, self.offsets[i + 1] as usize)
            };
            for k in lo..hi {
                let j = self.indices[k] as usize;
                let at = next[j] as usize;
                indices[at] = i as u32;
                if !self.probs.is_empty() {
                    probs[at] = self.probs[k];
                    if copy_logs {
                        log_probs[at] = self.log_probs[k];
                    }
                }
                next[j] += 1;
            }
        }
        let transposed = Csr {
            offsets,
            indices,
            probs,
            log_probs,
        };
        if copy_logs || !logs {
            transposed
        } else {
            transposed.with_logs()
        }
    }
}
