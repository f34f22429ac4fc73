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
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};

/// Most bytes of draws kept (64 sets of 2,000 draws x 14 features, the
/// experiment's apples/default); the oldest sets go first.
const KEPT_BYTES: usize = 16 << 20;

/// Most lists of candidate plans kept (each a few distinct hard plans, a
/// policy of H x |S| actions each: 155 KB on apples/default); the oldest
/// go first.
const KEPT_PLANS: usize = 32;

/// Values by key, oldest first, and the keys being made, under a lock held
/// only to look up or keep (never while a value is made).
///
/// A session that needs a value another thread is making waits for it,
/// so each distinct value is made once, except on rayon's workers: making
/// a value runs in parallel itself, and a worker waiting in it may take up
/// a sibling session's work, which must not then wait for a value its own
/// thread is making further up the stack (or for one whose maker waits
/// for the work it holds). There the sibling makes the value again (the
/// same value). Sessions run from threads of their own (the questions
/// experiment, a study's participants) share every value.
#[derive(Debug)]
struct Kept<K, V> {
    state: Mutex<State<K, V>>,
    made: Condvar,
}

#[derive(Debug)]
struct State<K, V> {
    values: Vec<(K, V)>,
    making: Vec<K>,
}

impl<K, V> Default for Kept<K, V> {
    fn default() -> Self {
        Self {
            state: Mutex::new(State {
                values: Vec::new(),
                making: Vec::new(),
            }),
            made: Condvar::new(),
        }
    }
}

/// Takes a key off the list of keys being made when its maker is done,
/// by a result, an error or a panic, and wakes those waiting for it.
struct Making<'a, K: PartialEq, V> {
    kept: &'a Kept<K, V>,
    key: Option<&'a K>,
}

impl<K: PartialEq, V> Drop for Making<'_, K, V> {
    fn drop(&mut self) {
        if let Some(key) = self.key {
            let mut state = self
                .kept
                .state
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            state.making.retain(|k| k != key);
            drop(state);
            self.kept.made.notify_all();
        }
    }
}

impl<K: PartialEq + Clone, V: Clone> Kept<K, V> {
    fn lock(&self) -> MutexGuard<'_, State<K, V>> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The value kept under `key` (and `true`), else `make()`'s (and
    /// `false`), kept if `keep` (then dropping the oldest while `over`
    /// says there are too many; the newest always stays).
    fn get_or_make(
        &self,
        key: &K,
        keep: bool,
        make: impl FnOnce() -> Result<V>,
        over: impl Fn(&[(K, V)]) -> bool,
    ) -> Result<(V, bool)> {
        let mut state = self.lock();
        loop {
            if let Some((_, v)) = state.values.iter().find(|(k, _)| k == key) {
                return Ok((v.clone(), true));
            }
            let waits = keep && rayon::current_thread_index().is_none();
            if !(waits && state.making.contains(key)) {
                break;
            }
            state = self
                .made
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
        if keep {
            state.making.push(key.clone());
        }
        drop(state);
        let _making = Making {
            kept: self,
            key: keep.then_some(key),
        };
        let value = make()?;
        if keep {
            let mut state = self.lock();
            if !state.values.iter().any(|(k, _)| k == key) {
                state.values.push((key.clone(), value.clone()));
                while state.values.len() > 1 && over(&state.values) {
                    state.values.remove(0);
                }
            }
        }
        Ok((value, false))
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
        let bytes = |kept: &[(Answers, Arc<Vec<f64>>)]| {
            kept.iter().map(|(_, d)| 8 * d.len()).sum::<usize>()
        };
        let (draws, hit) = self.draws.get_or_make(
            &answers,
            self.shared(),
            || run(&answers).map(Arc::new),
            |k| bytes(k) > KEPT_BYTES,
        )?;
        if hit {
            self.hits.fetch_add(1, Ordering::Relaxed);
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
        let (plans, _) = self
            .plans
            .get_or_make(&key, self.shared(), plan, |k| k.len() > KEPT_PLANS)?;
        Ok(plans)
    }

    /// How many calls found their draws kept.
    pub(super) fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::CoreError;
    use std::time::Duration;

    /// Threads of their own that need one value at once make it once; a
    /// maker's error leaves the value to the next one.
    #[test]
    fn a_value_needed_at_once_is_made_once_and_an_error_is_not_kept() {
        let kept: Kept<u32, u64> = Kept::default();
        let made = AtomicUsize::new(0);
        let values: Vec<(u64, bool)> = std::thread::scope(|s| {
            let workers: Vec<_> = (0..4)
                .map(|_| {
                    s.spawn(|| {
                        kept.get_or_make(
                            &7,
                            true,
                            || {
                                made.fetch_add(1, Ordering::SeqCst);
                                std::thread::sleep(Duration::from_millis(100));
                                Ok(49)
                            },
                            |_| false,
                        )
                        .unwrap()
                    })
                })
                .collect();
            workers.into_iter().map(|w| w.join().unwrap()).collect()
        });
        assert_eq!(made.load(Ordering::SeqCst), 1);
        assert!(values.iter().all(|&(v, _)| v == 49));
        assert_eq!(values.iter().filter(|&&(_, hit)| !hit).count(), 1);

        let failed = kept.get_or_make(
            &8,
            true,
            || Err(CoreError::MalformedMdp("no".into()).into()),
            |_| false,
        );
        assert!(failed.is_err());
        let again = kept.get_or_make(&8, true, || Ok(64), |_| false).unwrap();
        assert_eq!(again, (64, false));
        assert_eq!(
            kept.get_or_make(&8, true, || Ok(0), |_| false).unwrap(),
            (64, true)
        );
    }
}
