//! A study in the browser: people answer the robot's questions on a page
//! served from this process, each through their own URL and token, each
//! with their own posterior; every answer is logged before the next
//! question is shown, and a study resumes from its log.
//!
//! The questions, replies and log are the library's ([`rlsp::queries`]);
//! this crate serves them over HTTP ([`serve`]): the page
//! (`src/page.html`, one self-contained file) and the JSON API under it
//! (`GET /api/state`, `POST /api/answer`), described in
//! docs/guide/study.md. It binds the loopback unless told otherwise, and
//! every request needs its session's token.

mod http;
pub mod state;
mod token;

use rlsp::options::{invalid, not_applicable};
use rlsp::queries::log::{AnswerLog, LogHeader, LogWriter};
use rlsp::queries::study::DEFAULT_HOST;
use rlsp::queries::{Asking, Study};
use rlsp::{Opt, Problem, Result, RlspError};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// A [`rlsp::CoreError::BadOption`] on `option`, saying what is wrong in
/// words that follow its name.
pub(crate) fn said(option: Opt, what: impl Into<String>) -> RlspError {
    rlsp::CoreError::BadOption {
        option,
        problem: rlsp::OptionProblem::Advice { what: what.into() },
    }
    .into()
}

/// How a study is served.
#[derive(Clone, Debug, PartialEq)]
pub struct ServeOptions {
    /// The address to listen on ([`DEFAULT_HOST`], the loopback).
    pub host: String,
    /// The port (0: a free one).
    pub port: u16,
    /// How many people answer, each in their own session.
    pub sessions: usize,
    /// The answer log, if any.
    pub log: Option<PathBuf>,
    /// Whether to go on from the log's answers.
    pub resume: bool,
}

impl Default for ServeOptions {
    fn default() -> Self {
        Self {
            host: DEFAULT_HOST.to_string(),
            port: rlsp::queries::study::DEFAULT_PORT,
            sessions: rlsp::queries::study::DEFAULT_SESSIONS,
            log: None,
            resume: false,
        }
    }
}

impl ServeOptions {
    /// What the person starting the study should know before it starts,
    /// in the library's words (options in backticks).
    pub fn warnings(&self) -> Vec<String> {
        let loopback = self
            .host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
            || self.host == "localhost";
        let mut w = Vec::new();
        if !loopback {
            w.push(format!(
                "`host` {}: the study's page can be reached from other machines (anyone with a session's URL can answer for it; the connection is not encrypted)",
                self.host
            ));
        }
        if matches!(self.host.parse::<std::net::IpAddr>(), Ok(ip) if ip.is_unspecified()) {
            w.push(format!(
                "`host` {}: the printed URLs name {0}, which listens on every address; give participants this machine's own address in its place",
                self.host
            ));
        }
        if self.log.is_none() {
            w.push("no `log`: the answers are kept only in this process (give `log` to keep each one on disk as it is given)".into());
        }
        w
    }

    fn check(&self) -> Result<()> {
        if !(1..=1000).contains(&self.sessions) {
            return Err(invalid(Opt::Sessions, "between 1 and 1000", self.sessions).into());
        }
        if self.resume && self.log.is_none() {
            return Err(said(
                Opt::Resume,
                "needs `log`: the log whose answers the study goes on from",
            ));
        }
        Ok(())
    }
}

/// The study's options as given (each `None` or off where not), read
/// into [`ServeOptions`] with the answers chosen.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StudyOptions {
    /// `host`.
    pub host: Option<String>,
    /// `port` (the front ends check it against its declared range).
    pub port: Option<usize>,
    /// `sessions`.
    pub sessions: Option<usize>,
    /// `log`.
    pub log: Option<PathBuf>,
    /// `resume`.
    pub resume: bool,
}

impl StudyOptions {
    /// The serving options when the answers are the browser's
    /// (`browser`), `None` otherwise.
    ///
    /// # Errors
    /// [`rlsp::CoreError::BadOption`]: any of them given without browser
    /// answers (`answers` names which were chosen), a port above 65535.
    pub fn resolve(&self, browser: bool, answers: &str) -> Result<Option<ServeOptions>> {
        if !browser {
            let given = [
                (Opt::Host, self.host.is_some()),
                (Opt::Port, self.port.is_some()),
                (Opt::Log, self.log.is_some()),
                (Opt::Resume, self.resume),
                (Opt::Sessions, self.sessions.is_some()),
            ];
            if let Some((opt, _)) = given.iter().find(|(_, g)| *g) {
                return Err(not_applicable(
                    *opt,
                    Opt::Answers,
                    answers,
                    "browser answers (a study in the browser)",
                )
                .into());
            }
            return Ok(None);
        }
        let defaults = ServeOptions::default();
        let port = match self.port {
            None => defaults.port,
            Some(p) => {
                u16::try_from(p).map_err(|_| invalid(Opt::Port, "between 0 and 65535", p))?
            }
        };
        let options = ServeOptions {
            host: self.host.clone().unwrap_or(defaults.host),
            port,
            sessions: self.sessions.unwrap_or(defaults.sessions),
            log: self.log.clone(),
            resume: self.resume,
        };
        options.check()?;
        Ok(Some(options))
    }
}

