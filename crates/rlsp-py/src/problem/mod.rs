//! `rlsp.Problem`: an RLSP problem (built-in, from a file, or on a user's
//! MDP) and every computation on it.

use crate::convert::Whole;
use crate::convert::{array, count, count_opt, error, invalid, lib_error, vector, Kind, OrRaise};
use crate::mdp::PyTabularMdp;
use crate::options;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::evaluation::{self, RlspParams};
use rlsp::inference::{GradientAlgorithm, InferenceProblem};
use rlsp::{problem_file, Initial, Prior, TabularWorld};
use std::sync::{Arc, Mutex};

mod ask;
mod ask_browser;
mod compute;
mod likelihood;
mod past;
mod posterior;
mod simulator;

/// Where a problem came from, which is how it pickles: a built-in by name,
/// a file by its text, a user's MDP by its parts.
#[derive(Clone)]
enum Source {
    Name(String),
    File { path: String, text: String },
    Custom,
}

/// The posterior p(s_0 | theta) of one (start, horizon, temperature), kept
/// between calls: building it (reachable layers, outcomes) costs about as
/// much as a gradient on small problems.
struct Cached {
    start: Initial,
    horizon: usize,
    temperature: f64,
    inference: Arc<InferenceProblem<'static>>,
}

/// An RLSP problem: a world (built-in environment or ``TabularMdp``),
/// Alice's start, horizon and temperature, the observed state s_0, and the
/// specified and true rewards.
///
/// ``Problem(mdp, observed_state, horizon, theta_spec, theta_true=None,
/// initial_state=None, temperature=1.0, name="custom")``: without an
/// ``initial_state`` Alice's start is uniform over all states.
/// ``Problem.by_name("room/default")`` and ``Problem.from_file(path)`` give
/// the built-in problems and problem files.
#[pyclass(name = "Problem", module = "rlsp", frozen)]
pub struct PyProblem {
    inner: rlsp::Problem,
    source: Source,
    /// The file's goal names (`goals = [..]`), so that `to_toml` keeps them.
    goal_names: Vec<String>,
    cache: Mutex<Option<Cached>>,
    /// The simulator link of the MDP it was built on (`TabularMdp.simulator`).
    simulator: Option<Py<PyAny>>,
}

impl PyProblem {
    /// The library's problem.
    pub(crate) fn inner(&self) -> &rlsp::Problem {
        &self.inner
    }

    fn wrap(inner: rlsp::Problem, source: Source) -> Self {
        Self {
            inner,
            source,
            goal_names: Vec::new(),
            cache: Mutex::new(None),
            simulator: None,
        }
    }

