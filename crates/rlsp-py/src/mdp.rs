//! `rlsp.TabularMdp`: any finite MDP with linear state features, from
//! numpy or scipy arrays.

use crate::convert::{
    array, count, count_opt, floats, index_array, indices, integers, invalid, vector, OrRaise,
};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::planning::{value_iteration, Reward};
use rlsp::TabularMdp;
use std::sync::Arc;

/// A finite MDP with linear state features.
///
/// ``TabularMdp(transitions, features, feature_names=None, noop=None)``
///
/// ``transitions`` is one of:
///
/// - a dense float array ``[S, A, S]`` of P(s' | s, a);
/// - a ``scipy.sparse`` matrix or array ``[S*A, S]`` in any format, row
///   ``s*A + a`` (converted as scipy converts, duplicate entries summed);
/// - an integer array ``[S, A]`` of successor states (deterministic).
///
/// ``features`` is a dense ``[S, F]`` array or a ``scipy.sparse`` ``[S, F]``
/// matrix; ``feature_names`` default to ``f0, f1, ...``. ``noop`` is the
/// index of the do-nothing action; without it the methods that compare with
/// doing nothing (relative reachability) raise ``InvalidInputError``.
///
/// Every row of P must sum to 1 (within 1e-9) with non-negative finite
/// entries; violations raise ``InvalidInputError`` naming the state and
/// action.
#[pyclass(name = "TabularMdp", module = "rlsp", frozen)]
#[derive(Clone)]
pub struct PyTabularMdp {
    pub(crate) inner: Arc<TabularMdp>,
}

/// Features as a dense row-major `[S, F]` vector, from a dense or sparse
/// array, with the number of features.
fn read_features(obj: &Bound<'_, PyAny>, n_states: usize) -> PyResult<(Vec<f64>, usize)> {
    let dense = if obj.hasattr("toarray")? {
        obj.call_method0("toarray")?
    } else {
        obj.clone()
    };
    let (values, shape) = floats("features", &dense)?;
    match shape[..] {
        [s, f] if s == n_states => Ok((values, f)),
        _ => Err(invalid(format!(
            "features must be an [S, F] array with S = {n_states} rows (one per state), got shape {shape:?}"
        ))),
    }
}

