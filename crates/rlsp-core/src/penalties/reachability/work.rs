//! What relative reachability's kernels computed: counts and phase times
//! for a cost model (`rlsp bench --scaling`).

use std::sync::{Mutex, PoisonError};
use std::time::Duration;

/// What a relative-reachability kernel computed: the coverage rows (one
/// state's coverage for one block of columns) it wrote, the transition
/// entries it read to form them (not counting the scans of predecessors
/// that choose the states to visit), and the shortfalls each block added
/// to.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CoverageWork {
    /// Coverage rows written.
    pub rows_written: u64,
    /// Transition entries read (every entry of every row a step checked).
    pub entries_read: u64,
    /// Transition entries whose coverage row entered a sum: the live ones
    /// of the f64 kernel (an entry to a state whose coverage is still all
    /// zero is checked, not summed), every entry of the bit kernel.
    pub entries_summed: u64,
    /// Row sums formed (f64 kernel: each starts from zeros).
    pub sums_formed: u64,
    /// Row sums taken into a state's coverage row, by a copy or a max
    /// (f64 kernel; the bit kernel's OR is its sum).
    pub sums_combined: u64,
    /// Word operations of the shortfall sums, block by block: the bit
    /// kernel's a difference and count per word of every shortfall; the
    /// f64 kernel's a difference and sum per word only where both states
    /// are live (a dead state's coverage is zero: one sum per support
    /// state stands for all of them, and one add each).
    pub shortfall_words: u64,
    /// Bytes of one coverage row: a block of columns, in f64 (stochastic)
    /// or bits (deterministic).
    pub row_bytes: u64,
    /// Bytes of one transition entry: a state index and a probability
    /// (stochastic) or a state index (deterministic).
    pub entry_bytes: u64,
    /// Blocks of columns.
    pub blocks: u64,
    /// Shortfalls (target pairs of states) every block adds to.
    pub shortfalls: u64,
    /// Seconds the coverage steps took, summed over the threads.
    pub coverage_seconds: f64,
    /// Seconds the shortfall sums took, summed over the threads.
    pub shortfall_seconds: f64,
}

impl CoverageWork {
    /// The bytes moved if every table were read or written once per step:
    /// each coverage row written once and read once by the next step (or
    /// the shortfalls), each transition entry read once, and each block's
    /// shortfalls (f64) read and written once.
    pub fn bytes(&self) -> f64 {
        (2 * self.rows_written * self.row_bytes
            + self.entries_read * self.entry_bytes
            + 16 * self.blocks * self.shortfalls) as f64
    }

    /// Word operations: a multiply-add (or, for bits, an OR) per word of a
    /// row for each transition entry summed, a fill per word of each row
    /// sum formed, a copy or max per word of each sum combined, a write per
    /// word of each row written, and the shortfall sums' word operations
    /// ([`CoverageWork::shortfall_words`]: a word is a column in f64, or
    /// 64 columns of bits and a count).
    pub fn operations(&self) -> f64 {
        self.coverage_operations() + self.shortfall_operations()
    }

    /// The coverage steps' part of [`CoverageWork::operations`].
    pub fn coverage_operations(&self) -> f64 {
        let rows = self.entries_summed + self.sums_formed + self.sums_combined + self.rows_written;
        (rows * self.words()) as f64
    }

    /// The shortfall sums' part of [`CoverageWork::operations`]
    /// ([`CoverageWork::shortfall_words`]).
    pub fn shortfall_operations(&self) -> f64 {
        self.shortfall_words as f64
    }

    fn words(&self) -> u64 {
        (self.row_bytes / 8).max(1)
    }
}

/// What one chunk of a kernel computed (the counts of [`CoverageWork`])
/// and how long each phase took.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Counts {
    pub(super) rows_written: u64,
    pub(super) entries_read: u64,
    pub(super) entries_summed: u64,
    pub(super) sums_formed: u64,
    pub(super) sums_combined: u64,
    pub(super) shortfall_words: u64,
    /// The coverage steps' time (a cost model times the phases apart: a
    /// coverage word is a gathered multiply-add, a shortfall word a
    /// streamed difference and sum).
    pub(super) coverage_time: Duration,
    pub(super) shortfall_time: Duration,
}

/// The totals the kernels' chunks add their [`Counts`] to, once per chunk.
#[derive(Default)]
pub(super) struct Work(Mutex<Counts>);

impl Work {
    pub(super) fn add(&self, c: Counts) {
        let mut t = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        t.rows_written += c.rows_written;
        t.entries_read += c.entries_read;
        t.entries_summed += c.entries_summed;
        t.sums_formed += c.sums_formed;
        t.sums_combined += c.sums_combined;
        t.shortfall_words += c.shortfall_words;
        t.coverage_time += c.coverage_time;
        t.shortfall_time += c.shortfall_time;
    }

    /// The counts, with the sizes of a coverage row and of a transition
    /// entry, the number of blocks and of shortfalls.
    pub(super) fn report(
        &self,
        row_bytes: u64,
        entry_bytes: u64,
        blocks: usize,
        shortfalls: usize,
    ) -> CoverageWork {
        let t = *self.0.lock().unwrap_or_else(PoisonError::into_inner);
        CoverageWork {
            rows_written: t.rows_written,
            entries_read: t.entries_read,
            entries_summed: t.entries_summed,
            sums_formed: t.sums_formed,
            sums_combined: t.sums_combined,
            shortfall_words: t.shortfall_words,
            row_bytes,
            entry_bytes,
            blocks: blocks as u64,
            shortfalls: shortfalls as u64,
            coverage_seconds: t.coverage_time.as_secs_f64(),
            shortfall_seconds: t.shortfall_time.as_secs_f64(),
        }
    }
}
