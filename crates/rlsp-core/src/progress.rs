//! Progress of long computations, for whoever is watching: the command
//! line draws a bar on a terminal, Python a text bar or tqdm. The library
//! says what it is doing and how far it has got; a front end decides how
//! (and whether) to show it.
//!
//! A front end installs a [`Reporter`] for the computations started on the
//! calling thread ([`with_reporter`]); the library's long loops (NUTS
//! draws, Laplace's Hessian, the conflicts plan check, gradient ascent,
//! Metropolis-Hastings, the horizon search, relative reachability's
//! coverage, AUP's attainable utilities) open a
//! [`Task`] there and advance it from whichever worker thread does the
//! work. With no reporter installed a task costs one branch per step.
//! Tasks do not nest: while one is open on a thread, a task opened inside
//! it (a gradient ascent inside the horizon search) reports nothing, so
//! the open one's bar is the only one drawn.

use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// What a front end does with progress. Called from worker threads, so
/// implementations must be cheap or throttle themselves.
pub trait Reporter: Send + Sync {
    /// A task of `total` steps (0: unknown) named `label` begins.
    fn start(&self, label: &str, total: u64);
    /// `done` of the task's steps are finished (a running count).
    fn update(&self, done: u64);
    /// The task ended (finished, failed or abandoned).
    fn finish(&self);
}

thread_local! {
    /// The reporter for computations started on this thread, and whether a
    /// task is open on it.
    static CURRENT: RefCell<(Option<Arc<dyn Reporter>>, bool)> = const { RefCell::new((None, false)) };
}

/// Runs `f` with `reporter` receiving the progress of the tasks it opens
/// on this thread; the previous reporter is back afterwards, also when `f`
/// panics.
pub fn with_reporter<T>(reporter: Arc<dyn Reporter>, f: impl FnOnce() -> T) -> T {
    /// Puts the replaced reporter back when dropped.
    struct Restore(Option<Arc<dyn Reporter>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let old = self.0.take();
            CURRENT.with(|c| c.borrow_mut().0 = old);
        }
    }
    let _restore = Restore(CURRENT.with(|c| c.borrow_mut().0.replace(reporter)));
    f()
}

/// One long piece of work being reported: share it by reference with the
/// workers and call [`Task::advance`] as steps finish. Dropping it ends
/// the task.
pub struct Task {
    reporter: Option<Arc<dyn Reporter>>,
    done: AtomicU64,
}

impl Task {
    /// Opens a task of `total` steps on this thread's reporter; silent if
    /// there is none or a task is already open here.
    pub fn start(label: &str, total: u64) -> Self {
        let reporter = CURRENT.with(|c| {
            let mut c = c.borrow_mut();
            if c.1 {
                return None;
            }
            let r = c.0.clone()?;
            c.1 = true;
            Some(r)
        });
        if let Some(r) = &reporter {
            r.start(label, total);
        }
        Self {
            reporter,
            done: AtomicU64::new(0),
        }
    }

    /// `steps` more steps are finished.
    #[inline]
    pub fn advance(&self, steps: u64) {
        if let Some(r) = &self.reporter {
            let done = self.done.fetch_add(steps, Ordering::Relaxed) + steps;
            r.update(done);
        }
    }

    /// Whether anyone sees this task.
    #[cfg(test)]
    pub(crate) fn is_reported(&self) -> bool {
        self.reporter.is_some()
    }
}

impl Drop for Task {
    fn drop(&mut self) {
        if let Some(r) = self.reporter.take() {
            r.finish();
            CURRENT.with(|c| c.borrow_mut().1 = false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[derive(Default)]
    struct Log(Mutex<Vec<String>>);

    impl Reporter for Log {
        fn start(&self, label: &str, total: u64) {
            self.0
                .lock()
                .unwrap()
                .push(format!("start {label} {total}"));
        }
        fn update(&self, done: u64) {
            self.0.lock().unwrap().push(format!("update {done}"));
        }
        fn finish(&self) {
            self.0.lock().unwrap().push("finish".into());
        }
    }

    #[test]
    fn tasks_report_to_the_installed_reporter_and_do_not_nest() {
        let log = Arc::new(Log::default());
        with_reporter(log.clone(), || {
            let outer = Task::start("outer", 3);
            {
                let inner = Task::start("inner", 9);
                assert!(!inner.is_reported());
                inner.advance(1);
            }
            std::thread::scope(|s| {
                s.spawn(|| outer.advance(2));
            });
            outer.advance(1);
        });
        let lines = log.0.lock().unwrap().clone();
        assert_eq!(lines, ["start outer 3", "update 2", "update 3", "finish"]);
        // Outside the block nothing is reported.
        assert!(!Task::start("after", 1).is_reported());
    }
}