fn names(given: Option<Vec<String>>, n_features: usize) -> PyResult<Vec<String>> {
    match given {
        None => Ok((0..n_features).map(|i| format!("f{i}")).collect()),
        Some(n) if n.len() == n_features => Ok(n),
        Some(n) => Err(invalid(format!(
            "feature_names has {} names but features has {n_features} columns",
            n.len()
        ))),
    }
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

/// The number of states of a transitions argument, before it is read.
fn shape_of(obj: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    obj.getattr("shape")
        .and_then(|s| s.extract::<Vec<usize>>())
        .or_else(|_| Ok(floats("transitions", obj)?.1))
}

impl PyTabularMdp {
    /// The MDP of `TabularMdp(...)`, from whichever of the three forms of
    /// transitions was given.
    fn build(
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
        let (f, nf) = read_features(features, n_states)?;
        let names = names(feature_names, nf)?;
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
        let (f, nf) = read_features(features, n_states)?;
        let names = names(feature_names, nf)?;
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
        let (f, nf) = read_features(features, n_states)?;
        let names = names(feature_names, nf)?;
        transitions
            .py()
            .detach(|| TabularMdp::from_dense(n_states, n_actions, noop, &p, f, names))
            .or_raise()
    }
}

/// A state reward `[S]` or per-step reward `[H + 1, S]` as a flat vector.
fn reward_arg(
    obj: &Bound<'_, PyAny>,
    n_states: usize,
    horizon: usize,
) -> PyResult<(Vec<f64>, bool)> {
    let (r, shape) = floats("reward", obj)?;
    match shape[..] {
        [s] if s == n_states => Ok((r, false)),
        [h, s] if s == n_states && h == horizon + 1 => Ok((r, true)),
        _ => Err(invalid(format!(
            "reward must be [S] = [{n_states}] or [H + 1, S] = [{}, {n_states}], got shape {shape:?}",
            horizon + 1
        ))),
    }
}

#[pymethods]
impl PyTabularMdp {
    #[new]
    #[pyo3(signature = (transitions, features, feature_names=None, noop=None))]
    fn new(
        transitions: &Bound<'_, PyAny>,
        features: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<i64>,
    ) -> PyResult<Self> {
        let noop = count_opt("noop", noop)?;
        let inner = Self::build(transitions, features, feature_names, noop)?;
        Ok(Self {
            inner: Arc::new(inner),
        })
    }

    /// A ``seals`` tabular environment as an MDP: its ``transition_matrix``
    /// ``[S, A, S]`` and its ``observation_matrix`` as the features
    /// (``feature_names`` default to ``f0, f1, ...``).
    #[staticmethod]
    #[pyo3(signature = (env, feature_names=None, noop=None))]
    fn from_seals(
        env: &Bound<'_, PyAny>,
        feature_names: Option<Vec<String>>,
        noop: Option<i64>,
    ) -> PyResult<Self> {
        let env = if env.hasattr("transition_matrix")? || !env.hasattr("unwrapped")? {
            env.clone()
        } else {
            env.getattr("unwrapped")?
        };
        // TabularModelEnv has observation_matrix; TabularModelMDP only a
        // feature_matrix.
        let features = ["observation_matrix", "feature_matrix"]
            .into_iter()
            .find(|name| env.hasattr(*name).unwrap_or(false));
        let (true, Some(features)) = (env.hasattr("transition_matrix")?, features) else {
            return Err(invalid(
                "from_seals needs a seals tabular environment (with transition_matrix and observation_matrix or feature_matrix)",
            ));
        };
        Self::new(
            &env.getattr("transition_matrix")?,
            &env.getattr(features)?,
            feature_names,
            noop,
        )
    }

    /// Number of states S.
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }

    /// Number of actions A.
    #[getter]
    fn n_actions(&self) -> usize {
        self.inner.n_actions()
    }

    /// Number of features F.
    #[getter]
    fn n_features(&self) -> usize {
        self.inner.n_features()
    }

    /// The no-op action, or None.
    #[getter]
    fn noop(&self) -> Option<usize> {
        self.inner.noop()
    }

    /// Whether every action has exactly one successor.
    #[getter]
    fn is_deterministic(&self) -> bool {
        self.inner.is_deterministic()
    }

    /// The feature names, in column order.
    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.inner.feature_names().to_vec()
    }

    /// The features, a float64 array ``[S, F]`` (a copy).
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        features_array(py, &self.inner)
    }

    /// The transitions as a ``scipy.sparse.csr_matrix`` ``[S*A, S]``, row
    /// ``s*A + a``.
    #[getter]
    fn transitions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        csr_matrix(py, &self.inner)
    }

    /// The reward r = Phi theta of every state, ``[S]``.
    fn reward<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let theta = vector("theta", theta)?;
        let r = self.inner.reward(&theta).or_raise()?;
        let n = r.len();
        array(py, r, &[n])
    }

    /// Soft value iteration over ``horizon`` actions at ``temperature``
    /// (> 0) for a state reward ``[S]`` (the same at every step) or
    /// ``[H + 1, S]``. Returns ``(values [H + 1, S], policy [H, S, A])``
    /// with ``policy[t, s, a]`` = pi_t(a | s).
    #[pyo3(signature = (reward, horizon, temperature=1.0))]
    fn soft_value_iteration<'py>(
        &self,
        py: Python<'py>,
        reward: &Bound<'py, PyAny>,
        horizon: i64,
        temperature: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let horizon = count("horizon", horizon)?;
        if temperature.is_nan() || temperature <= 0.0 {
            return Err(invalid(format!(
                "temperature must be positive for soft value iteration, got {temperature} (use hard_value_iteration for 0)"
            )));
        }
        self.plan(py, reward, horizon, temperature)
    }

    /// Hard (max) value iteration: as ``soft_value_iteration`` at
    /// temperature 0; the policy puts probability 1 on the lowest-index best
    /// action.
    fn hard_value_iteration<'py>(
        &self,
        py: Python<'py>,
        reward: &Bound<'py, PyAny>,
        horizon: i64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let horizon = count("horizon", horizon)?;
        self.plan(py, reward, horizon, 0.0)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "TabularMdp(n_states={}, n_actions={}, n_features={}, noop={}, {})",
            m.n_states(),
            m.n_actions(),
            m.n_features(),
            m.noop().map_or("None".to_string(), |a| a.to_string()),
            if m.is_deterministic() {
                "deterministic"
            } else {
                "stochastic"
            }
        )
    }

    /// Pickles as its transitions rows, features, names and no-op.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let m = &self.inner;
        let (offsets, cols, probs) = m.to_rows();
        let rebuild = py.import("rlsp._rlsp")?.getattr("_mdp_from_rows")?;
        let args = (
            m.n_states(),
            m.n_actions(),
            m.noop(),
            index_array(py, &offsets),
            index_array(py, &cols),
            numpy::PyArray1::from_vec(py, probs),
            numpy::PyArray1::from_slice(py, m.features()),
            m.feature_names().to_vec(),
        );
        PyTuple::new(py, [rebuild, args.into_pyobject(py)?.into_any()])
    }
}

