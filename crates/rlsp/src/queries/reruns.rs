//! The inference's draws for each set of replies it has run on, shared by
//! every session restarted from one start.
//!
//! The inference is a pure function of the problem, the RLSP settings and
//! the replies (NUTS is seeded by its settings), so sessions whose replies
//! so far are the same, which the experiment's sessions often are (the
//! same first question, answered the same way), need it only once. A hit
//! returns the very draws a new run would: the sessions' results do not
//! change, only their time. The same holds for the robot's candidate
//! plans, a function of the draws a belief plans for. A lone session's
//! replies only grow, so it never finds its own runs: nothing is kept
//! until a session has been restarted.

use crate::error::Result;
use crate::evaluation::Outcome;
use crate::inference::Answers;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// Most bytes of draws kept (64 sets of 2,000 draws x 14 features, the
/// experiment's apples/default); the oldest sets go first.
const KEPT_BYTES: usize = 16 << 20;

/// Most lists of candidate plans kept (each a few distinct hard plans, a
/// policy of H x |S| actions each: 155 KB on apples/default); the oldest
/// go first.
const KEPT_PLANS: usize = 32;

/// Reward parameters (as bits, so that equal means planned alike) and the
/// distinct plans made for them.
type Plans = (Vec<Vec<u64>>, Vec<Arc<Outcome>>);

/// Draws by the replies they were run on, oldest first.
#[derive(Debug, Default)]
pub(super) struct Reruns {
    done: Mutex<Vec<(Answers, Arc<Vec<f64>>)>>,
    plans: Mutex<Vec<Plans>>,
    /// Whether a session was restarted from the start (only then can a
    /// set of replies come again).
    shared: AtomicBool,
    hits: AtomicUsize,
}

impl Reruns {
    /// From now on, runs are kept for the sessions restarted from the
    /// start.
    pub(super) fn share(&self) {
        self.shared.store(true, Ordering::Relaxed);
    }

    /// The draws for `answers`: kept ones if these replies were run
    /// before, else `run(answers)`'s, then kept (if shared). The lock is
    /// not held while `run` runs (it runs in parallel itself, and a thread
    /// waiting in it may take up a sibling session's work), so two
    /// sessions that reach the same replies at the same time may both run
    /// it; they get the same draws.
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
        if !self.shared.load(Ordering::Relaxed) {
            return Ok(draws);
        }
        let mut done = self.done.lock().unwrap_or_else(PoisonError::into_inner);
        if !done.iter().any(|(a, _)| *a == answers) {
            done.push((answers, Arc::clone(&draws)));
            let bytes =
                |d: &[(Answers, Arc<Vec<f64>>)]| d.iter().map(|(_, x)| 8 * x.len()).sum::<usize>();
            while done.len() > 1 && bytes(&done) > KEPT_BYTES {
                done.remove(0);
            }
        }
        Ok(draws)
    }

    /// The distinct plans for `thetas`: kept ones if these very
    /// parameters were planned for before, else `plan()`'s, then kept (if
    /// shared). As with [`Reruns::draws`], the lock is not held while
    /// `plan` runs.
    pub(super) fn plans(
        &self,
        thetas: &[Vec<f64>],
        plan: impl FnOnce() -> Result<Vec<Arc<Outcome>>>,
    ) -> Result<Vec<Arc<Outcome>>> {
        let key: Vec<Vec<u64>> = thetas
            .iter()
            .map(|t| t.iter().map(|x| x.to_bits()).collect())
            .collect();
        let kept = self.plans.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some((_, p)) = kept.iter().find(|(k, _)| *k == key) {
            return Ok(p.clone());
        }
        drop(kept);
        let plans = plan()?;
        if self.shared.load(Ordering::Relaxed) {
            let mut kept = self.plans.lock().unwrap_or_else(PoisonError::into_inner);
            if !kept.iter().any(|(k, _)| *k == key) {
                if kept.len() == KEPT_PLANS {
                    kept.remove(0);
                }
                kept.push((key, plans.clone()));
            }
        }
        Ok(plans)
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
