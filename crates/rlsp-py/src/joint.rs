//! `rlsp.JointProblem`: several observations read jointly, theta_frame
//! shared by everyone and a task per person (the library's
//! `rlsp::evaluation::infer_joint`).

use crate::convert::{
    array, count_opt, error, given, invalid, real, vector, Given, Kind, OrRaise, Whole,
};
use crate::options::InferenceArgs;
use crate::problem::PyProblem;
use crate::results::vec1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlsp::evaluation::{self, Method, TaskPriorFamily};
use rlsp::options::{Choice, CombineKind, InferenceKind, Observed, RlspOptions};
use rlsp::JointProblem;

/// K observations of people who share a frame (what everyone keeps) and
/// each pursued a task of her own: person k's reward is
/// theta_frame + theta_task[k].
///
/// ``JointProblem([p1, ..., pK], task_prior=None, task_prior_std=None,
/// prior_std=None)``: the problems must share their feature names; the
/// robot acts in the last one's world. ``prior_std`` (or its older
/// spelling ``frame_prior_std``, the second positional argument) is the width of
/// the frame's Gaussian prior (default: ``rlsp.defaults()["prior_std"]``,
/// the paper's); ``task_prior`` is "laplace", "gaussian" or "shared" (no
/// tasks: the observations pooled), ``task_prior_std`` its scale (defaults:
/// ``rlsp.defaults()["task_prior"]`` and ``["task_prior_std"]``). Gradient
/// ascent takes up to ``rlsp.JOINT_STEPS`` steps unless ``steps`` says.
#[pyclass(name = "JointProblem", module = "rlsp", frozen)]
pub struct PyJointProblem {
    inner: JointProblem,
    base: RlspOptions,
    /// How it was built, which is how it pickles.
    source: Source,
    /// The constructor's prior arguments as given.
    priors: (Option<f64>, Option<String>, Option<f64>),
    /// The joint posterior the gradient is taken on, built once (its
    /// reachable layers cost about a gradient each).
    posterior: rlsp::inference::JointPosterior<'static>,
}

/// Where a joint problem came from.
enum Source {
    Problems(Vec<Py<PyProblem>>),
    File { path: String, text: String },
}

/// The joint inference (``JointProblem.infer``).
#[pyclass(name = "JointInference", module = "rlsp", frozen, get_all)]
pub struct JointInference {
    /// theta_frame, ``[F]``.
    theta_frame: Py<PyAny>,
    /// The tasks, ``[K, F]`` (zeros with task_prior="shared").
    theta_task: Py<PyAny>,
    /// Each person's reward theta_frame + theta_task[k], ``[K, F]``.
    theta_person: Py<PyAny>,
    /// "gradient-ascent", "laplace", "nuts" or "sampling".
    method: String,
    /// Gradient ascent's steps (None for the samplers).
    steps: Option<usize>,
    /// Whether gradient ascent converged (None for the samplers).
    converged: Option<bool>,
}

impl PyJointProblem {
    /// Checks the priors and keeps what pickling needs.
    fn build(
        inner: JointProblem,
        source: Source,
        priors: (Option<f64>, Option<String>, Option<f64>),
    ) -> PyResult<Self> {
        let base = RlspOptions {
            prior_std: priors.0,
            task_prior: priors
                .1
                .as_deref()
                .map(TaskPriorFamily::parse)
                .transpose()
                .or_raise()?,
            task_prior_std: priors.2,
            ..Default::default()
        };
        // The priors are checked now, not at the first call.
        let check = RlspOptions {
            combine: Some(CombineKind::Frame),
            ..base.clone()
        };
        let params = check.resolve(Observed::Jointly(&inner), 1.0).or_raise()?;
        let posterior = evaluation::joint_posterior(&inner, &params).or_raise()?;
        Ok(Self {
            inner,
            base,
            source,
            priors,
            posterior,
        })
    }

    fn options(&self, inf: &InferenceArgs<'_>, combine: Option<&str>) -> PyResult<RlspOptions> {
        inf.apply(RlspOptions {
            combine: combine.map(CombineKind::parse).transpose().or_raise()?,
            ..self.base.clone()
        })
    }
}

