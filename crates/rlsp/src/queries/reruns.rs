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

/// Values by key, oldest first, under a lock held only to look up or keep
/// (never while a value is made: making one runs in parallel itself, and a
/// thread waiting in it may take up a sibling session's work, so two
/// sessions that need the same value at the same time may both make it;
/// they make the same).
#[derive(Debug)]
struct Kept<K, V>(Mutex<Vec<(K, V)>>);

impl<K, V> Default for Kept<K, V> {
    fn default() -> Self {
        Self(Mutex::new(Vec::new()))
    }
}

impl<K: PartialEq, V: Clone> Kept<K, V> {
    fn find(&self, key: &K) -> Option<V> {
        let kept = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        kept.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    }

    /// Keeps `value` under `key` unless a value is kept there already,
    /// then drops the oldest while `over` says there are too many (the
    /// newest always stays).
    fn keep(&self, key: K, value: V, over: impl Fn(&[(K, V)]) -> bool) {
        let mut kept = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if !kept.iter().any(|(k, _)| *k == key) {
            kept.push((key, value));
            while kept.len() > 1 && over(&kept) {
                kept.remove(0);
            }
        }
    }
}

/// What the sessions of one start share.
#[derive(Debug, Default)]
pub(super) struct Reruns {
    draws: Kept<Answers, Arc<Vec<f64>>>,
    plans: Kept<Vec<Vec<u64>>, Vec<Arc<Outcome>>>,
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

    fn shared(&self) -> bool {
        self.shared.load(Ordering::Relaxed)
    }

    /// The draws for `answers`: kept ones if these replies were run
    /// before, else `run(answers)`'s, then kept (if shared).
    pub(super) fn draws(
        &self,
        answers: Answers,
        run: impl FnOnce(&Answers) -> Result<Vec<f64>>,
    ) -> Result<Arc<Vec<f64>>> {
        if let Some(d) = self.draws.find(&answers) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(d);
        }
        let draws = Arc::new(run(&answers)?);
        if self.shared() {
            let bytes = |kept: &[(Answers, Arc<Vec<f64>>)]| {
                kept.iter().map(|(_, d)| 8 * d.len()).sum::<usize>()
            };
            self.draws
                .keep(answers, Arc::clone(&draws), |k| bytes(k) > KEPT_BYTES);
        }
        Ok(draws)
    }

    /// The distinct plans for `thetas`: kept ones if these very
    /// parameters were planned for before, else `plan()`'s, then kept (if
    /// shared).
    pub(super) fn plans(
        &self,
        thetas: &[Vec<f64>],
        plan: impl FnOnce() -> Result<Vec<Arc<Outcome>>>,
    ) -> Result<Vec<Arc<Outcome>>> {
        // As bits: parameters equal bit for bit are planned alike (0.0 and
        // -0.0 compare equal but need not be).
        let key: Vec<Vec<u64>> = thetas
            .iter()
            .map(|t| t.iter().map(|x| x.to_bits()).collect())
            .collect();
        if let Some(p) = self.plans.find(&key) {
            return Ok(p);
        }
        let plans = plan()?;
        if self.shared() {
            self.plans
                .keep(key, plans.clone(), |k| k.len() > KEPT_PLANS);
        }
        Ok(plans)
    }

    /// How many calls found their draws kept.
    pub(super) fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }
}
