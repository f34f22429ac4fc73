//! `rlsp ask --answers browser`: people answer on a page this process
//! serves (rlsp-serve); the URLs are printed first, the sessions' results
//! when every one is done.

use super::ask::{print_round, score_text, session_json, AnswersArg};
use super::*;
use rlsp::queries::Asking;
use rlsp_serve::ServeOptions;
use std::io::Write;

/// The study's flags, as typed.
#[derive(Clone, Copy, Debug, Default)]
pub struct ServeFlags<'a> {
    /// `--host`.
    pub host: Option<&'a str>,
    /// `--port`.
    pub port: Option<&'a str>,
    /// `--log`.
    pub log: Option<&'a str>,
    /// `--resume`.
    pub resume: bool,
    /// `--sessions`.
    pub sessions: Option<&'a str>,
}

impl ServeFlags<'_> {
    /// The study's options with browser answers; `None` with others (where
    /// giving any of these flags is an error).
    pub fn options(&self, answers: AnswersArg) -> Result<Option<ServeOptions>> {
        let count = |opt, v: Option<&str>| {
            v.map(|t| rlsp::options::schema::parse_count(opt, t))
                .transpose()
        };
        let given = rlsp_serve::StudyOptions {
            host: self.host.map(str::to_string),
            port: count(Opt::Port, self.port)?,
            sessions: count(Opt::Sessions, self.sessions)?,
            log: self.log.map(std::path::PathBuf::from),
            resume: self.resume,
        };
        let name = clap::ValueEnum::to_possible_value(&answers)
            .map_or(String::new(), |v| v.get_name().to_string());
        Ok(given.resolve(answers == AnswersArg::Browser, &name)?)
    }
}

/// Serves the study to its people and prints what each session ended
/// with: with `json`, `ask --json`'s JSON (a list of them for more than
/// one session).
pub fn serve<'p>(
    p: &'p Problem,
    (queries, seed): (usize, u64),
    first: impl FnOnce() -> rlsp::Result<Asking<'p>>,
    options: &ServeOptions,
    (json, args): (bool, &InferArgs),
) -> Result<()> {
    let finished = rlsp_serve::serve(p, queries, seed, options, first, |urls| {
        for warning in options.warnings() {
            eprintln!("warning: {}", rlsp::options::schema::FLAGS.respell(&warning));
        }
        eprintln!(
            "{}: {queries} question(s) to each of {} person(s) in the browser; open the URL{} below",
            p.name,
            options.sessions,
            if options.sessions > 1 { "s" } else { "" }
        );
        let mut out = std::io::stdout().lock();
        for url in urls {
            let _ = writeln!(out, "{url}");
        }
        let _ = out.flush();
        // Standard output may be a file (`--json > result.json`): say the
        // URLs where the person starting the study reads too.
        if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
            for url in urls {
                eprintln!("{url}");
            }
        }
    }, || false)
    .map_err(|e| super::infer::diverged(e, args))?;
    let mut values = Vec::new();
    let mut failure = None;
    for (i, f) in finished.iter().enumerate() {
        let asking = f.study.asking();
        let score = asking.score().unwrap_or(None);
        let error = f.error.clone().map(anyhow::Error::from);
        if json {
            values.push(session_json(p, asking, score, error.as_ref()));
        } else {
            println!("\nsession {}:", i + 1);
            for (k, round) in asking.rounds().iter().enumerate() {
                print_round(k, round, false);
            }
            if f.study.stopped_early() {
                println!("no question left worth asking: the robot's plans agree, or the rest were set aside");
            }
            println!("final score: {}", score_text(score));
        }
        if failure.is_none() {
            failure = error;
        }
    }
    if json {
        match values.len() {
            1 => print_json(&values[0])?,
            _ => print_json(&serde_json::Value::Array(values))?,
        }
    }
    match failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
