//! A study: a session of questions driven from outside, one reply at a
//! time (a web page, a notebook), where [`super::Asking::run`] drives it
//! from inside with a callback.
//!
//! A [`Study`] keeps the question pending, takes a reply by its word (the
//! words of [`super::Query::replies`], or [`CANNOT_TELL`]), hands the
//! reply to the caller to keep (an answer log, [`super::log`]) before it
//! updates the belief, and replays a log's replies on resume. With no
//! "cannot tell" it asks exactly what [`super::Asking::run`] asks for the
//! same replies: the same candidates, in the same order, from the same
//! random stream.

use super::log::LoggedAnswer;
use super::{Asking, Query};
use crate::error::Result;
use crate::Opt;

/// The reply word that says "cannot tell": no likelihood term; the
/// question is set aside and the next best asked (it does not count as one
/// of the questions).
pub const CANNOT_TELL: &str = "cannot-tell";

/// The address a study is served on unless told.
pub const DEFAULT_HOST: &str = "127.0.0.1";

/// The port a study is served on unless told: 0, any free one.
pub const DEFAULT_PORT: u16 = 0;

/// The people a study serves at once unless told.
pub const DEFAULT_SESSIONS: usize = 1;

/// One person's session of questions, answered one reply at a time.
#[derive(Clone, Debug)]
pub struct Study<'p> {
    asking: Asking<'p>,
    queries: usize,
    pending: Option<Query>,
    skipped: Vec<Query>,
    stopped_early: bool,
}

/// A reply as [`Study::reply`] hands it to its keeper: what was asked and
/// the reply's word.
#[derive(Clone, Debug, PartialEq)]
pub struct Reply<'q> {
    /// The question's number in the session, from 1 (a "cannot tell"
    /// carries the number of the question it set aside).
    pub round: usize,
    /// The question.
    pub query: &'q Query,
    /// The reply's word: one of the query's replies, or [`CANNOT_TELL`].
    pub choice: &'static str,
}

impl<'p> Study<'p> {
    /// A study of up to `queries` questions on `asking` (fresh or with
    /// rounds already: they count), with its first question chosen.
    ///
    /// # Errors
    /// Planning errors.
    pub fn new(asking: Asking<'p>, queries: usize) -> Result<Self> {
        let mut study = Self {
            asking,
            queries,
            pending: None,
            skipped: Vec::new(),
            stopped_early: false,
        };
        study.choose()?;
        Ok(study)
    }

    /// Chooses the question worth most among those not set aside, as
    /// [`Asking::next_query`] does (a tie goes to the earlier), or none
    /// once every question has been asked.
    fn choose(&mut self) -> Result<()> {
        self.pending = None;
        if self.asking.rounds().len() >= self.queries {
            return Ok(());
        }
        let mut best: Option<Query> = None;
        for q in self.asking.candidates()? {
            if self.skipped.iter().any(|s| s.question == q.question) {
                continue;
            }
            if best.as_ref().is_none_or(|b| q.value > b.value) {
                best = Some(q);
            }
        }
        self.stopped_early = best.is_none();
        self.pending = best;
        Ok(())
    }

    /// The question asked now, `None` once the study is done.
    pub fn pending(&self) -> Option<&Query> {
        self.pending.as_ref()
    }

    /// Whether every question has been asked (or none is left worth
    /// asking).
    pub fn done(&self) -> bool {
        self.pending.is_none()
    }

    /// Whether it ended before its last question: the robot's plans
    /// agree, or every question left was set aside.
    pub fn stopped_early(&self) -> bool {
        self.stopped_early
    }

    /// The most questions it asks.
    pub fn queries(&self) -> usize {
        self.queries
    }

    /// The questions answered so far.
    pub fn answered(&self) -> usize {
        self.asking.rounds().len()
    }

    /// The questions set aside with "cannot tell", in order.
    pub fn skipped(&self) -> &[Query] {
        &self.skipped
    }

    /// The session of questions beneath it.
    pub fn asking(&self) -> &Asking<'p> {
        &self.asking
    }

    /// The reply `choice` means for the question pending (its word, case
    /// and surrounding space ignored), checked before anything changes.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Answers`]: the study is
    /// done, or `choice` is none of the question's replies.
    pub(crate) fn check(&self, choice: &str) -> Result<Reply<'_>> {
        let Some(query) = &self.pending else {
            return Err(crate::error::said(
                Opt::Answers,
                format!(
                    "the study is done ({} question(s) answered): no question takes `{choice}`",
                    self.answered()
                ),
            )
            .into());
        };
        let word = choice.trim();
        let found = query
            .replies()
            .iter()
            .copied()
            .chain([CANNOT_TELL])
            .find(|r| r.eq_ignore_ascii_case(word));
        match found {
            Some(choice) => Ok(Reply {
                round: self.answered() + 1,
                query,
                choice,
            }),
            None => Err(crate::error::invalid(
                Opt::Answers,
                format!("one of {}, {CANNOT_TELL}", query.replies().join(", ")),
                format!("\"{choice}\""),
            )
            .into()),
        }
    }

    /// Takes `choice` for the question pending: `keep` sees the reply
    /// first (to log it; its error stops the reply, nothing changed), then
    /// the belief is updated (or the question set aside) and the next
    /// question chosen.
    ///
    /// # Errors
    /// As `Study::check`; `keep`'s error; the update's (the inference
    /// running again), after which the session is as before the reply,
    /// and planning errors.
    pub fn reply<E: From<crate::RlspError>>(
        &mut self,
        choice: &str,
        keep: impl FnOnce(&Reply<'_>) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        let reply = self.check(choice)?;
        keep(&reply)?;
        let choice = reply.choice;
        let query = self.pending.take().expect("check found a question");
        if choice == CANNOT_TELL {
            self.skipped.push(query);
        } else {
            let index = query
                .replies()
                .iter()
                .position(|r| *r == choice)
                .expect("check found the reply");
            if let Err(e) = self.asking.answer(query.clone(), index) {
                self.pending = Some(query);
                return Err(e.into());
            }
        }
        self.choose()?;
        Ok(())
    }

    /// Replays replies of the log at `path` for this session, in order: each must be
    /// to the question the study asks at that point.
    ///
    /// # Errors
    /// [`crate::CoreError::BadOption`] on [`Opt::Log`] naming the first
    /// reply to another question than the study asks (the log was made
    /// with other settings, or for another problem), or one past the
    /// end; and as [`Study::reply`].
    pub fn replay(&mut self, path: &std::path::Path, answers: &[LoggedAnswer]) -> Result<()> {
        for a in answers {
            let mismatch = |asked: &str| -> crate::RlspError {
                crate::error::said(
                    Opt::Log,
                    format!(
                        "{} line {}: session {} question {} was \"{}\", but with these settings it is {asked}; resume with the settings the log was made with (its header), or start a new log",
                        path.display(), a.line, a.session, a.round, a.question
                    ),
                )
                .into()
            };
            match &self.pending {
                None => return Err(mismatch("not asked (the session is done)")),
                Some(q) if q.text != a.question => {
                    return Err(mismatch(&format!("\"{}\"", q.text)))
                }
                Some(q) if q.question != a.kind => {
                    return Err(mismatch(
                        "the same words about other numbers (the log's `kind` differs)",
                    ))
                }
                Some(_) => {}
            }
            self.reply(&a.choice, |_| Ok::<_, crate::RlspError>(()))?;
        }
        Ok(())
    }
}
