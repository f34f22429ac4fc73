//! `rlsp.Problem.ask`: a session of questions to the person, answered by a
//! callback or simulated from theta_true.

use super::PyProblem;
use crate::ask_results::{AskResult, AskRound};
use crate::convert::{count_opt, lib_error, Kind, OrRaise};
use crate::convert::{Given, Whole};
use crate::options::{choice, risk, InferenceArgs, PosteriorArgs};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlsp::evaluation::EvaluationParams;
use rlsp::inference::Question;
use rlsp::options::AskOptions;
use rlsp::queries::{parse_reply, Asking, Query, Round, SimulatedPerson};

#[pymethods]
impl PyProblem {
    /// Asks the person the questions worth most about her reward, each
    /// reply updating the posterior and the robot's plan (``rlsp ask``).
    ///
    /// Args:
    ///     queries: questions to ask (default: 3).
    ///     answer: a callable given each question as a dict (``text``,
    ///         ``kind`` "comparison" or "feature", ``replies``; a
    ///         comparison's ``difference`` phi(A) - phi(B) and
    ///         ``trajectories`` of the two outcomes, a feature question's
    ///         ``feature``) and returning a reply: "A"/"B", or
    ///         "good"/"bad"/"indifferent" (text, case ignored), or the
    ///         reply's index in ``replies`` (an int). None answers with
    ///         theta_true by the answer model, seeded by ``seed``.
    ///         "browser" serves the questions on a web page (as ``rlsp ask
    ///         --answers browser``): the page's URL (one per session) is
    ///         printed first, and the call returns when every session is
    ///         done (the GIL is released meanwhile; Ctrl-C stops it with
    ///         ``KeyboardInterrupt``, the answers given kept in the log).
    ///     host: with "browser", the address served on (default:
    ///         127.0.0.1; another warns).
    ///     port: with "browser", the port (default: 0, a free one).
    ///     log: with "browser", the JSON-lines file each answer is
    ///         appended to and flushed before the next question (str or
    ///         PathLike).
    ///     resume: with "browser" and ``log``, take the log's answers first
    ///         and go on from there.
    ///     sessions: with "browser", how many people answer at once, each
    ///         with their own URL and posterior (default: 1).
    ///     on_ready: with "browser", a callable given the list of URLs
    ///         once the page is served, instead of printing them (a
    ///         notebook widget shows them in a frame).
    ///     acquisition: "evoi", "information", "volume" or "random"
    ///         (default: evoi).
    ///     questions: "comparisons", "features" or "both" (default: both).
    ///     candidates: the most candidate comparisons per round (default: 50).
    ///     risk: how the robot plans after the replies, as ``evaluate``.
    ///     inference: "nuts" (default), "laplace" or "sampling".
    ///     draws, tune, chains, seed: NUTS's settings; the seed also seeds
    ///         the random acquisition and the simulated answers.
    ///     learning_rate, steps, tolerance, init: the Laplace mode's
    ///         gradient ascent, as ``infer``.
    ///     samples, burn_in, step_size: the random walk's, as ``sample``.
    ///     start, horizon, temperature, prior, prior_std: as ``infer``.
    ///
    /// Returns:
    ///     dict with ``rounds`` (each ``question``, ``answer``, ``score``,
    ///     ``kind``, ``value``, ``probability``, ``ess``, ``resampled``,
    ///     ``posterior``), ``initial_score`` and ``score``; with "browser"
    ///     and ``sessions`` above 1, a list of them, one per session.
    ///
    /// Raises:
    ///     InvalidInputError: a bad option or a reply that is neither
    ///         choice.
    ///     RlspError: the callback raised an exception (an ``Exception``;
    ///         it is the error's ``__cause__``). A ``KeyboardInterrupt``
    ///         or ``SystemExit`` in it escapes as it is.
    ///
    ///     Each of them, and an error of the inference run again, carries
    ///     a ``partial`` attribute: the result so far (no answer already
    ///     given is lost).
    #[pyo3(signature = (queries=None, *, answer=None, acquisition=None, questions=None, candidates=None, risk=None, inference=None, draws=None, tune=None, chains=None, seed=None, learning_rate=None, steps=None, tolerance=None, init=None, samples=None, burn_in=None, step_size=None, start=None, horizon=None, temperature=None, prior=None, prior_std=None, host=None, port=None, log=None, resume=None, sessions=None, on_ready=None, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn ask<'py>(
        &self,
        py: Python<'py>,
        queries: Option<Whole>,
        answer: Option<Bound<'py, PyAny>>,
        acquisition: Option<&str>,
        questions: Option<&str>,
        candidates: Option<Whole>,
        risk: Option<&str>,
        inference: Option<&str>,
        draws: Option<Whole>,
        tune: Option<Whole>,
        chains: Option<Whole>,
        seed: Option<Whole>,
        learning_rate: Option<Given<f64>>,
        steps: Option<Whole>,
        tolerance: Option<Given<f64>>,
        init: Option<&str>,
        samples: Option<Whole>,
        burn_in: Option<Whole>,
        step_size: Option<Given<f64>>,
        start: Option<&Bound<'py, PyAny>>,
        horizon: Option<&Bound<'py, PyAny>>,
        temperature: Option<Given<f64>>,
        prior: Option<&str>,
        prior_std: Option<Given<f64>>,
        host: Option<Given<String>>,
        port: Option<Whole>,
        log: Option<&Bound<'py, PyAny>>,
        resume: Option<Given<bool>>,
        sessions: Option<Whole>,
        on_ready: Option<Py<PyAny>>,
        progress: bool,
    ) -> PyResult<Py<PyAny>> {
        let posterior = PosteriorArgs {
            start,
            horizon,
            temperature,
            prior,
            prior_std,
            combine: None,
        };
        let mut rlsp_options = posterior.options(&InferenceArgs {
            inference,
            seed,
            draws,
            tune,
            chains,
            learning_rate,
            steps,
            tolerance,
            init,
            samples,
            burn_in,
            step_size,
        })?;
        rlsp_options.risk = self::risk(risk)?;
        let opts = AskOptions {
            queries: count_opt("queries", queries)?,
            acquisition: choice(acquisition)?,
            questions: choice(questions)?,
            candidates: count_opt("candidates", candidates)?,
            rlsp: rlsp_options,
        };
        let p = &self.inner;
        let (params, ask_params, n) = opts.resolve(p).map_err(lib_error)?;
        let browser = super::ask_browser::is_browser(answer.as_ref())?;
        if on_ready.is_some() && !browser {
            return Err(crate::convert::invalid(
                "on_ready= applies with answer=\"browser\" only (it is given the page's URLs)",
            ));
        }
        let study = rlsp_serve::StudyOptions {
            host: crate::convert::given("host", "an address (str)", host)?,
            port: count_opt("port", port)?,
            sessions: count_opt("sessions", sessions)?,
            log: crate::convert::path_opt("log", log)?,
            resume: crate::convert::given("resume", "True or False", resume)?.unwrap_or(false),
        };
        let answers = match (&answer, browser) {
            (_, true) => "browser",
            (Some(_), false) => "a callback",
            (None, false) => "simulated",
        };
        if let Some(serve) = study.resolve(browser, answers).map_err(lib_error)? {
            let eval = EvaluationParams::default();
            let first = || Asking::new(p, &params, &eval, ask_params);
            return super::ask_browser::serve(
                py,
                p,
                (n, ask_params.seed),
                first,
                (&serve, on_ready),
                progress,
            );
        }
        let mut person = match &answer {
            Some(_) => None,
            None => Some(SimulatedPerson::new(
                p.true_theta().or_raise()?.to_vec(),
                ask_params.model,
                ask_params.seed,
            )),
        };
        let eval = EvaluationParams::default();
        let mut session =
            crate::progress::detach(py, progress, || Asking::new(p, &params, &eval, ask_params))?
                .or_raise()?;
        let names = p.mdp().feature_names();
        // The session runs without the GIL; a Python callback takes it
        // back for each reply.
        let callback: Option<Py<PyAny>> = answer.map(Bound::unbind);
        let mut asked = 0;
        let ran = crate::progress::detach(py, progress, || {
            session.run(
                n,
                |query| match (&mut person, &callback) {
                    (Some(person), _) => Ok(person.reply(&query.question)),
                    (None, Some(callback)) => Python::attach(|py| {
                        asked += 1;
                        callback_reply(py, callback.bind(py), query, names, asked)
                            .map_err(AskError::Py)
                    }),
                    (None, None) => unreachable!("one of the two answers"),
                },
                |_, _| {},
            )
        })?;
        if let Err(e) = ran {
            let e = match e {
                AskError::Lib(e) => lib_error(e),
                AskError::Py(e) => e,
            };
            return Err(with_partial(py, e, &session, names));
        }
        Ok(Py::new(py, result(py, &session, names)?)?.into_any())
    }
}

