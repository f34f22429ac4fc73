//! A study's answer log: JSON lines, a header naming the problem and the
//! settings that decide the questions, then one line per reply, written
//! and flushed to disk before the next question is shown, so that a study
//! killed at any moment loses no answer given. A study resumes from it
//! ([`super::Study::replay`]), and an inference takes its replies as
//! likelihood terms (`AnswerLog::answers`).
//!
//! ```text
//! {"rlsp_answer_log":1,"problem":"room/far-vase","features":[...],"queries":3,"seed":0}
//! {"session":1,"round":1,"question":"Which ...?","kind":{"kind":"comparison","difference":[...]},"choice":"A","time":1798190000.25}
//! ```

use super::study::CANNOT_TELL;
use crate::error::{said, Result};
use crate::inference::{AnswerModel, Answered, Answers, Question};
use crate::{Opt, Problem};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The log format's version, the header's `rlsp_answer_log`.
pub const LOG_FORMAT: u64 = 1;

/// What a log's header says: the problem and the settings that decide
/// which questions are asked.
#[derive(Clone, Debug, PartialEq)]
pub struct LogHeader {
    /// The problem's name.
    pub problem: String,
    /// Its features' names.
    pub features: Vec<String>,
    /// The most questions per session.
    pub queries: usize,
    /// The seed.
    pub seed: u64,
}

/// One reply as the log keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedAnswer {
    /// Its line in the log, from 1 (0 for one not read from a file).
    pub line: usize,
    /// The session (person), from 1.
    pub session: usize,
    /// The question's number in the session, from 1.
    pub round: usize,
    /// The question in words, as it was shown.
    pub question: String,
    /// The question as a likelihood sees it.
    pub kind: Question,
    /// The reply's word (a [`Question::replies`] word, or
    /// [`CANNOT_TELL`]).
    pub choice: String,
    /// When, in seconds since the Unix epoch (UTC).
    pub time: f64,
}

/// A question as JSON: `{"kind": "comparison", "difference": [...]}` or
/// `{"kind": "feature", "feature": NAME}` (the `kind` of an `ask` round).
pub fn question_json(q: &Question, names: &[String]) -> Value {
    match q {
        Question::Compare { difference } => json!({
            "kind": "comparison",
            "difference": difference,
        }),
        Question::Feature { feature } => json!({
            "kind": "feature",
            "feature": names[*feature],
        }),
    }
}

/// Seconds since the Unix epoch, now.
pub fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

impl LoggedAnswer {
    /// The line it is written as (no newline).
    pub(crate) fn to_json(&self, names: &[String]) -> Value {
        json!({
            "session": self.session,
            "round": self.round,
            "question": self.question,
            "kind": question_json(&self.kind, names),
            "choice": self.choice,
            "time": self.time,
        })
    }
}

impl LogHeader {
    /// The header line.
    pub(crate) fn to_json(&self) -> Value {
        json!({
            "rlsp_answer_log": LOG_FORMAT,
            "problem": self.problem,
            "features": self.features,
            "queries": self.queries,
            "seed": self.seed,
        })
    }
}

/// A log read back.
#[derive(Clone, Debug, PartialEq)]
pub struct AnswerLog {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its header.
    pub header: LogHeader,
    /// Its replies, in the order written.
    pub answers: Vec<LoggedAnswer>,
}