#[pymethods]
impl PyJointProblem {
    #[new]
    #[pyo3(signature = (problems, frame_prior_std=None, task_prior=None, task_prior_std=None, *, prior_std=None))]
    fn new(
        problems: &Bound<'_, PyAny>,
        frame_prior_std: Option<Given<f64>>,
        task_prior: Option<Given<String>>,
        task_prior_std: Option<Given<f64>>,
        prior_std: Option<Given<f64>>,
    ) -> PyResult<Self> {
        let frame = frame_width(prior_std, frame_prior_std)?;
        let priors = priors(frame, task_prior, task_prior_std)?;
        let problems = problem_list(problems)?;
        let observations = problems.iter().map(|p| p.get().inner().clone()).collect();
        let inner = JointProblem::new("joint", observations).or_raise()?;
        let source = Source::Problems(problems.into_iter().map(Bound::unbind).collect());
        Self::build(inner, source, priors)
    }

    /// Problem-file text; ``path`` names it in errors. Raises
    /// ``ProblemFileError`` with the line and column.
    #[staticmethod]
    #[pyo3(signature = (text, path="<toml>".to_string(), frame_prior_std=None, task_prior=None, task_prior_std=None, *, prior_std=None))]
    #[pyo3(
        text_signature = "(text, path='<toml>', frame_prior_std=None, task_prior=None, task_prior_std=None, *, prior_std=None)"
    )]
    fn from_toml(
        py: Python<'_>,
        text: String,
        path: String,
        frame_prior_std: Option<Given<f64>>,
        task_prior: Option<Given<String>>,
        task_prior_std: Option<Given<f64>>,
        prior_std: Option<Given<f64>>,
    ) -> PyResult<Self> {
        let frame = frame_width(prior_std, frame_prior_std)?;
        let priors = priors(frame, task_prior, task_prior_std)?;
        let file = py
            .detach(|| rlsp::problem_file::parse(&path, &text))
            .map_err(|e| error(Kind::ProblemFile, e.to_string()))?;
        let inner = file
            .joint
            .unwrap_or_else(|| JointProblem::single(file.problem));
        let source = Source::File { path, text };
        Self::build(inner, source, priors)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let class = py.import("rlsp")?.getattr("JointProblem")?;
        let (f, t, ts) = self.priors.clone();
        match &self.source {
            Source::Problems(list) => {
                let list: Vec<Py<PyProblem>> = list.iter().map(|p| p.clone_ref(py)).collect();
                let args = (list, f, t, ts).into_pyobject(py)?;
                PyTuple::new(py, [class, args.into_any()])
            }
            Source::File { path, text } => {
                let args = (text.clone(), path.clone(), f, t, ts).into_pyobject(py)?;
                PyTuple::new(py, [class.getattr("from_toml")?, args.into_any()])
            }
        }
    }

    /// The observations of a problem file (its ``[[observation]]`` blocks,
    /// or its one problem), with the file's true frame and tasks. Raises
    /// ``ProblemFileError`` with the file, line and column.
    #[staticmethod]
    #[pyo3(signature = (path, frame_prior_std=None, task_prior=None, task_prior_std=None, *, prior_std=None))]
    fn from_file(
        py: Python<'_>,
        path: std::path::PathBuf,
        frame_prior_std: Option<Given<f64>>,
        task_prior: Option<Given<String>>,
        task_prior_std: Option<Given<f64>>,
        prior_std: Option<Given<f64>>,
    ) -> PyResult<Self> {
        let path = path.to_string_lossy().into_owned();
        let text = py
            .detach(|| rlsp::problem_file::read(&path))
            .map_err(|e| error(Kind::ProblemFile, e.to_string()))?;
        Self::from_toml(
            py,
            text,
            path,
            frame_prior_std,
            task_prior,
            task_prior_std,
            prior_std,
        )
    }

    /// The true frame a problem file gives (``[theta] frame``), or None.
    #[getter]
    fn theta_frame_true(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.inner
            .theta_frame_true
            .clone()
            .map(|t| vec1(py, t))
            .transpose()
    }

    /// K, the number of observations.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The feature names every observation shares.
    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.inner.feature_names().to_vec()
    }

    /// The log likelihood of every observation, person k's reward being
    /// theta_frame + theta_task[k], and its exact gradient (the sum of the
    /// observations' adjoint gradients): ``(log_p, (grad_frame [F],
    /// grad_task [K, F]))``.
    fn log_likelihood_gradient<'py>(
        &self,
        py: Python<'py>,
        theta_frame: &Bound<'py, PyAny>,
        theta_task: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let frame = vector("theta_frame", theta_frame)?;
        let (k, f) = (self.inner.len(), self.inner.feature_names().len());
        let np = py.import("numpy")?;
        let task = np.call_method1("asarray", (theta_task,))?;
        let shape: Vec<usize> = task.getattr("shape")?.extract()?;
        if shape != [k, f] {
            return Err(invalid(format!(
                "theta_task must have shape ({k}, {f}): one row of {f} features per observation; got shape {shape:?}"
            )));
        }
        let tasks = vector("theta_task", &np.call_method1("ravel", (task,))?)?;
        let posterior = &self.posterior;
        let (log_p, g_frame, g_task) = py
            .detach(|| posterior.log_likelihood_gradient(&frame, &tasks))
            .or_raise()?;
        let grads = PyTuple::new(
            py,
            [
                vec1(py, g_frame)?.into_bound(py),
                array(py, g_task, &[k, f])?,
            ],
        )?;
        PyTuple::new(py, [log_p.into_pyobject(py)?.into_any(), grads.into_any()])
    }

    /// The joint posterior's mode (gradient ascent, the default; laplace
    /// finds it the same way) or mean (nuts, sampling), as a
    /// ``JointInference`` with ``theta_frame`` [F] and ``theta_task`` [K, F].
    #[pyo3(signature = (*, inference=None, learning_rate=None, steps=None, tolerance=None, init=None, seed=None, samples=None, burn_in=None, step_size=None, draws=None, tune=None, chains=None))]
    #[allow(clippy::too_many_arguments)]
    fn infer(
        &self,
        py: Python<'_>,
        inference: Option<&str>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        seed: Option<Whole>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
    ) -> PyResult<JointInference> {
        let inf = InferenceArgs {
            inference,
            learning_rate,
            steps,
            tolerance,
            init,
            seed,
            samples,
            burn_in,
            step_size,
            draws,
            tune,
            chains,
        };
        let params = self
            .options(&inf, None)?
            .resolve(Observed::Jointly(&self.inner), 1.0)
            .or_raise()?;
        let jp = &self.inner;
        let o = py
            .detach(|| evaluation::infer_joint(jp, &params))
            .or_raise()?;
        let (k, f) = (jp.len(), jp.feature_names().len());
        let persons: Vec<f64> = (0..k).flat_map(|i| o.person(i)).collect();
        Ok(JointInference {
            theta_frame: vec1(py, o.theta_frame.clone())?,
            theta_task: array(py, o.theta_task.concat(), &[k, f])?.unbind(),
            theta_person: array(py, persons, &[k, f])?.unbind(),
            method: InferenceKind::of(&params.inference).name().to_string(),
            steps: o.inference.ascent().map(|r| r.trace.len()),
            converged: o.converged(),
        })
    }

    /// Scores a method in the last observation's world: RLSP reads every
    /// observation jointly and plans with theta_frame + weight * theta_spec
    /// (``combine="frame"``), theta_spec + weight * that person's reward
    /// ("additive", the default) or that reward itself ("bayesian"); the
    /// other methods see the robot's observation alone. ``theta_true``
    /// replaces that problem's true reward.
    #[pyo3(signature = (method=None, *, combine=None, theta_true=None, weight=None, inference=None, robot_temperature=None, robot_horizon=None, living_reward=None, rollout_seed=None, learning_rate=None, steps=None, tolerance=None, init=None, seed=None, samples=None, burn_in=None, step_size=None, draws=None, tune=None, chains=None))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        combine: Option<&str>,
        theta_true: Option<&Bound<'_, PyAny>>,
        weight: Option<Given<f64>>,
        inference: Option<&str>,
        robot_temperature: Option<Given<f64>>,
        robot_horizon: Option<Whole>,
        living_reward: Option<Given<f64>>,
        rollout_seed: Option<Whole>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        seed: Option<Whole>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
    ) -> PyResult<crate::results::Evaluation> {
        let weight = real("weight", weight)?;
        let robot_temperature = real("robot_temperature", robot_temperature)?;
        let living_reward = real("living_reward", living_reward)?;
        let inf = InferenceArgs {
            inference,
            learning_rate,
            steps,
            tolerance,
            init,
            seed,
            samples,
            burn_in,
            step_size,
            draws,
            tune,
            chains,
        };
        let params = rlsp::options::EvaluationOptions {
            robot_horizon: count_opt("robot_horizon", robot_horizon)?,
            robot_temperature,
            living_reward,
            max_memory: None,
        }
        .resolve();
        let rollout_seed =
            rollout_seed.map_or(Ok(0), |s| crate::convert::seed("rollout_seed", s))?;
        let jp = match theta_true {
            Some(t) => self
                .inner
                .clone()
                .with_robot_truth(vector("theta_true", t)?)
                .or_raise()?,
            None => self.inner.clone(),
        };
        let opts = rlsp::options::MethodOptions {
            method: method
                .map(rlsp::options::MethodKind::parse)
                .transpose()
                .or_raise()?,
            weight,
            rlsp: self.options(&inf, combine)?,
            ..Default::default()
        };
        let m: Method = opts.resolve(Observed::Jointly(&jp)).or_raise()?;
        let e = py
            .detach(|| evaluation::evaluate_joint(&jp, &m, &params))
            .or_raise()?;
        let robot = jp.robot();
        let trajectory = rlsp::planning::rollout_seeded(
            robot.mdp(),
            &e.evaluation.policy,
            robot.observed_state,
            rollout_seed,
        )
        .or_raise()?;
        crate::results::Evaluation::new(py, &e.evaluation, &trajectory)
    }

    fn __repr__(&self) -> String {
        format!(
            "JointProblem({} observations, {} features)",
            self.inner.len(),
            self.inner.feature_names().len()
        )
    }
}