    /// The likelihood's posterior (no prior) for these settings, cached.
    fn likelihood(
        &self,
        py: Python<'_>,
        start: Option<&Bound<'_, PyAny>>,
        horizon: Option<Whole>,
        temperature: Option<f64>,
    ) -> PyResult<Arc<InferenceProblem<'static>>> {
        let p = &self.inner;
        let opts = rlsp::options::RlspOptions {
            start: options::start(start)?,
            horizon: count_opt("horizon", horizon)?.map(rlsp::options::HorizonOption::Actions),
            temperature,
            ..Default::default()
        };
        let (start, horizon, temperature) = opts.likelihood_settings(p).or_raise()?;
        let same = |c: &Cached| {
            c.start == start
                && c.horizon == horizon
                && c.temperature.to_bits() == temperature.to_bits()
        };
        // The lock is never held while the GIL is released: a thread
        // waiting for it with the GIL would block the builder's return.
        if let Some(c) = self.lock().as_ref().filter(|c| same(c)) {
            return Ok(Arc::clone(&c.inference));
        }
        let mdp = p.world.shared_mdp();
        let inference = py
            .detach(|| {
                InferenceProblem::new(
                    mdp,
                    p.observed_state,
                    &start,
                    horizon,
                    temperature,
                    Prior::None,
                )
            })
            .or_raise()?;
        let inference = Arc::new(inference);
        *self.lock() = Some(Cached {
            start,
            horizon,
            temperature,
            inference: Arc::clone(&inference),
        });
        Ok(inference)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Cached>> {
        self.cache.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `theta_alice=` as `rlsp evaluate --theta-file` takes it: the path of
    /// a saved inference (str or PathLike), weights by feature name (a dict
    /// or "name=value" text), or an array.
    fn theta_alice(&self, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let py = obj.py();
        let path_like = py.import("os")?.getattr("PathLike")?;
        if obj.is_instance(&path_like)? || obj.extract::<String>().is_ok() {
            let text: String = py.import("os")?.call_method1("fspath", (obj,))?.extract()?;
            return rlsp::theta::theta_alice(&text, &self.inner).map_err(lib_error);
        }
        if obj.cast::<pyo3::types::PyDict>().is_ok() {
            return self.theta(obj);
        }
        let theta = vector("theta_alice", obj)?;
        self.inner.mdp().check_theta(&theta).map_err(lib_error)?;
        Ok(theta)
    }

    /// A theta argument: an array with one value per feature, a dict of
    /// feature name to value (the others 0), or the command line's text
    /// (`"true"`, `"spec"`, `"broken_vases=-1"`, `"-1,0,1,0"`).
    fn theta(&self, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let text = if let Ok(text) = obj.extract::<String>() {
            Some(text)
        } else if let Ok(dict) = obj.cast::<pyo3::types::PyDict>() {
            let mut parts = Vec::new();
            for (k, v) in dict.iter() {
                let name: String = k.extract().map_err(|_| {
                    crate::convert::invalid("theta: a dict's keys must be feature names (str)")
                })?;
                let value: f64 = v.extract().map_err(|_| {
                    crate::convert::invalid(format!(
                        "theta: the value of `{name}` must be a number"
                    ))
                })?;
                parts.push(format!("{name}={value:?}"));
            }
            if parts.is_empty() {
                return Err(crate::convert::invalid(
                    "theta: the dict is empty; name at least one feature",
                ));
            }
            Some(parts.join(","))
        } else {
            None
        };
        let theta = match text {
            Some(t) => rlsp::theta::parse_theta(&t, &self.inner)
                .map_err(|e| crate::convert::invalid(format!("theta {e}")))?,
            None => vector("theta", obj)?,
        };
        self.inner.mdp().check_theta(&theta).or_raise()?;
        Ok(theta)
    }
}

#[pymethods]
impl PyProblem {
    #[new]
    #[pyo3(signature = (mdp, observed_state, horizon, theta_spec, theta_true=None, initial_state=None, temperature=1.0, name="custom".to_string()))]
    // The default `name` is a String, which pyo3 cannot print: without
    // this `help()` shows `name=Ellipsis`.
    #[pyo3(
        text_signature = "(mdp, observed_state, horizon, theta_spec, theta_true=None, initial_state=None, temperature=1.0, name='custom')"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mdp: &PyTabularMdp,
        observed_state: Whole,
        horizon: Whole,
        theta_spec: &Bound<'_, PyAny>,
        theta_true: Option<&Bound<'_, PyAny>>,
        initial_state: Option<&Bound<'_, PyAny>>,
        temperature: f64,
        name: String,
    ) -> PyResult<Self> {
        let start = match initial_state {
            None => Initial::Uniform,
            Some(obj) => match obj.extract::<Whole>()? {
                s @ (Whole::Int(_) | Whole::Huge(..)) => Initial::Known(count("initial_state", s)?),
                Whole::Other(_) if obj.extract::<String>().is_ok() => {
                    let text: String = obj.extract()?;
                    if text != "uniform" {
                        return Err(invalid(format!("initial_state must be a state index, \"uniform\" or a distribution, got \"{text}\"")));
                    }
                    Initial::Uniform
                }
                Whole::Other(_) => Initial::Distribution(vector("initial_state", obj)?),
            },
        };
        let theta_true = theta_true.map(|t| vector("theta_true", t)).transpose()?;
        let inner = rlsp::Problem::new(
            name,
            Arc::new(TabularWorld::new(Arc::clone(&mdp.inner))),
            start,
            count("observed_state", observed_state)?,
            vector("theta_spec", theta_spec)?,
            theta_true,
            count("horizon", horizon)?,
            temperature,
        )
        .or_raise()?;
        let mut problem = Self::wrap(inner, Source::Custom);
        problem.simulator = mdp.simulator.as_ref().map(|s| s.clone_ref(theta_spec.py()));
        Ok(problem)
    }

    /// A built-in problem: one of ``rlsp.PROBLEM_NAMES`` or a generated
    /// family (``room/grid-<N>-<K>[-onehot]``, ``apples/grid-<N>-<K>``).
    #[staticmethod]
    fn by_name(py: Python<'_>, name: &str) -> PyResult<Self> {
        let inner = py.detach(|| rlsp::Problem::by_name(name)).or_raise()?;
        Ok(Self::wrap(inner, Source::Name(name.to_string())))
    }

