//! Reading `TabularMdp(...)`'s arguments: the three forms of transitions
//! and the features, checked and converted before the library builds the
//! MDP.

use super::PyTabularMdp;
use crate::convert::{floats, indices, integers, invalid, vector, OrRaise};
use pyo3::prelude::*;
use rlsp::TabularMdp;

/// Features as a dense row-major `[S, F]` vector, from a dense or sparse
/// array, with their names (given, or `f0`, `f1`, ...).
fn read_features(
    obj: &Bound<'_, PyAny>,
    names: Option<Vec<String>>,
    n_states: usize,
) -> PyResult<(Vec<f64>, Vec<String>)> {
    let dense = if obj.hasattr("toarray")? {
        obj.call_method0("toarray")?
    } else {
        obj.clone()
    };
    let (values, shape) = floats("features", &dense)?;
    let [s, n_features] = shape[..] else {
        return Err(bad_features(n_states, &shape));
    };
    if s != n_states {
        return Err(bad_features(n_states, &shape));
    }
    let names = match names {
        None => (0..n_features).map(|i| format!("f{i}")).collect(),
        Some(n) if n.len() == n_features => n,
        Some(n) => {
            return Err(invalid(format!(
                "feature_names has {} names but features has {n_features} columns",
                n.len()
            )))
        }
    };
    Ok((values, names))
}

fn bad_features(n_states: usize, shape: &[usize]) -> PyErr {
    invalid(format!(
        "features must be an [S, F] array with S = {n_states} rows (one per state), got shape {shape:?}"
    ))
}

/// Whether an array's values are floats narrower than f64 (float32 rows of
/// probabilities sum to 1 only within about 1e-7).
fn low_precision(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let Ok(dtype) = obj.getattr("dtype") else {
        return Ok(false);
    };
    let kind: String = dtype.getattr("kind")?.extract()?;
    let size: usize = dtype.getattr("itemsize")?.extract()?;
    Ok(kind == "f" && size < 8)
}

/// Divides a row of probabilities by its sum where that sum is 1 to the
/// precision of float32 (within 1e-5); rows further off are left for the
/// library's check to name.
fn renormalise(row: &mut [f64]) {
    let total: f64 = row.iter().sum();
    if (total - 1.0).abs() <= 1e-5 && total.is_finite() {
        row.iter_mut().for_each(|p| *p /= total);
    }
}

/// The shape of a sparse transitions argument, before it is read (from
/// the array itself for an object without `shape`).
fn shape_of(obj: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    obj.getattr("shape")
        .and_then(|s| s.extract::<Vec<usize>>())
        .or_else(|_| Ok(floats("transitions", obj)?.1))
}

impl PyTabularMdp {
    /// The MDP of `TabularMdp(...)`, from whichever of the three forms of
    /// transitions was given.
    pub(super) fn build(
        transitions: &Bound<'_, PyAny>,
        features: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<usize>,
    ) -> PyResult<TabularMdp> {
        if transitions.hasattr("tocsr")? {
            return Self::from_sparse(transitions, features, feature_names, noop);
        }
        if let Some((next, shape)) = integers(transitions)?.filter(|(_, shape)| shape.len() != 3) {
            return Self::from_successors(&next, &shape, features, feature_names, noop);
        }
        Self::from_dense(transitions, features, feature_names, noop)
    }

    /// Transitions given as a `scipy.sparse` `[S*A, S]` matrix, read through
    /// a CSR copy so that the caller's matrix is left as it was.
    fn from_sparse(
        transitions: &Bound<'_, PyAny>,
        features: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<usize>,
    ) -> PyResult<TabularMdp> {
        let shape = shape_of(transitions)?;
        let (rows, n_states) = match shape[..] {
            [r, s] if s > 0 && r % s == 0 && r > 0 => (r, s),
            _ => {
                return Err(invalid(format!(
                    "sparse transitions must be [S*A, S] (row s*A + a), got shape {shape:?}"
                )))
            }
        };
        let csr = transitions.call_method0("tocsr")?.call_method0("copy")?;
        csr.call_method0("sum_duplicates")?;
        let not_integer = || invalid("sparse transitions: tocsr() gave non-integer indices");
        let (indptr, _) = integers(&csr.getattr("indptr")?)?.ok_or_else(not_integer)?;
        let (cols, _) = integers(&csr.getattr("indices")?)?.ok_or_else(not_integer)?;
        let mut probs = vector("transitions", &csr.getattr("data")?)?;
        let (f, names) = read_features(features, feature_names, n_states)?;
        let offsets = indices("transitions", &indptr)?;
        // Slicing by malformed offsets would panic; the library names them instead.
        let consistent =
            offsets.last() == Some(&probs.len()) && offsets.windows(2).all(|w| w[0] <= w[1]);
        if consistent && low_precision(&csr.getattr("data")?)? {
            for w in offsets.windows(2) {
                renormalise(&mut probs[w[0]..w[1]]);
            }
        }
        let cols = indices("transitions", &cols)?;
        transitions
            .py()
            .detach(|| {
                TabularMdp::from_rows(
                    n_states,
                    rows / n_states,
                    noop,
                    &offsets,
                    &cols,
                    &probs,
                    f,
                    names,
                )
            })
            .or_raise()
    }

    /// Transitions given as an integer `[S, A]` table of successor states
    /// (a deterministic MDP).
    fn from_successors(
        next: &[i64],
        shape: &[usize],
        features: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<usize>,
    ) -> PyResult<TabularMdp> {
        let [n_states, n_actions] = shape[..] else {
            return Err(invalid(format!(
                "integer transitions must be an [S, A] table of successor states, got shape {shape:?}"
            )));
        };
        let next = indices("transitions", next)?;
        let offsets: Vec<usize> = (0..=next.len()).collect();
        let ones = vec![1.0; next.len()];
        let (f, names) = read_features(features, feature_names, n_states)?;
        features
            .py()
            .detach(|| {
                TabularMdp::from_rows(n_states, n_actions, noop, &offsets, &next, &ones, f, names)
            })
            .or_raise()
    }

    /// Transitions given as a dense float `[S, A, S]` array of probabilities.
    fn from_dense(
        transitions: &Bound<'_, PyAny>,
        features: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<usize>,
    ) -> PyResult<TabularMdp> {
        let (mut p, shape) = floats("transitions", transitions)?;
        let [n_states, n_actions, n_next] = shape[..] else {
            return Err(invalid(format!(
                "dense transitions must be an [S, A, S] array of probabilities (or an integer [S, A] successor table, or scipy.sparse [S*A, S]), got shape {shape:?}"
            )));
        };
        if n_next != n_states {
            return Err(invalid(format!(
                "dense transitions must be [S, A, S] with the same S twice, got shape {shape:?}"
            )));
        }
        if low_precision(transitions)? {
            for row in p.chunks_mut(n_states.max(1)) {
                renormalise(row);
            }
        }
        let (f, names) = read_features(features, feature_names, n_states)?;
        transitions
            .py()
            .detach(|| TabularMdp::from_dense(n_states, n_actions, noop, &p, f, names))
            .or_raise()
    }
}
