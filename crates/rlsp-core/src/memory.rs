//! The memory budget: large tables are estimated before they are allocated,
//! and a computation whose estimate exceeds the budget is refused with
//! [`CoreError::MemoryBudget`] instead of reaching an allocation failure
//! (which aborts the process) or the OOM killer.
//!
//! The budget is one number per process, [`set_max_memory`] (the command
//! line's `--max-memory`), which a caller can replace for one computation:
//! [`with_max_memory`], or the `max_memory` field of
//! `evaluation::EvaluationParams`. That scope belongs to the computation,
//! not only to the thread that started it: every parallel region of the
//! library carries it into its workers ([`Scope`]), so a budget given to
//! Table 1 holds in every cell it runs on the thread pool. Unset, the budget
//! is the machine's memory (`MemTotal` in `/proc/meminfo`), read once per
//! process, so whether a call passes does not depend on the machine's load
//! at that moment; where it cannot be read, nothing is refused.

use crate::error::{CoreError, Result};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

thread_local! {
    /// The budget of the computation running on this thread, 0 for none
    /// (then the process's applies).
    static SCOPED: Cell<u64> = const { Cell::new(0) };
}

/// The explicit budget in bytes; 0 means "the machine's memory".
static MAX_MEMORY: AtomicU64 = AtomicU64::new(0);

/// Sets the budget in bytes, or with `None` goes back to the machine's
/// memory.
///
/// # Errors
/// [`CoreError::OutOfRange`] for a budget of 0 bytes (every later
/// computation would be refused); the budget in force is kept.
pub fn set_max_memory(bytes: Option<u64>) -> Result<()> {
    let stored = bytes.map_or(Ok(0), check_budget)?;
    MAX_MEMORY.store(stored, Ordering::Relaxed);
    Ok(())
}

/// A budget of `bytes`, refused when 0.
///
/// # Errors
/// [`CoreError::OutOfRange`] for 0.
pub fn check_budget(bytes: u64) -> Result<u64> {
    if bytes == 0 {
        return Err(CoreError::OutOfRange {
            what: "memory budget (bytes)",
            bound: "at least 1 (a size such as 100M or 8G)".into(),
            value: 0.0,
        });
    }
    Ok(bytes)
}

/// The budget set by [`set_max_memory`], if any.
pub fn max_memory() -> Option<u64> {
    match MAX_MEMORY.load(Ordering::Relaxed) {
        0 => None,
        b => Some(b),
    }
}

/// Sets this thread's budget in bytes (`None`: the process's applies
/// again) and returns the one it replaces; [`with_max_memory`] is the
/// scoped form. Front ends whose scopes are not closures (a Python `with`
/// block) use this pair.
pub fn set_thread_max_memory(bytes: Option<u64>) -> Option<u64> {
    let stored = bytes.map_or(0, |b| b.max(1));
    match SCOPED.with(|c| c.replace(stored)) {
        0 => None,
        b => Some(b),
    }
}

/// Runs `f` with a budget of `bytes` for the checks made on this thread
/// (`None`: the budget already in force), restoring the previous one
/// afterwards, also when `f` panics.
pub fn with_max_memory<T>(bytes: Option<u64>, f: impl FnOnce() -> T) -> T {
    match bytes {
        None => f(),
        Some(b) => Scope(Some(b)).run(f),
    }
}

/// The budget scope of the computation running on this thread, to carry
/// into the workers of a parallel region it starts:
///
/// ```
/// use rayon::prelude::*;
/// use rlsp_core::memory::{check, with_max_memory, Scope};
/// // Each worker holds the computation's budget of exactly 1 MiB.
/// let held: Vec<bool> = with_max_memory(Some(1 << 20), || {
///     let scope = Scope::current();
///     (0..4)
///         .into_par_iter()
///         .map(|_| {
///             scope.run(|| {
///                 check("a table", 1 << 20, "").is_ok()
///                     && check("a table", (1 << 20) + 1, "").is_err()
///             })
///         })
///         .collect()
/// });
/// assert!(held.iter().all(|&h| h));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scope(Option<u64>);