/// The frame prior's width: `prior_std=`, as every other front end names
/// it, or its older spelling `frame_prior_std=`, not both.
fn frame_width(
    prior_std: Option<Given<f64>>,
    frame_prior_std: Option<Given<f64>>,
) -> PyResult<Option<f64>> {
    match (prior_std, frame_prior_std) {
        (Some(_), Some(_)) => Err(crate::convert::lib_error(rlsp::options::invalid(
            rlsp::Opt::PriorStd,
            "given once (frame_prior_std= is its older spelling)",
            "both",
        ))),
        (Some(p), None) => given("prior_std", "a positive number", Some(p)),
        (None, f) => given("frame_prior_std", "a positive number", f),
    }
}

/// The priors' keywords, checked for their types: `task_prior_std=` a
/// number, `task_prior=` a name (the frame's width checked already).
fn priors(
    frame_prior_std: Option<f64>,
    task_prior: Option<Given<String>>,
    task_prior_std: Option<Given<f64>>,
) -> PyResult<(Option<f64>, Option<String>, Option<f64>)> {
    Ok((
        frame_prior_std,
        given(
            "task_prior",
            &format!("one of {}", TaskPriorFamily::names()),
            task_prior,
        )?,
        given("task_prior_std", "a positive number", task_prior_std)?,
    ))
}