impl AnswerLog {
    /// Reads the log at `path`; errors name `opt` (the study's
    /// [`Opt::Log`], or an inference's [`Opt::AnswerLog`]).
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on `opt`: the file cannot be read,
    /// has no header, or a line is not a reply (naming the line).
    pub fn read(path: &Path, opt: Opt) -> Result<Self> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| said(opt, format!("{shown}: cannot be read ({e})")))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, first)) = lines.next() else {
            return Err(said(opt, format!("{shown}: is empty (no header line)")).into());
        };
        let header = read_header(first).map_err(|why| {
            said(
                opt,
                format!("{shown} line 1: {why}; is it an answer log of `ask --answers browser`?"),
            )
        })?;
        let mut answers = Vec::new();
        for (i, line) in lines {
            let answer = read_answer(line, i + 1, &header.features)
                .map_err(|why| said(opt, format!("{shown} line {}: {why}", i + 1)))?;
            answers.push(answer);
        }
        Ok(Self {
            path: path.to_path_buf(),
            header,
            answers,
        })
    }

    /// Checks that the log is `problem`'s: the same name and features.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on `opt` saying whose log it is.
    pub fn check_problem(&self, problem: &Problem, opt: Opt) -> Result<()> {
        let names = problem.mdp().feature_names();
        if self.header.problem != problem.name || self.header.features != names {
            return Err(said(
                opt,
                format!(
                    "{}: the log is of problem {} (features {}), not of {} (features {})",
                    self.path.display(),
                    self.header.problem,
                    self.header.features.join(","),
                    problem.name,
                    names.join(",")
                ),
            )
            .into());
        }
        Ok(())
    }

    /// The highest session number in it (0 with no replies).
    pub fn sessions(&self) -> usize {
        self.answers.iter().map(|a| a.session).max().unwrap_or(0)
    }

    /// Session `session`'s replies, in order.
    pub fn session(&self, session: usize) -> Vec<LoggedAnswer> {
        self.answers
            .iter()
            .filter(|a| a.session == session)
            .cloned()
            .collect()
    }

    /// Every reply of the log (all sessions, "cannot tell" left out) as
    /// likelihood terms of a person answering by `model` with the reward
    /// `offset + scale * theta` (the combination's map, as a session of
    /// questions uses).
    pub(crate) fn answers(&self, offset: Vec<f64>, scale: f64, model: AnswerModel) -> Answers {
        let answered = self
            .answers
            .iter()
            .filter_map(|a| {
                let reply = a.kind.replies().iter().position(|r| *r == a.choice)?;
                Some(Answered {
                    question: a.kind.clone(),
                    reply,
                })
            })
            .collect();
        Answers {
            offset,
            scale,
            model,
            answered,
        }
    }
}

fn read_header(line: &str) -> std::result::Result<LogHeader, String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("not JSON ({e})"))?;
    match v.get("rlsp_answer_log").and_then(Value::as_u64) {
        Some(LOG_FORMAT) => {}
        Some(other) => {
            return Err(format!(
                "log format {other}; this version reads {LOG_FORMAT}"
            ))
        }
        None => return Err("no `rlsp_answer_log` header".into()),
    }
    let text = |k: &str| {
        v.get(k)
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| format!("the header has no `{k}`"))
    };
    let whole = |k: &str| {
        v.get(k)
            .and_then(Value::as_u64)
            .ok_or_else(|| format!("the header's `{k}` is not a whole number"))
    };
    let features = v
        .get("features")
        .and_then(Value::as_array)
        .and_then(|a| a.iter().map(|f| f.as_str().map(str::to_string)).collect())
        .ok_or("the header's `features` is not a list of names")?;
    Ok(LogHeader {
        problem: text("problem")?,
        features,
        queries: usize::try_from(whole("queries")?).map_err(|e| e.to_string())?,
        seed: whole("seed")?,
    })
}

fn read_answer(
    line: &str,
    number: usize,
    names: &[String],
) -> std::result::Result<LoggedAnswer, String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("not JSON ({e})"))?;
    let whole = |k: &str| {
        v.get(k)
            .and_then(Value::as_u64)
            .filter(|&n| n >= 1)
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| format!("`{k}` is not a whole number from 1"))
    };
    let text = |k: &str| {
        v.get(k)
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| format!("no `{k}` text"))
    };
    let kind = v.get("kind").ok_or("no `kind` (the question)")?;
    let question = match kind.get("kind").and_then(Value::as_str) {
        Some("comparison") => Question::Compare {
            difference: kind
                .get("difference")
                .and_then(Value::as_array)
                .and_then(|d| d.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
                .filter(|d| d.len() == names.len())
                .ok_or_else(|| {
                    format!(
                        "the comparison's `difference` is not {} numbers",
                        names.len()
                    )
                })?,
        },
        Some("feature") => {
            let name = kind.get("feature").and_then(Value::as_str).unwrap_or("");
            Question::Feature {
                feature: names
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| format!("the feature `{name}` is not one of the header's"))?,
            }
        }
        _ => return Err("`kind.kind` is neither comparison nor feature".into()),
    };
    let choice = text("choice")?;
    if choice != CANNOT_TELL && !question.replies().contains(&choice.as_str()) {
        return Err(format!(
            "the choice `{choice}` is none of {}, {CANNOT_TELL}",
            question.replies().join(", ")
        ));
    }
    Ok(LoggedAnswer {
        line: number,
        session: whole("session")?,
        round: whole("round")?,
        question: text("question")?,
        kind: question,
        choice,
        time: v.get("time").and_then(Value::as_f64).unwrap_or(0.0),
    })
}