impl Scope {
    /// This thread's scope (none: the process's budget applies).
    pub fn current() -> Self {
        Scope(match SCOPED.with(Cell::get) {
            0 => None,
            b => Some(b),
        })
    }

    /// The scoped budget of this thread, if any.
    #[cfg(test)]
    fn budget() -> Option<u64> {
        Scope::current().0
    }

    /// Runs `f` on this thread (a worker) within the scope, exactly: a
    /// worker that was inside another computation's scope (rayon lets a
    /// blocked worker steal jobs) runs `f` with this one, none included,
    /// and gets its own back afterwards.
    pub fn run<T>(self, f: impl FnOnce() -> T) -> T {
        /// Restores the worker's scope when dropped.
        struct Restore(Option<u64>);
        impl Drop for Restore {
            fn drop(&mut self) {
                set_thread_max_memory(self.0);
            }
        }
        let _restore = Restore(set_thread_max_memory(self.0));
        f()
    }
}

/// The budget in force and where it comes from; `None` when none is set and
/// the machine's memory cannot be read.
pub(crate) fn budget() -> Option<(u64, &'static str)> {
    match SCOPED.with(Cell::get) {
        0 => {}
        b => return Some((b, "the memory budget")),
    }
    match max_memory() {
        Some(b) => Some((b, "the memory budget")),
        None => machine().map(|b| (b, "the machine's memory")),
    }
}

/// The machine's memory (`MemTotal` of `/proc/meminfo`), in bytes, read
/// on first use and kept.
pub(crate) fn machine() -> Option<u64> {
    static MACHINE: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();
    *MACHINE.get_or_init(|| {
        let text = std::fs::read_to_string("/proc/meminfo").ok()?;
        let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        kb.checked_mul(1024)
    })
}

/// Refuses `what` when its `estimate` (bytes) exceeds the budget; `advice`
/// says what to change ("use a shorter horizon").
///
/// # Errors
/// [`CoreError::MemoryBudget`] naming the estimate, the budget and the
/// advice.
pub fn check(what: &str, estimate: u128, advice: &str) -> Result<()> {
    match budget() {
        Some((bytes, source)) if estimate > u128::from(bytes) => Err(CoreError::MemoryBudget {
            what: what.to_string(),
            estimate: format_size(estimate),
            budget: format!("{} ({source})", format_size(u128::from(bytes))),
            advice: advice.to_string(),
        }),
        _ => Ok(()),
    }
}

/// A size such as `100M`, `8G`, `1.5G`, `512K` or `1000000` (bytes); the
/// suffixes are powers of 1024, an optional trailing `B` or `iB` allowed.
///
/// # Errors
/// [`CoreError::OutOfRange`] for text that is not a positive size.
pub fn parse_size(text: &str) -> Result<u64> {
    let t = text.trim();
    let upper = t.to_ascii_uppercase();
    let body = upper
        .strip_suffix("IB")
        .or_else(|| upper.strip_suffix('B'))
        .unwrap_or(&upper);
    let (number, scale) = match body.chars().last() {
        Some('K') => (&body[..body.len() - 1], 1u64 << 10),
        Some('M') => (&body[..body.len() - 1], 1 << 20),
        Some('G') => (&body[..body.len() - 1], 1 << 30),
        Some('T') => (&body[..body.len() - 1], 1 << 40),
        _ => (body, 1),
    };
    let bad = || CoreError::BadText {
        what: "memory size",
        text: t.to_string(),
        expected: "a positive size such as 100M, 8G or 1000000 (bytes)",
    };
    let x: f64 = number.trim().parse().map_err(|_| bad())?;
    if !x.is_finite() {
        return Err(bad());
    }
    let bytes = x * scale as f64;
    if !(bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(CoreError::OutOfRange {
            what: "memory size",
            bound: "at least 1 byte and below 16 EB (a size such as 100M or 8G)".into(),
            value: bytes,
        });
    }
    Ok(bytes as u64)
}