/// `JointProblem(problems)`: a list (or any iterable) of `rlsp.Problem`.
fn problem_list<'py>(problems: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyProblem>>> {
    let expected = || invalid("problems must be a list of rlsp.Problem".to_string());
    let items = problems.try_iter().map_err(|_| expected())?;
    items
        .enumerate()
        .map(|(i, item)| {
            let item = item?;
            item.cast_into::<PyProblem>().map_err(|e| {
                let kind = e
                    .into_inner()
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".into(), |n| n.to_string());
                invalid(format!(
                    "problems must be a list of rlsp.Problem; item {i} is {kind}"
                ))
            })
        })
        .collect()
}

#[pymethods]
impl JointInference {
    fn __repr__(&self, py: Python<'_>) -> String {
        let frame = self
            .theta_frame
            .bind(py)
            .repr()
            .map_or_else(|_| "?".into(), |r| r.to_string());
        // Python's spelling of None and the booleans.
        let steps = self.steps.map_or("None".to_string(), |s| s.to_string());
        let converged = match self.converged {
            None => "None",
            Some(true) => "True",
            Some(false) => "False",
        };
        format!(
            "JointInference(method={:?}, steps={steps}, converged={converged}, theta_frame={frame})",
            self.method
        )
    }
}

crate::pickle::picklable!(JointInference {
    theta_frame: Py<PyAny>,
    theta_task: Py<PyAny>,
    theta_person: Py<PyAny>,
    method: String,
    steps: Option<usize>,
    converged: Option<bool>,
});