/// What stops a session: the library's error, or the callback's.
enum AskError {
    Lib(rlsp::RlspError),
    Py(PyErr),
}

impl From<rlsp::RlspError> for AskError {
    fn from(e: rlsp::RlspError) -> Self {
        AskError::Lib(e)
    }
}

/// The callback's reply to `query`, question `k` (from 1), as a reply
/// index.
///
/// # Errors
/// The package's `RlspError` when the callback raises (its exception the
/// cause), and `InvalidInputError` for a reply that is neither choice.
fn callback_reply(
    py: Python<'_>,
    callback: &Bound<'_, PyAny>,
    query: &Query,
    names: &[String],
    k: usize,
) -> PyResult<usize> {
    let q = PyDict::new(py);
    q.set_item("text", &query.text)?;
    q.set_item("replies", query.replies().to_vec())?;
    match &query.question {
        Question::Compare { difference } => {
            q.set_item("kind", "comparison")?;
            q.set_item("difference", difference.clone())?;
            if let Some(o) = &query.outcomes {
                q.set_item(
                    "trajectories",
                    (o[0].trajectory.clone(), o[1].trajectory.clone()),
                )?;
            }
        }
        Question::Feature { feature } => {
            q.set_item("kind", "feature")?;
            q.set_item("feature", &names[*feature])?;
        }
    }
    let got = callback
        .call1((q,))
        .map_err(|e| callback_raised(py, e, k))?;
    if !got.is_instance_of::<pyo3::types::PyString>() {
        if let Ok(i) = got.extract::<i64>() {
            let n = query.replies().len() as i64;
            if (0..n).contains(&i) {
                return Ok(i as usize);
            }
            return Err(crate::convert::invalid(format!(
                "answer= returned {i}: a reply index must be below {n} ({})",
                query.replies().join(", ")
            )));
        }
    }
    let text: String = got.str()?.extract()?;
    parse_reply(&query.question, &text).map_err(lib_error)
}