/// One session as the study ended it.
#[derive(Debug)]
pub struct Finished<'p> {
    /// Its questions and replies.
    pub study: Study<'p>,
    /// The error that ended it early (the inference failing on a reply),
    /// if any.
    pub error: Option<RlspError>,
}

/// One session while the study runs.
pub(crate) struct Slot<'p> {
    pub(crate) study: Study<'p>,
    pub(crate) error: Option<RlspError>,
}

/// What the request handlers share.
pub(crate) struct Shared<'p, 's> {
    pub(crate) problem: &'p Problem,
    /// Each session's token, outside its lock: finding a request's session
    /// waits for no one's update.
    pub(crate) tokens: Vec<String>,
    pub(crate) slots: Vec<Mutex<Slot<'s>>>,
    /// Whether each session is done, outside its lock.
    pub(crate) done: Vec<AtomicBool>,
    /// Each session's state as last rendered (the plan in it costs a
    /// planning pass), outside its lock.
    pub(crate) states: Vec<Mutex<serde_json::Value>>,
    pub(crate) log: Option<Mutex<LogWriter>>,
    pub(crate) finished: AtomicBool,
}

/// Serves a study of `problem` to `options.sessions` people, up to
/// `queries` questions each, and returns when every session is done.
/// `first` makes the fresh session of questions (its first posterior is
/// every session's; `seed` is its seed, which the log records); it runs
/// after the log is checked, so that a bad log is refused before the
/// inference. `ready` is given each session's URL (token included) once
/// the server listens, before anyone can answer. With a log, each reply is
/// written and flushed before the next question is shown; with `resume`,
/// each session first replays its replies in the log (a session past its
/// last question is done at once, and with every session done nothing is
/// served). `stop` is asked every few hundredths of a second whether to
/// stop early (an interrupt from the caller: Python's Ctrl-C); the sessions
/// are then returned as they stand.
///
/// # Errors
/// [`rlsp::CoreError::BadOption`] naming the option: a bad host or port, or one
/// that cannot be listened on; a log that cannot be read or written, is
/// another problem's, or was made with other settings; and `first`'s
/// errors and the sessions' before serving (planning the first
/// questions, replaying).
pub fn serve<'p>(
    problem: &'p Problem,
    queries: usize,
    seed: u64,
    options: &ServeOptions,
    first: impl FnOnce() -> Result<Asking<'p>>,
    ready: impl FnOnce(&[String]),
    stop: impl Fn() -> bool + Sync,
) -> Result<Vec<Finished<'p>>> {
    options.check()?;
    let header = LogHeader {
        problem: problem.name.clone(),
        features: problem.mdp().feature_names().to_vec(),
        queries,
        seed,
    };
    let old = match &options.log {
        Some(path) if options.resume => Some(resumable(path, problem, &header, options)?),
        Some(path) => {
            LogWriter::check_new(path)?;
            None
        }
        None => None,
    };
    let first = first()?;
    let mut slots = Vec::with_capacity(options.sessions);
    for i in 0..options.sessions {
        let mut study = Study::new(first.restart(*first.params())?, queries)?;
        let mut error = None;
        if let (Some(old), Some(path)) = (&old, &options.log) {
            match study.replay(path, &old.session(i + 1)) {
                Ok(()) => {}
                // A log made with other settings is refused at start.
                Err(e) if e.option() == Some(Opt::Log) => return Err(e),
                // A session that ended with an error (the inference run
                // again failing on a reply) ends so again: the others go
                // on.
                Err(e) => error = Some(e),
            }
        }
        slots.push(Slot { study, error });
    }
    let log = match &options.log {
        None => None,
        Some(path) if options.resume => Some(LogWriter::resume(path, &header)?),
        Some(path) => Some(LogWriter::create(path, &header)?),
    };
    let shared = Shared {
        problem,
        tokens: (0..slots.len())
            .map(|_| token::new_token())
            .collect::<Result<_>>()?,
        done: slots
            .iter()
            .map(|s| AtomicBool::new(s.study.done() || s.error.is_some()))
            .collect(),
        states: slots
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let error = s.error.as_ref().map(http::message);
                Mutex::new(state::state(problem, &s.study, i + 1, error.as_deref()))
            })
            .collect(),
        slots: slots.into_iter().map(Mutex::new).collect(),
        log: log.map(Mutex::new),
        finished: AtomicBool::new(false),
    };
    if !shared.all_done() {
        run(&shared, options, ready, &stop)?;
    }
    Ok(shared
        .slots
        .into_iter()
        .map(|m| {
            let slot = m
                .into_inner()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            Finished {
                study: slot.study,
                error: slot.error,
            }
        })
        .collect())
}