/// Appends replies to a log, each line on disk before
/// [`LogWriter::write`] returns.
#[derive(Debug)]
pub struct LogWriter {
    file: std::fs::File,
    path: PathBuf,
    names: Vec<String>,
}

impl LogWriter {
    /// A new log at `path` with `header` as its first line. An existing
    /// file that is not empty is refused (resume from it instead).
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Log`]: the file exists
    /// with content, or cannot be written.
    pub fn create(path: &Path, header: &LogHeader) -> Result<Self> {
        let shown = path.display();
        if std::fs::metadata(path).is_ok_and(|m| m.len() > 0) {
            return Err(said(
                Opt::Log,
                format!(
                    "{shown}: already holds a log; resume from it (`resume`), or give another file"
                ),
            )
            .into());
        }
        let mut writer = Self::open(path, header.features.clone())?;
        writer.line(&header.to_json())?;
        Ok(writer)
    }

    /// Checks that a new log may be made at `path`: no file there, or an
    /// empty one.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Log`]: the file exists
    /// with content.
    pub fn check_new(path: &Path) -> Result<()> {
        if std::fs::metadata(path).is_ok_and(|m| m.len() > 0) {
            return Err(said(
                Opt::Log,
                format!(
                    "{}: already holds a log; resume from it (`resume`), or give another file",
                    path.display()
                ),
            )
            .into());
        }
        Ok(())
    }

    /// Goes on appending to the log at `path` (read and checked first).
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Log`]: it cannot be
    /// written.
    pub fn resume(path: &Path, header: &LogHeader) -> Result<Self> {
        let mut writer = Self::open(path, header.features.clone())?;
        // A log whose last line lacks its newline (edited by hand) gets
        // one, so that the next answer starts a line of its own.
        let ends = std::fs::read(path).map_err(|e| {
            said(
                Opt::Log,
                format!("{}: cannot be read ({e})", path.display()),
            )
        })?;
        if ends.last().is_some_and(|&b| b != b'\n') {
            writer.raw(b"\n")?;
        }
        Ok(writer)
    }

    fn open(path: &Path, names: Vec<String>) -> Result<Self> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| {
                said(
                    Opt::Log,
                    format!("{}: cannot be written ({e})", path.display()),
                )
            })?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
            names,
        })
    }

    /// Appends `answer` and flushes it to disk.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Log`] if it cannot be
    /// written.
    pub fn write(&mut self, answer: &LoggedAnswer) -> Result<()> {
        let line = answer.to_json(&self.names);
        self.line(&line)
    }

    fn line(&mut self, value: &Value) -> Result<()> {
        let mut bytes = value.to_string().into_bytes();
        bytes.push(b'\n');
        self.raw(&bytes)
    }

    /// Appends `bytes` and flushes them to disk; on a failure the file is
    /// cut back to where it was, so that no part of a line stays.
    fn raw(&mut self, bytes: &[u8]) -> Result<()> {
        let before = self.file.metadata().map(|m| m.len()).ok();
        // One write of the whole line (the file is opened to append), then
        // to the disk itself: a process killed after this returns has kept
        // it.
        self.file
            .write_all(bytes)
            .and_then(|()| self.file.sync_data())
            .map_err(|e| {
                if let Some(len) = before {
                    let _ = self.file.set_len(len);
                }
                said(
                    Opt::Log,
                    format!("{}: cannot be written ({e})", self.path.display()),
                )
                .into()
            })
    }
}
