//! `rlsp.TabularMdp`: any finite MDP with linear state features, from
//! numpy or scipy arrays.

use crate::convert::Whole;
use crate::convert::{
    array, count, count_opt, floats, index_array, indices, integers, invalid, vector, OrRaise,
};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::planning::{value_iteration, Reward};
use rlsp::TabularMdp;
use std::sync::Arc;

mod input;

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
pub struct PyTabularMdp {
    pub(crate) inner: Arc<TabularMdp>,
    /// How the MDP was made from a simulator (`rlsp.simulators.Enumeration`),
    /// for `state_index` and `restore`; None for an MDP given as arrays.
    pub(crate) simulator: Option<Py<PyAny>>,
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
        noop: Option<Whole>,
    ) -> PyResult<Self> {
        let noop = count_opt("noop", noop)?;
        let inner = Self::build(transitions, features, feature_names, noop)?;
        Ok(Self {
            inner: Arc::new(inner),
            simulator: None,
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
        noop: Option<Whole>,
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

    /// How the features are stored: "dense" or "sparse" (compressed rows,
    /// chosen when most entries are zero); ``features`` is dense either way.
    #[getter]
    fn feature_layout(&self) -> &'static str {
        match self.inner.features().layout() {
            rlsp::mdp::FeatureLayout::Dense => "dense",
            rlsp::mdp::FeatureLayout::Sparse => "sparse",
        }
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

    /// Number of transitions: the non-zeros of P, counted per state and
    /// action.
    #[getter]
    fn n_transitions(&self) -> usize {
        self.inner.n_transitions()
    }

    /// Number of successor rows stored: a stochastic MDP keeps each
    /// distinct row of P once, however many state-action pairs share it
    /// (S x A for a deterministic MDP).
    #[getter]
    fn n_rows(&self) -> usize {
        self.inner.n_rows()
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
        horizon: Whole,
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
        horizon: Whole,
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

    /// A Gymnasium environment as an MDP: its published table
    /// (``env.unwrapped.P``: FrozenLake, CliffWalking, Taxi) converted
    /// exactly, or the states reachable from its reset state(s) enumerated
    /// breadth-first through its own ``step`` (MiniGrid built in; any
    /// environment through an ``adapter``, ``rlsp.simulators.Adapter``).
    /// ``features(env)`` gives a state's features (MiniGrid has a default
    /// set). The environment is left in the state it was in. Keywords as
    /// ``rlsp.simulators.tabular_mdp``.
    #[staticmethod]
    #[pyo3(signature = (env, features=None, **options))]
    fn from_gymnasium<'py>(
        py: Python<'py>,
        env: &Bound<'py, PyAny>,
        features: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, pyo3::types::PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        from_simulator(py, "tabular_mdp", env, features, options)
    }

    /// How the MDP was made from a simulator
    /// (``rlsp.simulators.Enumeration``: the source, samples per pair, the
    /// largest standard error of an estimated probability), or None.
    #[getter]
    fn simulator(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.simulator.as_ref().map(|s| s.clone_ref(py))
    }

    /// The MDP's index of the environment's current state
    /// (``InvalidInputError`` if it is not one of the MDP's states).
    fn state_index<'py>(&self, env: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.enumeration(env.py())?
            .call_method1("state_index", (env,))
    }

    /// Puts the environment into the MDP's state ``i``.
    fn restore<'py>(&self, env: &Bound<'py, PyAny>, i: &Bound<'py, PyAny>) -> PyResult<()> {
        self.enumeration(env.py())?
            .call_method1("restore", (env, i))?;
        Ok(())
    }

    /// This MDP as seals' ``TabularModelPOMDP``: the same transitions
    /// ``[S, A, S]``, the features as its observation matrix (so
    /// ``from_seals`` gives the MDP back), the ``reward`` given (``[S]``,
    /// ``[S, A]`` or ``[S, A, S]``), ``horizon`` (or None: no limit) and
    /// ``initial_state_dist`` (default: a published table's initial
    /// distribution, else uniform over the reset states, else uniform).
    /// As ``rlsp.simulators.to_seals``.
    #[pyo3(signature = (reward, horizon, initial_state_dist=None))]
    fn to_seals<'py>(
        slf: &Bound<'py, Self>,
        reward: &Bound<'py, PyAny>,
        horizon: &Bound<'py, PyAny>,
        initial_state_dist: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("rlsp.simulators")?
            .getattr("to_seals")?
            .call1((slf, reward, horizon, initial_state_dist))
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
            numpy::PyArray1::from_vec(py, m.features().to_dense_within_budget().or_raise()?),
            m.feature_names().to_vec(),
            self.simulator.as_ref().map(|s| s.clone_ref(py)),
        );
        PyTuple::new(py, [rebuild, args.into_pyobject(py)?.into_any()])
    }
}

impl PyTabularMdp {
    /// The simulator link, or an error saying there is none.
    fn enumeration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.simulator
            .as_ref()
            .map(|s| s.bind(py).clone())
            .ok_or_else(|| {
                invalid("this MDP was not made from a simulator (TabularMdp.from_gymnasium); it has no states to map")
            })
    }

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

/// `rlsp.simulators.<builder>(env, features, **options)`: what the
/// `from_gymnasium` constructors call (the enumeration is Python's, as the
/// environments are).
pub(crate) fn from_simulator<'py>(
    py: Python<'py>,
    builder: &str,
    env: &Bound<'py, PyAny>,
    features: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, pyo3::types::PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    py.import("rlsp.simulators")?
        .getattr(builder)?
        .call((env, features), options)
}

/// An MDP's features as a float64 array `[S, F]`.
pub(crate) fn features_array<'py>(py: Python<'py>, m: &TabularMdp) -> PyResult<Bound<'py, PyAny>> {
    let dense = m.features().to_dense_within_budget().or_raise()?;
    array(py, dense, &[m.n_states(), m.n_features()])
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
    let probs = array(py, policy.probs().into_owned(), &[horizon, n, a])?;
    PyTuple::new(py, [values, probs])
}

/// Rebuilds a pickled `TabularMdp`.
#[pyfunction]
#[pyo3(signature = (n_states, n_actions, noop, offsets, cols, probs, features, feature_names, simulator=None))]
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
    simulator: Option<Py<PyAny>>,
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
    Ok(PyTabularMdp {
        inner: Arc::new(m),
        simulator,
    })
}