/// The log at `path`, read and checked against the study's problem, seed
/// and sessions.
fn resumable(
    path: &std::path::Path,
    problem: &Problem,
    header: &LogHeader,
    options: &ServeOptions,
) -> Result<AnswerLog> {
    let old = AnswerLog::read(path, Opt::Log)?;
    old.check_problem(problem, Opt::Log)?;
    if old.header.queries != header.queries {
        return Err(said(
            Opt::Log,
            format!(
                "{}: the log's study asks {} question(s) per session, not {}; resume with its `queries`",
                path.display(),
                old.header.queries,
                header.queries
            ),
        ));
    }
    if old.header.seed != header.seed {
        return Err(said(
            Opt::Log,
            format!(
                "{}: the log's questions were drawn with `seed` {}, not {}; resume with its seed",
                path.display(),
                old.header.seed,
                header.seed
            ),
        ));
    }
    if old.sessions() > options.sessions {
        return Err(said(
            Opt::Sessions,
            format!(
                "{}: the log {} holds {} sessions; serve at least as many",
                options.sessions,
                path.display(),
                old.sessions()
            ),
        ));
    }
    Ok(old)
}

impl Shared<'_, '_> {
    pub(crate) fn all_done(&self) -> bool {
        self.done.iter().all(|d| d.load(Ordering::Acquire))
    }
}

/// Answers one request; a panic in it (a bug) costs that request its
/// response, not the study.
fn handle_caught(shared: &Shared<'_, '_>, request: tiny_http::Request) {
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        http::handle(shared, request);
    }));
}

/// Listens, tells `ready` the URLs, and answers requests on a few threads
/// until every session is done (or `stop` says so).
fn run(
    shared: &Shared<'_, '_>,
    options: &ServeOptions,
    ready: impl FnOnce(&[String]),
    stop: &(impl Fn() -> bool + Sync),
) -> Result<()> {
    let address = (options.host.as_str(), options.port);
    let server = tiny_http::Server::http(address).map_err(|e| {
        said(
            Opt::Port,
            format!(
                "{}: cannot listen on {}:{} ({e}); give another `port` (0 picks a free one) or `host`",
                options.port, options.host, options.port
            ),
        )
    })?;
    let bound = server.server_addr().to_ip().ok_or_else(|| {
        said(
            Opt::Host,
            format!("{}: not an IP address to listen on", options.host),
        )
    })?;
    let urls: Vec<String> = shared
        .tokens
        .iter()
        .map(|t| format!("http://{bound}/?token={t}"))
        .collect();
    ready(&urls);
    // Sessions wait on their own locks only: a rerun of one person's
    // inference holds that person's session, not the others'.
    let workers = shared.slots.len().clamp(2, 8);
    let server = &server;
    let failed = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while !shared.finished.load(Ordering::Acquire) {
                    match server.recv_timeout(Duration::from_millis(50)) {
                        Ok(Some(request)) => handle_caught(shared, request),
                        Ok(None) => {}
                        Err(e) => {
                            // The server accepts no more connections: stop,
                            // and say why.
                            *failed
                                .lock()
                                .unwrap_or_else(std::sync::PoisonError::into_inner) =
                                Some(e.to_string());
                            shared.finished.store(true, Ordering::Release);
                        }
                    }
                }
                // Requests that came in while the last answer was taken
                // get their answer (the study is done) before the server
                // goes: until none has come for a tenth of a second (a
                // connection's request reaches the queue only once its
                // thread has read it).
                // Two seconds at most: a client that keeps sending cannot
                // keep the study from ending.
                let deadline = std::time::Instant::now() + Duration::from_secs(2);
                while std::time::Instant::now() < deadline {
                    match server.recv_timeout(Duration::from_millis(100)) {
                        Ok(Some(request)) => handle_caught(shared, request),
                        _ => break,
                    }
                }
            });
        }
        // The calling thread asks `stop` (Python's signal check runs on
        // the thread that called it, the interpreter's main one).
        while !shared.finished.load(Ordering::Acquire) {
            std::thread::sleep(Duration::from_millis(50));
            if stop() {
                shared.finished.store(true, Ordering::Release);
            }
        }
    });
    if let Some(why) = failed
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
    {
        return Err(said(
            Opt::Port,
            format!("{}: the server stopped accepting connections ({why}); the answers given are in the log", options.port),
        ));
    }
    Ok(())
}