/// Bytes in the units [`parse_size`] reads, three significant digits
/// ("34.4 GB", "100 MB"; powers of 1024).
pub(crate) fn format_size(bytes: u128) -> String {
    let units = ["bytes", "KB", "MB", "GB", "TB", "PB"];
    let mut x = bytes as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < units.len() {
        x /= 1024.0;
        u += 1;
    }
    match u {
        0 => format!("{bytes} bytes"),
        _ if x >= 100.0 => format!("{x:.0} {}", units[u]),
        _ if x >= 10.0 => format!("{x:.1} {}", units[u]),
        _ => format!("{x:.2} {}", units[u]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_powers_of_1024() {
        assert_eq!(parse_size("100M").unwrap(), 100 << 20);
        assert_eq!(parse_size("8G").unwrap(), 8 << 30);
        assert_eq!(parse_size("8gib").unwrap(), 8 << 30);
        assert_eq!(parse_size("1.5G").unwrap(), 3 << 29);
        assert_eq!(parse_size("512KB").unwrap(), 512 << 10);
        assert_eq!(parse_size("12345").unwrap(), 12345);
        for bad in ["", "M", "-1G", "0", "1X", "nanG", "infG", "lots"] {
            let e = parse_size(bad).unwrap_err().to_string();
            // One message saying what was wrong, never "got NaN".
            assert!(!e.contains("NaN"), "{bad}: {e}");
        }
        assert!(parse_size("lots")
            .unwrap_err()
            .to_string()
            .contains("`lots` cannot be read"));
        assert!(parse_size("0")
            .unwrap_err()
            .to_string()
            .contains("at least 1 byte"));
    }

    #[test]
    fn a_budget_of_zero_bytes_is_refused_and_the_old_one_kept() {
        let before = max_memory();
        assert!(set_max_memory(Some(0)).is_err());
        assert_eq!(max_memory(), before);
    }

    #[test]
    fn sizes_print_with_three_digits() {
        assert_eq!(format_size(100 << 20), "100 MB");
        assert_eq!(format_size(34_359_705_600), "32.0 GB");
        assert_eq!(format_size(1536), "1.50 KB");
        assert_eq!(format_size(12), "12 bytes");
    }

    #[test]
    fn a_scoped_budget_holds_on_its_thread_and_is_restored() {
        let refused = || check("a test table", 2 << 20, "use less").is_err();
        let outer = with_max_memory(Some(1 << 20), || {
            let inner = with_max_memory(Some(4 << 20), refused);
            // The outer scope is back after the inner one.
            (inner, refused())
        });
        assert_eq!(outer, (false, true));
        // Other threads keep the process's budget.
        with_max_memory(Some(1), || {
            assert!(
                std::thread::spawn(|| SCOPED.with(Cell::get))
                    .join()
                    .unwrap()
                    == 0
            );
        });
        assert_eq!(SCOPED.with(Cell::get), 0);
        let err = with_max_memory(Some(1 << 20), || check("a test table", 2 << 20, "use less"));
        assert!(err
            .unwrap_err()
            .to_string()
            .contains("1.00 MB (the memory budget)"));
    }

    #[test]
    fn the_machine_has_memory_and_it_is_read_once() {
        if cfg!(target_os = "linux") {
            let first = machine();
            assert!(first.is_some_and(|b| b > 0));
            assert_eq!(machine(), first);
        }
    }

    #[test]
    fn a_scope_holds_in_the_workers_of_a_parallel_region() {
        use rayon::prelude::*;
        let outside: Vec<Option<u64>> = (0..8).into_par_iter().map(|_| Scope::budget()).collect();
        let inside: Vec<Result<()>> = with_max_memory(Some(1 << 20), || {
            let scope = Scope::current();
            (0..8)
                .into_par_iter()
                .map(|_| scope.run(|| check("a worker's table", 2 << 20, "use less")))
                .collect()
        });
        assert!(outside.iter().all(Option::is_none));
        assert!(inside.iter().all(Result::is_err), "{inside:?}");
        // The workers are back to no scope afterwards.
        let after: Vec<Option<u64>> = (0..8).into_par_iter().map(|_| Scope::budget()).collect();
        assert!(after.iter().all(Option::is_none));
        // A job without a scope, run by a worker that is inside another
        // computation's scope (a stolen job), runs without one.
        let none = Scope::current();
        let seen = with_max_memory(Some(5 << 20), || (none.run(Scope::budget), Scope::budget()));
        assert_eq!(seen, (None, Some(5 << 20)));
    }
}
