//! The inference's draws for each set of replies it has run on, shared by
//! every session restarted from one start.
//!
//! The inference is a pure function of the problem, the RLSP settings and
//! the replies (NUTS is seeded by its settings), so sessions whose replies
//! so far are the same, which the experiment's sessions often are (the
//! same first question, answered the same way), need it only once. A hit
//! returns the very draws a new run would: the sessions' results do not
//! change, only their time.

use crate::error::Result;
use crate::inference::Answers;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// Most sets of replies kept: the draws of one are `draws x features`
/// numbers (2,000 x 14 for apples/default at the experiment's settings,
/// 224 KB), so 64 stay below 16 MB.
const KEPT: usize = 64;

/// Draws by the replies they were run on, oldest first.
#[derive(Debug, Default)]
pub(super) struct Reruns {
    done: Mutex<Vec<(Answers, Arc<Vec<f64>>)>>,
    hits: AtomicUsize,
}

impl Reruns {
    /// The draws for `answers`: kept ones if these replies were run
    /// before, else `run(answers)`'s, then kept. The lock is not held
    /// while `run` runs (it runs in parallel itself), so two sessions that
    /// reach the same replies at the same time may both run it; they get
    /// the same draws.
    pub(super) fn draws(
        &self,
        answers: Answers,
        run: impl FnOnce(&Answers) -> Result<Vec<f64>>,
    ) -> Result<Arc<Vec<f64>>> {
        if let Some(d) = self.find(&answers) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(d);
        }
        let draws = Arc::new(run(&answers)?);
        let mut done = self.done.lock().unwrap_or_else(PoisonError::into_inner);
        if !done.iter().any(|(a, _)| *a == answers) {
            if done.len() == KEPT {
                done.remove(0);
            }
            done.push((answers, Arc::clone(&draws)));
        }
        Ok(draws)
    }

    fn find(&self, answers: &Answers) -> Option<Arc<Vec<f64>>> {
        let done = self.done.lock().unwrap_or_else(PoisonError::into_inner);
        done.iter()
            .find(|(a, _)| a == answers)
            .map(|(_, d)| Arc::clone(d))
    }

    /// How many calls found their draws kept.
    pub(super) fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }
}