    /// A problem file (TOML with ASCII maps; see ``docs/problem-files.md``).
    /// Raises ``ProblemFileError`` with the file, line and column.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let path = path.to_string_lossy().into_owned();
        let text = py.detach(|| problem_file::read(&path)).map_err(|e| {
            // The command line prints the I/O cause after the message too.
            let cause = std::error::Error::source(&e).map(|c| format!(": {c}"));
            error(
                Kind::ProblemFile,
                format!("{e}{}", cause.unwrap_or_default()),
            )
        })?;
        Self::from_text(py, path, text)
    }

    /// Problem-file text (TOML with ASCII maps); ``path`` names it in errors
    /// and is the problem's name unless the text sets ``name``. Raises
    /// ``ProblemFileError`` with the line and column.
    #[staticmethod]
    #[pyo3(signature = (text, path="<toml>".to_string()))]
    #[pyo3(text_signature = "(text, path='<toml>')")]
    fn from_toml(py: Python<'_>, text: String, path: String) -> PyResult<Self> {
        Self::from_text(py, path, text)
    }

    /// The text of a problem file that builds exactly this problem (what
    /// ``rlsp show PROBLEM --toml`` prints), with the file's goal names.
    /// Raises ``InvalidInputError`` saying why for a problem the format
    /// cannot hold (a user's MDP, a grid over the map limit, ...).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        let (p, goals) = (&self.inner, &self.goal_names);
        py.detach(|| problem_file::write::to_toml(p, goals))
            .map_err(|e| invalid(e.to_string()))
    }

    /// The problem's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The environment kind: "room", "train", "apples", "batteries", or
    /// "tabular" for a user's MDP.
    #[getter]
    fn kind(&self) -> String {
        self.inner.world.kind().to_string()
    }

    /// The MDP (shared, not copied).
    #[getter]
    fn mdp(&self, py: Python<'_>) -> PyTabularMdp {
        PyTabularMdp {
            inner: self.inner.world.shared_mdp(),
            simulator: self.simulator.as_ref().map(|s| s.clone_ref(py)),
        }
    }

    /// The observed state s_0.
    #[getter]
    fn observed_state(&self) -> usize {
        self.inner.observed_state
    }

    /// Alice's known start state s_-T, or None for a uniform or other start.
    #[getter]
    fn initial_state(&self) -> Option<usize> {
        self.inner.initial_state()
    }

    /// Alice's start distribution over states, ``[S]``.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.inner.mdp().n_states();
        let log_p = self.inner.start.log_probabilities(n).or_raise()?;
        array(py, log_p.iter().map(|x| x.exp()).collect(), &[n])
    }

    /// Alice's horizon H_A, in actions.
    #[getter]
    fn horizon(&self) -> usize {
        self.inner.horizon
    }

    /// Alice's Boltzmann temperature.
    #[getter]
    fn temperature(&self) -> f64 {
        self.inner.temperature
    }

    /// The specified reward theta_spec, ``[F]``.
    #[getter]
    fn theta_spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.inner.theta_spec.clone();
        let n = t.len();
        array(py, t, &[n])
    }

    /// The true reward theta_true, ``[F]``, or None.
    #[getter]
    fn theta_true<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner
            .theta_true
            .clone()
            .map(|t| {
                let n = t.len();
                array(py, t, &[n])
            })
            .transpose()
    }

    /// The feature names.
    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.inner.mdp().feature_names().to_vec()
    }

    /// The action names.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.inner.world.action_names()
    }

    /// The transitions, ``scipy.sparse.csr_matrix`` ``[S*A, S]``.
    #[getter]
    fn transitions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::mdp::csr_matrix(py, self.inner.mdp())
    }

    /// The features, ``[S, F]``.
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::mdp::features_array(py, self.inner.mdp())
    }

    /// State ``state`` drawn: a built-in world's as text (``rlsp show``
    /// draws the problem-file maps of ``to_toml`` instead); a problem made
    /// by ``from_gymnasium``, given ``env`` (the environment it was made
    /// from, any wrapper of it), by the environment's own ``render()`` at
    /// that state (text, an RGB array: whatever its ``render_mode``
    /// gives), the environment put back where it was. Raises
    /// ``InvalidInputError`` for a user's MDP, which has no picture, and
    /// for a simulator's problem without ``env`` or with an environment
    /// that is not at one of its states.
    #[pyo3(signature = (state, env=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        state: Whole,
        env: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let state = count("state", state)?;
        self.inner.mdp().check_state("state", state).or_raise()?;
        if let Some(text) = self.inner.world.render(state) {
            return Ok(pyo3::types::PyString::new(py, &text).into_any());
        }
        let (Some(simulator), Some(env)) = (&self.simulator, env) else {
            return Err(invalid(match &self.simulator {
                Some(_) => {
                    "render(state, env): a Gymnasium problem is drawn by its environment; pass env="
                        .to_string()
                }
                None => format!(
                    "problem `{}` is a tabular MDP and has no picture to render",
                    self.inner.name
                ),
            }));
        };
        let sim = simulator.bind(py);
        // Where the environment is, to put it back (refused before any
        // change if it is at no state of this MDP).
        let here = sim.call_method1("state_index", (&env,))?;
        sim.call_method1("restore", (&env, state))?;
        let picture = env.call_method0("render");
        sim.call_method1("restore", (&env, here))?;
        picture
    }

    fn __repr__(&self) -> String {
        let m = self.inner.mdp();
        format!(
            "Problem({:?}, kind={:?}, n_states={}, n_actions={}, n_features={}, horizon={})",
            self.inner.name,
            self.inner.world.kind(),
            m.n_states(),
            m.n_actions(),
            m.n_features(),
            self.inner.horizon
        )
    }

    /// Pickles by name (built-in), by file text (problem file), or by its
    /// parts (a user's MDP).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let module = py.import("rlsp._rlsp")?;
        let (f, args): (&str, Bound<'py, PyTuple>) = match &self.source {
            Source::Name(n) => ("_problem_by_name", (n.clone(),).into_pyobject(py)?),
            Source::File { path, text } => (
                "_problem_from_text",
                (path.clone(), text.clone()).into_pyobject(py)?,
            ),
            Source::Custom => {
                let p = &self.inner;
                let start: Py<PyAny> = match &p.start {
                    Initial::Known(s) => s.into_pyobject(py)?.into_any().unbind(),
                    Initial::Uniform => "uniform".into_pyobject(py)?.into_any().unbind(),
                    Initial::Distribution(d) => {
                        numpy::PyArray1::from_slice(py, d).into_any().unbind()
                    }
                };
                let args = (
                    self.mdp(py),
                    p.observed_state,
                    p.horizon,
                    self.theta_spec(py)?,
                    self.theta_true(py)?,
                    start,
                    p.temperature,
                    p.name.clone(),
                );
                let class = module.getattr("Problem")?;
                return PyTuple::new(py, [class, args.into_pyobject(py)?.into_any()]);
            }
        };
        PyTuple::new(py, [module.getattr(f)?, args.into_any()])
    }
}