impl PyTabularMdp {
    fn plan<'py>(
        &self,
        py: Python<'py>,
        reward: &Bound<'py, PyAny>,
        horizon: usize,
        temperature: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (r, per_step) = reward_arg(reward, self.inner.n_states(), horizon)?;
        plan(py, &self.inner, &r, per_step, horizon, temperature)
    }
}

/// An MDP's features as a float64 array `[S, F]`.
pub(crate) fn features_array<'py>(py: Python<'py>, m: &TabularMdp) -> PyResult<Bound<'py, PyAny>> {
    array(py, m.features().to_vec(), &[m.n_states(), m.n_features()])
}

/// An MDP's transitions as a `scipy.sparse.csr_matrix` `[S*A, S]`.
pub(crate) fn csr_matrix<'py>(py: Python<'py>, m: &TabularMdp) -> PyResult<Bound<'py, PyAny>> {
    let (offsets, cols, probs) = m.to_rows();
    let sparse = py.import("scipy.sparse")?;
    let data = (
        numpy::PyArray1::from_vec(py, probs),
        index_array(py, &cols),
        index_array(py, &offsets),
    );
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("shape", (m.n_states() * m.n_actions(), m.n_states()))?;
    sparse.getattr("csr_matrix")?.call((data,), Some(&kwargs))
}

/// Value iteration without the GIL for a reward `[S]` (or `[H + 1, S]` if
/// `per_step`): `(values [H + 1, S], policy [H, S, A])`.
pub(crate) fn plan<'py>(
    py: Python<'py>,
    m: &TabularMdp,
    r: &[f64],
    per_step: bool,
    horizon: usize,
    temperature: f64,
) -> PyResult<Bound<'py, PyTuple>> {
    let policy = py
        .detach(|| {
            let reward = if per_step {
                Reward::PerStep(r)
            } else {
                Reward::Stationary(r)
            };
            value_iteration(m, reward, horizon, temperature)
        })
        .or_raise()?;
    let (n, a) = (m.n_states(), m.n_actions());
    let values = array(py, policy.values().to_vec(), &[horizon + 1, n])?;
    let probs = array(py, policy.probs().to_vec(), &[horizon, n, a])?;
    PyTuple::new(py, [values, probs])
}

/// Rebuilds a pickled `TabularMdp`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn _mdp_from_rows(
    n_states: usize,
    n_actions: usize,
    noop: Option<usize>,
    offsets: &Bound<'_, PyAny>,
    cols: &Bound<'_, PyAny>,
    probs: &Bound<'_, PyAny>,
    features: &Bound<'_, PyAny>,
    feature_names: Vec<String>,
) -> PyResult<PyTabularMdp> {
    let read = |what: &str, obj: &Bound<'_, PyAny>| -> PyResult<Vec<usize>> {
        let (v, _) = integers(obj)?.ok_or_else(|| invalid(format!("{what} must be integers")))?;
        indices(what, &v)
    };
    let m = TabularMdp::from_rows(
        n_states,
        n_actions,
        noop,
        &read("offsets", offsets)?,
        &read("successors", cols)?,
        &vector("probabilities", probs)?,
        vector("features", features)?,
        feature_names,
    )
    .or_raise()?;
    Ok(PyTabularMdp { inner: Arc::new(m) })
}