/// The session's end when the callback raised `e` at question `k`: the
/// package's error, `e` its cause, so that a slip in the callback reads as
/// the session it ended (and carries the rounds so far, see
/// [`with_partial`]). An interrupt or an exit is not a slip: it goes on as
/// it is.
fn callback_raised(py: Python<'_>, e: PyErr, k: usize) -> PyErr {
    if !e.is_instance_of::<pyo3::exceptions::PyException>(py) {
        return e;
    }
    let kind = e
        .get_type(py)
        .name()
        .map_or_else(|_| "an exception".to_string(), |n| n.to_string());
    let err = crate::convert::error(
        Kind::Rlsp,
        format!(
            "answer= raised {kind} at question {k}: {}; the session ended, its rounds so far \
             are in this error's partial",
            e.value(py)
        ),
    );
    err.set_cause(py, Some(e));
    err
}

fn round<'py>(py: Python<'py>, r: &Round) -> PyResult<Py<AskRound>> {
    let posterior = PyDict::new(py);
    for f in &r.posterior {
        posterior.set_item(&f.feature, (f.mean, f.std))?;
    }
    let kind = match r.query.question {
        Question::Compare { .. } => "comparison",
        Question::Feature { .. } => "feature",
    };
    Py::new(
        py,
        AskRound {
            question: r.query.text.clone(),
            answer: r.answer().to_string(),
            score: r.score,
            kind: kind.to_string(),
            value: r.query.value,
            probability: r.probability,
            ess: r.ess,
            resampled: r.resampled,
            posterior: posterior.into_any().unbind(),
        },
    )
}

pub(super) fn result(py: Python<'_>, s: &Asking<'_>, names: &[String]) -> PyResult<AskResult> {
    let rounds = s
        .rounds()
        .iter()
        .map(|r| round(py, r))
        .collect::<PyResult<_>>()?;
    Ok(AskResult {
        rounds,
        initial_score: s.initial_score(),
        score: py.detach(|| s.score()).or_raise()?,
        feature_names: names.to_vec(),
    })
}

/// `e` with the result so far as its `partial` attribute.
fn with_partial(py: Python<'_>, e: PyErr, s: &Asking<'_>, names: &[String]) -> PyErr {
    if let Ok(partial) = result(py, s, names) {
        let _ = e.value(py).setattr("partial", partial);
    }
    e
}