impl PyProblem {
    fn from_text(py: Python<'_>, path: String, text: String) -> PyResult<Self> {
        let parsed = py
            .detach(|| problem_file::parse(&path, &text))
            .map_err(|e| error(Kind::ProblemFile, e.to_string()))?;
        let mut problem = Self::wrap(parsed.problem, Source::File { path, text });
        problem.goal_names = parsed.goal_names;
        Ok(problem)
    }

    /// Runs RLSP's inference without the GIL.
    /// RLSP's settings from its options, the horizon chosen by the evidence
    /// when it is "auto" (without the GIL).
    fn resolve_rlsp(
        &self,
        py: Python<'_>,
        opts: &rlsp::options::RlspOptions,
        weight: f64,
        progress: bool,
    ) -> PyResult<RlspParams> {
        let p = &self.inner;
        let params = opts.resolve(p, weight).map_err(lib_error)?;
        let (params, _) =
            crate::progress::detach(py, progress, || opts.resolve_horizon(p, params))?
                .map_err(lib_error)?;
        Ok(params)
    }

    fn run(
        &self,
        py: Python<'_>,
        params: &RlspParams,
        progress: bool,
    ) -> PyResult<evaluation::InferenceOutcome> {
        let p = &self.inner;
        crate::progress::detach(py, progress, || evaluation::infer(p, params))?.map_err(lib_error)
    }
}

/// Seconds per gradient of `n` back-to-back library calls with no Python in
/// between (the GIL released once around the loop): the baseline that
/// `bench.py` compares a Python loop of `log_likelihood_gradient` with.
#[pyfunction]
pub fn _bench_gradient(
    py: Python<'_>,
    problem: &PyProblem,
    theta: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<f64> {
    let theta = problem.theta(theta)?;
    let ip = problem.likelihood(py, None, None, None)?;
    py.detach(|| -> rlsp::Result<f64> {
        let t = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)?);
        }
        Ok(t.elapsed().as_secs_f64() / n.max(1) as f64)
    })
    .or_raise()
}

/// Rebuilds a pickled built-in problem.
#[pyfunction]
pub fn _problem_by_name(py: Python<'_>, name: &str) -> PyResult<PyProblem> {
    PyProblem::by_name(py, name)
}

/// Rebuilds a pickled problem file from its text.
#[pyfunction]
pub fn _problem_from_text(py: Python<'_>, path: String, text: String) -> PyResult<PyProblem> {
    PyProblem::from_text(py, path, text)
}
